//! The pendulum and its drive together: the mechanical model the plant integrates and the
//! controller design linearises.

use crate::drive::{MOTORS, Motor, Supply};
use crate::dynamics::{Forces, Pendulum, State, solve};
use serde::{Deserialize, Serialize};

/// Radius of the 4-inch VEX wheel, m.
pub const WHEEL_RADIUS: f64 = 0.0508;
/// Optical shaft encoder VEX 276-2156 on the Cortex controller.
pub const ENCODER_COUNTS_PER_REV: i32 = 360;
/// A GP2D120 takes a new reading about every 38 ms.
pub const IR_UPDATE_PERIOD: f64 = 0.038;
/// A GP2D120's reading appears at its output when its 38.3 ± 9.6 ms measurement has ended
/// (and at most 5 ms later): the state it shows is about one update period old.
pub const IR_LATENCY: f64 = 0.038;
/// Where the default frame's bottom corner (the sensor mount) touches the floor:
/// `IrSensors::GP2D120.frame_touch_angle(WHEEL_RADIUS)`, checked by a test.
pub const TIP_OVER_ANGLE: f64 = 1.587_193_846_480_417_4;

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Robot {
    pub pendulum: Pendulum,
    pub motor: Motor,
    pub wheel_radius: f64,
    /// False: motors off, wheels free.
    pub motor_enabled: bool,
}

/// What drives the robot during one solver step.
#[derive(Clone, Copy, Debug, Default)]
pub struct Drive {
    /// What the motor controller puts across each motor.
    pub supply: Supply,
    /// Whether the gear teeth are in contact (see `Motor::engaged`).
    pub engaged: bool,
    /// Whether the gearbox slips or sticks while the teeth are in contact.
    pub grip: Grip,
    /// Horizontal force on the base besides the motors', N.
    pub external_force: f64,
    /// Horizontal push at the body's centre of mass, N.
    pub push: f64,
}

/// The gearbox friction's state with the teeth in contact, held for a solver step like the
/// contact itself (so that the friction's sign cannot chatter inside a Runge–Kutta step).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Grip {
    /// The wheel turns relative to the body; the Coulomb friction opposes `direction`
    /// (+1, −1; 0 when no direction is held: the gears were apart, or there is no friction).
    Slip(f64),
    /// The friction holds the wheel's speed relative to the body at 0.
    Stick,
}

impl Default for Grip {
    fn default() -> Self {
        Grip::Slip(0.0)
    }
}

/// The gears' state for one solver step, decided by [`Robot::contact`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub engaged: bool,
    pub grip: Grip,
    /// The state the step starts from: as given, or with the wheel's relative speed
    /// brought to 0 by the friction when the gearbox has just stuck.
    pub state: State,
}

impl Robot {
    /// The defaults of the project: tutorial pendulum, VEX 393 motors, 4-inch wheels.
    pub const DEFAULT: Robot = Robot {
        pendulum: Pendulum::TUTORIAL,
        motor: Motor::VEX_393,
        wheel_radius: WHEEL_RADIUS,
        motor_enabled: true,
    };

    /// Speed of the wheel relative to the body, rad/s (what motor and encoder see).
    pub fn relative_wheel_speed(&self, s: &State) -> f64 {
        s.p_dot / self.wheel_radius + s.theta_dot
    }

    /// Wheel angle relative to the body, rad (what the encoders count).
    pub fn relative_wheel_angle(&self, s: &State) -> f64 {
        s.p / self.wheel_radius + s.theta
    }

    /// Derivative of the state, rate of the backlash gap, and the motors' force on the base.
    pub fn derivative(&self, s: &State, drive: &Drive) -> (State, f64, f64) {
        self.derivative_with_sin_cos(s, drive, s.theta.sin_cos())
    }

    /// [`Robot::derivative`] with `(sin θ, cos θ)` of the state already known (a sensor
    /// that reads the same state needs them too).
    pub fn derivative_with_sin_cos(&self, s: &State, drive: &Drive, sin_cos: (f64, f64)) -> (State, f64, f64) {
        let motor = &self.motor;
        let omega = self.relative_wheel_speed(s);
        let (torque, gap_rate) = match (self.motor_enabled, drive.engaged) {
            (false, _) => (0.0, 0.0),
            (true, false) => (0.0, motor.gap_rate(&drive.supply, omega)),
            (true, true) => match drive.grip {
                Grip::Slip(direction) => {
                    let torque = motor.torque(&drive.supply, omega) - motor.friction(direction, omega);
                    (MOTORS * torque, 0.0)
                }
                Grip::Stick => (self.holding_torque(s, drive, sin_cos), 0.0),
            },
        };
        let (p_ddot, theta_ddot) = self.accelerations(s, drive, torque, sin_cos);
        let derivative = State {
            p: s.p_dot,
            theta: s.theta_dot,
            p_dot: p_ddot,
            theta_dot: theta_ddot,
        };
        (derivative, gap_rate, torque / self.wheel_radius)
    }

    /// The generalised forces of `drive` with both motors' `torque` on the wheels.
    fn forces(&self, drive: &Drive, torque: f64) -> Forces {
        Forces {
            base: drive.external_force + torque / self.wheel_radius,
            body_torque: torque,
            push: drive.push,
        }
    }

    /// The accelerations with the drive's total wheel `torque`; with the teeth in contact
    /// the reflected rotor inertia turns with the wheel.
    fn accelerations(&self, s: &State, drive: &Drive, torque: f64, sin_cos: (f64, f64)) -> (f64, f64) {
        let (mass, rhs) = self.pendulum.equations(s, &self.forces(drive, torque), sin_cos);
        let coupled = self.motor_enabled && drive.engaged && self.motor.rotor_inertia > 0.0;
        solve(&if coupled { self.mass_with_rotors(mass) } else { mass }, rhs)
    }

    /// The wheel's speed relative to the body as a row of (ṗ, θ̇): a = (1/r, 1). A torque T on
    /// the wheels is the generalised force a·T.
    fn wheel_row(&self) -> [f64; 2] {
        [1.0 / self.wheel_radius, 1.0]
    }

    /// a·x for the [`Robot::wheel_row`] a.
    fn along_wheel(&self, (first, second): (f64, f64)) -> f64 {
        let row = self.wheel_row();
        row[0] * first + row[1] * second
    }

    /// The mass matrix with both rotors' reflected inertia on the wheel's relative angle
    /// (kinetic energy ½·J·(ṗ/r + θ̇)² each).
    fn mass_with_rotors(&self, mut mass: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
        let inertia = MOTORS * self.motor.rotor_inertia;
        let row = self.wheel_row();
        for (i, line) in mass.iter_mut().enumerate() {
            for (j, entry) in line.iter_mut().enumerate() {
                *entry += inertia * row[i] * row[j];
            }
        }
        mass
    }

    /// The wheel torque of both motors that keeps the wheel's speed relative to the body
    /// constant (what a stuck gearbox must transmit): with q̈ = M⁻¹(f + a·T) and the row
    /// a = (1/r, 1), a·q̈ = 0 gives T = −a·M⁻¹f / a·M⁻¹a.
    pub fn holding_torque(&self, s: &State, drive: &Drive, sin_cos: (f64, f64)) -> f64 {
        let (mass, rhs) = self.pendulum.equations(s, &self.forces(drive, 0.0), sin_cos);
        let (free, per_torque) = (solve(&mass, rhs), solve(&mass, self.wheel_row()));
        -self.along_wheel(free) / self.along_wheel(per_torque)
    }

    /// The contact and grip for a solver step from `s` with the gap at `gap`, after a step
    /// that had `previous` grip. The gearbox is tested for sticking when its relative speed
    /// has reached or crossed 0 while it slipped (a zero crossing inside the last step: its
    /// small overshoot is taken out as a plastic impact, [`Robot::settled`]); it sticks
    /// while the friction it needs stays within the Coulomb torque and the teeth can pass
    /// the holding torque (at a wall of the play they push, never pull).
    pub fn contact(&self, s: &State, gap: f64, supply: &Supply, previous: Grip) -> Contact {
        let motor = &self.motor;
        let omega = self.relative_wheel_speed(s);
        let engaged = motor.engaged(gap, supply, omega);
        let slip = |state: State, direction: f64| Contact {
            engaged,
            grip: Grip::Slip(direction),
            state,
        };
        let reached_zero = match previous {
            Grip::Stick => true,
            // The speed has come to zero or through it, against the slip's direction.
            Grip::Slip(direction) => omega == 0.0 || omega.signum() == -direction,
        };
        if !self.motor_enabled || !engaged || motor.friction_torque == 0.0 || !reached_zero {
            let direction = if engaged && motor.friction_torque > 0.0 {
                omega.signum()
            } else {
                0.0
            };
            return slip(*s, direction);
        }
        let state = self.settled(s);
        // The holding torque reads only a drive's external force and push (the motors'
        // torque is what it solves for), and `contact` is given neither.
        let holding = self.holding_torque(&state, &Drive::default(), state.theta.sin_cos());
        // What the friction must supply: the holding torque less the motors' own at rest.
        let needed = holding - MOTORS * motor.torque(supply, 0.0);
        let half = 0.5 * motor.backlash;
        let pulls = motor.backlash > 0.0 && ((gap >= half && holding < 0.0) || (gap <= -half && holding > 0.0));
        if pulls {
            return Contact {
                engaged: false,
                grip: Grip::Slip(0.0),
                state,
            };
        }
        if needed.abs() <= MOTORS * motor.friction_torque {
            Contact {
                engaged,
                grip: Grip::Stick,
                state,
            }
        } else {
            slip(state, -needed.signum())
        }
    }

    /// `s` with the wheel's speed relative to the body brought to 0 by an impulse on the
    /// wheels alone (a plastic impact in the gearbox: q̇ − M⁻¹a·(a·q̇)/(a·M⁻¹a)).
    pub fn settled(&self, s: &State) -> State {
        let omega = self.relative_wheel_speed(s);
        if omega == 0.0 {
            return *s;
        }
        // Only a gearbox in contact settles, so the rotors turn with the wheels.
        let (mass, _) = self.pendulum.equations(s, &Forces::default(), s.theta.sin_cos());
        let response = solve(&self.mass_with_rotors(mass), self.wheel_row());
        let impulse = omega / self.along_wheel(response);
        State {
            p_dot: s.p_dot - response.0 * impulse,
            theta_dot: s.theta_dot - response.1 * impulse,
            ..*s
        }
    }

    /// Jacobian (A, B) at the upright origin, by central differences of [`Robot::derivative`]
    /// with the gears in contact, for `input` in the role of u: the motor command in VEX
    /// counts (linear range), the external force or the push at the centre of mass in N.
    pub fn linearize(&self, input: Input) -> ([[f64; 4]; 4], [f64; 4]) {
        let f = |x: [f64; 4], u: f64| {
            let drive = match input {
                Input::MotorCommand => Drive {
                    supply: self.motor.supply(u),
                    engaged: true,
                    ..Drive::default()
                },
                Input::ExternalForce => Drive {
                    supply: self.motor.supply(0.0),
                    external_force: u,
                    engaged: true,
                    ..Drive::default()
                },
                Input::Push => Drive {
                    supply: self.motor.supply(0.0),
                    push: u,
                    engaged: true,
                    ..Drive::default()
                },
            };
            self.derivative(&State::from_array(x), &drive).0.as_array()
        };
        let h = 1e-6;
        let mut a = [[0.0; 4]; 4];
        for j in 0..4 {
            let (mut up, mut down) = ([0.0; 4], [0.0; 4]);
            up[j] = h;
            down[j] = -h;
            let (fu, fd) = (f(up, 0.0), f(down, 0.0));
            for i in 0..4 {
                a[i][j] = (fu[i] - fd[i]) / (2.0 * h);
            }
        }
        let (fu, fd) = (f([0.0; 4], h), f([0.0; 4], -h));
        (a, std::array::from_fn(|i| (fu[i] - fd[i]) / (2.0 * h)))
    }
}

/// The input a linearisation is taken with respect to.
#[derive(Clone, Copy, Debug)]
pub enum Input {
    MotorCommand,
    ExternalForce,
    /// A horizontal push at the body's centre of mass, N (`disturbance_force`).
    Push,
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Vector4};

    #[test]
    fn jacobian_at_upright_is_the_papers_a_and_b() {
        let (big_m, m, j, l, b, g) = (0.5, 0.2, 0.006, 0.3, 0.1, 9.8);
        let den = j * (big_m + m) + big_m * m * l * l;
        #[rustfmt::skip]
        let paper_a = Matrix4::new(
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            0.0, m * m * g * l * l / den, -(j + m * l * l) * b / den, 0.0,
            0.0, m * g * l * (big_m + m) / den, -m * l * b / den, 0.0,
        );
        let paper_b = Vector4::new(0.0, 0.0, (j + m * l * l) / den, m * l / den);
        let robot = Robot {
            motor_enabled: false,
            ..Robot::DEFAULT
        };
        let (a, bv) = robot.linearize(Input::ExternalForce);
        let (a, bv) = (Matrix4::from_fn(|i, j| a[i][j]), Vector4::from_fn(|i, _| bv[i]));
        assert!((a - paper_a).abs().max() < 1e-6, "A = {a}, paper {paper_a}");
        assert!((bv - paper_b).abs().max() < 1e-6, "B = {bv}, paper {paper_b}");
        // The seed summary's worked numbers.
        assert!((a[(2, 1)] - 2.6727).abs() < 1e-4 && (a[(3, 1)] - 31.1818).abs() < 1e-4);
        assert!((a[(2, 2)] + 0.1818).abs() < 1e-4 && (a[(3, 2)] + 0.4545).abs() < 1e-4);
        let mut poles: Vec<f64> = a
            .complex_eigenvalues()
            .iter()
            .map(|z| {
                assert!(z.im.abs() < 1e-9, "pole {z} should be real");
                z.re
            })
            .collect();
        poles.sort_by(f64::total_cmp);
        for (pole, expected) in poles.iter().zip([-5.6041, -0.1428, 0.0, 5.5651]) {
            assert!((pole - expected).abs() < 1e-3, "poles {poles:?}");
        }
    }

    /// The encoders count the wheel's turn relative to the body: rolling one circumference
    /// upright is one turn, and a body tipping over a standing axle turns the wheel relative
    /// to it by the same angle (the sign the speed's θ̇ has). Moving for a while, the angle
    /// grows at [`Robot::relative_wheel_speed`].
    #[test]
    fn the_relative_wheel_angle_is_what_its_speed_integrates_to() {
        let robot = Robot::DEFAULT;
        let rolled = State {
            p: std::f64::consts::TAU * WHEEL_RADIUS,
            ..State::default()
        };
        assert!((robot.relative_wheel_angle(&rolled) - std::f64::consts::TAU).abs() < 1e-12);
        let tipped = State {
            theta: 0.3,
            ..State::default()
        };
        assert_eq!(robot.relative_wheel_angle(&tipped), 0.3);
        let s = State::from_array([0.1, -0.2, 0.4, 1.5]);
        let later = s.plus(&State::from_array([0.4, 1.5, 0.0, 0.0]), 0.01);
        let turned = robot.relative_wheel_angle(&later) - robot.relative_wheel_angle(&s);
        assert!(
            (turned - 0.01 * robot.relative_wheel_speed(&s)).abs() < 1e-12,
            "{turned}"
        );
    }

    #[test]
    fn default_tip_over_angle_is_where_the_default_frame_touches() {
        let geometric = crate::sensors::IrSensors::GP2D120.frame_touch_angle(WHEEL_RADIUS);
        assert!(
            (TIP_OVER_ANGLE - geometric).abs() < 1e-15,
            "{TIP_OVER_ANGLE} vs {geometric}"
        );
    }

    #[test]
    fn the_motor_adds_back_emf_damping_and_a_command_input() {
        let (a, b) = Robot::DEFAULT.linearize(Input::MotorCommand);
        // Gravity terms are the paper's; the shorted motor damps wheel and tilt rates.
        assert!((a[2][1] - 2.6727).abs() < 1e-4 && (a[3][1] - 31.1818).abs() < 1e-4);
        assert!(a[2][2] < -100.0 && a[3][3] < -10.0, "{a:?}");
        // One count is 7.2/84 V: 2·0.348/1.5·(7.2/84) = 0.03977 N·m on the body at rest.
        assert!(b[2] > 0.0 && b[3] > 0.0, "{b:?}");
    }

    /// The state matrix belongs to the robot, not to the input: with the gears in contact,
    /// A is the same whether u is the motor command, a force on the base or a push at the
    /// centre of mass. A push on the body also turns it, so its B is the force's plus a
    /// tilt term: the same p̈ and θ̈ columns cannot both match.
    #[test]
    fn every_input_sees_the_same_state_matrix() {
        let (a, _) = Robot::DEFAULT.linearize(Input::MotorCommand);
        let (a_force, b_force) = Robot::DEFAULT.linearize(Input::ExternalForce);
        let (a_push, b_push) = Robot::DEFAULT.linearize(Input::Push);
        for (i, row) in a.iter().enumerate() {
            for (j, value) in row.iter().enumerate() {
                assert!((a_force[i][j] - value).abs() < 1e-6, "force A[{i}][{j}] {a_force:?}");
                assert!((a_push[i][j] - value).abs() < 1e-6, "push A[{i}][{j}] {a_push:?}");
            }
        }
        assert!(b_push[2] != 0.0 && b_push[3] != 0.0, "{b_push:?}");
        assert!((b_push[3] - b_force[3]).abs() > 1e-3, "{b_push:?} {b_force:?}");
    }

    fn geared(friction: f64, rotor: f64) -> Robot {
        Robot {
            motor: Motor {
                friction_torque: friction,
                rotor_inertia: rotor,
                ..Motor::VEX_393
            },
            ..Robot::DEFAULT
        }
    }

    /// [`geared`] with rigid gears (no backlash).
    fn rigid(friction: f64, rotor: f64) -> Robot {
        let robot = geared(friction, rotor);
        Robot {
            motor: Motor {
                backlash: 0.0,
                ..robot.motor
            },
            ..robot
        }
    }

    /// The drive of a contact decided for `supply`.
    fn drive_of(supply: Supply, contact: &Contact) -> Drive {
        Drive {
            supply,
            engaged: contact.engaged,
            grip: contact.grip,
            ..Drive::default()
        }
    }

    /// The rotors' kinetic energy ½·2J·(ṗ/r + θ̇)² adds 2J·(1/r², 1/r; 1/r, 1) to the mass
    /// matrix of (p, θ), written out here and solved with nalgebra.
    #[test]
    fn the_rotors_turn_with_the_wheels_while_the_teeth_are_in_contact() {
        let robot = geared(0.0, 6.5e-4);
        let s = State {
            p: 0.1,
            theta: 0.2,
            p_dot: 0.3,
            theta_dot: -0.5,
        };
        let drive = Drive {
            supply: robot.motor.supply(30.0),
            engaged: true,
            ..Drive::default()
        };
        let (derivative, _, force) = robot.derivative(&s, &drive);
        let (big_m, m, j, l, b, g, r) = (0.5, 0.2, 0.006, 0.3, 0.1, 9.8, WHEEL_RADIUS);
        let rotors = 2.0 * 6.5e-4;
        let mass = nalgebra::Matrix2::new(
            big_m + m + rotors / (r * r),
            -m * l * s.theta.cos() + rotors / r,
            -m * l * s.theta.cos() + rotors / r,
            j + m * l * l + rotors,
        );
        let omega = s.p_dot / r + s.theta_dot;
        let torque = 2.0 * 0.348 / 1.5 * (7.2 * 30.0 / 84.0 - 0.6875 * omega);
        let rhs = nalgebra::Vector2::new(
            -b * s.p_dot - m * l * s.theta.sin() * s.theta_dot * s.theta_dot + torque / r,
            m * g * l * s.theta.sin() + torque,
        );
        let expected = mass.lu().solve(&rhs).unwrap();
        assert!(
            (derivative.p_dot - expected[0]).abs() < 1e-9,
            "{derivative:?} {expected}"
        );
        assert!(
            (derivative.theta_dot - expected[1]).abs() < 1e-9,
            "{derivative:?} {expected}"
        );
        assert!((force - torque / r).abs() < 1e-12);
        // With the gears apart the rotors are not carried: the pendulum alone.
        let apart = Drive {
            engaged: false,
            ..drive
        };
        let free = robot.pendulum.accelerations(&s, &Forces::default());
        let (derivative, _, _) = robot.derivative(&s, &apart);
        assert_eq!((derivative.p_dot, derivative.theta_dot), free);
    }

    /// Only teeth in contact, with the motors on, can hold the wheels: with the gears apart
    /// (a gap inside the play) or the motors off, a rolling robot keeps its speed and no
    /// stick is decided, even just after one; no friction direction is held while the gears
    /// are apart or the gearbox has no friction (the doc of [`Grip::Slip`]).
    #[test]
    fn only_engaged_teeth_of_running_motors_can_stick() {
        let rolling = State {
            p_dot: 0.3,
            ..State::default()
        };
        let robot = geared(0.13, 0.0);
        let brake = robot.motor.supply(0.0);
        let apart = robot.contact(&rolling, 0.0, &brake, Grip::Stick);
        let expected = Contact {
            engaged: false,
            grip: Grip::Slip(0.0),
            state: rolling,
        };
        assert_eq!(apart, expected);
        // The wheel runs ahead of the standing motor side: the back wall is in contact.
        let off = Robot {
            motor_enabled: false,
            ..robot
        };
        let contact = off.contact(&rolling, -0.025, &brake, Grip::Stick);
        assert!(contact.engaged && contact.grip != Grip::Stick, "{contact:?}");
        assert_eq!(contact.state, rolling);
        let frictionless = rigid(0.0, 0.0);
        let contact = frictionless.contact(&rolling, 0.0, &brake, Grip::Slip(0.0));
        assert_eq!(contact.grip, Grip::Slip(0.0));
    }

    /// A body tipping at rest must be held by a torque against its lean (θ > 0 falls
    /// towards +θ and drags the base towards +p, so the wheels would speed up forwards
    /// relative to the body: the holding torque is negative). At the forward wall of the
    /// play the teeth can only push forwards, so there they part instead of holding a body
    /// leaning forwards, and stay in contact for one upright or leaning back; at the back
    /// wall (driven backwards) the other way round.
    #[test]
    fn teeth_at_a_wall_part_rather_than_pull() {
        let robot = geared(0.13, 0.0);
        for (gap, command, wall) in [(0.025, 0.0, 1.0), (-0.025, -20.0, -1.0)] {
            let supply = robot.motor.supply(command);
            assert!(robot.motor.engaged(gap, &supply, 0.0), "gap {gap}");
            for theta in [0.1, 0.0, -0.1] {
                let leaning = State {
                    theta,
                    ..State::default()
                };
                let holding = robot.holding_torque(&leaning, &Drive::default(), theta.sin_cos());
                assert!(holding * theta <= 0.0, "θ = {theta}: {holding}");
                let contact = robot.contact(&leaning, gap, &supply, Grip::Stick);
                if theta * wall > 0.0 {
                    let parted = Contact {
                        engaged: false,
                        grip: Grip::Slip(0.0),
                        state: leaning,
                    };
                    assert_eq!(contact, parted, "gap {gap}, θ = {theta}");
                } else {
                    assert!(contact.engaged, "gap {gap}, θ = {theta}: {contact:?}");
                }
            }
        }
    }

    /// Upright at rest the robot needs no holding torque; a command whose stall torque stays
    /// within the friction (0.13 N·m is 0.56 V, 6.5 counts) leaves the gear stuck, one above
    /// it slips forwards.
    #[test]
    fn a_command_inside_the_dead_band_leaves_the_gear_stuck() {
        let robot = rigid(0.13, 0.0);
        let rest = State::default();
        for command in [0.0, 5.0, -6.0] {
            let contact = robot.contact(&rest, 0.0, &robot.motor.supply(command), Grip::default());
            assert_eq!(contact.grip, Grip::Stick, "command {command}");
            let drive = drive_of(robot.motor.supply(command), &contact);
            let (derivative, _, force) = robot.derivative(&rest, &drive);
            assert_eq!((derivative.p_dot, derivative.theta_dot, force), (0.0, 0.0, 0.0));
        }
        for (command, direction) in [(8.0, 1.0), (-8.0, -1.0)] {
            let contact = robot.contact(&rest, 0.0, &robot.motor.supply(command), Grip::default());
            assert_eq!(contact.grip, Grip::Slip(direction), "command {command}");
        }
    }

    /// While stuck, the wheels turn with the body: the robot tips as one rigid body rolling
    /// on locked wheels, ṗ/r + θ̇ = 0 (a falling robot needs little holding torque: the
    /// gear holds it on its own), while a command of 6 pushes with 2·0.348/1.5·0.514 V
    /// = 0.239 N·m, just inside both motors' 0.26 N·m of friction: the gear slips once the
    /// torque it must hold against the motors passes the Coulomb torque. Each step is
    /// classical RK4 with the contact decided at its start.
    #[test]
    fn a_stuck_gear_breaks_away_at_the_coulomb_torque_and_never_chatters() {
        let robot = rigid(0.13, 0.0);
        let mut state = State {
            theta: 0.01,
            ..State::default()
        };
        let supply = robot.motor.supply(6.0);
        let mut grip = Grip::default();
        let mut grips = Vec::new();
        let mut break_away = None;
        for _ in 0..1500 {
            let contact = robot.contact(&state, 0.0, &supply, grip);
            if grip == Grip::Stick && contact.grip != Grip::Stick {
                break_away = Some(state);
            }
            grip = contact.grip;
            grips.push(grip);
            state = rk4(&robot, &contact.state, &drive_of(supply, &contact), 1e-3);
            if grip == Grip::Stick {
                assert!(robot.relative_wheel_speed(&state).abs() < 1e-12, "{state:?}");
            }
        }
        // Stuck first, then slipping forwards; no phase is a chatter of a few steps.
        let first_slip = grips.iter().position(|g| *g != Grip::Stick).expect("it slips at last");
        assert!(first_slip > 500, "stuck for {first_slip} steps");
        assert_eq!(grips[first_slip], Grip::Slip(1.0));
        let mut phases = grips.chunk_by(|a, b| a == b).map(<[Grip]>::len).collect::<Vec<_>>();
        phases.pop();
        assert!(phases.iter().all(|&steps| steps > 100), "{phases:?}");
        // It breaks away where the friction the gear needs reaches both motors' 0.26 N·m.
        let at = break_away.unwrap();
        let drive = Drive {
            supply,
            engaged: true,
            ..Drive::default()
        };
        let holding = robot.holding_torque(&at, &drive, at.theta.sin_cos());
        let needed = holding - 2.0 * robot.motor.torque(&supply, 0.0);
        assert!((needed.abs() - 0.26).abs() < 1e-3, "{needed} at {at:?}");
    }

    /// A robot rolling with its motors braking and no gravity: the friction and the brake
    /// stop the wheels relative to the body, and once stopped they stay stopped (no
    /// chattering: the crossing step's overshoot is taken out, then the gear sticks).
    #[test]
    fn a_rolling_wheel_stops_by_friction_and_stays_stopped() {
        let mut robot = rigid(0.13, 6.5e-4);
        robot.pendulum.gravity = 0.0;
        let mut state = State {
            p_dot: 0.3,
            ..State::default()
        };
        let supply = robot.motor.supply(0.0);
        let mut grip = Grip::default();
        let mut stopped_at = None;
        for step in 0..300 {
            let contact = robot.contact(&state, 0.0, &supply, grip);
            grip = contact.grip;
            if grip == Grip::Stick && stopped_at.is_none() {
                stopped_at = Some(step);
            }
            if stopped_at.is_some() {
                assert_eq!(grip, Grip::Stick, "step {step}");
            } else {
                assert_eq!(grip, Grip::Slip(1.0), "step {step}");
            }
            state = rk4(&robot, &contact.state, &drive_of(supply, &contact), 1e-3);
        }
        assert!(stopped_at.is_some_and(|step| step > 2), "{stopped_at:?}");
        assert!(robot.relative_wheel_speed(&state).abs() < 1e-12);
    }

    /// Settling takes out the wheel's relative speed by an impulse along (1/r, 1) alone:
    /// the impulse changes the generalised momentum M·q̇ only in that direction.
    #[test]
    fn settling_is_a_plastic_impact_on_the_wheels() {
        let robot = geared(0.13, 6.5e-4);
        let s = State {
            p: 0.0,
            theta: 0.3,
            p_dot: 0.2,
            theta_dot: 0.4,
        };
        let settled = robot.settled(&s);
        assert!(robot.relative_wheel_speed(&settled).abs() < 1e-12);
        let (mass, _) = robot.pendulum.equations(&s, &Forces::default(), s.theta.sin_cos());
        let mass = robot.mass_with_rotors(mass);
        let momentum = |x: &State| {
            [
                mass[0][0] * x.p_dot + mass[0][1] * x.theta_dot,
                mass[1][0] * x.p_dot + mass[1][1] * x.theta_dot,
            ]
        };
        let (before, after) = (momentum(&s), momentum(&settled));
        // Δ(M·q̇) = a·P with a = (1/r, 1): the first component is the second over r.
        let change = [after[0] - before[0], after[1] - before[1]];
        assert!((change[0] - change[1] / WHEEL_RADIUS).abs() < 1e-12, "{change:?}");
        assert_eq!((settled.p, settled.theta), (s.p, s.theta));
    }

    fn rk4(robot: &Robot, s: &State, drive: &Drive, h: f64) -> State {
        let k1 = robot.derivative(s, drive).0;
        let k2 = robot.derivative(&s.plus(&k1, h / 2.0), drive).0;
        let k3 = robot.derivative(&s.plus(&k2, h / 2.0), drive).0;
        let k4 = robot.derivative(&s.plus(&k3, h), drive).0;
        s.plus(&k1, h / 6.0)
            .plus(&k2, h / 3.0)
            .plus(&k3, h / 3.0)
            .plus(&k4, h / 6.0)
    }
}
