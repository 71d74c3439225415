//! From the plant's raw counts to metres: the sensor figures the controller must share with
//! the plant. A leaf module, so that the algorithm and the estimators both use it without
//! importing each other.

use robot_physics::robot::{ENCODER_COUNTS_PER_REV, WHEEL_RADIUS};
use robot_physics::sensors::{IrSensors, LINE_TRACKER_TYPE};
use serde::{Deserialize, Serialize};

/// What converts raw counts to metres; must agree with the plant (see docs/controller.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorModel {
    /// Wheel radius r, m.
    pub wheel_radius: f64,
    /// Encoder ticks per wheel revolution.
    pub encoder_counts_per_rev: i32,
    /// GP2D120-class curve V = k/d + v0: k in V·m, v0 in V.
    pub ir_curve_k: f64,
    pub ir_curve_v0: f64,
    pub adc_bits: i32,
    pub adc_reference_voltage: f64,
    /// The longest distance the inverse curve returns (for voltages at or below v0), m.
    pub ir_max_distance: f64,
    /// Horizontal distance a of the IR sensors from the axle (only for the tilt angle), m.
    pub ir_sensor_distance: f64,
    /// The characteristic to invert (`robot_physics::sensors::GP2D120_TYPE` or
    /// `LINE_TRACKER_TYPE`), and the Line Tracker's best distance (m) and floor reflectivity.
    pub ir_sensor_type: i32,
    pub ir_peak_distance: f64,
    pub floor_reflectivity: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        // The plant's defaults, from the one place they are defined.
        let ir = IrSensors::GP2D120;
        SensorModel {
            wheel_radius: WHEEL_RADIUS,
            encoder_counts_per_rev: ENCODER_COUNTS_PER_REV,
            ir_curve_k: ir.curve_k,
            ir_curve_v0: ir.curve_v0,
            adc_bits: ir.adc_bits,
            adc_reference_voltage: ir.adc_reference_voltage,
            ir_max_distance: 1.0,
            ir_sensor_distance: ir.distance_from_axle,
            ir_sensor_type: ir.sensor_type,
            ir_peak_distance: ir.peak_distance,
            floor_reflectivity: ir.floor_reflectivity,
        }
    }
}

impl SensorModel {
    /// Inverse of the sensor characteristic: ADC counts → voltage → distance (m).
    /// GP2D120: voltages at or below v0 + k/d_max (no echo, or a very far floor) read d_max.
    /// Line Tracker: its far branch (`IrSensors::line_tracker_distance`).
    #[inline]
    pub fn ir_distance(&self, counts: i32) -> f64 {
        let full = ((1i64 << self.adc_bits) - 1) as f64;
        let voltage = f64::from(counts) / full * self.adc_reference_voltage;
        if self.ir_sensor_type == LINE_TRACKER_TYPE {
            // The far branch's inverse reads only the peak and the floor.
            let sensor = IrSensors {
                peak_distance: self.ir_peak_distance,
                floor_reflectivity: self.floor_reflectivity,
                ..IrSensors::GP2D120
            };
            return sensor.line_tracker_distance(voltage, self.ir_max_distance);
        }
        let above = (voltage - self.ir_curve_v0).max(self.ir_curve_k / self.ir_max_distance);
        self.ir_curve_k / above
    }

    /// Eq. (1) before calibration: mean(front) − mean(back), m.
    pub fn raw_tilt(&self, ir: [i32; 4]) -> f64 {
        let [fl, fr, bl, br] = ir;
        let d = |counts| self.ir_distance(counts);
        0.5 * (d(fl) + d(fr)) - 0.5 * (d(bl) + d(br))
    }

    /// The tilt angle that a tilt signal d means: atan(d / 2a), rad.
    pub fn tilt_angle(&self, tilt: f64) -> f64 {
        (tilt / (2.0 * self.ir_sensor_distance)).atan()
    }

    /// Distance travelled from the start: mean of the two encoders × 2πr / counts, m.
    pub fn position(&self, encoders: [i32; 2]) -> f64 {
        let ticks = 0.5 * (f64::from(encoders[0]) + f64::from(encoders[1]));
        ticks * std::f64::consts::TAU * self.wheel_radius / f64::from(self.encoder_counts_per_rev)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_full_scale_count_is_the_reference_voltage_on_the_curve() {
        // 4095 of 12 bits reads 5 V: d = k/(5 − v0). Below v0 + k/d_max, d_max.
        let sensors = SensorModel {
            ir_max_distance: 0.5,
            ..SensorModel::default()
        };
        let expected = sensors.ir_curve_k / (sensors.adc_reference_voltage - sensors.ir_curve_v0);
        assert!((sensors.ir_distance(4095) - expected).abs() < 1e-15);
        assert_eq!(sensors.ir_distance(0), 0.5);
    }

    #[test]
    fn a_line_tracker_reading_inverts_the_plants_curve_for_its_floor_and_peak() {
        // The plant's Line Tracker over a grey floor, peak at 4 mm: its counts of a far
        // floor come back as that distance, to the ADC's step.
        let plant = IrSensors {
            sensor_type: LINE_TRACKER_TYPE,
            peak_distance: 0.004,
            floor_reflectivity: 0.5,
            ..IrSensors::GP2D120
        };
        let sensors = SensorModel {
            ir_sensor_type: LINE_TRACKER_TYPE,
            ir_peak_distance: 0.004,
            floor_reflectivity: 0.5,
            ..SensorModel::default()
        };
        for distance in [0.005, 0.008, 0.012] {
            let back = sensors.ir_distance(plant.counts(plant.voltage(distance)));
            assert!((back / distance - 1.0).abs() < 0.01, "{distance} → {back}");
        }
    }

    #[test]
    fn the_tilt_angle_is_atan_of_d_over_the_sensors_span() {
        let sensors = SensorModel::default();
        let two_a = 2.0 * sensors.ir_sensor_distance;
        assert!((sensors.tilt_angle(two_a) - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        assert!((sensors.tilt_angle(-0.3 * two_a) + 0.3f64.atan()).abs() < 1e-15);
    }
}
