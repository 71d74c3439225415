<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="PDController" instantiationToken="{0c72399b-433d-ed2c-ea0f-c778e627089d}" description="Four-gain PD balancing controller of the IR-sensor self-balancing robot (tilt from 4 IR sensors, position from 2 encoders)" generationTool="fmi3-export 0.1.0 (Rust)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="PDController" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" canBeInstantiatedOnlyOncePerProcess="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" hasEventMode="true" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" providesEvaluateDiscreteStates="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="1/(m.s)"/>
    <Unit name="1/(rad.s)"/>
    <Unit name="1/m"/>
    <Unit name="1/rad"/>
    <Unit name="V"/>
    <Unit name="V.m"/>
    <Unit name="V.s/rad"/>
    <Unit name="V.s2/m"/>
    <Unit name="m"/>
    <Unit name="m.s"/>
    <Unit name="m/s"/>
    <Unit name="m/s2"/>
    <Unit name="m/s2/sqrt(Hz)"/>
    <Unit name="rad"/>
    <Unit name="rad.s"/>
    <Unit name="rad/s"/>
    <Unit name="rad/s/sqrt(Hz)"/>
    <Unit name="rad/s/sqrt(s)"/>
    <Unit name="s"/>
    <Unit name="s/m"/>
    <Unit name="s/rad"/>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="ControllerMode">
      <Item name="pd" value="1" description="The paper's four-gain PD on d, d', x, v (Fig. 5)"/>
      <Item name="pid" value="2" description="PID on the position error and on the tilt error of the estimated state, with anti-windup at command_limit"/>
      <Item name="lqr" value="3" description="State feedback u = -K (x_hat - x_ref) on the estimated (p, theta, p', theta')"/>
    </EnumerationType>
    <EnumerationType name="TiltEstimator">
      <Item name="ir" value="1" description="The IR angle atan(d / 2a) and its filtered derivative (the paper's)"/>
      <Item name="complementary" value="2" description="The gyro less a learned bias, integrated, pulled towards each measured angle with its own time constant"/>
      <Item name="kalman" value="3" description="Kalman filter on angle and gyro bias, covariances from the sensor figures"/>
    </EnumerationType>
    <EnumerationType name="TiltMeasurement">
      <Item name="ir" value="1" description="The IR angle, at each new IR reading"/>
      <Item name="accelerometer" value="2" description="The accelerometer's angle atan2(f_x, f_z), at every sample"/>
      <Item name="both" value="3" description="Both"/>
    </EnumerationType>
    <EnumerationType name="IrSensorType">
      <Item name="gp2d120" value="1" description="Sharp GP2D120 rangefinder: ir_curve_k, ir_curve_v0 (the default)"/>
      <Item name="line_tracker" value="2" description="VEX Line Tracker 276-2154, a reflectance sensor: distance and floor_reflectivity; ir_peak_distance its best distance (3 mm)"/>
    </EnumerationType>
    <EnumerationType name="CommandLinearization">
      <Item name="none" value="1" description="The law's command goes to the motor controller as it is"/>
      <Item name="mc29" value="2" description="The law's command u is taken as a linear drive's (duty u/motor_command_full_scale) and sent through the MC29's measured curve inverted, as VEX teams' trueSpeed tables do"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Model events, such as the robot falling over"/>
    <Category name="logStatusWarning" description="Messages sent with status fmi3Warning"/>
    <Category name="logStatusError" description="Messages sent with status fmi3Error, fmi3Discard or fmi3Fatal"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000000" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Int32 name="ir_front_left" valueReference="0" description="ADC counts of the front left IR rangefinder (front = ahead of the axle, towards +p)" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Int32 name="ir_front_right" valueReference="1" description="ADC counts of the front right IR rangefinder" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Int32 name="ir_back_left" valueReference="2" description="ADC counts of the back left IR rangefinder (behind the axle, towards -p)" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Int32 name="ir_back_right" valueReference="3" description="ADC counts of the back right IR rangefinder" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Int32 name="encoder_left" valueReference="4" description="Left wheel encoder ticks since the start (positive when driving towards +p)" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Int32 name="encoder_right" valueReference="5" description="Right wheel encoder ticks since the start (positive when driving towards +p)" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Float64 name="reference_position" valueReference="6" description="Set point of the wheel position x (the joystick), m" causality="input" variability="discrete" clocks="1000001" unit="m" start="0.0"/>
    <Float64 name="motor_command" valueReference="7" description="Motor command for both wheels, VEX units -127..127 (positive drives towards +p), saturated" causality="output" variability="discrete" clocks="1000001" unit="1" min="-127.0" max="127.0"/>
    <Float64 name="tilt" valueReference="8" description="d = mean(front) - mean(back) IR distance minus the calibration offset (eq. 1), m; about 2a*tan(theta)" causality="output" variability="discrete" clocks="1000001" unit="m"/>
    <Float64 name="tilt_rate" valueReference="9" description="d', the filtered derivative (eq. 2) of the tilt signal d, m/s" causality="output" variability="discrete" clocks="1000001" unit="m/s"/>
    <Float64 name="tilt_angle" valueReference="10" description="atan(d / (2 ir_sensor_distance)): the tilt angle the controller infers (for plots; not fed back)" causality="output" variability="discrete" clocks="1000001" unit="rad"/>
    <Float64 name="position" valueReference="11" description="x, the wheel position from the mean of the two encoders, m (x = p + r*theta)" causality="output" variability="discrete" clocks="1000001" unit="m"/>
    <Float64 name="speed" valueReference="12" description="v, the filtered derivative (eq. 2) of x: wheel speed relative to the body times r, m/s" causality="output" variability="discrete" clocks="1000001" unit="m/s"/>
    <Boolean name="calibrating" valueReference="13" description="True while the automatic calibration measures the tilt offset (motor_command is 0 then)" causality="output" variability="discrete" clocks="1000001"/>
    <Float64 name="measured_tilt_offset" valueReference="14" description="The tilt offset in use: tilt_offset, or the one measured by the automatic calibration, m" causality="output" variability="discrete" clocks="1000001" unit="m"/>
    <Float64 name="sample_period" valueReference="15" description="Controller sample period T (also t_d of the differentiator); samples at start + k*T" causality="parameter" variability="fixed" unit="s" min="1e-5" max="1.0" start="0.001"/>
    <Float64 name="alpha" valueReference="16" description="Differentiator coefficient of eq. 2 (the paper: 0.99, time constant about T*alpha/(1-alpha))" causality="parameter" variability="fixed" unit="1" min="0.0" max="0.999999" start="0.99"/>
    <Float64 name="k_position" valueReference="17" description="Gain on (reference_position - x), command per m (negative: see docs/controller.md)" causality="parameter" variability="tunable" unit="1/m" start="-25.235"/>
    <Float64 name="k_tilt" valueReference="18" description="Gain on the tilt d, command per m (negative: d &gt; 0 leans towards -p, so drive towards -p)" causality="parameter" variability="tunable" unit="1/m" start="-2967.3"/>
    <Float64 name="k_tilt_rate" valueReference="19" description="Gain on the tilt rate d', command per m/s" causality="parameter" variability="tunable" unit="s/m" start="-360.56"/>
    <Float64 name="k_speed" valueReference="20" description="Gain on the wheel speed v, command per m/s" causality="parameter" variability="tunable" unit="s/m" start="201.05"/>
    <Float64 name="command_limit" valueReference="21" description="Saturation of motor_command to +-command_limit" causality="parameter" variability="tunable" unit="1" min="0.0" max="127.0" start="127.0"/>
    <Float64 name="tilt_offset" valueReference="22" description="Explicit calibration: the raw d read while the robot stands upright, subtracted from d, m" causality="parameter" variability="tunable" unit="m" min="-0.05" max="0.05" start="0.0"/>
    <Boolean name="auto_calibrate" valueReference="23" description="Measure the tilt offset over the first calibration_samples samples (motor off); only right if the robot starts upright and still" causality="parameter" variability="fixed" start="false"/>
    <Int32 name="calibration_samples" valueReference="24" description="Samples averaged by the automatic calibration (500 at 1 ms: 0.5 s, about 13 IR updates)" causality="parameter" variability="fixed" min="1" max="1000000" start="500"/>
    <Float64 name="wheel_radius" valueReference="25" description="Wheel radius r; must equal the plant's wheel_radius" causality="parameter" variability="fixed" unit="m" min="0.001" max="1.0" start="0.0508"/>
    <Int32 name="encoder_counts_per_rev" valueReference="26" description="Encoder ticks per wheel revolution; must equal the plant's encoder_counts_per_rev" causality="parameter" variability="fixed" min="1" max="1000000" start="360"/>
    <Float64 name="ir_sensor_distance" valueReference="27" description="Horizontal distance a of the IR sensors from the axle (only for tilt_angle); the plant's ir_sensor_distance" causality="parameter" variability="fixed" unit="m" min="0.001" max="1.0" start="0.05"/>
    <Float64 name="ir_curve_k" valueReference="28" description="IR characteristic V = k/d + v0: k; must equal the plant's ir_curve_k" causality="parameter" variability="fixed" unit="V.m" min="1e-6" start="0.1038"/>
    <Float64 name="ir_curve_v0" valueReference="29" description="IR characteristic V = k/d + v0: v0; must equal the plant's ir_curve_v0" causality="parameter" variability="fixed" unit="V" min="-5.0" max="5.0" start="0.055"/>
    <Int32 name="adc_bits" valueReference="30" description="ADC resolution (counts 0..2^bits-1); must equal the plant's adc_bits" causality="parameter" variability="fixed" min="1" max="24" start="12"/>
    <Float64 name="adc_reference_voltage" valueReference="31" description="ADC full-scale voltage; must equal the plant's adc_reference_voltage" causality="parameter" variability="fixed" unit="V" min="0.001" start="5.0"/>
    <Enumeration name="mode" valueReference="32" description="Control law: 1 pd (the paper's, default), 2 pid, 3 lqr (docs/controller.md, Modes)" causality="parameter" variability="fixed" declaredType="ControllerMode" min="1" max="3" start="1"/>
    <Float64 name="tilt_estimate" valueReference="33" description="theta_hat of the selected estimator, which the pid and lqr modes read (ir: atan(d / 2a))" causality="output" variability="discrete" clocks="1000001" unit="rad"/>
    <Float64 name="tilt_rate_estimate" valueReference="34" description="theta_hat' of the selected estimator, which the pid and lqr modes read (ir: d' through the derivative of atan; complementary: the gyro; kalman: the gyro minus the bias estimate)" causality="output" variability="discrete" clocks="1000001" unit="rad/s"/>
    <Float64 name="position_error_integral" valueReference="35" description="pid: the integral of reference_position - p_hat, held while it would wind the saturated command up" causality="output" variability="discrete" clocks="1000001" unit="m.s"/>
    <Float64 name="tilt_error_integral" valueReference="36" description="pid: the integral of 0 - theta_hat, held while it would wind the saturated command up" causality="output" variability="discrete" clocks="1000001" unit="rad.s"/>
    <Float64 name="lqr_k_position" valueReference="37" description="lqr: K on p_hat - reference_position, command per m (u = -K x)" causality="parameter" variability="tunable" unit="1/m" start="-21.1165"/>
    <Float64 name="lqr_k_tilt" valueReference="38" description="lqr: K on theta_hat, command per rad" causality="parameter" variability="tunable" unit="1/rad" start="300.083"/>
    <Float64 name="lqr_k_speed" valueReference="39" description="lqr: K on p_hat', command per m/s" causality="parameter" variability="tunable" unit="s/m" start="-195.659"/>
    <Float64 name="lqr_k_tilt_rate" valueReference="40" description="lqr: K on theta_hat', command per rad/s" causality="parameter" variability="tunable" unit="s/rad" start="40.9774"/>
    <Float64 name="pid_kp_position" valueReference="41" description="pid: proportional gain on the position error reference_position - p_hat, command per m" causality="parameter" variability="tunable" unit="1/m" start="-43.0905"/>
    <Float64 name="pid_ki_position" valueReference="42" description="pid: integral gain on the position error, command per m.s" causality="parameter" variability="tunable" unit="1/(m.s)" start="-18.2928"/>
    <Float64 name="pid_kd_position" valueReference="43" description="pid: derivative gain on the position error (on the measurement, -p_hat'), command per m/s" causality="parameter" variability="tunable" unit="s/m" start="-195.394"/>
    <Float64 name="pid_kp_tilt" valueReference="44" description="pid: proportional gain on the tilt error 0 - theta_hat, command per rad" causality="parameter" variability="tunable" unit="1/rad" start="240.982"/>
    <Float64 name="pid_ki_tilt" valueReference="45" description="pid: integral gain on the tilt error, command per rad.s (0: a constant load needs a constant lean, see docs/controller.md)" causality="parameter" variability="tunable" unit="1/(rad.s)" start="0.0"/>
    <Float64 name="pid_kd_tilt" valueReference="46" description="pid: derivative gain on the tilt error (on the measurement, -theta_hat'), command per rad/s" causality="parameter" variability="tunable" unit="s/rad" start="18.6747"/>
    <Int32 name="gyro" valueReference="47" description="ADC counts of the rate gyro about the wheel axis (read by the complementary and kalman estimators)" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Int32 name="accelerometer_x" valueReference="48" description="ADC counts of the accelerometer across the body (towards +p when upright)" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Int32 name="accelerometer_z" valueReference="49" description="ADC counts of the accelerometer along the body (axle to top)" causality="input" variability="discrete" clocks="1000001" start="0"/>
    <Float64 name="gyro_bias_estimate" valueReference="50" description="The gyro bias of the complementary (learned, or from the calibration) and kalman estimators (0 with ir)" causality="output" variability="discrete" clocks="1000001" unit="rad/s"/>
    <Enumeration name="estimator" valueReference="51" description="Tilt estimator: 1 ir (the paper's, default), 2 complementary, 3 kalman (docs/controller.md, Tilt estimators)" causality="parameter" variability="fixed" declaredType="TiltEstimator" min="1" max="3" start="1"/>
    <Enumeration name="tilt_measurement" valueReference="52" description="Angle that corrects the gyro in complementary and kalman: 1 ir (default), 2 accelerometer, 3 both" causality="parameter" variability="fixed" declaredType="TiltMeasurement" min="1" max="3" start="1"/>
    <Float64 name="complementary_time_constant" valueReference="53" description="Time constant tau of the complementary filter for the IR angle: gyro above 1/tau, IR angle below" causality="parameter" variability="fixed" unit="s" min="0.0001" max="100.0" start="0.15"/>
    <Float64 name="accelerometer_time_constant" valueReference="54" description="Time constant of the complementary filter for the accelerometer's angle: long enough that the loop's own accelerations, which it also reads, average out (docs/controller.md)" causality="parameter" variability="fixed" unit="s" min="0.0001" max="100.0" start="2.0"/>
    <Float64 name="gyro_bias_time_constant" valueReference="55" description="Time constant over which the complementary filter learns the gyro bias from its corrections (0: no learning, the bias stays at the calibration's or 0)" causality="parameter" variability="fixed" unit="s" min="0.0" max="10000.0" start="20.0"/>
    <Float64 name="accelerometer_motion_std" valueReference="56" description="kalman: standard deviation per sample of the motion terms p''*cos(theta) - h*theta'' in the accelerometer's x reading, counted as noise of its angle beside the sensor's own (docs/controller.md)" causality="parameter" variability="fixed" unit="m/s2" min="0.0" start="10.0"/>
    <Float64 name="gyro_bias_prior_std" valueReference="57" description="Standard deviation of the gyro bias before the first measurement (kalman): the plant's default offset" causality="parameter" variability="fixed" unit="rad/s" min="0.0" start="0.008726646259971648"/>
    <Float64 name="gyro_sensitivity" valueReference="58" description="Nominal gyro output per rad/s; the plant's gyro_sensitivity" causality="parameter" variability="fixed" unit="V.s/rad" min="0.0" start="0.09523131512869412"/>
    <Float64 name="gyro_zero_rate_voltage" valueReference="59" description="Nominal gyro output at zero rate; the plant's gyro_zero_rate_voltage" causality="parameter" variability="fixed" unit="V" start="2.2664999999999997"/>
    <Float64 name="gyro_noise_density" valueReference="60" description="Gyro rate noise density, for the kalman process noise; the plant's gyro_noise_density" causality="parameter" variability="fixed" unit="rad/s/sqrt(Hz)" min="0.0" start="0.00027925268031909274"/>
    <Float64 name="gyro_bias_walk" valueReference="61" description="Gyro bias random walk, for the kalman process noise; the plant's gyro_bias_walk" causality="parameter" variability="fixed" unit="rad/s/sqrt(s)" min="0.0" start="0.00017453292519943296"/>
    <Float64 name="accelerometer_sensitivity" valueReference="62" description="Accelerometer output per m/s2; the plant's accelerometer_sensitivity" causality="parameter" variability="fixed" unit="V.s2/m" min="0.0" start="0.10197162129779283"/>
    <Float64 name="accelerometer_zero_g_voltage" valueReference="63" description="Accelerometer output at zero specific force; the plant's accelerometer_zero_g_voltage" causality="parameter" variability="fixed" unit="V" start="2.5"/>
    <Float64 name="accelerometer_noise_density" valueReference="64" description="Accelerometer noise density, for the measurement noise of its angle; the plant's accelerometer_noise_density" causality="parameter" variability="fixed" unit="m/s2/sqrt(Hz)" min="0.0" start="0.0004903325"/>
    <Float64 name="ir_noise_std" valueReference="65" description="Noise on each IR output, for the measurement noise of the IR angle; the plant's ir_noise_std" causality="parameter" variability="fixed" unit="V" min="0.0" start="0.005"/>
    <Enumeration name="ir_sensor_type" valueReference="66" description="IR characteristic to invert: gp2d120, the Sharp GP2D120 (ir_curve_k, ir_curve_v0), or line_tracker, the VEX Line Tracker (ir_peak_distance, floor_reflectivity); must equal the plant's" causality="parameter" variability="fixed" declaredType="IrSensorType" min="1" max="2" start="1"/>
    <Float64 name="ir_peak_distance" valueReference="67" description="Best distance of the Line Tracker (3 mm); must equal the plant's ir_peak_distance" causality="parameter" variability="fixed" unit="m" min="0.0" start="0.04"/>
    <Float64 name="floor_reflectivity" valueReference="68" description="Reflectivity of the floor the Line Tracker sees; must equal the plant's floor_reflectivity" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.9"/>
    <Enumeration name="command_linearization" valueReference="69" description="none sends the law's command as it is (default); mc29 sends the command the Motor Controller 29's measured curve needs for the duty u/motor_command_full_scale (the plant's motor_curve = table)" causality="parameter" variability="fixed" declaredType="CommandLinearization" min="1" max="2" start="1"/>
    <Float64 name="motor_command_full_scale" valueReference="70" description="The linear drive's full-scale command the gains were designed for (the plant's motor_command_full_scale, 84): the law's u asks for the duty u/motor_command_full_scale" causality="parameter" variability="fixed" unit="1" min="1.0" max="127.0" start="84.0"/>
    <Float64 name="friction_compensation" valueReference="71" description="Duty (fraction of the battery) added in the command's direction to overcome the gearbox's dead band (VEX 393 with 0.13 N.m of friction: 0.56 V of 7.2, 0.078); 0 turns it off" causality="parameter" variability="fixed" unit="1" min="0.0" max="0.5" start="0.0"/>
    <Clock name="sample" valueReference="1000001" description="The controller's sample: ticks every sample_period from start + sample_period; the inputs are read and the outputs computed at each tick" causality="input" variability="discrete" intervalVariability="fixed"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="8" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="9" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="10" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="11" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="12" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="13" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="14" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="33" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="34" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="35" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="36" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
    <Output valueReference="50" dependencies="1000001 0 1 2 3 4 5 6 47 48 49"/>
  </ModelStructure>
</fmiModelDescription>
