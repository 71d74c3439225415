//! What a caller stepping a `System` itself uses (the Python package's `System` is built on
//! it): values read and set by `instance.variable`, the refusals word for word, states
//! saved, restored and freed, and the counts and names a system reports. The Python tests
//! check the same through the package; these check the Rust API under it, on the test FMUs.

use cosim::{Options, Recording, System};
use packed_fmu_tests::master::*;
use packed_fmu_tests::scratch;

/// g (k = 2) fed by the integrator i (whose input nothing drives), g.y recorded with the
/// Integer and Boolean pair; 10 steps of 0.1 s, a row every 0.2 s.
const CHAIN: &str = r#"{
    "fmus": [
        { "path": "{integrator}", "name": "i", "parameters": { "x0": 0.5 } },
        { "path": "{gain}", "name": "g", "parameters": { "k": 2.0 } }
    ],
    "connections": ["i.x -> g.u"],
    "record": ["g.y", "g.no", "g.bo"],
    "stop_time": 1.0, "step_size": 0.1, "output_interval": 0.2, "algorithm": "gauss-seidel"
}"#;

fn chain(options: Options) -> System {
    cosim::build(&description(CHAIN), options).expect("the chain builds")
}

#[test]
fn a_system_reports_its_counts_names_and_current_values() {
    let mut system = chain(Options::default());
    assert_eq!(
        (system.steps(), system.rows(), system.tick(), system.time()),
        (10, 6, 0, 0.0)
    );
    assert!(!system.at_stop_time());
    assert_eq!(system.stepping_order(), ["i", "g"]);
    assert_eq!(system.connections(), [("i.x".to_string(), "g.u".to_string())]);
    let columns: Vec<&str> = system.columns().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(columns, ["g.y", "g.no", "g.bo"]);
    // One fmi2DoStep per instance, a Real get of each (i.x; g.y), a Real set into g, and
    // g's Integer and Boolean gets.
    assert_eq!(system.fmi_calls_per_step(), 2 + 4 + 1);
    let mut memory = Recording::default();
    system.run(&mut [&mut memory]).unwrap();
    assert_eq!(memory.time.len() as u64, system.rows());
    assert_eq!((system.tick(), system.time()), (10, 0.0 + 10.0 * 0.1));
    assert!(system.at_stop_time());
    assert_eq!(system.value("g.y"), memory.series("g.y").unwrap().last().copied());
    assert_eq!(system.value("i.x"), None, "not recorded");
}

#[test]
fn values_of_every_type_are_read_and_set_between_steps() {
    let mut system = chain(Options::default());
    system.set("i.u", 3.0).unwrap();
    system.set("g.ni", 7.0).unwrap();
    system.set("g.bi", 1.0).unwrap();
    system.initialize().unwrap();
    assert_eq!(system.get("i.x").unwrap(), 0.5);
    assert_eq!(system.get("g.y").unwrap(), 2.0 * 0.5);
    assert_eq!((system.get("g.no").unwrap(), system.get("g.bo").unwrap()), (7.0, 1.0));
    system.advance(1, &mut []).unwrap();
    assert_eq!(system.get("i.x").unwrap(), 0.5 + 0.1 * 3.0);
    let rate = system.setter("i.u").unwrap();
    system.set_with(&rate, -1.0).unwrap();
    system.set("g.k", 4.0).unwrap(); // tunable: allowed after initialization
    system.advance(1, &mut []).unwrap();
    assert_eq!(system.get("i.x").unwrap(), 0.5 + 0.1 * 3.0 - 0.1);
    assert_eq!(system.get("g.y").unwrap(), 4.0 * (0.5 + 0.1 * 3.0 - 0.1));
    assert_eq!(system.get("i.steps").unwrap(), 2.0);
}

fn refusal(result: cosim::Result<impl std::fmt::Debug>) -> String {
    result.expect_err("refused").to_string()
}

#[test]
fn refused_reads_and_sets_say_why() {
    let mut system = chain(Options::default());
    let integrator = packed_fmu_tests::packed_path("test/Integrator.fmu");
    let cases = [
        (
            refusal(system.get("ix")),
            r#"get ix: "ix" is not of the form instance.variable"#.to_string(),
        ),
        (
            refusal(system.get("j.x")),
            "get j.x: no instance named 'j' (instances: i, g)".into(),
        ),
        (
            refusal(system.get("i.y")),
            format!("get i.y: instance 'i' ({}) has no variable 'y'", integrator.display()),
        ),
        (
            refusal(system.set("g.u", 1.0)),
            "set g.u: the system sets this input at every step (a connection or a signal drives it)".into(),
        ),
        (
            refusal(system.set("g.y", 1.0)),
            "set g.y: only inputs and parameters can be set (causality output)".into(),
        ),
        (
            refusal(system.set("i.u", f64::NAN)),
            "set i.u: NaN is not a finite number".into(),
        ),
        (
            refusal(system.set("i.u", f64::INFINITY)),
            "set i.u: inf is not a finite number".into(),
        ),
    ];
    for (got, expected) in cases {
        assert_eq!(got, expected);
    }
    system.set("i.x0", 1.0).unwrap(); // any parameter before initialization
    system.initialize().unwrap();
    assert_eq!(
        refusal(system.set("i.x0", 2.0)),
        "set i.x0: a fixed parameter cannot change after initialization (only tunable ones can)"
    );
    assert_eq!(system.get("i.x").unwrap(), 1.0, "the refused set changed nothing");
}

/// The rows `steps` more steps record, from where the system is.
fn rows_of(system: &mut System, steps: u64) -> Vec<(f64, Vec<f64>)> {
    let mut memory = Recording::default();
    system.start(&mut [&mut memory]).unwrap();
    system.advance(steps, &mut [&mut memory]).unwrap();
    let columns = memory.values.clone();
    memory
        .time
        .iter()
        .enumerate()
        .map(|(row, &t)| (t, columns.iter().map(|c| c[row]).collect()))
        .collect()
}

/// The chain with a third instance, h (k = 1), whose input follows a table of the input
/// file (a zigzag, so that no segment extends another): a restored state must bring the
/// table's place back too.
fn chain_with_a_table() -> System {
    let dir = scratch("system-access-table");
    let csv = dir.join("in.csv");
    std::fs::write(&csv, "time,h.u\n0,0\n0.25,1\n0.5,0\n0.75,1\n1,0\n").unwrap();
    let json = CHAIN
        .replace(
            r#"{ "path": "{gain}", "name": "g", "parameters": { "k": 2.0 } }"#,
            r#"{ "path": "{gain}", "name": "g", "parameters": { "k": 2.0 } },
               { "path": "{gain}", "name": "h" }"#,
        )
        .replace(r#""record": ["#, r#""record": ["h.y", "#)
        .replace(
            r#""stop_time""#,
            &format!(r#""input_csv": "{}", "stop_time""#, csv.display()),
        );
    cosim::build(&description(&json), Options::default()).expect("the chain with a table builds")
}

#[test]
fn a_restored_state_repeats_the_same_future() {
    let mut system = chain_with_a_table();
    assert_eq!(system.columns()[0].name, "h.y");
    system.set("i.u", 1.0).unwrap();
    system.initialize().unwrap();
    system.advance(3, &mut []).unwrap();
    let saved = system.save_state().unwrap();
    system.set("i.u", -2.0).unwrap();
    let first = rows_of(&mut system, 4);
    let at_end = (
        system.tick(),
        system.get("i.x").unwrap(),
        system.get("i.steps").unwrap(),
    );
    system.set("i.u", 5.0).unwrap();
    system.advance(2, &mut []).unwrap();
    system.restore_state(saved).unwrap();
    assert_eq!((system.tick(), system.time()), (3, 0.0 + 3.0 * 0.1));
    let euler = (0..3).fold(0.5, |x, _| x + 0.1 * 1.0);
    assert_eq!(system.get("i.x").unwrap(), euler, "the FMU's own state is back");
    system.set("i.u", -2.0).unwrap();
    assert_eq!(rows_of(&mut system, 4), first);
    assert_eq!(
        (
            system.tick(),
            system.get("i.x").unwrap(),
            system.get("i.steps").unwrap()
        ),
        at_end
    );
    // The state stays saved until freed.
    system.restore_state(saved).unwrap();
    assert_eq!(system.tick(), 3);
    system.free_state(saved).unwrap();
    let freed = "restore_state: that state was freed or belongs to another system";
    assert_eq!(refusal(system.restore_state(saved)), freed);
    assert_eq!(refusal(system.free_state(saved)), freed);
    assert_eq!(system.tick(), 3, "the refused restore changed nothing");
}

/// An FMU without `canGetAndSetFMUstate` is never asked for its state: the save is refused
/// before any call, saying which capability is missing.
#[test]
fn a_state_is_not_saved_of_an_fmu_that_cannot_save_it() {
    let json = format!(
        r#"{{ "fmus": [{{ "path": "{}", "name": "m" }}], "stop_time": 1.0, "step_size": 0.1 }}"#,
        misbehaving()
    );
    let mut system = cosim::build(&description(&json), Options::default()).unwrap();
    system.initialize().unwrap();
    assert_eq!(
        refusal(system.save_state()),
        format!(
            "{}: instance 'm': the FMU cannot save its state (canGetAndSetFMUstate is not true)",
            misbehaving()
        )
    );
}

#[test]
fn a_state_is_refused_by_a_system_that_did_not_save_it() {
    let mut saver = chain(Options::default());
    saver.initialize().unwrap();
    let saved = saver.save_state().unwrap();
    let mut other = chain(Options::default());
    other.initialize().unwrap();
    assert_eq!(
        refusal(other.restore_state(saved)),
        "restore_state: that state was freed or belongs to another system"
    );
}

#[test]
fn a_dropped_system_frees_its_saved_states_before_its_instances() {
    let Some(trace) = stderr_of("a_dropped_system_frees_its_saved_states_before_its_instances", || {
        let mut system = chain(tracing_calls());
        system.initialize().unwrap();
        let _kept = system.save_state().unwrap();
        let freed = system.save_state().unwrap();
        system.free_state(freed).unwrap();
        eprintln!("--- dropping the system");
        drop(system);
    }) else {
        return;
    };
    let after_drop: Vec<&str> = trace
        .lines()
        .skip_while(|line| *line != "--- dropping the system")
        .skip(1)
        .filter(|line| line.starts_with('['))
        .collect();
    assert_eq!(
        after_drop,
        [
            "[i] fmi2FreeFMUstate() -> OK",
            "[g] fmi2FreeFMUstate() -> OK",
            "[i] fmi2FreeInstance()",
            "[g] fmi2FreeInstance()",
        ],
        "{trace}"
    );
}

/// A billion base steps get no warning; one more does (`LONG_RUN_STEPS` in cosim).
#[test]
fn the_long_run_warning_starts_beyond_a_billion_steps() {
    let Some(stderr) = stderr_of("the_long_run_warning_starts_beyond_a_billion_steps", || {
        for stop in ["1e9", "1000000001"] {
            eprintln!("--- {stop} steps");
            let json = format!(
                r#"{{ "fmus": [{{ "path": "{{gain}}", "name": "g" }}], "stop_time": {stop}, "step_size": 1 }}"#
            );
            cosim::build(&description(&json), Options::default()).unwrap();
        }
    }) else {
        return;
    };
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("---") || l.contains("WARN"))
        .collect();
    assert_eq!(
        warnings,
        [
            "--- 1e9 steps",
            "--- 1000000001 steps",
            "WARN: 1000000001 base steps of 1 s from t = 0 to 1000000001: this run will take very long (Ctrl-C ends it and keeps the rows)",
        ],
        "{stderr}"
    );
}

/// FMU logging is on for every instance with the global option (`--fmu-logging`), and for
/// an instance whose description entry asks for it without: instantiated with `loggingOn`,
/// then every category switched on (`fmi2SetDebugLogging` with none named).
#[test]
fn fmu_logging_is_on_for_every_instance_or_for_the_one_that_asks() {
    let Some(trace) = stderr_of("fmu_logging_is_on_for_every_instance_or_for_the_one_that_asks", || {
        eprintln!("--- every instance");
        chain(Options {
            fmu_logging: true,
            ..tracing_calls()
        });
        eprintln!("--- g asks");
        let asking = CHAIN.replace(r#""name": "g","#, r#""name": "g", "logging": true,"#);
        cosim::build(&description(&asking), tracing_calls()).unwrap();
    }) else {
        return;
    };
    let instantiations: Vec<&str> = trace
        .lines()
        .filter(|l| l.starts_with("---") || l.contains("fmi2Instantiate") || l.contains("fmi2SetDebugLogging"))
        .collect();
    let call = |name: &str, on: bool| {
        format!("[{name}] fmi2Instantiate(instanceName=\"{name}\", fmuType=fmi2CoSimulation, loggingOn={on}) -> OK")
    };
    let every_category = |name: &str| format!("[{name}] fmi2SetDebugLogging(loggingOn=true, categories=[]) -> OK");
    assert_eq!(
        instantiations,
        [
            "--- every instance".to_string(),
            call("i", true),
            every_category("i"),
            call("g", true),
            every_category("g"),
            "--- g asks".to_string(),
            call("i", false),
            call("g", true),
            every_category("g"),
        ],
        "{trace}"
    );
}
