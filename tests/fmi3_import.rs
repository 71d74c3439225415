//! The master imports FMI 3.0 Co-Simulation FMUs as it imports FMI 2.0 ones. The FMI 3.0
//! builds of the robot (`target/fmu/fmi3/`, from `cargo xtask package`) are the same
//! models behind another export layer, so every run here must equal the FMI 2.0 run bit
//! for bit: the pair, a system that mixes the versions, the SSP, and the hardware effects
//! whose parameters are Enumerations (FMI 3.0 exchanges them through fmi3Get/SetInt64)
//! and Booleans (C `bool` in FMI 3.0).

use packed_fmu_tests::master::*;
use packed_fmu_tests::scratch;
use std::path::Path;

const FMI2_PLANT: &str = "BalancingRobot.fmu";
const FMI2_CONTROLLER: &str = "PDController.fmu";
const FMI3_PLANT: &str = "fmi3/BalancingRobot.fmu";
const FMI3_CONTROLLER: &str = "fmi3/PDController.fmu";

/// `systems/robot.json` with these FMUs, written into `dir`.
fn robot_system(dir: &Path, plant: &str, controller: &str) -> String {
    let text = std::fs::read_to_string(root().join("systems/robot.json")).unwrap();
    let text = text
        .replace("../target/fmu/BalancingRobot.fmu", &fmu(plant))
        .replace("../target/fmu/PDController.fmu", &fmu(controller));
    assert!(text.contains(&fmu(plant)) && text.contains(&fmu(controller)), "{text}");
    let path = dir.join(format!(
        "{}-{}.json",
        plant.replace('/', "_"),
        controller.replace('/', "_")
    ));
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// The file at `path` with `from` replaced by `to`, which must change it.
fn rewrite(path: &str, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    let rewritten = text.replace(from, to);
    assert_ne!(rewritten, text, "{path} holds no {from}");
    std::fs::write(path, rewritten).unwrap();
}

/// `cosim run` of the robot with these FMUs and `args` after its output, which must
/// succeed: the CSV and what it wrote on stderr.
fn run_robot_output(name: &str, plant: &str, controller: &str, args: &[&str]) -> (String, String) {
    let dir = scratch(name);
    let system = robot_system(&dir, plant, controller);
    let csv = dir.join("results.csv");
    let args = [&["run", &system, "-o", csv.to_str().unwrap(), "--no-plot"][..], args].concat();
    let (ok, _, stderr) = run_cosim(&args, &root());
    assert!(ok, "{plant} + {controller}: {stderr}");
    (std::fs::read_to_string(&csv).unwrap(), stderr)
}

/// The CSV of `cosim run` of the robot with these FMUs for 3 s and extra arguments.
fn run_robot(name: &str, plant: &str, controller: &str, extra: &[&str]) -> String {
    run_robot_output(name, plant, controller, &[&["--stop", "3"][..], extra].concat()).0
}

#[test]
fn the_fmi3_pair_runs_bit_for_bit_as_the_fmi2_pair() {
    let fmi2 = run_robot("fmi2-pair", FMI2_PLANT, FMI2_CONTROLLER, &[]);
    let fmi3 = run_robot("fmi3-pair", FMI3_PLANT, FMI3_CONTROLLER, &[]);
    assert_eq!(fmi2.lines().count(), 3002);
    assert!(fmi2 == fmi3, "the FMI 3.0 pair's CSV differs from the FMI 2.0 pair's");
}

#[test]
fn a_system_may_mix_the_versions() {
    let fmi2 = run_robot("mixed-reference", FMI2_PLANT, FMI2_CONTROLLER, &[]);
    for (plant, controller) in [(FMI3_PLANT, FMI2_CONTROLLER), (FMI2_PLANT, FMI3_CONTROLLER)] {
        let mixed = run_robot("mixed", plant, controller, &[]);
        assert!(mixed == fmi2, "{plant} + {controller} differs from the FMI 2.0 pair");
    }
}

#[test]
fn enumeration_and_boolean_parameters_cross_as_fmi3_types() {
    // vex-hardware.json sets three Enumerations; the Boolean is the plant's motor_coast.
    let extra = [
        "--params",
        "systems/params/vex-hardware.json",
        "--param",
        "plant.motor_coast=true",
    ];
    let fmi2 = run_robot("hardware-fmi2", FMI2_PLANT, FMI2_CONTROLLER, &extra);
    let fmi3 = run_robot("hardware-fmi3", FMI3_PLANT, FMI3_CONTROLLER, &extra);
    let default = run_robot("hardware-default", FMI2_PLANT, FMI2_CONTROLLER, &[]);
    assert!(fmi2 != default, "the parameters change the run");
    assert!(
        fmi2 == fmi3,
        "with Enumeration and Boolean parameters, FMI 3.0 differs from FMI 2.0"
    );
}

#[test]
fn the_call_log_names_the_fmi3_functions_and_their_arguments() {
    let args = [
        "--stop",
        "0.002",
        "--log-fmi-calls",
        "--param",
        "plant.motor_curve=table",
    ];
    let (_, stderr) = run_robot_output("fmi3-calls", FMI3_PLANT, FMI2_CONTROLLER, &args);
    for expected in [
        "[plant] fmi3InstantiateCoSimulation(instanceName=\"plant\", loggingOn=false) -> OK",
        "[plant] fmi3EnterInitializationMode(toleranceDefined=false, startTime=0.0, stopTimeDefined=true, stopTime=0.002) -> OK",
        "[plant] fmi3DoStep(currentCommunicationPoint=0.0, communicationStepSize=0.001, noSetFMUStatePriorToCurrentPoint=true) (terminateSimulation=false, lastSuccessfulTime=0.001) -> OK",
        "[plant] fmi3SetInt64(vr=",
        "[plant] fmi3GetFloat64(vr=",
        "[plant] fmi3GetInt32(vr=",
        "[plant] fmi3FreeInstance()",
        "[controller] fmi2Instantiate(instanceName=\"controller\", fmuType=fmi2CoSimulation, loggingOn=false) -> OK",
        "[controller] fmi2SetupExperiment(",
    ] {
        assert!(stderr.contains(expected), "no '{expected}' in\n{stderr}");
    }
    assert!(!stderr.contains("[plant] fmi2"), "{stderr}");
}

#[test]
fn info_names_the_version_and_the_platform() {
    let (ok, text, err) = run_cosim(&["info", &fmu(FMI3_PLANT)], &root());
    assert!(ok, "{err}");
    assert!(text.contains("  FMI Version     3.0\n"), "{text}");
    assert!(text.contains("  Platforms       x86_64-linux\n"), "{text}");
    let (ok, fmi2, err) = run_cosim(&["info", &fmu(FMI2_PLANT)], &root());
    assert!(ok, "{err}");
    // The same variables in the same words, with FMI 3.0's type names and its
    // independent variable (FMI 3.0 requires one, FMI 2.0 does not).
    let variables = |text: &str| text.split_once("\nVariables").unwrap().1.to_string();
    let fmi3_as_fmi2 = variables(&text)
        .lines()
        .filter(|line| !line.trim_start().starts_with("time "))
        .map(|line| {
            line.replacen(" Float64 ", " Real    ", 1)
                .replacen(" Int32   ", " Integer ", 1)
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        text.contains("  theta                    output      Float64"),
        "{text}"
    );
    assert!(
        text.contains("  time                     independent Float64"),
        "{text}"
    );
    assert_eq!(fmi3_as_fmi2 + "\n", variables(&fmi2));
}

#[test]
fn the_ssp_of_the_fmi3_pair_runs_as_the_fmi2_ssp() {
    let dir = scratch("fmi3-ssp");
    let run = |ssp: &str, name: &str| {
        let csv = dir.join(name);
        let args = ["run", ssp, "-o", csv.to_str().unwrap(), "--no-plot", "--stop", "2"];
        let (ok, _, stderr) = run_cosim(&args, &root());
        assert!(ok, "{ssp}: {stderr}");
        std::fs::read_to_string(csv).unwrap()
    };
    let fmi2 = run(&fmu("BalancingRobotSystem.ssp"), "fmi2.csv");
    let fmi3 = run(&fmu("fmi3/BalancingRobotSystem.ssp"), "fmi3.csv");
    assert_eq!(fmi2.lines().count(), 2002);
    assert!(fmi2 == fmi3, "the FMI 3.0 SSP's run differs from the FMI 2.0 SSP's");
}

/// FMI 3.0's `terminateSimulation` ends the run where FMI 2.0's discard with
/// `fmi2Terminated` does: the Feedthrough test FMU asks to stop at `stop_at`, in both builds.
#[test]
fn an_fmi3_request_to_stop_ends_the_run_as_the_fmi2_one_does() {
    let run = |relative: &str| {
        let args = [
            "simulate",
            &fmu(relative),
            "--stop",
            "1",
            "--step",
            "0.1",
            "--param",
            "stop_at=0.5",
        ];
        let outcome = cosim_in_fresh_tmpdir(&relative.replace('/', "-"), &args);
        assert_eq!(outcome.code, Some(0), "{relative}: {}", outcome.stderr);
        assert!(outcome.left_behind.is_empty(), "{:?}", outcome.left_behind);
        outcome
    };
    let (fmi2, fmi3) = (run("test/Feedthrough.fmu"), run("fmi3/test/Feedthrough.fmu"));
    assert_eq!(
        row_times(&fmi3.csv),
        ["0.0", "0.1", "0.2", "0.30000000000000004", "0.4", "0.5"]
    );
    assert!(fmi2.csv == fmi3.csv, "FMI 2.0:\n{}\nFMI 3.0:\n{}", fmi2.csv, fmi3.csv);
    assert!(
        fmi3.stderr.contains(
            "WARN: instance 'Feedthrough' asked to stop at t = 0.5 (fmi3DoStep's terminateSimulation): the run ends there"
        ),
        "{}",
        fmi3.stderr
    );
}

/// Two Gains chained by every wire type (Float64, Int32, Boolean) with a signal in front:
/// the FMI 3.0 build and the FMI 2.0 build give the same rows.
#[test]
fn every_wire_type_crosses_between_fmi3_instances_as_between_fmi2_ones() {
    let run = |gain: &str| {
        let json = format!(
            r#"{{ "fmus": [
                  {{ "path": "{0}", "name": "a", "parameters": {{ "k": 2.5 }}, "start": {{ "ni": 7, "bi": true }} }},
                  {{ "path": "{0}", "name": "b", "parameters": {{ "k": -1 }} }} ],
                "connections": ["a.y -> b.u", "a.no -> b.ni", "a.bo -> b.bi"],
                "signals": [{{ "to": "a.u", "kind": "ramp", "slope": 1 }}],
                "stop_time": 0.5, "step_size": 0.1, "algorithm": "jacobi" }}"#,
            fmu(gain)
        );
        let (_, memory) = run(&json);
        memory
    };
    let (fmi2, fmi3) = (run("test/Gain.fmu"), run("fmi3/test/Gain.fmu"));
    assert_eq!(fmi2.time.len(), 6);
    let csv = |recording: &cosim::Recording| {
        let mut bytes = Vec::new();
        recording.write_csv(&mut bytes, false).unwrap();
        String::from_utf8(bytes).unwrap()
    };
    assert!(
        csv(&fmi2) == csv(&fmi3),
        "FMI 2.0:\n{}\nFMI 3.0:\n{}",
        csv(&fmi2),
        csv(&fmi3)
    );
    let last = |name: &str| *fmi3.series(name).unwrap().last().unwrap();
    assert_eq!(
        (last("b.no"), last("b.bo")),
        (7.0, 1.0),
        "Int32 and Boolean went through"
    );
}

/// An Enumeration connected beside an Integer between two FMI 3.0 Feedthroughs: the
/// stepping loop's Integer calls hold an Enumeration, so they go value by value, the
/// Enumeration through fmi3Get/SetInt64 and the Integer through fmi3Get/SetInt32; the rows
/// are the FMI 2.0 build's.
#[test]
fn a_connected_enumeration_crosses_between_fmi3_instances_through_int64() {
    let dir = scratch("fmi3-enumeration");
    let run = |feedthrough: &str| {
        let json = format!(
            r#"{{ "fmus": [
                  {{ "path": "{0}", "name": "a", "start": {{ "choice_in": "three", "integer_in": 5 }} }},
                  {{ "path": "{0}", "name": "b" }} ],
                "connections": ["a.choice_out -> b.choice_in", "a.integer_out -> b.integer_in"],
                "record": ["b.choice_out", "b.integer_out"],
                "stop_time": 0.3, "step_size": 0.1, "algorithm": "gauss-seidel" }}"#,
            fmu(feedthrough)
        );
        let name = feedthrough.replace('/', "_");
        let (system, csv) = (dir.join(format!("{name}.json")), dir.join(format!("{name}.csv")));
        std::fs::write(&system, json).unwrap();
        let args = [
            "run",
            system.to_str().unwrap(),
            "-o",
            csv.to_str().unwrap(),
            "--no-plot",
            "--log-fmi-calls",
        ];
        let (ok, _, stderr) = run_cosim(&args, &root());
        assert!(ok, "{feedthrough}: {stderr}");
        (std::fs::read_to_string(csv).unwrap(), stderr)
    };
    let ((fmi2, _), (fmi3, calls)) = (run("test/Feedthrough.fmu"), run("fmi3/test/Feedthrough.fmu"));
    assert!(fmi2 == fmi3, "FMI 2.0:\n{fmi2}\nFMI 3.0:\n{fmi3}");
    assert!(fmi3.lines().last().unwrap().ends_with(",3,5"), "{fmi3}");
    for call in [
        "[b] fmi3SetInt64(vr=[",
        "[b] fmi3SetInt32(vr=[",
        "[a] fmi3GetInt64(vr=[",
        "[a] fmi3GetInt32(vr=[",
    ] {
        assert!(calls.contains(call), "no {call} in:\n{calls}");
    }
}

/// A variable of a type the master does not exchange is named, with the reason, when a
/// system refers to it: here a Float32 output added to the FMI 3.0 Gain's description.
#[test]
fn an_fmi3_variable_of_another_type_is_refused_by_name() {
    let dir = scratch("fmi3-float32");
    let path = dir.join("Gain32.fmu");
    write_edited_description(Path::new(&fmu("fmi3/test/Gain.fmu")), &path, |xml| {
        xml.replace(
            "  </ModelVariables>",
            r#"    <Float32 name="f32" valueReference="99" causality="output" variability="continuous"/>
  </ModelVariables>"#,
        )
    });
    let json = format!(
        r#"{{ "fmus": [{{ "path": "{0}", "name": "a" }}, {{ "path": "{0}", "name": "b" }}],
            "connections": ["a.f32 -> b.u"], "stop_time": 0.1, "step_size": 0.1 }}"#,
        path.display()
    );
    let error = error_of(&json);
    assert!(
        error.ends_with(&format!(
            "instance 'a' ({}) has variable 'f32', a Float32 variable, which cosim does not support (it exchanges scalar Float64, Int32, Boolean and Enumeration variables)",
            path.display()
        )),
        "{error}"
    );
}

const FMI3_CLOCKED_CONTROLLER: &str = "fmi3/clocked/PDController.fmu";

/// The clocked controller (its sample an FMI 3.0 input clock, run by the master in Event
/// Mode at the ends of the steps that reach its ticks) gives the plain controller's run
/// bit for bit whenever its period is a whole number of steps: under both algorithms, with
/// a period of one and of four steps, and beside the FMI 2.0 plant too.
#[test]
fn the_clocked_controller_runs_bit_for_bit_as_the_plain_one() {
    let mut runs = Vec::new();
    for algorithm in ["gauss-seidel", "jacobi"] {
        for period in ["0.001", "0.004"] {
            let parameter = format!("controller.sample_period={period}");
            let extra = ["--algorithm", algorithm, "--param", &parameter];
            let plain = run_robot("plain-controller", FMI3_PLANT, FMI3_CONTROLLER, &extra);
            let clocked = run_robot("clocked-controller", FMI3_PLANT, FMI3_CLOCKED_CONTROLLER, &extra);
            assert!(
                clocked == plain,
                "{algorithm}, sample_period {period}: the clocked controller differs from the plain one"
            );
            runs.push(plain);
        }
    }
    assert!(
        runs[0] != runs[1] && runs[0] != runs[2],
        "the period and the algorithm change the run"
    );
    let mixed = run_robot("clocked-mixed", FMI2_PLANT, FMI3_CLOCKED_CONTROLLER, &[]);
    assert!(
        mixed == runs[0],
        "beside the FMI 2.0 plant the clocked controller differs"
    );
}

/// A tick between communication points cannot be run at the end of a step: refused by
/// name before the first step, with the times.
#[test]
fn a_clock_that_ticks_between_communication_points_is_refused() {
    let dir = scratch("clock-off-grid");
    let system = robot_system(&dir, FMI3_PLANT, FMI3_CLOCKED_CONTROLLER);
    // Half a step off, and a ten-thousandth of one (beyond the 1e-9 relative of rounding).
    for period in ["0.0015", "0.0020001"] {
        let parameter = format!("controller.sample_period={period}");
        let args = ["run", &system, "--no-plot", "--stop", "0.1", "--param", &parameter];
        let (ok, _, stderr) = run_cosim(&args, &root());
        assert!(!ok);
        let refusal = format!(
            "instance 'controller': clock 'sample' ticks every {period} s from {period} s after the start, not on the instance's communication points (every 0.001 s): choose a step that divides its interval and shift"
        );
        assert!(stderr.contains(&refusal), "{stderr}");
    }
}

/// An instance that steps every second base step ticks on its own communication points:
/// its clock's interval of two of its steps is four base steps, as the plain controller's
/// sample at the same step multiple.
#[test]
fn a_clocked_instance_with_a_step_multiple_runs_as_the_plain_one() {
    let mut runs = Vec::new();
    for controller in [FMI3_CONTROLLER, FMI3_CLOCKED_CONTROLLER] {
        let dir = scratch("clock-multiple");
        let system = robot_system(&dir, FMI3_PLANT, controller);
        rewrite(
            &system,
            r#""name": "controller" }"#,
            r#""name": "controller", "step_multiple": 2 }"#,
        );
        let csv = dir.join("results.csv");
        let args = ["run", &system, "-o", csv.to_str().unwrap(), "--no-plot", "--stop", "1"];
        let extra = ["--param", "controller.sample_period=0.004"];
        let (ok, _, stderr) = run_cosim(&[&args[..], &extra[..]].concat(), &root());
        assert!(ok, "{controller}: {stderr}");
        runs.push(std::fs::read_to_string(&csv).unwrap());
    }
    assert!(
        runs[0] == runs[1],
        "at step_multiple 2 the clocked controller differs from the plain one"
    );
}

/// The clocked controller (the binary as packed) with its model description edited, as
/// `dir/<file>`.
fn edited_clocked_controller(dir: &Path, file: &str, edit: impl FnOnce(&str) -> String) -> String {
    let path = dir.join(file);
    write_edited_description(&packed_fmu_tests::packed_path(FMI3_CLOCKED_CONTROLLER), &path, edit);
    path.display().to_string()
}

/// The clocked controller with the `clocks` attribute taken off the variable `name`.
fn clocked_controller_with_unclocked(dir: &Path, name: &str) -> String {
    edited_clocked_controller(dir, &format!("unclocked-{name}.fmu"), |text| {
        let line = text.lines().find(|l| l.contains(&format!(r#"name="{name}""#))).unwrap();
        text.replace(line, &line.replace(r#" clocks="1000001""#, ""))
    })
}

/// A clock whose interval rounds to no step at all (here one the description declares,
/// 1e-13 s) would tick once and never again: refused as off the grid.
#[test]
fn a_clock_of_less_than_one_step_is_refused() {
    let dir = scratch("tiny-clock");
    let controller = edited_clocked_controller(&dir, "tiny.fmu", |text| {
        text.replace(
            r#"intervalVariability="fixed"/>"#,
            r#"intervalVariability="constant" intervalDecimal="1e-13"/>"#,
        )
    });
    let system = robot_system(&dir, FMI3_PLANT, FMI3_CLOCKED_CONTROLLER);
    rewrite(&system, &fmu(FMI3_CLOCKED_CONTROLLER), &controller);
    let (ok, _, stderr) = run_cosim(&["run", &system, "--no-plot", "--stop", "0.01"], &root());
    assert!(!ok);
    let refusal = "instance 'controller': clock 'sample' ticks every 0.0000000000001 s from 0 s after the start, not on the instance's communication points (every 0.001 s)";
    assert!(stderr.contains(refusal), "{stderr}");
}

/// Every input and output of a clocked instance that the system exchanges must be clocked;
/// one it neither connects nor records may be left unclocked.
#[test]
fn an_exchanged_variable_the_clock_does_not_clock_is_refused_by_name() {
    let dir = scratch("unclocked");
    let build = |unclocked: &str| {
        let json = format!(
            r#"{{ "fmus": [
                {{ "path": "{}", "name": "plant" }},
                {{ "path": "{}", "name": "controller" }}
            ],
            "connections": ["plant -> controller", "controller.motor_command -> plant.motor_command"],
            "record": ["controller.tilt"], "stop_time": 0.01, "step_size": 0.001 }}"#,
            fmu(FMI3_PLANT),
            clocked_controller_with_unclocked(&dir, unclocked)
        );
        cosim::build(&description(&json), cosim::Options::default()).map(|_| ())
    };
    build("tilt_rate").expect("an output that nothing reads may be unclocked");
    let tail = "is not clocked by clock 'sample': cosim exchanges a clocked FMU's inputs and outputs at its clock's ticks only";
    for (unclocked, what) in [("tilt", "output"), ("ir_front_left", "input")] {
        let error = build(unclocked).unwrap_err().to_string();
        assert_eq!(error, format!("instance 'controller': {what} '{unclocked}' {tail}"));
    }
}

/// The calls of a clocked instance: Event Mode only for it, the clock's timing asked in
/// Initialization Mode, no input set between ticks, and at a tick the standard's sequence.
#[test]
fn the_call_log_shows_the_clocked_controllers_ticks() {
    let args = [
        "--stop",
        "0.003",
        "--log-fmi-calls",
        "--param",
        "controller.sample_period=0.002",
    ];
    let (_, stderr) = run_robot_output("clocked-calls", FMI3_PLANT, FMI3_CLOCKED_CONTROLLER, &args);
    let calls: Vec<&str> = stderr
        .lines()
        .filter(|line| line.starts_with("[controller]"))
        .map(|line| line.split('(').next().unwrap_or(line))
        .filter(|call| !call.contains("Get") && !call.contains("Set"))
        .collect();
    let expected = [
        "fmi3InstantiateCoSimulation",
        "fmi3EnterInitializationMode",
        "fmi3ExitInitializationMode",
        "fmi3UpdateDiscreteStates",
        "fmi3EnterStepMode",
        "fmi3DoStep",
        "fmi3DoStep",
        "fmi3EnterEventMode",
        "fmi3UpdateDiscreteStates",
        "fmi3EnterStepMode",
        "fmi3DoStep",
        "fmi3Terminate",
        "fmi3FreeInstance",
    ]
    .map(|call| format!("[controller] {call}"));
    assert_eq!(calls, expected, "{stderr}");
    let tick = stderr
        .lines()
        .skip_while(|line| !line.starts_with("[controller] fmi3EnterEventMode"))
        .take_while(|line| !line.starts_with("[controller] fmi3EnterStepMode"))
        .map(|line| line.split('(').next().unwrap_or(line))
        .collect::<Vec<_>>();
    // The connected inputs are the plant's Int32 readings; the outputs Float64 and Boolean.
    let sequence = [
        "fmi3EnterEventMode",
        "fmi3SetClock",
        "fmi3SetInt32",
        "fmi3UpdateDiscreteStates",
        "fmi3GetFloat64",
        "fmi3GetBoolean",
    ]
    .map(|call| format!("[controller] {call}"));
    assert_eq!(tick, sequence);
    assert!(stderr.contains("[controller] fmi3GetIntervalDecimal(vr=[1000001]) -> OK"));
    assert!(stderr.contains("[controller] fmi3GetShiftDecimal(vr=[1000001]) -> OK"));
    assert!(!stderr.contains("[plant] fmi3EnterEventMode"), "the plant has no clock");
}

#[test]
fn info_lists_the_clock() {
    let (ok, text, err) = run_cosim(&["info", &fmu(FMI3_CLOCKED_CONTROLLER)], &root());
    assert!(ok, "{err}");
    assert!(
        text.contains(
            "Clocks\n\n  sample (value reference 1000001): input fixed, interval given in Initialization Mode, shift given in Initialization Mode, clocks 23 variables"
        ),
        "{text}"
    );
}

/// An FMI 3.0 FMU's Integer outputs (the plant's IR counts and encoder ticks) are read in
/// one fmi3GetInt32 call, as FMI 2.0's are: only a call that holds an Enumeration goes
/// value by value, through fmi3GetInt64.
#[test]
fn integer_outputs_without_enumerations_are_read_in_one_call() {
    let plant = fmu("fmi3/BalancingRobot.fmu");
    let outcome = cosim_in_fresh_tmpdir(
        "fmi3-integers",
        &[
            "--log-fmi-calls",
            "simulate",
            &plant,
            "--stop",
            "0.002",
            "--step",
            "0.001",
        ],
    );
    assert_eq!(outcome.code, Some(0), "{}", outcome.stderr);
    let references: Vec<&str> = (outcome.stderr.lines())
        .filter_map(|line| line.split_once("fmi3GetInt32(vr=[")?.1.split_once(']'))
        .map(|(references, _)| references)
        .collect();
    // Read in the initial exchange's two passes (the second finds nothing changed), after
    // leaving Initialization Mode, and after each of the two steps.
    assert_eq!(references.len(), 5, "{}", outcome.stderr);
    assert!(references.iter().all(|r| r.split(", ").count() == 9), "{references:?}");
}
