//! The robot's sensors: four downward IR rangefinders and two optical wheel encoders.

use serde::{Deserialize, Serialize};

/// Which IR sensor: front ones sit at +a along the body, back ones at −a.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Front,
    Back,
}

/// Geometry and electronics of the IR rangefinders (GP2D120-class by default).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct IrSensors {
    /// Horizontal distance of each sensor from the axle, m.
    pub distance_from_axle: f64,
    /// Height of the sensors above the floor when the body is upright, m.
    pub height: f64,
    /// V = k/d + v0 for d ≥ peak distance; k in V·m.
    pub curve_k: f64,
    pub curve_v0: f64,
    /// Below this distance the output falls again (the non-monotonic near zone), m.
    pub peak_distance: f64,
    pub adc_bits: i32,
    pub adc_reference_voltage: f64,
    pub noise_std: f64,
    /// Which characteristic: [`GP2D120_TYPE`] or [`LINE_TRACKER_TYPE`] (an FMI Enumeration).
    pub sensor_type: i32,
    /// Reflectivity of the floor, 0..1 (the Line Tracker's reading depends on it).
    pub floor_reflectivity: f64,
}

/// `sensor_type` of a Sharp GP2D120 rangefinder (triangulation: reflectivity hardly matters).
pub const GP2D120_TYPE: i32 = 1;
/// `sensor_type` of a VEX Line Tracker 276-2154 (reflectance: distance and reflectivity).
pub const LINE_TRACKER_TYPE: i32 = 2;

/// The FMI Enumeration type of `sensor_type` in both FMUs.
pub const SENSOR_TYPE_NAME: &str = "IrSensorType";

/// The FMI Enumeration items of `sensor_type`, (name, description) of the values 1, 2, in
/// the order of [`GP2D120_TYPE`] and [`LINE_TRACKER_TYPE`]: one list for both FMUs.
pub const SENSOR_TYPE_ITEMS: &[(&str, &str)] = &[
    (
        "gp2d120",
        "Sharp GP2D120 rangefinder: ir_curve_k, ir_curve_v0 (the default)",
    ),
    (
        "line_tracker",
        "VEX Line Tracker 276-2154, a reflectance sensor: distance and floor_reflectivity; ir_peak_distance its best distance (3 mm)",
    ),
];

/// The VEX Line Tracker on the Cortex's 5 V input, its output over a surface of
/// `REFERENCE_REFLECTIVITY`: no reflection reads "dark" (high), the best distance (its
/// `peak_distance`, 3 mm by the VEX sheet) reads lowest. Estimates from the counts RobotC
/// users report (about 3000 dark, 200–300 on white at 3 mm, of 4095).
pub const LINE_TRACKER_DARK_VOLTAGE: f64 = 3.7;
pub const LINE_TRACKER_WHITE_VOLTAGE: f64 = 0.3;
/// The Kodak R-27 white card of the Sharp data sheets, 90 %: the default floor.
pub const REFERENCE_REFLECTIVITY: f64 = 0.9;

impl IrSensors {
    /// A Sharp GP2D120-class rangefinder (d[cm] ≈ 10.38/(V − 0.055), peak at 4 cm) on the
    /// VEX Cortex's 12-bit, 5 V ADC, mounted 5 cm from the axle and 10 cm above the floor.
    pub const GP2D120: IrSensors = IrSensors {
        distance_from_axle: 0.05,
        height: 0.10,
        curve_k: 0.1038,
        curve_v0: 0.055,
        peak_distance: 0.04,
        adc_bits: 12,
        adc_reference_voltage: 5.0,
        noise_std: 0.005,
        sensor_type: GP2D120_TYPE,
        floor_reflectivity: REFERENCE_REFLECTIVITY,
    };

    /// Length of the ray from a sensor straight down (along the body) to the floor, for a
    /// tilt θ in this crate's convention (θ > 0 lifts the front). The body pivots about the
    /// axle at height r, the sensor sits z = h − r above it and ±a along the body, so the
    /// ray meets the floor after (r + z·cosθ ± a·sinθ)/cosθ = r/cosθ + z ± a·tanθ.
    /// A ray that does not reach the floor (|θ| ≥ 90°) reads infinitely far.
    pub fn ray_length(&self, side: Side, theta: f64, axle_height: f64) -> f64 {
        self.ray_length_with_sin_cos(side, theta.sin_cos(), axle_height)
    }

    /// [`IrSensors::ray_length`] with `(sin θ, cos θ)` already known (four sensors read
    /// the same tilt).
    pub fn ray_length_with_sin_cos(&self, side: Side, (sin, cos): (f64, f64), axle_height: f64) -> f64 {
        let along = match side {
            Side::Front => self.distance_from_axle,
            Side::Back => -self.distance_from_axle,
        };
        let length = (axle_height + (self.height - axle_height) * cos + along * sin) / cos;
        if cos <= 0.0 || length <= 0.0 {
            f64::INFINITY
        } else {
            length
        }
    }

    /// The tilt at which the frame's bottom corner touches the floor. The corner is where
    /// the sensors are mounted, ±a along the body and z = h − r above the axle; its height
    /// r + z·cosθ − a·|sinθ| reaches 0 at |θ| = φ + asin(r/ρ), ρ = √(a² + z²), φ = atan2(z, a).
    /// A corner farther from the floor than it can swing (ρ ≤ r) never touches: π.
    pub fn frame_touch_angle(&self, axle_height: f64) -> f64 {
        let above_axle = self.height - axle_height;
        let reach = self.distance_from_axle.hypot(above_axle);
        if reach <= axle_height {
            return std::f64::consts::PI;
        }
        above_axle.atan2(self.distance_from_axle) + (axle_height / reach).asin()
    }

    /// The sensor's output voltage at distance `d` (m). GP2D120: the k/d + v0 fit from its
    /// peak outwards, a straight line from 0 V at 0 m up to the peak. Line Tracker: the
    /// reflected share ρ/ρ_ref·g(d) pulls the output from dark towards white, with
    /// g = (d_peak/d)² beyond the best distance (light spreading) and d/d_peak before it
    /// (LED and detector no longer overlap).
    pub fn voltage(&self, d: f64) -> f64 {
        if self.sensor_type == LINE_TRACKER_TYPE {
            let ratio = d.max(0.0) / self.peak_distance;
            let reflected = if ratio >= 1.0 { ratio.powi(-2) } else { ratio };
            return LINE_TRACKER_DARK_VOLTAGE - self.line_tracker_span() * reflected;
        }
        let peak = self.curve_k / self.peak_distance + self.curve_v0;
        if d >= self.peak_distance {
            self.curve_k / d + self.curve_v0
        } else {
            peak * d.max(0.0) / self.peak_distance
        }
    }

    /// How far this floor pulls the Line Tracker's output below dark at the best distance, V.
    fn line_tracker_span(&self) -> f64 {
        (LINE_TRACKER_DARK_VOLTAGE - LINE_TRACKER_WHITE_VOLTAGE) * self.floor_reflectivity / REFERENCE_REFLECTIVITY
    }

    /// The Line Tracker's inverse on its far branch (d ≥ peak): the distance a voltage
    /// means, at most `max_distance` (voltages at or above dark, nothing reflected).
    pub fn line_tracker_distance(&self, voltage: f64, max_distance: f64) -> f64 {
        let below_dark = LINE_TRACKER_DARK_VOLTAGE - voltage;
        let span = self.line_tracker_span();
        if below_dark * max_distance * max_distance <= span * self.peak_distance * self.peak_distance {
            return max_distance;
        }
        self.peak_distance * (span / below_dark.min(span)).sqrt()
    }

    /// ADC counts for a voltage (see [`adc_counts`]).
    pub fn counts(&self, voltage: f64) -> i32 {
        adc_counts(voltage, self.adc_bits, self.adc_reference_voltage)
    }
}

/// ADC counts for a voltage: rounded to the nearest count, clipped to the ADC range. Every
/// analog sensor of the robot goes through the same ADC.
pub fn adc_counts(voltage: f64, adc_bits: i32, reference: f64) -> i32 {
    let full = f64::from((1i64 << adc_bits) as i32 - 1);
    (voltage / reference * full).round().clamp(0.0, full) as i32
}

/// Optical shaft encoder ticks for a wheel that has turned `angle` rad relative to the
/// body since the start (ticks change at each slot edge, so this is a floor).
pub fn encoder_ticks(angle: f64, counts_per_rev: i32) -> i32 {
    let ticks = (angle * f64::from(counts_per_rev) / std::f64::consts::TAU).floor();
    ticks.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
}

/// A small, fast, reproducible generator (xoshiro256++ seeded by SplitMix64) with
/// Gaussian samples by Box–Muller. Its state is part of the FMU state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Noise {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Noise {
    pub fn new(seed: i32) -> Self {
        Noise::stream(seed, 0)
    }

    /// The independent sequence number `stream` of a seed: stream 0 is [`Noise::new`]'s,
    /// so a sensor added later with its own stream leaves the existing sequences unchanged.
    pub fn stream(seed: i32, stream: u32) -> Self {
        let mut x = u64::from(seed as u32) | (u64::from(stream) << 32);
        let mut split = || {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        Noise {
            s: [split(), split(), split(), split()],
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in (0, 1].
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A standard normal sample.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(spare) = self.spare.take() {
            return spare;
        }
        let radius = (-2.0 * self.uniform().ln()).sqrt();
        let angle = std::f64::consts::TAU * self.uniform();
        self.spare = Some(radius * angle.sin());
        radius * angle.cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gp2d120() -> IrSensors {
        IrSensors {
            noise_std: 0.0,
            ..IrSensors::GP2D120
        }
    }

    #[test]
    fn ray_geometry_worked_by_hand() {
        let s = gp2d120();
        let r = 0.0508;
        assert!((s.ray_length(Side::Front, 0.0, r) - 0.10).abs() < 1e-15);
        // θ = 0.1 rad: cos = 0.995004165, sin = 0.0998334166, z = 0.0492 m.
        // front: (0.0508 + 0.0492·0.995004165 + 0.05·0.0998334166)/0.995004165 = 0.1052718
        // back:  (0.0508 + 0.0492·0.995004165 − 0.05·0.0998334166)/0.995004165 = 0.0952383
        let front = s.ray_length(Side::Front, 0.1, r);
        let back = s.ray_length(Side::Back, 0.1, r);
        assert!((front - 0.1052718).abs() < 1e-7, "{front}");
        assert!((back - 0.0952383).abs() < 1e-7, "{back}");
        // The difference is exactly 2a·tanθ = 0.1·0.1003347 = 0.01003347.
        assert!((front - back - 0.1 * 0.1f64.tan()).abs() < 1e-12);
        assert_eq!(s.ray_length(Side::Front, 1.6, r), f64::INFINITY);
    }

    /// A ray that never meets the floor reads infinitely far, both ways it can miss: past
    /// 90° every ray points upwards (the back one at 1.6 rad from a mount still above the
    /// floor, r + z·cosθ − a·sinθ = −0.0006 m over cosθ = −0.029, would give a positive
    /// length), and on a frame 10 cm wide tipped 1.2 rad the back mount is below the floor
    /// line, r + z·cosθ − a·sinθ = −0.0246 m, with the ray pointing down and away.
    #[test]
    fn a_ray_that_misses_the_floor_reads_infinitely_far() {
        let r = 0.0508;
        let s = gp2d120();
        assert_eq!(s.ray_length(Side::Back, 1.6, r), f64::INFINITY);
        let wide = IrSensors {
            distance_from_axle: 0.1,
            ..s
        };
        assert_eq!(wide.ray_length(Side::Back, 1.2, r), f64::INFINITY);
        assert!(wide.ray_length(Side::Front, 1.2, r).is_finite());
    }

    #[test]
    fn the_frame_corner_touches_the_floor_beyond_ninety_degrees() {
        let s = gp2d120();
        let r = 0.0508;
        let angle = s.frame_touch_angle(r);
        // z = 0.0492, ρ = 0.0701469, φ = atan2(0.0492, 0.05) = 0.777397, asin(r/ρ) = 0.809797.
        assert!((angle - 1.5871938).abs() < 1e-6, "{angle}");
        // At that tilt the back corner is exactly on the floor.
        let corner_height = r + (s.height - r) * angle.cos() - s.distance_from_axle * angle.sin();
        assert!(corner_height.abs() < 1e-12, "{corner_height}");
    }

    #[test]
    fn voltage_curve_worked_by_hand() {
        let s = gp2d120();
        // 10 cm: 0.1038/0.1 + 0.055 = 1.093 V; 4 cm (peak): 2.65 V; 30 cm: 0.401 V.
        assert!((s.voltage(0.10) - 1.093).abs() < 1e-12);
        assert!((s.voltage(0.04) - 2.65).abs() < 1e-12);
        assert!((s.voltage(0.30) - 0.401).abs() < 1e-12);
        // Non-monotonic near zone: 2 cm reads like something much farther away.
        assert!((s.voltage(0.02) - 1.325).abs() < 1e-12);
        assert!(s.voltage(0.02) < s.voltage(0.04));
    }

    #[test]
    fn line_tracker_curve_and_inverse_worked_by_hand() {
        let s = IrSensors {
            sensor_type: LINE_TRACKER_TYPE,
            peak_distance: 0.003,
            ..gp2d120()
        };
        // At 3 mm on the 90 % floor: white, 0.3 V; at 6 mm: 3.7 − 3.4/4 = 2.85 V; far: dark.
        assert!((s.voltage(0.003) - 0.3).abs() < 1e-12);
        assert!((s.voltage(0.006) - 2.85).abs() < 1e-12);
        assert!((s.voltage(1.0) - 3.7).abs() < 1e-4);
        // Before the peak the output rises again: 1.5 mm reads 3.7 − 1.7 = 2.0 V.
        assert!((s.voltage(0.0015) - 2.0).abs() < 1e-12);
        // A grey floor (45 %) halves the span: 3.7 − 1.7 = 2.0 V at 3 mm.
        let grey = IrSensors {
            floor_reflectivity: 0.45,
            ..s
        };
        assert!((grey.voltage(0.003) - 2.0).abs() < 1e-12);
        for d in [0.003, 0.0042, 0.006, 0.02] {
            assert!((s.line_tracker_distance(s.voltage(d), 1.0) - d).abs() < 1e-12, "{d}");
        }
        assert_eq!(s.line_tracker_distance(3.7, 1.0), 1.0);
        assert_eq!(s.line_tracker_distance(0.1, 1.0), 0.003);
    }

    /// Beyond `max_distance` the far branch reads `max_distance`; within it, the distance.
    /// At 2 cm over the 90 % floor: 3.7 − 3.4·(3/20)² = 3.6235 V; over 45 %: 3.7 − 1.7·0.0225 = 3.66175 V.
    #[test]
    fn line_tracker_distance_is_cut_off_at_its_range() {
        let white = IrSensors {
            sensor_type: LINE_TRACKER_TYPE,
            peak_distance: 0.003,
            ..gp2d120()
        };
        let grey = IrSensors {
            floor_reflectivity: 0.45,
            ..white
        };
        for (s, volts) in [(white, 3.6235), (grey, 3.66175)] {
            assert!((s.voltage(0.02) - volts).abs() < 1e-12);
            assert!((s.line_tracker_distance(volts, 0.05) - 0.02).abs() < 1e-12);
            assert!((s.line_tracker_distance(volts, 0.021) - 0.02).abs() < 1e-12);
            assert_eq!(s.line_tracker_distance(volts, 0.019), 0.019);
            assert_eq!(s.line_tracker_distance(volts, 0.01), 0.01);
            // Darker than dark (noise) reads as far as the range goes.
            assert_eq!(s.line_tracker_distance(3.9, 0.01), 0.01);
        }
    }

    #[test]
    fn adc_quantisation_worked_by_hand() {
        let s = gp2d120();
        // 1.093 V of 5 V on 12 bits: 1.093/5·4095 = 895.167 → 895.
        assert_eq!(s.counts(1.093), 895);
        assert_eq!(s.counts(-0.3), 0);
        assert_eq!(s.counts(7.0), 4095);
        let ten_bit = IrSensors { adc_bits: 10, ..s };
        assert_eq!(ten_bit.counts(1.093), 224); // 1.093/5·1023 = 223.63
    }

    #[test]
    fn encoder_ticks_worked_by_hand() {
        // One tick is 1° at 360 counts/rev; 0.89 mm of travel on a 4-inch wheel.
        assert_eq!(encoder_ticks(std::f64::consts::PI, 360), 180);
        assert_eq!(encoder_ticks(0.5_f64.to_radians(), 360), 0);
        assert_eq!(encoder_ticks(-0.5_f64.to_radians(), 360), -1);
        assert_eq!(encoder_ticks(std::f64::consts::TAU * 2.5, 90), 225);
    }

    #[test]
    fn noise_statistics_and_reproducibility() {
        let mut noise = Noise::new(7);
        let n = 200_000;
        let samples: Vec<f64> = (0..n).map(|_| noise.gaussian()).collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard error of the mean is 1/√n = 0.0022; of σ about 0.0016.
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var.sqrt() - 1.0).abs() < 0.01, "std {}", var.sqrt());
        let mut again = Noise::new(7);
        assert!(samples.iter().take(100).all(|&x| x == again.gaussian()));
        let mut other = Noise::new(8);
        assert_ne!(samples[0], other.gaussian());
        // Another stream of the same seed is another sequence.
        let mut stream = Noise::stream(7, 1);
        assert!(samples.iter().take(100).all(|&x| x != stream.gaussian()));
    }

    /// The generator is the published one: the state of seed 0 is SplitMix64's first four
    /// outputs from 0, and xoshiro256++ from the state (1, 2, 3, 4) gives the reference
    /// outputs of its authors' C code (the test vector of the `rand_xoshiro` crate).
    #[test]
    fn the_generator_matches_the_reference_vectors() {
        assert_eq!(
            Noise::new(0).s,
            [
                0xe220_a839_7b1d_cdaf,
                0x6e78_9e6a_a1b9_65f4,
                0x06c4_5d18_8009_454f,
                0xf88b_b8a8_724c_81ec
            ]
        );
        let mut noise = Noise {
            s: [1, 2, 3, 4],
            spare: None,
        };
        let outputs: Vec<u64> = (0..10).map(|_| noise.next_u64()).collect();
        assert_eq!(
            outputs,
            [
                41943041,
                58720359,
                3588806011781223,
                3591011842654386,
                9228616714210784205,
                9973669472204895162,
                14011001112246962877,
                12406186145184390807,
                15849039046786891736,
                10450023813501588000
            ]
        );
    }

    /// The first samples of seeded streams, computed apart (Python, from the reference
    /// algorithms): SplitMix64 seeded with stream << 32 | seed as u32, xoshiro256++, then
    /// Box–Muller on ((x >> 11) + 1) / 2^53, cosine first, the sine kept for the next call.
    #[test]
    fn the_first_samples_of_seeded_streams_are_pinned() {
        let cases: [(i32, u32, [f64; 4]); 3] = [
            (
                7,
                0,
                [
                    1.130864961772839,
                    2.123422851180662,
                    -0.7309773798159509,
                    0.35975622255487133,
                ],
            ),
            (
                7,
                1,
                [
                    -1.0671941273380037,
                    -0.13300612344853607,
                    -0.7098849502754279,
                    0.6762456045835431,
                ],
            ),
            (
                -1,
                0,
                [
                    -0.1402334771837813,
                    0.9550767622015035,
                    0.0935713797276895,
                    0.4435578710526354,
                ],
            ),
        ];
        for (seed, stream, expected) in cases {
            let mut noise = Noise::stream(seed, stream);
            for (i, want) in expected.into_iter().enumerate() {
                let got = noise.gaussian();
                assert!(
                    (got - want).abs() < 1e-14,
                    "seed {seed} stream {stream} sample {i}: {got}"
                );
            }
        }
    }

    /// Box–Muller takes ln u, so u lies in (0, 1]: ((x >> 11) + 1) / 2^53, exact in f64;
    /// an output of 0 (state (0, 1, 0, 0)) reads 2^-53, not 0. Seed 7's first three,
    /// computed apart in exact arithmetic.
    #[test]
    fn uniform_samples_lie_in_zero_to_one_excluding_zero() {
        let mut zero = Noise {
            s: [0, 1, 0, 0],
            spare: None,
        };
        assert_eq!(zero.uniform(), 1.0 / (1u64 << 53) as f64);
        let mut noise = Noise::new(7);
        let first: Vec<f64> = (0..3).map(|_| noise.uniform()).collect();
        assert_eq!(first, [0.05536043647833322, 0.17211585444811783, 0.7175761283586595]);
    }
}
