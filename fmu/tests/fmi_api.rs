//! The exported FMI 2.0 functions of BalancingRobot, called in-process: life cycle, the
//! state machine, argument checks, FMU states, several instances and threads.

use fmi2_export::types::*;
use fmi2_testing::{Api, Slave};

fn api() -> Api {
    Api::in_process::<balancing_robot::BalancingRobot>()
}

fn plant() -> Slave {
    api().instantiate("plant")
}

/// Outputs that must match bitwise between equivalent runs.
fn outputs(slave: &Slave) -> Vec<u64> {
    let mut bits: Vec<u64> = ["p", "theta", "p_dot", "theta_dot", "drive_force", "gyro_bias"]
        .iter()
        .map(|n| slave.real(n).to_bits())
        .collect();
    bits.extend(
        [
            "ir_front_left",
            "ir_front_right",
            "ir_back_left",
            "ir_back_right",
            "encoder_left",
            "gyro",
            "accelerometer_x",
            "accelerometer_z",
        ]
        .iter()
        .map(|n| slave.integer(n) as u64),
    );
    bits
}

fn steps(slave: &Slave, from: u32, to: u32) {
    for step in from..to {
        assert_eq!(
            slave.step(f64::from(step) * 0.001, 0.001),
            FMI2_OK,
            "{:?}",
            slave.take_log()
        );
    }
}

/// A realistic run: sensors with noise, a tilt, a motor command that varies.
fn drive(slave: &Slave, from: u32, to: u32) {
    for step in from..to {
        slave.set_real("motor_command", 40.0 * (f64::from(step) * 0.01).sin());
        steps(slave, step, step + 1);
    }
}

#[test]
fn full_life_cycle() {
    let slave = plant();
    assert_eq!(slave.set_real("theta0", 0.05), FMI2_OK);
    assert_eq!(slave.setup(0.0, Some(1.0)), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK);
    // Outputs are valid in Initialization Mode and follow parameters set there.
    assert_eq!(slave.real("theta"), 0.05);
    assert_eq!(slave.set_real("theta0", 0.02), FMI2_OK);
    assert_eq!(slave.real("theta"), 0.02);
    assert_eq!(slave.set_real("motor_command", 5.0), FMI2_OK);
    assert_eq!(slave.exit_init(), FMI2_OK);
    steps(&slave, 0, 1000);
    assert!(slave.real("theta").abs() > 0.02);
    assert_eq!(slave.terminate(), FMI2_OK);
    assert!(slave.real("theta").is_finite(), "outputs readable after terminate");
    assert_eq!(slave.reset(), FMI2_OK);
    slave.initialize();
    assert_eq!(slave.real("theta"), 0.0, "reset restores the start values");
    steps(&slave, 0, 10);
}

#[test]
fn illegal_call_sequences_answer_error() {
    let slave = plant();
    let mut value = 0.0;
    let vr = slave.vr("theta");
    // Before initialization.
    assert_eq!(slave.step(0.0, 0.001), FMI2_ERROR);
    assert!(
        slave.last_message().contains("illegal call sequence"),
        "{}",
        slave.last_message()
    );
    assert_eq!(
        unsafe { (slave.api.get_real)(slave.component, &vr, 1, &mut value) },
        FMI2_ERROR
    );
    assert_eq!(slave.exit_init(), FMI2_ERROR);
    assert_eq!(slave.terminate(), FMI2_ERROR);
    // In Initialization Mode.
    assert_eq!(slave.enter_init(), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_ERROR);
    assert_eq!(slave.setup(0.0, None), FMI2_ERROR);
    assert_eq!(slave.step(0.0, 0.001), FMI2_ERROR);
    assert_eq!(slave.exit_init(), FMI2_OK);
    // Stepping.
    assert_eq!(slave.exit_init(), FMI2_ERROR);
    assert_eq!(slave.enter_init(), FMI2_ERROR);
    assert_eq!(
        slave.set_real("M", 1.0),
        FMI2_ERROR,
        "fixed parameter after initialization"
    );
    assert!(slave.last_message().contains("\"M\""), "{}", slave.last_message());
    assert_eq!(slave.set_real("theta", 1.0), FMI2_ERROR, "outputs cannot be set");
    assert_eq!(unsafe { (slave.api.cancel_step)(slave.component) }, FMI2_ERROR);
    let order = 1;
    let status = unsafe { (slave.api.get_real_output_derivatives)(slave.component, &vr, 1, &order, &mut value) };
    assert_eq!(status, FMI2_ERROR);
    assert!(
        slave.last_message().contains("not supported"),
        "{}",
        slave.last_message()
    );
    // Wrong types and unknown value references.
    let ir = slave.vr("ir_front_left");
    assert_eq!(
        unsafe { (slave.api.get_real)(slave.component, &ir, 1, &mut value) },
        FMI2_ERROR
    );
    assert!(
        slave.last_message().contains("ir_front_left"),
        "{}",
        slave.last_message()
    );
    assert_eq!(
        unsafe { (slave.api.get_real)(slave.component, &9999, 1, &mut value) },
        FMI2_ERROR
    );
    assert_eq!(
        unsafe { (slave.api.get_real)(slave.component, std::ptr::null(), 1, &mut value) },
        FMI2_ERROR
    );
    // After termination.
    assert_eq!(slave.terminate(), FMI2_OK);
    assert_eq!(slave.step(0.0, 0.001), FMI2_ERROR);
    assert_eq!(slave.set_real("motor_command", 1.0), FMI2_ERROR);
    // A refused call changes nothing: the instance still works after a reset.
    assert_eq!(slave.reset(), FMI2_OK);
    slave.initialize();
    steps(&slave, 0, 5);
}

#[test]
fn communication_points_and_step_sizes_are_checked() {
    let slave = plant();
    slave.initialize();
    assert_eq!(slave.step(0.0, 0.0), FMI2_ERROR);
    assert!(
        slave.last_message().contains("communicationStepSize"),
        "{}",
        slave.last_message()
    );
    assert_eq!(slave.step(0.0, -0.001), FMI2_ERROR);
    assert_eq!(slave.step(0.0, f64::NAN), FMI2_ERROR);
    assert_eq!(slave.step(0.5, 0.001), FMI2_ERROR);
    assert!(
        slave.last_message().contains("does not match"),
        "{}",
        slave.last_message()
    );
    // Floating-point accumulation and tiny extra steps are accepted.
    assert_eq!(slave.step(1e-14, 0.001), FMI2_OK);
    assert_eq!(slave.step(0.001 + 1e-13, 1.03e-13), FMI2_OK);
    // An undefined stop time is not enforced.
    assert_eq!(slave.step(0.001, 100.0), FMI2_OK);
    // A defined one is.
    let bounded = plant();
    assert_eq!(bounded.setup(0.0, Some(0.01)), FMI2_OK);
    assert_eq!(bounded.enter_init(), FMI2_OK);
    assert_eq!(bounded.exit_init(), FMI2_OK);
    assert_eq!(bounded.step(0.0, 0.01), FMI2_OK);
    assert_eq!(bounded.step(0.01, 0.001), FMI2_ERROR);
    assert!(
        bounded.last_message().contains("stopTime"),
        "{}",
        bounded.last_message()
    );
}

#[test]
fn nan_and_infinite_inputs_are_refused_and_change_nothing() {
    let slave = plant();
    slave.initialize();
    assert_eq!(slave.set_real("motor_command", 12.0), FMI2_OK);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(slave.set_real("motor_command", bad), FMI2_ERROR);
        let message = slave.last_message();
        assert!(
            message.contains("motor_command") && message.contains("not a finite number"),
            "{message}"
        );
    }
    assert_eq!(slave.set_real("external_force", f64::NAN), FMI2_ERROR);
    // Several values at once: one bad value refuses the whole call.
    let vrs = [slave.vr("external_force"), slave.vr("disturbance_force")];
    let values = [1.0, f64::NAN];
    assert_eq!(
        unsafe { (slave.api.set_real)(slave.component, vrs.as_ptr(), 2, values.as_ptr()) },
        FMI2_ERROR
    );
    // The motor controller takes the command at its next refresh (20 ms).
    steps(&slave, 0, 21);
    assert!(
        (slave.real("motor_voltage") - 7.2 * 12.0 / 84.0).abs() < 1e-12,
        "the last good command is still in force"
    );
}

#[test]
fn invalid_parameters_are_refused_with_a_clear_message() {
    let slave = plant();
    assert_eq!(slave.set_real("M", -0.5), FMI2_ERROR);
    assert!(
        slave.last_message().contains("\"M\"") && slave.last_message().contains("allowed range"),
        "{}",
        slave.last_message()
    );
    assert_eq!(slave.set_integer("adc_bits", 40), FMI2_ERROR);
    assert!(slave.last_message().contains("adc_bits"));
    // Zero is inside the declared range of a length but not physically possible.
    assert_eq!(slave.set_real("wheel_radius", 0.0), FMI2_ERROR);
    assert_eq!(
        slave.last_message(),
        "fmi2SetReal: variable \"wheel_radius\" cannot be set to 0.0: it must be greater than 0"
    );
    // A rule between parameters is checked when initialization starts: a motor needs a
    // winding resistance, a disabled one does not.
    assert_eq!(slave.set_real("motor_resistance", 0.0), FMI2_OK);
    assert_eq!(slave.setup(0.0, None), FMI2_OK);
    assert_eq!(
        slave.refused_init(),
        "fmi2EnterInitializationMode: parameter motor_resistance must be greater than 0, got 0"
    );
    // Fixing the parameter lets the instance go on.
    assert_eq!(slave.set_real("motor_resistance", 1.5), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK);
    assert_eq!(slave.set_real("theta0", 2.0), FMI2_OK);
    assert_eq!(slave.exit_init(), FMI2_ERROR);
    assert!(
        slave.last_message().contains("tip_over_angle"),
        "{}",
        slave.last_message()
    );
    let motor_off = plant();
    assert_eq!(motor_off.set_boolean("motor_enabled", false), FMI2_OK);
    assert_eq!(motor_off.set_real("motor_resistance", 0.0), FMI2_OK);
    motor_off.initialize();
}

#[test]
fn wrong_guid_and_model_exchange_are_refused() {
    let api = api();
    let (slave, log) = api.instantiate_with("plant", "{00000000-0000-0000-0000-000000000000}", false);
    assert!(slave.is_none());
    assert!(
        log.iter().any(|l| l.status == FMI2_ERROR && l.message.contains("GUID")),
        "{log:?}"
    );
    let guid = std::ffi::CString::new(api.guid()).unwrap();
    // NULL resource location, NULL allocators and no logger at all, with logging on or off.
    let instantiate = |name: &std::ffi::CStr, kind: fmi2Type, logging_on: fmi2Boolean| {
        // SAFETY: every pointer is a live C string or NULL, `NO_LOGGER` is static.
        unsafe {
            (api.instantiate)(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                std::ptr::null(),
                &NO_LOGGER,
                0,
                logging_on,
            )
        }
    };
    assert!(instantiate(c"me", FMI2_MODEL_EXCHANGE, 0).is_null());
    let component = instantiate(c"a path/like name", FMI2_CO_SIMULATION, 1);
    assert!(!component.is_null());
    // SAFETY: `component` came from this library's `fmi2Instantiate` and is freed once.
    unsafe { (api.free_instance)(component) };
}

const NO_LOGGER: fmi2CallbackFunctions = fmi2CallbackFunctions {
    logger: None,
    allocateMemory: None,
    freeMemory: None,
    stepFinished: None,
    componentEnvironment: std::ptr::null_mut(),
};

#[test]
fn fmu_state_round_trips_to_identical_outputs() {
    let slave = plant();
    slave.set_real("theta0", 0.03);
    slave.initialize();
    drive(&slave, 0, 300);
    let saved = slave.get_state();
    drive(&slave, 300, 600);
    let first = outputs(&slave);
    assert_eq!(slave.set_state(&saved), FMI2_OK);
    drive(&slave, 300, 600);
    assert_eq!(outputs(&slave), first, "restored state continues identically");
    // Serialized into another instance.
    let bytes = slave.serialize(&saved);
    let other = plant();
    other.initialize();
    let copy = other.deserialize(&bytes).expect("deserialize");
    assert_eq!(other.set_state(&copy), FMI2_OK);
    drive(&other, 300, 600);
    assert_eq!(outputs(&other), first, "deserialized state continues identically");
    assert_eq!(other.free_state(copy), FMI2_OK);
    // Corrupt data is refused.
    assert_eq!(other.deserialize(&bytes[..bytes.len() / 2]), Err(FMI2_ERROR));
    assert!(
        other.last_message().contains("not a serialized state"),
        "{}",
        other.last_message()
    );
    assert_eq!(slave.free_state(saved), FMI2_OK);
}

/// An instance alone: started at `theta0` with noise seed `seed`, driven for `steps` steps.
fn solo_run(theta0: f64, seed: i32, steps: u32) -> Vec<u64> {
    let slave = plant();
    slave.set_real("theta0", theta0);
    slave.set_integer("noise_seed", seed);
    slave.initialize();
    drive(&slave, 0, steps);
    outputs(&slave)
}

#[test]
fn two_instances_do_not_interfere() {
    let (first, second) = (plant(), plant());
    first.set_real("theta0", 0.01);
    second.set_real("theta0", 0.04);
    second.set_integer("noise_seed", 9);
    first.initialize();
    second.initialize();
    for step in 0..500 {
        drive(&first, step, step + 1);
        drive(&second, step, step + 1);
    }
    assert_eq!(outputs(&first), solo_run(0.01, 1, 500), "noise_seed starts at 1");
    assert_eq!(outputs(&second), solo_run(0.04, 9, 500));
}

#[test]
fn instances_on_eight_threads_match_serial_runs_bitwise() {
    let run = |index: u32| solo_run(0.01 * f64::from(index), index as i32, 1000);
    let serial: Vec<_> = (0..8).map(run).collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        (0..8)
            .map(|index| scope.spawn(move || run(index)))
            .collect::<Vec<_>>()
            .into_iter()
            .map(|handle| handle.join().unwrap())
            .collect()
    });
    assert_eq!(serial, parallel);
}

#[test]
fn debug_logging_categories() {
    let slave = plant();
    assert_eq!(slave.set_debug_logging(true, &["logCalls"]), FMI2_OK);
    slave.initialize();
    assert!(
        slave
            .take_log()
            .iter()
            .any(|l| l.category == "logCalls" && l.message.contains("fmi2EnterInitializationMode"))
    );
    assert_eq!(slave.set_debug_logging(true, &["noSuchCategory"]), FMI2_ERROR);
    assert!(slave.last_message().contains("noSuchCategory"));
    assert_eq!(slave.set_debug_logging(false, &[]), FMI2_OK);
    slave.take_log();
    steps(&slave, 0, 3);
    assert!(slave.take_log().is_empty(), "logging off: no call trace");
    // A '%' in a message must arrive as text, not as a format directive.
    assert_eq!(slave.set_real("motor_command", f64::NAN), FMI2_ERROR);
    assert!(slave.last_message().contains("NaN"));
}

#[test]
fn random_call_sequences_never_crash_or_panic() {
    let walk = fmi2_testing::random_call_sequences(&api(), 0x5eed, fmi2_testing::walk_sequences(), 40)
        .unwrap_or_else(|e| panic!("{e}"));
    println!(
        "{walk:?} of {} sequences of 40 random calls",
        fmi2_testing::walk_sequences()
    );
    assert!(
        walk.ok > 10_000 && walk.steps > 1_000,
        "the random walk should make progress: {walk:?}"
    );
}

/// The description the FMU hands out is the checked-in `modelDescription/BalancingRobot.xml`
/// byte for byte: every row of the table, its dependencies included, as published.
#[test]
fn the_generated_description_is_the_checked_in_one() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../modelDescription/BalancingRobot.xml");
    let checked_in = std::fs::read_to_string(path).unwrap();
    assert!(
        api().model_description_text() == checked_in,
        "run cargo xtask package to see the difference"
    );
}

/// The encoders count from where the wheels stand at the start: a robot started tilted
/// reads 0 until its wheels turn.
#[test]
fn the_encoders_start_at_zero_whatever_the_initial_tilt() {
    for theta0 in [0.0, 0.1, -0.2] {
        let slave = plant();
        assert_eq!(slave.set_real("theta0", theta0), FMI2_OK);
        slave.initialize();
        assert_eq!(
            (slave.integer("encoder_left"), slave.integer("encoder_right")),
            (0, 0),
            "theta0 = {theta0}"
        );
    }
}

/// The shortest event period the plant schedules is 1 µs: a period of exactly that is
/// taken, and for the averaged IR timing it is then the output delay that no longer fits.
#[test]
fn event_periods_of_exactly_the_shortest_are_taken() {
    let slave = plant();
    assert_eq!(slave.set_real("motor_update_period", 1e-6), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK, "{}", slave.last_message());
    let slave = plant();
    assert_eq!(slave.set_integer("ir_timing", 2), FMI2_OK);
    assert_eq!(slave.set_real("ir_period_spread", 0.0), FMI2_OK);
    assert_eq!(slave.set_real("ir_update_period", 1e-6), FMI2_OK);
    assert_eq!(
        slave.refused_init(),
        "fmi2EnterInitializationMode: ir_output_delay = 0.005 must be shorter than the shortest measuring period, ir_update_period - ir_period_spread = 1e-6"
    );
}

/// A GP2D120 looks down at the floor from above the axle; a Line Tracker from a few mm,
/// below it: the height rule is the GP2D120's alone.
#[test]
fn only_a_gp2d120_must_be_mounted_above_the_axle() {
    let slave = plant();
    assert_eq!(slave.set_real("wheel_radius", 0.04), FMI2_OK);
    assert_eq!(slave.set_real("ir_sensor_height", 0.005), FMI2_OK);
    assert_eq!(
        slave.refused_init(),
        "fmi2EnterInitializationMode: ir_sensor_height = 0.005 must be above the axle (wheel_radius = 0.04)"
    );
    let slave = plant();
    assert_eq!(
        slave.set_integer("ir_sensor_type", robot_physics::sensors::LINE_TRACKER_TYPE),
        FMI2_OK
    );
    assert_eq!(slave.set_real("ir_sensor_height", 0.005), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK, "{}", slave.last_message());
}
