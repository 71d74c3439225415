//! The exported FMI functions of PDController, called through the C API in this process
//! (`fmi2_testing`); the packed file is checked in `tests/controller_packed.rs`.

use fmi2_export::types::*;
use fmi2_testing::{Api, Slave};

fn api() -> Api {
    Api::in_process::<pd_controller::PdController>()
}

fn logged(controller: &Slave, text: &str) -> bool {
    controller.take_log().iter().any(|l| l.message.contains(text))
}

/// Inputs of a robot leaning towards −p at rest: front sensors farther (fewer counts), d ≈ +17 mm.
fn lean(controller: &Slave) {
    for (name, counts) in [
        ("ir_front_left", 850),
        ("ir_front_right", 850),
        ("ir_back_left", 1000),
        ("ir_back_right", 1000),
    ] {
        assert_eq!(controller.set_integer(name, counts), FMI2_OK);
    }
}

#[test]
fn life_cycle_with_terminate_and_reset() {
    let controller = api().instantiate("life");
    controller.initialize();
    lean(&controller);
    for sample in 0..10 {
        assert_eq!(controller.step(sample as f64 * 1e-3, 1e-3), FMI2_OK);
    }
    let command = controller.real("motor_command");
    assert!(command < 0.0, "leaning towards -p: drive towards -p, u = {command}");
    assert_eq!(controller.terminate(), FMI2_OK);
    assert_eq!(controller.step(0.01, 1e-3), FMI2_ERROR, "no step after terminate");
    assert_eq!(controller.reset(), FMI2_OK);
    controller.initialize();
    assert_eq!(controller.real("motor_command"), 0.0, "reset forgets the run");
    assert_eq!(controller.step(0.0, 1e-3), FMI2_OK);
}

#[test]
fn illegal_call_sequences_answer_fmi2_error() {
    let controller = api().instantiate("illegal");
    assert_eq!(controller.step(0.0, 1e-3), FMI2_ERROR, "step before initialization");
    assert_eq!(controller.exit_init(), FMI2_ERROR, "exit without enter");
    assert!(logged(&controller, "illegal call sequence"), "the refusal is logged");
    controller.initialize();
    assert_eq!(controller.enter_init(), FMI2_ERROR, "enter twice");
    assert_eq!(controller.step(0.5, 1e-3), FMI2_ERROR, "wrong communication point");
    assert_eq!(controller.step(0.0, -1e-3), FMI2_ERROR, "negative step");
    assert_eq!(
        controller.set_real("sample_period", 0.002),
        FMI2_ERROR,
        "fixed parameter after initialization"
    );
    assert_eq!(
        controller.set_real("alpha", 0.9),
        FMI2_ERROR,
        "fixed parameter after initialization"
    );
    assert_eq!(
        controller.set_real("motor_command", 1.0),
        FMI2_ERROR,
        "outputs cannot be set"
    );
    assert_eq!(controller.step(0.0, 1e-3), FMI2_OK, "refusals changed nothing");
}

#[test]
fn nan_and_out_of_range_values_are_refused() {
    let controller = api().instantiate("nan");
    assert_eq!(controller.set_real("k_tilt", f64::NAN), FMI2_ERROR);
    assert_eq!(controller.set_real("sample_period", 0.0), FMI2_ERROR, "below the range");
    controller.initialize();
    controller.take_log();
    assert_eq!(controller.set_real("reference_position", f64::NAN), FMI2_ERROR);
    assert_eq!(controller.set_real("reference_position", f64::INFINITY), FMI2_ERROR);
    assert!(logged(&controller, "reference_position"));
    assert_eq!(
        controller.set_real("command_limit", 200.0),
        FMI2_ERROR,
        "above the range"
    );
    assert_eq!(controller.step(0.0, 1e-3), FMI2_OK);
    assert!(controller.real("motor_command").is_finite());
}

#[test]
fn tunable_gains_changed_mid_run_take_effect_at_the_next_step() {
    let controller = api().instantiate("tunable");
    assert_eq!(controller.set_real("k_tilt_rate", 0.0), FMI2_OK);
    assert_eq!(controller.set_real("k_speed", 0.0), FMI2_OK);
    assert_eq!(controller.set_real("k_position", 0.0), FMI2_OK);
    assert_eq!(controller.set_real("k_tilt", -1000.0), FMI2_OK);
    controller.initialize();
    lean(&controller);
    assert_eq!(controller.step(0.0, 1e-3), FMI2_OK);
    let (tilt, command) = (controller.real("tilt"), controller.real("motor_command"));
    assert!(tilt > 0.01, "front farther than back here: d = {tilt}");
    assert!((command - (-1000.0 * tilt)).abs() < 1e-9, "u = {command}");
    assert_eq!(controller.set_real("k_tilt", -3000.0), FMI2_OK, "tunable between steps");
    assert_eq!(
        controller.real("motor_command"),
        command,
        "no effect before the next step"
    );
    assert_eq!(controller.step(1e-3, 1e-3), FMI2_OK);
    assert!((controller.real("motor_command") - (-3000.0 * tilt)).abs() < 1e-9);
    assert_eq!(controller.set_real("command_limit", 2.0), FMI2_OK);
    assert_eq!(controller.step(2e-3, 1e-3), FMI2_OK);
    assert_eq!(
        controller.real("motor_command").abs(),
        2.0,
        "saturated to the new limit"
    );
}

#[test]
fn automatic_calibration_holds_the_motor_then_measures_the_offset() {
    let controller = api().instantiate("calibration");
    assert_eq!(controller.set_boolean("auto_calibrate", true), FMI2_OK);
    assert_eq!(controller.set_integer("calibration_samples", 20), FMI2_OK);
    controller.initialize();
    lean(&controller);
    assert_eq!(controller.step(0.0, 0.010), FMI2_OK);
    assert!(controller.boolean("calibrating") && controller.real("motor_command") == 0.0);
    assert_eq!(controller.step(0.010, 0.010), FMI2_OK);
    assert!(!controller.boolean("calibrating"));
    assert!(controller.real("measured_tilt_offset") > 0.01);
    assert!(
        controller.real("tilt").abs() < 1e-12,
        "the held lean is now the upright reference"
    );
}

/// Runs `steps` (sizes) from 0 with constant leaning inputs and a ramp of the encoders
/// set before each step; returns the outputs at the end.
fn run_chopped(steps: &[f64]) -> [f64; 4] {
    let controller = api().instantiate("chopped");
    controller.initialize();
    lean(&controller);
    let mut time = 0.0;
    for size in steps {
        assert_eq!(controller.step(time, *size), FMI2_OK);
        time += size;
    }
    ["motor_command", "tilt_rate", "speed", "tilt"].map(|n| controller.real(n))
}

#[test]
fn sub_sampling_does_not_depend_on_how_the_master_chops_time() {
    // 40 ms: one step, 40 steps of 1 ms, steps of 0.3 ms (not a divisor), mixed sizes.
    let one = run_chopped(&[0.040]);
    let fine = run_chopped(&[1e-3; 40]);
    let odd: Vec<f64> = std::iter::repeat_n(0.3e-3, 133).chain([0.1e-3]).collect();
    let odd = run_chopped(&odd);
    let mixed = run_chopped(&[0.0025, 0.0175, 0.0005, 0.0195]);
    for other in [fine, odd, mixed] {
        for (expected, value) in one.iter().zip(other) {
            assert!(
                (expected - value).abs() <= 1e-12 * (1.0 + expected.abs()),
                "{one:?} vs {other:?}"
            );
        }
    }
    // The first sample differentiates nothing, later ones see constant inputs: y stays 0.
    assert_eq!(one[1], 0.0);
    // A step shorter than the period may run no sample: outputs held.
    let controller = api().instantiate("short");
    controller.initialize();
    lean(&controller);
    assert_eq!(controller.step(0.0, 0.4e-3), FMI2_OK);
    assert_eq!(controller.real("motor_command"), 0.0, "no grid point in (0, 0.4 ms]");
    assert_eq!(controller.step(0.4e-3, 0.6e-3), FMI2_OK);
    assert_ne!(controller.real("motor_command"), 0.0, "the sample at 1 ms ran");
}

/// Steps of 1 ms from `start`, the left encoder set to each of `counts` in turn; returns
/// the outputs at the end and the time reached.
fn encoder_ramp(controller: &Slave, start: f64, counts: std::ops::Range<i32>) -> ([f64; 3], f64) {
    let mut time = start;
    for count in counts {
        assert_eq!(controller.set_integer("encoder_left", count), FMI2_OK);
        assert_eq!(controller.step(time, 1e-3), FMI2_OK);
        time += 1e-3;
    }
    (
        ["motor_command", "speed", "tilt_rate"].map(|n| controller.real(n)),
        time,
    )
}

#[test]
fn fmu_state_get_set_and_serialize_round_trip() {
    let controller = api().instantiate("state");
    controller.initialize();
    lean(&controller);
    let (_, time) = encoder_ramp(&controller, 0.0, 0..50);
    let state = controller.get_state();
    let (first, _) = encoder_ramp(&controller, time, 50..80);
    assert_eq!(controller.set_state(&state), FMI2_OK);
    assert_eq!(
        encoder_ramp(&controller, time, 50..80).0,
        first,
        "restored state repeats the run exactly"
    );
    let bytes = controller.serialize(&state);
    let other = api().instantiate("other");
    let copy = other.deserialize(&bytes).expect("deserialize");
    assert_eq!(other.set_state(&copy), FMI2_OK);
    assert_eq!(
        encoder_ramp(&other, time, 50..80).0,
        first,
        "a deserialized state in another instance repeats the run"
    );
    assert_eq!(
        other.deserialize(&bytes[..bytes.len() - 10]),
        Err(FMI2_ERROR),
        "truncated bytes are refused"
    );
    assert!(logged(&other, "not a serialized state"));
    assert_eq!(controller.free_state(state), FMI2_OK);
    assert_eq!(other.free_state(copy), FMI2_OK);
}

#[test]
fn random_call_sequences_never_crash_or_panic() {
    let walk = fmi2_testing::random_call_sequences(&api(), 0xc0ffee, fmi2_testing::walk_sequences(), 40)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        walk.ok > 10_000 && walk.steps > 1_000,
        "the random walk should make progress: {walk:?}"
    );
}

/// A tampered state that would make a sample divide by zero or panic (issue 9, item 4)
/// never reaches the algorithm.
#[test]
fn a_tampered_state_is_refused_when_restored() {
    let controller = api().instantiate("tampered");
    controller.initialize();
    let refusals = controller.refusals_of_tampered_states(&[
        ("\"sample_period\":0.001", "\"sample_period\":0.0"),
        ("\"command_limit\":127.0", "\"command_limit\":-1.0"),
    ]);
    let prefix = "fmi2DeSerializeFMUstate: the FMU state is refused:";
    assert_eq!(
        refusals,
        [
            format!("{prefix} variable sample_period = 0.0: allowed range is [1e-5, 1.0]"),
            format!("{prefix} variable command_limit = -1.0: allowed range is [0.0, 127.0]"),
        ]
    );
}

#[test]
fn the_same_second_from_a_large_start_time_is_the_same_run_or_refused() {
    let commands_from = |start: f64| {
        let controller = api().instantiate("late");
        lean(&controller);
        controller.run_from(start, 0.001, 1000, |controller| {
            (
                controller.real("motor_command").to_bits(),
                controller.real("tilt_rate").to_bits(),
            )
        })
    };
    let from_zero = commands_from(0.0).unwrap();
    assert!(commands_from(1e7).unwrap() == from_zero);
    assert!(commands_from(1e8).unwrap() == from_zero);
    assert!(
        commands_from(1e10)
            .unwrap_err()
            .contains("cannot be resolved on a grid of 1e-3 s")
    );
}

#[test]
fn a_step_of_too_many_samples_is_refused_with_the_reason() {
    let controller = api().instantiate("long step");
    assert_eq!(controller.set_real("sample_period", 1e-5), FMI2_OK);
    controller.initialize();
    assert_eq!(
        controller.refused_step(0.0, 100.0),
        "fmi2DoStep: a step of 100.0 s from t = 0.0 needs more than 1000000 samples (sample_period = 1e-5): \
         take shorter communication steps"
    );
}

#[test]
fn initialization_mode_shows_the_readings_observed_as_the_first_sample_sees_them() {
    // A fixed tilt offset, a lean and encoder counts: tilt, tilt angle and position are out
    // before any sample (the command is not: no sample has run).
    let controller = api().instantiate("observing");
    assert_eq!(controller.set_boolean("auto_calibrate", false), FMI2_OK);
    assert_eq!(controller.set_real("tilt_offset", 0.004), FMI2_OK);
    lean(&controller);
    assert_eq!(controller.set_integer("encoder_left", 90), FMI2_OK);
    assert_eq!(controller.set_integer("encoder_right", 30), FMI2_OK);
    assert_eq!(controller.setup(0.0, None), FMI2_OK);
    assert_eq!(controller.enter_init(), FMI2_OK);
    assert_eq!(controller.exit_init(), FMI2_OK);
    let observed = ["tilt", "tilt_angle", "position"].map(|name| controller.real(name));
    assert_eq!(controller.real("motor_command"), 0.0);
    assert!(observed.iter().all(|x| *x != 0.0), "{observed:?}");
    assert_eq!(controller.step(0.0, 0.001), FMI2_OK);
    assert_eq!(
        observed,
        ["tilt", "tilt_angle", "position"].map(|name| controller.real(name))
    );
    assert_ne!(controller.real("motor_command"), 0.0);
}

#[test]
fn a_step_of_exactly_the_most_samples_is_taken() {
    // 10 s of 10 µs samples: a million, the limit itself.
    let controller = api().instantiate("longest step");
    assert_eq!(controller.set_real("sample_period", 1e-5), FMI2_OK);
    controller.initialize();
    lean(&controller);
    assert_eq!(controller.step(0.0, 10.0), FMI2_OK, "{:?}", controller.take_log());
    assert_ne!(controller.real("motor_command"), 0.0);
}

#[test]
fn a_step_is_refused_where_its_end_cannot_be_resolved_though_its_start_can() {
    // Floats are 1.2e-7 s apart below 2³⁰ s and 2.4e-7 s from there on: 8 spacings no
    // longer fit the 1 µs tolerance of a 1 ms grid. The step starts half a period before
    // 2³⁰ and ends half a period after.
    let start = 2f64.powi(30) - 0.0005;
    let controller = api().instantiate("coarse end");
    assert_eq!(
        controller.run_from(start, 0.001, 1, |_| ()).unwrap_err(),
        "fmi2DoStep: time 1.0737418240005e9 s cannot be resolved on a grid of 1e-3 s: floating-point numbers there \
         are 2.384185791015625e-7 s apart; start nearer to 0 or use a longer period"
    );
}

#[test]
fn the_mode_is_an_enumeration_set_as_an_integer_and_every_mode_leans_the_same_way() {
    let description = fmi2_export::xml::description::<pd_controller::PdController>();
    let mode = description.variable("mode").expect("mode");
    let named = description.declared_type_of(mode).expect("its type");
    let items: Vec<(&str, i32)> = named.items.iter().map(|i| (i.name.as_str(), i.value)).collect();
    assert_eq!(items, [("pd", 1), ("pid", 2), ("lqr", 3)]);
    assert_eq!(mode.start.as_deref(), Some("1"), "pd is the default");
    for (value, name) in [(1, "pd"), (2, "pid"), (3, "lqr")] {
        let controller = api().instantiate(name);
        assert_eq!(controller.set_integer("mode", value), FMI2_OK);
        controller.initialize();
        lean(&controller);
        assert_eq!(controller.step(0.0, 0.01), FMI2_OK);
        let command = controller.real("motor_command");
        assert!(
            command < 0.0,
            "{name}: leaning towards -p drives towards -p, u = {command}"
        );
        assert_eq!(controller.integer("mode"), value);
    }
    let controller = api().instantiate("bad mode");
    assert_eq!(controller.set_integer("mode", 4), FMI2_ERROR);
    assert!(logged(
        &controller,
        "fmi2SetInteger: variable \"mode\" cannot be set to 4.0: allowed range is [1.0, 3.0]"
    ));
    assert_eq!(controller.set_real("mode", 2.0), FMI2_ERROR);
    assert!(logged(
        &controller,
        "is the Enumeration variable \"mode\", not a Real variable"
    ));
}

/// The estimators' parameters of issue 25 refuse what they cannot mean: a time constant of
/// zero (the accelerometer's angle would replace the estimate each sample), a negative bias
/// time constant (0 is allowed: no learning) and a negative motion standard deviation.
#[test]
fn the_accelerometer_estimator_parameters_refuse_values_outside_their_range() {
    let controller = api().instantiate("bad accelerometer settings");
    for (name, value, message) in [
        (
            "accelerometer_time_constant",
            0.0,
            "fmi2SetReal: variable \"accelerometer_time_constant\" cannot be set to 0.0: allowed range is [0.0001, 100.0]",
        ),
        (
            "gyro_bias_time_constant",
            -1.0,
            "fmi2SetReal: variable \"gyro_bias_time_constant\" cannot be set to -1.0: allowed range is [0.0, 10000.0]",
        ),
        (
            "accelerometer_motion_std",
            -0.5,
            "fmi2SetReal: variable \"accelerometer_motion_std\" cannot be set to -0.5: allowed range is [0.0, -]",
        ),
    ] {
        assert_eq!(controller.set_real(name, value), FMI2_ERROR, "{name}");
        assert!(logged(&controller, message), "{name}: {:?}", controller.take_log());
    }
    assert_eq!(controller.set_real("gyro_bias_time_constant", 0.0), FMI2_OK);
    controller.initialize();
    assert_eq!(controller.real("accelerometer_time_constant"), 2.0, "the default");
}
