//! The controller's modes (docs/controller.md, "Modes") in the closed loop of the packed
//! FMUs, through the FMI C API: each balances the realistic robot, and `pid` removes the
//! position offset of a constant load that `pd` leaves.

use packed_fmu_tests::closed_loop as common;

use common::{Sample, Scenario, packed, run, worst_after};

/// The `mode` values of the ControllerMode enumeration.
const MODES: [(&str, i32); 3] = [("pd", 1), ("pid", 2), ("lqr", 3)];

fn run_mode(mode: i32, scenario: Scenario) -> Vec<Sample> {
    let (plant, controller) = (packed("BalancingRobot"), packed("PDController"));
    let scenario = Scenario {
        controller_integers: vec![("mode", mode)],
        ..scenario
    };
    run(&plant, &controller, &scenario)
}

#[test]
fn every_mode_balances_from_0_1_rad_for_60_s_with_every_sensor_effect_on() {
    for (name, mode) in MODES {
        // Scenario::default: θ0 = 0.1 rad, 60 s, the plant's defaults (noise, 38 ms IR
        // hold, backlash, encoder ticks).
        let trace = run_mode(mode, Scenario::default());
        let (theta, p) = worst_after(&trace, 50.0, |_| 0.0);
        println!("{name}: last 10 s max |theta| {theta:.4} rad, max |p| {p:.4} m");
        assert!(trace.iter().all(|s| !s.fallen), "{name}: the robot fell");
        assert!(
            theta < 0.06 && p < 0.05,
            "{name}: |theta| {theta}, |p| {p} in the last 10 s"
        );
    }
}

/// The mean of p over the last 10 s of a run with a constant 0.3 N on the base.
fn offset_under_load(mode: i32) -> f64 {
    let trace = run_mode(
        mode,
        Scenario {
            external_force: |_| 0.3,
            ..Scenario::default()
        },
    );
    assert!(trace.iter().all(|s| !s.fallen), "mode {mode}: the robot fell");
    let last: Vec<f64> = trace.iter().filter(|s| s.t >= 50.0).map(|s| s.p).collect();
    last.iter().sum::<f64>() / last.len() as f64
}

#[test]
fn pid_removes_the_position_offset_of_a_constant_load_that_pd_leaves() {
    let (pd, pid) = (offset_under_load(1), offset_under_load(2));
    println!("0.3 N on the base: mean p over the last 10 s, pd {pd:.4} m, pid {pid:.4} m");
    assert!(pd.abs() > 0.05, "pd leaves an offset: {pd} m");
    assert!(pid.abs() < 0.01, "pid removes it: {pid} m");
}

/// docs/controller.md's mode table and docs/modes.svg are what `scripts/mode_comparison.py`
/// measures and draws now (regenerate with `cargo xtask docs`).
#[test]
fn the_mode_table_in_the_docs_is_the_scripts_output() {
    use packed_fmu_tests::{cosim_binary, cross_tool::python, root};
    packed_fmu_tests::packed_path("PDController.fmu");
    let folder = packed_fmu_tests::scratch("mode-comparison");
    let out = std::process::Command::new(python())
        .arg(root().join("scripts/mode_comparison.py"))
        .arg("--cosim")
        .arg(cosim_binary())
        .arg("--plot")
        .arg(folder.join("modes"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let measured = String::from_utf8(out.stdout).unwrap();
    let docs = std::fs::read_to_string(root().join("docs/controller.md")).unwrap();
    let begin = "<!-- mode-comparison: begin -->\n";
    let table = docs
        .split_once(begin)
        .and_then(|(_, rest)| rest.split_once("<!-- mode-comparison: end -->"))
        .map(|(table, _)| table)
        .expect("docs/controller.md has the mode-comparison markers");
    assert!(
        table == measured,
        "docs/controller.md's mode table is stale: run `cargo xtask docs`\ndocs:\n{table}\nmeasured:\n{measured}"
    );
    let drawn = std::fs::read(folder.join("modes.svg")).unwrap();
    assert!(
        drawn == std::fs::read(root().join("docs/modes.svg")).unwrap(),
        "docs/modes.svg is not the picture a fresh run draws: run `cargo xtask docs`"
    );
    // Every mode of the enumeration has its row, and each survives the default sensors.
    for mode in ["`pd`", "`pid`", "`lqr`"] {
        let row = measured.lines().find(|l| l.starts_with(&format!("| {mode} |")));
        assert!(row.is_some_and(|r| r.ends_with("| yes |")), "{mode}: {row:?}");
    }
}
