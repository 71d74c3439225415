//! The numbers of docs/tutorial.md and docs/sweep.md, and docs/sweep/'s summaries and
//! pictures, are what fresh runs give: `scripts/tutorial_numbers.py --check` and
//! `scripts/sweep_numbers.py --check` run the tutorial's commands and the example studies
//! with this build's `cosim` and fail, naming each block, when a doc differs (the push
//! limits and the wobble table: tests/parameter_sets.rs); `scripts/drive_effects.py --check`
//! the drive's tables of docs/plant.md. `cargo xtask docs` rewrites them.

use packed_fmu_tests::cross_tool::check_script;

fn check(name: &str) {
    packed_fmu_tests::packed_path("BalancingRobot.fmu");
    check_script(
        name,
        &format!(
            "the docs are not what a fresh run gives: run `cargo xtask docs` (scripts/{name} --write) and review the diff"
        ),
    );
}

#[test]
fn tutorial_numbers_are_what_the_runs_give() {
    check("tutorial_numbers.py");
}

#[test]
fn sweep_numbers_are_what_the_studies_give() {
    check("sweep_numbers.py");
}

#[test]
fn drive_effects_are_what_the_runs_give() {
    check("drive_effects.py");
}
