//! `PDController`: the four-gain PD balancing controller of the paper (Fig. 5) as an
//! FMI 2.0 Co-Simulation FMU. The algorithm is in [`algorithm`], the derivation of the
//! default gains in [`design`]; this file holds the variable table and the model's step
//! (sampling on a fixed grid inside `fmi2DoStep`). This crate exports no FMI symbol: the
//! FMU's library is `controller/fmi2`.

pub mod algorithm;
pub mod design;
pub mod estimator;
pub mod mode_defaults;
pub mod modes;
pub mod riccati;
pub mod sensor_model;

/// What the crate's unit tests share.
#[cfg(test)]
mod testing {
    /// Agreement to 1e-12 relative (absolute below 1): a value against one worked out by
    /// hand, in another order of operations.
    pub fn close(got: f64, expected: f64) -> bool {
        (got - expected).abs() <= 1e-12 * expected.abs().max(1.0)
    }
}

use algorithm::{Controller, Readings, Settings};
use estimator::InertialModel;
use fmi2_export::variables::format_real;
use fmi2_export::{Clocked, DefaultExperiment, EnumerationType, Logger, Model, Sampled, StepError, Variable};
use mode_defaults::{DEFAULT_LQR_GAINS as LQR, DEFAULT_PID_GAINS as PID};
use robot_physics::robot::{ENCODER_COUNTS_PER_REV, WHEEL_RADIUS};
use robot_physics::sensors::IrSensors;
use sample_grid::SampleGrid;
use serde::{Deserialize, Serialize};

/// The whole FMU: its value is the FMU state. The variable table points into these
/// fields directly.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct PdController {
    /// The raw inputs, named as the plant's outputs so that connecting by name works.
    pub readings: Readings,
    pub reference_position: f64,
    pub settings: Settings,
    /// The controller's memory; its signals are the outputs.
    pub controller: Controller,
    /// The start time: samples fall on start_time + k·sample_period, k = 1, 2, …
    pub start_time: f64,
    /// Samples run so far (the index k of the last one).
    pub samples_done: u64,
}

/// The most samples one `fmi2DoStep` may run: more would keep the caller waiting for
/// minutes.
const MAX_SAMPLES_PER_DO_STEP: u64 = 1_000_000;

/// The plant's defaults for everything that must agree with it (one definition: `robot-physics`).
const GP2D120: IrSensors = IrSensors::GP2D120;

/// The values of `ir_sensor_type`, as the plant has them (`robot-physics` lists the items).
pub static IR_SENSOR_TYPE: EnumerationType = EnumerationType {
    name: robot_physics::sensors::SENSOR_TYPE_NAME,
    items: robot_physics::sensors::SENSOR_TYPE_ITEMS,
};

/// The values of the `mode` parameter (docs/controller.md, "Modes").
pub static CONTROLLER_MODE: EnumerationType = EnumerationType {
    name: "ControllerMode",
    items: &[
        ("pd", "The paper's four-gain PD on d, d', x, v (Fig. 5)"),
        (
            "pid",
            "PID on the position error and on the tilt error of the estimated state, with anti-windup at command_limit",
        ),
        (
            "lqr",
            "State feedback u = -K (x_hat - x_ref) on the estimated (p, theta, p', theta')",
        ),
    ],
};

/// The variable table, written once for both model types: the controller, and its clocked
/// variant, which reaches the same fields through `Deref` (FMI 3.0, `controller/fmi3-clocked`).
macro_rules! variable_table {
    ($model:ty) => {{
        type Var = Variable<$model>;
        &[
            Var::integer_input("ir_front_left", |m| &mut m.readings.ir[0], 0)
                .describe("ADC counts of the front left IR rangefinder (front = ahead of the axle, towards +p)"),
            Var::integer_input("ir_front_right", |m| &mut m.readings.ir[1], 0)
                .describe("ADC counts of the front right IR rangefinder"),
            Var::integer_input("ir_back_left", |m| &mut m.readings.ir[2], 0)
                .describe("ADC counts of the back left IR rangefinder (behind the axle, towards -p)"),
            Var::integer_input("ir_back_right", |m| &mut m.readings.ir[3], 0)
                .describe("ADC counts of the back right IR rangefinder"),
            Var::integer_input("encoder_left", |m| &mut m.readings.encoders[0], 0)
                .describe("Left wheel encoder ticks since the start (positive when driving towards +p)"),
            Var::integer_input("encoder_right", |m| &mut m.readings.encoders[1], 0)
                .describe("Right wheel encoder ticks since the start (positive when driving towards +p)"),
            Var::real_input("reference_position", |m| &mut m.reference_position, 0.0)
                .unit("m")
                .describe("Set point of the wheel position x (the joystick), m"),
            Var::real_output("motor_command", |m| &mut m.controller.out.command)
                .unit("1")
                .range(-127.0, 127.0)
                .describe("Motor command for both wheels, VEX units -127..127 (positive drives towards +p), saturated")
                .initial_dependencies(&[]),
            Var::real_output("tilt", |m| &mut m.controller.out.tilt)
                .unit("m")
                .describe("d = mean(front) - mean(back) IR distance minus the calibration offset (eq. 1), m; about 2a*tan(theta)")
                .initial_dependencies(&["ir_front_left", "ir_front_right", "ir_back_left", "ir_back_right", "tilt_offset", "auto_calibrate", "ir_curve_k", "ir_curve_v0", "adc_bits", "adc_reference_voltage", "ir_sensor_type", "ir_peak_distance", "floor_reflectivity"]),
            Var::real_output("tilt_rate", |m| &mut m.controller.out.tilt_rate)
                .unit("m/s")
                .describe("d', the filtered derivative (eq. 2) of the tilt signal d, m/s")
                .initial_dependencies(&[]),
            Var::real_output("tilt_angle", |m| &mut m.controller.out.tilt_angle)
                .unit("rad")
                .describe("atan(d / (2 ir_sensor_distance)): the tilt angle the controller infers (for plots; not fed back)")
                .initial_dependencies(&["ir_front_left", "ir_front_right", "ir_back_left", "ir_back_right", "tilt_offset", "auto_calibrate", "ir_curve_k", "ir_curve_v0", "adc_bits", "adc_reference_voltage", "ir_sensor_distance", "ir_sensor_type", "ir_peak_distance", "floor_reflectivity"]),
            Var::real_output("position", |m| &mut m.controller.out.position)
                .unit("m")
                .describe("x, the wheel position from the mean of the two encoders, m (x = p + r*theta)")
                .initial_dependencies(&["encoder_left", "encoder_right", "wheel_radius", "encoder_counts_per_rev"]),
            Var::real_output("speed", |m| &mut m.controller.out.speed)
                .unit("m/s")
                .describe("v, the filtered derivative (eq. 2) of x: wheel speed relative to the body times r, m/s")
                .initial_dependencies(&[]),
            Var::boolean_output("calibrating", |m| &mut m.controller.out.calibrating)
                .describe("True while the automatic calibration measures the tilt offset (motor_command is 0 then)")
                .initial_dependencies(&["auto_calibrate"]),
            Var::real_output("measured_tilt_offset", |m| &mut m.controller.out.tilt_offset)
                .unit("m")
                .describe("The tilt offset in use: tilt_offset, or the one measured by the automatic calibration, m")
                .initial_dependencies(&["tilt_offset", "auto_calibrate"]),
            Var::real_parameter("sample_period", |m| &mut m.settings.sample_period, 0.001)
                .unit("s")
                .range(1e-5, 1.0)
                .describe("Controller sample period T (also t_d of the differentiator); samples at start + k*T"),
            Var::real_parameter("alpha", |m| &mut m.settings.alpha, algorithm::DEFAULT_ALPHA)
                .unit("1")
                .range(0.0, 0.999999)
                .describe("Differentiator coefficient of eq. 2 (the paper: 0.99, time constant about T*alpha/(1-alpha))"),
            Var::real_parameter("k_position", |m| &mut m.settings.gains.k_position, algorithm::DEFAULT_GAINS.k_position)
                .tunable()
                .unit("1/m")
                .describe("Gain on (reference_position - x), command per m (negative: see docs/controller.md)"),
            Var::real_parameter("k_tilt", |m| &mut m.settings.gains.k_tilt, algorithm::DEFAULT_GAINS.k_tilt)
                .tunable()
                .unit("1/m")
                .describe("Gain on the tilt d, command per m (negative: d > 0 leans towards -p, so drive towards -p)"),
            Var::real_parameter("k_tilt_rate", |m| &mut m.settings.gains.k_tilt_rate, algorithm::DEFAULT_GAINS.k_tilt_rate)
                .tunable()
                .unit("s/m")
                .describe("Gain on the tilt rate d', command per m/s"),
            Var::real_parameter("k_speed", |m| &mut m.settings.gains.k_speed, algorithm::DEFAULT_GAINS.k_speed)
                .tunable()
                .unit("s/m")
                .describe("Gain on the wheel speed v, command per m/s"),
            Var::real_parameter("command_limit", |m| &mut m.settings.gains.command_limit, 127.0)
                .tunable()
                .unit("1")
                .range(0.0, 127.0)
                .describe("Saturation of motor_command to +-command_limit"),
            Var::real_parameter("tilt_offset", |m| &mut m.settings.calibration.tilt_offset, 0.0)
                .tunable()
                .unit("m")
                .range(-0.05, 0.05)
                .describe("Explicit calibration: the raw d read while the robot stands upright, subtracted from d, m"),
            Var::boolean_parameter("auto_calibrate", |m| &mut m.settings.calibration.automatic, false)
                .describe("Measure the tilt offset over the first calibration_samples samples (motor off); only right if the robot starts upright and still"),
            Var::integer_parameter("calibration_samples", |m| &mut m.settings.calibration.samples, 500)
                .range(1.0, 1e6)
                .describe("Samples averaged by the automatic calibration (500 at 1 ms: 0.5 s, about 13 IR updates)"),
            Var::real_parameter("wheel_radius", |m| &mut m.settings.sensors.wheel_radius, WHEEL_RADIUS)
                .unit("m")
                .range(0.001, 1.0)
                .describe("Wheel radius r; must equal the plant's wheel_radius"),
            Var::integer_parameter("encoder_counts_per_rev", |m| &mut m.settings.sensors.encoder_counts_per_rev, ENCODER_COUNTS_PER_REV)
                .range(1.0, 1e6)
                .describe("Encoder ticks per wheel revolution; must equal the plant's encoder_counts_per_rev"),
            Var::real_parameter("ir_sensor_distance", |m| &mut m.settings.sensors.ir_sensor_distance, GP2D120.distance_from_axle)
                .unit("m")
                .range(0.001, 1.0)
                .describe("Horizontal distance a of the IR sensors from the axle (only for tilt_angle); the plant's ir_sensor_distance"),
            Var::real_parameter("ir_curve_k", |m| &mut m.settings.sensors.ir_curve_k, GP2D120.curve_k)
                .unit("V.m")
                .min(1e-6)
                .describe("IR characteristic V = k/d + v0: k; must equal the plant's ir_curve_k"),
            Var::real_parameter("ir_curve_v0", |m| &mut m.settings.sensors.ir_curve_v0, GP2D120.curve_v0)
                .unit("V")
                .range(-5.0, 5.0)
                .describe("IR characteristic V = k/d + v0: v0; must equal the plant's ir_curve_v0"),
            Var::integer_parameter("adc_bits", |m| &mut m.settings.sensors.adc_bits, GP2D120.adc_bits)
                .range(1.0, 24.0)
                .describe("ADC resolution (counts 0..2^bits-1); must equal the plant's adc_bits"),
            Var::real_parameter("adc_reference_voltage", |m| &mut m.settings.sensors.adc_reference_voltage, GP2D120.adc_reference_voltage)
                .unit("V")
                .min(1e-3)
                .describe("ADC full-scale voltage; must equal the plant's adc_reference_voltage"),
            Var::enumeration_parameter("mode", |m| &mut m.settings.mode, &CONTROLLER_MODE, 1)
                .describe("Control law: 1 pd (the paper's, default), 2 pid, 3 lqr (docs/controller.md, Modes)"),
            Var::real_output("tilt_estimate", |m| &mut m.controller.out.tilt_estimate.angle)
                .unit("rad")
                .describe("theta_hat of the selected estimator, which the pid and lqr modes read (ir: atan(d / 2a))")
                .initial_dependencies(&[]),
            Var::real_output("tilt_rate_estimate", |m| &mut m.controller.out.tilt_estimate.rate)
                .unit("rad/s")
                .describe("theta_hat' of the selected estimator, which the pid and lqr modes read (ir: d' through the derivative of atan; complementary: the gyro; kalman: the gyro minus the bias estimate)")
                .initial_dependencies(&[]),
            Var::real_output("position_error_integral", |m| &mut m.controller.out.integrals.position)
                .unit("m.s")
                .describe("pid: the integral of reference_position - p_hat, held while it would wind the saturated command up")
                .initial_dependencies(&[]),
            Var::real_output("tilt_error_integral", |m| &mut m.controller.out.integrals.tilt)
                .unit("rad.s")
                .describe("pid: the integral of 0 - theta_hat, held while it would wind the saturated command up")
                .initial_dependencies(&[]),
            Var::real_parameter("lqr_k_position", |m| &mut m.settings.lqr.k_position, LQR.k_position)
                .tunable()
                .unit("1/m")
                .describe("lqr: K on p_hat - reference_position, command per m (u = -K x)"),
            Var::real_parameter("lqr_k_tilt", |m| &mut m.settings.lqr.k_tilt, LQR.k_tilt)
                .tunable()
                .unit("1/rad")
                .describe("lqr: K on theta_hat, command per rad"),
            Var::real_parameter("lqr_k_speed", |m| &mut m.settings.lqr.k_speed, LQR.k_speed)
                .tunable()
                .unit("s/m")
                .describe("lqr: K on p_hat', command per m/s"),
            Var::real_parameter("lqr_k_tilt_rate", |m| &mut m.settings.lqr.k_tilt_rate, LQR.k_tilt_rate)
                .tunable()
                .unit("s/rad")
                .describe("lqr: K on theta_hat', command per rad/s"),
            Var::real_parameter("pid_kp_position", |m| &mut m.settings.pid.kp_position, PID.kp_position)
                .tunable()
                .unit("1/m")
                .describe("pid: proportional gain on the position error reference_position - p_hat, command per m"),
            Var::real_parameter("pid_ki_position", |m| &mut m.settings.pid.ki_position, PID.ki_position)
                .tunable()
                .unit("1/(m.s)")
                .describe("pid: integral gain on the position error, command per m.s"),
            Var::real_parameter("pid_kd_position", |m| &mut m.settings.pid.kd_position, PID.kd_position)
                .tunable()
                .unit("s/m")
                .describe("pid: derivative gain on the position error (on the measurement, -p_hat'), command per m/s"),
            Var::real_parameter("pid_kp_tilt", |m| &mut m.settings.pid.kp_tilt, PID.kp_tilt)
                .tunable()
                .unit("1/rad")
                .describe("pid: proportional gain on the tilt error 0 - theta_hat, command per rad"),
            Var::real_parameter("pid_ki_tilt", |m| &mut m.settings.pid.ki_tilt, PID.ki_tilt)
                .tunable()
                .unit("1/(rad.s)")
                .describe("pid: integral gain on the tilt error, command per rad.s (0: a constant load needs a constant lean, see docs/controller.md)"),
            Var::real_parameter("pid_kd_tilt", |m| &mut m.settings.pid.kd_tilt, PID.kd_tilt)
                .tunable()
                .unit("s/rad")
                .describe("pid: derivative gain on the tilt error (on the measurement, -theta_hat'), command per rad/s"),
            // Tilt estimators (docs/controller.md, "Tilt estimators"): inputs, outputs, parameters.
            Var::integer_input("gyro", |m| &mut m.readings.inertial.gyro, 0)
                .describe("ADC counts of the rate gyro about the wheel axis (read by the complementary and kalman estimators)"),
            Var::integer_input("accelerometer_x", |m| &mut m.readings.inertial.accelerometer[0], 0)
                .describe("ADC counts of the accelerometer across the body (towards +p when upright)"),
            Var::integer_input("accelerometer_z", |m| &mut m.readings.inertial.accelerometer[1], 0)
                .describe("ADC counts of the accelerometer along the body (axle to top)"),
            Var::real_output("gyro_bias_estimate", |m| &mut m.controller.estimator.bias)
                .unit("rad/s")
                .describe("The gyro bias of the complementary (learned, or from the calibration) and kalman estimators (0 with ir)")
                .initial_dependencies(&[]),
            Var::enumeration_parameter("estimator", |m| &mut m.settings.estimator.kind, &TILT_ESTIMATOR, 1)
                .describe("Tilt estimator: 1 ir (the paper's, default), 2 complementary, 3 kalman (docs/controller.md, Tilt estimators)"),
            Var::enumeration_parameter("tilt_measurement", |m| &mut m.settings.estimator.measurement, &TILT_MEASUREMENT, 1)
                .describe("Angle that corrects the gyro in complementary and kalman: 1 ir (default), 2 accelerometer, 3 both"),
            Var::real_parameter("complementary_time_constant", |m| &mut m.settings.estimator.time_constant, estimator::DEFAULT_TIME_CONSTANT)
                .unit("s")
                .range(1e-4, 100.0)
                .describe("Time constant tau of the complementary filter for the IR angle: gyro above 1/tau, IR angle below"),
            Var::real_parameter("accelerometer_time_constant", |m| &mut m.settings.estimator.accelerometer_time_constant, estimator::DEFAULT_ACCELEROMETER_TIME_CONSTANT)
                .unit("s")
                .range(1e-4, 100.0)
                .describe("Time constant of the complementary filter for the accelerometer's angle: long enough that the loop's own accelerations, which it also reads, average out (docs/controller.md)"),
            Var::real_parameter("gyro_bias_time_constant", |m| &mut m.settings.estimator.bias_time_constant, estimator::DEFAULT_BIAS_TIME_CONSTANT)
                .unit("s")
                .range(0.0, 1e4)
                .describe("Time constant over which the complementary filter learns the gyro bias from its corrections (0: no learning, the bias stays at the calibration's or 0)"),
            Var::real_parameter("accelerometer_motion_std", |m| &mut m.settings.estimator.motion_std, estimator::DEFAULT_MOTION_STD)
                .unit("m/s2")
                .min(0.0)
                .describe("kalman: standard deviation per sample of the motion terms p''*cos(theta) - h*theta'' in the accelerometer's x reading, counted as noise of its angle beside the sensor's own (docs/controller.md)"),
            Var::real_parameter("gyro_bias_prior_std", |m| &mut m.settings.estimator.model.gyro_bias_prior_std, INERTIAL.gyro_bias_prior_std)
                .unit("rad/s")
                .min(0.0)
                .describe("Standard deviation of the gyro bias before the first measurement (kalman): the plant's default offset"),
            Var::real_parameter("gyro_sensitivity", |m| &mut m.settings.estimator.model.gyro_sensitivity, INERTIAL.gyro_sensitivity)
                .unit("V.s/rad")
                .positive()
                .describe("Nominal gyro output per rad/s; the plant's gyro_sensitivity"),
            Var::real_parameter("gyro_zero_rate_voltage", |m| &mut m.settings.estimator.model.gyro_zero_rate_voltage, INERTIAL.gyro_zero_rate_voltage)
                .unit("V")
                .describe("Nominal gyro output at zero rate; the plant's gyro_zero_rate_voltage"),
            Var::real_parameter("gyro_noise_density", |m| &mut m.settings.estimator.model.gyro_noise_density, INERTIAL.gyro_noise_density)
                .unit("rad/s/sqrt(Hz)")
                .min(0.0)
                .describe("Gyro rate noise density, for the kalman process noise; the plant's gyro_noise_density"),
            Var::real_parameter("gyro_bias_walk", |m| &mut m.settings.estimator.model.gyro_bias_walk, INERTIAL.gyro_bias_walk)
                .unit("rad/s/sqrt(s)")
                .min(0.0)
                .describe("Gyro bias random walk, for the kalman process noise; the plant's gyro_bias_walk"),
            Var::real_parameter("accelerometer_sensitivity", |m| &mut m.settings.estimator.model.accelerometer_sensitivity, INERTIAL.accelerometer_sensitivity)
                .unit("V.s2/m")
                .positive()
                .describe("Accelerometer output per m/s2; the plant's accelerometer_sensitivity"),
            Var::real_parameter("accelerometer_zero_g_voltage", |m| &mut m.settings.estimator.model.accelerometer_zero_g_voltage, INERTIAL.accelerometer_zero_g_voltage)
                .unit("V")
                .describe("Accelerometer output at zero specific force; the plant's accelerometer_zero_g_voltage"),
            Var::real_parameter("accelerometer_noise_density", |m| &mut m.settings.estimator.model.accelerometer_noise_density, INERTIAL.accelerometer_noise_density)
                .unit("m/s2/sqrt(Hz)")
                .min(0.0)
                .describe("Accelerometer noise density, for the measurement noise of its angle; the plant's accelerometer_noise_density"),
            Var::real_parameter("ir_noise_std", |m| &mut m.settings.estimator.model.ir_noise_std, INERTIAL.ir_noise_std)
                .unit("V")
                .min(0.0)
                .describe("Noise on each IR output, for the measurement noise of the IR angle; the plant's ir_noise_std"),
            // The IR characteristic, for the counts -> distance inversion (issue 11).
            Var::enumeration_parameter("ir_sensor_type", |m| &mut m.settings.sensors.ir_sensor_type, &IR_SENSOR_TYPE, GP2D120.sensor_type)
                .describe("IR characteristic to invert: gp2d120, the Sharp GP2D120 (ir_curve_k, ir_curve_v0), or line_tracker, the VEX Line Tracker (ir_peak_distance, floor_reflectivity); must equal the plant's"),
            Var::real_parameter("ir_peak_distance", |m| &mut m.settings.sensors.ir_peak_distance, GP2D120.peak_distance)
                .unit("m")
                .positive()
                .describe("Best distance of the Line Tracker (3 mm); must equal the plant's ir_peak_distance"),
            Var::real_parameter("floor_reflectivity", |m| &mut m.settings.sensors.floor_reflectivity, GP2D120.floor_reflectivity)
                .unit("1")
                .range(0.0, 1.0)
                .describe("Reflectivity of the floor the Line Tracker sees; must equal the plant's floor_reflectivity"),
            // The drive the command goes to (docs/controller.md, "The drive at small commands").
            Var::enumeration_parameter("command_linearization", |m| &mut m.settings.linearization.kind, &COMMAND_LINEARIZATION, algorithm::NO_LINEARIZATION)
                .describe("none sends the law's command as it is (default); mc29 sends the command the Motor Controller 29's measured curve needs for the duty u/motor_command_full_scale (the plant's motor_curve = table)"),
            Var::real_parameter("motor_command_full_scale", |m| &mut m.settings.linearization.full_scale, robot_physics::drive::Motor::VEX_393.command_full_scale)
                .unit("1")
                .range(1.0, 127.0)
                .describe("The linear drive's full-scale command the gains were designed for (the plant's motor_command_full_scale, 84): the law's u asks for the duty u/motor_command_full_scale"),
            Var::real_parameter("friction_compensation", |m| &mut m.settings.linearization.friction_duty, 0.0)
                .unit("1")
                .range(0.0, 0.5)
                .describe("Duty (fraction of the battery) added in the command's direction to overcome the gearbox's dead band (VEX 393 with 0.13 N.m of friction: 0.56 V of 7.2, 0.078); 0 turns it off"),
        ]
    }};
}

static VARIABLES: &[Variable<PdController>] = variable_table!(PdController);
static CLOCKED_VARIABLES: &[Variable<Clocked<PdController>>] = variable_table!(Clocked<PdController>);

/// The values of `command_linearization`.
pub static COMMAND_LINEARIZATION: EnumerationType = EnumerationType {
    name: "CommandLinearization",
    items: &[
        ("none", "The law's command goes to the motor controller as it is"),
        (
            "mc29",
            "The law's command u is taken as a linear drive's (duty u/motor_command_full_scale) and sent through the MC29's measured curve inverted, as VEX teams' trueSpeed tables do",
        ),
    ],
};

/// The values of the `estimator` parameter (`estimator::EstimatorKind`).
pub static TILT_ESTIMATOR: EnumerationType = EnumerationType {
    name: "TiltEstimator",
    items: &[
        (
            "ir",
            "The IR angle atan(d / 2a) and its filtered derivative (the paper's)",
        ),
        (
            "complementary",
            "The gyro less a learned bias, integrated, pulled towards each measured angle with its own time constant",
        ),
        (
            "kalman",
            "Kalman filter on angle and gyro bias, covariances from the sensor figures",
        ),
    ],
};

/// The values of the `tilt_measurement` parameter (`estimator::Measurement`).
pub static TILT_MEASUREMENT: EnumerationType = EnumerationType {
    name: "TiltMeasurement",
    items: &[
        ("ir", "The IR angle, at each new IR reading"),
        (
            "accelerometer",
            "The accelerometer's angle atan2(f_x, f_z), at every sample",
        ),
        ("both", "Both"),
    ],
};

/// The estimators' sensor figures: the plant's defaults (`robot-physics`).
const INERTIAL: InertialModel = InertialModel::DEFAULT;

impl Model for PdController {
    const MODEL_IDENTIFIER: &'static str = "PDController";
    const DESCRIPTION: &'static str = "Four-gain PD balancing controller of the IR-sensor self-balancing robot (tilt from 4 IR sensors, position from 2 encoders)";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::from_zero(10.0, 0.001);

    fn variables() -> &'static [Variable<Self>] {
        VARIABLES
    }

    fn initialize(&mut self, start_time: f64) {
        self.start_time = start_time;
        self.samples_done = 0;
        self.controller = Controller::new(&self.settings.calibration);
        self.controller.observe(&self.settings.sensors, &self.readings);
    }

    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepError> {
        // The samples whose grid point lies in (time, time + step], counted from the start.
        let grid = SampleGrid::new(self.start_time, self.settings.sample_period);
        let tolerance = grid
            .tolerance_at(time + step)
            .map_err(|unresolvable| StepError::Error(unresolvable.to_string()))?;
        let last = grid.index_reached(time + step, tolerance).max(0) as u64;
        if last.saturating_sub(self.samples_done) > MAX_SAMPLES_PER_DO_STEP {
            return Err(StepError::Error(format!(
                "a step of {} s from t = {} needs more than {MAX_SAMPLES_PER_DO_STEP} samples \
                 (sample_period = {}): take shorter communication steps",
                format_real(step),
                format_real(time),
                format_real(self.settings.sample_period)
            )));
        }
        self.controller.follow_fixed_offset(&self.settings.calibration);
        while self.samples_done < last {
            self.run_sample(logger);
        }
        Ok(())
    }
}

impl PdController {
    /// The next sample, on the readings set so far.
    fn run_sample(&mut self, logger: &Logger) {
        if self
            .controller
            .sample(&self.settings, &self.readings, self.reference_position)
        {
            let offset = self.controller.out.tilt_offset;
            logger.event(&format!("automatic calibration done: tilt offset {offset:.6} m"));
        }
        self.samples_done += 1;
    }
}

/// FMI 3.0's clocked controller: the same samples, run at the ticks of the input clock
/// `sample` instead of on the grid inside each step.
impl Sampled for PdController {
    const CLOCK_NAME: &'static str = "sample";
    const CLOCK_DESCRIPTION: &'static str = "The controller's sample: ticks every sample_period from start + sample_period; the inputs are read and the outputs computed at each tick";

    fn clocked_variables() -> &'static [Variable<Clocked<Self>>] {
        CLOCKED_VARIABLES
    }

    fn sample_period(&self) -> f64 {
        self.settings.sample_period
    }

    fn sample(&mut self, logger: &Logger) -> Result<(), StepError> {
        self.controller.follow_fixed_offset(&self.settings.calibration);
        self.run_sample(logger);
        Ok(())
    }
}

/// The prose of the FMU's `documentation/index.html`, which the export crate
/// (`controller/fmi2`) hands to the layer with the table.
pub const DOCUMENTATION: &str = r#"<h2>What it does</h2>
<p>The controller of <i>Practical implementation of a self-balancing robot using infrared sensors</i>
(Aubakir, Kappassov, Saudabayev, Shintemirov) in discrete time: the tilt signal
<code>d = mean(front) - mean(back)</code> of the four IR rangefinders (ADC counts converted to metres
through the inverse of <code>V = k/d + v0</code>, then the calibration offset subtracted), the wheel
position <code>x</code> from the two encoders, their derivatives <code>d'</code> and <code>v</code> by the
filtered differentiator <code>y = alpha*y + (1-alpha)*(x_i - x_(i-1))/T</code> (the usual sign; the paper
prints a minus that would negate the derivative), and the command
<code>u = k_position*(reference_position - x) + k_tilt*d + k_tilt_rate*d' + k_speed*v</code>, saturated to
+-command_limit (127).</p>
<h2>Convention and gain signs</h2>
<p>The plant's: theta = 0 upright, theta &gt; 0 leans the body towards -p and lifts the front sensors, so
d &gt; 0 means "leaning backwards"; a positive command drives towards +p. Balancing means driving in the
direction of the lean, so k_tilt and k_tilt_rate are negative; k_position is negative too (to move to a
set point ahead the robot first rolls back so that it leans forward), and k_speed is positive.</p>
<h2>Timing</h2>
<p>Samples fall on the absolute grid start + k*sample_period, k = 1, 2, ... A call
<code>fmi2DoStep(t, h)</code> runs every sample whose grid point lies in (t, t+h] (counted by integer
arithmetic with a tolerance of 1e-6 periods), all with the inputs set before the call; the outputs after
the step are those of the last sample. A step shorter than the period may run no sample (the outputs are
held). The result is therefore independent of how the master chops time. Outputs never depend directly on
the inputs of the same instant (no algebraic loop).</p>
<h2>Calibration</h2>
<p>Either the explicit <code>tilt_offset</code> (the raw d of the upright robot, 0 for ideal mounting), or
<code>auto_calibrate</code>: the mean of the raw d over the first <code>calibration_samples</code> samples,
during which the command is 0. The automatic mode is right only when the robot starts upright and still
(held by hand); started tilted, it would take the tilt for the upright position.</p>
<h2>Parameters shared with the plant</h2>
<p><code>wheel_radius</code>, <code>encoder_counts_per_rev</code>, <code>ir_curve_k</code>,
<code>ir_curve_v0</code>, <code>adc_bits</code>, <code>adc_reference_voltage</code> and (for the
<code>tilt_angle</code> output only) <code>ir_sensor_distance</code> must equal the BalancingRobot
parameters of the same names; change them together, and so must the tilt estimators' sensor figures
(<code>gyro_sensitivity</code>, <code>gyro_zero_rate_voltage</code>, <code>gyro_noise_density</code>,
<code>gyro_bias_walk</code>, <code>accelerometer_sensitivity</code>, <code>accelerometer_zero_g_voltage</code>,
<code>accelerometer_noise_density</code>, <code>ir_noise_std</code>). The gains are derived in docs/controller.md.</p>
<h2>Tilt estimators</h2>
<p><code>estimator</code>: <code>ir</code> (the paper's IR angle and its filtered derivative, default),
<code>complementary</code> (the gyro less a bias learned over <code>gyro_bias_time_constant</code>, integrated,
pulled towards the IR angle with <code>complementary_time_constant</code> and towards the accelerometer's with
<code>accelerometer_time_constant</code>) or <code>kalman</code> (angle and gyro bias, covariances from the
sensor figures, the accelerometer's angle with the variance <code>accelerometer_motion_std</code> of the loop's
own accelerations). <code>tilt_measurement</code> picks the measured angle: the IR angle at each new IR reading,
the accelerometer's atan2(f_x, f_z), or both. With <code>auto_calibrate</code> both fused estimators start from
the gyro's mean rate over the calibration phase as its bias. Connect the plant's <code>gyro</code>,
<code>accelerometer_x</code> and <code>accelerometer_z</code>; plot <code>tilt_estimate</code> against the
plant's <code>theta</code>. With <code>pd</code> and a fused estimator the law reads d = 2a tan(theta_hat) and
d' = 2a theta_hat'/cos^2(theta_hat).</p>"#;

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::instance::Saved;

    /// A controller as the layer makes it (every row at its start), leaning with wheels
    /// that turn, initialized at t = 0.
    fn leaning() -> PdController {
        let mut controller = Saved::<PdController>::fresh().model;
        controller.readings.ir = [850, 850, 1000, 1000];
        controller.readings.encoders = [30, 31];
        controller.initialize(0.0);
        controller
    }

    #[test]
    fn a_tick_of_the_clocked_variant_runs_the_sample_a_step_of_one_period_runs() {
        let logger = Logger::discarding("controller");
        let (mut stepped, mut ticked) = (leaning(), leaning());
        for k in 0..3 {
            let period = stepped.settings.sample_period;
            stepped.do_step(f64::from(k) * period, period, &logger).unwrap();
            Sampled::sample(&mut ticked, &logger).unwrap();
            assert_eq!(stepped.controller, ticked.controller, "sample {k}");
        }
        assert_ne!(ticked.controller.out.command, 0.0);
    }

    #[test]
    fn the_clocked_variant_ticks_at_the_sample_period_on_the_same_table() {
        let mut controller = leaning();
        controller.settings.sample_period = 0.004;
        assert_eq!(Sampled::sample_period(&controller), 0.004);
        let names = |table: &[Variable<Clocked<PdController>>]| table.iter().map(|row| row.name).collect::<Vec<_>>();
        let own: Vec<_> = VARIABLES.iter().map(|row| row.name).collect();
        assert_eq!(names(PdController::clocked_variables()), own);
    }
}
