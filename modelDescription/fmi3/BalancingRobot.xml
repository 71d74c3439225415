<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BalancingRobot" instantiationToken="{da0a53d7-5305-3edc-c8d9-03fe22487845}" description="Two-wheel self-balancing robot (inverted pendulum on a cart) with DC motors, gear backlash, four downward IR distance sensors and two wheel encoders" generationTool="fmi3-export 0.1.0 (Rust)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="BalancingRobot" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" canBeInstantiatedOnlyOncePerProcess="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" hasEventMode="false" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" providesEvaluateDiscreteStates="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="N"/>
    <Unit name="N.m"/>
    <Unit name="N.m.s/rad"/>
    <Unit name="N.m/A"/>
    <Unit name="N.s/m"/>
    <Unit name="Ohm"/>
    <Unit name="V"/>
    <Unit name="V.m"/>
    <Unit name="V.s/rad"/>
    <Unit name="V.s2/m"/>
    <Unit name="kg"/>
    <Unit name="kg.m2"/>
    <Unit name="m"/>
    <Unit name="m/s"/>
    <Unit name="m/s2"/>
    <Unit name="m/s2/sqrt(Hz)"/>
    <Unit name="rad"/>
    <Unit name="rad/s"/>
    <Unit name="rad/s/sqrt(Hz)"/>
    <Unit name="rad/s/sqrt(s)"/>
    <Unit name="s"/>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="IrSensorType">
      <Item name="gp2d120" value="1" description="Sharp GP2D120 rangefinder: ir_curve_k, ir_curve_v0 (the default)"/>
      <Item name="line_tracker" value="2" description="VEX Line Tracker 276-2154, a reflectance sensor: distance and floor_reflectivity; ir_peak_distance its best distance (3 mm)"/>
    </EnumerationType>
    <EnumerationType name="MotorCommandCurve">
      <Item name="linear" value="1" description="duty = command / motor_command_full_scale, flat above it (the default)"/>
      <Item name="table" value="2" description="the breakpoints motor_curve_command_k -&gt; motor_curve_duty_k, linear in between"/>
    </EnumerationType>
    <EnumerationType name="IrTiming">
      <Item name="snapshot" value="1" description="all four sensors read the state at the instants k*ir_update_period and show it ir_latency later (the paper's idealisation, the default)"/>
      <Item name="averaged" value="2" description="each sensor averages the distance over its own measuring window (period ir_update_period +- ir_period_spread, drawn per run, random phase) and shows the mean ir_output_delay after the window ends (the GP2D120's data sheet)"/>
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
    <Float64 name="motor_command" valueReference="0" description="Motor controller command for both wheels, -127..127 as on the VEX motor controller (clipped)" causality="input" variability="continuous" unit="1" start="0.0"/>
    <Float64 name="external_force" valueReference="1" description="Horizontal force on the base, the paper's input u = F (adds to the motors' force)" causality="input" variability="continuous" unit="N" start="0.0"/>
    <Float64 name="disturbance_force" valueReference="2" description="Horizontal push at the body's centre of mass, positive towards +p" causality="input" variability="continuous" unit="N" start="0.0"/>
    <Int32 name="ir_front_left" valueReference="3" description="Front left IR rangefinder, ADC counts" causality="output" variability="discrete"/>
    <Int32 name="ir_front_right" valueReference="4" description="Front right IR rangefinder, ADC counts" causality="output" variability="discrete"/>
    <Int32 name="ir_back_left" valueReference="5" description="Back left IR rangefinder, ADC counts" causality="output" variability="discrete"/>
    <Int32 name="ir_back_right" valueReference="6" description="Back right IR rangefinder, ADC counts" causality="output" variability="discrete"/>
    <Int32 name="encoder_left" valueReference="7" description="Left wheel encoder ticks since the start, positive driving towards +p" causality="output" variability="discrete"/>
    <Int32 name="encoder_right" valueReference="8" description="Right wheel encoder ticks since the start, positive driving towards +p" causality="output" variability="discrete"/>
    <Float64 name="p" valueReference="9" description="Position of the axle" causality="output" variability="continuous" unit="m"/>
    <Float64 name="theta" valueReference="10" description="Tilt of the body from upright; positive leans the body towards -p" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="p_dot" valueReference="11" description="Velocity of the axle" causality="output" variability="continuous" unit="m/s"/>
    <Float64 name="theta_dot" valueReference="12" description="Tilt rate" causality="output" variability="continuous" unit="rad/s"/>
    <Boolean name="fallen" valueReference="13" description="True once |theta| reached tip_over_angle: the body lies on the floor and the state is frozen" causality="output" variability="discrete"/>
    <Float64 name="motor_voltage" valueReference="14" description="Voltage the motor controller applies to each motor" causality="output" variability="continuous" unit="V"/>
    <Float64 name="drive_force" valueReference="15" description="Horizontal force of both motors on the base, at the start of the last solver step" causality="output" variability="continuous" unit="N"/>
    <Float64 name="M" valueReference="16" description="Mass of the base: cart, wheels, motors (tutorial value)" causality="parameter" variability="fixed" unit="kg" min="0.0" start="0.5"/>
    <Float64 name="m" valueReference="17" description="Mass of the balanced body (tutorial value)" causality="parameter" variability="fixed" unit="kg" min="0.0" start="0.2"/>
    <Float64 name="J" valueReference="18" description="Moment of inertia of the body about its centre of mass (tutorial value)" causality="parameter" variability="fixed" unit="kg.m2" min="0.0" start="0.006"/>
    <Float64 name="l" valueReference="19" description="Distance from the axle to the body's centre of mass (tutorial value)" causality="parameter" variability="fixed" unit="m" min="0.0" start="0.3"/>
    <Float64 name="b" valueReference="20" description="Viscous friction of the base on the floor (tutorial value)" causality="parameter" variability="fixed" unit="N.s/m" min="0.0" start="0.1"/>
    <Float64 name="g" valueReference="21" description="Gravitational acceleration (tutorial value)" causality="parameter" variability="fixed" unit="m/s2" min="0.0" start="9.8"/>
    <Float64 name="theta0" valueReference="22" description="Initial tilt" causality="parameter" variability="fixed" unit="rad" start="0.0"/>
    <Float64 name="p0" valueReference="23" description="Initial position" causality="parameter" variability="fixed" unit="m" start="0.0"/>
    <Float64 name="p_dot0" valueReference="24" description="Initial velocity" causality="parameter" variability="fixed" unit="m/s" start="0.0"/>
    <Float64 name="theta_dot0" valueReference="25" description="Initial tilt rate" causality="parameter" variability="fixed" unit="rad/s" start="0.0"/>
    <Float64 name="tip_over_angle" valueReference="26" description="|theta| at which the frame's bottom corner touches the floor and the robot has fallen (default frame: 1.587); above pi it never falls" causality="parameter" variability="fixed" unit="rad" min="0.0" start="1.5871938464804174"/>
    <Float64 name="solver_step" valueReference="27" description="Largest internal RK4 step; steps lie on the grid start + k*solver_step" causality="parameter" variability="fixed" unit="s" min="1e-6" max="0.01" start="0.001"/>
    <Boolean name="motor_enabled" valueReference="28" description="False: motors off, wheels free, only external_force drives the base" causality="parameter" variability="fixed" start="true"/>
    <Float64 name="wheel_radius" valueReference="29" description="Wheel radius (4-inch VEX wheel)" causality="parameter" variability="fixed" unit="m" min="0.0" start="0.0508"/>
    <Float64 name="battery_voltage" valueReference="30" description="Open-circuit battery voltage (VEX 7.2 V NiMH pack: 6.5 V flat to 8.4 V fresh off the charger)" causality="parameter" variability="fixed" unit="V" min="0.0" max="12.0" start="7.2"/>
    <Float64 name="motor_command_full_scale" valueReference="31" description="Command at which the VEX motor controller reaches full voltage (its output flattens above about 84)" causality="parameter" variability="fixed" unit="1" min="1.0" max="127.0" start="84.0"/>
    <Float64 name="motor_resistance" valueReference="32" description="Winding resistance (VEX 393)" causality="parameter" variability="fixed" unit="Ohm" min="0.0" start="1.5"/>
    <Float64 name="motor_torque_constant" valueReference="33" description="Torque per ampere at the gearbox output (VEX 393: 1.67 N.m / 4.8 A)" causality="parameter" variability="fixed" unit="N.m/A" min="0.0" start="0.348"/>
    <Float64 name="motor_back_emf_constant" valueReference="34" description="Back-EMF per rad/s at the gearbox output (VEX 393: 7.2 V at 100 rpm free speed)" causality="parameter" variability="fixed" unit="V.s/rad" min="0.0" start="0.6875"/>
    <Float64 name="backlash" valueReference="35" description="Total gear play between motor and wheel (assumed: no figure published for the 393); 0 turns backlash off" causality="parameter" variability="fixed" unit="rad" min="0.0" max="1.0" start="0.05"/>
    <Int32 name="encoder_counts_per_rev" valueReference="36" description="Encoder ticks per wheel revolution (VEX 276-2156: 360 on the Cortex, 90 on the PIC)" causality="parameter" variability="fixed" min="1" max="100000" start="360"/>
    <Float64 name="ir_sensor_distance" valueReference="37" description="Horizontal distance a of each IR sensor ahead of (front) or behind (back) the axle" causality="parameter" variability="fixed" unit="m" min="0.0" start="0.05"/>
    <Float64 name="ir_sensor_height" valueReference="38" description="Height h of the IR sensors above the floor with the body upright" causality="parameter" variability="fixed" unit="m" min="0.0" start="0.1"/>
    <Float64 name="ir_curve_k" valueReference="39" description="IR characteristic V = ir_curve_k/d + ir_curve_v0 (GP2D120: 10.38 V.cm)" causality="parameter" variability="fixed" unit="V.m" min="0.0" start="0.1038"/>
    <Float64 name="ir_curve_v0" valueReference="40" description="IR characteristic offset voltage (GP2D120: 0.055 V)" causality="parameter" variability="fixed" unit="V" start="0.055"/>
    <Float64 name="ir_peak_distance" valueReference="41" description="Distance of the IR output's maximum; closer objects read lower again (GP2D120: 4 cm)" causality="parameter" variability="fixed" unit="m" min="0.0" start="0.04"/>
    <Float64 name="ir_noise_std" valueReference="42" description="Standard deviation of the Gaussian noise on each IR output voltage" causality="parameter" variability="fixed" unit="V" min="0.0" start="0.005"/>
    <Float64 name="ir_update_period" valueReference="43" description="Time between IR readings, held in between (GP2D120: 38 ms); 0 reads at every solver step" causality="parameter" variability="fixed" unit="s" min="0.0" start="0.038"/>
    <Int32 name="noise_seed" valueReference="44" description="Seed of the sensor noise: the same seed gives the same run" causality="parameter" variability="fixed" start="1"/>
    <Int32 name="adc_bits" valueReference="45" description="ADC resolution (VEX Cortex: 12 bits, PIC: 10 bits)" causality="parameter" variability="fixed" min="1" max="24" start="12"/>
    <Float64 name="adc_reference_voltage" valueReference="46" description="ADC full-scale voltage" causality="parameter" variability="fixed" unit="V" min="0.0" start="5.0"/>
    <Float64 name="ir_offset_front_left" valueReference="47" description="Mounting offset added to the front left sensor's distance" causality="parameter" variability="fixed" unit="m" min="-0.05" max="0.05" start="0.0"/>
    <Float64 name="ir_offset_front_right" valueReference="48" description="Mounting offset added to the front right sensor's distance" causality="parameter" variability="fixed" unit="m" min="-0.05" max="0.05" start="0.0"/>
    <Float64 name="ir_offset_back_left" valueReference="49" description="Mounting offset added to the back left sensor's distance" causality="parameter" variability="fixed" unit="m" min="-0.05" max="0.05" start="0.0"/>
    <Float64 name="ir_offset_back_right" valueReference="50" description="Mounting offset added to the back right sensor's distance" causality="parameter" variability="fixed" unit="m" min="-0.05" max="0.05" start="0.0"/>
    <Int32 name="gyro" valueReference="51" description="Rate gyro about the wheel axis, ADC counts (VEX Yaw Rate Gyro: zero rate near 1856, +1.36 counts per deg/s of theta_dot)" causality="output" variability="discrete"/>
    <Int32 name="accelerometer_x" valueReference="52" description="Accelerometer, specific force across the body (towards +p when upright), ADC counts; at rest g*sin(theta)" causality="output" variability="discrete"/>
    <Int32 name="accelerometer_z" valueReference="53" description="Accelerometer, specific force along the body (axle to top), ADC counts; at rest g*cos(theta)" causality="output" variability="discrete"/>
    <Float64 name="gyro_bias" valueReference="54" description="The gyro's true bias at its last reading (gyro_bias0 plus the random walk), for checking estimators" causality="output" variability="continuous" unit="rad/s"/>
    <Float64 name="inertial_update_period" valueReference="55" description="Time between readings of the gyro and the accelerometer, held in between (1 ms, the controller's period); 0 reads at every solver step" causality="parameter" variability="fixed" unit="s" min="0.0" start="0.001"/>
    <Float64 name="gyro_scale" valueReference="56" description="Actual over nominal gyro sensitivity (1: the data sheet's)" causality="parameter" variability="fixed" unit="1" min="0.0" max="2.0" start="1.0"/>
    <Float64 name="gyro_bias0" valueReference="57" description="Gyro zero-rate offset at the start (an estimate: 0.5 deg/s)" causality="parameter" variability="fixed" unit="rad/s" min="-1.0" max="1.0" start="0.008726646259971648"/>
    <Float64 name="gyro_bias_walk" valueReference="58" description="Random walk of the gyro bias (an estimate: 0.01 deg/s per sqrt(s)); 0 holds the bias" causality="parameter" variability="fixed" unit="rad/s/sqrt(s)" min="0.0" start="0.00017453292519943296"/>
    <Float64 name="gyro_noise_density" valueReference="59" description="Rate noise density (LY3100ALH: 0.016 deg/s/sqrt(Hz)); per reading density*sqrt(1/(2*period))" causality="parameter" variability="fixed" unit="rad/s/sqrt(Hz)" min="0.0" start="0.00027925268031909274"/>
    <Float64 name="gyro_full_scale" valueReference="60" description="Rate at which the gyro saturates (LY3100ALH: 1000 deg/s)" causality="parameter" variability="fixed" unit="rad/s" min="0.0" start="17.453292519943297"/>
    <Float64 name="gyro_sensitivity" valueReference="61" description="Nominal gyro output per rad/s (LY3100ALH 1.1 mV/(deg/s), amplified 1.511 times on the VEX board)" causality="parameter" variability="fixed" unit="V.s/rad" min="0.0" start="0.09523131512869412"/>
    <Float64 name="gyro_zero_rate_voltage" valueReference="62" description="Nominal gyro output at zero rate (1.5 V amplified 1.511 times)" causality="parameter" variability="fixed" unit="V" start="2.2664999999999997"/>
    <Float64 name="accelerometer_height" valueReference="63" description="Distance of the accelerometer from the axle along the body (an estimate)" causality="parameter" variability="fixed" unit="m" min="0.0" start="0.2"/>
    <Float64 name="accelerometer_noise_density" valueReference="64" description="Noise density on each axis (LIS344ALH: 50 ug/sqrt(Hz)); per reading density*sqrt(1/(2*period))" causality="parameter" variability="fixed" unit="m/s2/sqrt(Hz)" min="0.0" start="0.0004903325"/>
    <Float64 name="accelerometer_full_scale" valueReference="65" description="Specific force at which each axis saturates (the +-2 g jumper setting)" causality="parameter" variability="fixed" unit="m/s2" min="0.0" start="19.6133"/>
    <Float64 name="accelerometer_sensitivity" valueReference="66" description="Output per m/s2 on each axis (1 V/g on the 0..5 V output at +-2 g, an estimate)" causality="parameter" variability="fixed" unit="V.s2/m" min="0.0" start="0.10197162129779283"/>
    <Float64 name="accelerometer_zero_g_voltage" valueReference="67" description="Output at zero specific force on each axis (mid-supply, 2.5 V)" causality="parameter" variability="fixed" unit="V" start="2.5"/>
    <Float64 name="ir_latency" valueReference="68" description="Time from an IR reading's measurement to its appearance at the outputs (GP2D120: one 38 ms measurement); 0 outputs it at once" causality="parameter" variability="fixed" unit="s" min="0.0" max="0.5" start="0.038"/>
    <Boolean name="motor_command_integer" valueReference="69" description="Truncate motor_command towards zero, as RobotC's integer motor[port] = value does; false passes it unchanged" causality="parameter" variability="fixed" start="true"/>
    <Float64 name="motor_update_period" valueReference="70" description="Time between refreshes of the motor controller's command (VEX Cortex ports 2-9: about 20 ms); 0 follows motor_command at every solver step" causality="parameter" variability="fixed" unit="s" min="0.0" max="1.0" start="0.02"/>
    <Enumeration name="ir_sensor_type" valueReference="71" description="IR characteristic: gp2d120, the Sharp GP2D120 rangefinder (default), or line_tracker, the VEX Line Tracker (reflectance: distance and floor_reflectivity; set ir_peak_distance to its best distance, 3 mm)" causality="parameter" variability="fixed" declaredType="IrSensorType" min="1" max="2" start="1"/>
    <Float64 name="floor_reflectivity" valueReference="72" description="Reflectivity of the floor (0.9: the data sheets' white card); the Line Tracker's reading depends on it" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.9"/>
    <Float64 name="battery_resistance" valueReference="73" description="Internal resistance of the battery and its wiring, shared by both motors: the voltage sags with the current (0: an ideal source; a VEX 7.2 V pack, about 0.2, an estimate)" causality="parameter" variability="fixed" unit="Ohm" min="0.0" max="10.0" start="0.0"/>
    <Boolean name="motor_coast" valueReference="74" description="At command 0 the motor controller leaves the motors open (coast); false shorts them (brake, the default assumption)" causality="parameter" variability="fixed" start="false"/>
    <Float64 name="motor_friction_torque" valueReference="75" description="Coulomb friction of motor and gearbox at the output shaft, per motor; the gear sticks while it can hold (VEX 393: about 0.13 from its 0.37 A free current); 0 turns friction off" causality="parameter" variability="fixed" unit="N.m" min="0.0" max="2.0" start="0.0"/>
    <Float64 name="motor_viscous_friction" valueReference="76" description="Viscous friction of motor and gearbox at the output shaft, per motor" causality="parameter" variability="fixed" unit="N.m.s/rad" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="motor_rotor_inertia" valueReference="77" description="Rotor inertia reflected through the gears to the output shaft, per motor, turning with the wheel while the teeth are in contact (VEX 393: about 6.5e-4, an estimate); 0 leaves it out" causality="parameter" variability="fixed" unit="kg.m2" min="0.0" max="1.0" start="0.0"/>
    <Enumeration name="motor_curve" valueReference="78" description="Motor controller command to duty cycle: linear (default, flat above motor_command_full_scale) or table (the motor_curve_command_k, motor_curve_duty_k breakpoints; default the MC29 as measured)" causality="parameter" variability="fixed" declaredType="MotorCommandCurve" min="1" max="2" start="1"/>
    <Float64 name="motor_curve_command_1" valueReference="79" description="Command of breakpoint 1 of the motor_curve table (default: the MC29 as VEX users measured it)" causality="parameter" variability="fixed" unit="1" min="0.0" max="127.0" start="8.0"/>
    <Float64 name="motor_curve_duty_1" valueReference="80" description="Duty cycle (fraction of the battery) at breakpoint 1 of the motor_curve table" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.031"/>
    <Float64 name="motor_curve_command_2" valueReference="81" description="Command of breakpoint 2 of the motor_curve table (default: the MC29 as VEX users measured it)" causality="parameter" variability="fixed" unit="1" min="0.0" max="127.0" start="12.0"/>
    <Float64 name="motor_curve_duty_2" valueReference="82" description="Duty cycle (fraction of the battery) at breakpoint 2 of the motor_curve table" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.126"/>
    <Float64 name="motor_curve_command_3" valueReference="83" description="Command of breakpoint 3 of the motor_curve table (default: the MC29 as VEX users measured it)" causality="parameter" variability="fixed" unit="1" min="0.0" max="127.0" start="16.0"/>
    <Float64 name="motor_curve_duty_3" valueReference="84" description="Duty cycle (fraction of the battery) at breakpoint 3 of the motor_curve table" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.276"/>
    <Float64 name="motor_curve_command_4" valueReference="85" description="Command of breakpoint 4 of the motor_curve table (default: the MC29 as VEX users measured it)" causality="parameter" variability="fixed" unit="1" min="0.0" max="127.0" start="24.0"/>
    <Float64 name="motor_curve_duty_4" valueReference="86" description="Duty cycle (fraction of the battery) at breakpoint 4 of the motor_curve table" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.512"/>
    <Float64 name="motor_curve_command_5" valueReference="87" description="Command of breakpoint 5 of the motor_curve table (default: the MC29 as VEX users measured it)" causality="parameter" variability="fixed" unit="1" min="0.0" max="127.0" start="32.0"/>
    <Float64 name="motor_curve_duty_5" valueReference="88" description="Duty cycle (fraction of the battery) at breakpoint 5 of the motor_curve table" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.669"/>
    <Float64 name="motor_curve_command_6" valueReference="89" description="Command of breakpoint 6 of the motor_curve table (default: the MC29 as VEX users measured it)" causality="parameter" variability="fixed" unit="1" min="0.0" max="127.0" start="48.0"/>
    <Float64 name="motor_curve_duty_6" valueReference="90" description="Duty cycle (fraction of the battery) at breakpoint 6 of the motor_curve table" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.843"/>
    <Float64 name="motor_curve_command_7" valueReference="91" description="Command of breakpoint 7 of the motor_curve table (default: the MC29 as VEX users measured it)" causality="parameter" variability="fixed" unit="1" min="0.0" max="127.0" start="88.0"/>
    <Float64 name="motor_curve_duty_7" valueReference="92" description="Duty cycle (fraction of the battery) at breakpoint 7 of the motor_curve table" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="0.976"/>
    <Float64 name="motor_curve_command_8" valueReference="93" description="Command of breakpoint 8 of the motor_curve table (default: the MC29 as VEX users measured it)" causality="parameter" variability="fixed" unit="1" min="0.0" max="127.0" start="127.0"/>
    <Float64 name="motor_curve_duty_8" valueReference="94" description="Duty cycle (fraction of the battery) at breakpoint 8 of the motor_curve table" causality="parameter" variability="fixed" unit="1" min="0.0" max="1.0" start="1.0"/>
    <Enumeration name="ir_timing" valueReference="95" description="How the IR readings are timed: snapshot (the paper's idealisation, the default: one instant for all four, shown ir_latency later) or averaged (each sensor's own window, its mean shown ir_output_delay after it)" causality="parameter" variability="fixed" declaredType="IrTiming" min="1" max="2" start="1"/>
    <Float64 name="ir_period_spread" valueReference="96" description="ir_timing = averaged: each sensor's period is drawn once per run, uniformly in ir_update_period +- this (GP2D120: 38.3 +- 9.6 ms); 0 gives every sensor ir_update_period" causality="parameter" variability="fixed" unit="s" min="0.0" max="0.02" start="0.0096"/>
    <Float64 name="ir_output_delay" valueReference="97" description="ir_timing = averaged: time from the end of a measuring window to its reading at the output (GP2D120: at most 5 ms)" causality="parameter" variability="fixed" unit="s" min="0.0" max="0.02" start="0.005"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
    <Output valueReference="15" dependencies=""/>
    <Output valueReference="51" dependencies=""/>
    <Output valueReference="52" dependencies=""/>
    <Output valueReference="53" dependencies=""/>
    <Output valueReference="54" dependencies=""/>
    <InitialUnknown valueReference="3" dependencies="22 29 37 38 39 40 41 42 44 45 46 47 71 72"/>
    <InitialUnknown valueReference="4" dependencies="22 29 37 38 39 40 41 42 44 45 46 48 71 72"/>
    <InitialUnknown valueReference="5" dependencies="22 29 37 38 39 40 41 42 44 45 46 49 71 72"/>
    <InitialUnknown valueReference="6" dependencies="22 29 37 38 39 40 41 42 44 45 46 50 71 72"/>
    <InitialUnknown valueReference="7" dependencies=""/>
    <InitialUnknown valueReference="8" dependencies=""/>
    <InitialUnknown valueReference="9" dependencies="23"/>
    <InitialUnknown valueReference="10" dependencies="22"/>
    <InitialUnknown valueReference="11" dependencies="24"/>
    <InitialUnknown valueReference="12" dependencies="25"/>
    <InitialUnknown valueReference="13" dependencies=""/>
    <InitialUnknown valueReference="14" dependencies="0 24 25 29 30 31 32 34 69 73 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94"/>
    <InitialUnknown valueReference="15" dependencies=""/>
    <InitialUnknown valueReference="51" dependencies="25 44 45 46 55 56 57 59 61 62"/>
    <InitialUnknown valueReference="52" dependencies="1 2 16 17 18 19 20 21 22 24 44 45 46 55 63 64 66 67"/>
    <InitialUnknown valueReference="53" dependencies="1 2 16 17 18 19 20 21 22 24 25 44 45 46 55 63 64 66 67"/>
    <InitialUnknown valueReference="54" dependencies="57"/>
  </ModelStructure>
</fmiModelDescription>
