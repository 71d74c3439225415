//! The clocked controller (`Clocked<PdController>`, FMI 3.0 with Event Mode and the input
//! clock `sample`) in process: the same samples as the plain controller when an importer
//! runs its ticks, its Event Mode state machine, and its refusals word for word.

use fmi2_export::Clocked;
use fmi3_export::CLOCK_VALUE_REFERENCE;
use fmi3_export::types::*;
use fmi3_testing::{Api, Instance};
use pd_controller::PdController;

fn clocked() -> Api {
    Api::in_process::<Clocked<PdController>>()
}

/// Every Float64 output of the controller: what the comparison reads.
const OUTPUTS: [&str; 8] = [
    "motor_command",
    "tilt",
    "tilt_rate",
    "tilt_angle",
    "position",
    "speed",
    "tilt_estimate",
    "tilt_rate_estimate",
];

/// Plausible readings at base step `k`: IR counts that wobble about a tilt, encoders that
/// drift, so that every sample sees new inputs.
fn readings(k: i32) -> [(&'static str, i32); 6] {
    let wobble = (k * 37) % 61 - 30;
    [
        ("ir_front_left", 420 + wobble),
        ("ir_front_right", 418 + wobble / 2),
        ("ir_back_left", 410 - wobble),
        ("ir_back_right", 412 - wobble / 3),
        ("encoder_left", k / 3),
        ("encoder_right", k / 3 + (k % 2)),
    ]
}

fn set_readings(instance: &Instance, k: i32) {
    for (name, value) in readings(k) {
        assert_eq!(instance.set(name, value), FMI3_OK, "{name}");
    }
}

fn outputs(instance: &Instance) -> Vec<u64> {
    OUTPUTS.iter().map(|name| instance.get::<f64>(name).to_bits()).collect()
}

/// One tick as an importer runs it at the end of a step: Event Mode, the clock activated,
/// the inputs held over the step set, the sample, Step Mode again.
fn tick(instance: &Instance, k: i32) {
    assert_eq!(instance.enter_event_mode(), FMI3_OK);
    assert_eq!(instance.set_clock(&[CLOCK_VALUE_REFERENCE], &[true]), FMI3_OK);
    set_readings(instance, k);
    assert_eq!(instance.update_discrete_states(), (FMI3_OK, false));
    let outputs = outputs(instance);
    assert_eq!(instance.enter_step_mode(), FMI3_OK);
    assert_eq!(self::outputs(instance), outputs, "Step Mode keeps the tick's outputs");
}

/// The plain controller samples inside `fmi3DoStep` on the inputs set before it; the
/// clocked one at its ticks, each one sample period apart from one period after the start.
/// With the period a whole number of steps and the inputs of the step that reaches a tick
/// set at the tick, both give the same outputs, bit for bit, at every communication point.
#[test]
fn the_clocked_controller_samples_as_the_plain_one() {
    let (step, steps_per_sample) = (0.001, 3);
    let period = step * f64::from(steps_per_sample);
    let plain = Api::in_process::<PdController>().instantiate("plain");
    let clocked = clocked().instantiate("clocked");
    for instance in [&plain, &clocked] {
        assert_eq!(instance.set("sample_period", period), FMI3_OK);
        assert_eq!(instance.enter_init(0.0, None), FMI3_OK);
        set_readings(instance, 0);
        assert_eq!(instance.exit_init(), FMI3_OK);
    }
    assert_eq!(clocked.interval(CLOCK_VALUE_REFERENCE).1, period);
    assert_eq!(clocked.update_discrete_states(), (FMI3_OK, false));
    assert_eq!(clocked.enter_step_mode(), FMI3_OK);
    let mut commands = Vec::new();
    for k in 0..300 {
        let time = f64::from(k) * step;
        set_readings(&plain, k);
        assert_eq!(plain.step(time, step), FMI3_OK);
        assert_eq!(clocked.step(time, step), FMI3_OK);
        if (k + 1) % steps_per_sample == 0 {
            tick(&clocked, k);
        }
        assert_eq!(outputs(&clocked), outputs(&plain), "at t = {}", time + step);
        commands.push(plain.get::<f64>("motor_command"));
    }
    commands.dedup();
    assert!(commands.len() > 50, "the samples should move the command: {commands:?}");
}

#[test]
fn the_clock_ticks_every_sample_period_from_one_period_after_the_start() {
    let instance = clocked().instantiate("clock");
    assert_eq!(instance.set("sample_period", 0.004), FMI3_OK);
    assert_eq!(instance.enter_init(0.5, None), FMI3_OK);
    // fmi3IntervalChanged: the importer learns the interval here.
    assert_eq!(instance.interval(CLOCK_VALUE_REFERENCE), (FMI3_OK, 0.004, 2));
    assert_eq!(instance.shift(CLOCK_VALUE_REFERENCE), (FMI3_OK, 0.004));
    assert_eq!(instance.exit_init(), FMI3_OK);
    // fmi3IntervalUnchanged at the ticks.
    assert_eq!(instance.interval(CLOCK_VALUE_REFERENCE), (FMI3_OK, 0.004, 1));
}

/// One activation runs one sample, however often the importer updates; without an
/// activation an update runs none.
#[test]
fn an_activation_runs_one_sample() {
    let instance = clocked().instantiate("once");
    assert_eq!(instance.set("auto_calibrate", false), FMI3_OK);
    instance.initialize();
    set_readings(&instance, 40);
    let before = outputs(&instance);
    assert_eq!(instance.update_discrete_states(), (FMI3_OK, false));
    assert_eq!(outputs(&instance), before, "no activation, no sample");
    assert_eq!(instance.set_clock(&[CLOCK_VALUE_REFERENCE], &[true]), FMI3_OK);
    assert_eq!(instance.update_discrete_states(), (FMI3_OK, false));
    let sampled = outputs(&instance);
    assert_ne!(sampled, before);
    assert_eq!(instance.update_discrete_states(), (FMI3_OK, false));
    assert_eq!(outputs(&instance), sampled, "the activation was used");
    // An activation taken back runs nothing.
    assert_eq!(instance.set_clock(&[CLOCK_VALUE_REFERENCE], &[true]), FMI3_OK);
    assert_eq!(instance.set_clock(&[CLOCK_VALUE_REFERENCE], &[false]), FMI3_OK);
    set_readings(&instance, 41);
    assert_eq!(instance.update_discrete_states(), (FMI3_OK, false));
    assert_eq!(outputs(&instance), sampled);
}

#[test]
fn without_event_mode_the_clocked_controller_is_not_instantiated() {
    let api = clocked();
    let (instance, log) = api.instantiate_event_mode(Some("no events"), &api.token(), None, false);
    assert!(instance.is_none());
    assert_eq!(
        log.last().map(|line| line.message.as_str()),
        Some(
            "fmi3InstantiateCoSimulation: eventModeUsed is false, but this FMU's samples run at the ticks of its input clock \"sample\", which need Event Mode (FMI 3.0: an FMU with clocks requires eventModeUsed = true)"
        )
    );
}

/// Event Mode's calls in the wrong state are refused and change nothing; a clock call names
/// the one clock.
#[test]
fn event_mode_calls_are_checked() {
    let instance = clocked().instantiate("states");
    assert_eq!(instance.enter_event_mode(), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3EnterEventMode: illegal call sequence: not allowed in state Instantiated"
    );
    instance.initialize();
    // fmi3ExitInitializationMode entered Event Mode.
    assert_eq!(instance.do_step(0.0, 0.001).status, FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3DoStep: illegal call sequence: not allowed in state EventMode"
    );
    assert_eq!(instance.set_clock(&[7], &[true]), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetClock: value reference 7 is not a clock: this FMU's one clock is \"sample\", value reference 1000001"
    );
    assert_eq!(instance.shift(7).0, FMI3_ERROR);
    assert_eq!(instance.enter_step_mode(), FMI3_OK);
    assert_eq!(instance.set_clock(&[CLOCK_VALUE_REFERENCE], &[true]), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetClock: illegal call sequence: not allowed in state StepMode"
    );
    assert_eq!(instance.step(0.0, 0.001), FMI3_OK);
    assert_eq!(instance.enter_event_mode(), FMI3_OK);
    assert_eq!(instance.terminate(), FMI3_OK, "Event Mode may end the simulation");
}

/// The refused functions give the clocked FMU's own reasons where it has a clock.
#[test]
fn the_clocked_controller_refuses_with_its_own_reasons() {
    // The message of an fmi3SetIntervalDecimal of the clock, which must answer fmi3Error.
    let refused_set_interval = |instance: &Instance| {
        let mut interval = 0.0;
        // SAFETY: the instance is live; the array has one element.
        let status = unsafe {
            (instance.api.fmi3SetIntervalDecimal)(instance.instance, &CLOCK_VALUE_REFERENCE, 1, &mut interval)
        };
        assert_eq!(status, FMI3_ERROR);
        instance.last_message()
    };
    assert_eq!(
        refused_set_interval(&clocked().instantiate("reasons")),
        "fmi3SetIntervalDecimal: not supported: the clock's interval is fixed by the FMU's parameters (intervalVariability fixed without intervalDecimal): fmi3GetIntervalDecimal gives it"
    );
    assert_eq!(
        refused_set_interval(&Api::in_process::<PdController>().instantiate("plain")),
        "fmi3SetIntervalDecimal: not supported: this FMU has no clocks"
    );
}
