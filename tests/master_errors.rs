//! Every bad input gives an error that names the culprit; no panics.

use cosim::system_description::{Base, SystemDescription};
use cosim::{CsvRecorder, Observer, Options};
use packed_fmu_tests::master::*;
use packed_fmu_tests::scratch;
use std::path::Path;
use system_description::test_models::write_zip;

fn one_gain(extra_fmu: &str, extra: &str) -> String {
    format!(
        r#"{{ "fmus": [{{ "path": "{{gain}}", "name": "g" {extra_fmu} }}, {{ "path": "{{gain}}", "name": "h" }}],
             "stop_time": 1.0, "step_size": 0.1 {extra} }}"#
    )
}

fn gain_model_description() -> String {
    let mut archive = zip::ZipArchive::new(std::fs::File::open(gain()).unwrap()).unwrap();
    let mut text = String::new();
    std::io::Read::read_to_string(&mut archive.by_name("modelDescription.xml").unwrap(), &mut text).unwrap();
    text
}

fn open_error(path: &Path) -> String {
    cosim::fmu::Fmu::open(path)
        .err()
        .expect("expected an error")
        .to_string()
}

#[test]
fn missing_fmu_is_named_and_the_command_line_says_how_to_make_it() {
    let system =
        r#"{ "fmus": [{ "path": "target/fmu/BalancingRobotX.fmu", "name": "p" }], "stop_time": 1, "step_size": 0.1 }"#;
    assert_eq!(error_of(system), "target/fmu/BalancingRobotX.fmu: not found");
    let dir = scratch("missing_fmu");
    std::fs::write(dir.join("system.json"), system).unwrap();
    let out = cosim_command()
        .args(["run", "system.json", "--no-plot"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert_mentions(
        &stderr,
        &["target/fmu/BalancingRobotX.fmu: not found: run `cargo xtask package`"],
    );
}

#[test]
fn corrupt_fmu_is_named() {
    let dir = scratch("corrupt");
    let path = dir.join("broken.fmu");
    std::fs::write(&path, b"this is no zip").unwrap();
    let error = open_error(&path);
    assert_mentions(&error, &["broken.fmu: not a valid FMU"]);
    write_zip(&path, &[("hello.txt", b"hi")]);
    assert_mentions(&open_error(&path), &["no modelDescription.xml"]);
    write_zip(
        &path,
        &[(
            "modelDescription.xml",
            b"<fmiModelDescription fmiVersion=\"2.0\"><oops></fmiModelDescription>",
        )],
    );
    let error = open_error(&path);
    assert_mentions(&error, &["broken.fmu!modelDescription.xml", "line 1"]);
}

#[test]
fn wrong_fmi_version_model_exchange_and_missing_binary_are_refused() {
    let dir = scratch("kinds");
    let xml = gain_model_description();
    // The error of opening `name`, holding `description` and, if `platform` is given, an
    // empty library under `binaries/<platform>/`.
    let error = |name: &str, description: &str, platform: Option<&str>| {
        let path = dir.join(name);
        let library = platform.map(|platform| format!("binaries/{platform}/Gain.so"));
        let mut entries: Vec<(&str, &[u8])> = vec![("modelDescription.xml", description.as_bytes())];
        entries.extend(library.as_deref().map(|library| (library, &b""[..])));
        write_zip(&path, &entries);
        open_error(&path)
    };
    let version = |v: &str| xml.replace("fmiVersion=\"2.0\"", &format!("fmiVersion=\"{v}\""));
    let v4 = error("v4.fmu", &version("4.0"), None);
    assert_mentions(
        &v4,
        &["v4.fmu: FMI version 4.0 is not supported (only FMI 2.0 and 3.0)"],
    );
    // An FMI 3.0 FMU's library is looked for under the platform tuple of FMI 3.0.
    let v3 = error("v3.fmu", &version("3.0"), Some("linux64"));
    assert_mentions(
        &v3,
        &["v3.fmu: the FMU has no binary for this platform: binaries/x86_64-linux/Gain.so is missing"],
    );
    let me = xml
        .replace("<CoSimulation", "<ModelExchange")
        .replace("</CoSimulation>", "</ModelExchange>");
    let me = error("me.fmu", &me, None);
    assert_mentions(
        &me,
        &["me.fmu: the FMU offers no Co-Simulation interface (Model Exchange only)"],
    );
    let no_binary = error("nobinary.fmu", &xml, Some("x86_64-linux"));
    assert_mentions(
        &no_binary,
        &["nobinary.fmu: the FMU has no binary for this platform: binaries/linux64/Gain.so is missing"],
    );
}

#[test]
fn connection_to_a_missing_variable_names_it() {
    let error = error_of(&one_gain("", r#", "connections": ["g.y -> h.nope"]"#));
    assert_mentions(
        &error,
        &["connection g.y -> h.nope: instance 'h'", "has no variable 'nope'"],
    );
    let error = error_of(&one_gain("", r#", "connections": ["g.y -> x.u"]"#));
    assert_mentions(&error, &["no instance named 'x'"]);
}

#[test]
fn connection_between_types_names_both_ends() {
    let error = error_of(&one_gain("", r#", "connections": ["g.no -> h.u"]"#));
    assert_mentions(
        &error,
        &["connection g.no -> h.u: type mismatch: 'g.no' is Integer, 'h.u' is Real"],
    );
    let error = error_of(&one_gain("", r#", "connections": ["g.u -> h.u"]"#));
    assert_mentions(&error, &["'g.u' is not an output"]);
    let error = error_of(&one_gain("", r#", "connections": ["g.y -> h.k"]"#));
    assert_mentions(&error, &["'h.k' is not an input"]);
}

#[test]
fn two_sources_into_one_input_are_refused() {
    let error = error_of(&one_gain("", r#", "connections": ["g.y -> h.u", "h.y -> h.u"]"#));
    assert_mentions(&error, &["input 'h.u' has two sources: 'g.y' and 'h.y'"]);
    let error = error_of(&one_gain(
        "",
        r#", "connections": ["g.y -> h.u"], "signals": [{ "to": "h.u", "kind": "constant", "value": 1 }]"#,
    ));
    assert_mentions(&error, &["input 'h.u' has two sources: 'g.y' and 'signal'"]);
}

#[test]
fn parameter_that_is_not_a_parameter_is_named() {
    let error = error_of(&one_gain(r#", "parameters": { "y": 1.0 }"#, ""));
    assert_mentions(
        &error,
        &["instance 'g': parameter 'y': 'y' is not a parameter (causality output)"],
    );
    let error = error_of(&one_gain(r#", "parameters": { "kk": 1.0 }"#, ""));
    assert_mentions(&error, &["instance 'g': parameter 'kk'", "has no variable 'kk'"]);
    let error = error_of(&one_gain(r#", "start": { "ni": 1.5 }"#, ""));
    assert_mentions(
        &error,
        &["start value of 'ni': an Integer variable needs a whole number"],
    );
}

#[test]
fn bad_json_gives_line_and_column() {
    let error = SystemDescription::from_json(
        "sys.json",
        "{\n  \"fmus\": [\n    { \"path\": 3 }\n  ]\n}",
        Base::CurrentDir,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(error.starts_with("sys.json: "), "{error}");
    assert_mentions(&error, &["line 3"]);
    let error = SystemDescription::from_json(
        "sys.json",
        r#"{ "fmus": [], "stop_time": 1, "step_size": 1, "colour": 1 }"#,
        Base::CurrentDir,
    )
    .err()
    .unwrap()
    .to_string();
    assert_mentions(&error, &["unknown field `colour`", "column"]);
}

#[test]
fn bad_ssd_gives_line_and_column() {
    let dir = scratch("badssd");
    let path = dir.join("SystemStructure.ssd");
    std::fs::write(&path, "<?xml version=\"1.0\"?>\n<ssd:SystemStructureDescription xmlns:ssd=\"x\">\n  <ssd:System name=\"s\">\n  </ssd:Sys>\n").unwrap();
    let error = SystemDescription::load(&path).err().unwrap().to_string();
    assert_mentions(&error, &["SystemStructure.ssd", "line 4"]);
}

#[test]
fn step_size_and_times_are_checked() {
    let error = error_of(r#"{ "fmus": [{ "path": "{gain}", "name": "g" }], "stop_time": 1, "step_size": 0 }"#);
    assert_mentions(&error, &["step_size must be positive and finite, got 0"]);
    let error = error_of(r#"{ "fmus": [{ "path": "{gain}", "name": "g" }], "stop_time": 1, "step_size": -0.1 }"#);
    assert_mentions(&error, &["step_size must be positive"]);
    let error = error_of(r#"{ "fmus": [{ "path": "{gain}", "name": "g" }], "stop_time": 1, "step_size": 0.3 }"#);
    assert_mentions(&error, &["not a whole multiple of step_size 0.3"]);
    let error = error_of(
        r#"{ "fmus": [{ "path": "{gain}", "name": "g", "step_multiple": 3 }], "stop_time": 1, "step_size": 0.1 }"#,
    );
    assert_mentions(&error, &["instance 'g': step_multiple 3"]);
    let error = error_of(
        r#"{ "fmus": [{ "path": "{gain}", "name": "g" }, { "path": "{gain}", "name": "g" }], "stop_time": 1, "step_size": 0.1 }"#,
    );
    assert_mentions(&error, &["two instances are named 'g'"]);
}

/// A failing step stops the run cleanly, names instance, status and time, and every row
/// computed before stays in the CSV; returns the message.
fn failing_run(parameter: &str, status: &str) -> String {
    let dir = scratch(parameter);
    let csv = dir.join("out.csv");
    let json = format!(
        r#"{{ "fmus": [{{ "path": "{{gain}}", "name": "ok" }}, {{ "path": "{{gain}}", "name": "bad", "parameters": {{ "{parameter}": 0.25 }} }}],
             "stop_time": 1.0, "step_size": 0.1 }}"#
    );
    let system_description = description(&json);
    let mut system = cosim::build(&system_description, Options::default()).unwrap();
    let mut recorder = CsvRecorder::create(&csv, false).unwrap();
    let error = system
        .run(&mut [&mut recorder as &mut dyn Observer])
        .expect_err("the run fails")
        .to_string();
    let failed = format!("instance 'bad': fmi2DoStep failed with {status} at t = 0.2");
    assert!(error.starts_with(&failed), "{error}");
    assert_eq!(
        row_times(&std::fs::read_to_string(&csv).unwrap()),
        ["0.0", "0.1", "0.2"]
    );
    error
}

#[test]
fn fmi_error_names_instance_time_and_last_log_message() {
    let error = failing_run("error_time", "Error");
    assert_mentions(
        &error,
        &["last log message: fmi2DoStep: gain failed on purpose at t = 0.30000000000000004"],
    );
}

#[test]
fn fmi_discard_stops_the_run_too() {
    assert_mentions(&failing_run("discard_time", "Discard"), &["discarded on purpose"]);
}

#[test]
fn unknown_record_and_csv_columns_are_named() {
    let error = error_of(&one_gain("", r#", "record": ["g.zz"]"#));
    assert_mentions(&error, &["record: instance 'g'", "has no variable 'zz'"]);
    let dir = scratch("csvcols");
    let csv = dir.join("in.csv");
    std::fs::write(&csv, "time,g.u,g.y\n0,1,2\n1,2,3\n").unwrap();
    let error = error_of(&one_gain("", &format!(r#", "input_csv": "{}""#, csv.display())));
    assert_mentions(&error, &["into g.y: 'g.y' is not an input"]);
}

#[test]
fn instance_names_that_break_the_c_api_are_refused() {
    let error = error_of(r#"{ "fmus": [{ "path": "{gain}", "name": "a\u0000b" }], "stop_time": 1, "step_size": 0.1 }"#);
    assert_mentions(&error, &["instance name 'a\\0b' must be non-empty"]);
    let error = error_of(r#"{ "fmus": [{ "path": "{gain}", "name": "a.b" }], "stop_time": 1, "step_size": 0.1 }"#);
    assert_mentions(&error, &["instance name 'a.b'"]);
}
