//! The design's linear algebra checked from outside: `robot design --json` on the tutorial
//! and VEX-like parameter sets (and the default robot, and the pure cart-pendulum), its
//! zero-order hold and both Riccati solutions and gains against scipy
//! (scripts/riccati_check.py), each to a relative 1e-9.

use packed_fmu_tests::cross_tool::{run_or_report, script};
use packed_fmu_tests::scratch;
use packed_fmu_tests::{root, tool_binary};
use std::process::Command;

#[test]
fn zoh_and_both_riccati_solutions_are_scipys() {
    let dir = scratch("riccati");
    let sets = [
        ("default", vec![]),
        ("tutorial", vec!["--params", "systems/params/tutorial.json"]),
        ("vex-like", vec!["--params", "systems/params/vex-like.json"]),
        ("cart-pendulum", vec!["--motor-off", "--q", "5000,100,0,0"]),
    ];
    for (name, args) in sets {
        let json = dir.join(format!("{name}.json"));
        let mut robot = Command::new(tool_binary("robot"));
        robot.current_dir(root()).arg("design").args(&args);
        run_or_report(robot.args(["--json", json.to_str().unwrap()]), name);
        let report = run_or_report(script("riccati_check.py").arg(&json), name);
        assert_eq!(report.matches(" ok").count(), 6, "{name}:\n{report}");
    }
}
