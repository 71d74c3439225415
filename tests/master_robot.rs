//! The robot closed loop with the real FMUs (BalancingRobot, PDController). These files
//! come from `cargo xtask package`; a missing one fails the test and says so.

use packed_fmu_tests::closed_loop::INTEGER_CONNECTIONS as SENSORS;
use packed_fmu_tests::master::*;
use packed_fmu_tests::scratch;
use std::path::Path;

fn robot_fmus() -> (String, String) {
    (fmu("BalancingRobot.fmu"), fmu("PDController.fmu"))
}

/// The row of variable `name` in `cosim info`'s listing.
fn info_line<'a>(info: &'a str, name: &str) -> &'a str {
    info.lines()
        .find(|l| l.trim_start().starts_with(&format!("{name} ")))
        .unwrap_or_else(|| panic!("{name} in {info}"))
}

#[test]
fn info_shows_the_robot_interface() {
    let (plant, controller) = robot_fmus();
    let (ok, text, err) = run_cosim(&["info", &plant], &root());
    assert!(ok, "{err}");
    for name in SENSORS {
        let line = info_line(&text, name);
        assert!(line.contains("output") && line.contains("Integer"), "{line}");
    }
    let (ok, text, err) = run_cosim(&["info", &controller], &root());
    assert!(ok, "{err}");
    let line = info_line(&text, "motor_command");
    assert!(line.contains("output") && line.contains("Real"), "{line}");
    // Enumerations by the names that --param takes.
    assert!(info_line(&text, "mode").contains(" pd (1) "), "{text}");
    assert!(info_line(&text, "ir_sensor_type").contains(" gp2d120 (1) "), "{text}");
}

#[test]
fn default_system_connects_every_sensor_and_the_motor_command() {
    robot_fmus();
    let robot = cosim::SystemDescription::load(&root().join("systems/robot.json")).unwrap();
    let system = cosim::build(&robot, cosim::Options::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut expected: Vec<(String, String)> = SENSORS
        .iter()
        .map(|sensor| (format!("plant.{sensor}"), format!("controller.{sensor}")))
        .collect();
    expected.push(("controller.motor_command".into(), "plant.motor_command".into()));
    let mut connected = system.connections();
    connected.sort();
    expected.sort();
    assert_eq!(connected, expected);
    assert_eq!(system.steps(), 10_000);
}

#[test]
fn cosim_run_without_a_file_runs_the_closed_loop_for_ten_seconds() {
    robot_fmus();
    let dir = scratch("robot");
    let csv = dir.join("results.csv");
    let (ok, _, stderr) = run_cosim(&["run", "-o", csv.to_str().unwrap()], &root());
    assert!(ok, "{stderr}");
    assert!(stderr.contains("10000 steps to t = 10.0"), "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header[0], "time");
    for name in SENSORS {
        assert!(header.contains(&format!("plant.{name}").as_str()), "{header:?}");
    }
    assert!(header.contains(&"controller.motor_command"), "{header:?}");
    assert_eq!(text.lines().count(), 10_002);
    assert!(text.lines().last().unwrap().starts_with("10.0,"));
    assert!(dir.join("results.png").is_file() && dir.join("results.svg").is_file());
    // The robot stays up: never fallen, and it keeps close to upright.
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    let (fallen, theta) = (column("plant.fallen"), column("plant.theta"));
    for row in text.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        assert!(cells[fallen] == "0" || cells[fallen] == "false", "fell: {row}");
        assert!(
            cells[theta].parse::<f64>().unwrap().abs() < 0.1,
            "|theta| >= 0.1: {row}"
        );
    }
    // The same system, described as SSP, gives the very same CSV.
    let ssp_csv = dir.join("ssp.csv");
    let ssp_args = [
        "run",
        "target/fmu/BalancingRobotSystem.ssp",
        "--no-plot",
        "-o",
        ssp_csv.to_str().unwrap(),
    ];
    let (ok, _, err) = run_cosim(&ssp_args, &root());
    assert!(ok, "{err}");
    assert!(
        std::fs::read_to_string(&ssp_csv).unwrap() == text,
        "default system and BalancingRobotSystem.ssp differ"
    );
}

/// `cosim simulate FMU ARGS` for 0.1 s at 1 ms in `dir`: the CSV it wrote, checked to
/// hold the header and a row per step.
fn simulate_a_tenth_of_a_second(fmu: &str, args: &[&str], dir: &Path) -> String {
    let mut all = vec!["simulate", fmu, "--stop", "0.1", "--step", "0.001", "-o", "out.csv"];
    all.extend_from_slice(args);
    let (ok, _, err) = run_cosim(&all, dir);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    assert_eq!(text.lines().count(), 102);
    text
}

#[test]
fn simulate_the_plant_alone() {
    let (plant, _) = robot_fmus();
    let text = simulate_a_tenth_of_a_second(&plant, &[], &scratch("plant"));
    assert!(
        text.starts_with("time,ir_front_left,"),
        "{}",
        &text[..80.min(text.len())]
    );
}

#[test]
fn simulate_the_controller_alone_with_recorded_sensor_inputs() {
    let (_, controller) = robot_fmus();
    let dir = scratch("controller");
    std::fs::write(
        dir.join("sensors.csv"),
        "time,ir_front_left,ir_front_right,ir_back_left,ir_back_right,encoder_left,encoder_right\n\
         0,895,893,895,886,0,0\n0.05,900,890,890,890,3,3\n",
    )
    .unwrap();
    let text = simulate_a_tenth_of_a_second(&controller, &["--input", "sensors.csv"], &dir);
    let header = text.lines().next().unwrap();
    assert!(header.split(',').any(|c| c == "motor_command"), "{header}");
}

#[test]
fn run_param_overrides_an_instance_parameter_and_names_bad_ones() {
    robot_fmus();
    let dir = scratch("robot_param");
    let csv = dir.join("tilted.csv");
    let run = |params: &[&str]| {
        let args = [
            &["run", "--no-plot", "--stop", "0.1", "-o", csv.to_str().unwrap()],
            params,
        ]
        .concat();
        run_cosim(&args, &root())
    };
    let (ok, _, err) = run(&["--param", "plant.theta0=0.1", "--param", "controller.k_speed=300"]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let theta = header.iter().position(|h| *h == "plant.theta").unwrap();
    let first: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[theta].parse::<f64>().unwrap(), 0.1);
    for (param, culprit) in [
        ("robot.m=1", "no instance 'robot'"),
        ("plant.theta=1", "'theta' is not a parameter"),
        ("plant.m=-1", "\"m\" cannot be set to -1.0"),
        ("plant.m", "expected instance.name=value"),
    ] {
        let (ok, _, stderr) = run(&["--param", param]);
        assert!(!ok && stderr.contains(culprit), "{param}: {stderr}");
    }
}

#[test]
fn the_default_system_also_runs_from_another_directory() {
    robot_fmus();
    let dir = scratch("robot_elsewhere");
    let (ok, _, err) = run_cosim(&["run", "--no-plot", "--stop", "0.01"], &dir);
    assert!(ok, "{err}");
    assert!(dir.join("results.csv").is_file());
}

#[test]
fn the_gain_change_scenario_halves_the_rate_gain_from_5_to_8_seconds() {
    robot_fmus();
    let path = root().join("systems/robot-gain-change.json");
    let scenario = cosim::SystemDescription::load(&path).unwrap();
    let cosim::system_description::Shape::Pulse { offset, amplitude, .. } = scenario.signals[0].shape else {
        panic!("the scenario's signal is a pulse");
    };
    // The offset is the controller's own gain: the scenario halves it, nothing else.
    let (_, controller) = robot_fmus();
    let model = cosim::fmu::Fmu::open(Path::new(&controller))
        .unwrap()
        .description
        .clone();
    let start = model.variable("k_tilt_rate").unwrap().start.clone().unwrap();
    assert_eq!(offset, start.parse::<f64>().unwrap());
    assert_eq!(offset + amplitude, offset / 2.0);
    let mut system = cosim::build(&scenario, cosim::Options::default()).unwrap();
    let mut memory = cosim::Recording::default();
    system.run(&mut [&mut memory]).unwrap();
    let (gain, theta) = (
        memory.series("controller.k_tilt_rate").unwrap(),
        memory.series("plant.theta").unwrap(),
    );
    let row = |t: f64| memory.time.iter().position(|&x| (x - t).abs() < 1e-9).unwrap();
    // A row holds the value set for the step that ended there.
    assert_eq!(
        [gain[row(5.0)], gain[row(5.001)], gain[row(8.0)], gain[row(8.001)]],
        [offset, offset / 2.0, offset / 2.0, offset]
    );
    let rms = |from: f64, to: f64| {
        let part = &theta[row(from)..row(to)];
        (part.iter().map(|x| x * x).sum::<f64>() / part.len() as f64).sqrt()
    };
    assert!(
        rms(5.0, 8.0) > 2.0 * rms(2.0, 5.0),
        "less damping wobbles more: {} vs {}",
        rms(5.0, 8.0),
        rms(2.0, 5.0)
    );
    assert_eq!(memory.series("plant.fallen").unwrap().last(), Some(&0.0));
}

#[test]
fn a_signal_on_a_fixed_parameter_is_refused_with_the_reason() {
    robot_fmus();
    let dir = scratch("fixed-signal");
    let system = dir.join("s.json");
    let robot = serde_json::to_string(&root().join("systems/robot.json")).unwrap();
    std::fs::write(
        &system,
        format!(
            r#"{{ "extends": {robot}, "signals": [{{ "to": "plant.m", "kind": "step", "time": 1, "after": 0.3 }}] }}"#
        ),
    )
    .unwrap();
    let (ok, _, stderr) = run_cosim(&["run", system.to_str().unwrap(), "-o", "out.csv"], &dir);
    assert!(!ok);
    assert_eq!(
        stderr.trim_end(),
        "cosim: error: signal into plant.m: 'plant.m' is a fixed parameter: it keeps its value through a run (only inputs and tunable parameters can follow a signal)"
    );
}

/// Every text of an SVG, trimmed.
fn texts(svg: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(svg).unwrap();
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string()))
        .collect()
}

/// The panels of a plot: one "time [s]" axis title each in its SVG.
fn panels_of(svg: &Path) -> usize {
    texts(svg).iter().filter(|t| *t == "time [s]").count()
}

#[test]
fn the_default_plot_has_the_panels_a_reader_looks_at_and_a_small_png() {
    let dir = scratch("plot-panels");
    let (ok, _, stderr) = run_cosim(&["run", "-o", "results.csv"], &dir);
    assert!(ok, "{stderr}");
    let png = std::fs::read(dir.join("results.png")).unwrap();
    assert!(png.len() < 500_000, "{} bytes", png.len());
    let (width, height) = (
        u32::from_be_bytes(png[16..20].try_into().unwrap()),
        u32::from_be_bytes(png[20..24].try_into().unwrap()),
    );
    assert_eq!(width, 1000, "the resolution of before: 1000 px wide, 260 px a panel");
    assert!((5 * 260..5 * 260 + 120).contains(&height), "{height}");
    let svg = texts(&dir.join("results.svg"));
    assert_eq!(panels_of(&dir.join("results.svg")), 5);
    for title in [
        "tilt θ [rad]",
        "position p [m]",
        "motor command [VEX counts]",
        "motor voltage [V]",
        "IR sensors [ADC counts]",
    ] {
        assert!(svg.iter().any(|t| t == title), "{title}: {svg:?}");
    }
    // The flat series are in the table under the panels, not drawn.
    for flat in [
        "plant.fallen = 0",
        "controller.calibrating = 0",
        "controller.position_error_integral = 0",
        "controller.tilt_error_integral = 0",
    ] {
        assert!(svg.iter().any(|t| t == flat), "{flat}: {svg:?}");
    }
    let negative_zero = |t: &String| t.starts_with('-') && t.parse::<f64>() == Ok(0.0);
    assert!(!svg.iter().any(negative_zero), "no negative zero: {svg:?}");
    let (ok, _, stderr) = run_cosim(&["plot", "results.csv", "--panels", "all", "-o", "all"], &dir);
    assert!(ok, "{stderr}");
    let all = panels_of(&dir.join("all.svg"));
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let columns = csv.lines().next().unwrap().split(',').count() - 1;
    assert!(
        (10..columns - 4).contains(&all),
        "{all} panels of {columns} columns, 6 constant"
    );
    assert!(std::fs::read(dir.join("all.png")).unwrap().len() < 500_000);
}
