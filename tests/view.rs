//! `cosim run --view` and `cosim view`: the page beside the CSV, self-contained, with the
//! run's parameters, its reference and its peaks (docs/view.md). The browser side is in
//! view_browser.rs.

use packed_fmu_tests::master::run_cosim;
use packed_fmu_tests::scratch;
use packed_fmu_tests::view::{numbers, page_data, robot_run};

#[test]
fn run_with_view_writes_a_self_contained_page_beside_the_csv_and_says_where() {
    let run = robot_run("view-default", &["--stop", "1"]);
    assert!(run.stderr.contains("wrote the view run.html"), "{}", run.stderr);
    // Nothing to fetch: no external script, style, image or link; the one href is the
    // empty data: icon that keeps the browser from asking for /favicon.ico.
    assert!(!run.html.contains("src="), "the page loads no file");
    assert_eq!(run.html.matches("href=").count(), 1);
    assert!(run.html.contains(r#"href="data:,""#));
    let data = page_data(&run.html);
    assert_eq!(data["plant"], "plant");
    assert_eq!(data["controller"], "controller");
    assert_eq!(data["missingColumns"], serde_json::json!([]));
    assert_eq!(data["referenceFrom"], "start value");
    assert!(numbers(&data["series"]["reference"]).iter().all(|&r| r == 0.0));
    assert_eq!(numbers(&data["time"]), run.column("time"));
    assert_eq!(numbers(&data["series"]["theta"]), run.column("plant.theta"));
}

#[test]
fn view_of_a_csv_is_the_page_its_run_wrote() {
    let dir = scratch("view-again-params");
    let file = dir.join("long-body.json");
    std::fs::write(&file, r#"{ "parameters": { "plant": { "l": 0.4 } } }"#).unwrap();
    let file = file.to_str().unwrap();
    let given = ["--params", file, "--param", "plant.theta0=0.01"];
    let run = robot_run("view-again", &[&["--stop", "0.5"], &given[..]].concat());
    let (ok, _, err) = run_cosim(
        &[&["view", "run.csv", "-o", "again.html"], &given[..]].concat(),
        &run.dir,
    );
    assert!(ok, "{err}");
    assert_eq!(err.trim(), "wrote the view again.html");
    let again = std::fs::read_to_string(run.dir.join("again.html")).unwrap();
    assert!(
        again == run.html,
        "cosim view and cosim run --view wrote different pages"
    );
    let l = &page_data(&again)["parameters"]["plant"]["l"];
    assert_eq!(
        (l["value"].as_f64(), l["set"].as_bool(), l["unit"].as_str()),
        (Some(0.4), Some(true), Some("m"))
    );
    let theta0 = &page_data(&again)["parameters"]["plant"]["theta0"];
    assert_eq!(
        (theta0["value"].as_f64(), theta0["set"].as_bool()),
        (Some(0.01), Some(true))
    );
    let r = &page_data(&again)["parameters"]["plant"]["wheel_radius"];
    assert_eq!((r["value"].as_f64(), r["set"].as_bool()), (Some(0.0508), Some(false)));
}

#[test]
fn a_reference_not_recorded_is_the_systems_signal() {
    let scenario = packed_fmu_tests::root().join("systems/robot-scenario.json");
    // The scenario records what the tutorial points at on its page, the estimate too.
    let whole = robot_run("view-scenario-whole", &[scenario.to_str().unwrap(), "--stop", "1"]);
    assert_eq!(page_data(&whole.html)["missingColumns"], serde_json::json!([]));
    // Recording the plant, the command, tilt and position only: not the estimate.
    let dir = scratch("view-scenario-system");
    let system = dir.join("scenario.json");
    let record = [
        "plant",
        "controller.motor_command",
        "controller.tilt",
        "controller.position",
    ];
    let text = serde_json::json!({ "extends": scenario, "record": record }).to_string();
    std::fs::write(&system, text).unwrap();
    let run = robot_run("view-scenario", &[system.to_str().unwrap(), "--stop", "6"]);
    let data = page_data(&run.html);
    assert_eq!(
        data["missingColumns"],
        serde_json::json!(["controller.tilt_estimate or controller.tilt_angle"])
    );
    assert_eq!(data["referenceFrom"], "signal");
    let time = numbers(&data["time"]);
    let reference = numbers(&data["series"]["reference"]);
    for (t, r) in time.iter().zip(&reference) {
        assert_eq!(*r, if *t >= 5.0 { 0.3 } else { 0.0 }, "reference at t = {t}");
    }
}

#[test]
fn a_long_run_is_drawn_decimated_with_its_peaks() {
    let run = robot_run("view-long", &["--stop", "20"]);
    let data = page_data(&run.html);
    let rows = run.column("time").len();
    let time = numbers(&data["time"]);
    assert_eq!(data["rows"].as_u64(), Some(rows as u64));
    assert!(
        time.len() < rows / 4 && time.len() > 1000,
        "{} of {rows} rows drawn",
        time.len()
    );
    let peak = run.peak_tilt_row();
    let theta = run.column("plant.theta");
    let drawn = time
        .iter()
        .position(|&t| t == run.column("time")[peak])
        .expect("the peak's row is drawn");
    assert_eq!(numbers(&data["series"]["theta"])[drawn], theta[peak]);
    assert_eq!(data["headline"]["maxAbsTheta"].as_f64(), Some(theta[peak].abs()));
    assert_eq!(data["headline"]["fellAt"], serde_json::Value::Null);
    let max = |v: &[f64]| v.iter().copied().fold(f64::MIN, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::MAX, f64::min);
    // The estimate: the estimator's output where the controller has one, else the IR angle.
    let estimate = data["columns"]["tilt_estimate"].as_str().unwrap();
    assert!(
        ["controller.tilt_estimate", "controller.tilt_angle"].contains(&estimate),
        "{estimate}"
    );
    for (role, column) in [
        ("p", "plant.p"),
        ("motor_command", "controller.motor_command"),
        ("tilt_estimate", estimate),
    ] {
        let (shown, column) = (numbers(&data["series"][role]), run.column(column));
        assert_eq!((max(&shown), min(&shown)), (max(column), min(column)), "{role}");
    }
}

#[test]
fn view_refuses_a_csv_without_plant_columns_or_rows_and_a_missing_file() {
    let dir = scratch("view-refused");
    std::fs::write(dir.join("controller.csv"), "time,controller.motor_command\n0.0,1.0\n").unwrap();
    let (ok, _, err) = run_cosim(&["view", "controller.csv"], &dir);
    assert!(!ok);
    assert_eq!(
        err.trim(),
        "cosim: error: controller.csv: no plant columns (INSTANCE.theta and INSTANCE.p): \
         the view needs a run of the robot that records its plant"
    );
    assert!(!dir.join("controller.html").exists());
    std::fs::write(dir.join("header.csv"), "time,plant.theta,plant.p\n").unwrap();
    let (ok, _, err) = run_cosim(&["view", "header.csv"], &dir);
    assert!(!ok);
    assert_eq!(
        err.trim(),
        "cosim: error: header.csv: no rows: the run has nothing to show"
    );
    let (ok, _, err) = run_cosim(&["view", "nothing.csv"], &dir);
    assert!(!ok);
    assert_eq!(
        err.trim(),
        "cosim: error: nothing.csv: No such file or directory (os error 2)"
    );
}
