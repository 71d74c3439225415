//! Every FMU of the workspace as FMI 3.0: its table passes the FMI 3.0 layer's checks, its
//! generated model description is well-formed XML with every row under its FMI 2.0 value
//! reference, and for the two shipped FMUs the checked-in `modelDescription/fmi3/<id>.xml`
//! is the one the table generates (as `fmi2-testing/tests/every_fmu.rs` checks the 2.0 ones).

use fmi2_export::Model;
use fmi3_export::{TIME_VALUE_REFERENCE, model_description, table_problems};

/// The problems of one model; `shipped` models also have a checked-in model description.
fn problems<M: Model>(shipped: bool) -> Vec<String> {
    let id = M::MODEL_IDENTIFIER;
    let mut problems: Vec<String> = table_problems(M::variables())
        .into_iter()
        .map(|p| format!("{id}: {p}"))
        .collect();
    let text = model_description::<M>();
    match roxmltree::Document::parse(&text) {
        Ok(_) => {
            let vrs = fmi3_testing::value_references(&text);
            let rows = M::variables().iter().enumerate();
            let moved: Vec<&str> = rows
                .filter(|(vr, row)| vrs.get(row.name) != Some(&(*vr as u32)))
                .map(|(_, row)| row.name)
                .collect();
            if !moved.is_empty()
                || vrs.get("time") != Some(&TIME_VALUE_REFERENCE)
                || vrs.len() != M::variables().len() + 1 + usize::from(M::CLOCK.is_some())
            {
                problems.push(format!(
                    "{id}: the value references are not the rows' and time's: {moved:?}"
                ));
            }
        }
        Err(error) => problems.push(format!("{id}: the generated model description does not read: {error}")),
    }
    if shipped {
        let folder = if M::CLOCK.is_some() { "fmi3/clocked" } else { "fmi3" };
        let relative = format!("{folder}/{id}.xml");
        problems.extend(fmi2_testing::checked_in_problem(
            env!("CARGO_MANIFEST_DIR"),
            &relative,
            &text,
        ));
    }
    problems
}

#[test]
fn every_table_is_sound_in_fmi_3_and_the_shipped_model_descriptions_are_checked_in() {
    let problems = [
        problems::<balancing_robot::BalancingRobot>(true),
        problems::<pd_controller::PdController>(true),
        problems::<fmi2_export::Clocked<pd_controller::PdController>>(true),
        problems::<test_gain::Gain>(false),
        problems::<test_integrator::Integrator>(false),
        problems::<test_feedthrough::Feedthrough>(false),
    ]
    .concat();
    assert!(problems.is_empty(), "{problems:#?}");
}

/// In process, the plant behind both layers gives the same values bit for bit: the same
/// table, the same model, one step after another.
#[test]
fn the_plant_steps_alike_behind_both_layers() {
    use balancing_robot::BalancingRobot;
    let fmi3 = fmi3_testing::Api::in_process::<BalancingRobot>().instantiate("fmi3");
    let fmi2 = fmi2_testing_free::instance::<BalancingRobot>();
    fmi3.initialize();
    for k in 0..200 {
        let t = f64::from(k) * 0.001;
        assert_eq!(fmi3.set("motor_command", 0.3), fmi3_export::types::FMI3_OK);
        assert_eq!(fmi3.step(t, 0.001), fmi3_export::types::FMI3_OK);
        fmi2.step(t, 0.001);
        for name in ["p", "theta", "p_dot", "theta_dot"] {
            assert_eq!(
                fmi3.get::<f64>(name).to_bits(),
                fmi2.real(name).to_bits(),
                "{name} at step {k}"
            );
        }
    }
}

/// The FMI 2.0 side of the comparison, without the FMI 2.0 test caller: the shared
/// instance driven directly, as the FMI 2.0 handlers drive it.
mod fmi2_testing_free {
    use fmi2_export::variables::RealKind;
    use fmi2_export::{Instance, Model};

    pub struct Plain<M: Model>(std::cell::RefCell<Instance<M>>);

    pub fn instance<M: Model>() -> Plain<M> {
        let mut instance = Instance::<M>::new(fmi2_export::Logger::discarding("fmi2"));
        instance.setup_experiment(0.0, None).unwrap();
        instance.enter_initialization_mode().unwrap();
        instance.exit_initialization_mode().unwrap();
        Plain(std::cell::RefCell::new(instance))
    }

    impl<M: Model> Plain<M> {
        fn vr(name: &str) -> u32 {
            M::variables().iter().position(|row| row.name == name).unwrap() as u32
        }
        pub fn step(&self, time: f64, step: f64) {
            let mut instance = self.0.borrow_mut();
            instance
                .set_values::<RealKind>(&[Self::vr("motor_command")], &[0.3])
                .unwrap();
            instance.do_step(time, step).unwrap();
        }
        pub fn real(&self, name: &str) -> f64 {
            let mut value = [0.0];
            self.0
                .borrow_mut()
                .get_values::<RealKind>(&[Self::vr(name)], &mut value)
                .unwrap();
            value[0]
        }
    }
}

/// The random walk over the FMI 3.0 functions of one FMU: no call crashes, panics, hangs or
/// answers another status than a sound FMU may, and the walk gets through initialization
/// to steps (the FMI 2.0 walks run over the same FMUs in `fmu/tests` and
/// `controller/tests`).
fn walks_without_a_crash<M: Model>(seed: u64) {
    let sequences = fmi2_testing::walk_sequences();
    let walk = fmi3_testing::random_call_sequences(&fmi3_testing::Api::in_process::<M>(), seed, sequences, 40)
        .unwrap_or_else(|e| panic!("{}: {e}", M::MODEL_IDENTIFIER));
    println!(
        "{}: {walk:?} of {sequences} sequences of 40 random calls",
        M::MODEL_IDENTIFIER
    );
    assert!(
        walk.ok > sequences && walk.steps > sequences / 10,
        "{}: the random walk should make progress: {walk:?}",
        M::MODEL_IDENTIFIER
    );
}

#[test]
fn random_fmi3_call_sequences_never_crash_the_plant() {
    walks_without_a_crash::<balancing_robot::BalancingRobot>(0x5eed);
}

#[test]
fn random_fmi3_call_sequences_never_crash_the_controller() {
    walks_without_a_crash::<pd_controller::PdController>(0xc0ffee);
}

#[test]
fn random_fmi3_call_sequences_never_crash_the_clocked_controller() {
    walks_without_a_crash::<fmi2_export::Clocked<pd_controller::PdController>>(0xc10c);
}

#[test]
fn random_fmi3_call_sequences_never_crash_the_test_fmus() {
    walks_without_a_crash::<test_gain::Gain>(1);
    walks_without_a_crash::<test_integrator::Integrator>(2);
    walks_without_a_crash::<test_feedthrough::Feedthrough>(3);
}
