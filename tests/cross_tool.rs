//! Cross-tool tests: the packed FMUs and `cosim` against fmpy 0.3.32 (docs/cross-tool.md).
//!
//! They need the packed FMUs and the SSP (`cargo xtask package`) and the fmpy venv
//! (`scripts/setup-venv.sh`); without either they fail, saying so. The Python side is in
//! `scripts/`; every comparison goes through `scripts/compare_results.py`, whose report
//! (worst deviation per variable, where, and by how much it left its band) is the panic
//! message.

use packed_fmu_tests::cross_tool::{fmu_dir, python, run, run_or_report, scratch, script};
use packed_fmu_tests::root;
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

/// The default closed loop of `cosim run` as a system file with absolute FMU paths.
fn robot_system(dir: &Path, extra_plant_parameters: &str) -> PathBuf {
    let fmus = fmu_dir();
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

#[test]
fn plant_alone_fmpy_and_cosim_simulate_agree() {
    let dir = scratch("plant_alone");
    let plant = fmu_dir().join("BalancingRobot.fmu");
    let input = dir.join("plant_in.csv");
    run(script("input_profile.py").args(["--stop", "5", "--output"]).arg(&input));
    let fmpy = dir.join("fmpy.csv");
    run(script("fmu_alone.py")
        .arg(&plant)
        .arg("--input")
        .arg(&input)
        .args(["--stop", "5", "--step", "0.001", "--output"])
        .arg(&fmpy));
    let ours = dir.join("cosim.csv");
    run(cosim()
        .arg("simulate")
        .arg(&plant)
        .arg("--input")
        .arg(&input)
        .args(["--stop", "5", "--step", "0.001", "--output"])
        .arg(&ours));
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
    let fmpy = dir.join("fmpy.csv");
    run(script("closed_loop.py")
        .arg(&system)
        .args(["--algorithm", algorithm, "--output"])
        .arg(&fmpy));
    let ours = dir.join("cosim.csv");
    run(cosim()
        .arg("run")
        .arg(&system)
        .args(["--no-plot", "--algorithm", algorithm, "--output"])
        .arg(&ours));
    assert_agree(
        &format!("closed loop, {algorithm}: fmpy FMU2Slave loop vs cosim run"),
        &fmpy,
        &ours,
        &["--atol", "1e-9"],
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

#[test]
fn the_ssp_under_the_fmpy_loop_and_cosim_agree() {
    let dir = scratch("ssp_loop");
    let ssp = fmu_dir().join("BalancingRobotSystem.ssp");
    let fmpy = dir.join("fmpy.csv");
    run(script("closed_loop.py").arg(&ssp).arg("--output").arg(&fmpy));
    let ours = dir.join("cosim.csv");
    run(cosim().arg("run").arg(&ssp).args(["--no-plot", "--output"]).arg(&ours));
    assert_agree(
        "BalancingRobotSystem.ssp, gauss-seidel: fmpy FMU2Slave loop vs cosim run",
        &fmpy,
        &ours,
        &["--atol", "1e-9"],
    );
}

/// fmpy.ssp exchanges nothing during initialization (every input is 0.0 in the first
/// step), labels each row with the step's start time and accumulates time; with the
/// realistic sensors (noise, 38 ms IR updates, backlash) that first-step kick grows into
/// a different trajectory of the same bounded wobble. The band is therefore the size of
/// that wobble (measured differences in docs/cross-tool.md, bands about 1.5x them), with
/// one step in time; `fallen` must match exactly: both runs balance for 10 s.
/// The bands are `scripts/fmpy_ssp_band.json`, which `scripts/agreement.py` reads for its table too.
#[test]
fn fmpy_ssp_and_cosim_agree_on_the_ssp_within_the_stated_band() {
    let dir = scratch("fmpy_ssp");
    let ssp = fmu_dir().join("BalancingRobotSystem.ssp");
    let fmpy = dir.join("fmpy_ssp.csv");
    run(script("run_ssp.py")
        .arg(&ssp)
        .args(["--step", "0.001", "--output"])
        .arg(&fmpy));
    let ours = dir.join("cosim.csv");
    run(cosim()
        .arg("run")
        .arg(&ssp)
        .args(["--no-plot", "--algorithm", "jacobi", "--output"])
        .arg(&ours));
    let band_file = root().join("scripts/fmpy_ssp_band.json");
    let band: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&band_file).unwrap()).unwrap();
    let bands: Vec<(String, String)> = band["bands"]
        .as_array()
        .expect("a list of [variable, band]")
        .iter()
        .map(|pair| (pair[0].as_str().unwrap().to_string(), pair[1].to_string()))
        .collect();
    let mut args: Vec<String> = vec!["--time-tol".into(), band["time_tol"].to_string()];
    args.push("--variables".into());
    args.push(
        bands
            .iter()
            .map(|(name, _)| name.as_str())
            .collect::<Vec<_>>()
            .join(","),
    );
    for (name, band) in &bands {
        args.push("--band".into());
        args.push(format!("{name}={band}"));
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_agree(
        "BalancingRobotSystem.ssp: fmpy.ssp vs cosim run --algorithm jacobi",
        &ours,
        &fmpy,
        &args,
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
