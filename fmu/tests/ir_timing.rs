//! The GP2D120's own timing (`ir_timing` = averaged) through the plant's FMI functions:
//! each reading is the mean distance over its sensor's measuring window, the four sensors
//! are not in step, and the paper's snapshot timing is unchanged beside it.

use fmi2_testing::{Api, Slave};

const FMI2_OK: u32 = 0;
/// The communication step the outputs are watched at: a hundredth of the solver's 1 ms.
const WATCH: f64 = 1e-5;

/// A falling robot (motors off) with noiseless 24-bit IR readings timed by `ir_timing`.
fn falling(timing: i32, reals: &[(&str, f64)]) -> Slave {
    let slave = Api::in_process::<balancing_robot::BalancingRobot>().instantiate("plant");
    assert_eq!(slave.set_boolean("motor_enabled", false), FMI2_OK);
    assert_eq!(slave.set_integer("ir_timing", timing), FMI2_OK);
    assert_eq!(slave.set_integer("adc_bits", 24), FMI2_OK);
    for (name, value) in [("ir_noise_std", 0.0), ("theta0", 0.05)].iter().chain(reals) {
        assert_eq!(slave.set_real(name, *value), FMI2_OK, "{name}");
    }
    slave
}

const SENSORS: [&str; 4] = ["ir_front_left", "ir_front_right", "ir_back_left", "ir_back_right"];

/// The ray from a sensor a = 5 cm ahead of (front) or behind (back) the axle, h = 10 cm
/// above the floor upright, straight down the body to the floor, wheel radius r: the sensor
/// stands r + (h − r)·cos θ ± a·sin θ above the floor and the ray leaves at θ from vertical.
fn ray(theta: f64, front: bool) -> f64 {
    let (a, h, r) = (0.05, 0.10, 0.0508);
    let side = if front { a } else { -a };
    (r + (h - r) * theta.cos() + side * theta.sin()) / theta.cos()
}

/// 24-bit counts of the GP2D120's V = 0.1038/d + 0.055 over 5 V.
fn counts(distance: f64) -> f64 {
    (0.1038 / distance + 0.055) / 5.0 * f64::from((1 << 24) - 1)
}

/// Watches the outputs every 10 µs for `seconds`: θ at each 1 ms grid point, and for each
/// sensor the times its reading changed with the new reading.
fn watch(slave: &Slave, seconds: f64) -> (Vec<f64>, [Vec<(f64, i32)>; 4]) {
    slave.initialize();
    let mut theta = vec![slave.real("theta")];
    let mut changes: [Vec<(f64, i32)>; 4] = Default::default();
    let mut last = SENSORS.map(|name| slave.integer(name));
    let steps = (seconds / WATCH).round() as u32;
    for step in 0..steps {
        assert_eq!(slave.step(f64::from(step) * WATCH, WATCH), FMI2_OK);
        let time = f64::from(step + 1) * WATCH;
        if (step + 1) % 100 == 0 {
            theta.push(slave.real("theta"));
        }
        for (sensor, name) in SENSORS.iter().enumerate() {
            let now = slave.integer(name);
            if now != last[sensor] {
                changes[sensor].push((time, now));
                last[sensor] = now;
            }
        }
    }
    (theta, changes)
}

/// A reading that appears at t (seen within one 10 µs watch step) left its window at
/// t − delay: the window's samples are the grid points in [end − period, end). Windows
/// whose ends lie within a watch step of a grid point are skipped (either side could hold
/// the sample); the others must read the mean of the rays at their samples.
#[test]
fn each_reading_is_the_mean_distance_over_its_window() {
    let (period, delay) = (0.02, 0.003);
    let slave = falling(
        2,
        &[
            ("ir_update_period", period),
            ("ir_period_spread", 0.0),
            ("ir_output_delay", delay),
        ],
    );
    let (theta, changes) = watch(&slave, 0.3);
    let mut checked = 0;
    for (sensor, readings) in changes.iter().enumerate() {
        for &(seen, reading) in readings {
            let latest_end = seen - delay;
            let earliest_end = latest_end - WATCH;
            let near_grid = |t: f64| ((t * 1000.0).round() - t * 1000.0).abs() < 2.0 * WATCH * 1000.0;
            if near_grid(latest_end) || near_grid(earliest_end) {
                continue;
            }
            // (A window that began before the start averages from 0: the cast saturates.)
            let first = ((latest_end - period) * 1000.0).ceil() as usize;
            let last = (latest_end * 1000.0).ceil() as usize;
            let mean = (first..last).map(|k| ray(theta[k], sensor < 2)).sum::<f64>() / (last - first) as f64;
            assert!(
                (f64::from(reading) - counts(mean)).abs() <= 1.0,
                "sensor {sensor}, seen at {seen}: {reading} vs {}",
                counts(mean)
            );
            checked += 1;
        }
    }
    assert!(checked > 30, "{checked} readings checked");
}

/// With the data sheet's spread each sensor has its own period and phase: their readings
/// change at different instants, a period apart each, and off the 38 ms grid.
#[test]
fn four_sensors_keep_their_own_time() {
    let slave = falling(2, &[]);
    let (_, changes) = watch(&slave, 0.3);
    let firsts: Vec<f64> = changes.iter().map(|readings| readings[0].0).collect();
    for (i, a) in firsts.iter().enumerate() {
        for b in &firsts[i + 1..] {
            assert!((a - b).abs() > WATCH, "{firsts:?}");
        }
    }
    for readings in &changes {
        let gaps: Vec<f64> = readings.windows(2).map(|pair| pair[1].0 - pair[0].0).collect();
        assert!(gaps.len() >= 4, "{readings:?}");
        // One period per reading (each seen within a watch step): 28.7 to 47.9 ms, the same gap each time.
        for gap in &gaps {
            assert!((0.0287 - 2.0 * WATCH..=0.0479 + 2.0 * WATCH).contains(gap), "{gaps:?}");
            assert!((gap - gaps[0]).abs() <= 2.0 * WATCH, "{gaps:?}");
        }
    }
    // Another seed, other periods.
    let other = falling(2, &[]);
    assert_eq!(other.set_integer("noise_seed", 7), FMI2_OK);
    let (_, other_changes) = watch(&other, 0.3);
    assert!(other_changes[0][0].0 != changes[0][0].0);
}

/// The snapshot timing reads all four at k·38 ms and shows them 38 ms later, in step.
#[test]
fn the_snapshot_timing_keeps_the_sensors_in_step() {
    let (_, changes) = watch(&falling(1, &[]), 0.3);
    let times = |sensor: usize| changes[sensor].iter().map(|(t, _)| *t).collect::<Vec<_>>();
    for sensor in 1..4 {
        assert_eq!(times(sensor), times(0));
    }
    for (time, _) in &changes[0] {
        assert!(((time / 0.038).round() * 0.038 - time).abs() < 1e-9, "{time}");
    }
}

#[test]
fn averaged_timing_needs_room_for_one_reading_in_flight() {
    let slave = falling(2, &[("ir_output_delay", 0.015), ("ir_period_spread", 0.0)]);
    assert_eq!(slave.set_real("ir_update_period", 0.012), FMI2_OK);
    assert_eq!(slave.setup(0.0, None), FMI2_OK);
    assert_eq!(
        slave.refused_init(),
        "fmi2EnterInitializationMode: ir_output_delay = 0.015 must be shorter than the shortest measuring period, ir_update_period - ir_period_spread = 0.012"
    );
    let slave = falling(2, &[("ir_update_period", 0.0)]);
    assert_eq!(slave.setup(0.0, None), FMI2_OK);
    assert_eq!(
        slave.refused_init(),
        "fmi2EnterInitializationMode: ir_timing = averaged needs measuring periods of at least 1e-6 s: ir_update_period - ir_period_spread = -0.0096"
    );
}
