//! A minimal FMI 2.0 CS importer for the tests: unzips a packed FMU into a temporary
//! directory, dlopens `binaries/linux64/<id>.so` and calls the C functions. No Rust call
//! goes into the models; everything passes through the FMI C API.
#![allow(dead_code)]

use fmi2_export::types::*;
use std::ffi::{CStr, CString, c_char};
use std::path::{Path, PathBuf};

/// The logger as the layer calls it: always `(env, name, status, category, "%s", message)`.
/// FMI declares it C-variadic; on x86-64 Linux (System V ABI) a variadic call with these
/// six arguments passes them in the same registers as this non-variadic function, so the
/// tests hand this function, transmuted to the variadic type, to `fmi2Instantiate`.
/// That is sound only because the layer never passes anything but one `%s` string.
extern "C" fn log_message(
    _env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    _format: fmi2String,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let line = format!(
        "[{}] {} {}: {}",
        text(name),
        status_name(status),
        text(category),
        text(message)
    );
    LOG.with(|log| log.borrow_mut().push(line));
}

thread_local! {
    /// Messages logged on this thread (each test runs on its own thread).
    pub static LOG: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

pub fn take_log() -> Vec<String> {
    LOG.with(|log| std::mem::take(&mut *log.borrow_mut()))
}

pub fn callbacks() -> fmi2CallbackFunctions {
    type Plain = extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    let logger = unsafe {
        std::mem::transmute::<
            Plain,
            unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(log_message)
    };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// The packed FMU `target/fmu/<id>.fmu`; a missing one fails the test (never skips).
pub fn packed_fmu(id: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"));
    let path = target.join("fmu").join(format!("{id}.fmu"));
    assert!(
        path.is_file(),
        "{} is missing: run `cargo xtask package` first",
        path.display()
    );
    path
}

/// An unzipped, loaded FMU with its variable names → value references.
pub struct Fmu {
    pub library: libloading::Library,
    pub guid: String,
    pub dir: PathBuf,
    pub variables: Vec<(String, u32)>,
    pub model_description: String,
}

static UNPACK_COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

impl Fmu {
    pub fn load(id: &str) -> Fmu {
        let path = packed_fmu(id);
        let n = UNPACK_COUNTER.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        let dir = std::env::temp_dir().join(format!("pd-controller-test-{}-{id}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut archive = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).expect("an FMU is a zip archive");
        archive.extract(&dir).expect("unzip the FMU");
        let model_description = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap();
        let guid = attribute(&model_description, "guid").expect("guid attribute");
        let mut variables = Vec::new();
        for chunk in model_description.split("<ScalarVariable").skip(1) {
            let name = attribute(chunk, "name").unwrap();
            let vr = attribute(chunk, "valueReference").unwrap().parse().unwrap();
            variables.push((name, vr));
        }
        let so = dir.join("binaries/linux64").join(format!("{id}.so"));
        let library = unsafe { libloading::Library::new(&so) }.expect("dlopen the FMU binary");
        Fmu {
            library,
            guid,
            dir,
            variables,
            model_description,
        }
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.variables
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .1
    }

    pub fn instantiate(&self, name: &str) -> Instance<'_> {
        let f = Functions::new(&self.library);
        let name_c = CString::new(name).unwrap();
        let guid = CString::new(self.guid.clone()).unwrap();
        let resources = CString::new(format!("file://{}/resources", self.dir.display())).unwrap();
        let cb = Box::new(callbacks());
        let c = unsafe {
            (f.instantiate)(
                name_c.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                resources.as_ptr(),
                &*cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", take_log());
        Instance {
            fmu: self,
            f,
            c,
            _callbacks: cb,
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn attribute(text: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = text.find(&key)? + key.len();
    let end = text[start..].find('"')? + start;
    Some(text[start..end].to_string())
}

macro_rules! functions {
    ($($field:ident: $symbol:literal => $t:ty),* $(,)?) => {
        /// The FMI C functions of one library.
        #[derive(Clone, Copy)]
        pub struct Functions { $(pub $field: $t),* }
        impl Functions {
            fn new(library: &libloading::Library) -> Functions {
                unsafe { Functions { $($field: *library.get::<$t>($symbol.as_bytes()).expect($symbol)),* } }
            }
        }
    };
}

type C = fmi2Component;
type Vr = fmi2ValueReference;

functions! {
    instantiate: "fmi2Instantiate" => unsafe extern "C" fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> C,
    free_instance: "fmi2FreeInstance" => unsafe extern "C" fn(C),
    setup_experiment: "fmi2SetupExperiment" => unsafe extern "C" fn(C, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status,
    enter_init: "fmi2EnterInitializationMode" => unsafe extern "C" fn(C) -> fmi2Status,
    exit_init: "fmi2ExitInitializationMode" => unsafe extern "C" fn(C) -> fmi2Status,
    terminate: "fmi2Terminate" => unsafe extern "C" fn(C) -> fmi2Status,
    reset: "fmi2Reset" => unsafe extern "C" fn(C) -> fmi2Status,
    get_real: "fmi2GetReal" => unsafe extern "C" fn(C, *const Vr, usize, *mut f64) -> fmi2Status,
    get_integer: "fmi2GetInteger" => unsafe extern "C" fn(C, *const Vr, usize, *mut i32) -> fmi2Status,
    get_boolean: "fmi2GetBoolean" => unsafe extern "C" fn(C, *const Vr, usize, *mut fmi2Boolean) -> fmi2Status,
    set_real: "fmi2SetReal" => unsafe extern "C" fn(C, *const Vr, usize, *const f64) -> fmi2Status,
    set_integer: "fmi2SetInteger" => unsafe extern "C" fn(C, *const Vr, usize, *const i32) -> fmi2Status,
    set_boolean: "fmi2SetBoolean" => unsafe extern "C" fn(C, *const Vr, usize, *const fmi2Boolean) -> fmi2Status,
    do_step: "fmi2DoStep" => unsafe extern "C" fn(C, f64, f64, fmi2Boolean) -> fmi2Status,
    get_state: "fmi2GetFMUstate" => unsafe extern "C" fn(C, *mut fmi2FMUstate) -> fmi2Status,
    set_state: "fmi2SetFMUstate" => unsafe extern "C" fn(C, fmi2FMUstate) -> fmi2Status,
    free_state: "fmi2FreeFMUstate" => unsafe extern "C" fn(C, *mut fmi2FMUstate) -> fmi2Status,
    serialized_size: "fmi2SerializedFMUstateSize" => unsafe extern "C" fn(C, fmi2FMUstate, *mut usize) -> fmi2Status,
    serialize: "fmi2SerializeFMUstate" => unsafe extern "C" fn(C, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status,
    deserialize: "fmi2DeSerializeFMUstate" => unsafe extern "C" fn(C, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status,
}

/// One instance; freed on drop.
pub struct Instance<'a> {
    pub fmu: &'a Fmu,
    pub f: Functions,
    pub c: C,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Instance<'_> {
    pub fn setup(&self, start: f64) -> fmi2Status {
        unsafe { (self.f.setup_experiment)(self.c, 0, 0.0, start, 0, 0.0) }
    }
    pub fn enter_init(&self) -> fmi2Status {
        unsafe { (self.f.enter_init)(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        unsafe { (self.f.exit_init)(self.c) }
    }
    /// Setup, enter and exit initialization, asserting success.
    pub fn init(&self, start: f64) {
        assert_eq!(self.setup(start), FMI2_OK);
        assert_eq!(self.enter_init(), FMI2_OK, "{:?}", take_log());
        assert_eq!(self.exit_init(), FMI2_OK, "{:?}", take_log());
    }
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { (self.f.do_step)(self.c, t, h, 1) }
    }
    pub fn real(&self, name: &str) -> f64 {
        let (vr, mut v) = (self.fmu.vr(name), 0.0);
        assert_eq!(
            unsafe { (self.f.get_real)(self.c, &vr, 1, &mut v) },
            FMI2_OK,
            "get {name}"
        );
        v
    }
    pub fn integer(&self, name: &str) -> i32 {
        let (vr, mut v) = (self.fmu.vr(name), 0);
        assert_eq!(
            unsafe { (self.f.get_integer)(self.c, &vr, 1, &mut v) },
            FMI2_OK,
            "get {name}"
        );
        v
    }
    pub fn boolean(&self, name: &str) -> bool {
        let (vr, mut v) = (self.fmu.vr(name), 0);
        assert_eq!(
            unsafe { (self.f.get_boolean)(self.c, &vr, 1, &mut v) },
            FMI2_OK,
            "get {name}"
        );
        v != 0
    }
    pub fn set_real(&self, name: &str, value: f64) -> fmi2Status {
        let vr = self.fmu.vr(name);
        unsafe { (self.f.set_real)(self.c, &vr, 1, &value) }
    }
    pub fn set_integer(&self, name: &str, value: i32) -> fmi2Status {
        let vr = self.fmu.vr(name);
        unsafe { (self.f.set_integer)(self.c, &vr, 1, &value) }
    }
    pub fn set_boolean(&self, name: &str, value: bool) -> fmi2Status {
        let vr = self.fmu.vr(name);
        unsafe { (self.f.set_boolean)(self.c, &vr, 1, &(value as fmi2Boolean)) }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.f.free_instance)(self.c) }
    }
}

/// The controller's inputs that come from the plant's outputs of the same names.
pub const INTEGER_CONNECTIONS: [&str; 6] = [
    "ir_front_left",
    "ir_front_right",
    "ir_back_left",
    "ir_back_right",
    "encoder_left",
    "encoder_right",
];

/// One recorded sample of a closed-loop run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sample {
    pub t: f64,
    pub p: f64,
    pub theta: f64,
    pub command: f64,
    pub fallen: bool,
}

/// A closed-loop scenario: plant and controller parameters, inputs over time.
pub struct Scenario {
    pub plant: Vec<(&'static str, f64)>,
    pub plant_booleans: Vec<(&'static str, bool)>,
    pub controller: Vec<(&'static str, f64)>,
    pub duration: f64,
    pub step: f64,
    pub reference: fn(f64) -> f64,
    pub disturbance: fn(f64) -> f64,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            plant: vec![("theta0", 0.1)],
            plant_booleans: vec![],
            controller: vec![],
            duration: 60.0,
            step: 1e-3,
            reference: |_| 0.0,
            disturbance: |_| 0.0,
        }
    }
}

/// The plant's parameters for ideal sensors and no backlash.
pub fn ideal_plant(theta0: f64) -> Vec<(&'static str, f64)> {
    vec![
        ("theta0", theta0),
        ("ir_noise_std", 0.0),
        ("ir_update_period", 0.0),
        ("backlash", 0.0),
    ]
}

/// Runs a plain fixed-step loop (Gauss–Seidel free: both FMUs step from the same time
/// with the outputs of the previous communication point), recording every 10 ms.
pub fn run(plant_fmu: &Fmu, controller_fmu: &Fmu, scenario: &Scenario) -> Vec<Sample> {
    let plant = plant_fmu.instantiate("plant");
    let controller = controller_fmu.instantiate("controller");
    for instance in [&plant, &controller] {
        assert_eq!(instance.setup(0.0), FMI2_OK);
        assert_eq!(instance.enter_init(), FMI2_OK);
    }
    for (name, value) in &scenario.plant {
        assert_eq!(plant.set_real(name, *value), FMI2_OK, "plant {name}: {:?}", take_log());
    }
    for (name, value) in &scenario.plant_booleans {
        assert_eq!(
            plant.set_boolean(name, *value),
            FMI2_OK,
            "plant {name}: {:?}",
            take_log()
        );
    }
    for (name, value) in &scenario.controller {
        assert_eq!(
            controller.set_real(name, *value),
            FMI2_OK,
            "controller {name}: {:?}",
            take_log()
        );
    }
    let connect = |t: f64| {
        for name in INTEGER_CONNECTIONS {
            assert_eq!(controller.set_integer(name, plant.integer(name)), FMI2_OK);
        }
        assert_eq!(
            controller.set_real("reference_position", (scenario.reference)(t)),
            FMI2_OK
        );
        assert_eq!(
            plant.set_real("motor_command", controller.real("motor_command")),
            FMI2_OK
        );
        assert_eq!(plant.set_real("disturbance_force", (scenario.disturbance)(t)), FMI2_OK);
    };
    connect(0.0);
    for instance in [&plant, &controller] {
        assert_eq!(instance.exit_init(), FMI2_OK, "{:?}", take_log());
    }
    let steps = (scenario.duration / scenario.step).round() as u64;
    let mut trace = Vec::with_capacity(steps as usize / 10 + 1);
    for k in 0..steps {
        // Communication points from a step counter, not accumulated.
        let t = k as f64 * scenario.step;
        if k > 0 {
            connect(t);
        }
        if k % 10 == 0 {
            trace.push(Sample {
                t,
                p: plant.real("p"),
                theta: plant.real("theta"),
                command: controller.real("motor_command"),
                fallen: plant.boolean("fallen"),
            });
        }
        assert_eq!(
            plant.step(t, scenario.step),
            FMI2_OK,
            "plant step at {t}: {:?}",
            take_log()
        );
        assert_eq!(
            controller.step(t, scenario.step),
            FMI2_OK,
            "controller step at {t}: {:?}",
            take_log()
        );
    }
    trace
}

/// Max |θ| and max |p − reference| over the samples with t ≥ from.
pub fn worst_after(trace: &[Sample], from: f64, reference: fn(f64) -> f64) -> (f64, f64) {
    trace.iter().filter(|s| s.t >= from).fold((0.0, 0.0), |(th, p), s| {
        (th.max(s.theta.abs()), p.max((s.p - reference(s.t)).abs()))
    })
}
