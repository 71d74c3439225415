//! The packed `target/fmu/PDController.fmu`, loaded with dlopen as a tool would.

use fmi2_testing::{Api, PackedFmu};
use packed_fmu_tests::closed_loop::packed;

#[test]
fn exports_every_co_simulation_function() {
    assert_eq!(packed("PDController").missing_functions(), Vec::<&str>::new());
}

#[test]
fn archive_holds_the_model_description_of_this_source() {
    assert!(
        packed("PDController").api.model_description_text()
            == Api::in_process::<pd_controller::PdController>().model_description_text(),
        "the packed FMU is older than this source: run `cargo xtask package`"
    );
}

#[test]
fn loads_runs_and_unloads_a_thousand_times() {
    let run = |slave: &fmi2_testing::Slave| {
        assert_eq!(slave.set_integer("ir_front_left", 900), 0);
        slave.initialize();
        assert_eq!(slave.step(0.0, 0.01), 0);
        assert!(slave.real("tilt") < 0.0, "front nearer than back: leaning forward");
    };
    let cycles = PackedFmu::load_run_unload("PDController", run).unwrap_or_else(|e| panic!("{e}"));
    assert!(cycles >= 1_000, "{cycles} cycles");
}
