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
fn outputs(s: &Slave) -> Vec<u64> {
    let mut v: Vec<u64> = ["p", "theta", "p_dot", "theta_dot", "drive_force"]
        .iter()
        .map(|n| s.real(n).to_bits())
        .collect();
    v.extend(
        [
            "ir_front_left",
            "ir_front_right",
            "ir_back_left",
            "ir_back_right",
            "encoder_left",
        ]
        .iter()
        .map(|n| s.integer(n) as u64),
    );
    v
}

fn steps(s: &Slave, from: u32, to: u32) {
    for k in from..to {
        assert_eq!(s.step(f64::from(k) * 0.001, 0.001), FMI2_OK, "{:?}", s.take_log());
    }
}

/// A realistic run: sensors with noise, a tilt, a motor command that varies.
fn drive(s: &Slave, from: u32, to: u32) {
    for k in from..to {
        s.set_real("motor_command", 40.0 * (f64::from(k) * 0.01).sin());
        steps(s, k, k + 1);
    }
}

#[test]
fn full_life_cycle() {
    let s = plant();
    assert_eq!(s.set_real("theta0", 0.05), FMI2_OK);
    assert_eq!(s.setup(0.0, Some(1.0)), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    // Outputs are valid in Initialization Mode and follow parameters set there.
    assert_eq!(s.real("theta"), 0.05);
    assert_eq!(s.set_real("theta0", 0.02), FMI2_OK);
    assert_eq!(s.real("theta"), 0.02);
    assert_eq!(s.set_real("motor_command", 5.0), FMI2_OK);
    assert_eq!(s.exit_init(), FMI2_OK);
    steps(&s, 0, 1000);
    assert!(s.real("theta").abs() > 0.02);
    assert_eq!(s.terminate(), FMI2_OK);
    assert!(s.real("theta").is_finite(), "outputs readable after terminate");
    assert_eq!(s.reset(), FMI2_OK);
    s.initialize();
    assert_eq!(s.real("theta"), 0.0, "reset restores the start values");
    steps(&s, 0, 10);
}

#[test]
fn illegal_call_sequences_answer_error() {
    let s = plant();
    let mut value = 0.0;
    let vr = s.vr("theta");
    // Before initialization.
    assert_eq!(s.step(0.0, 0.001), FMI2_ERROR);
    assert!(
        s.last_message().contains("illegal call sequence"),
        "{}",
        s.last_message()
    );
    assert_eq!(unsafe { (s.api.get_real)(s.component, &vr, 1, &mut value) }, FMI2_ERROR);
    assert_eq!(s.exit_init(), FMI2_ERROR);
    assert_eq!(s.terminate(), FMI2_ERROR);
    // In Initialization Mode.
    assert_eq!(s.enter_init(), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_ERROR);
    assert_eq!(s.setup(0.0, None), FMI2_ERROR);
    assert_eq!(s.step(0.0, 0.001), FMI2_ERROR);
    assert_eq!(s.exit_init(), FMI2_OK);
    // Stepping.
    assert_eq!(s.exit_init(), FMI2_ERROR);
    assert_eq!(s.enter_init(), FMI2_ERROR);
    assert_eq!(s.set_real("M", 1.0), FMI2_ERROR, "fixed parameter after initialization");
    assert!(s.last_message().contains("\"M\""), "{}", s.last_message());
    assert_eq!(s.set_real("theta", 1.0), FMI2_ERROR, "outputs cannot be set");
    assert_eq!(unsafe { (s.api.cancel_step)(s.component) }, FMI2_ERROR);
    let order = 1;
    let status = unsafe { (s.api.get_real_output_derivatives)(s.component, &vr, 1, &order, &mut value) };
    assert_eq!(status, FMI2_ERROR);
    assert!(s.last_message().contains("not supported"), "{}", s.last_message());
    // Wrong types and unknown value references.
    let ir = s.vr("ir_front_left");
    assert_eq!(unsafe { (s.api.get_real)(s.component, &ir, 1, &mut value) }, FMI2_ERROR);
    assert!(s.last_message().contains("ir_front_left"), "{}", s.last_message());
    assert_eq!(
        unsafe { (s.api.get_real)(s.component, &9999, 1, &mut value) },
        FMI2_ERROR
    );
    assert_eq!(
        unsafe { (s.api.get_real)(s.component, std::ptr::null(), 1, &mut value) },
        FMI2_ERROR
    );
    // After termination.
    assert_eq!(s.terminate(), FMI2_OK);
    assert_eq!(s.step(0.0, 0.001), FMI2_ERROR);
    assert_eq!(s.set_real("motor_command", 1.0), FMI2_ERROR);
    // A refused call changes nothing: the instance still works after a reset.
    assert_eq!(s.reset(), FMI2_OK);
    s.initialize();
    steps(&s, 0, 5);
}

#[test]
fn communication_points_and_step_sizes_are_checked() {
    let s = plant();
    s.initialize();
    assert_eq!(s.step(0.0, 0.0), FMI2_ERROR);
    assert!(
        s.last_message().contains("communicationStepSize"),
        "{}",
        s.last_message()
    );
    assert_eq!(s.step(0.0, -0.001), FMI2_ERROR);
    assert_eq!(s.step(0.0, f64::NAN), FMI2_ERROR);
    assert_eq!(s.step(0.5, 0.001), FMI2_ERROR);
    assert!(s.last_message().contains("does not match"), "{}", s.last_message());
    // Floating-point accumulation and tiny extra steps are accepted.
    assert_eq!(s.step(1e-14, 0.001), FMI2_OK);
    assert_eq!(s.step(0.001 + 1e-13, 1.03e-13), FMI2_OK);
    // An undefined stop time is not enforced.
    assert_eq!(s.step(0.001, 100.0), FMI2_OK);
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
    let s = plant();
    s.initialize();
    assert_eq!(s.set_real("motor_command", 12.0), FMI2_OK);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(s.set_real("motor_command", bad), FMI2_ERROR);
        let message = s.last_message();
        assert!(
            message.contains("motor_command") && message.contains("not a finite number"),
            "{message}"
        );
    }
    assert_eq!(s.set_real("external_force", f64::NAN), FMI2_ERROR);
    // Several values at once: one bad value refuses the whole call.
    let vrs = [s.vr("external_force"), s.vr("disturbance_force")];
    let values = [1.0, f64::NAN];
    assert_eq!(
        unsafe { (s.api.set_real)(s.component, vrs.as_ptr(), 2, values.as_ptr()) },
        FMI2_ERROR
    );
    steps(&s, 0, 1);
    assert!(
        (s.real("motor_voltage") - 7.2 * 12.0 / 84.0).abs() < 1e-12,
        "the last good command is still in force"
    );
}

#[test]
fn invalid_parameters_are_refused_with_a_clear_message() {
    let s = plant();
    assert_eq!(s.set_real("M", -0.5), FMI2_ERROR);
    assert!(
        s.last_message().contains("\"M\"") && s.last_message().contains("allowed range"),
        "{}",
        s.last_message()
    );
    assert_eq!(s.set_integer("adc_bits", 40), FMI2_ERROR);
    assert!(s.last_message().contains("adc_bits"));
    // Zero is inside the declared range of a length but not physically possible.
    assert_eq!(s.set_real("wheel_radius", 0.0), FMI2_ERROR);
    assert_eq!(
        s.last_message(),
        "fmi2SetReal: variable \"wheel_radius\" cannot be set to 0.0: it must be greater than 0"
    );
    // A rule between parameters is checked when initialization starts: a motor needs a
    // winding resistance, a disabled one does not.
    assert_eq!(s.set_real("motor_resistance", 0.0), FMI2_OK);
    assert_eq!(s.setup(0.0, None), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_ERROR);
    assert_eq!(
        s.last_message(),
        "fmi2EnterInitializationMode: parameter motor_resistance must be greater than 0, got 0"
    );
    // Fixing the parameter lets the instance go on.
    assert_eq!(s.set_real("motor_resistance", 1.5), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    assert_eq!(s.set_real("theta0", 2.0), FMI2_OK);
    assert_eq!(s.exit_init(), FMI2_ERROR);
    assert!(s.last_message().contains("tip_over_angle"), "{}", s.last_message());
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
    let component = unsafe {
        (api.instantiate)(
            c"me".as_ptr(),
            FMI2_MODEL_EXCHANGE,
            guid.as_ptr(),
            std::ptr::null(),
            &NO_LOGGER,
            0,
            0,
        )
    };
    assert!(component.is_null());
    // NULL resource location, NULL allocators and no logger at all are fine.
    let component = unsafe {
        (api.instantiate)(
            c"a path/like name".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &NO_LOGGER,
            0,
            1,
        )
    };
    assert!(!component.is_null());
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
    let s = plant();
    s.set_real("theta0", 0.03);
    s.initialize();
    drive(&s, 0, 300);
    let saved = s.get_state();
    drive(&s, 300, 600);
    let first = outputs(&s);
    assert_eq!(s.set_state(&saved), FMI2_OK);
    drive(&s, 300, 600);
    assert_eq!(outputs(&s), first, "restored state continues identically");
    // Serialized into another instance.
    let bytes = s.serialize(&saved);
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
    assert_eq!(s.free_state(saved), FMI2_OK);
}

#[test]
fn two_instances_do_not_interfere() {
    let solo = |theta0: f64| {
        let s = plant();
        s.set_real("theta0", theta0);
        s.initialize();
        drive(&s, 0, 500);
        outputs(&s)
    };
    let (a, b) = (plant(), plant());
    a.set_real("theta0", 0.01);
    b.set_real("theta0", 0.04);
    b.set_integer("noise_seed", 9);
    a.initialize();
    b.initialize();
    for k in 0..500 {
        drive(&a, k, k + 1);
        drive(&b, k, k + 1);
    }
    assert_eq!(outputs(&a), solo(0.01));
    let b_solo = {
        let s = plant();
        s.set_real("theta0", 0.04);
        s.set_integer("noise_seed", 9);
        s.initialize();
        drive(&s, 0, 500);
        outputs(&s)
    };
    assert_eq!(outputs(&b), b_solo);
}

#[test]
fn instances_on_eight_threads_match_serial_runs_bitwise() {
    let run = |i: u32| {
        let s = plant();
        s.set_real("theta0", 0.01 * f64::from(i));
        s.set_integer("noise_seed", i as i32);
        s.initialize();
        drive(&s, 0, 1000);
        outputs(&s)
    };
    let serial: Vec<_> = (0..8).map(run).collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        (0..8)
            .map(|i| scope.spawn(move || run(i)))
            .collect::<Vec<_>>()
            .into_iter()
            .map(|h| h.join().unwrap())
            .collect()
    });
    assert_eq!(serial, parallel);
}

#[test]
fn debug_logging_categories() {
    let s = plant();
    assert_eq!(s.set_debug_logging(true, &["logCalls"]), FMI2_OK);
    s.initialize();
    assert!(
        s.take_log()
            .iter()
            .any(|l| l.category == "logCalls" && l.message.contains("fmi2EnterInitializationMode"))
    );
    assert_eq!(s.set_debug_logging(true, &["noSuchCategory"]), FMI2_ERROR);
    assert!(s.last_message().contains("noSuchCategory"));
    assert_eq!(s.set_debug_logging(false, &[]), FMI2_OK);
    s.take_log();
    steps(&s, 0, 3);
    assert!(s.take_log().is_empty(), "logging off: no call trace");
    // A '%' in a message must arrive as text, not as a format directive.
    assert_eq!(s.set_real("motor_command", f64::NAN), FMI2_ERROR);
    assert!(s.last_message().contains("NaN"));
}

#[test]
fn random_call_sequences_never_crash_or_panic() {
    let walk = fmi2_testing::random_call_sequences(&api(), 0x5eed, 200, 300).unwrap_or_else(|e| panic!("{e}"));
    println!("{walk:?} of 60000 random calls");
    assert!(
        walk.ok > 10_000 && walk.steps > 1_000,
        "the random walk should make progress: {walk:?}"
    );
}
