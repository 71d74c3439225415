//! Cross-tool tests: the packed FMUs and `cosim` against fmpy 0.3.32 (docs/cross-tool.md).
//!
//! They need the packed FMUs and the SSP (`cargo xtask package`) and the fmpy venv
//! (`scripts/setup-venv.sh`); without either they fail, saying so. The Python side is in
//! `scripts/`; every comparison goes through `scripts/compare_results.py`, whose report
//! (worst deviation per variable, where, and by how much it left its band) is the panic
//! message.

use packed_fmu_tests::cross_tool::{fmu_dir, python, run, run_or_report, script};
use packed_fmu_tests::root;
use packed_fmu_tests::scratch;
use std::path::{Path, PathBuf};
use std::process::Command;

fn cosim() -> Command {
    packed_fmu_tests::cosim_command()
}

/// `scripts/compare_results.py REFERENCE RESULT ARGS`; panics with its report when a
/// variable leaves its band.
fn assert_agree(what: &str, reference: &Path, result: &Path, args: &[&str]) {
    run_or_report(
        script("compare_results.py").arg(reference).arg(result).args(args),
        &format!("{what}: the results disagree"),
    );
}

/// `scripts/closed_loop.py` (fmpy's loop) and `cosim run` on `system` with the same
/// `args`, into `dir/fmpy.csv` and `dir/cosim.csv`; panics unless they agree within 1e-9.
/// Returns fmpy's result.
fn fmpy_loop_and_cosim_agree(what: &str, dir: &Path, system: &Path, args: &[&str]) -> PathBuf {
    let fmpy = dir.join("fmpy.csv");
    run(script("closed_loop.py")
        .arg(system)
        .args(args)
        .arg("--output")
        .arg(&fmpy));
    let ours = dir.join("cosim.csv");
    run(cosim()
        .arg("run")
        .arg(system)
        .arg("--no-plot")
        .args(args)
        .arg("--output")
        .arg(&ours));
    assert_agree(what, &fmpy, &ours, &["--atol", "1e-9"]);
    fmpy
}

/// The default closed loop of `cosim run` as a system file with absolute FMU paths.
fn robot_system(dir: &Path, extra_plant_parameters: &str) -> PathBuf {
    robot_system_of(dir, &fmu_dir(), extra_plant_parameters)
}

/// The default closed loop over the FMUs in `fmus` (`target/fmu` or `target/fmu/fmi3`).
fn robot_system_of(dir: &Path, fmus: &Path, extra_plant_parameters: &str) -> PathBuf {
    let path = |name: &str| serde_json::to_string(&fmus.join(name).display().to_string()).unwrap();
    let text = format!(
        r#"{{
  "fmus": [
    {{ "path": {}, "name": "plant", "parameters": {{ {extra_plant_parameters} }} }},
    {{ "path": {}, "name": "controller" }}
  ],
  "connections": ["plant -> controller", "controller.motor_command -> plant.motor_command"],
  "start_time": 0.0,
  "stop_time": 10.0,
  "step_size": 0.001,
  "algorithm": "gauss-seidel",
  "order": ["plant", "controller"]
}}"#,
        path("BalancingRobot.fmu"),
        path("PDController.fmu")
    );
    let file = dir.join("system.json");
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn fmpy_validate_finds_no_problems_in_either_fmu() {
    for fmu in ["BalancingRobot.fmu", "PDController.fmu"] {
        let out = run(Command::new(python())
            .args(["-m", "fmpy.cli", "validate"])
            .arg(fmu_dir().join(fmu)));
        assert!(out.contains("No problems found"), "fmpy validate {fmu}:\n{out}");
    }
}

/// FMI 3.0: `fmpy validate` (its schema and its rules for 3.0) on every FMI 3.0 FMU.
#[test]
fn fmpy_validate_finds_no_problems_in_the_fmi3_fmus() {
    for fmu in [
        "BalancingRobot.fmu",
        "PDController.fmu",
        "clocked/PDController.fmu",
        "test/Gain.fmu",
        "test/Integrator.fmu",
        "test/Feedthrough.fmu",
    ] {
        let out = run(Command::new(python())
            .args(["-m", "fmpy.cli", "validate"])
            .arg(fmu_dir().join("fmi3").join(fmu)));
        assert!(out.contains("No problems found"), "fmpy validate fmi3/{fmu}:\n{out}");
    }
}

/// `fmpy.simulate_fmu` of the FMI 3.0 plant alone gives, with the same inputs and step,
/// the FMI 2.0 plant's results bit for bit: the same result file, byte for byte.
#[test]
fn plant_alone_fmpy_simulates_the_fmi3_plant_as_the_fmi2_one_bit_for_bit() {
    let dir = scratch("plant_alone_fmi3");
    let input = dir.join("plant_in.csv");
    run(script("input_profile.py").args(["--stop", "5", "--output"]).arg(&input));
    let simulate = |fmu: PathBuf, name: &str| {
        let csv = dir.join(name);
        run(plant_alone(script("fmu_alone.py").arg(&fmu), &input, &csv));
        std::fs::read_to_string(&csv).unwrap()
    };
    let fmi2 = simulate(fmu_dir().join("BalancingRobot.fmu"), "fmi2.csv");
    let fmi3 = simulate(fmu_dir().join("fmi3/BalancingRobot.fmu"), "fmi3.csv");
    let differ = "the FMI 3.0 plant's results differ from the FMI 2.0 plant's";
    assert_same_result(&fmi2, &fmi3, 5002, differ, &dir);
}

/// The FMI 3.0 run's result file is the FMI 2.0 run's byte for byte, which has `lines`
/// lines (the header and the rows); else panics with `differ` and the folder `dir`.
fn assert_same_result(fmi2: &str, fmi3: &str, lines: usize, differ: &str, dir: &Path) {
    assert_eq!(fmi2.lines().count(), lines, "{}", &fmi2[..200.min(fmi2.len())]);
    assert!(fmi3 == fmi2, "{differ} (see {})", dir.display());
}

/// `command` (fmpy's `fmu_alone.py` or `cosim simulate`, with the FMU) as a plant-alone
/// run, the same for both tools: the input profile `input`, 5 s in 1 ms steps, into `output`.
fn plant_alone<'a>(command: &'a mut Command, input: &Path, output: &Path) -> &'a mut Command {
    command
        .arg("--input")
        .arg(input)
        .args(["--stop", "5", "--step", "0.001", "--output"])
        .arg(output)
}

#[test]
fn plant_alone_fmpy_and_cosim_simulate_agree() {
    let dir = scratch("plant_alone");
    let plant = fmu_dir().join("BalancingRobot.fmu");
    let input = dir.join("plant_in.csv");
    run(script("input_profile.py").args(["--stop", "5", "--output"]).arg(&input));
    let fmpy = dir.join("fmpy.csv");
    run(plant_alone(script("fmu_alone.py").arg(&plant), &input, &fmpy));
    let ours = dir.join("cosim.csv");
    run(plant_alone(cosim().arg("simulate").arg(&plant), &input, &ours));
    assert_agree(
        "plant alone, fmpy.simulate_fmu vs cosim simulate",
        &fmpy,
        &ours,
        &["--atol", "1e-9"],
    );
}

fn closed_loop_agrees(algorithm: &str) {
    let dir = scratch(&format!("closed_loop_{algorithm}"));
    let system = robot_system(&dir, "");
    fmpy_loop_and_cosim_agree(
        &format!("closed loop, {algorithm}: fmpy FMU2Slave loop vs cosim run"),
        &dir,
        &system,
        &["--algorithm", algorithm],
    );
}

#[test]
fn closed_loop_jacobi_fmpy_loop_and_cosim_agree() {
    closed_loop_agrees("jacobi");
}

#[test]
fn closed_loop_gauss_seidel_fmpy_loop_and_cosim_agree() {
    closed_loop_agrees("gauss-seidel");
}

/// fmpy's FMU3Slave drives the FMI 3.0 pair through the same loop as FMU2Slave drives the
/// FMI 2.0 pair: the same result file, byte for byte; and cosim on the FMI 3.0 SSP agrees
/// with fmpy on it within the band of the FMI 2.0 loop.
#[test]
fn the_fmi3_pair_under_the_fmpy_loop_is_the_fmi2_pair_bit_for_bit() {
    let dir = scratch("closed_loop_fmi3");
    let loop_csv = |fmus: PathBuf, name: &str| {
        let system = robot_system_of(&dir.join(name), &fmus, "");
        let csv = dir.join(format!("{name}.csv"));
        run(script("closed_loop.py").arg(&system).arg("--output").arg(&csv));
        std::fs::read_to_string(&csv).unwrap()
    };
    std::fs::create_dir_all(dir.join("fmi2")).unwrap();
    std::fs::create_dir_all(dir.join("fmi3")).unwrap();
    let fmi2 = loop_csv(fmu_dir(), "fmi2");
    let fmi3 = loop_csv(fmu_dir().join("fmi3"), "fmi3");
    let differ = "fmpy's FMI 3.0 loop differs from its FMI 2.0 loop";
    assert_same_result(&fmi2, &fmi3, 10002, differ, &dir);
    fmpy_loop_and_cosim_agree(
        "fmi3/BalancingRobotSystem.ssp, gauss-seidel: fmpy FMU3Slave loop vs cosim run",
        &dir,
        &fmu_dir().join("fmi3/BalancingRobotSystem.ssp"),
        &[],
    );
}

/// fmpy's FMU3Slave runs the clocked controller's ticks as the master does (its loop's own
/// implementation of docs/master.md, "Clocked FMI 3.0 FMUs": Event Mode, fmi3SetClock,
/// fmi3UpdateDiscreteStates at each tick): the plain pair's file byte for byte, with a
/// sample every fourth step, and `cosim run` agrees with it.
#[test]
fn the_clocked_controller_under_the_fmpy_loop_is_the_plain_one_bit_for_bit() {
    let dir = scratch("closed_loop_clocked");
    let plain_system = robot_system_of(&dir, &fmu_dir().join("fmi3"), "");
    let text = std::fs::read_to_string(&plain_system).unwrap();
    let plain_controller = fmu_dir().join("fmi3").join("PDController.fmu").display().to_string();
    let clocked_controller = fmu_dir().join("fmi3/clocked/PDController.fmu").display().to_string();
    assert!(text.contains(&plain_controller), "{text}");
    let clocked_system = dir.join("clocked.json");
    std::fs::write(&clocked_system, text.replace(&plain_controller, &clocked_controller)).unwrap();
    let args = ["--param", "controller.sample_period=0.004", "--stop", "4"];
    let plain = dir.join("plain.csv");
    run(script("closed_loop.py")
        .arg(&plain_system)
        .args(args)
        .arg("--output")
        .arg(&plain));
    let clocked = fmpy_loop_and_cosim_agree(
        "clocked controller, gauss-seidel: fmpy FMU3Slave loop with Event Mode vs cosim run",
        &dir,
        &clocked_system,
        &args,
    );
    assert!(
        std::fs::read(&plain).unwrap() == std::fs::read(&clocked).unwrap(),
        "fmpy's loop: the clocked controller differs from the plain one (see {})",
        dir.display()
    );
}

#[test]
fn the_ssp_under_the_fmpy_loop_and_cosim_agree() {
    fmpy_loop_and_cosim_agree(
        "BalancingRobotSystem.ssp, gauss-seidel: fmpy FMU2Slave loop vs cosim run",
        &scratch("ssp_loop"),
        &fmu_dir().join("BalancingRobotSystem.ssp"),
        &[],
    );
}

/// fmpy.ssp exchanges nothing during initialization (every connector starts at 0.0, so
/// is every connected input of ours), steps Jacobi, labels each row with the step's start
/// and accumulates time. `cosim run --algorithm jacobi --no-initial-exchange` is the same
/// loop: with fmpy's rows on cosim's grid (`run_ssp.py --label grid`: row k at
/// (k+1)·h) every variable of every row agrees bit for bit (docs/cross-tool.md).
#[test]
fn fmpy_ssp_and_cosim_without_the_initial_exchange_agree_bit_for_bit() {
    let dir = scratch("fmpy_ssp");
    let ssp = fmu_dir().join("BalancingRobotSystem.ssp");
    let fmpy = dir.join("fmpy_ssp.csv");
    run(script("run_ssp.py")
        .arg(&ssp)
        .args(["--step", "0.001", "--label", "grid", "--output"])
        .arg(&fmpy));
    let ours = dir.join("cosim.csv");
    run(cosim()
        .arg("run")
        .arg(&ssp)
        .args([
            "--no-plot",
            "--algorithm",
            "jacobi",
            "--no-initial-exchange",
            "--output",
        ])
        .arg(&ours));
    assert_agree(
        "BalancingRobotSystem.ssp: fmpy.ssp vs cosim run --algorithm jacobi --no-initial-exchange",
        &ours,
        &fmpy,
        &["--atol", "0"],
    );
    let default = dir.join("cosim_default.csv");
    run(cosim()
        .arg("run")
        .arg(&ssp)
        .args(["--no-plot", "--algorithm", "jacobi", "--output"])
        .arg(&default));
    assert_same_behaviour(&default, &ours);
}

/// How far the largest |theta| of a run without the initial exchange may lie from the
/// default run's: the first-step kick changes the wobble (measured: 0.0331 against
/// 0.0333 rad), not its size.
const MAX_TILT_FACTOR: f64 = 1.5;

/// Both runs balance (`plant.fallen` never set) and their largest |theta| agree within
/// [`MAX_TILT_FACTOR`].
fn assert_same_behaviour(default: &Path, without_exchange: &Path) {
    let max_tilt = |path: &Path| {
        let table = cosim::csv::Table::read(path).unwrap_or_else(|e| panic!("{e}"));
        let fallen = table.column("plant.fallen").expect("plant.fallen recorded");
        assert!(fallen.iter().all(|&f| f == 0.0), "the robot fell in {}", path.display());
        let theta = table.column("plant.theta").expect("plant.theta recorded");
        theta.iter().fold(0.0_f64, |max, t| max.max(t.abs()))
    };
    let (ours, theirs) = (max_tilt(default), max_tilt(without_exchange));
    let ratio = ours.max(theirs) / ours.min(theirs);
    assert!(
        ratio <= MAX_TILT_FACTOR,
        "max |theta| {ours} rad (default) against {theirs} rad (no initial exchange): a ratio of {ratio}, above {MAX_TILT_FACTOR}"
    );
}

/// Runs `systems/golden/<name>.json` and compares with `tests/golden/<name>.csv` in a band of 0.1 % of each variable's range and one
/// recorded sample (10 ms) in time. A change of one physical default, such as the plant's
/// `m` from 0.2 to 0.21, leaves this band by a factor 10 or more.
fn golden(name: &str) {
    let dir = scratch(&format!("golden_{name}"));
    fmu_dir();
    let golden = root().join("tests/golden");
    let system = root().join(format!("systems/golden/{name}.json"));
    let ours = dir.join(format!("{name}.csv"));
    run(cosim()
        .arg("run")
        .arg(&system)
        .args(["--no-plot", "--output"])
        .arg(&ours));
    assert_agree(
        &format!(
            "golden result tests/golden/{name}.csv (if the change is intended, regenerate with `cargo xtask golden` and commit)"
        ),
        &golden.join(format!("{name}.csv")),
        &ours,
        &["--rtol", "1e-3", "--atol", "1e-12", "--time-tol", "0.01"],
    );
}

#[test]
fn golden_closed_loop_with_ideal_sensors() {
    golden("ideal");
}

#[test]
fn golden_closed_loop_realistic_with_fixed_seed() {
    golden("realistic");
}
