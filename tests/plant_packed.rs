//! The packed `target/fmu/BalancingRobot.fmu`, loaded with dlopen as a tool would.

use fmi2_testing::{Api, PackedFmu};
use packed_fmu_tests::closed_loop::packed;

#[test]
fn exports_every_co_simulation_function() {
    assert_eq!(packed("BalancingRobot").missing_functions(), Vec::<&str>::new());
}

#[test]
fn archive_holds_the_generated_model_description_and_documentation() {
    let fmu = packed("BalancingRobot");
    let in_archive = std::fs::read_to_string(fmu.dir.join("modelDescription.xml")).unwrap();
    assert!(
        in_archive == fmu.api.model_description_text(),
        "modelDescription.xml in the archive is stale: repack"
    );
    assert!(
        in_archive == Api::in_process::<balancing_robot::BalancingRobot>().model_description_text(),
        "the packed FMU is older than this source: run `cargo xtask package`"
    );
    let doc = std::fs::read_to_string(fmu.dir.join("documentation/index.html")).unwrap();
    assert!(doc.contains("θ &gt; 0 leans the body towards −p") && doc.contains("<code>ir_front_left</code>"));
}

#[test]
fn loads_runs_and_unloads_a_thousand_times() {
    let run = |slave: &fmi2_testing::Slave| {
        slave.set_real("theta0", 0.1);
        slave.initialize();
        assert_eq!(slave.step(0.0, 0.01), 0);
        assert!(slave.real("theta") > 0.1);
    };
    let cycles = PackedFmu::load_run_unload("BalancingRobot", run).unwrap_or_else(|e| panic!("{e}"));
    assert!(cycles >= 1_000, "{cycles} cycles");
}
