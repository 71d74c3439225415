//! Every FMU of the workspace: its variable table is sound, its generated model
//! description reads back as the value it was written from, and for the two shipped FMUs
//! the checked-in `modelDescription/<id>.xml` is the one the table generates.

use fmi2_export::{Model, model_description, table_problems};
use fmi2_model_description::ModelDescription;

/// The problems of one model; `shipped` models also have a checked-in model description.
fn problems<M: Model>(shipped: bool) -> Vec<String> {
    let id = M::MODEL_IDENTIFIER;
    let mut problems: Vec<String> = table_problems(M::variables())
        .into_iter()
        .map(|problem| format!("{id}: {problem}"))
        .collect();
    match ModelDescription::parse(id, &model_description::<M>()) {
        Ok(read) if read == fmi2_export::xml::description::<M>() => {}
        Ok(_) => problems.push(format!("{id}: the generated model description reads back differently")),
        Err(error) => problems.push(format!("{id}: the generated model description does not read: {error}")),
    }
    if shipped {
        let path = format!("{}/../modelDescription/{id}.xml", env!("CARGO_MANIFEST_DIR"));
        match std::fs::read_to_string(&path) {
            Ok(text) if text == model_description::<M>() => {}
            Ok(_) => problems.push(format!(
                "modelDescription/{id}.xml is out of date with the variable table: run `cargo xtask package` and commit it"
            )),
            Err(error) => problems.push(format!("{path}: {error} (run `cargo xtask package`)")),
        }
    }
    problems
}

#[test]
fn every_table_is_sound_and_every_model_description_reads_back_and_is_checked_in() {
    let problems = [
        problems::<balancing_robot::BalancingRobot>(true),
        problems::<pd_controller::PdController>(true),
        problems::<test_gain::Gain>(false),
        problems::<test_integrator::Integrator>(false),
    ]
    .concat();
    assert!(problems.is_empty(), "{problems:#?}");
}
