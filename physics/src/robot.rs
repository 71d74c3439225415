//! The pendulum and its drive together: the mechanical model the plant integrates and the
//! controller design linearises.

use crate::drive::{MOTORS, Motor};
use crate::dynamics::{Forces, Pendulum, State};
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
    /// Motor terminal voltage, V.
    pub voltage: f64,
    /// Whether the gear teeth are in contact (see `Motor::engaged`).
    pub engaged: bool,
    /// Horizontal force on the base besides the motors', N.
    pub external_force: f64,
    /// Horizontal push at the body's centre of mass, N.
    pub push: f64,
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
        let (torque, gap_rate) = if self.motor_enabled {
            self.motor
                .drive(drive.engaged, drive.voltage, self.relative_wheel_speed(s))
        } else {
            (0.0, 0.0)
        };
        let motor_force = MOTORS * torque / self.wheel_radius;
        let forces = Forces {
            base: drive.external_force + motor_force,
            body_torque: MOTORS * torque,
            push: drive.push,
        };
        (
            self.pendulum.derivative_with_sin_cos(s, &forces, sin_cos),
            gap_rate,
            motor_force,
        )
    }

    /// Jacobian (A, B) at the upright origin, by central differences of [`Robot::derivative`]
    /// with the gears in contact, for `input` in the role of u: the motor command in VEX
    /// counts (linear range), the external force or the push at the centre of mass in N.
    pub fn linearize(&self, input: Input) -> ([[f64; 4]; 4], [f64; 4]) {
        let f = |x: [f64; 4], u: f64| {
            let drive = match input {
                Input::MotorCommand => Drive {
                    voltage: self.motor.voltage(u),
                    engaged: true,
                    ..Drive::default()
                },
                Input::ExternalForce => Drive {
                    external_force: u,
                    engaged: true,
                    ..Drive::default()
                },
                Input::Push => Drive {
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
}
