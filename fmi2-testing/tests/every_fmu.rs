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
        let generated = model_description::<M>();
        let relative = format!("{id}.xml");
        problems.extend(fmi2_testing::checked_in_problem(
            env!("CARGO_MANIFEST_DIR"),
            &relative,
            &generated,
        ));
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

/// Name and start value of every parameter of a model.
fn parameter_starts<M: Model>() -> Vec<(&'static str, String)> {
    M::variables()
        .iter()
        .filter(|row| row.causality == fmi2_export::Causality::Parameter)
        .map(|row| (row.name, row.start_text()))
        .collect()
}

/// The controller's copies of plant parameters (sensor figures it cannot read from the
/// plant) start at the plant's defaults: every controller parameter named like a plant
/// parameter has the same start value.
#[test]
fn the_controllers_copies_of_plant_parameters_start_at_the_plants_values() {
    let plant = parameter_starts::<balancing_robot::BalancingRobot>();
    let controller = parameter_starts::<pd_controller::PdController>();
    let mut shared = Vec::new();
    for (name, start) in &controller {
        if let Some((_, plant_start)) = plant.iter().find(|(plant_name, _)| plant_name == name) {
            assert_eq!(
                start, plant_start,
                "{name}: the controller starts at {start}, the plant at {plant_start}"
            );
            shared.push(*name);
        }
    }
    for name in [
        "wheel_radius",
        "adc_bits",
        "gyro_sensitivity",
        "gyro_zero_rate_voltage",
        "gyro_noise_density",
        "gyro_bias_walk",
        "accelerometer_sensitivity",
        "accelerometer_zero_g_voltage",
        "accelerometer_noise_density",
        "ir_noise_std",
    ] {
        assert!(
            shared.contains(&name),
            "{name} is not a parameter of both FMUs: {shared:?}"
        );
    }
}
