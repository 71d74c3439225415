//! `robot analyze` checked from outside: its margins of the continuous textbook loop
//! against python-control's (scripts/margins_check.py, every crossing to a relative 1e-4),
//! and its exact gain margins of the sampled loop against closed-loop `cosim` runs of the
//! FMUs with the battery voltage (the plant-input gain) 10 % inside and outside each margin.

use packed_fmu_tests::cross_tool::{run_or_report, script};
use packed_fmu_tests::scratch;
use packed_fmu_tests::{cosim_command, root, tool_binary};
use std::path::Path;
use std::process::Command;

/// Runs `robot analyze ARGS --json` in `dir`; the JSON it writes.
fn analyze(dir: &Path, args: &[&str]) -> serde_json::Value {
    let json = dir.join("analysis.json");
    let stem = dir.join("analysis");
    let mut robot = Command::new(tool_binary("robot"));
    robot.arg("analyze").args(args);
    robot.args(["-o", stem.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    run_or_report(&mut robot, "robot analyze");
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

#[test]
fn the_continuous_margins_are_python_controls_in_every_mode() {
    for mode in ["pd", "pid", "lqr"] {
        let dir = scratch(&format!("margins-{mode}"));
        let param = format!("controller.mode={mode}");
        analyze(&dir, &["--continuous", "--param", &param]);
        let report = run_or_report(script("margins_check.py").arg(dir.join("analysis.json")), mode);
        assert!(
            report.matches(": ok").count() >= 4,
            "{mode}: too few crossings compared\n{report}"
        );
    }
}

/// The RMS tilt from 15 to 20 s of a 20 s closed-loop run from 0.02 rad at `battery` V,
/// without IR noise or backlash (the margin is the linear loop's), and whether it fell.
fn late_wobble(dir: &Path, battery: f64) -> (f64, bool) {
    let csv = dir.join(format!("battery-{battery}.csv"));
    let mut run = cosim_command();
    run.arg("run")
        .arg(root().join("systems/robot.json"))
        .args(["--stop", "20", "--no-plot", "-o", csv.to_str().unwrap()])
        .args(["--param", &format!("plant.battery_voltage={battery}")])
        .args([
            "--param",
            "plant.theta0=0.02",
            "--param",
            "plant.ir_noise_std=0",
            "--param",
            "plant.backlash=0",
        ]);
    run_or_report(&mut run, "cosim run");
    let table = cosim::csv::Table::read(&csv).unwrap();
    let (time, theta, fallen) = (
        table.column("time").unwrap(),
        table.column("plant.theta").unwrap(),
        table.column("plant.fallen").unwrap(),
    );
    let late: Vec<f64> = time
        .iter()
        .zip(theta)
        .filter(|(t, _)| **t >= 15.0)
        .map(|(_, x)| *x)
        .collect();
    let rms = (late.iter().map(|x| x * x).sum::<f64>() / late.len() as f64).sqrt();
    (rms, fallen.iter().any(|f| *f != 0.0))
}

#[test]
fn the_robot_settles_inside_the_predicted_gain_margins_and_oscillates_outside() {
    let dir = scratch("gain-margin-runs");
    let analysis = analyze(&dir, &[]);
    let battery = 7.2;
    for (margin, inside, outside) in [("gain_margin_upper", 0.9, 1.1), ("gain_margin_lower", 1.1, 0.9)] {
        let factor = analysis[margin]
            .as_f64()
            .unwrap_or_else(|| panic!("no {margin} in {analysis}"));
        let (settled, fell) = late_wobble(&dir, battery * factor * inside);
        assert!(
            !fell && settled < 0.01,
            "{margin} ×{factor:.4}: at {inside} of it the robot should settle (RMS {settled} rad, fell: {fell})"
        );
        let (wobble, fell) = late_wobble(&dir, battery * factor * outside);
        assert!(
            fell || wobble > 0.05,
            "{margin} ×{factor:.4}: at {outside} of it the loop should oscillate (RMS {wobble} rad)"
        );
    }
}
