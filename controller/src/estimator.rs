//! The tilt estimators (the `estimator` parameter), free of any FMI code: `ir` (the IR
//! angle and its filtered derivative, as the paper), `complementary` (the gyro, less a
//! learned bias, integrated and pulled towards each measured angle with its own time
//! constant) and `kalman` (angle and gyro bias; covariances from the sensor figures).
//!
//! Measurements: the IR angle atan(d/2a), used only when a new IR reading has arrived
//! (some count changed since the previous sample: the GP2D120 holds its output for 38 ms,
//! so a held value carries no new information), and the accelerometer at every sample. The
//! accelerometer sees the base's and the body's accelerations too (f_x = p̈·cosθ − h·θ̈ +
//! g·sinθ), which in the balancing loop are as large as g·θ. The complementary filter
//! trusts its angle atan2(f_x, f_z) only below 1/τ_a with τ_a = 2 s, where the loop's
//! accelerations average out; the Kalman filter counts them in the angle's variance
//! (`accelerometer_motion_std`), which gives it the same long corner (docs/controller.md:
//! why not the model's prediction of them).

use crate::modes::TiltEstimate;
use crate::sensor_model::SensorModel;
use robot_physics::inertial::{Accelerometer, Gyro, sampled_noise_std};
use robot_physics::sensors::IrSensors;
use serde::{Deserialize, Serialize};

/// Which estimator (the `estimator` parameter's values, in this order: 1, 2, 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatorKind {
    Ir,
    Complementary,
    Kalman,
}

impl EstimatorKind {
    /// The estimator of the parameter's value (the table's range admits only 1, 2, 3).
    pub fn from_value(value: i32) -> EstimatorKind {
        match value {
            2 => EstimatorKind::Complementary,
            3 => EstimatorKind::Kalman,
            _ => EstimatorKind::Ir,
        }
    }
}

/// Which measured angle corrects the gyro (the `tilt_measurement` parameter: 1, 2, 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measurement {
    Ir,
    Accelerometer,
    Both,
}

impl Measurement {
    pub fn from_value(value: i32) -> Measurement {
        match value {
            2 => Measurement::Accelerometer,
            3 => Measurement::Both,
            _ => Measurement::Ir,
        }
    }

    fn uses_ir(self) -> bool {
        self != Measurement::Accelerometer
    }

    fn uses_accelerometer(self) -> bool {
        self != Measurement::Ir
    }
}

/// The raw inertial readings of one sample, as the plant delivers them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct InertialReadings {
    /// Gyro, ADC counts.
    pub gyro: i32,
    /// Accelerometer x and z, ADC counts.
    pub accelerometer: [i32; 2],
}

/// What the controller knows of its sensors beyond [`SensorModel`]: its own copies of the
/// plant's nominal figures (defaults equal to the plant's, from `robot-physics`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InertialModel {
    pub gyro_sensitivity: f64,
    pub gyro_zero_rate_voltage: f64,
    pub gyro_noise_density: f64,
    pub gyro_bias_walk: f64,
    /// Standard deviation of the gyro bias before any measurement, rad/s.
    pub gyro_bias_prior_std: f64,
    pub accelerometer_sensitivity: f64,
    pub accelerometer_zero_g_voltage: f64,
    pub accelerometer_noise_density: f64,
    /// Standard deviation of the noise on each IR output, V.
    pub ir_noise_std: f64,
}

impl InertialModel {
    /// The plant's defaults, from the one place they are defined.
    pub const DEFAULT: InertialModel = {
        let (gyro, accelerometer) = (Gyro::VEX_LY3100ALH, Accelerometer::VEX_LIS344ALH);
        InertialModel {
            gyro_sensitivity: gyro.sensitivity,
            gyro_zero_rate_voltage: gyro.zero_rate_voltage,
            gyro_noise_density: gyro.noise_density,
            gyro_bias_walk: gyro.bias_walk,
            gyro_bias_prior_std: gyro.initial_bias.abs(),
            accelerometer_sensitivity: accelerometer.sensitivity,
            accelerometer_zero_g_voltage: accelerometer.zero_g_voltage,
            accelerometer_noise_density: accelerometer.noise_density,
            ir_noise_std: IrSensors::GP2D120.noise_std,
        }
    };
}

impl Default for InertialModel {
    fn default() -> Self {
        InertialModel::DEFAULT
    }
}

/// The default complementary time constant of the IR angle, s: the τ that minimises the
/// steady error √((b·τ)² + σ²·T_ir/(2τ)) of the default sensors (gyro offset b = 0.5 °/s,
/// IR angle noise σ ≈ 4.8 mrad per 38 ms reading), τ = (σ²·T_ir/(4b²))^(1/3) ≈ 0.15 s
/// (docs/controller.md).
pub const DEFAULT_TIME_CONSTANT: f64 = 0.15;

/// The default complementary time constant of the accelerometer's angle, s. Its error is not
/// noise but the loop's own accelerations, as large as g·θ at the loop's frequencies (about
/// 1 Hz): τ_a must put them above the corner 1/τ_a. At 0.15 s every mode falls within 3 s;
/// at 1 s pd and lqr balance but pid falls; 2 s is the shortest of 1, 1.5, 2, 3, 5 s with
/// which every mode balances, alone and with the IR angle (docs/controller.md). The gyro's
/// offset, which a long τ_a would let drift, is learned ([`DEFAULT_BIAS_TIME_CONSTANT`]).
pub const DEFAULT_ACCELEROMETER_TIME_CONSTANT: f64 = 2.0;

/// The default time constant τ_b of the complementary filter's learned gyro bias, s: the
/// integral b̂ ← b̂ − Δ·e/(τ·τ_b) on each correction's error e, which removes the steady
/// error b·τ. With it the error of a gyro offset decays with the poles of
/// s² + s/τ + 1/(τ·τ_b): for τ_b ≫ τ about 1/τ and 1/τ_b, critically damped at τ_b = 4τ.
/// 20 s: ten times τ_a, so that the loop's accelerations in the accelerometer's angle
/// average out of b̂ (with 10 s pid's wobble with both angles grows; docs/controller.md).
pub const DEFAULT_BIAS_TIME_CONSTANT: f64 = 20.0;

/// The default standard deviation of the motion terms p̈·cosθ − h·θ̈ in the accelerometer's
/// f_x as the Kalman filter counts them, m/s², per sample. Not white: of the order of g·θ ≈
/// 1 m/s², correlated over the loop's period, and white noise of the same effect on a filter
/// that corrects every sample has the variance σ²·2τ_c/T (τ_c ≈ 0.1 s, T = 1 ms: σ ≈ 14 m/s²).
/// Measured over a range (docs/controller.md); the sensor's own noise is 0.011 m/s².
pub const DEFAULT_MOTION_STD: f64 = 10.0;

/// Everything the estimators are told.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EstimatorSettings {
    /// The `estimator` parameter.
    pub kind: i32,
    /// The `tilt_measurement` parameter.
    pub measurement: i32,
    /// τ of the complementary filter for the IR angle, s.
    pub time_constant: f64,
    /// τ_a of the complementary filter for the accelerometer's angle, s.
    pub accelerometer_time_constant: f64,
    /// τ_b of the complementary filter's learned gyro bias, s; 0 learns none.
    pub bias_time_constant: f64,
    /// The motion terms of f_x as the Kalman filter counts them (standard deviation), m/s².
    pub motion_std: f64,
    pub model: InertialModel,
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        EstimatorSettings {
            kind: 1,
            measurement: 1,
            time_constant: DEFAULT_TIME_CONSTANT,
            accelerometer_time_constant: DEFAULT_ACCELEROMETER_TIME_CONSTANT,
            bias_time_constant: DEFAULT_BIAS_TIME_CONSTANT,
            motion_std: DEFAULT_MOTION_STD,
            model: InertialModel::default(),
        }
    }
}

/// A measured angle and its variance, rad and rad².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleMeasurement {
    pub angle: f64,
    pub variance: f64,
}

/// One sample's measurements, converted to physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurements {
    /// Gyro rate, rad/s, and its per-sample variance.
    pub rate: f64,
    pub rate_variance: f64,
    /// The IR angle, when a new IR reading arrived.
    pub ir: Option<AngleMeasurement>,
    pub accelerometer: AngleMeasurement,
    /// |f|² of the accelerometer's reading, (m/s²)², to turn a force variance into an angle's.
    pub force_magnitude_squared: f64,
}

impl InertialModel {
    /// Converts one sample's readings; `ir_angle` is atan(d/2a) of the calibrated d when the
    /// IR counts `ir` changed since the previous sample, else `None`. Variances: white noise sampled every `period`
    /// ([`sampled_noise_std`], the plant's rule) plus the ADC's step q as q²/12.
    pub fn measurements(
        &self,
        sensors: &SensorModel,
        ir: [i32; 4],
        ir_angle: Option<f64>,
        inertial: &InertialReadings,
        period: f64,
    ) -> Measurements {
        let step = adc_step(sensors);
        let volts = |counts: i32| f64::from(counts) * step;
        let quantisation = step * step / 12.0;
        let rate_noise = sampled_noise_std(self.gyro_noise_density, period);
        let rate_variance = rate_noise * rate_noise + quantisation / (self.gyro_sensitivity * self.gyro_sensitivity);
        let force = inertial
            .accelerometer
            .map(|counts| (volts(counts) - self.accelerometer_zero_g_voltage) / self.accelerometer_sensitivity);
        let force_noise = sampled_noise_std(self.accelerometer_noise_density, period);
        let force_variance = force_noise * force_noise
            + quantisation / (self.accelerometer_sensitivity * self.accelerometer_sensitivity);
        let magnitude_squared = (force[0] * force[0] + force[1] * force[1]).max(f64::MIN_POSITIVE);
        Measurements {
            rate: (volts(inertial.gyro) - self.gyro_zero_rate_voltage) / self.gyro_sensitivity,
            rate_variance,
            ir: ir_angle.map(|angle| AngleMeasurement {
                angle,
                variance: self.ir_angle_variance(sensors, ir),
            }),
            accelerometer: AngleMeasurement {
                angle: force[0].atan2(force[1]),
                variance: force_variance / magnitude_squared,
            },
            force_magnitude_squared: magnitude_squared,
        }
    }

    /// The variance of the IR angle: each distance's noise is σ_V·d²/k (the slope of
    /// V = k/d + v0) with the ADC step added; d = mean(front) − mean(back) has the variance
    /// of one sensor, and the angle d/2a that over 4a².
    fn ir_angle_variance(&self, sensors: &SensorModel, ir: [i32; 4]) -> f64 {
        let step = adc_step(sensors);
        let distance = ir.iter().map(|&counts| sensors.ir_distance(counts)).sum::<f64>() / 4.0;
        let slope = distance * distance / sensors.ir_curve_k;
        let voltage_variance = self.ir_noise_std * self.ir_noise_std + step * step / 12.0;
        let two_a = 2.0 * sensors.ir_sensor_distance;
        voltage_variance * slope * slope / (two_a * two_a)
    }
}

/// One ADC count, V.
fn adc_step(sensors: &SensorModel) -> f64 {
    sensors.adc_reference_voltage / ((1i64 << sensors.adc_bits) - 1) as f64
}

/// The estimators' memory: the estimate, the gyro bias and the Kalman covariance, the time
/// since each measurement last corrected the complementary filter, and the gyro's readings
/// while the controller calibrates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Estimator {
    pub estimate: TiltEstimate,
    /// Estimated gyro bias, rad/s: learned by `complementary`, a state of `kalman`.
    pub bias: f64,
    /// Covariance of (θ, bias).
    pub covariance: [[f64; 2]; 2],
    /// Time since the last IR and accelerometer corrections, s.
    pub since: [f64; 2],
    pub started: bool,
    /// The IR counts of the previous sample, to tell a new IR reading from a held one.
    pub previous_ir: Option<[i32; 4]>,
    /// θ̂̇ through the differentiators' low-pass y ← α·y + (1−α)·θ̂̇: the wheel speed v is the
    /// filtered derivative of x = p + r·θ, so ṗ̂ = v − r·(this) has no lag mismatch. With the
    /// unfiltered θ̂̇ instead, `pid`'s default gains let the robot fall within 10 s.
    pub filtered_rate: f64,
    /// Sum and count of the gyro rates read while the controller calibrates (`auto_calibrate`:
    /// motor off, the robot held still, so the mean rate is the gyro's bias).
    pub calibration: (f64, u32),
}

/// What one sample gives the estimators.
#[derive(Clone, Copy, Debug)]
pub struct SampleInputs<'a> {
    pub sensors: &'a SensorModel,
    pub ir: [i32; 4],
    pub inertial: InertialReadings,
    /// `ir`'s estimate from the calibrated d and the filtered d'.
    pub ir_estimate: TiltEstimate,
    pub period: f64,
    /// α of the differentiators, for [`Estimator::filtered_rate`].
    pub alpha: f64,
    /// True while the controller calibrates with the motor off.
    pub calibrating: bool,
}

impl Estimator {
    /// One sample of the selected estimator. `ir` returns `inputs.ir_estimate` as it is.
    pub fn sample(&mut self, settings: &EstimatorSettings, inputs: &SampleInputs) -> TiltEstimate {
        if EstimatorKind::from_value(settings.kind) == EstimatorKind::Ir {
            self.estimate = inputs.ir_estimate;
            return self.estimate;
        }
        let fresh = self.previous_ir.replace(inputs.ir) != Some(inputs.ir);
        let measurements = settings.model.measurements(
            inputs.sensors,
            inputs.ir,
            fresh.then_some(inputs.ir_estimate.angle),
            &inputs.inertial,
            inputs.period,
        );
        let estimate = self.update(settings, inputs.ir_estimate.angle, &measurements, inputs.period);
        self.filtered_rate = inputs.alpha * self.filtered_rate + (1.0 - inputs.alpha) * estimate.rate;
        if inputs.calibrating {
            self.calibration.0 += measurements.rate;
            self.calibration.1 += 1;
        } else if self.calibration.1 > 0 {
            self.adopt_calibrated_bias(measurements.rate_variance);
        }
        estimate
    }

    /// The end of the calibration: the mean gyro rate of the still robot is the bias, known
    /// to the variance of a mean of that many readings.
    fn adopt_calibrated_bias(&mut self, rate_variance: f64) {
        let (sum, count) = std::mem::take(&mut self.calibration);
        self.bias = sum / f64::from(count);
        self.covariance[0][1] = 0.0;
        self.covariance[1][0] = 0.0;
        self.covariance[1][1] = rate_variance / f64::from(count);
    }

    /// One sample of a fused estimator on converted measurements.
    pub fn update(
        &mut self,
        settings: &EstimatorSettings,
        ir_angle: f64,
        measurements: &Measurements,
        period: f64,
    ) -> TiltEstimate {
        let kind = EstimatorKind::from_value(settings.kind);
        let measurement = Measurement::from_value(settings.measurement);
        let references = [
            measurements.ir.filter(|_| measurement.uses_ir()),
            Some(measurements.accelerometer).filter(|_| measurement.uses_accelerometer()),
        ];
        if !self.started {
            self.start(settings, ir_angle, &references);
        } else if kind == EstimatorKind::Complementary {
            self.complementary(settings, measurements.rate, &references, period);
        } else {
            self.kalman_predict(settings, measurements.rate_variance, measurements.rate, period);
            if let Some(ir) = references[0] {
                self.kalman_correct(ir.angle - self.estimate.angle, ir.variance);
            }
            if let Some(accelerometer) = references[1] {
                // The loop's own accelerations, counted as noise (DEFAULT_MOTION_STD).
                let motion = settings.motion_std * settings.motion_std / measurements.force_magnitude_squared;
                self.kalman_correct(
                    accelerometer.angle - self.estimate.angle,
                    accelerometer.variance + motion,
                );
            }
            self.estimate.rate = measurements.rate - self.bias;
        }
        self.estimate
    }

    /// The first sample: the angle from the first reference available (the IR angle if
    /// none), the bias 0 with its prior variance.
    fn start(&mut self, settings: &EstimatorSettings, ir_angle: f64, references: &[Option<AngleMeasurement>; 2]) {
        let first = references.iter().flatten().next();
        let prior_bias = settings.model.gyro_bias_prior_std;
        *self = Estimator {
            estimate: TiltEstimate {
                angle: first.map_or(ir_angle, |reference| reference.angle),
                rate: 0.0,
            },
            bias: 0.0,
            covariance: [
                [first.map_or(0.0, |reference| reference.variance), 0.0],
                [0.0, prior_bias * prior_bias],
            ],
            since: [0.0; 2],
            started: true,
            previous_ir: self.previous_ir,
            filtered_rate: 0.0,
            calibration: self.calibration,
        };
    }

    /// θ̂ ← θ̂ + T·(ω − b̂), then towards each reference by Δ/(τ_i + Δ), Δ the time since its
    /// last correction: a first-order blend of time constant τ_i whatever the reference's
    /// rate (τ for the IR angle, τ_a for the accelerometer's; with both, the pulls add). The
    /// bias learns from the same error e: b̂ ← b̂ − Δ·e/(τ_i·τ_b), an integral that leaves
    /// no steady error b·τ_i (τ_b = 0: none).
    fn complementary(
        &mut self,
        settings: &EstimatorSettings,
        rate: f64,
        references: &[Option<AngleMeasurement>; 2],
        period: f64,
    ) {
        let constants = [settings.time_constant, settings.accelerometer_time_constant];
        let bias_time_constant = settings.bias_time_constant;
        self.estimate.rate = rate - self.bias;
        self.estimate.angle += period * self.estimate.rate;
        for ((since, reference), time_constant) in self.since.iter_mut().zip(references).zip(constants) {
            *since += period;
            if let Some(reference) = reference {
                let error = reference.angle - self.estimate.angle;
                self.estimate.angle += *since / (time_constant + *since) * error;
                if bias_time_constant > 0.0 {
                    self.bias -= *since * error / (time_constant * bias_time_constant);
                }
                *since = 0.0;
            }
        }
    }

    /// Predict θ ← θ + T·(ω − b), b ← b with Q = diag(T²·σ_ω², σ_walk²·T).
    fn kalman_predict(&mut self, settings: &EstimatorSettings, rate_variance: f64, rate: f64, period: f64) {
        let walk = settings.model.gyro_bias_walk;
        let [[p00, p01], [p10, p11]] = self.covariance;
        let t = period;
        self.estimate.angle += t * (rate - self.bias);
        self.covariance = [
            [
                p00 - t * (p01 + p10) + t * t * p11 + t * t * rate_variance,
                p01 - t * p11,
            ],
            [p10 - t * p11, p11 + walk * walk * t],
        ];
    }

    /// One scalar update on a measured angle: H = [1, 0], R its variance.
    fn kalman_correct(&mut self, innovation: f64, variance: f64) {
        let [[p00, p01], [p10, p11]] = self.covariance;
        let innovation_variance = p00 + variance;
        let gain = [p00 / innovation_variance, p10 / innovation_variance];
        self.estimate.angle += gain[0] * innovation;
        self.bias += gain[1] * innovation;
        self.covariance = [
            [(1.0 - gain[0]) * p00, (1.0 - gain[0]) * p01],
            [p10 - gain[1] * p00, p11 - gain[1] * p01],
        ];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::close;

    const T: f64 = 1e-3;

    fn settings(kind: i32) -> EstimatorSettings {
        EstimatorSettings {
            kind,
            ..EstimatorSettings::default()
        }
    }

    /// Measurements of a still robot at `angle` read by a gyro with `bias`, the IR angle
    /// fresh every `ir_every` samples, no noise.
    fn still(angle: f64, bias: f64, sample: usize, ir_every: usize) -> Measurements {
        let ir = AngleMeasurement { angle, variance: 2e-5 };
        Measurements {
            rate: bias,
            rate_variance: 1e-5,
            ir: sample.is_multiple_of(ir_every).then_some(ir),
            accelerometer: ir,
            force_magnitude_squared: 9.8 * 9.8,
        }
    }

    #[test]
    fn ir_estimate_and_pd_signals_are_inverse() {
        let estimate = TiltEstimate::from_ir(0.012, -0.03, 0.05);
        let (d, d_rate) = estimate.as_ir_signals(0.05);
        assert!(
            (d - 0.012).abs() < 1e-15 && (d_rate + 0.03).abs() < 1e-15,
            "{d}, {d_rate}"
        );
    }

    #[test]
    fn kalman_finds_the_gyro_bias_from_held_ir_readings() {
        let mut estimator = Estimator::default();
        let (angle, bias) = (0.05, 0.02);
        for sample in 0..20_000 {
            estimator.update(&settings(3), angle, &still(angle, bias, sample, 38), T);
        }
        assert!((estimator.bias - bias).abs() < 1e-4, "bias {}", estimator.bias);
        assert!(
            (estimator.estimate.angle - angle).abs() < 1e-4,
            "{:?}",
            estimator.estimate
        );
        assert!(estimator.estimate.rate.abs() < 1e-4, "{:?}", estimator.estimate);
    }

    #[test]
    fn complementary_follows_a_step_of_the_reference_with_its_time_constant() {
        // Without the learned bias, a first-order blend.
        let settings = EstimatorSettings {
            bias_time_constant: 0.0,
            ..settings(2)
        };
        let step = |settings: &EstimatorSettings, samples: usize| {
            let mut estimator = Estimator::default();
            estimator.update(settings, 0.0, &still(0.0, 0.0, 0, 1), T);
            for sample in 1..=samples {
                estimator.update(settings, 0.1, &still(0.1, 0.0, sample, 1), T);
            }
            estimator.estimate.angle / 0.1
        };
        let after_one = 1.0 - (-1.0f64).exp();
        let (tau, tau_a) = (settings.time_constant, settings.accelerometer_time_constant);
        // The IR angle alone (measurement 1, the default) with τ, the accelerometer's angle
        // alone with its own τ_a, and both, whose pulls add: 1/τ + 1/τ_a.
        let together = 1.0 / (1.0 / tau + 1.0 / tau_a);
        for (measurement, time_constant) in [(1, tau), (2, tau_a), (3, together)] {
            let settings = EstimatorSettings {
                measurement,
                ..settings
            };
            let reached = step(&settings, (time_constant / T).round() as usize);
            assert!(
                (reached - after_one).abs() < 0.01,
                "measurement {measurement}: {reached} after {time_constant} s"
            );
        }
    }

    #[test]
    fn complementary_learns_the_gyro_bias_and_loses_the_steady_error() {
        let biased = |settings: &EstimatorSettings, samples: usize| {
            let mut estimator = Estimator::default();
            for sample in 0..samples {
                estimator.update(settings, 0.0, &still(0.0, 0.01, sample, 1), T);
            }
            estimator
        };
        // Without learning, a gyro bias b leaves the steady error b·τ.
        let fixed = EstimatorSettings {
            bias_time_constant: 0.0,
            ..settings(2)
        };
        let estimator = biased(&fixed, 10_000);
        let tau = fixed.time_constant;
        assert!(
            (estimator.estimate.angle - 0.01 * tau).abs() < 1e-4 && estimator.bias == 0.0,
            "{estimator:?}"
        );
        // Learning with τ_b = 20 s: after 8·τ_b the bias is found and the error gone.
        let learning = settings(2);
        let estimator = biased(&learning, (8.0 * learning.bias_time_constant / T) as usize);
        assert!((estimator.bias - 0.01).abs() < 1e-5, "{estimator:?}");
        assert!(estimator.estimate.angle.abs() < 1e-5, "{estimator:?}");
        assert!(estimator.estimate.rate.abs() < 1e-5, "{estimator:?}");
    }

    #[test]
    fn a_held_ir_reading_corrects_once() {
        let sensors = SensorModel::default();
        let mut settings = settings(2);
        // Without the learned bias, which would move θ̂ between the corrections.
        settings.bias_time_constant = 0.0;
        // A gyro reading of exactly zero rate.
        settings.model.gyro_zero_rate_voltage = 1856.0 * adc_step(&sensors);
        let inertial = InertialReadings {
            gyro: 1856,
            accelerometer: [2048, 2867],
        };
        let inputs = |ir: [i32; 4], angle: f64| SampleInputs {
            sensors: &sensors,
            ir,
            inertial,
            ir_estimate: TiltEstimate { angle, rate: 0.0 },
            period: T,
            alpha: 0.99,
            calibrating: false,
        };
        let mut estimator = Estimator::default();
        estimator.sample(&settings, &inputs([900; 4], 0.0));
        // A new reading at 0.1 rad, then held for 37 samples: one correction by T/(τ + T).
        for _ in 0..38 {
            estimator.sample(&settings, &inputs([950, 950, 850, 850], 0.1));
        }
        let once = 0.1 * T / (settings.time_constant + T);
        assert!(
            (estimator.estimate.angle - once).abs() < 1e-12,
            "{:?}",
            estimator.estimate
        );
        // The next new reading corrects by the 38 ms since the last one.
        estimator.sample(&settings, &inputs([951, 950, 850, 850], 0.1));
        let since = 38.0 * T;
        let expected = once + (0.1 - once) * since / (settings.time_constant + since);
        assert!(
            (estimator.estimate.angle - expected).abs() < 1e-12,
            "{:?}",
            estimator.estimate
        );
    }

    #[test]
    fn the_calibration_phase_measures_the_gyro_bias() {
        let sensors = SensorModel::default();
        for kind in [2, 3] {
            let mut settings = settings(kind);
            // Counts 1856 read zero rate: a still robot whose gyro reads 1858 has a bias of
            // two counts.
            settings.model.gyro_zero_rate_voltage = 1856.0 * adc_step(&sensors);
            let two_counts = 2.0 * adc_step(&sensors) / settings.model.gyro_sensitivity;
            let inputs = |calibrating: bool| SampleInputs {
                sensors: &sensors,
                ir: [900; 4],
                inertial: InertialReadings {
                    gyro: 1858,
                    accelerometer: [2048, 2867],
                },
                ir_estimate: TiltEstimate::default(),
                period: T,
                alpha: 0.99,
                calibrating,
            };
            let mut estimator = Estimator::default();
            for _ in 0..500 {
                estimator.sample(&settings, &inputs(true));
            }
            estimator.sample(&settings, &inputs(false));
            assert!((estimator.bias - two_counts).abs() < 1e-12, "{kind}: {estimator:?}");
            // Known to the variance of a mean of 500 readings, uncorrelated with θ.
            let one = settings
                .model
                .measurements(&sensors, [900; 4], None, &inputs(false).inertial, T);
            assert_eq!(estimator.covariance[0][1], 0.0);
            assert!(
                close(estimator.covariance[1][1], one.rate_variance / 500.0),
                "{kind}: {estimator:?}"
            );
            assert_eq!(estimator.calibration, (0.0, 0), "adopted once");
        }
    }

    #[test]
    fn readings_convert_through_the_plants_sensor_models() {
        let (gyro, accelerometer) = (Gyro::VEX_LY3100ALH, Accelerometer::VEX_LIS344ALH);
        let sensors = SensorModel::default();
        let theta: f64 = 0.2;
        let force = accelerometer.specific_force(
            &robot_physics::dynamics::State {
                theta,
                ..Default::default()
            },
            (0.0, 0.0),
            9.8,
        );
        let readings = InertialReadings {
            gyro: gyro.counts(1.0, 12, 5.0),
            accelerometer: force.map(|axis| accelerometer.counts(axis, 12, 5.0)),
        };
        let model = InertialModel::DEFAULT;
        let converted = model.measurements(&sensors, [900; 4], Some(0.1), &readings, T);
        // One gyro count is 0.735 °/s = 0.0128 rad/s; one accelerometer count 1.2 mg.
        assert!((converted.rate - 1.0).abs() < 0.0065, "rate {}", converted.rate);
        assert!((converted.accelerometer.angle - theta).abs() < 2e-3, "{converted:?}");
        assert_eq!(converted.ir.map(|ir| ir.angle), Some(0.1));
        // Per reading: 0.016 °/s/√Hz·√500 = 6.2 mrad/s, and a count's q²/12.
        let expected =
            (0.016f64.to_radians() * 500f64.sqrt()).powi(2) + (5.0 / 4095.0 / gyro.sensitivity).powi(2) / 12.0;
        assert!((converted.rate_variance / expected - 1.0).abs() < 1e-12);
    }

    #[test]
    fn each_variance_is_white_noise_at_the_sample_rate_plus_a_count_squared_over_12() {
        let (model, sensors) = (InertialModel::DEFAULT, SensorModel::default());
        let ir = [950, 940, 850, 860];
        let readings = InertialReadings {
            gyro: 2000,
            accelerometer: [2300, 2900],
        };
        let converted = model.measurements(&sensors, ir, Some(0.07), &readings, T);
        let q = sensors.adc_reference_voltage / 4095.0;
        // White noise of density N read every T has σ² = N²·(1/2T), the Nyquist band.
        let white = |density: f64| density * density * 0.5 / T;
        let force = readings.accelerometer.map(|counts| {
            (f64::from(counts) * q - model.accelerometer_zero_g_voltage) / model.accelerometer_sensitivity
        });
        let magnitude_squared = force[0] * force[0] + force[1] * force[1];
        let force_variance = white(model.accelerometer_noise_density)
            + q * q / 12.0 / (model.accelerometer_sensitivity * model.accelerometer_sensitivity);
        assert!(
            close(converted.force_magnitude_squared, magnitude_squared),
            "{converted:?}"
        );
        assert!(close(converted.accelerometer.angle, force[0].atan2(force[1])));
        assert!(close(
            converted.accelerometer.variance,
            force_variance / magnitude_squared
        ));
        // The IR angle d/2a: one sensor's voltage noise through the slope d²/k of
        // V = k/d + v0 at the mean distance, over (2a)².
        let mean = ir.iter().map(|&counts| sensors.ir_distance(counts)).sum::<f64>() / 4.0;
        let slope = mean * mean / sensors.ir_curve_k;
        let two_a = 2.0 * sensors.ir_sensor_distance;
        let ir_variance = (model.ir_noise_std.powi(2) + q * q / 12.0) * slope * slope / (two_a * two_a);
        let measured = converted.ir.unwrap();
        assert_eq!(measured.angle, 0.07);
        assert!(
            close(measured.variance, ir_variance),
            "{} vs {ir_variance}",
            measured.variance
        );
    }

    #[test]
    fn kalman_corrects_on_the_accelerometer_with_the_loops_motion_as_noise() {
        // Accelerometer only (measurement 2): started on its angle with the bias's prior,
        // then one predict and one scalar update worked out here.
        let settings = EstimatorSettings {
            measurement: 2,
            ..settings(3)
        };
        let reading = |angle: f64, rate: f64| Measurements {
            rate,
            rate_variance: 1e-5,
            ir: None,
            accelerometer: AngleMeasurement { angle, variance: 4e-4 },
            force_magnitude_squared: 90.0,
        };
        let mut estimator = Estimator::default();
        estimator.update(&settings, 0.3, &reading(0.02, 0.0), T);
        let prior = settings.model.gyro_bias_prior_std.powi(2);
        assert_eq!(estimator.estimate.angle, 0.02, "the accelerometer's, not the IR angle");
        assert_eq!(estimator.covariance, [[4e-4, 0.0], [0.0, prior]]);
        let estimate = estimator.update(&settings, 0.3, &reading(0.05, 0.4), T);
        // Predict: θ = 0.02 + T·0.4, P = [[p00 + T²·(p11 + σ²), −T·p11], [−T·p11, p11 + w²·T]].
        let walk = settings.model.gyro_bias_walk;
        let (angle, p00, p01, p11) = (
            0.02 + T * 0.4,
            4e-4 + T * T * (prior + 1e-5),
            -T * prior,
            prior + walk * walk * T,
        );
        // Update with R = 4e-4 + σ_motion²/|f|².
        let r = 4e-4 + settings.motion_std.powi(2) / 90.0;
        let gain = [p00 / (p00 + r), p01 / (p00 + r)];
        let innovation = 0.05 - angle;
        let (angle, bias) = (angle + gain[0] * innovation, gain[1] * innovation);
        assert!(close(estimate.angle, angle), "{estimate:?} vs {angle}");
        assert!(close(estimator.bias, bias), "{} vs {bias}", estimator.bias);
        assert!(close(estimate.rate, 0.4 - bias));
        assert!(close(estimator.covariance[0][0], (1.0 - gain[0]) * p00));
        assert!(close(estimator.covariance[1][1], p11 - gain[1] * p01));
    }

    #[test]
    fn complementary_learns_the_bias_from_each_correction_by_the_error_over_tau_tau_b() {
        let settings = settings(2);
        let mut estimator = Estimator::default();
        estimator.update(&settings, 0.0, &still(0.0, 0.0, 0, 1), T);
        estimator.update(&settings, 0.1, &still(0.1, 0.0, 1, 1), T);
        let (tau, tau_b) = (settings.time_constant, settings.bias_time_constant);
        assert!(close(estimator.estimate.angle, 0.1 * T / (tau + T)));
        assert!(close(estimator.bias, -T * 0.1 / (tau * tau_b)), "{}", estimator.bias);
    }

    #[test]
    fn the_filtered_rate_is_the_estimated_rate_through_the_differentiators_low_pass() {
        let sensors = SensorModel::default();
        let settings = settings(2);
        let mut estimator = Estimator::default();
        let mut filtered = 0.0;
        for k in 0..6 {
            let inputs = SampleInputs {
                sensors: &sensors,
                ir: [900 + k; 4],
                inertial: InertialReadings {
                    gyro: 1850 + 9 * k,
                    accelerometer: [2048, 2867],
                },
                ir_estimate: TiltEstimate::default(),
                period: T,
                alpha: 0.9,
                calibrating: false,
            };
            let estimate = estimator.sample(&settings, &inputs);
            filtered = 0.9 * filtered + 0.1 * estimate.rate;
            assert!(close(estimator.filtered_rate, filtered), "sample {k}");
        }
        assert!(filtered.abs() > 1e-3, "the rates are not all zero: {filtered}");
    }

    fn product(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
        [0, 1].map(|i| [0, 1].map(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j]))
    }

    /// A covariance with every entry in use (a filter some samples in).
    const P: [[f64; 2]; 2] = [[3e-4, -2e-5], [-2e-5, 5e-5]];

    #[test]
    fn kalman_predicts_f_p_f_transposed_plus_q() {
        // x = (θ, b), θ ← θ + T·(ω − b): F = [[1, −T], [0, 1]], Q = diag(T²·σ_ω², σ_walk²·T).
        let settings = settings(3);
        let mut estimator = Estimator {
            covariance: P,
            bias: 0.01,
            estimate: TiltEstimate { angle: 0.2, rate: 0.0 },
            ..Estimator::default()
        };
        estimator.kalman_predict(&settings, 1e-5, 0.5, T);
        let f = [[1.0, -T], [0.0, 1.0]];
        let transposed = [[1.0, 0.0], [-T, 1.0]];
        let mut expected = product(product(f, P), transposed);
        expected[0][0] += T * T * 1e-5;
        expected[1][1] += settings.model.gyro_bias_walk.powi(2) * T;
        for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            assert!(
                close(estimator.covariance[i][j], expected[i][j]),
                "{i}{j}: {estimator:?}"
            );
        }
        assert!(close(estimator.estimate.angle, 0.2 + T * (0.5 - 0.01)));
    }

    #[test]
    fn kalman_corrects_with_the_gain_p_h_over_h_p_h_plus_r() {
        // H = [1, 0]: K = P·Hᵀ/(p00 + R), P ← (I − K·H)·P.
        let mut estimator = Estimator {
            covariance: P,
            ..Estimator::default()
        };
        estimator.kalman_correct(0.01, 1e-4);
        let gain = [P[0][0] / (P[0][0] + 1e-4), P[1][0] / (P[0][0] + 1e-4)];
        let expected = product([[1.0 - gain[0], 0.0], [-gain[1], 1.0]], P);
        for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            assert!(
                close(estimator.covariance[i][j], expected[i][j]),
                "{i}{j}: {estimator:?}"
            );
        }
        assert!(close(estimator.estimate.angle, gain[0] * 0.01));
        assert!(close(estimator.bias, gain[1] * 0.01));
    }
}
