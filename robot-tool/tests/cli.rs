//! `robot design` as a user runs it: the report, the parameter file it writes (read back
//! with cosim's own reader), and its refusals, word for word.

use std::process::{Command, Output};
use system_description::ParameterFile;

fn robot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_robot")).args(args).output().unwrap()
}

fn refused(args: &[&str], message: &str) {
    let out = robot(args);
    assert_eq!(out.status.code(), Some(1), "{args:?}");
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        format!("robot design: {message}\n")
    );
}

#[test]
fn design_prints_the_model_and_writes_a_parameter_file_for_cosim() {
    let path = std::env::temp_dir().join(format!("robot-design-{}.json", std::process::id()));
    let out = robot(&["design", "--mode", "pid", "--output", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = String::from_utf8(out.stdout).unwrap();
    for part in [
        "A =",
        "open-loop poles:",
        "continuous LQR",
        "discrete LQR",
        "pid mode",
        "(stable)",
    ] {
        assert!(report.contains(part), "{part} missing from\n{report}");
    }
    let file = ParameterFile::load(&path).unwrap();
    let controller = &file.parameters["controller"];
    assert_eq!(controller["mode"], system_description::Value::Number(2.0));
    assert!(controller.contains_key("pid_ki_position") && !controller.contains_key("lqr_k_tilt"));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn bad_options_and_files_are_refused_with_the_culprit() {
    let negative = std::env::temp_dir().join(format!("robot-negative-{}.json", std::process::id()));
    std::fs::write(&negative, r#"{"parameters": {"plant": {"m": -1}}}"#).unwrap();
    let negative = negative.to_str().unwrap();
    refused(
        &["design", "--params", negative],
        &format!("{negative}: plant.m: -1 is refused: allowed range is [0.0, -]"),
    );
    refused(
        &["design", "--params", "/nonexistent/set.json"],
        "/nonexistent/set.json: No such file or directory (os error 2)",
    );
    refused(
        &["design", "--q", "1,2"],
        "--q: four weights q1,q2,q3,q4 are needed, not 2",
    );
    refused(
        &["design", "--period", "0"],
        "--period 0: a sample period is a positive number of seconds",
    );
    refused(
        &["design", "--motor-off", "--output", "unused.json"],
        "--output: the gains of u = F (--motor-off) cannot drive the controller's motor command",
    );
    refused(
        &["design", "--r=-1"],
        "--r -1: the input weight must be a positive number",
    );
    refused(
        &["design", "--q=1,NaN,0,0"],
        "weight NaN: the state weights must be finite and not negative",
    );
    // Weights that leave the marginal position mode unweighted: the solver says so.
    refused(
        &["design", "--q=0,0,0,0"],
        "continuous LQR: the Hamiltonian has an eigenvalue on the imaginary axis (is every unstable or marginal mode weighted in Q?)",
    );
    std::fs::remove_file(negative).unwrap();
}

/// `robot analyze ARGS -o DIR/analysis`: (status, stdout, stderr).
fn analyze(dir: &std::path::Path, args: &[&str]) -> (Option<i32>, String, String) {
    let out = robot(&[&["analyze", "-o", dir.join("analysis").to_str().unwrap()], args].concat());
    let text = |bytes: Vec<u8>| String::from_utf8(bytes).unwrap();
    (out.status.code(), text(out.stdout), text(out.stderr))
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("robot-analyze-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn analyze_prints_the_poles_and_margins_warns_and_writes_the_plots() {
    let dir = scratch("defaults");
    let (status, report, warnings) = analyze(&dir, &[]);
    assert_eq!(status, Some(0), "{warnings}");
    for part in [
        "pd loop sampled at T = 0.001 s: IR held 38 samples and 38 samples late, motor refreshed every 20",
        "closed loop: stable (spectral radius 0.65",
        "gain margin up (exact, periodic loop): ×1.23",
        "gain margin down (exact, periodic loop): ×0.79",
        "latency margin (exact): ",
        "phase margin: ",
        "delay margin: ",
    ] {
        assert!(report.contains(part), "{part:?} missing from\n{report}");
    }
    assert!(
        warnings.contains("robot analyze: warning: gain margin ×1.23"),
        "{warnings}"
    );
    let png = std::fs::read(dir.join("analysis.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.join("analysis.svg")).unwrap();
    assert!(svg.contains("frequency (Hz)") && svg.contains("Nyquist"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn analyze_reports_an_unstable_loop_by_its_poles_and_gives_no_margins() {
    let dir = scratch("unstable");
    let (status, report, warnings) = analyze(&dir, &["--param", "controller.k_tilt=0"]);
    assert_eq!(status, Some(0), "{warnings}");
    assert!(
        report.contains("closed loop: UNSTABLE (spectral radius 2.4"),
        "{report}"
    );
    assert!(report.contains("unstable poles: 1.75") && report.contains("margins: none (the closed loop is unstable)"));
    assert!(!report.contains("gain margin"), "{report}");
    assert_eq!(
        warnings,
        "robot analyze: warning: the closed loop is unstable: no margins\n"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn analyze_refuses_bad_gains_and_parameters_by_name() {
    let dir = scratch("refused");
    for (param, message) in [
        (
            "controller.k_tilt=nan",
            "--param: controller.k_tilt: NaN is refused: not a finite number",
        ),
        (
            "controller.k_tilt=inf",
            "--param: controller.k_tilt: inf is refused: not a finite number",
        ),
        (
            "controller.k_tlt=1",
            "--param: controller.k_tlt: PDController has no variable 'k_tlt'",
        ),
        ("k_tilt=1", "--param k_tilt=1: expected instance.name=value"),
        (
            "robot.m=1",
            "--param: no instance 'robot' in the robot's system (instances: plant, controller)",
        ),
        (
            "plant.m=-1",
            "--param: plant.m: -1 is refused: allowed range is [0.0, -]",
        ),
    ] {
        let (status, report, stderr) = analyze(&dir, &["--param", param]);
        assert_eq!((status, report.as_str()), (Some(1), ""), "{param}");
        assert_eq!(stderr, format!("robot analyze: {message}\n"));
    }
    std::fs::remove_dir_all(dir).unwrap();
}
