//! The shipped parameter sets (`systems/params/`): each balances in the closed loop with
//! every effect on; the VEX-like gains are the design's for the VEX-like plant, stable in
//! its loops; the tutorial set restates the FMUs' defaults; the docs' wobble and push
//! tables are what `scripts/fidelity_tables.py` measures with the studies of examples/.

use packed_fmu_tests::cross_tool::check_script;
use packed_fmu_tests::scratch;
use packed_fmu_tests::{cosim_command, root};
use pd_controller::algorithm::DEFAULT_ALPHA;
use pd_controller::algorithm::Gains;
use pd_controller::design::{Law, LinearPlant, default_design, design_loops, ideal_push_limit, worst_decay};
use serde_json::Value;

fn parameter_set(name: &str) -> Value {
    let path = root().join("systems/params").join(name);
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// Runs `cosim run` with `args` in a scratch folder; returns the CSV's rows as (header, rows).
fn cosim_rows(name: &str, args: &[&str]) -> (Vec<String>, Vec<Vec<String>>) {
    let dir = scratch(name);
    let output = dir.join("out.csv");
    let status = cosim_command()
        .current_dir(root())
        .args(args)
        .args(["--no-plot", "-o"])
        .arg(&output)
        .status()
        .unwrap();
    assert!(status.success(), "cosim {args:?}");
    let text = std::fs::read_to_string(output).unwrap();
    let mut lines = text
        .lines()
        .map(|line| line.split(',').map(str::to_string).collect::<Vec<_>>());
    (lines.next().unwrap(), lines.collect())
}

/// Whether the robot fell, and its largest |θ| from `from` s on.
fn fall_and_wobble(header: &[String], rows: &[Vec<String>], from: f64) -> (bool, f64) {
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (fallen, theta) = (column("plant.fallen"), column("plant.theta"));
    let fell = rows.iter().any(|row| row[fallen] == "1" || row[fallen] == "true");
    let late = rows.iter().filter(|row| row[0].parse::<f64>().unwrap() >= from);
    (
        fell,
        late.map(|row| row[theta].parse::<f64>().unwrap().abs())
            .fold(0.0, f64::max),
    )
}

#[test]
fn the_vex_like_robot_balances_for_60_s_with_every_effect_on() {
    // Started upright and calibrated at start, as in the paper.
    let (header, rows) = cosim_rows("vex_like", &["run", "systems/robot-vex.json", "--stop", "60"]);
    let (fell, wobble) = fall_and_wobble(&header, &rows, 10.0);
    println!("VEX-like, 60 s: max |theta| after 10 s {wobble:.4} rad");
    assert!(!fell && wobble < 0.1, "fell {fell}, max |theta| {wobble}");
}

#[test]
fn the_tutorial_set_is_the_fmus_defaults_and_balances_for_60_s() {
    let tilted = ["run", "--stop", "60", "--param", "plant.theta0=0.1"];
    let (header, defaults) = cosim_rows("tutorial_defaults", &tilted);
    let with_file = [&tilted[..], &["--params", "systems/params/tutorial.json"]].concat();
    let (_, from_file) = cosim_rows("tutorial_file", &with_file);
    assert!(defaults == from_file, "the tutorial set should restate the defaults");
    let (fell, wobble) = fall_and_wobble(&header, &defaults, 10.0);
    println!("tutorial, theta0 = 0.1, 60 s: max |theta| after 10 s {wobble:.4} rad");
    assert!(!fell && wobble < 0.1, "fell {fell}, max |theta| {wobble}");
}

/// Every effect of the real hardware on (`vex-hardware.json`: the drive's friction, rotor
/// inertia, battery sag and measured curve, the IR sensors' own windows) with the
/// controller's compensation: both sets balance 60 s on a flat, a nominal and a fresh
/// battery. Without the compensation the tutorial set's wobble passes 0.1 rad.
#[test]
fn both_sets_balance_on_the_vex_hardware_on_any_charge() {
    let sets = [
        (
            "tutorial",
            vec![
                "run",
                "--params",
                "systems/params/tutorial.json",
                "--param",
                "plant.theta0=0.1",
            ],
        ),
        ("vex_like", vec!["run", "systems/robot-vex.json"]),
    ];
    for (name, run) in &sets {
        for volts in ["6.5", "7.2", "8.4"] {
            let battery = format!("plant.battery_voltage={volts}");
            let hardware = [
                "--params",
                "systems/params/vex-hardware.json",
                "--param",
                &battery,
                "--stop",
                "60",
            ];
            let (header, rows) = cosim_rows(&format!("hardware_{name}_{volts}"), &[&run[..], &hardware].concat());
            let (fell, wobble) = fall_and_wobble(&header, &rows, 10.0);
            println!("{name} on the VEX hardware at {volts} V: max |theta| after 10 s {wobble:.4} rad");
            assert!(
                !fell && wobble < 0.1,
                "{name} at {volts} V: fell {fell}, max |theta| {wobble}"
            );
        }
    }
    let uncompensated = [
        "--params",
        "systems/params/vex-hardware.json",
        "--param",
        "controller.command_linearization=none",
        "--param",
        "controller.friction_compensation=0",
        "--stop",
        "60",
    ];
    let (header, rows) = cosim_rows("hardware_uncompensated", &[&sets[0].1[..], &uncompensated].concat());
    let (_, wobble) = fall_and_wobble(&header, &rows, 10.0);
    assert!(wobble > 0.1, "without the compensation: max |theta| {wobble}");
}

/// The linear plant of a parameter set: the defaults with the set's plant values.
fn linear_plant(set: &Value) -> LinearPlant {
    let plant_values = &set["parameters"]["plant"];
    let value = |name: &str| plant_values[name].as_f64().unwrap();
    let mut plant = LinearPlant::default();
    let pendulum = &mut plant.robot.pendulum;
    (pendulum.base_mass, pendulum.body_mass, pendulum.inertia) = (value("M"), value("m"), value("J"));
    (pendulum.length, pendulum.friction) = (value("l"), value("b"));
    plant.robot.wheel_radius = value("wheel_radius");
    plant
}

/// The largest real pole of the linearised plant, 1/s.
fn unstable_pole(plant: &LinearPlant) -> f64 {
    let (a, _) = plant.continuous();
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The VEX-like set's gains are the derivation's on the VEX-like plant (`design::default_design`,
/// rounded to six digits), tested by what they do: in the design's loops (realistic, ideal,
/// with the latency reserve, at a flat and a fresh battery) they decay faster than −0.5 1/s,
/// as fast as the unrounded derivation to within what the rounding moves (1e-3 1/s).
#[test]
fn the_vex_like_gains_are_the_design_for_the_vex_like_plant() {
    let set = parameter_set("vex-like.json");
    let gains = &set["parameters"]["controller"];
    let (realistic, designed) = default_design(linear_plant(&set), DEFAULT_ALPHA).unwrap();
    let shipped = Gains {
        k_position: gains["k_position"].as_f64().unwrap(),
        k_tilt: gains["k_tilt"].as_f64().unwrap(),
        k_tilt_rate: gains["k_tilt_rate"].as_f64().unwrap(),
        k_speed: gains["k_speed"].as_f64().unwrap(),
        ..designed
    };
    let loops = design_loops(realistic);
    let (derived, shipped) = (
        worst_decay(&loops, |_| Law::Fig5(designed)),
        worst_decay(&loops, |_| Law::Fig5(shipped)),
    );
    println!("worst decay: derived {derived} 1/s, shipped {shipped} 1/s");
    assert!(
        shipped < -0.5,
        "the shipped gains decay at {shipped} 1/s in the worst loop"
    );
    assert!(
        (derived - shipped).abs() < 1e-3,
        "derived {derived} 1/s, shipped {shipped} 1/s"
    );
}

/// The wobble table (docs/tutorial.md) and the push limits (docs/controller.md, README.md)
/// are what `scripts/fidelity_tables.py` measures now with the studies of examples/.
#[test]
fn fidelity_tables_in_the_docs_are_the_scripts() {
    check_script(
        "fidelity_tables.py",
        "the wobble or push tables are out of date: run `cargo xtask docs` (scripts/fidelity_tables.py --write) and review the diff",
    );
}

#[test]
fn docs_give_each_sets_poles_and_ideal_push_limit() {
    let mut table = String::from(
        "| parameter set | unstable pole, motors free | unstable pole, motors driving | ideal saturated controller recovers (impulsive) | (over 0.1 s) |\n|---|---|---|---|---|\n",
    );
    for (label, file) in [("tutorial (default)", "tutorial.json"), ("VEX-like", "vex-like.json")] {
        let plant = linear_plant(&parameter_set(file));
        let mut free = plant;
        free.robot.motor_enabled = false;
        table += &format!(
            "| {label} | {:.2} 1/s | {:.2} 1/s | {:.3} N·s | {:.3} N·s |\n",
            unstable_pole(&free),
            unstable_pole(&plant),
            ideal_push_limit(&plant, 0.0),
            ideal_push_limit(&plant, 0.1)
        );
    }
    let docs = std::fs::read_to_string(root().join("docs/controller.md")).unwrap();
    assert!(docs.contains(&table), "docs/controller.md should contain:\n{table}");
}

#[test]
fn line_trackers_balance_the_robot_and_the_frame_falls_where_its_corner_touches() {
    let set = parameter_set("line-tracker.json");
    let plant_values = &set["parameters"]["plant"];
    let value = |name: &str| plant_values[name].as_f64().unwrap();
    let sensors = robot_physics::sensors::IrSensors {
        height: value("ir_sensor_height"),
        ..robot_physics::sensors::IrSensors::GP2D120
    };
    let corner = sensors.frame_touch_angle(robot_physics::robot::WHEEL_RADIUS);
    assert!(
        (value("tip_over_angle") - corner).abs() < 1e-12,
        "{} vs {corner}",
        value("tip_over_angle")
    );
    let args = ["run", "--params", "systems/params/line-tracker.json", "--stop", "60"];
    let (header, rows) = cosim_rows("line_tracker", &[&args[..], &["--param", "plant.theta0=0.05"]].concat());
    let (fell, wobble) = fall_and_wobble(&header, &rows, 10.0);
    println!("Line Trackers, theta0 = 0.05, 60 s: max |theta| after 10 s {wobble:.4} rad");
    assert!(!fell && wobble < 0.1, "fell {fell}, max |theta| {wobble}");
}
