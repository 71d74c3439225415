//! The paper's controller (Fig. 5) in discrete time, free of any FMI code.
//!
//! Convention (the plant's, `balancing-robot`): θ = 0 upright, θ > 0 leans the body
//! towards −p and lifts the *front* sensors (those ahead of the axle towards +p). So
//! d = mean(front) − mean(back) ≈ 2a·tanθ grows with θ, and x, v grow when the robot
//! drives towards +p.

use crate::estimator::{Estimator, EstimatorKind, EstimatorSettings, InertialReadings, SampleInputs};
use crate::mode_defaults::{DEFAULT_LQR_GAINS, DEFAULT_PID_GAINS};
use crate::modes::{Integrals, Mode, PidGains, StateGains, TiltEstimate, estimated_state, saturate};
pub use crate::sensor_model::SensorModel;
use robot_physics::drive::CommandCurve;
use serde::{Deserialize, Serialize};

/// The measurements of one sample, raw as the plant delivers them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Readings {
    /// ADC counts: front left, front right, back left, back right.
    pub ir: [i32; 4],
    /// Encoder ticks: left, right.
    pub encoders: [i32; 2],
    /// Gyro and accelerometer (read by the estimators other than `ir`).
    pub inertial: InertialReadings,
}

/// The filtered differentiator, eq. (2) of the paper in its usual sign:
/// `y ← α·y + (1−α)·(x_i − x_{i−1})/t_d`. The paper prints a minus sign before (1−α),
/// which would make y the *negated* derivative; this form gives y → dx/dt on a ramp.
/// Its pole is α per sample: a first-order low-pass of time constant −t_d/ln α
/// (≈ t_d·α/(1−α) = 99 ms for α = 0.99, t_d = 1 ms) on the backward difference.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Differentiator {
    /// y, the filtered derivative.
    pub output: f64,
    /// The previous input; `None` before the first sample (which then gives no kick).
    pub previous: Option<f64>,
}

impl Differentiator {
    pub fn update(&mut self, input: f64, alpha: f64, t_d: f64) -> f64 {
        let previous = self.previous.replace(input).unwrap_or(input);
        self.output = alpha * self.output + (1.0 - alpha) * (input - previous) / t_d;
        self.output
    }
}

/// The four gains of Fig. 5 and the command limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// On (reference − x), command per m.
    pub k_position: f64,
    /// On d, command per m.
    pub k_tilt: f64,
    /// On d', command per (m/s).
    pub k_tilt_rate: f64,
    /// On v, command per (m/s).
    pub k_speed: f64,
    /// |u| is saturated to this (the VEX range is ±127).
    pub command_limit: f64,
}

impl Default for Gains {
    fn default() -> Self {
        DEFAULT_GAINS
    }
}

/// The default gains, derived in docs/controller.md: discrete LQR with Q = diag(20000, 100,
/// 0, 0) on (p, θ, ṗ, θ̇) and R = 1 on the command, mapped through the sensor gains, then
/// searched for the fastest decay of the sampled loop with the plant's IR hold and latency
/// and its motor refresh, with 15 ms of latency to spare; rounded to 5 significant digits.
/// That search had not converged: `design::default_design`, which restarts it until it
/// does, finds gains that decay faster; these meet the design goal and are kept
/// (docs/controller.md, step 5).
pub const DEFAULT_GAINS: Gains = Gains {
    k_position: -25.235,
    k_tilt: -2967.3,
    k_tilt_rate: -360.56,
    k_speed: 201.05,
    command_limit: 127.0,
};

/// The default differentiator coefficient (the paper's).
pub const DEFAULT_ALPHA: f64 = 0.99;

/// Fig. 5: u = k_position·(reference − x) + k_tilt·d + k_tilt_rate·d' + k_speed·v,
/// saturated to ±command_limit.
pub fn control_law(gains: &Gains, reference: f64, position: f64, tilt: f64, tilt_rate: f64, speed: f64) -> f64 {
    let command = gains.k_position * (reference - position)
        + gains.k_tilt * tilt
        + gains.k_tilt_rate * tilt_rate
        + gains.k_speed * speed;
    saturate(command, gains.command_limit)
}

impl Default for StateGains {
    fn default() -> Self {
        DEFAULT_LQR_GAINS
    }
}

impl Default for PidGains {
    fn default() -> Self {
        DEFAULT_PID_GAINS
    }
}

/// How the tilt offset is found (the paper subtracts the offset read while upright).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CalibrationSettings {
    /// Measure the offset: average the raw tilt over the first `samples` samples, with
    /// the command held at 0 meanwhile. Otherwise use `tilt_offset`.
    pub automatic: bool,
    pub samples: i32,
    /// The explicit offset, m.
    pub tilt_offset: f64,
}

/// Everything the controller is told: sensor model, mode and gains, calibration, filter,
/// period.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub sensors: SensorModel,
    /// The control law, a value of [`Mode`] (1 pd, 2 pid, 3 lqr; 0 before the table's
    /// start values are applied reads as pd).
    pub mode: i32,
    /// The gains of `pd` (Fig. 5) and the command limit every mode saturates to.
    pub gains: Gains,
    pub lqr: StateGains,
    pub pid: PidGains,
    pub calibration: CalibrationSettings,
    /// Coefficient α of the differentiators (eq. 2).
    pub alpha: f64,
    /// Sample period T, also t_d of the differentiators, s.
    pub sample_period: f64,
    /// The tilt estimator and what it knows of the sensors.
    pub estimator: EstimatorSettings,
    pub linearization: Linearization,
}

/// What the controller sends for the law's command u: u itself, or the command the Motor
/// Controller 29 needs to give the duty u / `full_scale` that a linear drive would (its
/// measured curve inverted, as VEX teams' `trueSpeed` tables do), so that gains designed on
/// the linear drive keep their meaning on the real one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Linearization {
    /// [`NO_LINEARIZATION`] or [`MC29_LINEARIZATION`].
    pub kind: i32,
    /// The linear drive's full-scale command the gains were designed for (the plant's
    /// `motor_command_full_scale`).
    pub full_scale: f64,
    /// Duty added in the command's direction to overcome the gearbox's Coulomb friction
    /// (its dead band: k_t·V/R = τ_c at V = τ_c·R/k_t, as a fraction of the battery).
    pub friction_duty: f64,
}

/// `Linearization::kind`: the law's command goes out as it is (the default).
pub const NO_LINEARIZATION: i32 = 1;
/// `Linearization::kind`: through the MC29's inverted curve.
pub const MC29_LINEARIZATION: i32 = 2;

impl Linearization {
    /// The command to send for the law's `command`.
    pub fn command(&self, command: f64) -> f64 {
        if self.kind != MC29_LINEARIZATION && self.friction_duty == 0.0 {
            return command;
        }
        // The friction's duty pushes the way the command does (none for no command).
        let friction = if command == 0.0 {
            0.0
        } else {
            self.friction_duty.copysign(command)
        };
        let duty = command / self.full_scale + friction;
        if self.kind == MC29_LINEARIZATION {
            CommandCurve::MC29_MEASURED.command_for(duty)
        } else {
            duty.clamp(-1.0, 1.0) * self.full_scale
        }
    }
}

/// Everything the controller remembers between samples.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    pub tilt_filter: Differentiator,
    pub speed_filter: Differentiator,
    /// Sum and count of raw tilts while calibrating.
    pub calibration_sum: f64,
    pub calibration_count: u32,
    pub out: Signals,
    pub estimator: Estimator,
}

/// The signals the controller computes, and the state of its calibration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Signals {
    pub command: f64,
    /// d after calibration, m.
    pub tilt: f64,
    /// d', m/s.
    pub tilt_rate: f64,
    /// atan(d / 2a), rad.
    pub tilt_angle: f64,
    /// x, m.
    pub position: f64,
    /// v, m/s.
    pub speed: f64,
    /// True while the automatic calibration is still measuring.
    pub calibrating: bool,
    /// The offset in use, m (0 while calibrating).
    pub tilt_offset: f64,
    /// θ̂ and θ̂̇, what `lqr` and `pid` read.
    pub tilt_estimate: TiltEstimate,
    /// The integrals of `pid` (zero in the other modes).
    pub integrals: Integrals,
}

impl Controller {
    pub fn new(calibration: &CalibrationSettings) -> Self {
        let mut controller = Controller::default();
        controller.out.calibrating = calibration.automatic;
        controller.follow_fixed_offset(calibration);
        controller
    }

    /// An explicit offset is used as it is now (it is tunable).
    pub fn follow_fixed_offset(&mut self, calibration: &CalibrationSettings) {
        if !calibration.automatic {
            self.out.tilt_offset = calibration.tilt_offset;
        }
    }

    /// The observation outputs for readings, without running a sample (used at
    /// initialization: the command stays 0).
    pub fn observe(&mut self, sensors: &SensorModel, readings: &Readings) {
        self.out.tilt = sensors.raw_tilt(readings.ir) - self.out.tilt_offset;
        self.out.tilt_angle = sensors.tilt_angle(self.out.tilt);
        self.out.position = sensors.position(readings.encoders);
    }

    /// One sample. Returns true when this sample finished the calibration.
    pub fn sample(&mut self, settings: &Settings, readings: &Readings, reference: f64) -> bool {
        let (alpha, t_d) = (settings.alpha, settings.sample_period);
        let raw = settings.sensors.raw_tilt(readings.ir);
        let position = settings.sensors.position(readings.encoders);
        // The differentiators run on the raw tilt: a constant offset has no derivative,
        // so they are already settled when the calibration ends.
        let tilt_rate = self.tilt_filter.update(raw, alpha, t_d);
        let speed = self.speed_filter.update(position, alpha, t_d);
        let mut finished = false;
        if self.out.calibrating {
            self.calibration_sum += raw;
            self.calibration_count += 1;
            if self.calibration_count >= settings.calibration.samples.max(1) as u32 {
                self.out.tilt_offset = self.calibration_sum / f64::from(self.calibration_count);
                self.out.calibrating = false;
                finished = true;
            }
        }
        let tilt = if self.out.calibrating {
            raw - self.calibration_sum / f64::from(self.calibration_count)
        } else {
            raw - self.out.tilt_offset
        };
        let a = settings.sensors.ir_sensor_distance;
        let inputs = SampleInputs {
            sensors: &settings.sensors,
            ir: readings.ir,
            inertial: readings.inertial,
            ir_estimate: TiltEstimate::from_ir(tilt, tilt_rate, a),
            period: t_d,
            alpha,
            calibrating: self.out.calibrating,
        };
        self.out = Signals {
            tilt,
            tilt_rate,
            tilt_angle: settings.sensors.tilt_angle(tilt),
            position,
            speed,
            tilt_estimate: self.estimator.sample(&settings.estimator, &inputs),
            ..self.out
        };
        self.out.command = if self.out.calibrating {
            0.0
        } else {
            settings.linearization.command(self.law(settings, reference))
        };
        finished
    }

    /// The command of the selected mode from this sample's signals.
    fn law(&mut self, settings: &Settings, reference: f64) -> f64 {
        let out = &mut self.out;
        let estimator = &self.estimator;
        let state = || {
            let r = settings.sensors.wheel_radius;
            let mut state = estimated_state(out.position, out.speed, &out.tilt_estimate, r);
            // v lags by the differentiator's filter; a fused θ̂̇ does not, so the wheel's
            // roll r·θ̇ is taken out of v through the same filter (estimator.rs).
            if EstimatorKind::from_value(settings.estimator.kind) != EstimatorKind::Ir {
                state[2] = out.speed - r * estimator.filtered_rate;
            }
            state
        };
        let limit = settings.gains.command_limit;
        match Mode::from_value(settings.mode) {
            Mode::Pd => {
                // d and d' as they are with `ir`; with a fused estimator, their equivalents
                // of the estimate.
                let (tilt, tilt_rate) = match EstimatorKind::from_value(settings.estimator.kind) {
                    EstimatorKind::Ir => (out.tilt, out.tilt_rate),
                    _ => out.tilt_estimate.as_ir_signals(settings.sensors.ir_sensor_distance),
                };
                control_law(&settings.gains, reference, out.position, tilt, tilt_rate, out.speed)
            }
            Mode::Lqr => saturate(settings.lqr.command(&state(), reference), limit),
            Mode::Pid => {
                let state = state();
                settings
                    .pid
                    .sample(&state, reference, &mut out.integrals, settings.sample_period, limit)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::estimated_state;
    use crate::testing::close;
    use robot_physics::sensors::IrSensors;

    /// Counts that the plant's own sensor model gives for distance d (no noise).
    fn counts_for(distance: f64) -> i32 {
        let plant = IrSensors::GP2D120;
        plant.counts(plant.voltage(distance))
    }

    fn linearization(kind: i32, full_scale: f64, friction_duty: f64) -> Linearization {
        Linearization {
            kind,
            full_scale,
            friction_duty,
        }
    }

    #[test]
    fn a_linear_drive_gets_the_command_plus_the_friction_duty_within_full_scale() {
        let untouched = linearization(NO_LINEARIZATION, 100.0, 0.0);
        assert_eq!(untouched.command(37.25), 37.25);
        assert_eq!(untouched.command(-250.0), -250.0, "saturation is the law's");
        // 5 % of full scale in the command's direction, none without a command.
        let compensated = linearization(NO_LINEARIZATION, 100.0, 0.05);
        for (u, sent) in [
            (50.0, 55.0),
            (-50.0, -55.0),
            (0.0, 0.0),
            (150.0, 100.0),
            (-150.0, -100.0),
        ] {
            assert!(
                (compensated.command(u) - sent).abs() < 1e-12,
                "{u}: {}",
                compensated.command(u)
            );
        }
    }

    #[test]
    fn the_mc29_gets_the_command_its_measured_curve_turns_into_the_wanted_duty() {
        // Duty 0.5 lies between the curve's (16, 0.276) and (24, 0.512).
        let mc29 = linearization(MC29_LINEARIZATION, 127.0, 0.0);
        let half = 16.0 + 8.0 * (0.5 - 0.276) / (0.512 - 0.276);
        assert!((mc29.command(63.5) - half).abs() < 1e-12, "{}", mc29.command(63.5));
        assert!((mc29.command(-63.5) + half).abs() < 1e-12);
        assert_eq!(mc29.command(0.0), 0.0);
        // With 0.1 of friction duty: 0.6, between (24, 0.512) and (32, 0.669).
        let compensated = linearization(MC29_LINEARIZATION, 127.0, 0.1);
        let sent = 24.0 + 8.0 * (0.6 - 0.512) / (0.669 - 0.512);
        assert!((compensated.command(63.5) - sent).abs() < 1e-12);
    }

    #[test]
    fn inverse_sensor_curve_recovers_the_distance_within_a_count() {
        let sensors = SensorModel::default();
        for distance in [0.05, 0.08, 0.1, 0.12, 0.2] {
            let back = sensors.ir_distance(counts_for(distance));
            // One count near 0.1 m is about 0.12 mm.
            let tolerance = 0.2e-3 * (distance / 0.1) * (distance / 0.1);
            assert!((back - distance).abs() < tolerance, "{distance} -> {back}");
        }
        assert_eq!(sensors.ir_distance(0), sensors.ir_max_distance);
    }

    #[test]
    fn tilt_is_front_mean_minus_back_mean() {
        let sensors = SensorModel::default();
        let (distance_from_axle, height, theta) = (0.05f64, 0.10f64, 0.05f64);
        let front = height / theta.cos() + distance_from_axle * theta.tan();
        let back = height / theta.cos() - distance_from_axle * theta.tan();
        let ir = [counts_for(front), counts_for(front), counts_for(back), counts_for(back)];
        let tilt = sensors.raw_tilt(ir);
        assert!(
            (tilt - 2.0 * distance_from_axle * theta.tan()).abs() < 0.3e-3,
            "d = {tilt}"
        );
        // Averaging: a reading swapped between left and right changes nothing.
        let swapped = [ir[1], ir[0], ir[3], ir[2]];
        assert_eq!(sensors.raw_tilt(swapped), tilt);
        // Mean of two: moving one front sensor moves d by half its change.
        let one = [ir[0] - 40, ir[1], ir[2], ir[3]];
        let half = 0.5 * (sensors.ir_distance(ir[0] - 40) - sensors.ir_distance(ir[0]));
        assert!((sensors.raw_tilt(one) - tilt - half).abs() < 1e-12);
    }

    #[test]
    fn position_is_the_mean_wheel_arc() {
        let sensors = SensorModel::default();
        let position = sensors.position([360, 180]);
        assert!((position - 0.75 * std::f64::consts::TAU * 0.0508).abs() < 1e-12);
        assert_eq!(sensors.position([-5, 5]), 0.0);
    }

    /// The defaults of the FMU's table, with this calibration.
    fn settings(calibration: CalibrationSettings) -> Settings {
        Settings {
            sensors: SensorModel::default(),
            mode: 1,
            gains: DEFAULT_GAINS,
            lqr: DEFAULT_LQR_GAINS,
            pid: DEFAULT_PID_GAINS,
            calibration,
            alpha: 0.99,
            sample_period: 1e-3,
            estimator: EstimatorSettings::default(),
            linearization: Linearization {
                kind: NO_LINEARIZATION,
                full_scale: 84.0,
                friction_duty: 0.0,
            },
        }
    }

    #[test]
    fn fixed_calibration_subtracts_the_offset() {
        let sensors = SensorModel::default();
        let ir = [900, 910, 880, 870];
        let calibration = CalibrationSettings {
            automatic: false,
            samples: 1,
            tilt_offset: sensors.raw_tilt(ir),
        };
        let mut controller = Controller::new(&calibration);
        controller.sample(
            &settings(calibration),
            &Readings {
                ir,
                encoders: [0, 0],
                ..Readings::default()
            },
            0.0,
        );
        assert!(controller.out.tilt.abs() < 1e-15 && controller.out.command.abs() < 1e-9);
        assert!(!controller.out.calibrating);
    }

    /// A controller that calibrates automatically over `samples` (an explicit offset of
    /// 0.01 m set too, which it must not use).
    fn calibrating(samples: i32) -> (Settings, Controller) {
        let calibration = CalibrationSettings {
            automatic: true,
            samples,
            tilt_offset: 0.01,
        };
        (settings(calibration), Controller::new(&calibration))
    }

    #[test]
    fn automatic_calibration_averages_the_first_samples_with_the_motor_off() {
        let (settings, mut controller) = calibrating(4);
        let readings = [
            [900, 910, 880, 870],
            [901, 911, 881, 871],
            [899, 909, 879, 869],
            [900, 910, 880, 870],
        ];
        let mut expected = 0.0;
        for (index, ir) in readings.iter().enumerate() {
            assert!(controller.out.calibrating);
            assert_eq!(controller.out.tilt_offset, 0.0, "the explicit offset is not used");
            expected += settings.sensors.raw_tilt(*ir) / 4.0;
            let done = controller.sample(
                &settings,
                &Readings {
                    ir: *ir,
                    encoders: [0, 0],
                    ..Readings::default()
                },
                0.3,
            );
            assert_eq!(done, index == 3);
            if index < 3 {
                assert_eq!(controller.out.command, 0.0, "motor off while calibrating");
            }
        }
        assert!(!controller.out.calibrating);
        assert!((controller.out.tilt_offset - expected).abs() < 1e-15);
        // After the calibration, the upright reading gives d ≈ 0; the command only
        // reacts to the position error (reference 0.3 m).
        let upright = Readings {
            ir: readings[0],
            encoders: [0, 0],
            ..Readings::default()
        };
        controller.sample(&settings, &upright, 0.3);
        assert!(controller.out.tilt.abs() < 2e-4);
    }

    #[test]
    fn each_sample_differentiates_the_raw_tilt_and_the_position_and_calibrates_the_tilt() {
        // Calibrating over 3 samples, then 2 more: while calibrating the tilt is the raw
        // tilt less the mean of the raw tilts so far; then less their mean over 3.
        let (settings, mut controller) = calibrating(3);
        let sensors = &settings.sensors;
        let (alpha, t_d) = (settings.alpha, settings.sample_period);
        let (mut raws, mut rate, mut speed) = (Vec::new(), 0.0, 0.0);
        let mut previous: Option<(f64, f64)> = None;
        for k in 0..5 {
            let readings = Readings {
                ir: [900 + 7 * k, 910 + 3 * k, 880 - 5 * k, 870 - k],
                encoders: [12 * k, 10 * k + 1],
                ..Readings::default()
            };
            controller.sample(&settings, &readings, 0.0);
            let (raw, position) = (sensors.raw_tilt(readings.ir), sensors.position(readings.encoders));
            let (raw0, position0) = previous.unwrap_or((raw, position));
            rate = alpha * rate + (1.0 - alpha) * (raw - raw0) / t_d;
            speed = alpha * speed + (1.0 - alpha) * (position - position0) / t_d;
            previous = Some((raw, position));
            raws.push(raw);
            let calibrated = &raws[..raws.len().min(3)];
            let tilt = raw - calibrated.iter().sum::<f64>() / calibrated.len() as f64;
            let out = &controller.out;
            let expected = [
                tilt,
                rate,
                (tilt / (2.0 * sensors.ir_sensor_distance)).atan(),
                position,
                speed,
            ];
            let got = [out.tilt, out.tilt_rate, out.tilt_angle, out.position, out.speed];
            for (got, expected) in got.iter().zip(expected) {
                assert!(close(*got, expected), "sample {k}: {got} vs {expected}");
            }
        }
    }

    /// Readings that change every sample: a lean that grows, wheels that turn, a gyro
    /// that reads a rate.
    fn moving(k: i32) -> Readings {
        Readings {
            ir: [880 + 6 * k, 884 + 6 * k, 900 - 5 * k, 902 - 5 * k],
            encoders: [4 * k, 4 * k + 1],
            inertial: InertialReadings {
                gyro: 1900 + 3 * k,
                accelerometer: [2048 + k, 2867],
            },
        }
    }

    #[test]
    fn pd_with_the_ir_estimator_reads_d_and_d_prime_as_measured() {
        let settings = settings(CalibrationSettings::default());
        let mut controller = Controller::new(&settings.calibration);
        for k in 0..8 {
            controller.sample(&settings, &moving(k), 0.1);
            let out = controller.out;
            let law = control_law(&settings.gains, 0.1, out.position, out.tilt, out.tilt_rate, out.speed);
            assert_eq!(out.command.to_bits(), law.to_bits(), "sample {k}");
        }
    }

    #[test]
    fn state_feedback_with_a_fused_estimate_takes_the_wheels_filtered_roll_out_of_v() {
        // lqr on the complementary estimate: ṗ̂ = v − r·(θ̂̇ through the differentiators'
        // low-pass), p̂ and θ̂ as estimated_state has them.
        let mut settings = settings(CalibrationSettings::default());
        settings.mode = 3;
        settings.estimator.kind = 2;
        let r = settings.sensors.wheel_radius;
        let mut controller = Controller::new(&settings.calibration);
        for k in 0..8 {
            controller.sample(&settings, &moving(k), 0.1);
            let out = controller.out;
            let mut state = estimated_state(out.position, out.speed, &out.tilt_estimate, r);
            state[2] = out.speed - r * controller.estimator.filtered_rate;
            let law = saturate(settings.lqr.command(&state, 0.1), settings.gains.command_limit);
            assert_eq!(out.command.to_bits(), law.to_bits(), "sample {k}");
            if k > 1 {
                assert_ne!(controller.estimator.filtered_rate, out.tilt_estimate.rate, "sample {k}");
            }
        }
    }

    #[test]
    fn differentiator_on_a_ramp_settles_to_the_slope_with_a_time_constant_of_about_100_ms() {
        let (alpha, t_d, slope) = (0.99, 1e-3, 0.25);
        let mut filter = Differentiator::default();
        let tau = t_d * alpha / (1.0 - alpha);
        let mut t63 = None;
        for sample in 0..3000 {
            let output = filter.update(slope * sample as f64 * t_d, alpha, t_d);
            if t63.is_none() && output >= (1.0 - (-1.0f64).exp()) * slope {
                t63 = Some(sample as f64 * t_d);
            }
        }
        assert!(
            (filter.output - slope).abs() < 1e-9 * slope,
            "settles to +slope, got {}",
            filter.output
        );
        let t63 = t63.unwrap();
        assert!((t63 - tau).abs() < 2.0 * t_d, "63 % after {t63} s, expected ≈ {tau} s");
        // A falling ramp gives a negative derivative: the sign is the usual one.
        let mut falling = Differentiator::default();
        for sample in 0..3000 {
            falling.update(-slope * sample as f64 * t_d, alpha, t_d);
        }
        assert!((falling.output + slope).abs() < 1e-9);
    }

    #[test]
    fn first_sample_gives_no_derivative_kick() {
        let mut filter = Differentiator::default();
        assert_eq!(filter.update(5.0, 0.99, 1e-3), 0.0);
    }

    #[test]
    fn control_law_signs_and_saturation() {
        let gains = Gains {
            k_position: -1.0,
            k_tilt: -2.0,
            k_tilt_rate: -3.0,
            k_speed: 4.0,
            command_limit: 127.0,
        };
        assert_eq!(control_law(&gains, 1.0, 0.5, 0.1, 0.01, 0.2), -0.5 - 0.2 - 0.03 + 0.8);
        let big = Gains { k_tilt: -1e6, ..gains };
        assert_eq!(control_law(&big, 0.0, 0.0, 0.1, 0.0, 0.0), -127.0);
        assert_eq!(control_law(&big, 0.0, 0.0, -0.1, 0.0, 0.0), 127.0);
        let limited = Gains {
            command_limit: 50.0,
            ..big
        };
        assert_eq!(control_law(&limited, 0.0, 0.0, -0.1, 0.0, 0.0), 50.0);
    }
}
