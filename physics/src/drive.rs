//! The drive: VEX motor controller, two DC motors (one per wheel, same command) and the
//! gearbox backlash between each motor and its wheel.
//!
//! The motor's electrical time constant L/R is well below the 1 ms solver step, so the
//! current follows the voltage. The motor controller is an H-bridge switching the battery
//! at a duty cycle d set by the command ([`CommandCurve`]); a battery of open-circuit
//! voltage E and internal resistance R_b shared by both motors makes each motor see a
//! Thévenin source d·E behind R + 2·R_b·d² ([`Supply`]), so the current
//! i = (d·E − k_e·ω)/(R + 2·R_b·d²) needs no iteration and the voltage sags with the
//! current. At command 0 the bridge either shorts the motor (brake: d = 0 behind R) or
//! opens it (coast: no current).
//!
//! Backlash is a dead zone of width `backlash` in the gear train, modelled with a massless
//! motor side: while the gap is open no torque reaches the wheel and the motor side turns at
//! its free speed, where its torque balances its friction ([`Motor::free_speed`]); once the
//! gap closes the motor drives the wheel until the motor side would run ahead of, or fall
//! behind, the wheel again. With the gears in contact the rotor's inertia, reflected
//! through the gear ratio, adds to the wheel's ([`Motor::rotor_inertia`]) and the gearbox
//! friction acts on the wheel's speed relative to the body: Coulomb plus viscous while it
//! slips, a stuck gear while the torque it must hold stays below the Coulomb torque
//! ([`crate::robot::Grip`]). The encoders sit on the wheel axles, after the gearbox, so
//! they see the wheel, not the motor.

use serde::{Deserialize, Serialize};

/// Motors on the robot; both get the same command in this planar model.
pub const MOTORS: f64 = 2.0;
/// The VEX command range.
pub const COMMAND_LIMIT: f64 = 127.0;
/// Breakpoints of a [`CommandCurve`] table.
pub const CURVE_POINTS: usize = 8;

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Motor {
    /// Open-circuit voltage of the battery, V.
    pub battery_voltage: f64,
    /// Internal resistance of the battery and its wiring, shared by both motors, Ω.
    pub battery_resistance: f64,
    /// Command above which the linear curve's output voltage no longer rises.
    pub command_full_scale: f64,
    pub curve: CommandCurve,
    /// At command 0: false shorts the motor (brake), true leaves it open (coast).
    pub coast: bool,
    pub resistance: f64,
    pub torque_constant: f64,
    pub back_emf_constant: f64,
    /// Total gear play, rad (0: no backlash).
    pub backlash: f64,
    /// Coulomb friction of motor and gearbox at the output shaft, N·m per motor.
    pub friction_torque: f64,
    /// Viscous friction of motor and gearbox at the output shaft, N·m·s/rad per motor.
    pub viscous_friction: f64,
    /// Rotor inertia reflected to the output shaft (J_rotor·N²), kg·m² per motor.
    pub rotor_inertia: f64,
}

/// How the motor controller turns a command into a duty cycle (a fraction of the battery).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct CommandCurve {
    /// [`LINEAR_CURVE`]: duty = command / `command_full_scale`; [`TABLE_CURVE`]: the table.
    pub kind: i32,
    /// Commands of the table's breakpoints, strictly increasing, in (0, 127].
    pub commands: [f64; CURVE_POINTS],
    /// Duty cycle at each breakpoint, 0..1, never falling; (0, 0) is the first point,
    /// the last duty holds above the last command, the sign follows the command's.
    pub duties: [f64; CURVE_POINTS],
}

/// `CommandCurve::kind` of the linear curve, saturating at `command_full_scale`.
pub const LINEAR_CURVE: i32 = 1;
/// `CommandCurve::kind` of the breakpoint table.
pub const TABLE_CURVE: i32 = 2;

/// The FMI Enumeration type of the plant's `motor_curve`.
pub const CURVE_TYPE_NAME: &str = "MotorCommandCurve";
/// Its items, (name, description) of the values 1, 2.
pub const CURVE_TYPE_ITEMS: &[(&str, &str)] = &[
    (
        "linear",
        "duty = command / motor_command_full_scale, flat above it (the default)",
    ),
    (
        "table",
        "the breakpoints motor_curve_command_k -> motor_curve_duty_k, linear in between",
    ),
];

impl CommandCurve {
    /// The Motor Controller 29's command → speed curve as VEX users measured it on
    /// free-running 393 motors (half speed at about 24, flat above about 88), read off the
    /// published `trueSpeed` linearisation table (docs/plant.md#the-drive-at-small-commands):
    /// the free speed taken as the duty cycle, which is exact for a motor without friction.
    pub const MC29_MEASURED: CommandCurve = CommandCurve {
        kind: TABLE_CURVE,
        commands: [8.0, 12.0, 16.0, 24.0, 32.0, 48.0, 88.0, 127.0],
        duties: [0.031, 0.126, 0.276, 0.512, 0.669, 0.843, 0.976, 1.0],
    };

    /// The linear curve, with the measured table kept for when `kind` selects it.
    pub const LINEAR: CommandCurve = CommandCurve {
        kind: LINEAR_CURVE,
        ..Self::MC29_MEASURED
    };

    /// The table's duty at |command|, linear between breakpoints.
    fn table_duty(&self, magnitude: f64) -> f64 {
        let mut previous = (0.0, 0.0);
        for (&command, &duty) in self.commands.iter().zip(&self.duties) {
            if magnitude <= command {
                let (c0, d0) = previous;
                return d0 + (duty - d0) * (magnitude - c0) / (command - c0);
            }
            previous = (command, duty);
        }
        previous.1
    }

    /// The table's command for a duty cycle, −1..1: its inverse, linear between breakpoints,
    /// the lowest command of a flat stretch, the last breakpoint's command at or above its
    /// duty. This is what a controller that linearises the motor controller sends (VEX
    /// teams' `trueSpeed` tables).
    pub fn command_for(&self, duty: f64) -> f64 {
        let wanted = duty.abs().min(1.0);
        let mut previous = (0.0, 0.0);
        for (&command, &point) in self.commands.iter().zip(&self.duties) {
            if wanted <= point && point > previous.1 {
                let (c0, d0) = previous;
                return (c0 + (command - c0) * (wanted - d0) / (point - d0)).copysign(duty);
            }
            previous = (command, point);
        }
        previous.0.copysign(duty)
    }

    /// Why the table cannot be used, if it cannot.
    pub fn problem(&self) -> Option<String> {
        let mut previous = (0.0, 0.0);
        for (k, (&command, &duty)) in self.commands.iter().zip(&self.duties).enumerate() {
            let point = k + 1;
            if !(command > previous.0 && command <= COMMAND_LIMIT) {
                return Some(format!(
                    "motor_curve_command_{point} = {command} must lie above the previous breakpoint ({}) and at most 127",
                    previous.0
                ));
            }
            if !(duty >= previous.1 && duty <= 1.0) {
                return Some(format!(
                    "motor_curve_duty_{point} = {duty} must lie between the previous breakpoint's duty ({}) and 1",
                    previous.1
                ));
            }
            previous = (command, duty);
        }
        None
    }
}

/// What the motor controller puts across each motor: a source `voltage` behind
/// `resistance` (the winding's and the battery's share; infinite when coasting).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Supply {
    pub voltage: f64,
    pub resistance: f64,
}

impl Motor {
    /// VEX 393 (torque gearing) on the 7.2 V pack: 1.67 N·m and 4.8 A stall, 100 rpm free,
    /// 1.5 Ω; the VEX motor controller flattens above |84|; metal gears, ≈ 3° of play assumed.
    /// The paper's idealisation of the rest: an ideal battery, a linear motor controller
    /// that brakes at 0, no friction and no rotor inertia in the gearbox.
    pub const VEX_393: Motor = Motor {
        battery_voltage: 7.2,
        battery_resistance: 0.0,
        command_full_scale: 84.0,
        curve: CommandCurve::LINEAR,
        coast: false,
        resistance: 1.5,
        torque_constant: 0.348,
        back_emf_constant: 0.6875,
        backlash: 0.05,
        friction_torque: 0.0,
        viscous_friction: 0.0,
        rotor_inertia: 0.0,
    };

    /// Fraction of the battery the motor controller applies for a command, −1..1.
    pub fn duty(&self, command: f64) -> f64 {
        let command = command.clamp(-COMMAND_LIMIT, COMMAND_LIMIT);
        if self.curve.kind == TABLE_CURVE {
            self.curve.table_duty(command.abs()).copysign(command)
        } else {
            (command / self.command_full_scale).clamp(-1.0, 1.0)
        }
    }

    /// The source each motor sees for a command (see the module's notes).
    pub fn supply(&self, command: f64) -> Supply {
        let duty = self.duty(command);
        if duty == 0.0 && self.coast {
            return Supply {
                voltage: 0.0,
                resistance: f64::INFINITY,
            };
        }
        Supply {
            voltage: self.battery_voltage * duty,
            resistance: self.resistance + MOTORS * self.battery_resistance * duty * duty,
        }
    }

    /// Open-circuit voltage for a command (the ideal battery's terminal voltage × duty).
    pub fn voltage(&self, command: f64) -> f64 {
        self.supply(command).voltage
    }

    /// The mean voltage across one motor's terminals turning at `omega`: the source less
    /// the battery's sag (0 when coasting: the bridge applies nothing).
    pub fn terminal_voltage(&self, supply: &Supply, omega: f64) -> f64 {
        if supply.resistance.is_infinite() {
            return 0.0;
        }
        let sag = supply.resistance - self.resistance;
        supply.voltage - sag * (supply.voltage - self.back_emf_constant * omega) / supply.resistance
    }

    /// Electrical torque of one motor at relative speed `omega`, before friction.
    pub fn torque(&self, supply: &Supply, omega: f64) -> f64 {
        self.torque_constant / supply.resistance * (supply.voltage - self.back_emf_constant * omega)
    }

    /// Gearbox friction of one motor turning at `omega` while it slips in `direction`
    /// (+1, −1; 0 leaves the Coulomb part out).
    pub fn friction(&self, direction: f64, omega: f64) -> f64 {
        self.friction_torque * direction + self.viscous_friction * omega
    }

    /// Speed of the unloaded (massless) motor side: where its torque meets its friction, 0
    /// inside the friction's dead band; `None` when nothing holds it (coasting without
    /// friction), so that it follows the wheel.
    pub fn free_speed(&self, supply: &Supply) -> Option<f64> {
        if self.friction_torque == 0.0 && self.viscous_friction == 0.0 {
            return supply
                .resistance
                .is_finite()
                .then(|| supply.voltage / self.back_emf_constant);
        }
        let stall = self.torque(supply, 0.0);
        if stall.abs() <= self.friction_torque {
            return Some(0.0);
        }
        let damping = self.torque_constant * self.back_emf_constant / supply.resistance + self.viscous_friction;
        Some((stall - self.friction_torque.copysign(stall)) / damping)
    }

    /// Whether the gear teeth are in contact, given the gap position `gap` (motor side
    /// minus wheel side, rad) and how fast the motor side would move if free.
    pub fn engaged(&self, gap: f64, supply: &Supply, omega: f64) -> bool {
        let half = 0.5 * self.backlash;
        let pushes_forward = self.free_speed(supply).is_none_or(|free| free >= omega);
        (gap >= half && pushes_forward) || (gap <= -half && !pushes_forward)
    }

    /// The rate of change of the gap while the gears are apart.
    pub fn gap_rate(&self, supply: &Supply, omega: f64) -> f64 {
        self.free_speed(supply).map_or(0.0, |free| free - omega)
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

    /// An ideal source of `volts` behind the winding (the ideal battery's supply).
    fn source(volts: f64) -> Supply {
        Supply {
            voltage: volts,
            resistance: 1.5,
        }
    }

    #[test]
    fn command_to_voltage_flattens_above_full_scale() {
        let m = vex();
        for (command, volts) in [(42.0, 3.6), (-84.0, -7.2), (127.0, 7.2), (500.0, 7.2)] {
            assert_eq!(m.voltage(command), volts, "command {command}");
        }
        assert_eq!(m.supply(42.0), source(3.6));
    }

    #[test]
    fn stall_torque_and_free_speed_match_the_vex_393() {
        let m = vex();
        // 7.2 V stall: k_t·V/R = 0.348·7.2/1.5 = 1.67 N·m; free speed V/k_e = 10.47 rad/s = 100 rpm.
        let full = source(7.2);
        assert!((m.torque(&full, 0.0) - 1.67).abs() < 0.005);
        let free = m.free_speed(&full).unwrap();
        assert!((free * 60.0 / std::f64::consts::TAU - 100.0).abs() < 0.05);
        assert!(m.torque(&full, free).abs() < 1e-12);
    }

    /// Viscous friction alone (no Coulomb part) still slows the free motor: its torque
    /// k_t/R·(V − k_e·ω) meets b·ω below the frictionless V/k_e.
    #[test]
    fn viscous_friction_alone_lowers_the_free_speed() {
        let m = Motor {
            viscous_friction: 0.002,
            ..vex()
        };
        let free = m.free_speed(&source(3.6)).unwrap();
        assert!((m.torque(&source(3.6), free) - 0.002 * free).abs() < 1e-12, "{free}");
        assert!(free < 3.6 / 0.6875 - 0.01, "{free}");
    }

    /// After a solver step the gap is kept inside the play: ±half the backlash.
    #[test]
    fn a_gap_beyond_the_play_is_clamped_to_its_edge() {
        let m = vex();
        for (gap, clamped) in [(0.05, 0.02), (-0.05, -0.02), (0.015, 0.015), (-0.015, -0.015)] {
            assert_eq!(m.clamp_gap(gap), clamped, "gap {gap}");
        }
    }

    #[test]
    fn backlash_passes_no_torque_until_the_gap_closes() {
        let m = vex();
        // Gap in the middle of the play: free, the motor side runs at 5.236 rad/s.
        let (forward, backward) = (source(3.6), source(-3.6));
        assert!(!m.engaged(0.0, &forward, 0.0));
        assert!((m.gap_rate(&forward, 0.0) - 3.6 / 0.6875).abs() < 1e-12);
        // Crossing 0.02 rad takes 0.02 / 5.236 s = 3.82 ms; at the wall it drives.
        assert!(m.engaged(0.02, &forward, 0.0));
        assert!((m.torque(&forward, 0.0) - 0.348 / 1.5 * 3.6).abs() < 1e-12);
        // At the forward wall but commanded backwards: the teeth part.
        assert!(!m.engaged(0.02, &backward, 0.0));
        assert!(m.gap_rate(&backward, 0.0) < 0.0);
    }

    /// With the gap open the motor side spins freely at its no-load speed and the wheel at
    /// its own: the gap (motor angle − wheel angle) grows at their difference, whatever way
    /// the wheel turns. 3.6 V gives 3.6 / 0.6875 = 5.2363636 rad/s of free motor speed.
    #[test]
    fn an_open_gap_moves_at_the_motor_speed_minus_the_wheel_speed() {
        let m = vex();
        let free = 5.236_363_636_363_636;
        for (omega, expected) in [(3.0, free - 3.0), (-2.0, free + 2.0), (8.0, free - 8.0)] {
            let gap_rate = m.gap_rate(&source(3.6), omega);
            assert!((gap_rate - expected).abs() < 1e-12, "ω = {omega}: {gap_rate}");
        }
        // No voltage: the motor side stands still and a wheel rolling at 4 rad/s opens the
        // gap backwards at 4 rad/s; the teeth meet at the back wall and drive (brake) it.
        let off = source(0.0);
        assert!((m.gap_rate(&off, 4.0) + 4.0).abs() < 1e-12);
        assert!(m.engaged(-0.02, &off, 4.0) && !m.engaged(0.02, &off, 4.0));
        // A wheel faster than the free motor side runs ahead: at the forward wall the teeth part.
        assert!(!m.engaged(0.02, &source(3.6), 8.0) && m.engaged(-0.02, &source(3.6), 8.0));
        // Engaged, the torque falls with the wheel speed by back-EMF: k_t/R·(V − k_e·ω).
        let torque = m.torque(&source(3.6), 3.0);
        assert!((torque - 0.348 / 1.5 * (3.6 - 0.6875 * 3.0)).abs() < 1e-12, "{torque}");
    }

    /// A battery of internal resistance R_b feeding two motors at duty d: each motor's
    /// current i = (d·E − k_e·ω)/(R + 2·R_b·d²), and the battery's terminal voltage is
    /// E − R_b·(2·d·i), worked here from Kirchhoff's laws for the averaged H-bridge.
    #[test]
    fn a_battery_with_internal_resistance_sags_with_the_current() {
        let m = Motor {
            battery_resistance: 0.3,
            ..vex()
        };
        let (duty, omega) = (0.5, 2.0);
        let supply = m.supply(42.0);
        let current = (duty * 7.2 - 0.6875 * omega) / (1.5 + 2.0 * 0.3 * duty * duty);
        assert!((m.torque(&supply, omega) - 0.348 * current).abs() < 1e-12);
        let battery_terminal = 7.2 - 0.3 * 2.0 * duty * current;
        let motor_terminal = duty * battery_terminal;
        assert!((m.terminal_voltage(&supply, omega) - motor_terminal).abs() < 1e-12);
        // The winding's own drop plus the back-EMF is the terminal voltage.
        assert!((motor_terminal - (1.5 * current + 0.6875 * omega)).abs() < 1e-12);
        // Stalled at full command the pack sags from 7.2 V to 7.2·1.5/(1.5 + 0.6) = 5.14 V.
        let stall = m.supply(127.0);
        assert!((m.terminal_voltage(&stall, 0.0) - 7.2 * 1.5 / 2.1).abs() < 1e-12);
        // No current, no sag: the free motor sees the open-circuit voltage.
        let free = m.free_speed(&supply).unwrap();
        assert!((m.terminal_voltage(&supply, free) - 3.6).abs() < 1e-12);
    }

    #[test]
    fn command_zero_brakes_or_coasts() {
        let brake = vex();
        assert_eq!(brake.supply(0.0), source(0.0));
        // Braking, a wheel turning at 4 rad/s meets k_t·k_e/R·4 = 0.638 N·m against it.
        assert!((brake.torque(&brake.supply(0.0), 4.0) + 0.348 * 0.6875 / 1.5 * 4.0).abs() < 1e-12);
        let coast = Motor { coast: true, ..vex() };
        let open = coast.supply(0.0);
        assert_eq!(coast.torque(&open, 4.0), 0.0);
        assert_eq!(coast.terminal_voltage(&open, 4.0), 0.0);
        // Nothing holds a frictionless open motor: it turns with the wheel, the gap stays.
        assert_eq!(coast.free_speed(&open), None);
        assert_eq!(coast.gap_rate(&open, 4.0), 0.0);
        assert!(coast.engaged(0.02, &open, 4.0) && !coast.engaged(0.0, &open, 4.0));
        // A command other than 0 drives as before.
        assert_eq!(coast.supply(42.0), source(3.6));
    }

    /// The free motor side's speed where k_t/R·(V − k_e·ω) = τ_c + b·ω: 0 while the stall
    /// torque k_t·V/R stays within τ_c (0.13 N·m is 0.56 V, 6.5 counts of the linear curve).
    #[test]
    fn friction_makes_a_dead_band_and_slows_the_free_motor() {
        let m = Motor {
            friction_torque: 0.13,
            viscous_friction: 0.002,
            ..vex()
        };
        let dead_band_voltage = 0.13 * 1.5 / 0.348;
        for volts in [0.0, 0.3, dead_band_voltage, -dead_band_voltage] {
            assert_eq!(m.free_speed(&source(volts)), Some(0.0), "{volts} V");
        }
        let free = m.free_speed(&source(3.6)).unwrap();
        let balance = 0.348 / 1.5 * (3.6 - 0.6875 * free) - (0.13 + 0.002 * free);
        assert!(balance.abs() < 1e-12, "{free}: {balance}");
        let backwards = m.free_speed(&source(-3.6)).unwrap();
        assert!((backwards + free).abs() < 1e-12);
        assert_eq!(m.friction(-1.0, -2.0), -0.13 - 0.004);
        // Coasting with friction: the motor side stands, the wheel opens the gap at its speed.
        let coast = Motor { coast: true, ..m };
        assert_eq!(coast.gap_rate(&coast.supply(0.0), 4.0), -4.0);
    }

    #[test]
    fn the_measured_curve_interpolates_its_table() {
        let m = Motor {
            curve: CommandCurve::MC29_MEASURED,
            ..vex()
        };
        assert_eq!(m.duty(0.0), 0.0);
        assert!((m.duty(4.0) - 0.0155).abs() < 1e-12);
        assert!((m.duty(-20.0) + 0.394).abs() < 1e-12);
        assert_eq!(m.duty(24.0), 0.512);
        assert_eq!(m.duty(127.0), 1.0);
        assert_eq!(m.duty(300.0), 1.0);
        assert_eq!(CommandCurve::MC29_MEASURED.problem(), None);
        // The linear curve ignores the table.
        assert_eq!(vex().duty(24.0), 24.0 / 84.0);
    }

    /// The inverse, checked by the forward curve: duty → command → duty comes back, and
    /// half the battery takes 24 counts.
    #[test]
    fn the_curves_inverse_gives_the_command_for_a_duty() {
        let m = Motor {
            curve: CommandCurve::MC29_MEASURED,
            ..vex()
        };
        for duty in [0.0, 0.01, 0.2, 0.5, -0.5, 0.9, 0.99, -0.999] {
            let command = m.curve.command_for(duty);
            assert!(
                (m.duty(command) - duty).abs() < 1e-12,
                "{duty}: {command} → {}",
                m.duty(command)
            );
        }
        assert!((m.curve.command_for(0.512) - 24.0).abs() < 1e-12);
        assert_eq!(m.curve.command_for(1.0), 127.0);
        assert_eq!(m.curve.command_for(-3.0), -127.0);
    }

    /// A table may start with a dead band (its first duty 0, which `problem` accepts): the
    /// inverse of duty 0 is then a command inside the band, not 0/0. The flat stretch from
    /// (0, 0) to (8, 0) has no slope to invert; the command where the duty starts to rise
    /// is the one that still gives 0, and small duties come back through the forward curve.
    #[test]
    fn the_inverse_of_a_table_with_a_dead_band_stays_inside_it() {
        let m = Motor {
            curve: CommandCurve {
                duties: [0.0, 0.126, 0.276, 0.512, 0.669, 0.843, 0.976, 1.0],
                ..CommandCurve::MC29_MEASURED
            },
            ..vex()
        };
        assert_eq!(m.curve.problem(), None);
        let command = m.curve.command_for(0.0);
        assert!((0.0..=8.0).contains(&command), "{command}");
        assert_eq!(m.duty(command), 0.0);
        for duty in [0.001, 0.05, -0.05] {
            let command = m.curve.command_for(duty);
            assert!((m.duty(command) - duty).abs() < 1e-12, "{duty}: {command}");
        }
    }

    #[test]
    fn a_table_that_does_not_rise_is_refused() {
        let mut curve = CommandCurve::MC29_MEASURED;
        curve.commands[3] = 16.0;
        assert_eq!(
            curve.problem().as_deref(),
            Some("motor_curve_command_4 = 16 must lie above the previous breakpoint (16) and at most 127")
        );
        let mut curve = CommandCurve::MC29_MEASURED;
        curve.duties[5] = 0.6;
        assert_eq!(
            curve.problem().as_deref(),
            Some("motor_curve_duty_6 = 0.6 must lie between the previous breakpoint's duty (0.669) and 1")
        );
        let mut curve = CommandCurve::MC29_MEASURED;
        curve.commands[7] = 130.0;
        assert_eq!(
            curve.problem().as_deref(),
            Some("motor_curve_command_8 = 130 must lie above the previous breakpoint (88) and at most 127")
        );
        curve.commands[7] = f64::NAN;
        assert!(curve.problem().is_some());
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
            assert!(m.engaged(0.0, &source(v), w), "{v} V, {w} rad/s");
        }
    }
}
