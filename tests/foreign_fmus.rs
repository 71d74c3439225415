//! What the master does with FMUs it did not write (docs/master.md, "FMUs from other
//! tools"): the test FMU `Feedthrough` behaves as the Reference-FMUs' Feedthrough and
//! Stair do (typed inputs and outputs, a request to stop), and every case that fmpy can run
//! is compared with `fmpy.simulate_fmu` bit for bit.

use packed_fmu_tests::cross_tool::{run as run_command, script};
use packed_fmu_tests::master::*;
use packed_fmu_tests::{Scratch, scratch};
use std::path::Path;

fn feedthrough() -> String {
    fmu("test/Feedthrough.fmu")
}

/// `cosim simulate Feedthrough.fmu ARGS` in a fresh folder with `input` as in.csv.
fn simulate(name: &str, input: Option<&str>, args: &[&str]) -> (Outcome, Scratch) {
    let dir = scratch(&format!("{name}-input"));
    let csv = dir.join("in.csv");
    let mut all = vec!["simulate".to_string(), feedthrough()];
    if let Some(text) = input {
        std::fs::write(&csv, text).unwrap();
        all.extend(["--input".to_string(), csv.display().to_string()]);
    }
    all.extend(args.iter().map(|a| a.to_string()));
    let all: Vec<&str> = all.iter().map(String::as_str).collect();
    (cosim_in_fresh_tmpdir(name, &all), dir)
}

/// The same FMU, input and times under `fmpy.simulate_fmu` (scripts/fmu_alone.py).
fn fmpy_csv(dir: &Path, input: Option<&str>, args: &[&str]) -> String {
    let out = dir.join("fmpy.csv");
    let mut command = script("fmu_alone.py");
    command.arg(feedthrough());
    if input.is_some() {
        command.arg("--input").arg(dir.join("in.csv"));
    }
    run_command(command.args(args).arg("--output").arg(&out));
    std::fs::read_to_string(out).unwrap()
}

/// A column of a results CSV as the text of each row.
fn column(csv: &str, name: &str) -> Vec<String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no {name} in {header:?}"));
    lines.map(|l| l.split(',').nth(at).unwrap().to_string()).collect()
}

#[test]
fn an_fmu_that_asks_to_stop_ends_the_run_at_its_last_time_as_in_fmpy() {
    let args = ["--stop", "1", "--step", "0.1", "--param", "stop_at=0.5"];
    let (outcome, dir) = simulate("stop-request", None, &args);
    assert_eq!(outcome.code, Some(0), "{}", outcome.stderr);
    assert_eq!(
        outcome.stderr.lines().take(2).collect::<Vec<_>>(),
        [
            "[Feedthrough] WARN: fmi2DoStep: stop_at 0.5 reached at t = 0.5",
            "WARN: instance 'Feedthrough' asked to stop at t = 0.5 (fmi2Discard with fmi2Terminated): the run ends there"
        ]
    );
    assert_eq!(
        row_times(&outcome.csv),
        ["0.0", "0.1", "0.2", "0.30000000000000004", "0.4", "0.5"]
    );
    // fmpy adds up its times (0.30000000000000004); the rows and the last time are the same.
    let fmpy = fmpy_csv(&dir, None, &args);
    assert_eq!(row_times(&fmpy).len(), 6);
    assert_eq!(row_times(&fmpy).last().unwrap(), "0.5");
}

#[test]
fn a_system_ends_where_one_instance_asks_to_stop() {
    let json = format!(
        r#"{{ "fmus": [
              {{ "path": "{0}", "name": "a", "parameters": {{ "stop_at": 0.3 }} }},
              {{ "path": "{0}", "name": "b" }} ],
            "connections": ["a.real_out -> b.real_in"],
            "signals": [{{ "to": "a.real_in", "kind": "ramp", "slope": 1 }}],
            "stop_time": 1, "step_size": 0.1, "algorithm": "jacobi" }}"#,
        feedthrough()
    );
    let (system, memory) = run(&json);
    assert_eq!(
        memory.time.last(),
        Some(&0.30000000000000004),
        "t = 0.2 + 0.1, the FMU's own sum"
    );
    assert_eq!(memory.time.len(), 4);
    assert!(system.at_stop_time(), "nothing is left to step");
}

#[test]
fn discrete_inputs_are_held_and_continuous_ones_interpolated_as_in_fmpy() {
    let input = "time,real_in,discrete_in,integer_in\n0,0,0,0\n1,1,1,1\n";
    let args = ["--stop", "1", "--step", "0.25"];
    let (outcome, dir) = simulate("discrete-held", Some(input), &args);
    assert_eq!(outcome.code, Some(0), "{}", outcome.stderr);
    // y(t+h) = u(t): the interpolated 0.25 steps show one step late; the held ones not at all.
    assert_eq!(column(&outcome.csv, "real_out"), ["0.0", "0.0", "0.25", "0.5", "0.75"]);
    assert_eq!(column(&outcome.csv, "discrete_out"), ["0.0"; 5]);
    assert_eq!(column(&outcome.csv, "integer_out"), ["0"; 5]);
    let fmpy = fmpy_csv(&dir, Some(input), &args);
    for name in ["real_out", "discrete_out"] {
        assert_eq!(column(&fmpy, name), column(&outcome.csv, name), "{name} as fmpy has it");
    }
}

#[test]
fn values_that_are_no_members_of_an_input_type_are_refused_with_file_line_and_column() {
    let cases = [
        ("integer_in", "1.5", "an Integer variable needs a whole number"),
        (
            "integer_in",
            "2147483648",
            "2147483648 is outside the range of an Integer variable (-2147483648 to 2147483647)",
        ),
        ("boolean_in", "2", "a Boolean variable needs true or false"),
        (
            "choice_in",
            "4",
            "4 is not an item of Choice (items: one (1), two (2), three (3))",
        ),
    ];
    for (input, value, why) in cases {
        let text = format!("time,{input}\n0,1\n# a comment line\n0.5,{value}\n");
        let (outcome, dir) = simulate("no-member", Some(&text), &[]);
        assert_eq!(outcome.code, Some(1), "{}", outcome.stderr);
        assert_eq!(
            outcome.stderr.trim_end(),
            format!(
                "cosim: error: {}: line 4, column {input}: {why}",
                dir.join("in.csv").display()
            )
        );
    }
}

#[test]
fn a_ramp_into_an_integer_input_is_refused() {
    let json = format!(
        r#"{{ "fmus": [{{ "path": "{}", "name": "a" }}],
            "signals": [{{ "to": "a.integer_in", "kind": "ramp", "slope": 1 }}],
            "stop_time": 1, "step_size": 0.1 }}"#,
        feedthrough()
    );
    assert_eq!(
        error_of(&json),
        "signal into a.integer_in: a ramp takes values between whole numbers: only a Real input can follow it"
    );
    let stepped = json.replace(
        r#""kind": "ramp", "slope": 1"#,
        r#""kind": "step", "time": 0.5, "after": 2.5"#,
    );
    assert_eq!(
        error_of(&stepped),
        "signal into a.integer_in: an Integer variable needs a whole number"
    );
}

#[test]
fn a_consumer_declared_before_its_producer_starts_from_the_producers_initial_output() {
    for algorithm in [r#""jacobi""#, r#""gauss-seidel", "order": ["b", "a"]"#] {
        let json = format!(
            r#"{{ "fmus": [
                  {{ "path": "{0}", "name": "b" }},
                  {{ "path": "{0}", "name": "a", "start": {{ "real_in": 2.5, "choice_in": "three" }} }} ],
                "connections": ["a.real_out -> b.real_in", "a.choice_out -> b.choice_in"],
                "record": ["b.real_out", "b.choice_out"],
                "stop_time": 0.2, "step_size": 0.1, "algorithm": {algorithm} }}"#,
            feedthrough()
        );
        let Ok((_, memory)) = try_run(&json) else {
            panic!("{algorithm}: {}", error_of(&json));
        };
        assert_eq!(memory.series("b.real_out").unwrap(), [2.5; 3], "{algorithm}");
        assert_eq!(memory.series("b.choice_out").unwrap(), [3.0; 3], "{algorithm}");
    }
}

#[test]
fn an_input_file_that_leaves_inputs_out_or_jumps_between_points_is_warned_about() {
    let input = "time,real_in\n0,0\n0.505,0\n0.505,1\n1,1\n";
    let (outcome, dir) = simulate("warned", Some(input), &["--stop", "1", "--step", "0.01"]);
    assert_eq!(outcome.code, Some(0), "{}", outcome.stderr);
    let csv = dir.join("in.csv").display().to_string();
    assert_eq!(
        outcome.stderr.lines().take(2).collect::<Vec<_>>(),
        [
            format!(
                "WARN: input file {csv}: no column for inputs discrete_in, integer_in, boolean_in, choice_in of 'Feedthrough': they keep their start values"
            ),
            format!(
                "WARN: {csv} column Feedthrough.real_in: the value jumps at t = 0.505, between the communication points 0.5 and 0.51 of instance 'Feedthrough': it takes effect at 0.51 (docs/master.md, \"FMUs from other tools\")"
            ),
        ]
    );
}

#[test]
fn an_fmi_1_0_fmu_is_refused_as_such() {
    let dir = scratch("fmi1");
    let fmu = dir.join("old.fmu");
    let xml = r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="1.0" modelName="old" modelIdentifier="old" guid="g">
        <ModelVariables><ScalarVariable name="time" valueReference="0" causality="internal"><Real/></ScalarVariable></ModelVariables>
        </fmiModelDescription>"#;
    system_description::test_models::write_zip(&fmu, &[("modelDescription.xml", xml.as_bytes())]);
    let (ok, _, stderr) = run_cosim(&["info", &fmu.display().to_string()], &dir);
    assert!(!ok);
    assert_eq!(
        stderr.trim_end(),
        format!(
            "cosim: error: {}: FMI version 1.0 is not supported (only FMI 2.0 and 3.0)",
            fmu.display()
        )
    );
}
