//! The plant as a Co-Simulation model: parameters, inputs, outputs, the variable table and
//! the solver loop inside a communication step. The equations live in `dynamics`,
//! `drive` and `sensors`.

use crate::events::{DueTimes, EVENT_KINDS, Event, Schedule, StepClock, Timed};
use crate::ir_windows::MeasuringWindow;
use fmi2_export::variables::format_real;
use fmi2_export::{DefaultExperiment, EnumerationType, Logger, Model, StepError, Variable};
use robot_physics::drive::{CURVE_TYPE_ITEMS, CURVE_TYPE_NAME, CommandCurve, CommandLink, Motor, TABLE_CURVE};
use robot_physics::dynamics::{Pendulum, State};
use robot_physics::inertial::{Accelerometer, Gyro, GyroNoise};
use robot_physics::robot::{
    Contact, Drive, ENCODER_COUNTS_PER_REV, Grip, IR_LATENCY, IR_UPDATE_PERIOD, Robot, TIP_OVER_ANGLE, WHEEL_RADIUS,
};
use robot_physics::sensors::{GP2D120_TYPE, IrSensors, Noise, Side, encoder_ticks};
use sample_grid::SampleGrid;
use serde::{Deserialize, Serialize};

/// Everything a user may set before the run starts.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Parameters {
    pub robot: Robot,
    pub ir: IrSensors,
    pub encoder_counts_per_rev: i32,
    /// Per-sensor mounting offsets added to the measured distance (FL, FR, BL, BR), m.
    pub ir_offsets: [f64; 4],
    pub ir_update_period: f64,
    pub noise_seed: i32,
    pub tip_over_angle: f64,
    pub solver_step: f64,
    pub initial: State,
    /// Time from an IR reading's sampling instant to its appearance at the outputs, s.
    pub ir_latency: f64,
    pub ir_timing: IrTiming,
    pub command_link: CommandLink,
    pub inertial: InertialParameters,
}

/// How the IR sensors' readings are timed: [`SNAPSHOT_TIMING`] or [`AVERAGED_TIMING`].
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct IrTiming {
    pub kind: i32,
    /// Half-width of the uniform spread of each sensor's measuring period, s.
    pub period_spread: f64,
    /// Time from the end of a measuring window to its reading at the output, s.
    pub output_delay: f64,
}

/// `IrTiming::kind`: the four sensors read the state at the same instants and show it
/// `ir_latency` later (the paper's idealisation, the default).
pub const SNAPSHOT_TIMING: i32 = 1;
/// `IrTiming::kind`: each sensor averages over its own window ([`crate::ir_windows`]).
pub const AVERAGED_TIMING: i32 = 2;

/// The values of `ir_timing`.
pub static IR_TIMING_TYPE: EnumerationType = EnumerationType {
    name: "IrTiming",
    items: &[
        (
            "snapshot",
            "all four sensors read the state at the instants k*ir_update_period and show it ir_latency later (the paper's idealisation, the default)",
        ),
        (
            "averaged",
            "each sensor averages the distance over its own measuring window (period ir_update_period +- ir_period_spread, drawn per run, random phase) and shows the mean ir_output_delay after the window ends (the GP2D120's data sheet)",
        ),
    ],
};

/// The GP2D120's measuring period is 38.3 ± 9.6 ms, its output delay at most 5 ms.
const GP2D120_PERIOD_SPREAD: f64 = 0.0096;
const GP2D120_OUTPUT_DELAY: f64 = 0.005;

/// The gyro and the accelerometer, and how often they are read.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct InertialParameters {
    pub gyro: Gyro,
    pub accelerometer: Accelerometer,
    /// Time between readings of both, held in between; 0 reads at every solver step, s.
    pub update_period: f64,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Inputs {
    pub motor_command: f64,
    pub external_force: f64,
    pub disturbance_force: f64,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct RobotOutputs {
    /// ADC counts of the sensors, in the order FL, FR, BL, BR.
    pub ir: [i32; 4],
    pub encoder_left: i32,
    pub encoder_right: i32,
    pub state: State,
    pub fallen: bool,
    pub motor_voltage: f64,
    pub drive_force: f64,
    /// ADC counts of the gyro.
    pub gyro: i32,
    /// ADC counts of the accelerometer's x and z axes.
    pub accelerometer: [i32; 2],
    /// The gyro's true bias at its last reading, rad/s.
    pub gyro_bias: f64,
}

/// The solver's own bookkeeping; saved with the FMU state like everything else.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Internal {
    state: State,
    /// Backlash gap position, motor side minus wheel side, rad.
    gap: f64,
    /// The gearbox friction's state in the last solver step.
    grip: Grip,
    noise: Noise,
    start_time: f64,
    /// Index of the next sensor sample; sample k is taken at start_time + k·period.
    next_sample: u64,
    /// Wheel angle relative to the body at the start: encoders count from zero.
    wheel_angle0: f64,
    inertial: InertialInternal,
    /// Readings taken but not yet at the outputs: sample k in slot k mod len (a ring sized
    /// at initialization for the most readings `ir_latency` can keep in flight).
    pending: Vec<[i32; 4]>,
    /// Index of the next sample to appear at the outputs, at its sampling time + `ir_latency`.
    next_publication: u64,
    /// Each IR sensor's measuring windows (`ir_timing` = averaged; empty otherwise).
    windows: Vec<MeasuringWindow>,
    /// The command the motor controller holds, and the index of its next refresh.
    held_command: f64,
    next_refresh: u64,
    /// What follows from the values above and the parameters, kept to save work; not part
    /// of the FMU state (a restored state works it out again).
    #[serde(skip)]
    cache: Cache,
}

/// Values the solver loop would otherwise work out again and again, each from the FMU
/// state alone, so that dropping them changes no result.
#[derive(Clone, Debug, Default)]
struct Cache {
    /// The time of each kind's next event.
    schedule: Schedule,
    /// The inertial sensors' noise figures at their period.
    inertial_noise: Option<InertialNoise>,
    /// The slope the last inertial reading computed, which the next solver step starts
    /// from when state and drive are still the same.
    slope: Option<Slope>,
}

/// The per-reading noise figures of the gyro and the accelerometer.
#[derive(Clone, Copy, Debug)]
struct InertialNoise {
    gyro: GyroNoise,
    accelerometer_std: f64,
}

/// `Robot::derivative` at one state and drive.
#[derive(Clone, Copy, Debug)]
struct Slope {
    state: State,
    drive: Drive,
    derivative: (State, f64, f64),
}

/// Whether two drives are the same, bit for bit (so that a cached slope is exactly the one
/// the derivative would give).
fn same_drive(one: &Drive, other: &Drive) -> bool {
    let numbers = |drive: &Drive| {
        let direction = match drive.grip {
            Grip::Slip(direction) => direction,
            Grip::Stick => f64::NAN,
        };
        [
            drive.supply.voltage,
            drive.supply.resistance,
            drive.external_force,
            drive.push,
            direction,
        ]
    };
    one.engaged == other.engaged
        && numbers(one)
            .iter()
            .zip(numbers(other))
            .all(|(a, b)| a.to_bits() == b.to_bits())
}

fn same_state(one: &State, other: &State) -> bool {
    one.as_array()
        .iter()
        .zip(other.as_array())
        .all(|(a, b)| a.to_bits() == b.to_bits())
}

/// The inertial sensors' own noise stream, the gyro's wandering bias and their sample index.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct InertialInternal {
    noise: Noise,
    gyro_bias: f64,
    /// Index of the next reading; reading k is taken at start_time + k·update_period.
    next_sample: u64,
}

/// The noise stream of the inertial sensors, apart from the IR sensors' stream 0, so that
/// adding them left the IR noise (and the results of earlier runs) unchanged.
const INERTIAL_NOISE_STREAM: u32 = 1;
/// The stream the IR sensors' periods and phases are drawn from (`ir_timing` = averaged).
const IR_TIMING_STREAM: u32 = 2;

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct BalancingRobot {
    pub parameters: Parameters,
    pub inputs: Inputs,
    pub outputs: RobotOutputs,
    internal: Internal,
}

/// Where each IR sensor looks from, in the order FL, FR, BL, BR of the outputs.
const SENSOR_SIDES: [Side; 4] = [Side::Front, Side::Front, Side::Back, Side::Back];

/// The variable table: names, value references (positions), causality, units, starts.
/// Sources of the defaults: pendulum, the inverted-pendulum tutorial values quoted in the
/// seed summary; motors, the VEX 393 (7.2 V, 1.67 N·m stall, 4.8 A, 100 rpm free); wheels,
/// the 4-inch VEX wheel; encoders, VEX 276-2156 on the Cortex (360 ticks/rev); IR, a Sharp
/// GP2D120 (fit d[cm] = 10.38/(V − 0.055), a reading every 38 ms); ADC, the Cortex's 12 bits
/// over 5 V.
type Var = Variable<BalancingRobot>;
const TUTORIAL: Pendulum = Pendulum::TUTORIAL;
const VEX: Motor = Motor::VEX_393;
const GP2D120: IrSensors = IrSensors::GP2D120;
const CORTEX: CommandLink = CommandLink::CORTEX_PORTS_2_TO_9;

/// The values of `motor_curve` (`robot-physics` lists the items).
pub static MOTOR_CURVE_TYPE: EnumerationType = EnumerationType {
    name: CURVE_TYPE_NAME,
    items: CURVE_TYPE_ITEMS,
};
const MC29: CommandCurve = CommandCurve::MC29_MEASURED;

/// The values of `ir_sensor_type`, as the controller has them (`robot-physics` lists the items).
pub static IR_SENSOR_TYPE: EnumerationType = EnumerationType {
    name: robot_physics::sensors::SENSOR_TYPE_NAME,
    items: robot_physics::sensors::SENSOR_TYPE_ITEMS,
};

/// The IR output of the sensor `$index` (FL, FR, BL, BR), `ir_$side`.
macro_rules! ir_output {
    ($side:literal, $index:literal, $Side:literal) => {
        Var::integer_output(concat!("ir_", $side), |m| &mut m.outputs.ir[$index])
            .describe(concat!($Side, " IR rangefinder, ADC counts"))
            .initial_dependencies(&IR_DEPENDENCIES[$index])
    };
}

/// The mounting offset of the IR sensor `$index` (FL, FR, BL, BR), `ir_offset_$side`.
macro_rules! ir_offset {
    ($side:literal, $index:literal, $words:literal) => {
        Var::real_parameter(
            concat!("ir_offset_", $side),
            |m| &mut m.parameters.ir_offsets[$index],
            0.0,
        )
        .unit("m")
        .range(-0.05, 0.05)
        .describe(concat!("Mounting offset added to the ", $words, " sensor's distance"))
    };
}

/// Breakpoint `$number` (at `$index`) of the motor_curve table: its `command` or its `duty`.
macro_rules! breakpoint {
    (command $number:literal, $index:literal) => {
        breakpoint!(
            commands,
            "motor_curve_command_",
            127.0,
            $number,
            $index,
            concat!(
                "Command of breakpoint ",
                $number,
                " of the motor_curve table (default: the MC29 as VEX users measured it)"
            )
        )
    };
    (duty $number:literal, $index:literal) => {
        breakpoint!(
            duties,
            "motor_curve_duty_",
            1.0,
            $number,
            $index,
            concat!(
                "Duty cycle (fraction of the battery) at breakpoint ",
                $number,
                " of the motor_curve table"
            )
        )
    };
    ($field:ident, $name:literal, $max:literal, $number:literal, $index:literal, $description:expr) => {
        Var::real_parameter(
            concat!($name, $number),
            |m| &mut m.parameters.robot.motor.curve.$field[$index],
            MC29.$field[$index],
        )
        .unit("1")
        .range(0.0, $max)
        .describe($description)
    };
}

static VARIABLES: &[Var] = &[
    // Inputs.
    Var::real_input("motor_command", |m| &mut m.inputs.motor_command, 0.0)
        .unit("1")
        .describe("Motor controller command for both wheels, -127..127 as on the VEX motor controller (clipped)"),
    Var::real_input("external_force", |m| &mut m.inputs.external_force, 0.0)
        .unit("N")
        .describe("Horizontal force on the base, the paper's input u = F (adds to the motors' force)"),
    Var::real_input("disturbance_force", |m| &mut m.inputs.disturbance_force, 0.0)
        .unit("N")
        .describe("Horizontal push at the body's centre of mass, positive towards +p"),
    // Sensor outputs.
    ir_output!("front_left", 0, "Front left"),
    ir_output!("front_right", 1, "Front right"),
    ir_output!("back_left", 2, "Back left"),
    ir_output!("back_right", 3, "Back right"),
    Var::integer_output("encoder_left", |m| &mut m.outputs.encoder_left)
        .describe("Left wheel encoder ticks since the start, positive driving towards +p")
        .initial_dependencies(&[]),
    Var::integer_output("encoder_right", |m| &mut m.outputs.encoder_right)
        .describe("Right wheel encoder ticks since the start, positive driving towards +p")
        .initial_dependencies(&[]),
    // True state, for plots and checks.
    Var::real_output("p", |m| &mut m.outputs.state.p)
        .unit("m")
        .describe("Position of the axle")
        .initial_dependencies(&["p0"]),
    Var::real_output("theta", |m| &mut m.outputs.state.theta)
        .unit("rad")
        .describe("Tilt of the body from upright; positive leans the body towards -p")
        .initial_dependencies(&["theta0"]),
    Var::real_output("p_dot", |m| &mut m.outputs.state.p_dot)
        .unit("m/s")
        .describe("Velocity of the axle")
        .initial_dependencies(&["p_dot0"]),
    Var::real_output("theta_dot", |m| &mut m.outputs.state.theta_dot)
        .unit("rad/s")
        .describe("Tilt rate")
        .initial_dependencies(&["theta_dot0"]),
    Var::boolean_output("fallen", |m| &mut m.outputs.fallen)
        .describe("True once |theta| reached tip_over_angle: the body lies on the floor and the state is frozen")
        .initial_dependencies(&[]),
    Var::real_output("motor_voltage", |m| &mut m.outputs.motor_voltage)
        .unit("V")
        .describe("Voltage the motor controller applies to each motor")
        .initial_dependencies(MOTOR_VOLTAGE_DEPENDENCIES),
    Var::real_output("drive_force", |m| &mut m.outputs.drive_force)
        .unit("N")
        .describe("Horizontal force of both motors on the base, at the start of the last solver step")
        .initial_dependencies(&[]),
    // Pendulum (the paper's names).
    Var::real_parameter("M", |m| &mut m.parameters.robot.pendulum.base_mass, TUTORIAL.base_mass)
        .unit("kg")
        .positive()
        .describe("Mass of the base: cart, wheels, motors (tutorial value)"),
    Var::real_parameter("m", |m| &mut m.parameters.robot.pendulum.body_mass, TUTORIAL.body_mass)
        .unit("kg")
        .positive()
        .describe("Mass of the balanced body (tutorial value)"),
    Var::real_parameter("J", |m| &mut m.parameters.robot.pendulum.inertia, TUTORIAL.inertia)
        .unit("kg.m2")
        .min(0.0)
        .describe("Moment of inertia of the body about its centre of mass (tutorial value)"),
    Var::real_parameter("l", |m| &mut m.parameters.robot.pendulum.length, TUTORIAL.length)
        .unit("m")
        .positive()
        .describe("Distance from the axle to the body's centre of mass (tutorial value)"),
    Var::real_parameter("b", |m| &mut m.parameters.robot.pendulum.friction, TUTORIAL.friction)
        .unit("N.s/m")
        .min(0.0)
        .describe("Viscous friction of the base on the floor (tutorial value)"),
    Var::real_parameter("g", |m| &mut m.parameters.robot.pendulum.gravity, TUTORIAL.gravity)
        .unit("m/s2")
        .min(0.0)
        .describe("Gravitational acceleration (tutorial value)"),
    // Initial state and simulation settings.
    Var::real_parameter("theta0", |m| &mut m.parameters.initial.theta, 0.0)
        .unit("rad")
        .describe("Initial tilt"),
    Var::real_parameter("p0", |m| &mut m.parameters.initial.p, 0.0)
        .unit("m")
        .describe("Initial position"),
    Var::real_parameter("p_dot0", |m| &mut m.parameters.initial.p_dot, 0.0)
        .unit("m/s")
        .describe("Initial velocity"),
    Var::real_parameter("theta_dot0", |m| &mut m.parameters.initial.theta_dot, 0.0)
        .unit("rad/s")
        .describe("Initial tilt rate"),
    Var::real_parameter("tip_over_angle", |m| &mut m.parameters.tip_over_angle, TIP_OVER_ANGLE)
        .unit("rad")
        .positive()
        .describe("|theta| at which the frame's bottom corner touches the floor and the robot has fallen (default frame: 1.587); above pi it never falls"),
    Var::real_parameter("solver_step", |m| &mut m.parameters.solver_step, 0.001)
        .unit("s")
        .range(1e-6, 0.01)
        .describe("Largest internal RK4 step; steps lie on the grid start + k*solver_step"),
    // Drive.
    Var::boolean_parameter("motor_enabled", |m| &mut m.parameters.robot.motor_enabled, true)
        .describe("False: motors off, wheels free, only external_force drives the base"),
    Var::real_parameter("wheel_radius", |m| &mut m.parameters.robot.wheel_radius, WHEEL_RADIUS)
        .unit("m")
        .positive()
        .describe("Wheel radius (4-inch VEX wheel)"),
    Var::real_parameter(
        "battery_voltage",
        |m| &mut m.parameters.robot.motor.battery_voltage,
        VEX.battery_voltage,
    )
    .unit("V")
    .range(0.0, 12.0)
    .describe("Open-circuit battery voltage (VEX 7.2 V NiMH pack: 6.5 V flat to 8.4 V fresh off the charger)"),
    Var::real_parameter(
        "motor_command_full_scale",
        |m| &mut m.parameters.robot.motor.command_full_scale,
        VEX.command_full_scale,
    )
    .unit("1")
    .range(1.0, 127.0)
    .describe("Command at which the VEX motor controller reaches full voltage (its output flattens above about 84)"),
    Var::real_parameter(
        "motor_resistance",
        |m| &mut m.parameters.robot.motor.resistance,
        VEX.resistance,
    )
    .unit("Ohm")
    .min(0.0)
    .describe("Winding resistance (VEX 393)"),
    Var::real_parameter(
        "motor_torque_constant",
        |m| &mut m.parameters.robot.motor.torque_constant,
        VEX.torque_constant,
    )
    .unit("N.m/A")
    .min(0.0)
    .describe("Torque per ampere at the gearbox output (VEX 393: 1.67 N.m / 4.8 A)"),
    Var::real_parameter(
        "motor_back_emf_constant",
        |m| &mut m.parameters.robot.motor.back_emf_constant,
        VEX.back_emf_constant,
    )
    .unit("V.s/rad")
    .min(0.0)
    .describe("Back-EMF per rad/s at the gearbox output (VEX 393: 7.2 V at 100 rpm free speed)"),
    Var::real_parameter("backlash", |m| &mut m.parameters.robot.motor.backlash, VEX.backlash)
        .unit("rad")
        .range(0.0, 1.0)
        .describe("Total gear play between motor and wheel (assumed: no figure published for the 393); 0 turns backlash off"),
    // Encoders.
    Var::integer_parameter(
        "encoder_counts_per_rev",
        |m| &mut m.parameters.encoder_counts_per_rev,
        ENCODER_COUNTS_PER_REV,
    )
    .range(1.0, 100000.0)
    .describe("Encoder ticks per wheel revolution (VEX 276-2156: 360 on the Cortex, 90 on the PIC)"),
    // IR sensors.
    Var::real_parameter(
        "ir_sensor_distance",
        |m| &mut m.parameters.ir.distance_from_axle,
        GP2D120.distance_from_axle,
    )
    .unit("m")
    .min(0.0)
    .describe("Horizontal distance a of each IR sensor ahead of (front) or behind (back) the axle"),
    Var::real_parameter("ir_sensor_height", |m| &mut m.parameters.ir.height, GP2D120.height)
        .unit("m")
        .min(0.0)
        .describe("Height h of the IR sensors above the floor with the body upright"),
    Var::real_parameter("ir_curve_k", |m| &mut m.parameters.ir.curve_k, GP2D120.curve_k)
        .unit("V.m")
        .min(0.0)
        .describe("IR characteristic V = ir_curve_k/d + ir_curve_v0 (GP2D120: 10.38 V.cm)"),
    Var::real_parameter("ir_curve_v0", |m| &mut m.parameters.ir.curve_v0, GP2D120.curve_v0)
        .unit("V")
        .describe("IR characteristic offset voltage (GP2D120: 0.055 V)"),
    Var::real_parameter(
        "ir_peak_distance",
        |m| &mut m.parameters.ir.peak_distance,
        GP2D120.peak_distance,
    )
    .unit("m")
    .positive()
    .describe("Distance of the IR output's maximum; closer objects read lower again (GP2D120: 4 cm)"),
    Var::real_parameter("ir_noise_std", |m| &mut m.parameters.ir.noise_std, GP2D120.noise_std)
        .unit("V")
        .min(0.0)
        .describe("Standard deviation of the Gaussian noise on each IR output voltage"),
    Var::real_parameter(
        "ir_update_period",
        |m| &mut m.parameters.ir_update_period,
        IR_UPDATE_PERIOD,
    )
    .unit("s")
    .min(0.0)
    .describe("Time between IR readings, held in between (GP2D120: 38 ms); 0 reads at every solver step"),
    Var::integer_parameter("noise_seed", |m| &mut m.parameters.noise_seed, 1)
        .describe("Seed of the sensor noise: the same seed gives the same run"),
    Var::integer_parameter("adc_bits", |m| &mut m.parameters.ir.adc_bits, GP2D120.adc_bits)
        .range(1.0, 24.0)
        .describe("ADC resolution (VEX Cortex: 12 bits, PIC: 10 bits)"),
    Var::real_parameter(
        "adc_reference_voltage",
        |m| &mut m.parameters.ir.adc_reference_voltage,
        GP2D120.adc_reference_voltage,
    )
    .unit("V")
    .positive()
    .describe("ADC full-scale voltage"),
    ir_offset!("front_left", 0, "front left"),
    ir_offset!("front_right", 1, "front right"),
    ir_offset!("back_left", 2, "back left"),
    ir_offset!("back_right", 3, "back right"),
    // Inertial sensors (docs/plant.md, "Inertial sensors"): outputs, then parameters.
    Var::integer_output("gyro", |m| &mut m.outputs.gyro)
        .describe("Rate gyro about the wheel axis, ADC counts (VEX Yaw Rate Gyro: zero rate near 1856, +1.36 counts per deg/s of theta_dot)")
        .initial_dependencies(GYRO_DEPENDENCIES),
    Var::integer_output("accelerometer_x", |m| &mut m.outputs.accelerometer[0])
        .describe("Accelerometer, specific force across the body (towards +p when upright), ADC counts; at rest g*sin(theta)")
        .initial_dependencies(ACCELEROMETER_X_DEPENDENCIES),
    Var::integer_output("accelerometer_z", |m| &mut m.outputs.accelerometer[1])
        .describe("Accelerometer, specific force along the body (axle to top), ADC counts; at rest g*cos(theta)")
        .initial_dependencies(ACCELEROMETER_Z_DEPENDENCIES),
    Var::real_output("gyro_bias", |m| &mut m.outputs.gyro_bias)
        .unit("rad/s")
        .describe("The gyro's true bias at its last reading (gyro_bias0 plus the random walk), for checking estimators")
        .initial_dependencies(&["gyro_bias0"]),
    Var::real_parameter("inertial_update_period", |m| &mut m.parameters.inertial.update_period, INERTIAL_UPDATE_PERIOD)
        .unit("s")
        .min(0.0)
        .describe("Time between readings of the gyro and the accelerometer, held in between (1 ms, the controller's period); 0 reads at every solver step"),
    Var::real_parameter("gyro_scale", |m| &mut m.parameters.inertial.gyro.scale, GYRO.scale)
        .unit("1")
        .range(0.0, 2.0)
        .describe("Actual over nominal gyro sensitivity (1: the data sheet's)"),
    Var::real_parameter("gyro_bias0", |m| &mut m.parameters.inertial.gyro.initial_bias, GYRO.initial_bias)
        .unit("rad/s")
        .range(-1.0, 1.0)
        .describe("Gyro zero-rate offset at the start (an estimate: 0.5 deg/s)"),
    Var::real_parameter("gyro_bias_walk", |m| &mut m.parameters.inertial.gyro.bias_walk, GYRO.bias_walk)
        .unit("rad/s/sqrt(s)")
        .min(0.0)
        .describe("Random walk of the gyro bias (an estimate: 0.01 deg/s per sqrt(s)); 0 holds the bias"),
    Var::real_parameter("gyro_noise_density", |m| &mut m.parameters.inertial.gyro.noise_density, GYRO.noise_density)
        .unit("rad/s/sqrt(Hz)")
        .min(0.0)
        .describe("Rate noise density (LY3100ALH: 0.016 deg/s/sqrt(Hz)); per reading density*sqrt(1/(2*period))"),
    Var::real_parameter("gyro_full_scale", |m| &mut m.parameters.inertial.gyro.full_scale, GYRO.full_scale)
        .unit("rad/s")
        .positive()
        .describe("Rate at which the gyro saturates (LY3100ALH: 1000 deg/s)"),
    Var::real_parameter("gyro_sensitivity", |m| &mut m.parameters.inertial.gyro.sensitivity, GYRO.sensitivity)
        .unit("V.s/rad")
        .positive()
        .describe("Nominal gyro output per rad/s (LY3100ALH 1.1 mV/(deg/s), amplified 1.511 times on the VEX board)"),
    Var::real_parameter("gyro_zero_rate_voltage", |m| &mut m.parameters.inertial.gyro.zero_rate_voltage, GYRO.zero_rate_voltage)
        .unit("V")
        .describe("Nominal gyro output at zero rate (1.5 V amplified 1.511 times)"),
    Var::real_parameter("accelerometer_height", |m| &mut m.parameters.inertial.accelerometer.height, ACCELEROMETER.height)
        .unit("m")
        .min(0.0)
        .describe("Distance of the accelerometer from the axle along the body (an estimate)"),
    Var::real_parameter("accelerometer_noise_density", |m| &mut m.parameters.inertial.accelerometer.noise_density, ACCELEROMETER.noise_density)
        .unit("m/s2/sqrt(Hz)")
        .min(0.0)
        .describe("Noise density on each axis (LIS344ALH: 50 ug/sqrt(Hz)); per reading density*sqrt(1/(2*period))"),
    Var::real_parameter("accelerometer_full_scale", |m| &mut m.parameters.inertial.accelerometer.full_scale, ACCELEROMETER.full_scale)
        .unit("m/s2")
        .positive()
        .describe("Specific force at which each axis saturates (the +-2 g jumper setting)"),
    Var::real_parameter("accelerometer_sensitivity", |m| &mut m.parameters.inertial.accelerometer.sensitivity, ACCELEROMETER.sensitivity)
        .unit("V.s2/m")
        .positive()
        .describe("Output per m/s2 on each axis (1 V/g on the 0..5 V output at +-2 g, an estimate)"),
    Var::real_parameter("accelerometer_zero_g_voltage", |m| &mut m.parameters.inertial.accelerometer.zero_g_voltage, ACCELEROMETER.zero_g_voltage)
        .unit("V")
        .describe("Output at zero specific force on each axis (mid-supply, 2.5 V)"),
    // The paper's hardware timing: IR latency, RobotC's integer command, the Cortex's refresh.
    Var::real_parameter("ir_latency", |m| &mut m.parameters.ir_latency, IR_LATENCY)
        .unit("s")
        .range(0.0, 0.5)
        .describe("Time from an IR reading's measurement to its appearance at the outputs (GP2D120: one 38 ms measurement); 0 outputs it at once"),
    Var::boolean_parameter("motor_command_integer", |m| &mut m.parameters.command_link.integer, CORTEX.integer)
        .describe("Truncate motor_command towards zero, as RobotC's integer motor[port] = value does; false passes it unchanged"),
    Var::real_parameter(
        "motor_update_period",
        |m| &mut m.parameters.command_link.update_period,
        CORTEX.update_period,
    )
    .unit("s")
    .range(0.0, 1.0)
    .describe("Time between refreshes of the motor controller's command (VEX Cortex ports 2-9: about 20 ms); 0 follows motor_command at every solver step"),
    Var::enumeration_parameter("ir_sensor_type", |m| &mut m.parameters.ir.sensor_type, &IR_SENSOR_TYPE, GP2D120.sensor_type)
        .describe("IR characteristic: gp2d120, the Sharp GP2D120 rangefinder (default), or line_tracker, the VEX Line Tracker (reflectance: distance and floor_reflectivity; set ir_peak_distance to its best distance, 3 mm)"),
    Var::real_parameter(
        "floor_reflectivity",
        |m| &mut m.parameters.ir.floor_reflectivity,
        GP2D120.floor_reflectivity,
    )
    .unit("1")
    .range(0.0, 1.0)
    .describe("Reflectivity of the floor (0.9: the data sheets' white card); the Line Tracker's reading depends on it"),
    // The drive at small commands (docs/plant.md, "The drive at small commands"): the
    // paper's idealisation by default, each effect a parameter.
    Var::real_parameter("battery_resistance", |m| &mut m.parameters.robot.motor.battery_resistance, VEX.battery_resistance)
        .unit("Ohm")
        .range(0.0, 10.0)
        .describe("Internal resistance of the battery and its wiring, shared by both motors: the voltage sags with the current (0: an ideal source; a VEX 7.2 V pack, about 0.2, an estimate)"),
    Var::boolean_parameter("motor_coast", |m| &mut m.parameters.robot.motor.coast, VEX.coast)
        .describe("At command 0 the motor controller leaves the motors open (coast); false shorts them (brake, the default assumption)"),
    Var::real_parameter("motor_friction_torque", |m| &mut m.parameters.robot.motor.friction_torque, VEX.friction_torque)
        .unit("N.m")
        .range(0.0, 2.0)
        .describe("Coulomb friction of motor and gearbox at the output shaft, per motor; the gear sticks while it can hold (VEX 393: about 0.13 from its 0.37 A free current); 0 turns friction off"),
    Var::real_parameter("motor_viscous_friction", |m| &mut m.parameters.robot.motor.viscous_friction, VEX.viscous_friction)
        .unit("N.m.s/rad")
        .range(0.0, 1.0)
        .describe("Viscous friction of motor and gearbox at the output shaft, per motor"),
    Var::real_parameter("motor_rotor_inertia", |m| &mut m.parameters.robot.motor.rotor_inertia, VEX.rotor_inertia)
        .unit("kg.m2")
        .range(0.0, 1.0)
        .describe("Rotor inertia reflected through the gears to the output shaft, per motor, turning with the wheel while the teeth are in contact (VEX 393: about 6.5e-4, an estimate); 0 leaves it out"),
    Var::enumeration_parameter("motor_curve", |m| &mut m.parameters.robot.motor.curve.kind, &MOTOR_CURVE_TYPE, VEX.curve.kind)
        .describe("Motor controller command to duty cycle: linear (default, flat above motor_command_full_scale) or table (the motor_curve_command_k, motor_curve_duty_k breakpoints; default the MC29 as measured)"),
    breakpoint!(command 1, 0),
    breakpoint!(duty 1, 0),
    breakpoint!(command 2, 1),
    breakpoint!(duty 2, 1),
    breakpoint!(command 3, 2),
    breakpoint!(duty 3, 2),
    breakpoint!(command 4, 3),
    breakpoint!(duty 4, 3),
    breakpoint!(command 5, 4),
    breakpoint!(duty 5, 4),
    breakpoint!(command 6, 5),
    breakpoint!(duty 6, 5),
    breakpoint!(command 7, 6),
    breakpoint!(duty 7, 6),
    breakpoint!(command 8, 7),
    breakpoint!(duty 8, 7),
    // The GP2D120's own timing (docs/plant.md, "IR timing").
    Var::enumeration_parameter("ir_timing", |m| &mut m.parameters.ir_timing.kind, &IR_TIMING_TYPE, SNAPSHOT_TIMING)
        .describe("How the IR readings are timed: snapshot (the paper's idealisation, the default: one instant for all four, shown ir_latency later) or averaged (each sensor's own window, its mean shown ir_output_delay after it)"),
    Var::real_parameter("ir_period_spread", |m| &mut m.parameters.ir_timing.period_spread, GP2D120_PERIOD_SPREAD)
        .unit("s")
        .range(0.0, 0.02)
        .describe("ir_timing = averaged: each sensor's period is drawn once per run, uniformly in ir_update_period +- this (GP2D120: 38.3 +- 9.6 ms); 0 gives every sensor ir_update_period"),
    Var::real_parameter("ir_output_delay", |m| &mut m.parameters.ir_timing.output_delay, GP2D120_OUTPUT_DELAY)
        .unit("s")
        .range(0.0, 0.02)
        .describe("ir_timing = averaged: time from the end of a measuring window to its reading at the output (GP2D120: at most 5 ms)"),
];

/// What each IR reading at the start depends on, in the order FL, FR, BL, BR of the
/// outputs: the same thirteen names and the sensor's own mounting offset.
static IR_DEPENDENCIES: [[&str; 14]; 4] = [
    ir_dependencies("ir_offset_front_left"),
    ir_dependencies("ir_offset_front_right"),
    ir_dependencies("ir_offset_back_left"),
    ir_dependencies("ir_offset_back_right"),
];

const fn ir_dependencies(offset: &'static str) -> [&'static str; 14] {
    [
        "theta0",
        "wheel_radius",
        "ir_sensor_distance",
        "ir_sensor_height",
        "ir_curve_k",
        "ir_curve_v0",
        "ir_peak_distance",
        "ir_noise_std",
        "noise_seed",
        "adc_bits",
        "adc_reference_voltage",
        "ir_sensor_type",
        "floor_reflectivity",
        offset,
    ]
}

/// What the motor voltage at the start depends on: the command through the curve, and
/// through the battery's sag the motor's current at the initial wheel speed (observed by
/// perturbation, `fmi2-testing/tests/dependencies.rs`).
const MOTOR_VOLTAGE_DEPENDENCIES: &[&str] = &[
    "motor_command",
    "battery_voltage",
    "motor_command_full_scale",
    "motor_command_integer",
    "battery_resistance",
    "motor_resistance",
    "motor_back_emf_constant",
    "wheel_radius",
    "p_dot0",
    "theta_dot0",
    "motor_curve",
    "motor_curve_command_1",
    "motor_curve_duty_1",
    "motor_curve_command_2",
    "motor_curve_duty_2",
    "motor_curve_command_3",
    "motor_curve_duty_3",
    "motor_curve_command_4",
    "motor_curve_duty_4",
    "motor_curve_command_5",
    "motor_curve_duty_5",
    "motor_curve_command_6",
    "motor_curve_duty_6",
    "motor_curve_command_7",
    "motor_curve_duty_7",
    "motor_curve_command_8",
    "motor_curve_duty_8",
];

/// What the gyro reads at the start depends on (observed by perturbation,
/// `fmi2-testing/tests/dependencies.rs`: saturation does not show at the probed rates).
const GYRO_DEPENDENCIES: &[&str] = &[
    "theta_dot0",
    "noise_seed",
    "adc_bits",
    "adc_reference_voltage",
    "inertial_update_period",
    "gyro_scale",
    "gyro_bias0",
    "gyro_noise_density",
    "gyro_sensitivity",
    "gyro_zero_rate_voltage",
];

/// What the accelerometer's x axis reads at the start depends on: the accelerations, so the
/// pendulum and the forces on it. With the default backlash the gears start in the
/// middle of their play, so the motor does not act yet; the centripetal part of p̈ is below one ADC count.
const ACCELEROMETER_X_DEPENDENCIES: &[&str] = &[
    "external_force",
    "disturbance_force",
    "M",
    "m",
    "J",
    "l",
    "b",
    "g",
    "theta0",
    "p_dot0",
    "noise_seed",
    "adc_bits",
    "adc_reference_voltage",
    "inertial_update_period",
    "accelerometer_height",
    "accelerometer_noise_density",
    "accelerometer_sensitivity",
    "accelerometer_zero_g_voltage",
];

/// The z axis: the same, and the centripetal term h·θ̇².
const ACCELEROMETER_Z_DEPENDENCIES: &[&str] = &[
    "external_force",
    "disturbance_force",
    "M",
    "m",
    "J",
    "l",
    "b",
    "g",
    "theta0",
    "p_dot0",
    "theta_dot0",
    "noise_seed",
    "adc_bits",
    "adc_reference_voltage",
    "inertial_update_period",
    "accelerometer_height",
    "accelerometer_noise_density",
    "accelerometer_sensitivity",
    "accelerometer_zero_g_voltage",
];

const GYRO: Gyro = Gyro::VEX_LY3100ALH;
const ACCELEROMETER: Accelerometer = Accelerometer::VEX_LIS344ALH;
/// The gyro and accelerometer are read with the controller's 1 ms loop.
const INERTIAL_UPDATE_PERIOD: f64 = 0.001;

/// The most solver steps, or readings or refreshes of one kind, one `fmi2DoStep` may take:
/// more would keep the caller waiting for minutes (tiny periods, or a huge communication
/// step).
const MAX_SUBSTEPS_PER_DO_STEP: u32 = 1_000_000;

/// The shortest IR update, inertial update or motor refresh period other than 0 (which
/// means at every solver step).
const MIN_EVENT_PERIOD: f64 = 1e-6;

/// Why the averaged IR timing cannot run with these parameters, if it cannot: it needs a
/// measuring period, and each sensor has at most one reading in flight.
fn ir_timing_problem(parameters: &Parameters) -> Option<String> {
    let timing = &parameters.ir_timing;
    if timing.kind != AVERAGED_TIMING {
        return None;
    }
    let shortest = parameters.ir_update_period - timing.period_spread;
    if shortest < MIN_EVENT_PERIOD {
        return Some(format!(
            "ir_timing = averaged needs measuring periods of at least {} s: ir_update_period - ir_period_spread = {}",
            format_real(MIN_EVENT_PERIOD),
            format_real(shortest)
        ));
    }
    (timing.output_delay >= shortest).then(|| {
        format!(
            "ir_output_delay = {} must be shorter than the shortest measuring period, ir_update_period - ir_period_spread = {}",
            format_real(timing.output_delay),
            format_real(shortest)
        )
    })
}

impl BalancingRobot {
    fn sample_period(&self) -> f64 {
        if self.parameters.ir_update_period > 0.0 {
            self.parameters.ir_update_period
        } else {
            self.parameters.solver_step
        }
    }

    /// The command the motors act on now.
    fn applied_command(&self) -> f64 {
        let link = &self.parameters.command_link;
        if link.update_period > 0.0 {
            self.internal.held_command
        } else {
            link.received(self.inputs.motor_command)
        }
    }

    /// The motor controller takes the command set for the step starting now.
    fn refresh_command(&mut self) {
        self.internal.held_command = self.parameters.command_link.received(self.inputs.motor_command);
        self.internal.next_refresh += 1;
    }

    fn wheel_angle(&self, state: &State) -> f64 {
        self.parameters.robot.relative_wheel_angle(state)
    }

    /// One classical Runge–Kutta step of length `step` (the drive's contact and the
    /// gearbox's grip held for the step).
    fn integrate(&mut self, step: f64) {
        let (drive, contact) = self.drive();
        (self.internal.state, self.internal.grip) = (contact.state, contact.grip);
        let robot = &self.parameters.robot;
        let (state, gap) = (self.internal.state, self.internal.gap);
        let (k1, g1, force) = match self.internal.cache.slope.take() {
            Some(slope) if same_state(&slope.state, &state) && same_drive(&slope.drive, &drive) => slope.derivative,
            _ => robot.derivative(&state, &drive),
        };
        let (k2, g2, _) = robot.derivative(&state.plus(&k1, step / 2.0), &drive);
        let (k3, g3, _) = robot.derivative(&state.plus(&k2, step / 2.0), &drive);
        let (k4, g4, _) = robot.derivative(&state.plus(&k3, step), &drive);
        let mut next = state;
        for (slope, weight) in [(k1, 1.0), (k2, 2.0), (k3, 2.0), (k4, 1.0)] {
            next = next.plus(&slope, weight * step / 6.0);
        }
        self.internal.state = next;
        self.internal.gap = robot
            .motor
            .clamp_gap(gap + step / 6.0 * (g1 + 2.0 * g2 + 2.0 * g3 + g4));
        self.outputs.motor_voltage = robot
            .motor
            .terminal_voltage(&drive.supply, robot.relative_wheel_speed(&state));
        self.outputs.drive_force = force;
    }

    /// What drives the robot now: the command the motor controller applies, the other
    /// inputs, and the gears' contact and grip in the current state (which a gearbox that
    /// has just stuck changes: the step starts from the contact's state).
    fn drive(&self) -> (Drive, Contact) {
        let robot = &self.parameters.robot;
        let supply = robot.motor.supply(self.applied_command());
        let contact = robot.contact(&self.internal.state, self.internal.gap, &supply, self.internal.grip);
        let drive = Drive {
            supply,
            engaged: contact.engaged,
            grip: contact.grip,
            external_force: self.inputs.external_force,
            push: self.inputs.disturbance_force,
        };
        (drive, contact)
    }

    fn inertial_period(&self) -> f64 {
        match self.parameters.inertial.update_period {
            0.0 => self.parameters.solver_step,
            period => period,
        }
    }

    /// Takes one reading of the gyro and the accelerometer, from the current state and its
    /// accelerations (zero once the body lies on the floor). The bias walks first, so the
    /// reading at the start has the bias gyro_bias0.
    fn sample_inertial(&mut self) {
        let state = self.internal.state;
        let noise = self.inertial_noise();
        let InertialParameters {
            gyro, accelerometer, ..
        } = self.parameters.inertial;
        let (adc_bits, reference) = (self.parameters.ir.adc_bits, self.parameters.ir.adc_reference_voltage);
        let sensors = &mut self.internal.inertial;
        if sensors.next_sample > 0 {
            sensors.gyro_bias = gyro.walked_bias_with(sensors.gyro_bias, sensors.noise.gaussian(), &noise.gyro);
        }
        let rate = gyro.measured_rate_with(
            state.theta_dot,
            sensors.gyro_bias,
            sensors.noise.gaussian(),
            &noise.gyro,
        );
        let sin_cos = state.theta.sin_cos();
        let accelerations = if self.outputs.fallen {
            (0.0, 0.0)
        } else {
            // The next solver step starts from this slope if nothing changes before it.
            // (A gearbox that sticks now changes the rates, never θ: the same sin θ, cos θ.)
            let (drive, contact) = self.drive();
            let state = contact.state;
            let derivative = self.parameters.robot.derivative_with_sin_cos(&state, &drive, sin_cos);
            self.internal.cache.slope = Some(Slope {
                state,
                drive,
                derivative,
            });
            (derivative.0.p_dot, derivative.0.theta_dot)
        };
        let gravity = self.parameters.robot.pendulum.gravity;
        let force = accelerometer.specific_force_with_sin_cos(&state, accelerations, gravity, sin_cos);
        let sensors = &mut self.internal.inertial;
        self.outputs.gyro = gyro.counts(rate, adc_bits, reference);
        self.outputs.accelerometer = force.map(|axis| {
            accelerometer.counts(
                accelerometer.measured_with(axis, sensors.noise.gaussian(), noise.accelerometer_std),
                adc_bits,
                reference,
            )
        });
        self.outputs.gyro_bias = sensors.gyro_bias;
        sensors.next_sample += 1;
    }

    /// The inertial sensors' noise figures at their period, worked out at the first reading.
    fn inertial_noise(&mut self) -> InertialNoise {
        let (period, inertial) = (self.inertial_period(), &self.parameters.inertial);
        *self.internal.cache.inertial_noise.get_or_insert_with(|| InertialNoise {
            gyro: inertial.gyro.noise(period),
            accelerometer_std: inertial.accelerometer.noise_std(period),
        })
    }

    /// Freezes the body on the floor once it has tipped over.
    fn check_fallen(&mut self, time: f64, logger: &Logger) {
        let state = &mut self.internal.state;
        let limit = self.parameters.tip_over_angle;
        if !self.outputs.fallen && state.theta.abs() >= limit {
            state.theta = limit.copysign(state.theta);
            state.theta_dot = 0.0;
            state.p_dot = 0.0;
            self.outputs.fallen = true;
            logger.event(&format!(
                "the robot fell over at t = {time:.6} s (theta = {:.4} rad)",
                state.theta
            ));
        }
    }

    /// Takes one IR reading of all four sensors, from the current state; it reaches the
    /// outputs `ir_latency` later ([`Self::publish_reading`]).
    fn sample_sensors(&mut self) {
        let mut reading = [0; 4];
        let sin_cos = self.internal.state.theta.sin_cos();
        for (sensor, counts) in reading.iter_mut().enumerate() {
            *counts = self.counts(self.distance(sensor, sin_cos));
        }
        if let Some(slot) = self.pending_slot(self.internal.next_sample) {
            *slot = reading;
        }
        self.internal.next_sample += 1;
    }

    /// What sensor number `sensor` measures at the tilt whose `(sin θ, cos θ)` is given, m:
    /// its ray to the floor and its offset.
    fn distance(&self, sensor: usize, sin_cos: (f64, f64)) -> f64 {
        let ray = self.parameters.ir.ray_length_with_sin_cos(
            SENSOR_SIDES[sensor],
            sin_cos,
            self.parameters.robot.wheel_radius,
        );
        ray + self.parameters.ir_offsets[sensor]
    }

    /// The ADC counts of a reading of `distance`, with the sensor's noise.
    fn counts(&mut self, distance: f64) -> i32 {
        let ir = &self.parameters.ir;
        ir.counts(ir.voltage(distance) + ir.noise_std * self.internal.noise.gaussian())
    }

    fn averaged(&self) -> bool {
        self.parameters.ir_timing.kind == AVERAGED_TIMING
    }

    /// Every sensor's window takes the distance at the solver grid point `time` (an offset
    /// from the start); a window that has ended hands on its reading.
    fn sample_windows(&mut self, time: f64, epsilon: f64) {
        let delay = self.parameters.ir_timing.output_delay;
        let mut windows = std::mem::take(&mut self.internal.windows);
        let sin_cos = self.internal.state.theta.sin_cos();
        for (sensor, window) in windows.iter_mut().enumerate() {
            let distance = self.distance(sensor, sin_cos);
            window.sample(time, distance, epsilon, delay, |mean| self.counts(mean));
        }
        self.internal.windows = windows;
    }

    /// Every averaged reading due by `now` goes to its output.
    fn publish_windows(&mut self, now: f64, epsilon: f64) {
        for (output, window) in self.outputs.ir.iter_mut().zip(&mut self.internal.windows) {
            if let Some(counts) = window.due(now, epsilon) {
                *output = counts;
            }
        }
    }

    /// The oldest reading not yet published goes to the outputs.
    fn publish_reading(&mut self) {
        if let Some(slot) = self.pending_slot(self.internal.next_publication) {
            self.outputs.ir = *slot;
        }
        self.internal.next_publication += 1;
    }

    fn pending_slot(&mut self, sample: u64) -> Option<&mut [i32; 4]> {
        let slots = self.internal.pending.len() as u64;
        (slots > 0).then(|| &mut self.internal.pending[(sample % slots) as usize])
    }

    /// The time of each timed event due next, as `clock` takes it: offsets from the start,
    /// each worked out once when its index advances ([`Schedule`]).
    fn due_times(&mut self, clock: &StepClock) -> DueTimes {
        let (ir_period, inertial_period) = (self.sample_period(), self.inertial_period());
        let latency = self.parameters.ir_latency;
        let refresh_period = self.parameters.command_link.update_period;
        let averaged = self.averaged();
        let internal = &mut self.internal;
        let schedule = &mut internal.cache.schedule;
        let on = |period: f64| move |index: i64| SampleGrid::new(0.0, period).point(index);
        let (ir_sample, publication) = if averaged {
            // Each sensor's reading in flight, at its window's end + ir_output_delay.
            let in_flight = internal.windows.iter().filter_map(|window| window.pending);
            let first = in_flight
                .map(|(time, _)| clock.snap(time))
                .fold(f64::INFINITY, f64::min);
            (f64::INFINITY, first)
        } else {
            let sample = schedule.time(Timed::IrSample, internal.next_sample, clock, on(ir_period));
            // The oldest reading in flight, if any, at its sampling time + ir_latency.
            let publication = if internal.next_publication < internal.next_sample {
                schedule.time(Timed::Publication, internal.next_publication, clock, |index| {
                    on(ir_period)(index) + latency
                })
            } else {
                f64::INFINITY
            };
            (sample, publication)
        };
        DueTimes {
            ir_sample,
            inertial_sample: schedule.time(
                Timed::InertialSample,
                internal.inertial.next_sample,
                clock,
                on(inertial_period),
            ),
            publication,
            // None when the motor controller follows every step.
            refresh: if refresh_period > 0.0 {
                schedule.time(Timed::Refresh, internal.next_refresh, clock, on(refresh_period))
            } else {
                f64::INFINITY
            },
        }
    }

    /// The solver grid and the tolerance of a step ending at `end` (times offset from the
    /// start, so that the same run takes the same solver steps whatever its start time),
    /// and the finest period of its events.
    fn step_clock(&self, end: f64) -> Result<(StepClock, f64), StepError> {
        let solver = SampleGrid::new(0.0, self.parameters.solver_step);
        let refresh = self.parameters.command_link.update_period;
        let finest_period = [
            self.sample_period(),
            self.inertial_period(),
            if refresh > 0.0 { refresh } else { f64::INFINITY },
        ]
        .into_iter()
        .fold(solver.period, f64::min);
        let epsilon = SampleGrid::new(0.0, finest_period)
            .tolerance_at(end)
            .map_err(|unresolvable| StepError::Error(unresolvable.to_string()))?;
        Ok((StepClock { solver, epsilon }, finest_period))
    }

    fn update_outputs(&mut self) {
        let state = self.internal.state;
        let ticks = encoder_ticks(
            self.wheel_angle(&state) - self.internal.wheel_angle0,
            self.parameters.encoder_counts_per_rev,
        );
        self.outputs.encoder_left = ticks;
        self.outputs.encoder_right = ticks;
        self.outputs.state = state;
    }

    /// Names every period, since the finest of them sets the limit.
    fn too_many_substeps(&self, time: f64, step: f64) -> StepError {
        StepError::Error(format!(
            "a step of {} s from t = {} needs more than {MAX_SUBSTEPS_PER_DO_STEP} solver steps, sensor readings \
             or motor refreshes of one kind (solver_step = {}, ir_update_period = {}, inertial_update_period = {}, \
             motor_update_period = {}): take shorter communication steps",
            format_real(step),
            format_real(time),
            format_real(self.parameters.solver_step),
            format_real(self.parameters.ir_update_period),
            format_real(self.parameters.inertial.update_period),
            format_real(self.parameters.command_link.update_period)
        ))
    }

    /// Checks the state reached at `end` and publishes the outputs.
    fn finish_step(&mut self, end: f64) -> Result<(), StepError> {
        if !self.internal.state.as_array().iter().all(|x| x.is_finite()) {
            return Err(StepError::Error(format!(
                "the state became non-finite at t = {end}: {:?}",
                self.internal.state
            )));
        }
        self.update_outputs();
        Ok(())
    }
}

impl Model for BalancingRobot {
    const MODEL_IDENTIFIER: &'static str = "BalancingRobot";
    const DESCRIPTION: &'static str = "Two-wheel self-balancing robot (inverted pendulum on a cart) with DC motors, \
        gear backlash, four downward IR distance sensors and two wheel encoders";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::from_zero(10.0, 0.001);

    fn variables() -> &'static [Variable<Self>] {
        VARIABLES
    }

    fn validate(&self) -> Result<(), String> {
        let parameters = &self.parameters;
        // A Line Tracker looks at the floor from a few mm: below the axle.
        if parameters.ir.sensor_type == GP2D120_TYPE && parameters.ir.height <= parameters.robot.wheel_radius {
            return Err(format!(
                "ir_sensor_height = {} must be above the axle (wheel_radius = {})",
                parameters.ir.height, parameters.robot.wheel_radius
            ));
        }
        if parameters.robot.motor.curve.kind == TABLE_CURVE
            && let Some(problem) = parameters.robot.motor.curve.problem()
        {
            return Err(problem);
        }
        if parameters.robot.motor_enabled {
            let motor = &parameters.robot.motor;
            for (name, value) in [
                ("motor_resistance", motor.resistance),
                ("motor_back_emf_constant", motor.back_emf_constant),
            ] {
                if value <= 0.0 {
                    return Err(format!("parameter {name} must be greater than 0, got {value}"));
                }
            }
        }
        for (name, period, zero_means) in [
            (
                "ir_update_period",
                parameters.ir_update_period,
                "a reading at every solver step",
            ),
            (
                "inertial_update_period",
                parameters.inertial.update_period,
                "a reading at every solver step",
            ),
            (
                "motor_update_period",
                parameters.command_link.update_period,
                "the command acts at once",
            ),
        ] {
            if period > 0.0 && period < MIN_EVENT_PERIOD {
                return Err(format!(
                    "{name} = {} must be 0 ({zero_means}) or at least {} s",
                    format_real(period),
                    format_real(MIN_EVENT_PERIOD)
                ));
            }
        }
        if let Some(problem) = ir_timing_problem(parameters) {
            return Err(problem);
        }
        if parameters.initial.theta.abs() >= parameters.tip_over_angle {
            return Err(format!(
                "theta0 = {} starts the robot beyond tip_over_angle = {}",
                parameters.initial.theta, parameters.tip_over_angle
            ));
        }
        Ok(())
    }

    fn initialize(&mut self, start_time: f64) {
        self.internal = Internal {
            state: self.parameters.initial,
            gap: 0.0,
            grip: Grip::default(),
            noise: Noise::new(self.parameters.noise_seed),
            start_time,
            next_sample: 0,
            wheel_angle0: 0.0,
            inertial: InertialInternal {
                noise: Noise::stream(self.parameters.noise_seed, INERTIAL_NOISE_STREAM),
                gyro_bias: self.parameters.inertial.gyro.initial_bias,
                next_sample: 0,
            },
            pending: vec![[0; 4]; (self.parameters.ir_latency / self.sample_period()) as usize + 2],
            next_publication: 0,
            windows: Vec::new(),
            held_command: 0.0,
            next_refresh: 0,
            cache: Cache::default(),
        };
        self.internal.wheel_angle0 = self.wheel_angle(&self.parameters.initial);
        self.outputs.fallen = false;
        self.refresh_command();
        let robot = &self.parameters.robot;
        self.outputs.motor_voltage = robot.motor.terminal_voltage(
            &robot.motor.supply(self.applied_command()),
            robot.relative_wheel_speed(&self.parameters.initial),
        );
        self.outputs.drive_force = 0.0;
        // Before the start the robot stood still as it starts: its first reading is out at once.
        self.sample_sensors();
        self.sample_inertial();
        self.publish_reading();
        if self.averaged() {
            let timing = self.parameters.ir_timing;
            let mut draws = Noise::stream(self.parameters.noise_seed, IR_TIMING_STREAM);
            self.internal.windows = (0..SENSOR_SIDES.len())
                .map(|_| MeasuringWindow::drawn(self.parameters.ir_update_period, timing.period_spread, &mut draws))
                .collect();
            self.sample_windows(0.0, 0.0);
        }
        self.update_outputs();
    }

    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepError> {
        let start = self.internal.start_time;
        let (clock, finest_period) = self.step_clock(time + step)?;
        if step > f64::from(MAX_SUBSTEPS_PER_DO_STEP) * finest_period {
            return Err(self.too_many_substeps(time, step));
        }
        // Times within epsilon of a solver grid point are taken as that point.
        let (mut now, end) = (clock.snap(time - start), clock.snap(time + step - start));
        for _ in 0..EVENT_KINDS * MAX_SUBSTEPS_PER_DO_STEP {
            let due = self.due_times(&clock);
            match Event::next(&due, now, end, &clock) {
                Event::IrSample => self.sample_sensors(),
                Event::InertialSample => self.sample_inertial(),
                Event::Publication if self.averaged() => self.publish_windows(now, clock.epsilon),
                Event::Publication => self.publish_reading(),
                Event::End => return self.finish_step(start + end),
                Event::Refresh => self.refresh_command(),
                Event::Integrate(target) => {
                    if !self.outputs.fallen {
                        self.integrate(target - now);
                        self.check_fallen(start + target, logger);
                    }
                    now = target;
                    if self.averaged() && clock.on_grid(now) {
                        self.sample_windows(now, clock.epsilon);
                    }
                }
            }
        }
        Err(self.too_many_substeps(time, step))
    }
}
