//! The drive: VEX motor controller, two DC motors (one per wheel, same command) and the
//! gearbox backlash between each motor and its wheel.
//!
//! The motor's electrical time constant L/R is well below the 1 ms solver step, so the
//! current follows the voltage: i = (V − k_e·ω)/R, torque k_t·i. The rotor's inertia is
//! left out: reflected through the gearbox it would sit on the motor side of the backlash,
//! which is taken as massless (its effect is a short spin-up when the gap opens). Backlash is
//! a dead zone of width `backlash` in the gear train, modelled with a massless motor side:
//! while the gap is open no torque reaches the wheel and the motor side turns at its
//! no-load speed V/k_e; once the gap closes the motor drives the wheel until the motor
//! side would run ahead of, or fall behind, the wheel again. The encoders sit on the wheel
//! axles, after the gearbox, so they see the wheel, not the motor.

use serde::{Deserialize, Serialize};

/// Motors on the robot; both get the same command in this planar model.
pub const MOTORS: f64 = 2.0;
/// The VEX command range.
pub const COMMAND_LIMIT: f64 = 127.0;

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Motor {
    pub battery_voltage: f64,
    /// Command above which the motor controller's output voltage no longer rises.
    pub command_full_scale: f64,
    pub resistance: f64,
    pub torque_constant: f64,
    pub back_emf_constant: f64,
    /// Total gear play, rad (0: no backlash).
    pub backlash: f64,
}

impl Motor {
    /// VEX 393 (torque gearing) on the 7.2 V pack: 1.67 N·m and 4.8 A stall, 100 rpm free,
    /// 1.5 Ω; the VEX motor controller flattens above |84|; metal gears, ≈ 3° of play assumed.
    pub const VEX_393: Motor = Motor {
        battery_voltage: 7.2,
        command_full_scale: 84.0,
        resistance: 1.5,
        torque_constant: 0.348,
        back_emf_constant: 0.6875,
        backlash: 0.05,
    };

    /// Terminal voltage for a command, saturated as the VEX motor controller does.
    pub fn voltage(&self, command: f64) -> f64 {
        let command = command.clamp(-COMMAND_LIMIT, COMMAND_LIMIT);
        self.battery_voltage * (command / self.command_full_scale).clamp(-1.0, 1.0)
    }

    /// Torque of one motor when it drives the wheel at relative speed `omega`.
    pub fn torque(&self, voltage: f64, omega: f64) -> f64 {
        self.torque_constant / self.resistance * (voltage - self.back_emf_constant * omega)
    }

    /// Speed at which an unloaded motor side turns.
    pub fn no_load_speed(&self, voltage: f64) -> f64 {
        voltage / self.back_emf_constant
    }

    /// Whether the gear teeth are in contact, given the gap position `gap` (motor side
    /// minus wheel side, rad) and how fast the motor side would move if free.
    pub fn engaged(&self, gap: f64, voltage: f64, omega: f64) -> bool {
        let half = 0.5 * self.backlash;
        let pushes_forward = self.no_load_speed(voltage) >= omega;
        (gap >= half && pushes_forward) || (gap <= -half && !pushes_forward)
    }

    /// Torque on one wheel and the rate of change of the gap, for a contact state decided
    /// by [`Motor::engaged`].
    pub fn drive(&self, engaged: bool, voltage: f64, omega: f64) -> (f64, f64) {
        if engaged {
            (self.torque(voltage, omega), 0.0)
        } else {
            (0.0, self.no_load_speed(voltage) - omega)
        }
    }

    /// Keeps the gap inside the play after a solver step.
    pub fn clamp_gap(&self, gap: f64) -> f64 {
        gap.clamp(-0.5 * self.backlash, 0.5 * self.backlash)
    }
}

/// How the controller's command reaches the motor controller: RobotC's `motor[port] = u`
/// stores an integer (C's conversion truncates towards zero), and the Cortex sends the
/// command of ports 2–9 to the external Motor Controller 29 as a servo pulse, refreshed
/// about every 20 ms; between refreshes the motor controller keeps the last command.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct CommandLink {
    /// Truncate the command towards zero, as RobotC's integer motor command does.
    pub integer: bool,
    /// Time between refreshes of the motor controller's command, s (0: every solver step).
    pub update_period: f64,
}

impl CommandLink {
    /// RobotC on the VEX Cortex, motor on one of ports 2–9 through a Motor Controller 29.
    pub const CORTEX_PORTS_2_TO_9: CommandLink = CommandLink {
        integer: true,
        update_period: 0.02,
    };

    /// The command the motor controller receives for the controller's `command`.
    pub fn received(&self, command: f64) -> f64 {
        if self.integer { command.trunc() } else { command }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vex() -> Motor {
        Motor {
            backlash: 0.04,
            ..Motor::VEX_393
        }
    }

    #[test]
    fn command_to_voltage_flattens_above_full_scale() {
        let m = vex();
        assert_eq!(m.voltage(42.0), 3.6);
        assert_eq!(m.voltage(-84.0), -7.2);
        assert_eq!(m.voltage(127.0), 7.2);
        assert_eq!(m.voltage(500.0), 7.2);
    }

    #[test]
    fn stall_torque_and_free_speed_match_the_vex_393() {
        let m = vex();
        // 7.2 V stall: k_t·V/R = 0.348·7.2/1.5 = 1.67 N·m; free speed V/k_e = 10.47 rad/s = 100 rpm.
        assert!((m.torque(7.2, 0.0) - 1.67).abs() < 0.005);
        assert!((m.no_load_speed(7.2) * 60.0 / std::f64::consts::TAU - 100.0).abs() < 0.05);
        assert!(m.torque(7.2, m.no_load_speed(7.2)).abs() < 1e-12);
    }

    #[test]
    fn backlash_passes_no_torque_until_the_gap_closes() {
        let m = vex();
        // Gap in the middle of the play: free, the motor side runs at 5.236 rad/s.
        let (torque, gap_rate) = m.drive(m.engaged(0.0, 3.6, 0.0), 3.6, 0.0);
        assert_eq!(torque, 0.0);
        assert!((gap_rate - 3.6 / 0.6875).abs() < 1e-12);
        // Crossing 0.02 rad takes 0.02 / 5.236 s = 3.82 ms; at the wall it drives.
        let (torque, gap_rate) = m.drive(m.engaged(0.02, 3.6, 0.0), 3.6, 0.0);
        assert!((torque - 0.348 / 1.5 * 3.6).abs() < 1e-12);
        assert_eq!(gap_rate, 0.0);
        // At the forward wall but commanded backwards: the teeth part.
        let (torque, gap_rate) = m.drive(m.engaged(0.02, -3.6, 0.0), -3.6, 0.0);
        assert_eq!(torque, 0.0);
        assert!(gap_rate < 0.0);
    }

    /// With the gap open the motor side spins freely at its no-load speed and the wheel at
    /// its own: the gap (motor angle − wheel angle) grows at their difference, whatever way
    /// the wheel turns. 3.6 V gives 3.6 / 0.6875 = 5.2363636 rad/s of free motor speed.
    #[test]
    fn an_open_gap_moves_at_the_motor_speed_minus_the_wheel_speed() {
        let m = vex();
        let free = 5.236_363_636_363_636;
        for (omega, expected) in [(3.0, free - 3.0), (-2.0, free + 2.0), (8.0, free - 8.0)] {
            let (torque, gap_rate) = m.drive(false, 3.6, omega);
            assert_eq!(torque, 0.0, "ω = {omega}");
            assert!((gap_rate - expected).abs() < 1e-12, "ω = {omega}: {gap_rate}");
        }
        // No voltage: the motor side stands still and a wheel rolling at 4 rad/s opens the
        // gap backwards at 4 rad/s; the teeth meet at the back wall and drive (brake) it.
        let (_, gap_rate) = m.drive(m.engaged(0.0, 0.0, 4.0), 0.0, 4.0);
        assert!((gap_rate + 4.0).abs() < 1e-12, "{gap_rate}");
        assert!(m.engaged(-0.02, 0.0, 4.0) && !m.engaged(0.02, 0.0, 4.0));
        // A wheel faster than the free motor side runs ahead: at the forward wall the teeth part.
        assert!(!m.engaged(0.02, 3.6, 8.0) && m.engaged(-0.02, 3.6, 8.0));
        // Engaged, the torque falls with the wheel speed by back-EMF: k_t/R·(V − k_e·ω).
        let (torque, _) = m.drive(true, 3.6, 3.0);
        assert!((torque - 0.348 / 1.5 * (3.6 - 0.6875 * 3.0)).abs() < 1e-12, "{torque}");
    }

    #[test]
    fn robotc_commands_are_truncated_towards_zero() {
        let link = CommandLink::CORTEX_PORTS_2_TO_9;
        assert_eq!(link.received(41.9), 41.0);
        assert_eq!(link.received(-41.9), -41.0);
        assert_eq!(link.received(-0.7), 0.0);
        let ideal = CommandLink { integer: false, ..link };
        assert_eq!(ideal.received(41.9), 41.9);
    }

    #[test]
    fn zero_backlash_is_a_rigid_gear() {
        let m = Motor { backlash: 0.0, ..vex() };
        for (v, w) in [(3.0, 1.0), (-2.0, 4.0), (0.0, -3.0)] {
            assert_eq!(m.drive(m.engaged(0.0, v, w), v, w).0, m.torque(v, w));
        }
    }
}
