//! The inertial sensors: a rate gyro about the wheel axis and a two-axis accelerometer on
//! the body, both read by the same ADC as the IR sensors (see docs/plant.md, "Inertial
//! sensors", for the parts and the data-sheet figures).
//!
//! Body axes, in this crate's convention (θ > 0 leans the body towards −p): `x` is across
//! the body, towards +p when upright, the unit vector (cosθ, sinθ); `z` is along the body
//! from the axle upwards, (−sinθ, cosθ). A sensor reads the specific force f = a − g_vec
//! (acceleration minus gravity) projected on these axes, so at rest it reads (g·sinθ, g·cosθ).
//!
//! White noise is given as a density N (unit/√Hz) and sampled with a period Δt as
//! N·√(1/(2Δt)): the density over the band up to the Nyquist frequency. The controller's
//! Kalman filter uses the same rule, so the two agree by definition.

use crate::dynamics::State;
use crate::sensors::adc_counts;
use serde::{Deserialize, Serialize};

/// Degrees per second in rad/s.
const DPS: f64 = std::f64::consts::PI / 180.0;
/// Standard gravity, for data-sheet figures in g.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The per-sample standard deviation of white noise of density `density` sampled every
/// `period` seconds (band-limited at the Nyquist frequency).
pub fn sampled_noise_std(density: f64, period: f64) -> f64 {
    density * (0.5 / period).sqrt()
}

/// A MEMS rate gyro with an analog output. Rates in rad/s, voltages in V.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Gyro {
    /// Actual over nominal sensitivity (1 = the data sheet's).
    pub scale: f64,
    /// Zero-rate offset at the start, rad/s (what a perfect calibration would remove).
    pub initial_bias: f64,
    /// Bias random walk, rad/s per √s.
    pub bias_walk: f64,
    /// Rate noise density, rad/s/√Hz.
    pub noise_density: f64,
    /// Largest rate the output represents; beyond it the output saturates, rad/s.
    pub full_scale: f64,
    /// Nominal output voltage per rad/s.
    pub sensitivity: f64,
    /// Output voltage at zero rate, V.
    pub zero_rate_voltage: f64,
}

impl Gyro {
    /// The VEX Yaw Rate Gyro: an ST LY3100ALH (±1000 °/s, 1.1 mV/(°/s), 1.5 V at zero rate,
    /// 0.016 °/s/√Hz) behind an amplifier of gain 1.511 (1.662 mV/(°/s), 2.267 V at zero).
    /// The offset (0.5 °/s) and the bias walk (0.01 °/s/√s) are estimates: the data
    /// sheet gives neither for a calibrated part.
    pub const VEX_LY3100ALH: Gyro = Gyro {
        scale: 1.0,
        initial_bias: 0.5 * DPS,
        bias_walk: 0.01 * DPS,
        noise_density: 0.016 * DPS,
        full_scale: 1000.0 * DPS,
        sensitivity: 1.1e-3 * 1.511 / DPS,
        zero_rate_voltage: 1.5 * 1.511,
    };

    /// The noise figures of one reading every `period` seconds.
    pub fn noise(&self, period: f64) -> GyroNoise {
        GyroNoise {
            rate_std: sampled_noise_std(self.noise_density, period),
            bias_step_std: self.bias_walk * period.sqrt(),
        }
    }

    /// The rate the sensing element reports for a true `rate`, with the current `bias` and a
    /// standard normal sample `white` of the sample period `period`, saturated.
    pub fn measured_rate(&self, rate: f64, bias: f64, white: f64, period: f64) -> f64 {
        self.measured_rate_with(rate, bias, white, &self.noise(period))
    }

    /// [`Gyro::measured_rate`] with the noise figures of the period worked out.
    pub fn measured_rate_with(&self, rate: f64, bias: f64, white: f64, noise: &GyroNoise) -> f64 {
        let noisy = self.scale * rate + bias + noise.rate_std * white;
        noisy.clamp(-self.full_scale, self.full_scale)
    }

    /// The bias after `period` seconds of random walk from `bias`, with a standard normal `step`.
    pub fn walked_bias(&self, bias: f64, step: f64, period: f64) -> f64 {
        self.walked_bias_with(bias, step, &self.noise(period))
    }

    /// [`Gyro::walked_bias`] with the noise figures of the period worked out.
    pub fn walked_bias_with(&self, bias: f64, step: f64, noise: &GyroNoise) -> f64 {
        bias + noise.bias_step_std * step
    }

    /// ADC counts of the output for a measured rate.
    pub fn counts(&self, measured_rate: f64, adc_bits: i32, reference: f64) -> i32 {
        adc_counts(
            self.zero_rate_voltage + self.sensitivity * measured_rate,
            adc_bits,
            reference,
        )
    }
}

/// The per-reading standard deviations of a gyro read every period: of its white rate
/// noise and of one step of its bias walk. Constant for a run, so worked out once.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GyroNoise {
    pub rate_std: f64,
    pub bias_step_std: f64,
}

/// A two-axis analog accelerometer mounted on the body. Specific forces in m/s².
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Accelerometer {
    /// Distance of the sensor from the axle along the body, m.
    pub height: f64,
    /// Noise density on each axis, m/s²/√Hz.
    pub noise_density: f64,
    /// Largest specific force the output represents, m/s².
    pub full_scale: f64,
    /// Output voltage per m/s².
    pub sensitivity: f64,
    /// Output voltage at zero specific force, V.
    pub zero_g_voltage: f64,
}

impl Accelerometer {
    /// The VEX Analog Accelerometer V1.0 (276-2332): an ST LIS344ALH on its ±2 g range
    /// (50 µg/√Hz), its 0..5 V output read as 1 V/g around 2.5 V (the ratiometric
    /// Vdd/5 per g of the chip, scaled to the 5 V output: an estimate), mounted 0.2 m up
    /// the body (an estimate: on the frame, below the centre of mass).
    pub const VEX_LIS344ALH: Accelerometer = Accelerometer {
        height: 0.2,
        noise_density: 50e-6 * STANDARD_GRAVITY,
        full_scale: 2.0 * STANDARD_GRAVITY,
        sensitivity: 1.0 / STANDARD_GRAVITY,
        zero_g_voltage: 2.5,
    };

    /// The specific force (x, z) on the body axes at `height` above the axle, for the
    /// state `s`, the accelerations (p̈, θ̈) and gravity `g`. From the sensor's position
    /// (p − h·sinθ, h·cosθ): f_x = p̈·cosθ − h·θ̈ + g·sinθ and
    /// f_z = −p̈·sinθ − h·θ̇² + g·cosθ (the centripetal term points at the axle).
    pub fn specific_force(&self, s: &State, accelerations: (f64, f64), g: f64) -> [f64; 2] {
        self.specific_force_with_sin_cos(s, accelerations, g, s.theta.sin_cos())
    }

    /// [`Accelerometer::specific_force`] with `(sin θ, cos θ)` of the state already known.
    pub fn specific_force_with_sin_cos(
        &self,
        s: &State,
        accelerations: (f64, f64),
        g: f64,
        (sin, cos): (f64, f64),
    ) -> [f64; 2] {
        let (p_ddot, theta_ddot) = accelerations;
        let h = self.height;
        [
            p_ddot * cos - h * theta_ddot + g * sin,
            -p_ddot * sin - h * s.theta_dot * s.theta_dot + g * cos,
        ]
    }

    /// One axis as measured: `force` plus noise (`white`, standard normal), saturated.
    pub fn measured(&self, force: f64, white: f64, period: f64) -> f64 {
        self.measured_with(force, white, self.noise_std(period))
    }

    /// The per-reading standard deviation of the noise on each axis, read every `period` s.
    pub fn noise_std(&self, period: f64) -> f64 {
        sampled_noise_std(self.noise_density, period)
    }

    /// [`Accelerometer::measured`] with the noise's standard deviation worked out.
    pub fn measured_with(&self, force: f64, white: f64, noise_std: f64) -> f64 {
        (force + noise_std * white).clamp(-self.full_scale, self.full_scale)
    }

    /// ADC counts of one axis's output for a measured specific force.
    pub fn counts(&self, measured: f64, adc_bits: i32, reference: f64) -> i32 {
        adc_counts(self.zero_g_voltage + self.sensitivity * measured, adc_bits, reference)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.8;

    #[test]
    fn accelerometer_at_rest_tilted_reads_gravity_along_the_body_axes() {
        let accelerometer = Accelerometer::VEX_LIS344ALH;
        for theta in [-0.3, 0.0, 0.1, 1.2] {
            let at_rest = State {
                theta,
                ..State::default()
            };
            let [x, z] = accelerometer.specific_force(&at_rest, (0.0, 0.0), G);
            assert!((x - G * theta.sin()).abs() < 1e-12, "θ = {theta}: x = {x}");
            assert!((z - G * theta.cos()).abs() < 1e-12, "θ = {theta}: z = {z}");
        }
    }

    #[test]
    fn accelerometer_sees_the_base_acceleration_and_the_centripetal_term() {
        let accelerometer = Accelerometer {
            height: 0.25,
            ..Accelerometer::VEX_LIS344ALH
        };
        // Upright, the base accelerating at 2 m/s², the body turning at 3 rad/s and
        // accelerating at 4 rad/s²: x = 2 − 0.25·4 = 1, z = −0.25·9 + 9.8 = 7.55.
        let moving = State {
            theta_dot: 3.0,
            ..State::default()
        };
        let [x, z] = accelerometer.specific_force(&moving, (2.0, 4.0), G);
        assert!((x - 1.0).abs() < 1e-12 && (z - 7.55).abs() < 1e-12, "{x}, {z}");
        // Tilted by 90° (lying towards −p), the base's acceleration is along −z.
        let lying = State {
            theta: std::f64::consts::FRAC_PI_2,
            ..State::default()
        };
        let [x, z] = accelerometer.specific_force(&lying, (2.0, 0.0), G);
        assert!((x - G).abs() < 1e-12 && (z + 2.0).abs() < 1e-12, "{x}, {z}");
    }

    #[test]
    fn a_constant_rate_reads_scale_times_rate_plus_bias() {
        let gyro = Gyro {
            scale: 1.05,
            ..Gyro::VEX_LY3100ALH
        };
        let measured = gyro.measured_rate(2.0, 0.03, 0.0, 1e-3);
        assert!((measured - (1.05 * 2.0 + 0.03)).abs() < 1e-15, "{measured}");
        // Saturation at ±1000 °/s.
        assert_eq!(gyro.measured_rate(30.0, 0.0, 0.0, 1e-3), gyro.full_scale);
        assert_eq!(gyro.measured_rate(-30.0, 0.0, 0.0, 1e-3), -gyro.full_scale);
        // One standard deviation of noise at 1 kHz: 0.016 °/s/√Hz · √500 = 0.358 °/s.
        let noisy = gyro.measured_rate(0.0, 0.0, 1.0, 1e-3);
        assert!((noisy / DPS - 0.016 * 500f64.sqrt()).abs() < 1e-12, "{noisy}");
    }

    #[test]
    fn gyro_counts_worked_by_hand() {
        let gyro = Gyro::VEX_LY3100ALH;
        // Zero rate: 2.2665 V of 5 V on 12 bits = 1856.3 → 1856; 100 °/s adds 0.16621 V
        // (136.1 counts) → 1992.4 → 1992.
        assert_eq!(gyro.counts(0.0, 12, 5.0), 1856);
        assert_eq!(gyro.counts(100.0 * DPS, 12, 5.0), 1992);
        // The bias walks by bias_walk·√Δt per unit step: 0.01 °/s · √4 = 0.02 °/s.
        assert!((gyro.walked_bias(0.0, 1.0, 4.0) - 0.02 * DPS).abs() < 1e-15);
        // A step of −0.5 standard deviations from 0.1 rad/s: 0.1 − 0.01 °/s.
        assert!((gyro.walked_bias(0.1, -0.5, 4.0) - (0.1 - 0.01 * DPS)).abs() < 1e-15);
    }

    /// The default gyro's figures in the units its doc gives them: 0.5 °/s of offset,
    /// 0.01 °/s/√s of bias walk, 0.016 °/s/√Hz, ±1000 °/s, 1.662 mV/(°/s) around 2.2665 V.
    #[test]
    fn the_default_gyro_has_the_figures_of_its_doc() {
        let gyro = Gyro::VEX_LY3100ALH;
        assert!((gyro.initial_bias.to_degrees() - 0.5).abs() < 1e-12);
        assert!((gyro.bias_walk.to_degrees() - 0.01).abs() < 1e-12);
        assert!((gyro.noise_density.to_degrees() - 0.016).abs() < 1e-12);
        assert!((gyro.full_scale.to_degrees() - 1000.0).abs() < 1e-9);
        assert!((gyro.sensitivity.to_radians() - 1.6621e-3).abs() < 1e-12);
        assert!((gyro.zero_rate_voltage - 2.2665).abs() < 1e-12);
    }

    #[test]
    fn accelerometer_counts_worked_by_hand() {
        let accelerometer = Accelerometer::VEX_LIS344ALH;
        // 1 g: 3.5 V → 3.5/5·4095 = 2866.5 → 2867 (round half away from zero); 0 g: 2047.5 → 2048.
        assert_eq!(accelerometer.counts(STANDARD_GRAVITY, 12, 5.0), 2867);
        assert_eq!(accelerometer.counts(0.0, 12, 5.0), 2048);
        // Saturated at ±2 g.
        assert_eq!(accelerometer.measured(30.0, 0.0, 1e-3), 2.0 * STANDARD_GRAVITY);
    }

    /// The noise of one axis is its density over the Nyquist band: 50 µg/√Hz at 1 kHz is
    /// 50e-6·9.80665·√500 = 0.010964168 m/s² per standard normal unit; at 250 Hz half
    /// that (√500/√125 = 2), 0.005482084.
    #[test]
    fn accelerometer_noise_is_its_density_over_the_nyquist_band() {
        let accelerometer = Accelerometer::VEX_LIS344ALH;
        let one_sigma = 0.010_964_168;
        let noisy = accelerometer.measured(1.0, 2.0, 1e-3);
        assert!((noisy - (1.0 + 2.0 * one_sigma)).abs() < 1e-9, "{noisy}");
        let noisy = accelerometer.measured(-3.0, -1.5, 4e-3);
        assert!((noisy - (-3.0 - 1.5 * one_sigma / 2.0)).abs() < 1e-9, "{noisy}");
        // Noise on a reading near full scale saturates with it.
        let full = 2.0 * STANDARD_GRAVITY;
        assert_eq!(accelerometer.measured(full - 0.01, 3.0, 1e-3), full);
        assert_eq!(accelerometer.measured(-full + 0.01, -3.0, 1e-3), -full);
    }
}
