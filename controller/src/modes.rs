//! The control laws beside the paper's PD (the `mode` parameter), free of any FMI code.
//!
//! `pd` is Fig. 5 on the raw signals d, d', x, v ([`crate::algorithm::control_law`]).
//! `lqr` and `pid` read the *estimated state* instead: θ̂ and θ̂̇ from the tilt estimate
//! ([`TiltEstimate`], filled once per sample by the selected estimator), p̂ and p̂̇ from the
//! encoders with the wheel's roll taken out (x = p + rθ, v = ṗ + rθ̇). Their default gains
//! come from `cargo robot design --defaults` ([`crate::mode_defaults`]).

use serde::{Deserialize, Serialize};

/// The control law (the `mode` parameter's values, in this order: 1, 2, 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The paper's four-gain PD on d, d', x and v (the default).
    Pd,
    /// PID on the position error and on the tilt error, with anti-windup.
    Pid,
    /// State feedback u = −K·(x̂ − x_ref) on the estimated (p, θ, ṗ, θ̇).
    Lqr,
}

impl Mode {
    /// The mode of the parameter's value (the table's range admits only 1, 2, 3).
    pub fn from_value(value: i32) -> Mode {
        match value {
            2 => Mode::Pid,
            3 => Mode::Lqr,
            _ => Mode::Pd,
        }
    }
}

/// The tilt as the laws read it: angle θ̂ (rad) and rate θ̂̇ (rad/s), computed once per
/// sample by the selected estimator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TiltEstimate {
    pub angle: f64,
    pub rate: f64,
}

impl TiltEstimate {
    /// The IR-only estimate: θ̂ = atan(d/2a) and, by the chain rule on the filtered d',
    /// θ̂̇ = d'·2a/((2a)² + d²).
    pub fn from_ir(tilt: f64, tilt_rate: f64, ir_sensor_distance: f64) -> TiltEstimate {
        let two_a = 2.0 * ir_sensor_distance;
        TiltEstimate {
            angle: (tilt / two_a).atan(),
            rate: tilt_rate * two_a / (two_a * two_a + tilt * tilt),
        }
    }

    /// The tilt signals (d, d') that this estimate means for the paper's PD law:
    /// d = 2a·tanθ̂, d' = 2a·θ̂̇/cos²θ̂ (the inverse of [`TiltEstimate::from_ir`]).
    pub fn as_ir_signals(&self, ir_sensor_distance: f64) -> (f64, f64) {
        let two_a = 2.0 * ir_sensor_distance;
        let cos = self.angle.cos();
        (two_a * self.angle.tan(), two_a * self.rate / (cos * cos))
    }
}

/// The estimated state (p̂, θ̂, ṗ̂, θ̂̇) from the wheel signals and the tilt estimate:
/// p̂ = x − r·θ̂, ṗ̂ = v − r·θ̂̇.
pub fn estimated_state(position: f64, speed: f64, tilt: &TiltEstimate, wheel_radius: f64) -> [f64; 4] {
    [
        position - wheel_radius * tilt.angle,
        tilt.angle,
        speed - wheel_radius * tilt.rate,
        tilt.rate,
    ]
}

/// The state-feedback gains of `lqr`: u = −(k_position·(p̂ − reference) + k_tilt·θ̂ +
/// k_speed·ṗ̂ + k_tilt_rate·θ̂̇), the K of u = −K·x on (p, θ, ṗ, θ̇) in command counts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateGains {
    /// Counts per m.
    pub k_position: f64,
    /// Counts per rad.
    pub k_tilt: f64,
    /// Counts per (m/s).
    pub k_speed: f64,
    /// Counts per (rad/s).
    pub k_tilt_rate: f64,
}

impl StateGains {
    /// −K·(x̂ − x_ref), unsaturated.
    pub fn command(&self, state: &[f64; 4], reference: f64) -> f64 {
        -(self.k_position * (state[0] - reference)
            + self.k_tilt * state[1]
            + self.k_speed * state[2]
            + self.k_tilt_rate * state[3])
    }
}

/// The gains of `pid`: a PID on the position error e_p = reference − p̂ plus a PID on the
/// tilt error e_θ = 0 − θ̂ (upright), derivatives on the measurement (−ṗ̂, −θ̂̇):
/// u = kp_p·e_p + ki_p·∫e_p + kd_p·(−ṗ̂) + kp_θ·e_θ + ki_θ·∫e_θ + kd_θ·(−θ̂̇).
/// With ki = 0 this is the `lqr` law with K = (kp_p, kp_θ, kd_p, kd_θ).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PidGains {
    pub kp_position: f64,
    pub ki_position: f64,
    pub kd_position: f64,
    pub kp_tilt: f64,
    pub ki_tilt: f64,
    pub kd_tilt: f64,
}

/// The integrals of `pid`: ∫e_p dt (m·s) and ∫e_θ dt (rad·s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Integrals {
    pub position: f64,
    pub tilt: f64,
}

impl PidGains {
    /// The command for the errors and integrals, unsaturated.
    fn command(&self, state: &[f64; 4], reference: f64, integrals: &Integrals) -> f64 {
        self.kp_position * (reference - state[0]) + self.ki_position * integrals.position
            - self.kd_position * state[2]
            - self.kp_tilt * state[1]
            + self.ki_tilt * integrals.tilt
            - self.kd_tilt * state[3]
    }

    /// One sample of period `period`: integrates the errors, except an integral whose
    /// growth would push a saturated command further into saturation (conditional
    /// integration, the clamping anti-windup), and returns the saturated command.
    pub fn sample(&self, state: &[f64; 4], reference: f64, integrals: &mut Integrals, period: f64, limit: f64) -> f64 {
        let errors = Integrals {
            position: reference - state[0],
            tilt: -state[1],
        };
        let tentative = Integrals {
            position: integrals.position + errors.position * period,
            tilt: integrals.tilt + errors.tilt * period,
        };
        let command = self.command(state, reference, &tentative);
        let winds_up = |push: f64| command.abs() > limit && push * command > 0.0;
        if !winds_up(self.ki_position * errors.position) {
            integrals.position = tentative.position;
        }
        if !winds_up(self.ki_tilt * errors.tilt) {
            integrals.tilt = tentative.tilt;
        }
        saturate(self.command(state, reference, integrals), limit)
    }
}

/// |u| ≤ limit; NaN (a broken input) commands nothing.
pub fn saturate(command: f64, limit: f64) -> f64 {
    if command.is_nan() {
        0.0
    } else {
        command.clamp(-limit, limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PID: PidGains = PidGains {
        kp_position: -100.0,
        ki_position: -20.0,
        kd_position: -300.0,
        kp_tilt: 500.0,
        ki_tilt: 0.0,
        kd_tilt: 100.0,
    };

    #[test]
    fn ir_estimate_is_the_angle_of_d_and_its_rate() {
        let a = 0.05;
        let theta: f64 = 0.2;
        let d = 2.0 * a * theta.tan();
        // d' = 2a·θ̇/cos²θ for θ̇ = 0.5 rad/s.
        let estimate = TiltEstimate::from_ir(d, 2.0 * a * 0.5 / theta.cos().powi(2), a);
        assert!((estimate.angle - theta).abs() < 1e-12 && (estimate.rate - 0.5).abs() < 1e-12);
    }

    #[test]
    fn estimated_state_takes_the_wheel_roll_out_of_the_encoders() {
        let tilt = TiltEstimate { angle: 0.1, rate: -0.2 };
        let state = estimated_state(0.0508 * 0.1 + 0.3, 0.0508 * -0.2 + 0.05, &tilt, 0.0508);
        let expected = [0.3, 0.1, 0.05, -0.2];
        for (got, want) in state.iter().zip(expected) {
            assert!((got - want).abs() < 1e-15, "{state:?}");
        }
    }

    #[test]
    fn pid_without_integrals_is_the_state_feedback_with_the_same_gains() {
        let lqr = StateGains {
            k_position: PID.kp_position,
            k_tilt: PID.kp_tilt,
            k_speed: PID.kd_position,
            k_tilt_rate: PID.kd_tilt,
        };
        let state = [0.01, 0.002, -0.01, 0.03];
        let proportional = PidGains {
            ki_position: 0.0,
            ..PID
        };
        let mut integrals = Integrals::default();
        let pid = proportional.sample(&state, 0.02, &mut integrals, 1e-3, 127.0);
        assert!((pid - lqr.command(&state, 0.02)).abs() < 1e-12, "{pid}");
        // The signs: a lean towards −p (θ > 0) drives towards −p.
        assert!(lqr.command(&[0.0, 0.01, 0.0, 0.0], 0.0) < 0.0);
    }

    #[test]
    fn integral_grows_with_the_error_and_stops_while_saturated() {
        let mut integrals = Integrals::default();
        let state = [-0.01, 0.0, 0.0, 0.0];
        let command = PID.sample(&state, 0.0, &mut integrals, 1e-3, 127.0);
        assert!((integrals.position - 0.01e-3).abs() < 1e-18 && integrals.tilt == 0.0);
        assert!((command - (-100.0 * 0.01 - 20.0 * 0.01e-3)).abs() < 1e-12);
        // A large error saturates the command: the integral that would push further stays.
        let far = [-10.0, 0.0, 0.0, 0.0];
        let mut held = Integrals::default();
        for _ in 0..1000 {
            assert_eq!(PID.sample(&far, 0.0, &mut held, 1e-3, 127.0), -127.0);
        }
        assert_eq!(held.position, 0.0, "no windup at the limit");
        // Saturated by the tilt, an integral that pulls the command back still integrates.
        let mut unwinding = Integrals::default();
        let command = PID.sample(&[0.01, 0.5, 0.0, 0.0], 0.0, &mut unwinding, 1e-3, 127.0);
        assert_eq!(command, -127.0);
        assert!((unwinding.position + 0.01e-3).abs() < 1e-18, "{unwinding:?}");
    }

    #[test]
    fn modes_are_numbered_in_the_order_of_the_enumeration() {
        assert_eq!([1, 2, 3].map(Mode::from_value), [Mode::Pd, Mode::Pid, Mode::Lqr]);
        assert_eq!(saturate(f64::NAN, 127.0), 0.0);
    }

    /// Six different gains, so that every term shows.
    const FULL: PidGains = PidGains {
        kp_position: -40.0,
        ki_position: -7.0,
        kd_position: -150.0,
        kp_tilt: 300.0,
        ki_tilt: 90.0,
        kd_tilt: 20.0,
    };

    #[test]
    fn every_pid_term_has_its_gain_and_sign() {
        // e_p = 0.05 − 0.01, e_θ = −0.02; the integrals grow by e·T from where they were.
        let state = [0.01, 0.02, -0.3, 0.4];
        let mut integrals = Integrals {
            position: 0.002,
            tilt: -0.001,
        };
        let command = FULL.sample(&state, 0.05, &mut integrals, 0.01, 127.0);
        let (position, tilt) = (0.002 + 0.04 * 0.01, -0.001 - 0.02 * 0.01);
        assert!((integrals.position - position).abs() < 1e-15 && (integrals.tilt - tilt).abs() < 1e-15);
        let expected = -40.0 * 0.04 - 7.0 * position + 150.0 * -0.3 - 300.0 * 0.02 + 90.0 * tilt - 20.0 * 0.4;
        assert!((command - expected).abs() < 1e-12, "{command} vs {expected}");
    }

    #[test]
    fn the_tilt_integral_winds_up_only_away_from_the_limit() {
        // Saturated by a large lean (u ≈ −300·0.5 < −127): the tilt error −0.5 pushes
        // ki_θ·e_θ = −45 the same way, so its integral holds; the position error 0.1
        // pushes −0.7 the same way too, and holds.
        let mut held = Integrals::default();
        assert_eq!(FULL.sample(&[-0.1, 0.5, 0.0, 0.0], 0.0, &mut held, 1e-3, 127.0), -127.0);
        assert_eq!(held, Integrals::default());
        // Leaning the other way with the same position error: +127, the tilt integral
        // (pushing +45) holds, the position's (pushing −0.7) pulls back and grows.
        let mut pulled = Integrals::default();
        assert_eq!(
            FULL.sample(&[-0.1, -0.5, 0.0, 0.0], 0.0, &mut pulled, 1e-3, 127.0),
            127.0
        );
        assert_eq!(pulled.tilt, 0.0);
        assert!((pulled.position - 0.1e-3).abs() < 1e-18, "{pulled:?}");
        // An integral without gain pushes nothing: it still integrates while saturated.
        let mut unused = Integrals::default();
        assert_eq!(PID.sample(&[0.0, 0.5, 0.0, 0.0], 0.0, &mut unused, 1e-3, 127.0), -127.0);
        assert!((unused.tilt + 0.5e-3).abs() < 1e-18, "{unused:?}");
    }

    #[test]
    fn a_command_exactly_at_the_limit_is_not_yet_saturated() {
        // kp·e + ki·e·T = 126 + 1 = 127: the integral still grows.
        let gains = PidGains {
            kp_position: 126.0,
            ki_position: 1000.0,
            kd_position: 0.0,
            kp_tilt: 0.0,
            ki_tilt: 0.0,
            kd_tilt: 0.0,
        };
        let mut integrals = Integrals::default();
        assert_eq!(
            gains.sample(&[-1.0, 0.0, 0.0, 0.0], 0.0, &mut integrals, 1e-3, 127.0),
            127.0
        );
        assert_eq!(integrals.position, 1e-3);
    }
}
