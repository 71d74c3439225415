//! The drive at small commands through the plant's FMI functions: friction, the battery's
//! sag, the motor controller's curve, brake or coast at 0, the rotors' inertia. Each
//! effect is checked against a figure worked out by hand from the circuit or the
//! mechanics, not by calling the code that computes it.

use fmi2_testing::{Api, Slave};

const FMI2_OK: u32 = 0;
const FMI2_ERROR: u32 = 3;

/// A plant whose command acts at every step as it is set (no refresh period, no
/// truncation), with the given parameters set, initialized.
fn plant(reals: &[(&str, f64)], booleans: &[(&str, bool)]) -> Slave {
    let slave = Api::in_process::<balancing_robot::BalancingRobot>().instantiate("plant");
    assert_eq!(slave.set_real("motor_update_period", 0.0), FMI2_OK);
    assert_eq!(slave.set_boolean("motor_command_integer", false), FMI2_OK);
    for (name, value) in reals {
        assert_eq!(slave.set_real(name, *value), FMI2_OK, "{name} = {value}");
    }
    for (name, value) in booleans {
        assert_eq!(slave.set_boolean(name, *value), FMI2_OK, "{name} = {value}");
    }
    slave.initialize();
    slave
}

/// `steps` steps of 1 ms at `command` from `time`, which it advances.
fn drive(slave: &Slave, time: &mut f64, command: f64, steps: u32) {
    for _ in 0..steps {
        slave.set_real("motor_command", command);
        assert_eq!(slave.step(*time, 0.001), FMI2_OK, "at {time}: {:?}", slave.take_log());
        *time += 0.001;
    }
}

/// Upright at rest nothing but the motors acts on the wheels. A motor's stall torque
/// k_t·V/R must pass its Coulomb friction to turn it: 0.13 N·m is 0.13·1.5/0.348 = 0.560 V,
/// 0.560·84/7.2 = 6.54 counts of the linear curve.
#[test]
fn below_the_break_away_command_the_wheel_does_not_turn() {
    for command in [3.0, 6.4, -6.4] {
        let slave = plant(&[("motor_friction_torque", 0.13)], &[]);
        drive(&slave, &mut 0.0, command, 2000);
        assert_eq!(slave.integer("encoder_left"), 0, "command {command}");
        assert_eq!((slave.real("p"), slave.real("theta")), (0.0, 0.0), "command {command}");
    }
    // Just above, the free motor side creeps (0.12 rad/s at 7.5) across the 0.05 rad of
    // play, then drives the wheel.
    for (command, sign) in [(7.5, 1), (-7.5, -1)] {
        let slave = plant(&[("motor_friction_torque", 0.13)], &[]);
        drive(&slave, &mut 0.0, command, 2000);
        assert_eq!(slave.integer("encoder_left").signum(), sign, "command {command}");
    }
    // Without friction the smallest command turns the wheel.
    let slave = plant(&[], &[]);
    drive(&slave, &mut 0.0, 3.0, 300);
    assert!(slave.integer("encoder_left") > 0);
}

/// Two motors at duty d on a battery of E = 7.2 V behind R_b = 0.3 Ω, each winding R = 1.5 Ω,
/// at rest: Kirchhoff for the averaged bridge gives each motor i = d·E/(R + 2·R_b·d²) and
/// the battery E − R_b·2·d·i at its terminals. Command 42 is d = 0.5: i = 3.6/1.65 A.
#[test]
fn the_battery_sags_with_the_motors_current() {
    let slave = plant(&[("battery_resistance", 0.3), ("backlash", 0.0), ("g", 0.0)], &[]);
    drive(&slave, &mut 0.0, 42.0, 1);
    let current = 3.6 / 1.65;
    let battery_terminal = 7.2 - 0.3 * 2.0 * 0.5 * current;
    assert!((slave.real("motor_voltage") - 0.5 * battery_terminal).abs() < 1e-12);
    // Both motors' force at the start of the step: 2·k_t·i/r.
    assert!((slave.real("drive_force") - 2.0 * 0.348 * current / 0.0508).abs() < 1e-9);
    // An ideal battery keeps its 3.6 V.
    let ideal = plant(&[("backlash", 0.0), ("g", 0.0)], &[]);
    drive(&ideal, &mut 0.0, 42.0, 1);
    assert_eq!(ideal.real("motor_voltage"), 3.6);
}

#[test]
fn the_measured_curve_gives_half_the_battery_at_a_fifth_of_the_command() {
    let slave = Api::in_process::<balancing_robot::BalancingRobot>().instantiate("plant");
    assert_eq!(slave.set_integer("motor_curve", 2), FMI2_OK);
    assert_eq!(slave.set_real("motor_update_period", 0.0), FMI2_OK);
    slave.initialize();
    // At rest the ideal battery's voltage × the table's duty: 0.512 at 24, 0.394 at −20.
    let mut time = 0.0;
    drive(&slave, &mut time, 24.0, 1);
    assert!((slave.real("motor_voltage") - 7.2 * 0.512).abs() < 1e-12);
    drive(&slave, &mut time, -20.0, 1);
    assert!((slave.real("motor_voltage") + 7.2 * 0.394).abs() < 1e-9);
    // The linear curve at 24: 24/84 of the battery.
    let linear = plant(&[], &[]);
    drive(&linear, &mut 0.0, 24.0, 1);
    assert!((linear.real("motor_voltage") - 7.2 * 24.0 / 84.0).abs() < 1e-12);
}

/// Rolling at 0.3 m/s without gravity, rigid gears, command 0: a braking motor is shorted
/// and its back-EMF current opposes the wheel; a coasting one carries no current.
#[test]
fn command_zero_brakes_or_coasts() {
    let rolling = [("p_dot0", 0.3), ("g", 0.0), ("backlash", 0.0), ("b", 0.0)];
    let brake = plant(&rolling, &[]);
    let coast = plant(&rolling, &[("motor_coast", true)]);
    drive(&brake, &mut 0.0, 0.0, 200);
    drive(&coast, &mut 0.0, 0.0, 200);
    assert!(brake.real("p_dot").abs() < 0.05, "{}", brake.real("p_dot"));
    assert!((coast.real("p_dot") - 0.3).abs() < 1e-12, "{}", coast.real("p_dot"));
    assert_eq!(coast.real("drive_force"), 0.0);
    assert_eq!(coast.real("motor_voltage"), 0.0);
}

/// Without gravity and floor friction, rigid gears at rest, the first instant of a command:
/// the motors' torque τ = 2·k_t·V/R drives base and body, and both rotors turn with the
/// wheels: their kinetic energy ½·2J·(ṗ/r + θ̇)² adds to the Lagrangian, written out below
/// as the 2×2 system at θ = 0.
#[test]
fn the_rotors_inertia_slows_the_start() {
    let (big_m, m, j_body, l, r, rotor) = (0.5, 0.2, 0.006, 0.3, 0.0508, 6.5e-4);
    let torque = 2.0 * 0.348 / 1.5 * 3.6;
    // (M+m+2J/r²) p̈ + (−m·l + 2J/r) θ̈ = τ/r, (−m·l + 2J/r) p̈ + (J_b + m·l² + 2J) θ̈ = τ.
    let (a11, a12, a22) = (
        big_m + m + 2.0 * rotor / (r * r),
        -m * l + 2.0 * rotor / r,
        j_body + m * l * l + 2.0 * rotor,
    );
    let (r1, r2) = (torque / r, torque);
    let p_ddot = (a22 * r1 - a12 * r2) / (a11 * a22 - a12 * a12);
    let at_rest = [("g", 0.0), ("backlash", 0.0), ("b", 0.0), ("solver_step", 1e-5)];
    let slave = plant(&[at_rest.as_slice(), &[("motor_rotor_inertia", rotor)]].concat(), &[]);
    // Over 0.1 ms the speed is p̈·t to within the change of the back-EMF.
    slave.set_real("motor_command", 42.0);
    assert_eq!(slave.step(0.0, 1e-4), FMI2_OK);
    let measured = slave.real("p_dot") / 1e-4;
    assert!((measured / p_ddot - 1.0).abs() < 0.01, "{measured} vs {p_ddot}");
    let light = plant(&at_rest, &[]);
    light.set_real("motor_command", 42.0);
    assert_eq!(light.step(0.0, 1e-4), FMI2_OK);
    assert!(light.real("p_dot") > 1.5 * slave.real("p_dot"));
}

#[test]
fn a_curve_that_does_not_rise_is_refused_with_the_breakpoint() {
    let slave = Api::in_process::<balancing_robot::BalancingRobot>().instantiate("plant");
    assert_eq!(slave.set_integer("motor_curve", 2), FMI2_OK);
    assert_eq!(slave.set_real("motor_curve_duty_3", 0.1), FMI2_OK);
    assert_eq!(slave.setup(0.0, None), FMI2_OK);
    assert_eq!(
        slave.refused_init(),
        "fmi2EnterInitializationMode: motor_curve_duty_3 = 0.1 must lie between the previous breakpoint's duty (0.126) and 1"
    );
    // The linear curve does not read the table.
    assert_eq!(slave.set_integer("motor_curve", 1), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK);
}

#[test]
fn drive_parameters_outside_their_range_are_refused() {
    let slave = Api::in_process::<balancing_robot::BalancingRobot>().instantiate("plant");
    for (name, value) in [
        ("battery_voltage", 12.5),
        ("battery_resistance", -0.1),
        ("motor_friction_torque", -0.01),
        ("motor_rotor_inertia", -1e-4),
        ("motor_viscous_friction", -1.0),
        ("motor_curve_command_2", 130.0),
    ] {
        assert_eq!(slave.set_real(name, value), FMI2_ERROR, "{name} = {value}");
        assert!(
            slave.last_message().contains(&format!("\"{name}\"")),
            "{}",
            slave.last_message()
        );
    }
    assert_eq!(slave.set_real("battery_voltage", 8.4), FMI2_OK);
    assert_eq!(slave.set_integer("motor_curve", 3), FMI2_ERROR);
}
