//! The design's linear algebra checked from outside: `robot design --json` on the tutorial
//! and VEX-like parameter sets (and the default robot, and the pure cart-pendulum), its
//! zero-order hold and both Riccati solutions and gains against scipy
//! (scripts/riccati_check.py), each to a relative 1e-9.

use packed_fmu_tests::cross_tool::{python, scratch};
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
        let out = Command::new(tool_binary("robot"))
            .current_dir(root())
            .arg("design")
            .args(&args)
            .args(["--json", json.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let check = Command::new(python())
            .arg(root().join("scripts/riccati_check.py"))
            .arg(&json)
            .output()
            .unwrap();
        let report = String::from_utf8_lossy(&check.stdout);
        assert!(
            check.status.success(),
            "{name}:\n{report}{}",
            String::from_utf8_lossy(&check.stderr)
        );
        assert_eq!(report.matches(" ok").count(), 6, "{name}:\n{report}");
    }
}
