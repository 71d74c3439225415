//! Start times far from 0, tiny periods and huge steps: the plant gives the same run, or
//! says why it cannot, and never hangs (issue 9, items 1–3).

use fmi2_export::types::*;
use fmi2_testing::{Api, Slave};

fn plant() -> Slave {
    Api::in_process::<balancing_robot::BalancingRobot>().instantiate("plant")
}

/// One second in 1 ms steps from `start`, falling from θ0 = 0.1 with the motor off: the θ
/// trajectory, or the message of the step that refused.
fn fall_from(start: f64) -> Result<Vec<u64>, String> {
    let slave = plant();
    assert_eq!(slave.set_real("theta0", 0.1), FMI2_OK);
    assert_eq!(slave.set_boolean("motor_enabled", false), FMI2_OK);
    slave.run_from(start, 0.001, 1000, |slave| slave.real("theta").to_bits())
}

#[test]
fn the_same_second_from_large_start_times_is_the_same_run_or_refused() {
    let from_zero = fall_from(0.0).unwrap();
    assert!(f64::from_bits(*from_zero.last().unwrap()) > 0.5, "the robot falls");
    for start in [1e7, 1e8] {
        assert!(fall_from(start).unwrap() == from_zero, "start {start}");
    }
    assert_eq!(
        fall_from(1e10).unwrap_err(),
        "fmi2DoStep: time 1.0000000000001e10 s cannot be resolved on a grid of 1e-3 s: floating-point numbers \
         there are 1.9073486328125e-6 s apart; start nearer to 0 or use a longer period"
    );
}

#[test]
fn tiny_periods_are_refused_before_the_run() {
    let slave = plant();
    assert_eq!(slave.set_real("solver_step", 1e-9), FMI2_ERROR);
    assert!(slave.last_message().contains("solver_step"), "{}", slave.last_message());
    for period in [1e-9, 1e-300] {
        assert_eq!(slave.set_real("ir_update_period", period), FMI2_OK);
        assert_eq!(
            slave.refused_init(),
            format!(
                "fmi2EnterInitializationMode: ir_update_period = {period:?} must be 0 (a reading at every solver step) \
                 or at least 1e-6 s"
            )
        );
    }
    // The inertial sensors' period, by the same rule.
    assert_eq!(slave.set_real("ir_update_period", 0.038), FMI2_OK);
    assert_eq!(slave.set_real("inertial_update_period", 1e-9), FMI2_OK);
    assert_eq!(
        slave.refused_init(),
        "fmi2EnterInitializationMode: inertial_update_period = 1e-9 must be 0 (a reading at every solver step) \
         or at least 1e-6 s"
    );
    // And the motor controller's refresh.
    assert_eq!(slave.set_real("inertial_update_period", 0.001), FMI2_OK);
    assert_eq!(slave.set_real("motor_update_period", 1e-9), FMI2_OK);
    assert_eq!(
        slave.refused_init(),
        "fmi2EnterInitializationMode: motor_update_period = 1e-9 must be 0 (the command acts at once) \
         or at least 1e-6 s"
    );
}

#[test]
fn a_step_of_too_many_solver_steps_is_refused_with_the_reason() {
    let slave = plant();
    assert_eq!(slave.set_real("solver_step", 1e-6), FMI2_OK);
    slave.initialize();
    assert_eq!(
        slave.refused_step(0.0, 10.0),
        "fmi2DoStep: a step of 10.0 s from t = 0.0 needs more than 1000000 solver steps, sensor readings or motor \
         refreshes of one kind (solver_step = 1e-6, ir_update_period = 0.038, inertial_update_period = 0.001, \
         motor_update_period = 0.02): take shorter communication steps"
    );
}

/// 2⁻¹⁹ s: the shortest power of two the plant takes as a period (at least 1 µs); its
/// million-fold is exact, 1.9073486328125 s.
const FINE_PERIOD: f64 = 1.0 / 524_288.0;

/// An initialized plant whose motor controller refreshes every [`FINE_PERIOD`], far finer
/// than its 10 ms solver step.
fn finely_refreshed() -> Slave {
    let slave = plant();
    assert_eq!(slave.set_real("solver_step", 0.01), FMI2_OK);
    assert_eq!(slave.set_real("motor_update_period", FINE_PERIOD), FMI2_OK);
    slave.initialize();
    slave
}

#[test]
fn the_finest_period_sets_the_limit_whichever_it_is() {
    // The motor controller's refresh finer than the solver step: a million refreshes are
    // the limit, not the 191 solver steps.
    let slave = finely_refreshed();
    assert_eq!(
        slave.refused_step(0.0, 2.0),
        "fmi2DoStep: a step of 2.0 s from t = 0.0 needs more than 1000000 solver steps, sensor readings or motor \
         refreshes of one kind (solver_step = 0.01, ir_update_period = 0.038, inertial_update_period = 0.001, \
         motor_update_period = 1.9073486328125e-6): take shorter communication steps"
    );
}

#[test]
fn a_step_of_exactly_the_most_events_is_taken() {
    // A million refreshes, and the step's solver steps and readings besides: all taken.
    let slave = finely_refreshed();
    let step = 1e6 * FINE_PERIOD;
    assert_eq!(slave.step(0.0, step), FMI2_OK, "{:?}", slave.take_log());
    // The same state as the step taken in two halves.
    let halves = finely_refreshed();
    assert_eq!(halves.step(0.0, step / 2.0), FMI2_OK);
    assert_eq!(halves.step(step / 2.0, step / 2.0), FMI2_OK);
    assert_eq!(slave.real("theta").to_bits(), halves.real("theta").to_bits());
}

#[test]
fn a_tampered_state_is_refused_when_restored() {
    let slave = plant();
    slave.initialize();
    let refusals = slave.refusals_of_tampered_states(&[
        ("\"solver_step\":0.001", "\"solver_step\":1e-300"),
        ("\"solver_step\":0.001", "\"solver_step\":-1.0"),
        ("\"tip_over_angle\":1.5871938464804174", "\"tip_over_angle\":0.0"),
    ]);
    let prefix = "fmi2DeSerializeFMUstate: the FMU state is refused:";
    assert_eq!(
        refusals,
        [
            format!("{prefix} variable solver_step = 1e-300: allowed range is [1e-6, 0.01]"),
            format!("{prefix} variable solver_step = -1.0: allowed range is [1e-6, 0.01]"),
            format!("{prefix} parameter tip_over_angle must be greater than 0, got 0"),
        ]
    );
}
