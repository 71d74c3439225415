//! A small FMI 2.0 caller for tests, kept out of the shipped FMU libraries: the FMI
//! functions as a table of C function pointers ([`Api`], generated from the layer's
//! [`fmi2_functions!`](fmi2_export::fmi2_functions)), taken either from the layer's
//! handlers for a model linked into the test ([`Api::in_process`]) or from a packed FMU's
//! shared library ([`PackedFmu`]), a [`Slave`] that calls them with typed arguments and
//! collects the FMU's log messages, and a random walk over every function
//! ([`random_call_sequences`]).

use fmi2_export::Model;
use fmi2_export::types::*;
use fmi2_model_description::ModelDescription;
use std::collections::HashMap;
use std::ffi::{CString, c_char};

pub mod log;
pub mod walk;
pub use log::{ExportText, Log, LogLine, exported_text};
pub use walk::{WalkStats, random_call_sequences, walk_sequences};

macro_rules! api {
    ([] $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)*) => {
        /// Every function of the FMI 2.0 Co-Simulation API, and the model description.
        #[derive(Clone, Copy)]
        pub struct Api {
            $(pub $handler: unsafe extern "C" fn($($type),*) $(-> $return)?,)*
            pub model_description: ExportText,
        }

        impl Api {
            /// The layer's handlers for `M`, linked into the test itself.
            pub fn in_process<M: Model>() -> Api {
                use fmi2_export::functions;
                Api {
                    $($handler: functions::$handler::<M>,)*
                    model_description: functions::export_model_description::<M>,
                }
            }

            /// Takes the functions from a loaded FMU library.
            ///
            /// # Safety
            /// The library must export FMI 2.0 functions with the standard's signatures.
            pub unsafe fn load(library: &libloading::Library) -> Result<Api, String> {
                // SAFETY: the symbols have the table's signatures (this function's contract).
                unsafe {
                    Ok(Api {
                        $($handler: *symbol(library, concat!(stringify!($name), "\0"))?,)*
                        model_description: *symbol(library, "fmi2exportModelDescription\0")?,
                    })
                }
            }
        }

        /// Every function of the FMI 2.0 Co-Simulation API: a packed FMU must export them all.
        pub const CO_SIMULATION_FUNCTIONS: &[&str] = &[$(stringify!($name)),*];
    };
}

fmi2_export::fmi2_functions!(api);

/// A symbol of `library`; `name` ends in NUL.
///
/// # Safety
/// `T` must be the symbol's type.
unsafe fn symbol<'a, T>(library: &'a libloading::Library, name: &str) -> Result<libloading::Symbol<'a, T>, String> {
    // SAFETY: `T` is the symbol's type (this function's contract).
    unsafe { library.get::<T>(name.as_bytes()) }
        .map_err(|error| format!("missing {}: {error}", name.trim_end_matches('\0')))
}

/// How many load/run/unload cycles a packed-FMU test runs: 1,000 in CI, more with the
/// environment variable `FMI2_LOAD_CYCLES`.
pub fn load_cycles() -> usize {
    std::env::var("FMI2_LOAD_CYCLES")
        .ok()
        .and_then(|count| count.parse().ok())
        .unwrap_or(1_000)
}

/// Runs this test binary's ignored test `child` in a process of its own, which panics once
/// inside an FMI call (its message holds `inside`) and once outside any (`outside`): the
/// caught panic must not reach the host's stderr, the other one must still print. Both
/// layers' tests of their quiet panics run through it.
pub fn assert_caught_panics_stay_off_stderr(child: &str, inside: &str, outside: &str) {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--ignored", "--exact", child, "--nocapture"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains(inside), "the FMU's panic reached stderr:\n{stderr}");
    assert!(stderr.contains(outside), "other panics must still print:\n{stderr}");
}

/// The two tests of a layer's quiet panics, for each layer's test file: the ignored
/// `panics_inside_and_outside_a_call` makes the call `$panicking_call`, which must panic
/// with `$inside` in its message and answer `$fatal`, then panics outside any call;
/// `a_caught_panic_prints_nothing_on_the_hosts_stderr` runs it in a process of its own
/// through [`assert_caught_panics_stay_off_stderr`].
#[macro_export]
macro_rules! caught_panic_tests {
    ($panicking_call:expr => $fatal:expr, $inside:literal) => {
        /// Run by `a_caught_panic_prints_nothing_on_the_hosts_stderr` in a process of its own: one
        /// panic inside an FMI call, then one outside any.
        #[test]
        #[ignore = "run in a child process by a_caught_panic_prints_nothing_on_the_hosts_stderr"]
        fn panics_inside_and_outside_a_call() {
            assert_eq!($panicking_call, $fatal);
            let outside = std::panic::catch_unwind(|| panic!("a panic outside any FMI call"));
            assert!(outside.is_err());
        }

        #[test]
        fn a_caught_panic_prints_nothing_on_the_hosts_stderr() {
            $crate::assert_caught_panics_stay_off_stderr(
                "panics_inside_and_outside_a_call",
                $inside,
                "a panic outside any FMI call",
            );
        }
    };
}

/// An instance under test that steps, the FMI 2.0 [`Slave`] or an FMI 3.0 instance, for the
/// refusals that both layers give alike.
pub trait Steps {
    /// The status of a step of `size` from `time`.
    fn step(&self, time: f64, size: f64) -> u32;
    /// The message of a step that must be refused.
    fn refused_step(&self, time: f64, size: f64) -> String;
}

impl Steps for Slave {
    fn step(&self, time: f64, size: f64) -> u32 {
        Slave::step(self, time, size)
    }
    fn refused_step(&self, time: f64, size: f64) -> String {
        Slave::refused_step(self, time, size)
    }
}

/// The refusals of a step that both layers give word for word but for the version in the
/// function names (`fmi`: `fmi2` or `fmi3`), from an instance initialized at time 0 with
/// the stop time 0.75 (given to `stop_time_from`): a step size that is no positive finite
/// number, a communication point that is not the FMU's time, and, after a step of 0.25, a
/// step past the stop time. The instance is left at time 0.25.
pub fn assert_step_refusals(instance: &impl Steps, fmi: &str, stop_time_from: &str) {
    for (size, shown) in [(0.0, "0"), (-0.25, "-0.25"), (f64::NAN, "NaN"), (f64::INFINITY, "inf")] {
        assert_eq!(
            instance.refused_step(0.0, size),
            format!("{fmi}DoStep: communicationStepSize must be positive and finite, got {shown}")
        );
    }
    assert_eq!(
        instance.refused_step(0.25, 0.25),
        format!("{fmi}DoStep: currentCommunicationPoint 0.25 does not match the FMU's time 0.0")
    );
    assert_eq!(instance.step(0.0, 0.25), FMI2_OK);
    assert_eq!(
        instance.refused_step(0.25, 0.75),
        format!("{fmi}DoStep: a step to 1.0 goes past the stopTime 0.75 given to {stop_time_from}")
    );
}

/// A layer's table of FMI functions as (name, typedef) rows: `count` of them, each once,
/// each with the typedef of its own name (`<name>TYPE`), as both layers' tables must be.
pub fn assert_function_table(rows: &[(&str, &str)], count: usize) {
    assert_eq!(rows.len(), count);
    for (position, (name, typedef)) in rows.iter().enumerate() {
        assert_eq!(format!("{name}TYPE"), *typedef);
        assert!(
            !rows[..position].iter().any(|(earlier, _)| earlier == name),
            "{name} twice"
        );
    }
}

/// What is wrong with the checked-in `modelDescription/<relative>` of the workspace (the
/// parent of `manifest_dir`) against the `generated` text of the variable table: nothing,
/// out of date, or unreadable. The FMI 2.0 and the FMI 3.0 `every_fmu` tests check theirs
/// through it.
pub fn checked_in_problem(manifest_dir: &str, relative: &str, generated: &str) -> Option<String> {
    let path = format!("{manifest_dir}/../modelDescription/{relative}");
    match std::fs::read_to_string(&path) {
        Ok(checked_in) if checked_in == generated => None,
        Ok(_) => Some(format!(
            "modelDescription/{relative} is out of date with the variable table: run `cargo xtask package` and commit it"
        )),
        Err(error) => Some(format!("{path}: {error} (run `cargo xtask package`)")),
    }
}

/// A packed `.fmu`, unzipped into a temporary directory with its library loaded.
pub struct PackedFmu {
    pub api: Api,
    pub library: libloading::Library,
    /// The unzipped archive; removed on drop.
    pub dir: std::path::PathBuf,
}

/// `target/fmu/<relative>` of this workspace, or the error that says how to make it.
pub fn packed_file(relative: &str) -> Result<std::path::PathBuf, String> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../target/fmu/{relative}"));
    if !path.exists() {
        return Err(format!("{} not found: run `cargo xtask package` first", path.display()));
    }
    Ok(path)
}

/// Unzips an archive into a fresh temporary directory of this process (`tag` names the
/// caller), which the caller removes.
pub fn unpack(path: &std::path::Path, tag: &str) -> Result<std::path::PathBuf, String> {
    static UNPACKED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let number = UNPACKED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("{tag}-{}-{number}", std::process::id()));
    let file = std::fs::File::open(path).map_err(|error| format!("{}: {error}", path.display()))?;
    zip::ZipArchive::new(file)
        .and_then(|mut archive| archive.extract(&dir))
        .map_err(|error| format!("{}: {error}", path.display()))?;
    Ok(dir)
}

impl PackedFmu {
    /// Opens `target/fmu/<model_identifier>.fmu` of this workspace.
    pub fn open_packed(model_identifier: &str) -> Result<PackedFmu, String> {
        PackedFmu::open(&packed_file(&format!("{model_identifier}.fmu"))?, model_identifier)
    }

    pub fn open(path: &std::path::Path, model_identifier: &str) -> Result<PackedFmu, String> {
        let dir = unpack(path, "fmi2-export-test")?;
        let binary = dir.join(format!("binaries/linux64/{model_identifier}.so"));
        // SAFETY: an FMU library runs no code when loaded (it has no initializers).
        let library =
            unsafe { libloading::Library::new(&binary) }.map_err(|error| format!("{}: {error}", binary.display()))?;
        // SAFETY: an FMU exports the FMI functions with the standard's signatures.
        let api = unsafe { Api::load(&library) }?;
        Ok(PackedFmu { api, library, dir })
    }

    /// Loads the library of an unpacked FMU `cycles` times, runs `run` on a fresh
    /// instance each time, frees it and unloads the library (dlclose): nothing the library
    /// made may outlive it. The count is [`load_cycles`].
    pub fn load_run_unload(model_identifier: &str, run: impl Fn(&Slave)) -> Result<usize, String> {
        let unpacked = PackedFmu::open_packed(model_identifier)?;
        let binary = unpacked.dir.join(format!("binaries/linux64/{model_identifier}.so"));
        let cycles = load_cycles();
        for _ in 0..cycles {
            // SAFETY: an FMU library runs no code when loaded (it has no initializers).
            let library = unsafe { libloading::Library::new(&binary) }.map_err(|error| error.to_string())?;
            // SAFETY: an FMU exports the FMI functions with the standard's signatures.
            let api = unsafe { Api::load(&library) }?;
            run(&api.instantiate("cycle"));
            drop(library);
        }
        Ok(cycles)
    }

    /// The standard functions the library does not export.
    pub fn missing_functions(&self) -> Vec<&'static str> {
        CO_SIMULATION_FUNCTIONS
            .iter()
            .copied()
            // SAFETY: only looked up, never called through this type.
            .filter(|name| unsafe { self.library.get::<*const ()>(name.as_bytes()) }.is_err())
            .collect()
    }
}

impl Drop for PackedFmu {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

type SixArgumentLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);

/// The logger is C-variadic, which stable Rust cannot define. The layer always calls it as
/// `(env, name, status, category, "%s", message)`; on x86-64 and AArch64 Linux a variadic
/// call passes those arguments exactly where this six-argument function reads them.
unsafe extern "C" fn collect_log(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    _format: fmi2String,
    message: *const c_char,
) {
    // SAFETY: the environment is the `Log` a `Slave` owns (see `instantiate_with`), alive
    // as long as the instance that logs; the layer sends NUL-terminated strings.
    unsafe { (*env.cast::<Log>()).push(status, category, message) }
}

/// An FMU state pointer; the test frees it with `Slave::free_state`.
#[derive(Debug, PartialEq)]
pub struct FmuState(pub fmi2FMUstate);

/// An instance under test.
pub struct Slave {
    pub api: Api,
    pub component: fmi2Component,
    log: Box<Log>,
    /// Held, never read: the instance keeps pointers into it until it is freed.
    _callbacks: Box<fmi2CallbackFunctions>,
    value_references: HashMap<String, fmi2ValueReference>,
}

// SAFETY: each Slave is used by one thread at a time; the FMU promises instances are
// independent.
unsafe impl Send for Slave {}

/// A model description generated by this layer, read with the one reader of the format.
pub(crate) fn parse(model_description: &str) -> ModelDescription {
    ModelDescription::parse("modelDescription.xml", model_description).expect("a readable model description")
}

/// Value references by name.
pub fn value_references(model_description: &str) -> HashMap<String, fmi2ValueReference> {
    parse(model_description)
        .variables
        .into_iter()
        .map(|v| (v.name, v.value_reference))
        .collect()
}

impl Api {
    /// The modelDescription.xml the library generates.
    pub fn model_description_text(&self) -> String {
        exported_text(self.model_description)
    }

    /// The GUID written in the library's model description.
    pub fn guid(&self) -> String {
        parse(&self.model_description_text()).guid
    }

    /// Instantiates a Co-Simulation slave; `None` if the FMU refused (see `log`).
    pub fn instantiate_with(&self, name: &str, guid: &str, logging_on: bool) -> (Option<Slave>, Vec<LogLine>) {
        let log: Box<Log> = Box::default();
        let logger: unsafe extern "C" fn(
            fmi2ComponentEnvironment,
            fmi2String,
            fmi2Status,
            fmi2String,
            fmi2String,
            *const c_char,
        ) = collect_log;
        // SAFETY: the layer calls the logger with exactly six arguments (see `collect_log`).
        let logger = unsafe { std::mem::transmute::<Option<SixArgumentLogger>, fmi2CallbackLogger>(Some(logger)) };
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &*log as *const _ as fmi2ComponentEnvironment,
        });
        let (name, guid) = (CString::new(name).unwrap(), CString::new(guid).unwrap());
        // SAFETY: the strings and the callbacks outlive the call; the callbacks and the log
        // they write to are boxed and owned by the `Slave`, so they outlive the instance.
        let component = unsafe {
            (self.instantiate)(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*callbacks,
                FMI2_FALSE,
                logging_on as fmi2Boolean,
            )
        };
        let lines = log.lines();
        if component.is_null() {
            return (None, lines);
        }
        let value_references = value_references(&self.model_description_text());
        (
            Some(Slave {
                api: *self,
                component,
                log,
                _callbacks: callbacks,
                value_references,
            }),
            lines,
        )
    }

    /// Instantiates with the right GUID, panicking (in the test) if the FMU refuses.
    pub fn instantiate(&self, name: &str) -> Slave {
        let (slave, log) = self.instantiate_with(name, &self.guid(), false);
        slave.unwrap_or_else(|| panic!("fmi2Instantiate refused: {log:?}"))
    }
}

impl Slave {
    pub fn vr(&self, name: &str) -> fmi2ValueReference {
        *self
            .value_references
            .get(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }

    /// All log lines so far, and forgets them.
    pub fn take_log(&self) -> Vec<LogLine> {
        self.log.take()
    }

    /// The last message logged, for error assertions.
    pub fn last_message(&self) -> String {
        self.log.last_message()
    }

    /// `fmi2SetDebugLogging` with the given categories (empty: all).
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let names: Vec<CString> = categories.iter().map(|c| CString::new(*c).unwrap()).collect();
        let pointers: Vec<fmi2String> = names.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.set_debug_logging)(self.component, on as fmi2Boolean, pointers.len(), pointers.as_ptr()) }
    }

    /// The message of a step that must be refused at once (within a second, not after
    /// running for a while).
    pub fn refused_step(&self, time: f64, step: f64) -> String {
        let started = std::time::Instant::now();
        assert_eq!(self.step(time, step), FMI2_ERROR, "{:?}", self.take_log());
        assert!(
            started.elapsed().as_secs() < 1,
            "refused only after {:?}",
            started.elapsed()
        );
        self.last_message()
    }

    /// Initializes from `start` and takes `steps` steps of `step`, at the communication
    /// points start + k·step as a master computes them, calling `record` after each. The
    /// first step refused ends the run with its message.
    pub fn run_from<T>(
        &self,
        start: f64,
        step: f64,
        steps: u32,
        record: impl Fn(&Slave) -> T,
    ) -> Result<Vec<T>, String> {
        assert_eq!(self.setup(start, None), FMI2_OK, "{:?}", self.take_log());
        assert_eq!(self.enter_init(), FMI2_OK, "{:?}", self.take_log());
        assert_eq!(self.exit_init(), FMI2_OK, "{:?}", self.take_log());
        (0..steps)
            .map(|k| match self.step(start + f64::from(k) * step, step) {
                FMI2_OK => Ok(record(self)),
                _ => Err(self.last_message()),
            })
            .collect()
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe {
            (self.api.setup_experiment)(
                self.component,
                0,
                0.0,
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.enter_initialization_mode)(self.component) }
    }

    /// The message of an fmi2EnterInitializationMode that must be refused (fmi2Error).
    pub fn refused_init(&self) -> String {
        assert_eq!(self.enter_init(), FMI2_ERROR, "{:?}", self.take_log());
        self.last_message()
    }

    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.exit_initialization_mode)(self.component) }
    }

    /// setup(0, none), enter and exit initialization; panics unless all answer fmi2OK.
    pub fn initialize(&self) {
        for status in [self.setup(0.0, None), self.enter_init(), self.exit_init()] {
            assert_eq!(status, FMI2_OK, "initialization failed: {:?}", self.take_log());
        }
    }

    pub fn step(&self, time: f64, step: f64) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.do_step)(self.component, time, step, FMI2_TRUE) }
    }

    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.terminate)(self.component) }
    }

    pub fn reset(&self) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.reset)(self.component) }
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: the answer, `None` unless the call is OK.
    pub fn terminated(&self) -> Option<fmi2Boolean> {
        let mut value = FMI2_FALSE;
        // SAFETY: `self.component` is live until drop; the pointer is to a local.
        let status = unsafe { (self.api.get_boolean_status)(self.component, FMI2_TERMINATED, &mut value) };
        (status == FMI2_OK).then_some(value)
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`: the answer, `None` unless the call is OK.
    pub fn last_successful_time(&self) -> Option<f64> {
        let mut value = f64::NAN;
        // SAFETY: `self.component` is live until drop; the pointer is to a local.
        let status = unsafe { (self.api.get_real_status)(self.component, FMI2_LAST_SUCCESSFUL_TIME, &mut value) };
        (status == FMI2_OK).then_some(value)
    }

    pub fn set_real(&self, name: &str, value: f64) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.set_real)(self.component, &self.vr(name), 1, &value) }
    }

    pub fn set_integer(&self, name: &str, value: i32) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.set_integer)(self.component, &self.vr(name), 1, &value) }
    }

    pub fn set_boolean(&self, name: &str, value: bool) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.set_boolean)(self.component, &self.vr(name), 1, &(value as fmi2Boolean)) }
    }

    pub fn try_real(&self, name: &str) -> Result<f64, fmi2Status> {
        let mut value = 0.0;
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        match unsafe { (self.api.get_real)(self.component, &self.vr(name), 1, &mut value) } {
            FMI2_OK => Ok(value),
            status => Err(status),
        }
    }

    pub fn real(&self, name: &str) -> f64 {
        self.try_real(name)
            .unwrap_or_else(|s| panic!("fmi2GetReal({name}) answered {s}: {:?}", self.take_log()))
    }

    pub fn integer(&self, name: &str) -> i32 {
        let mut value = 0;
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        let status = unsafe { (self.api.get_integer)(self.component, &self.vr(name), 1, &mut value) };
        assert_eq!(status, FMI2_OK, "fmi2GetInteger({name}): {:?}", self.take_log());
        value
    }

    pub fn boolean(&self, name: &str) -> bool {
        let mut value = 0;
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        let status = unsafe { (self.api.get_boolean)(self.component, &self.vr(name), 1, &mut value) };
        assert_eq!(status, FMI2_OK, "fmi2GetBoolean({name}): {:?}", self.take_log());
        value != FMI2_FALSE
    }

    pub fn get_state(&self) -> FmuState {
        let mut state = std::ptr::null_mut();
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        assert_eq!(unsafe { (self.api.get_fmu_state)(self.component, &mut state) }, FMI2_OK);
        FmuState(state)
    }

    /// Saves this instance's state and reads back its JSON once per `(text, tampered)`,
    /// with `text` replaced by `tampered`: each copy must be refused. Returns the messages
    /// of the refusals, to test the checks on restored states.
    pub fn refusals_of_tampered_states(&self, tamperings: &[(&str, &str)]) -> Vec<String> {
        let state = self.get_state();
        let text = String::from_utf8(self.serialize(&state)).expect("a JSON state");
        let messages = tamperings
            .iter()
            .map(|(original, tampered)| {
                assert!(text.contains(original), "no {original} in {text}");
                let refused = self.deserialize(text.replace(original, tampered).as_bytes()).err();
                assert_eq!(refused, Some(FMI2_ERROR), "{tampered} was accepted");
                self.last_message()
            })
            .collect();
        assert_eq!(self.free_state(state), FMI2_OK);
        messages
    }

    pub fn set_state(&self, state: &FmuState) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.set_fmu_state)(self.component, state.0) }
    }

    pub fn free_state(&self, mut state: FmuState) -> fmi2Status {
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        unsafe { (self.api.free_fmu_state)(self.component, &mut state.0) }
    }

    pub fn serialize(&self, state: &FmuState) -> Vec<u8> {
        let mut size = 0;
        assert_eq!(
            // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
            unsafe { (self.api.serialized_fmu_state_size)(self.component, state.0, &mut size) },
            FMI2_OK
        );
        let mut bytes = vec![0u8; size];
        let status =
            // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
            unsafe { (self.api.serialize_fmu_state)(self.component, state.0, bytes.as_mut_ptr().cast(), size) };
        assert_eq!(status, FMI2_OK);
        bytes
    }

    pub fn deserialize(&self, bytes: &[u8]) -> Result<FmuState, fmi2Status> {
        let mut state = std::ptr::null_mut();
        // SAFETY: `self.component` is live until drop; the pointers are to locals of the lengths passed.
        match unsafe {
            (self.api.deserialize_fmu_state)(self.component, bytes.as_ptr().cast(), bytes.len(), &mut state)
        } {
            FMI2_OK => Ok(FmuState(state)),
            status => Err(status),
        }
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        // SAFETY: `self.component` came from this library's `fmi2Instantiate` and is freed
        // only here; the callbacks it points to are dropped after it.
        unsafe { (self.api.free_instance)(self.component) };
    }
}
