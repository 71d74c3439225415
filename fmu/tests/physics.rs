//! The plant's behaviour through its exported FMI functions, against values worked out by
//! hand or from the linearised model.

use balancing_robot::dynamics::{Pendulum, State};
use fmi2_testing::{Api, Slave};

fn plant() -> Slave {
    Api::in_process::<balancing_robot::BalancingRobot>().instantiate("plant")
}

/// A plant for a clean mechanical test (no motors, no sensor noise, hold or latency) with
/// the given parameters set, not yet initialized.
fn ideal_free(parameters: &[(&str, f64)]) -> Slave {
    let slave = plant();
    assert_eq!(slave.set_boolean("motor_enabled", false), 0);
    assert_eq!(slave.set_real("ir_noise_std", 0.0), 0);
    assert_eq!(slave.set_real("ir_update_period", 0.0), 0);
    assert_eq!(slave.set_real("ir_latency", 0.0), 0);
    for (name, value) in parameters {
        assert_eq!(slave.set_real(name, *value), 0, "{name} = {value}");
    }
    slave
}

fn tutorial(friction: f64) -> Pendulum {
    Pendulum {
        base_mass: 0.5,
        body_mass: 0.2,
        inertia: 0.006,
        length: 0.3,
        friction,
        gravity: 9.8,
    }
}

fn state(slave: &Slave) -> State {
    State {
        p: slave.real("p"),
        theta: slave.real("theta"),
        p_dot: slave.real("p_dot"),
        theta_dot: slave.real("theta_dot"),
    }
}

/// Runs `steps` steps of `size` from t = 0, calling `each` after every step with the time.
fn run(slave: &Slave, size: f64, steps: u32, each: impl FnMut(f64)) {
    run_from(slave, 0.0, size, steps, each)
}

fn run_from(slave: &Slave, start: f64, size: f64, steps: u32, mut each: impl FnMut(f64)) {
    for step in 0..steps {
        let time = start + f64::from(step) * size;
        assert_eq!(slave.step(time, size), 0, "step at {time}: {:?}", slave.take_log());
        each(start + f64::from(step + 1) * size);
    }
}

#[test]
fn energy_is_conserved_without_friction_and_motors() {
    // tip_over_angle 10: the robot never falls, the body swings right round
    let slave = ideal_free(&[("b", 0.0), ("tip_over_angle", 10.0), ("theta0", 0.5)]);
    slave.initialize();
    let pendulum = tutorial(0.0);
    let e0 = pendulum.energy(&state(&slave));
    let mut worst: f64 = 0.0;
    run(&slave, 0.001, 10_000, |_| {
        worst = worst.max((pendulum.energy(&state(&slave)) - e0).abs() / e0.abs())
    });
    assert!(
        state(&slave).theta.abs() > 3.0,
        "the body should have swung through the bottom"
    );
    println!("relative energy drift over 10 s: {worst:e}");
    assert!(worst < 1e-6, "relative energy drift {worst:e} over 10 s");
}

#[test]
fn friction_dissipates_energy() {
    let slave = ideal_free(&[("tip_over_angle", 10.0), ("theta0", 0.5)]);
    slave.initialize();
    let pendulum = tutorial(0.1);
    let mut previous = pendulum.energy(&state(&slave));
    let e0 = previous;
    run(&slave, 0.01, 1000, |time| {
        let energy = pendulum.energy(&state(&slave));
        assert!(
            energy <= previous + 1e-9,
            "energy rose at t = {time}: {previous} -> {energy}"
        );
        previous = energy;
    });
    assert!(previous < e0 - 0.01, "energy should decay: {e0} -> {previous}");
}

#[test]
fn small_tilt_grows_at_the_unstable_pole() {
    let slave = ideal_free(&[("theta0", 1e-7)]);
    slave.initialize();
    let mut theta = Vec::new();
    run(&slave, 0.001, 2000, |_| theta.push(slave.real("theta")));
    // After 1 s the stable modes have died out: θ grows like e^{5.5651 t}.
    let rate = (theta[1999] / theta[999]).ln() / 1.0;
    println!("growth rate of a 1e-7 rad tilt between 1 s and 2 s: {rate}");
    assert!((rate - 5.5651).abs() < 0.01, "growth rate {rate}, unstable pole 5.5651");
    assert!(theta[1999] < 0.01, "still linear: {}", theta[1999]);
}

#[test]
fn ir_readings_match_the_geometry_and_adc_worked_by_hand() {
    let slave = ideal_free(&[("theta0", 0.1)]);
    assert_eq!(slave.setup(0.0, None), 0);
    assert_eq!(slave.enter_init(), 0);
    // Rays 0.1052718 m (front) and 0.0952383 m (back); V = 0.1038/d + 0.055 = 1.04102 V and
    // 1.14490 V; 12 bits over 5 V: 852.59 -> 853 and 937.67 -> 938 counts.
    assert_eq!(slave.integer("ir_front_left"), 853);
    assert_eq!(slave.integer("ir_front_right"), 853);
    assert_eq!(slave.integer("ir_back_left"), 938);
    assert_eq!(slave.integer("ir_back_right"), 938);
    // A mounting offset of +5 mm on one sensor: 0.1102718 m -> 0.99631 V -> 816.0 counts.
    assert_eq!(slave.set_real("ir_offset_front_left", 0.005), 0);
    assert_eq!(slave.integer("ir_front_left"), 816);
}

#[test]
fn ir_readings_are_held_between_updates() {
    let slave = ideal_free(&[("ir_update_period", 0.038), ("theta0", 0.05)]);
    slave.initialize();
    let mut last = slave.integer("ir_front_left");
    let mut changes = Vec::new();
    run(&slave, 0.001, 400, |t| {
        let now = slave.integer("ir_front_left");
        if now != last {
            changes.push(t);
        }
        last = now;
    });
    assert!(
        changes.len() >= 5,
        "the falling body should change the reading: {changes:?}"
    );
    for time in changes {
        let updates = (time / 0.038).round();
        assert!(
            (time - updates * 0.038).abs() < 1e-9,
            "reading changed at t = {time}, not a multiple of 38 ms"
        );
    }
}

#[test]
fn ir_noise_has_the_set_statistics() {
    // g = 0: nothing moves, the readings differ by noise alone
    let slave = ideal_free(&[("g", 0.0), ("ir_noise_std", 0.01)]);
    slave.initialize();
    let mut samples = Vec::new();
    run(&slave, 0.001, 20_000, |_| {
        samples.push(f64::from(slave.integer("ir_back_right")))
    });
    let count = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / count;
    let std = (samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (count - 1.0)).sqrt();
    // 0.10 m -> 1.093 V -> 895.167 counts; σ = 0.01 V = 8.19 counts, plus rounding (1/12 count²).
    let expected_std = (8.19f64.powi(2) + 1.0 / 12.0).sqrt();
    assert!((mean - 895.167).abs() < 0.25, "mean {mean}");
    assert!(
        (std / expected_std - 1.0).abs() < 0.03,
        "std {std}, expected {expected_std}"
    );
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let record = |seed: i32| {
        let slave = plant();
        slave.set_integer("noise_seed", seed);
        slave.set_real("theta0", 0.01);
        slave.initialize();
        let mut out = Vec::new();
        run(&slave, 0.001, 500, |_| {
            out.push((
                slave.integer("ir_front_left"),
                slave.integer("ir_back_right"),
                slave.real("theta"),
            ))
        });
        out
    };
    assert_eq!(record(3), record(3));
    assert_ne!(record(3), record(4));
}

#[test]
fn encoder_ticks_follow_the_wheel_worked_by_hand() {
    // g = 0, b = 0: it coasts at p_dot0 = 0.1 m/s, body upright
    let slave = ideal_free(&[("g", 0.0), ("b", 0.0), ("p_dot0", 0.1)]);
    slave.initialize();
    run(&slave, 0.001, 1000, |_| {});
    // 0.1 m on a 0.0508 m wheel: 1.9685 rad = 112.79 ticks at 360/rev -> 112.
    assert!((slave.real("p") - 0.1).abs() < 1e-12);
    assert_eq!(slave.integer("encoder_left"), 112);
    assert_eq!(slave.integer("encoder_right"), 112);
}

#[test]
fn backlash_delays_the_drive_until_the_gap_closes() {
    let start = |backlash: f64| {
        let slave = plant();
        slave.set_real("g", 0.0);
        slave.set_real("backlash", backlash);
        // The command acts at once, not at the motor controller's next 20 ms refresh.
        slave.set_real("motor_update_period", 0.0);
        slave.initialize();
        slave.set_real("motor_command", 42.0); // 3.6 V
        slave
    };
    // With 0.05 rad of play the motor side starts mid-gap and turns at 3.6/0.6875 = 5.236
    // rad/s, so it needs 0.025/5.236 = 4.77 ms to reach the teeth: no force until then.
    let slave = start(0.05);
    run(&slave, 0.001, 4, |_| {});
    assert_eq!(slave.real("drive_force"), 0.0);
    assert_eq!(slave.real("p"), 0.0);
    run_from(&slave, 0.004, 0.001, 2, |_| {});
    assert!(
        slave.real("drive_force") > 20.0,
        "engaged by 6 ms: {}",
        slave.real("drive_force")
    );
    // Without play the first step already pushes with 2·(0.348/1.5·3.6)/0.0508 = 32.88 N (at rest).
    let rigid = start(0.0);
    run(&rigid, 0.001, 1, |_| {});
    assert!(
        (rigid.real("drive_force") - 32.88).abs() < 1.0,
        "{}",
        rigid.real("drive_force")
    );
}

#[test]
fn the_robot_falls_and_stays_down() {
    let slave = plant();
    slave.set_real("theta0", 0.1);
    assert_eq!(slave.set_debug_logging(true, &[]), 0);
    slave.initialize();
    let mut fell_by = None;
    run(&slave, 0.01, 300, |time| {
        if slave.boolean("fallen") && fell_by.is_none() {
            fell_by = Some(time)
        }
    });
    assert!(slave.boolean("fallen"));
    // The default frame's bottom corner touches the floor past 90°: 1.5872 rad.
    assert_eq!(slave.real("theta").abs(), slave.real("tip_over_angle"));
    assert!((slave.real("tip_over_angle") - 1.5871938).abs() < 1e-6);
    let events: Vec<_> = slave
        .take_log()
        .into_iter()
        .filter(|l| l.category == "logEvents")
        .collect();
    assert_eq!(events.len(), 1, "{events:?}");
    // It names the solver step's end at which it fell, inside the step that reported it.
    let fell_by = fell_by.unwrap();
    let logged: f64 = events[0]
        .message
        .strip_prefix("the robot fell over at t = ")
        .and_then(|rest| rest.split(' ').next())
        .and_then(|time| time.parse().ok())
        .unwrap_or_else(|| panic!("{}", events[0].message));
    assert!(
        logged > fell_by - 0.01 && logged <= fell_by,
        "logged {logged}, fallen by {fell_by}"
    );
}

#[test]
fn a_force_that_overflows_the_state_stops_the_step_with_its_time() {
    let slave = plant();
    slave.initialize();
    assert_eq!(slave.step(0.0, 0.01), 0);
    assert_eq!(slave.set_real("external_force", 1e300), 0);
    let message = slave.refused_step(0.01, 0.01);
    assert!(
        message.starts_with("fmi2DoStep: the state became non-finite at t = 0.02: State {"),
        "{message}"
    );
}

#[test]
fn results_do_not_depend_on_the_communication_step() {
    let record = |size: f64, steps: u32| {
        let slave = plant();
        slave.set_real("theta0", 0.02);
        slave.initialize();
        slave.set_real("motor_command", 10.0);
        run(&slave, size, steps, |_| {});
        (
            state(&slave),
            slave.integer("ir_front_left"),
            slave.integer("encoder_left"),
        )
    };
    assert_eq!(record(0.001, 500), record(0.01, 50));
    assert_eq!(record(0.001, 500), record(0.1, 5));
}

/// A plant with noise-free inertial sensors whose bias does not walk.
fn quiet_inertial(parameters: &[(&str, f64)]) -> Slave {
    let quiet = [
        ("gyro_noise_density", 0.0),
        ("gyro_bias_walk", 0.0),
        ("accelerometer_noise_density", 0.0),
    ];
    ideal_free(&[&quiet[..], parameters].concat())
}

#[test]
fn inertial_sensors_at_rest_upright_worked_by_hand() {
    let slave = quiet_inertial(&[]);
    slave.initialize();
    run(&slave, 0.001, 100, |_| {
        // Gyro: 2.2665 V + 0.5 °/s · 1.662 mV/(°/s) = 2.26733 V of 5 V on 12 bits = 1856.9.
        assert_eq!(slave.integer("gyro"), 1857);
        // Accelerometer: x reads 0 g = 2.5 V = 2047.5 → 2048; z reads g = 9.8 m/s² (0.99932 g),
        // 3.49932 V = 2865.9 → 2866.
        assert_eq!(slave.integer("accelerometer_x"), 2048);
        assert_eq!(slave.integer("accelerometer_z"), 2866);
    });
}

#[test]
fn the_accelerometer_sees_the_falling_bodys_angular_acceleration() {
    // Released at 0.3 rad with the motors off, the body falls: θ̈ > 0 takes h·θ̈ off
    // g·sinθ, so f_x reads less than at rest; gyro_scale 1.5 scales the rate it reads.
    let slave = quiet_inertial(&[("theta0", 0.3), ("gyro_scale", 1.5), ("gyro_bias0", 0.0)]);
    slave.initialize();
    let full = 4095.0 / 5.0;
    let at_rest_x = (2.5 + 9.8 * 0.3f64.sin() / 9.80665) * full;
    assert!(f64::from(slave.integer("accelerometer_x")) < at_rest_x - 20.0);
    run(&slave, 0.001, 200, |_| {});
    let counts = f64::from(slave.integer("gyro"));
    let expected = (2.2665 + 1.5 * slave.real("theta_dot") * 1.1e-3 * 1.511 * 180.0 / std::f64::consts::PI) * full;
    assert!((counts - expected).abs() <= 0.5, "gyro {counts}, expected {expected}");
}

#[test]
fn the_gyro_bias_walks_with_the_set_density() {
    let slave = ideal_free(&[("g", 0.0), ("gyro_bias_walk", 0.01), ("gyro_bias0", 0.002)]);
    slave.initialize();
    // The walk starts after the first reading: at the start the bias is gyro_bias0.
    assert_eq!(slave.real("gyro_bias"), 0.002);
    let mut previous = slave.real("gyro_bias");
    let mut steps = Vec::new();
    run(&slave, 0.001, 20_000, |_| {
        let bias = slave.real("gyro_bias");
        steps.push(bias - previous);
        previous = bias;
    });
    let count = steps.len() as f64;
    let std = (steps.iter().map(|x| x * x).sum::<f64>() / count).sqrt();
    // 0.01 rad/s/√s over 1 ms: 3.162e-4 rad/s per reading; σ of the estimate 0.5 %.
    assert!((std / (0.01 * 0.001f64.sqrt()) - 1.0).abs() < 0.02, "std {std}");
}

/// The IR outputs of a falling body, one per millisecond, for the given IR settings.
fn ir_trace(update_period: f64, latency: f64, steps: u32) -> Vec<[i32; 4]> {
    let slave = plant();
    assert_eq!(slave.set_boolean("motor_enabled", false), 0);
    for (name, value) in [
        ("theta0", 0.05),
        ("ir_update_period", update_period),
        ("ir_latency", latency),
    ] {
        assert_eq!(slave.set_real(name, value), 0, "{name} = {value}");
    }
    slave.initialize();
    let read = |slave: &Slave| {
        ["ir_front_left", "ir_front_right", "ir_back_left", "ir_back_right"].map(|name| slave.integer(name))
    };
    let mut trace = vec![read(&slave)];
    run(&slave, 0.001, steps, |_| trace.push(read(&slave)));
    trace
}

#[test]
fn ir_outputs_lag_the_tilt_by_ir_latency() {
    // Readings every 1 ms, 5 ms latency; then the defaults (38 ms hold, 38 ms latency).
    // Noise on: the same seed draws the same noise at the same sampling instants.
    for (period, latency, lag) in [(0.0, 0.005, 5), (0.038, 0.038, 38)] {
        let prompt = ir_trace(period, 0.0, 400);
        let late = ir_trace(period, latency, 400);
        assert!(prompt[400] != prompt[0], "the falling body should change the reading");
        for t in 0..=400 {
            let expected = if t < lag { prompt[0] } else { prompt[t - lag] };
            assert_eq!(late[t], expected, "at {t} ms with latency {latency} s");
        }
        // A step of the tilt signal (the first change) shows `lag` ms later, no sooner.
        let first_change = |trace: &[[i32; 4]]| trace.iter().position(|r| *r != trace[0]).unwrap();
        assert_eq!(first_change(&late), first_change(&prompt) + lag);
    }
}

#[test]
fn the_motor_controller_takes_an_integer_command_every_20_ms() {
    let slave = plant();
    slave.initialize();
    let command = |step: u32| 10.7 + 0.5 * f64::from(step);
    let mut voltages = Vec::new();
    for step in 0..60 {
        slave.set_real("motor_command", command(step));
        assert_eq!(slave.step(f64::from(step) * 0.001, 0.001), 0);
        voltages.push(slave.real("motor_voltage"));
    }
    // The step starting at 0 ms ran on the command held since the initialization (0); the
    // refreshes at 20 and 40 ms take the command set for the step starting there, truncated.
    for (step, voltage) in voltages.iter().enumerate() {
        let refreshed = match step {
            0..20 => 0.0,
            20..40 => command(20).trunc(),
            _ => command(40).trunc(),
        };
        assert_eq!(*voltage, 7.2 * refreshed / 84.0, "step {step}");
    }
    assert_eq!(command(20).trunc(), 20.0);
}
