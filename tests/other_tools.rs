//! The FMUs in other FMI masters: libcosim, ecos and an FMU container
//! (fmu-manipulation-toolbox, run in fmpy), each on the plant alone and the closed loop,
//! 10 s at 1 ms, against the `cosim` run with the same exchange semantics; and
//! `fmutool -check` on both FMUs (docs/cross-tool.md).
//!
//! Each case is one case of `scripts/agreement.py`, the driver that also writes
//! docs/agreement.md (`cargo xtask agreement`): it runs the tool's script
//! (`scripts/run_<tool>.py`) and `cosim`, compares every output (exact: band 0 on every
//! common row) and fails when the robot falls in the tool's closed loop. Its report
//! (every variable out of band, with where and by how much) is the panic message. A tool
//! that is missing from the venv fails the test: run scripts/setup-venv.sh.

use packed_fmu_tests::cross_tool::{fmu_dir, python, run_or_report, script};
use packed_fmu_tests::scratch;
use std::process::Command;

/// Runs one case of scripts/agreement.py; panics with its report unless the tool agrees.
fn agrees(case: &str) {
    let work = scratch(case);
    run_or_report(
        script("agreement.py")
            .arg("--cosim")
            .arg(packed_fmu_tests::cosim_binary())
            .arg("--fmu-dir")
            .arg(fmu_dir())
            .args(["--case", case, "--work"])
            .arg(&work),
        &format!("{case}: the tool disagrees with cosim"),
    );
}

#[test]
fn libcosim_runs_the_plant_alone_exactly_as_cosim_simulate() {
    agrees("libcosim-plant");
}

#[test]
fn libcosim_runs_the_ssp_exactly_as_cosim_jacobi() {
    agrees("libcosim-loop");
}

#[test]
fn libcosim_runs_the_robot_system_wired_through_its_api_exactly_as_cosim_jacobi() {
    agrees("libcosim-loop-json");
}

#[test]
fn ecos_runs_the_plant_alone_exactly_as_cosim_simulate() {
    agrees("ecos-plant");
}

#[test]
fn ecos_runs_the_ssp_exactly_as_cosim_jacobi() {
    agrees("ecos-loop");
}

/// ecos on the SSP of the FMI 3.0 pair, against cosim on the FMI 2.0 pair: exact.
#[test]
fn ecos_runs_the_fmi3_ssp_exactly_as_cosim_jacobi_on_the_fmi2_pair() {
    agrees("ecos-loop-fmi3");
}

#[test]
fn a_container_of_the_plant_runs_exactly_as_cosim_simulate() {
    agrees("container-plant");
}

#[test]
fn the_robot_container_in_parallel_mode_runs_exactly_as_cosim_jacobi() {
    agrees("container-loop-jacobi");
}

#[test]
fn the_robot_container_in_sequential_mode_runs_exactly_as_cosim_gauss_seidel() {
    agrees("container-loop-gauss-seidel");
}

/// fmutool's generic conformity and semantic checks of FMI 2.0: it exits non-zero on an
/// error (an `<Outputs>` entry pointing at an input was caught so, exit 7); warnings show
/// only in what it prints, so neither may appear.
#[test]
fn fmutool_check_finds_no_problem_in_either_fmu() {
    let fmutool = python().with_file_name("fmutool");
    for fmu in ["BalancingRobot.fmu", "PDController.fmu"] {
        let text = run_or_report(
            Command::new(&fmutool)
                .arg("-input")
                .arg(fmu_dir().join(fmu))
                .arg("-check"),
            &format!("fmutool -check {fmu} failed (scripts/setup-venv.sh installs fmutool)"),
        );
        for expected in [
            "This FMU seems to be compliant with FMI-2.0.",
            "No semantic error against the FMI-2 standard.",
        ] {
            assert!(text.contains(expected), "fmutool -check {fmu}: no '{expected}'\n{text}");
        }
        let complaints: Vec<&str> = text
            .lines()
            .filter(|line| line.starts_with("ERROR") || line.starts_with("WARNING"))
            .collect();
        assert!(complaints.is_empty(), "fmutool -check {fmu} complains:\n{text}");
    }
}

/// fmpy's FMU3Slave with the clocked controller's ticks in Event Mode, exactly as cosim runs
/// the plain FMI 2.0 pair.
#[test]
fn fmpy_runs_the_clocked_fmi3_controller_exactly_as_cosim_runs_the_fmi2_pair() {
    agrees("fmpy-loop-clocked-fmi3");
}
