//! Per-step cost of the master against a raw dlopen loop, on two trivial FMUs
//! (Gain -> Integrator, 1 ms steps, no recording, the same 6 FMI calls per step):
//! `cargo xtask package && cargo run --release --example overhead [steps]`.

use cosim::system_description::{Base, SystemDescription};
use fmi2_export::types::*;
use std::ffi::CString;

fn main() {
    let steps: u64 = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    for algorithm in ["jacobi", "gauss-seidel"] {
        let json = format!(
            r#"{{ "fmus": [
                {{ "path": "target/fmu/test/Gain.fmu", "name": "gain" }},
                {{ "path": "target/fmu/test/Integrator.fmu", "name": "integrator" }} ],
              "connections": ["gain.y -> integrator.u"],
              "signals": [{{ "to": "gain.u", "kind": "constant", "value": 1.0 }}],
              "record": ["integrator.x"],
              "stop_time": {}, "step_size": 0.001, "algorithm": "{algorithm}" }}"#,
            steps as f64 * 0.001
        );
        let description = SystemDescription::from_json("overhead", &json, Base::CurrentDir).expect("valid JSON");
        let mut system = cosim::build(&description, cosim::Options::default()).unwrap_or_else(|e| panic!("{e}"));
        system.initialize().unwrap_or_else(|e| panic!("{e}"));
        let started = std::time::Instant::now();
        while system.tick() < system.steps() {
            system.step().unwrap_or_else(|e| panic!("{e}"));
        }
        let seconds = started.elapsed().as_secs_f64();
        assert_eq!(system.time(), 0.0 + steps as f64 * 0.001);
        println!(
            "cosim {algorithm:>12}: {:.3} µs per step ({steps} steps, {} FMI calls per step)",
            seconds * 1e6 / steps as f64,
            system.fmi_calls_per_step()
        );
    }
    let fmus = cosim::FmuSet::load(
        &SystemDescription::from_json(
            "raw",
            r#"{ "fmus": [{ "path": "target/fmu/test/Gain.fmu", "name": "gain" },
                      { "path": "target/fmu/test/Integrator.fmu", "name": "integrator" }],
             "stop_time": 1, "step_size": 1 }"#,
            Base::CurrentDir,
        )
        .unwrap(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let loaded = |path: &str| fmus.get(path).unwrap_or_else(|| panic!("{path} is loaded"));
    let gain = Raw::new(loaded("target/fmu/test/Gain.fmu"), "gain");
    let integrator = Raw::new(loaded("target/fmu/test/Integrator.fmu"), "integrator");
    let (mut y, mut x) = ([0.0], [0.0]);
    let started = std::time::Instant::now();
    for tick in 0..steps {
        let time = 0.0 + tick as f64 * 0.001;
        // SAFETY: both components are live instances of their libraries, which `Raw`
        // keeps loaded; each pointer is to one value, as the length 1 says.
        unsafe {
            (gain.set_real)(gain.component, [0].as_ptr(), 1, [1.0].as_ptr());
            (gain.do_step)(gain.component, time, 0.001, 1);
            (gain.get_real)(gain.component, [2].as_ptr(), 1, y.as_mut_ptr());
            (integrator.set_real)(integrator.component, [0].as_ptr(), 1, y.as_ptr());
            (integrator.do_step)(integrator.component, time, 0.001, 1);
            (integrator.get_real)(integrator.component, [2].as_ptr(), 1, x.as_mut_ptr());
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    println!(
        "raw dlopen loop    : {:.3} µs per step (x = {})",
        seconds * 1e6 / steps as f64,
        x[0]
    );
}

type SetReal = unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status;
type GetReal = unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status;
type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Setup = unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status;
type Mode = unsafe extern "C" fn(fmi2Component) -> fmi2Status;

/// An instance driven through plain function pointers, as a minimal C master would.
struct Raw {
    component: fmi2Component,
    set_real: SetReal,
    get_real: GetReal,
    do_step: DoStep,
    _library: libloading::Library,
}

impl Raw {
    fn new(fmu: &cosim::fmu::Fmu, name: &str) -> Raw {
        let path = fmu
            .folder()
            .join(format!("binaries/linux64/{}.so", fmu.model_identifier()));
        // SAFETY: the library is the FMU's own binary, whose exports have the FMI 2.0
        // signatures given by the types above; the callbacks and strings outlive the calls.
        unsafe {
            let library = libloading::Library::new(path).unwrap();
            let instantiate: Instantiate = *library.get(b"fmi2Instantiate").unwrap();
            let setup: Setup = *library.get(b"fmi2SetupExperiment").unwrap();
            let enter: Mode = *library.get(b"fmi2EnterInitializationMode").unwrap();
            let exit: Mode = *library.get(b"fmi2ExitInitializationMode").unwrap();
            let callbacks = Box::leak(Box::new(fmi2CallbackFunctions {
                logger: None,
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: std::ptr::null_mut(),
            }));
            let (name, guid) = (
                CString::new(name).unwrap(),
                CString::new(fmu.description.guid.clone()).unwrap(),
            );
            let component = instantiate(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                c"file:///tmp".as_ptr(),
                callbacks,
                0,
                0,
            );
            assert!(!component.is_null());
            setup(component, 0, 0.0, 0.0, 0, 0.0);
            enter(component);
            exit(component);
            Raw {
                component,
                set_real: *library.get(b"fmi2SetReal").unwrap(),
                get_real: *library.get(b"fmi2GetReal").unwrap(),
                do_step: *library.get(b"fmi2DoStep").unwrap(),
                _library: library,
            }
        }
    }
}
