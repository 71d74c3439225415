//! Closed-loop tests: the packed BalancingRobot and PDController FMUs (target/fmu/,
//! written by `cargo xtask package`), each dlopened from its unzipped archive and driven
//! through the FMI C API in a plain fixed-step loop with a 1 ms communication step.

use packed_fmu_tests::closed_loop as common;

use common::{Scenario, ideal_plant, packed, run, worst_after};
use fmi2_testing::PackedFmu;

fn fmus() -> (PackedFmu, PackedFmu) {
    (packed("BalancingRobot"), packed("PDController"))
}

/// The realistic robot, pushed at its centre of mass by `disturbance`, for `duration` s;
/// with the reference it followed.
fn pushed(disturbance: fn(f64) -> f64, duration: f64) -> (Vec<common::Sample>, fn(f64) -> f64) {
    let (plant, controller) = fmus();
    let scenario = Scenario {
        duration,
        disturbance,
        ..Scenario::default()
    };
    (run(&plant, &controller, &scenario), scenario.reference)
}

fn print_summary(name: &str, trace: &[common::Sample], reference: fn(f64) -> f64) {
    let (theta_all, p_all) = worst_after(trace, 0.0, reference);
    let (theta_late, p_late) = worst_after(trace, trace.last().unwrap().t - 10.0, reference);
    let max_u = trace.iter().fold(0.0f64, |m, s| m.max(s.command.abs()));
    println!(
        "{name}: fell {} | max|theta| {theta_all:.4} rad, max|p-ref| {p_all:.4} m | last 10 s: |theta| {theta_late:.4}, |p-ref| {p_late:.4} | max|u| {max_u:.1}",
        trace.iter().any(|s| s.fallen),
    );
}

#[test]
fn realistic_robot_started_at_0_1_rad_stays_up_for_60_s() {
    let (plant, controller) = fmus();
    let scenario = Scenario::default();
    let trace = run(&plant, &controller, &scenario);
    print_summary("realistic, theta0 = 0.1", &trace, scenario.reference);
    assert!(trace.iter().all(|s| !s.fallen), "the robot fell");
    let (theta, _) = worst_after(&trace, 10.0, scenario.reference);
    assert!(theta < 0.1, "still balancing after 10 s, max |theta| {theta}");
}

#[test]
fn ideal_sensors_settle_upright_at_the_reference() {
    let (plant, controller) = fmus();
    let scenario = Scenario {
        plant: ideal_plant(0.1),
        plant_booleans: vec![("motor_command_integer", false)],
        duration: 12.0,
        ..Scenario::default()
    };
    let trace = run(&plant, &controller, &scenario);
    print_summary("ideal, theta0 = 0.1", &trace, scenario.reference);
    let (theta, p) = worst_after(&trace, 10.0, scenario.reference);
    assert!(
        theta < 0.005 && p < 0.01,
        "after 10 s: |theta| {theta} rad, |p - ref| {p} m"
    );
}

#[test]
fn reference_step_of_half_a_metre_is_reached() {
    let (plant, controller) = fmus();
    let reference: fn(f64) -> f64 = |t| if t >= 5.0 { 0.5 } else { 0.0 };
    let scenario = Scenario {
        duration: 20.0,
        reference,
        ..Scenario::default()
    };
    let trace = run(&plant, &controller, &scenario);
    print_summary("realistic, reference step 0.5 m at 5 s", &trace, reference);
    assert!(trace.iter().all(|s| !s.fallen), "the robot fell");
    let last = trace.last().unwrap();
    assert!((last.p - 0.5).abs() < 0.05, "p = {} m at {} s", last.p, last.t);
}

/// The default loop's push limit is a distribution over seeds, push times and directions
/// (docs/controller.md, measured by scripts/fidelity_tables.py), all of it above 0.07 N·s:
/// 0.07 N·s is recovered.
#[test]
fn a_push_of_0_07_newton_seconds_is_recovered() {
    let (trace, reference) = pushed(|t| if (10.0..10.1).contains(&t) { 0.7 } else { 0.0 }, 25.0);
    print_summary("realistic, 0.7 N for 0.1 s at 10 s", &trace, reference);
    assert!(trace.iter().all(|s| !s.fallen), "the robot fell");
    let (theta, p) = worst_after(&trace, 20.0, reference);
    assert!(theta < 0.1 && p < 0.3, "after the push: |theta| {theta}, |p| {p}");
}

/// The controller issue asks for a 2 N·s push (20 N for 0.1 s at the centre of mass) to
/// be recovered. With the tutorial masses and VEX 393 motors that is beyond any controller
/// (docs/controller.md: an ideal saturated controller recovers at most 0.18 N·s over
/// 0.1 s). This test records the limit: if it ever fails, the plant or the controller has
/// become able to recover, and the docs must say so.
#[test]
fn a_push_of_2_newton_seconds_tips_the_robot_over() {
    let (trace, _) = pushed(|t| if (10.0..10.1).contains(&t) { 20.0 } else { 0.0 }, 12.0);
    let fell_at = trace.iter().find(|s| s.fallen).map(|s| s.t);
    assert!(
        fell_at.is_some_and(|t| (10.0..10.5).contains(&t)),
        "fell at {fell_at:?}"
    );
}
