//! The derivation of the default gains (docs/controller.md explains every step).
//!
//! 1. [`LinearPlant::continuous`]: the plant's own equations (`robot-physics`) linearised at upright,
//!    driven by the two motors (voltage per command count, back-EMF included), state
//!    (p, θ, ṗ, θ̇), input the motor command in VEX counts (linear range |u| < 84).
//! 2. [`lqr`]: discrete LQR at the sample period (ZOH), u = −K·x.
//! 3. [`fig5_gains`]: K mapped onto the four gains of Fig. 5 through the sensor gains
//!    d ≈ 2aθ, x ≈ p + rθ, v ≈ ṗ + rθ̇, d' ≈ 2aθ̇.
//! 4. [`ClosedLoop`]: the *real* sampled loop: plant ZOH, IR sample-and-hold every
//!    `ir_hold` samples arriving `ir_latency` samples late, the two filtered
//!    differentiators (eq. 2), the one-sample delay of a fixed-step co-simulation and the
//!    motor controller's refresh, as a periodic linear system; its monodromy matrix over
//!    the common period decides stability ([`ClosedLoop::spectral_radius`]).
//! 5. [`retune`]: when the LQR gains do not survive the sensors' hold and latency, a
//!    Nelder–Mead search on the four gains for the fastest decay of that periodic closed
//!    loop, twice, the second time with latency to spare ([`default_design`]; the `lqr` and
//!    `pid` defaults of `cargo robot design` go through the same search).

use crate::algorithm::Gains;
use crate::riccati::{NoSolution, dare};
use nalgebra::{DMatrix, DVector, Matrix4, Vector4};
use robot_physics::Robot;
use robot_physics::robot::Input;
use robot_physics::sensors::IrSensors;

/// The linearised robot: the plant's own equations (`robot-physics`), with the plant's
/// defaults, plus where the IR sensors sit.
#[derive(Clone, Copy, Debug)]
pub struct LinearPlant {
    pub robot: Robot,
    /// Horizontal distance a of the IR sensors from the axle, m.
    pub ir_sensor_distance: f64,
}

impl Default for LinearPlant {
    fn default() -> Self {
        LinearPlant {
            robot: Robot::DEFAULT,
            ir_sensor_distance: IrSensors::GP2D120.distance_from_axle,
        }
    }
}

impl LinearPlant {
    /// (A, B) of ẋ = A x + B u, x = (p, θ, ṗ, θ̇), u in command counts (linear range
    /// |u| < 84): the Jacobian of `Robot::derivative` at upright, gears engaged, so the
    /// motor torque 2·k_t/R·(V − k_e·(ṗ/r + θ̇)) acts as a force 2τ/r on the base and a
    /// reaction torque +2τ on the body.
    pub fn continuous(&self) -> (Matrix4<f64>, Vector4<f64>) {
        let (state_matrix, input_vector) = self.robot.linearize(Input::MotorCommand);
        (
            Matrix4::from_fn(|i, j| state_matrix[i][j]),
            Vector4::from_fn(|i, _| input_vector[i]),
        )
    }

    pub fn wheel_radius(&self) -> f64 {
        self.robot.wheel_radius
    }

    /// Zero-order-hold discretisation at `period` ([`zoh`]).
    pub fn discrete(&self, period: f64) -> (Matrix4<f64>, Vector4<f64>) {
        let (state_matrix, input_vector) = self.continuous();
        let (ad, bd) = zoh(
            &DMatrix::from_column_slice(4, 4, state_matrix.as_slice()),
            &DMatrix::from_column_slice(4, 1, input_vector.as_slice()),
            period,
        );
        (Matrix4::from_fn(|i, j| ad[(i, j)]), Vector4::from_fn(|i, _| bd[i]))
    }
}

/// Zero-order hold over `period`: the exponential of [[A, B], [0, 0]]·T. The one
/// discretisation of the kit (the documented design, `robot design`, `robot analyze`).
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, period: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut block = DMatrix::zeros(n + m, n + m);
    block.view_mut((0, 0), (n, n)).copy_from(&(a * period));
    block.view_mut((0, n), (n, m)).copy_from(&(b * period));
    let exponential = block.exp();
    (
        exponential.view((0, 0), (n, n)).into_owned(),
        exponential.view((0, n), (n, m)).into_owned(),
    )
}

/// Discrete LQR: the K of u = −K x minimising Σ xᵀQx + R u², from the stabilising solution
/// of the discrete Riccati equation ([`dare`]); an error when there is none.
pub fn lqr(ad: &Matrix4<f64>, bd: &Vector4<f64>, q: &Matrix4<f64>, r: f64) -> Result<Vector4<f64>, NoSolution> {
    let dynamic = |m: &Matrix4<f64>| DMatrix::from_column_slice(4, 4, m.as_slice());
    let solution = dare(
        &dynamic(ad),
        &DMatrix::from_column_slice(4, 1, bd.as_slice()),
        &dynamic(q),
        &DMatrix::from_element(1, 1, r),
    )?;
    Ok(Vector4::from_fn(|i, _| solution.gain[(0, i)]))
}

/// The gains of Fig. 5 that realise u = −K x through the sensor gains
/// d ≈ 2aθ, d' ≈ 2aθ̇, x ≈ p + rθ, v ≈ ṗ + rθ̇ (reference 0):
/// −k_position·(p + rθ) + k_tilt·2aθ + k_tilt_rate·2aθ̇ + k_speed·(ṗ + rθ̇) = −K·x.
pub fn fig5_gains(state_gains: &Vector4<f64>, plant: &LinearPlant) -> Gains {
    let (r, two_a) = (plant.wheel_radius(), 2.0 * plant.ir_sensor_distance);
    let k_position = state_gains[0];
    let k_speed = -state_gains[2];
    Gains {
        k_position,
        k_tilt: (-state_gains[1] + k_position * r) / two_a,
        k_tilt_rate: (-state_gains[3] - k_speed * r) / two_a,
        k_speed,
        command_limit: 127.0,
    }
}

/// The `lqr`/`pid` law on the controller's estimated state, linearised:
/// u = −K·(p̂ − reference, θ̂, ṗ̂, θ̂̇) + ki_p·∫(reference − p̂) + ki_θ·∫(−θ̂),
/// with θ̂ = d/2a, θ̂̇ = d'/2a from the IR and p̂ = x − rθ̂, ṗ̂ = v − rθ̂̇ (modes.rs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateLaw {
    /// K on (p̂ − reference, θ̂, ṗ̂, θ̂̇).
    pub k: [f64; 4],
    pub ki_position: f64,
    pub ki_tilt: f64,
}

/// What the controller computes from the sensors, in the form each mode has: the `pd`
/// mode's Fig. 5 gains straight on d, d', x, v, or the `lqr`/`pid` law on the estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    Fig5(Gains),
    State(StateLaw),
}

impl Law {
    /// `matrix` without the rows and columns of the integrals (position, tilt: at `states`)
    /// whose gain is 0: they feed nothing, and would add an eigenvalue of their own.
    pub fn without_unused_integrals(&self, matrix: DMatrix<f64>, states: [usize; 2]) -> DMatrix<f64> {
        let gains = match self {
            Law::Fig5(_) => [0.0, 0.0],
            Law::State(law) => [law.ki_position, law.ki_tilt],
        };
        let unused: Vec<usize> = states
            .into_iter()
            .zip(gains)
            .filter(|(_, gain)| *gain == 0.0)
            .map(|(index, _)| index)
            .collect();
        matrix.remove_rows_at(&unused).remove_columns_at(&unused)
    }

    /// The law the controller runs with `settings`: its `mode` with that mode's gains.
    pub fn of(settings: &crate::algorithm::Settings) -> Law {
        let (lqr, pid) = (settings.lqr, settings.pid);
        match crate::modes::Mode::from_value(settings.mode) {
            crate::modes::Mode::Pd => Law::Fig5(settings.gains),
            crate::modes::Mode::Lqr => Law::State(StateLaw {
                k: [lqr.k_position, lqr.k_tilt, lqr.k_speed, lqr.k_tilt_rate],
                ki_position: 0.0,
                ki_tilt: 0.0,
            }),
            crate::modes::Mode::Pid => Law::State(StateLaw {
                k: [pid.kp_position, pid.kp_tilt, pid.kd_position, pid.kd_tilt],
                ki_position: pid.ki_position,
                ki_tilt: pid.ki_tilt,
            }),
        }
    }
}

/// The sampled closed loop of plant, sensors and controller, linearised: the one model of
/// the loop, for the `pd` defaults here and for `cargo robot design`'s `lqr`/`pid` check.
#[derive(Clone, Copy, Debug)]
pub struct ClosedLoop {
    pub plant: LinearPlant,
    pub law: Law,
    pub alpha: f64,
    /// Controller sample period T (= t_d), s.
    pub period: f64,
    /// The IR readings are refreshed every `ir_hold` samples and held in between
    /// (38 for the plant's 38 ms at T = 1 ms; 1 for ideal sensors).
    pub ir_hold: usize,
    /// Samples from an IR reading's measurement to its arrival at the controller's input
    /// (the plant's `ir_latency`: 38 at T = 1 ms; 0 for ideal sensors).
    pub ir_latency: usize,
    /// The motor controller takes a new command every `motor_refresh` samples and holds
    /// it in between (the plant's `motor_update_period`: 20 at T = 1 ms; 1 for ideal).
    pub motor_refresh: usize,
}

/// Positions in the closed loop's state: p, θ, ṗ, θ̇; the held d; the filters y_d and
/// y_v, their previous inputs d and x; the controller's command, the motor
/// controller's held command; the two integrals. Then θ one, two, … `ir_latency` samples ago.
const HELD: usize = 4;
const TILT_FILTER: usize = 5;
const SPEED_FILTER: usize = 6;
const TILT_BEFORE: usize = 7;
const POSITION_BEFORE: usize = 8;
const COMMAND: usize = 9;
const MOTOR_HELD: usize = 10;
const POSITION_INTEGRAL: usize = 11;
const TILT_INTEGRAL: usize = 12;
pub const CLOSED_LOOP_STATES: usize = 13;

/// Greatest common divisor, for the period of the two sampled effects.
fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

impl ClosedLoop {
    /// The sampled-loop model with every effect at the plant's defaults (38 ms IR hold,
    /// 38 ms IR latency, 20 ms motor refresh) at T = 1 ms.
    pub fn realistic(plant: LinearPlant, law: Law, alpha: f64) -> Self {
        ClosedLoop {
            plant,
            law,
            alpha,
            period: 1e-3,
            ir_hold: 38,
            ir_latency: 38,
            motor_refresh: 20,
        }
    }

    /// The loop with the plant-input gain scaled by `factor` (the battery voltage: the
    /// command-to-voltage gain of the linear range).
    pub fn with_input_gain(self, factor: f64) -> Self {
        let mut scaled = self;
        scaled.plant.robot.motor.battery_voltage *= factor;
        scaled
    }

    /// The loop at both ends of [`BATTERY_RANGE`], for a battery at the plant's voltage.
    pub fn battery_corners(self) -> [Self; 2] {
        let nominal = self.plant.robot.motor.battery_voltage;
        BATTERY_RANGE.map(|volts| self.with_input_gain(volts / nominal))
    }

    /// The same loop with ideal sensors and drive: a fresh reading and command every sample.
    pub fn ideal(self) -> Self {
        ClosedLoop {
            ir_hold: 1,
            ir_latency: 0,
            motor_refresh: 1,
            ..self
        }
    }

    fn states(&self) -> usize {
        CLOSED_LOOP_STATES + self.ir_latency
    }

    /// The transition matrix of one sample: `ir_arrives` when a new IR reading reaches the
    /// controller at its start, `motor_takes` when the motor controller takes a new command.
    ///
    /// Order of events in a fixed-step co-simulation at t_k: the plant's outputs at t_k
    /// (a reading measured `ir_latency` samples earlier, or the held one) go to the
    /// controller, whose step (t_k, t_k+T] runs one sample on them; its command reaches
    /// the plant at t_k+T, where the motor controller takes it at its next refresh.
    pub fn step_matrix(&self, ir_arrives: bool, motor_takes: bool) -> DMatrix<f64> {
        let (ad, bd) = self.plant.discrete(self.period);
        let (two_a, r) = (2.0 * self.plant.ir_sensor_distance, self.plant.wheel_radius());
        let (alpha, period) = (self.alpha, self.period);
        let n = self.states();
        let unit = |index: usize| {
            let mut row = DVector::zeros(n);
            row[index] = 1.0;
            row
        };
        // θ as measured `ir_latency` samples ago (now, without latency).
        let measured_theta = if self.ir_latency == 0 { 1 } else { n - 1 };
        let d_row = if ir_arrives {
            unit(measured_theta) * two_a
        } else {
            unit(HELD)
        };
        let x_row = unit(0) + unit(1) * r;
        let y_d = unit(TILT_FILTER) * alpha + (&d_row - unit(TILT_BEFORE)) * ((1.0 - alpha) / period);
        let y_v = unit(SPEED_FILTER) * alpha + (&x_row - unit(POSITION_BEFORE)) * ((1.0 - alpha) / period);
        let (mut position_integral, mut tilt_integral) = (unit(POSITION_INTEGRAL), unit(TILT_INTEGRAL));
        let command = match &self.law {
            Law::Fig5(gains) => {
                &x_row * (-gains.k_position) + &d_row * gains.k_tilt + &y_d * gains.k_tilt_rate + &y_v * gains.k_speed
            }
            Law::State(law) => {
                let (angle, rate) = (&d_row / two_a, &y_d / two_a);
                let estimate = [&x_row - &angle * r, angle.clone(), &y_v - &rate * r, rate];
                position_integral -= &estimate[0] * period;
                tilt_integral -= &angle * period;
                let mut command = &position_integral * law.ki_position + &tilt_integral * law.ki_tilt;
                for (k, row) in law.k.iter().zip(&estimate) {
                    command -= row * *k;
                }
                command
            }
        };
        let applied = if motor_takes { COMMAND } else { MOTOR_HELD };
        let mut transition = DMatrix::zeros(n, n);
        transition.view_mut((0, 0), (4, 4)).copy_from(&ad);
        transition.view_mut((0, applied), (4, 1)).copy_from(&bd);
        for (row, value) in [
            (HELD, &d_row),
            (TILT_FILTER, &y_d),
            (SPEED_FILTER, &y_v),
            (TILT_BEFORE, &d_row),
            (POSITION_BEFORE, &x_row),
            (COMMAND, &command),
            (POSITION_INTEGRAL, &position_integral),
            (TILT_INTEGRAL, &tilt_integral),
        ] {
            transition.set_row(row, &value.transpose());
        }
        transition[(MOTOR_HELD, applied)] = 1.0;
        // The latency line: θ enters, every older value moves one place on.
        for age in 0..self.ir_latency {
            transition[(
                CLOSED_LOOP_STATES + age,
                if age == 0 { 1 } else { CLOSED_LOOP_STATES + age - 1 },
            )] = 1.0;
        }
        transition
    }

    /// Samples after which the loop repeats itself: the common period of IR and motor.
    pub fn samples_per_period(&self) -> usize {
        let (hold, refresh) = (self.ir_hold.max(1), self.motor_refresh.max(1));
        hold / gcd(hold, refresh) * refresh
    }

    /// The monodromy matrix: the state after one common period from the state before it,
    /// without the integrals whose gain is 0 (they feed nothing, and would add an
    /// eigenvalue 1). A reading measured at sample k·ir_hold arrives at k·ir_hold + ir_latency.
    pub fn monodromy(&self) -> DMatrix<f64> {
        let (hold, refresh) = (self.ir_hold.max(1), self.motor_refresh.max(1));
        let matrices = [false, true].map(|ir| [false, true].map(|motor| self.step_matrix(ir, motor)));
        let mut phi = DMatrix::identity(self.states(), self.states());
        for sample in 0..self.samples_per_period() {
            let ir_arrives = (sample + hold - self.ir_latency % hold).is_multiple_of(hold);
            let motor_takes = sample.is_multiple_of(refresh);
            phi = &matrices[usize::from(ir_arrives)][usize::from(motor_takes)] * phi;
        }
        self.law
            .without_unused_integrals(phi, [POSITION_INTEGRAL, TILT_INTEGRAL])
    }

    /// Largest |eigenvalue| of the monodromy matrix: < 1 means the sampled loop is stable.
    pub fn spectral_radius(&self) -> f64 {
        self.monodromy()
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// The slowest decay rate as a continuous-time exponent, 1/s (negative when stable).
    pub fn decay_rate(&self) -> f64 {
        self.spectral_radius().ln() / (self.samples_per_period() as f64 * self.period)
    }
}

/// The slowest decay rate over `loops`, each with the law `law` gives it.
pub fn worst_decay(loops: &[ClosedLoop], law: impl Fn(&ClosedLoop) -> Law) -> f64 {
    loops
        .iter()
        .map(|closed_loop| {
            ClosedLoop {
                law: law(closed_loop),
                ..*closed_loop
            }
            .decay_rate()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Nelder–Mead from `first`: the simplex of `first` and each coordinate scaled by 1.2,
/// `iterations` steps, the best vertex.
pub fn minimise<const N: usize>(cost: impl Fn(&[f64; N]) -> f64, first: [f64; N], iterations: usize) -> [f64; N] {
    let mut simplex: Vec<([f64; N], f64)> = vec![(first, cost(&first))];
    for axis in 0..N {
        let mut vertex = first;
        vertex[axis] = if vertex[axis] == 0.0 { 1.0 } else { vertex[axis] * 1.2 };
        simplex.push((vertex, cost(&vertex)));
    }
    for _ in 0..iterations {
        nelder_mead_iteration(&mut simplex, &cost);
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0].0
}

/// One Nelder–Mead step on a simplex of N + 1 (vertex, cost) pairs: reflect, expand or
/// contract the worst vertex, or shrink towards the best.
fn nelder_mead_iteration<const N: usize>(simplex: &mut [([f64; N], f64)], cost: &impl Fn(&[f64; N]) -> f64) {
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut centroid = [0.0; N];
    for (vertex, _) in &simplex[..N] {
        for axis in 0..N {
            centroid[axis] += vertex[axis] / N as f64;
        }
    }
    let worst = simplex[N];
    let along = |factor: f64| {
        let mut vertex = [0.0; N];
        for axis in 0..N {
            vertex[axis] = centroid[axis] + factor * (worst.0[axis] - centroid[axis]);
        }
        vertex
    };
    let reflected = along(-1.0);
    let reflected_cost = cost(&reflected);
    if reflected_cost < simplex[0].1 {
        let expanded = along(-2.0);
        let expanded_cost = cost(&expanded);
        simplex[N] = if expanded_cost < reflected_cost {
            (expanded, expanded_cost)
        } else {
            (reflected, reflected_cost)
        };
    } else if reflected_cost < simplex[N - 1].1 {
        simplex[N] = (reflected, reflected_cost);
    } else {
        let contracted = along(0.5);
        let contracted_cost = cost(&contracted);
        if contracted_cost < worst.1 {
            simplex[N] = (contracted, contracted_cost);
        } else {
            let best = simplex[0].0;
            for entry in simplex.iter_mut().skip(1) {
                for (coordinate, best_coordinate) in entry.0.iter_mut().zip(best) {
                    *coordinate = best_coordinate + 0.5 * (*coordinate - best_coordinate);
                }
                entry.1 = cost(&entry.0);
            }
        }
    }
}

/// The weights of the documented design: Q = diag(20000, 100, 0, 0) on (p, θ, ṗ, θ̇), R = 1
/// on the command (counts²), at T = 1 ms, for the plant's defaults.
pub fn documented_design() -> (LinearPlant, Vector4<f64>, Gains) {
    let plant = LinearPlant::default();
    let (k, gains) = lqr_design(&plant).expect("the default plant is stabilisable");
    (plant, k, gains)
}

/// The documented LQR weights for any plant: K and its Fig. 5 gains.
pub fn lqr_design(plant: &LinearPlant) -> Result<(Vector4<f64>, Gains), NoSolution> {
    let (ad, bd) = plant.discrete(1e-3);
    let q = Matrix4::from_diagonal(&Vector4::new(20000.0, 100.0, 0.0, 0.0));
    let k = lqr(&ad, &bd, &q, 1.0)?;
    Ok((k, fig5_gains(&k, plant)))
}

/// The battery voltages a design must balance between: a VEX 7.2 V NiMH pack reads about
/// 8.4 V off the charger and 6.5 V when flat (docs/plant.md, "The drive at small commands").
pub const BATTERY_RANGE: [f64; 2] = [6.5, 8.4];

/// Latency the default design keeps in reserve beyond the plant's, in samples (ms).
pub const LATENCY_RESERVE: usize = 15;

/// Nelder–Mead iterations of each of the two searches of [`retune`].
const SEARCH_ITERATIONS: usize = 300;

/// The gains `law` builds from a vector, searched from `start` first for the fastest decay
/// of the `realistic` sampled loop and its ideal twin (gains designed for exact state
/// feedback, such as LQR's, are unstable with the IR latency), then again with a third
/// loop carrying [`LATENCY_RESERVE`] more latency, so that the loop is not on the edge of
/// stability. Every mode's defaults come from here.
pub fn retune<const N: usize>(realistic: &ClosedLoop, start: [f64; N], law: impl Fn(&[f64; N]) -> Law) -> [f64; N] {
    let reserve = ClosedLoop {
        ir_latency: realistic.ir_latency + LATENCY_RESERVE,
        ..*realistic
    };
    let stable = minimise(
        |vector| worst_decay(&[*realistic, realistic.ideal()], |_| law(vector)),
        start,
        SEARCH_ITERATIONS,
    );
    minimise(
        |vector| worst_decay(&[*realistic, realistic.ideal(), reserve], |_| law(vector)),
        stable,
        SEARCH_ITERATIONS,
    )
}

/// Nelder–Mead restarted from its best point, with a fresh simplex, until a restart gains
/// less than 1e-9 (at most 8 restarts). On the non-smooth worst-decay cost one run stalls
/// where rounding puts it: 2e-9 of change in its start moved one run's answer by a factor 4
/// in k_position. Restarted, starts that differ by 1e-9 end at the same gains to 1e-5.
fn converge<const N: usize>(cost: impl Fn(&[f64; N]) -> f64, start: [f64; N]) -> [f64; N] {
    let mut best = (start, cost(&start));
    for _ in 0..8 {
        let next = minimise(&cost, best.0, SEARCH_ITERATIONS);
        let next_cost = cost(&next);
        if next_cost >= best.1 - 1e-9 {
            break;
        }
        best = (next, next_cost);
    }
    best.0
}

/// The loops a pd design must hold in: the realistic one, its ideal twin, the realistic one
/// with [`LATENCY_RESERVE`] more IR latency (the three [`retune`] weighs), and the realistic
/// one at both ends of [`BATTERY_RANGE`].
pub fn design_loops(realistic: ClosedLoop) -> [ClosedLoop; 5] {
    let reserve = ClosedLoop {
        ir_latency: realistic.ir_latency + LATENCY_RESERVE,
        ..realistic
    };
    let [flat, fresh] = realistic.battery_corners();
    [realistic, realistic.ideal(), reserve, flat, fresh]
}

/// The gains the documented derivation reaches: the LQR gains of [`documented_design`] as
/// Fig. 5 gains, [`retune`]d, then [`converge`]d on the [`design_loops`] (a battery from
/// flat to fresh must balance too).
/// (The shipped `DEFAULT_GAINS` are an earlier, unconverged result of the same search; see
/// docs/controller.md.)
pub fn default_design(plant: LinearPlant, alpha: f64) -> Result<(ClosedLoop, Gains), NoSolution> {
    let (_, lqr_gains) = lqr_design(&plant)?;
    let realistic = ClosedLoop::realistic(plant, Law::Fig5(lqr_gains), alpha);
    let to_gains = |vector: &[f64; 4]| Gains {
        k_position: vector[0],
        k_tilt: vector[1],
        k_tilt_rate: vector[2],
        k_speed: vector[3],
        command_limit: lqr_gains.command_limit,
    };
    let start = [
        lqr_gains.k_position,
        lqr_gains.k_tilt,
        lqr_gains.k_tilt_rate,
        lqr_gains.k_speed,
    ];
    let searched = retune(&realistic, start, |vector| Law::Fig5(to_gains(vector)));
    let loops = design_loops(realistic);
    let converged = converge(|vector| worst_decay(&loops, |_| Law::Fig5(to_gains(vector))), searched);
    let gains = to_gains(&converged);
    Ok((
        ClosedLoop {
            law: Law::Fig5(gains),
            ..realistic
        },
        gains,
    ))
}

/// The sampled-loop margin: spectral radius of the monodromy matrix and decay rate for
/// each extra IR latency (samples beyond the loop's own), as a Markdown table.
pub fn latency_margin_table(closed_loop: &ClosedLoop, extra_latencies: &[usize]) -> String {
    let mut table = String::from(
        "| extra IR latency | total IR latency | spectral radius per period | slowest decay rate |\n|---|---|---|---|\n",
    );
    for &extra in extra_latencies {
        let shifted = ClosedLoop {
            ir_latency: closed_loop.ir_latency + extra,
            ..*closed_loop
        };
        let period_ms = shifted.samples_per_period() as f64 * shifted.period * 1e3;
        table += &format!(
            "| {extra} ms | {} ms | {:.4} per {period_ms:.0} ms | {:+.2} 1/s |\n",
            shifted.ir_latency,
            shifted.spectral_radius(),
            shifted.decay_rate()
        );
    }
    table
}

/// The largest push at the body's centre of mass, as an impulse (N·s) spread evenly over
/// `duration` s (0: impulsive), that an *ideal* controller can still recover from: full
/// state, no delay, the command saturated where the motor controller's voltage does
/// (`command_full_scale`). Along the unstable pole λ the state's component z = w·x (w its
/// left eigenvector) obeys ż = λz + w·B_d·F + w·B·u, and can be brought back only while
/// λ|z| ≤ |w·B|·u_max. With the controller at −u_max during a push F of length T, z ends at
/// (|w·B_d|·F − |w·B|·u_max)(e^{λT} − 1)/λ, so F·T ≤ |w·B|·u_max·T·e^{λT}/((e^{λT} − 1)·|w·B_d|),
/// which tends to |w·B|·u_max/(λ·|w·B_d|) for an impulsive push.
pub fn ideal_push_limit(plant: &LinearPlant, duration: f64) -> f64 {
    let (state_matrix, command_input) = plant.continuous();
    let (_, push_input) = plant.robot.linearize(Input::Push);
    let pole = unstable_pole(&state_matrix);
    // The left eigenvector: the null direction of Aᵀ − λI, its last right singular vector.
    let shifted = state_matrix.transpose() - Matrix4::identity() * pole;
    let svd = shifted.svd(false, true);
    let v_t = svd.v_t.expect("the SVD was asked for V");
    let smallest = (0..4).min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
    let left = v_t.row(smallest.expect("four singular values")).transpose();
    let (command_gain, push_gain) = (
        left.dot(&command_input).abs(),
        left.dot(&Vector4::from(push_input)).abs(),
    );
    let catch_up = command_gain * plant.robot.motor.command_full_scale / push_gain;
    if duration > 0.0 {
        let growth = (pole * duration).exp();
        catch_up * duration * growth / (growth - 1.0)
    } else {
        catch_up / pole
    }
}

/// The largest real part of the eigenvalues of A: the upright robot's falling mode.
fn unstable_pole(state_matrix: &Matrix4<f64>) -> f64 {
    state_matrix
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::{DEFAULT_ALPHA, DEFAULT_GAINS};
    use crate::testing::close;

    fn realistic(gains: Gains) -> ClosedLoop {
        ClosedLoop::realistic(LinearPlant::default(), Law::Fig5(gains), DEFAULT_ALPHA)
    }

    /// The extra latencies of the margin table in docs/controller.md, ms.
    const MARGIN_TABLE_EXTRAS: [usize; 8] = [0, 5, 10, 15, 20, 25, 30, 38];

    #[test]
    fn linear_model_has_the_motor_and_the_papers_gravity_terms() {
        let (a, b) = LinearPlant::default().continuous();
        // Gravity terms as in the paper's A; back-EMF adds strong damping on ṗ.
        assert!((a[(2, 1)] - 2.6727).abs() < 1e-4 && (a[(3, 1)] - 31.1818).abs() < 1e-4);
        assert!(a[(2, 2)] < -200.0, "back-EMF damping {}", a[(2, 2)]);
        assert!(
            b[2] > 0.0 && b[3] > 0.0,
            "a positive command accelerates towards +p and tips the body back"
        );
        let mut poles: Vec<f64> = a.complex_eigenvalues().iter().map(|z| z.re).collect();
        poles.sort_by(f64::total_cmp);
        for (pole, expected) in poles.iter().zip([-298.97, -4.276, 0.0, 4.311]) {
            assert!((pole - expected).abs() < 1e-2, "open-loop poles {poles:?}");
        }
    }

    /// The shipped gains are tested by what they do, not by the digits a Nelder–Mead search
    /// reaches: in the three loops the search weighs (realistic, ideal, with the latency
    /// reserve) they meet the design goal, a worst decay faster than −1 1/s; they are stable
    /// from a flat to a fresh battery; and the converged derivation does at least as well
    /// in all of the design's loops.
    #[test]
    fn documented_derivation_meets_the_design_goal_and_the_defaults_do_too() {
        let (_, k, lqr_gains) = documented_design();
        let (realistic, g) = default_design(LinearPlant::default(), DEFAULT_ALPHA).unwrap();
        println!("K = {:?}, LQR gains = {lqr_gains:?}, searched = {g:?}", k.as_slice());
        assert_eq!(realistic.law, Law::Fig5(g), "the loop returned runs the gains returned");
        assert_eq!((realistic.ir_hold, realistic.ir_latency), (38, 38));
        let loops = design_loops(realistic);
        let shipped_searched = worst_decay(&loops[..3], |_| Law::Fig5(DEFAULT_GAINS));
        assert!(
            shipped_searched < -1.0,
            "the shipped gains decay at {shipped_searched} 1/s in the worst of the searched loops"
        );
        let (derived, shipped) = (
            worst_decay(&loops, |_| Law::Fig5(g)),
            worst_decay(&loops, |_| Law::Fig5(DEFAULT_GAINS)),
        );
        println!("worst decay: derived {derived} 1/s, shipped {shipped} 1/s");
        assert!(
            shipped < 0.0,
            "the shipped gains are unstable at a battery end: {shipped} 1/s"
        );
        assert!(derived <= shipped, "derived {derived} 1/s, shipped {shipped} 1/s");
        let d = DEFAULT_GAINS;
        // Signs (docs/controller.md): k_position, k_tilt, k_tilt_rate < 0 < k_speed, both sets.
        for gains in [d, g] {
            assert!(gains.k_position < 0.0 && gains.k_tilt < 0.0 && gains.k_tilt_rate < 0.0 && gains.k_speed > 0.0);
        }
    }

    #[test]
    fn an_lqr_of_a_plant_it_cannot_stabilise_is_an_error() {
        let mut plant = LinearPlant::default();
        plant.robot.motor.battery_voltage = 0.0;
        let (ad, bd) = plant.discrete(1e-3);
        let q = Matrix4::from_diagonal(&Vector4::new(20000.0, 100.0, 0.0, 0.0));
        assert!(lqr(&ad, &bd, &q, 1.0).is_err(), "no input reaches the unstable tilt");
    }

    #[test]
    fn ideal_push_limit_of_the_tutorial_cart_worked_by_hand() {
        // Impulsive: |w·B|·84/(λ·|w·B_d|); over 0.1 s larger by 0.1·λ·e^{0.1λ}/(e^{0.1λ} − 1).
        let plant = LinearPlant::default();
        let (impulsive, spread) = (ideal_push_limit(&plant, 0.0), ideal_push_limit(&plant, 0.1));
        let pole: f64 = 4.311;
        let factor = 0.1 * pole * (0.1 * pole).exp() / ((0.1 * pole).exp() - 1.0);
        println!("ideal saturated controller: {impulsive:.4} N·s impulsive, {spread:.4} N·s over 0.1 s");
        assert!(
            (spread / impulsive - factor).abs() < 1e-3,
            "{spread} / {impulsive} vs {factor}"
        );
        assert!((0.1..0.2).contains(&impulsive), "{impulsive}");
    }

    /// The impulsive limit |w·B|·u_max/(λ·|w·B_d|) with the left eigenvector w found
    /// apart from the SVD: inverse iteration on Aᵀ just beside the unstable pole.
    #[test]
    fn the_impulsive_push_limit_follows_the_unstable_modes_left_eigenvector() {
        let plant = LinearPlant::default();
        let (a, b) = plant.continuous();
        let (_, push) = plant.robot.linearize(Input::Push);
        let pole = unstable_pole(&a);
        let near = (a.transpose() - Matrix4::identity() * (pole + 1e-6))
            .try_inverse()
            .unwrap();
        let mut w = Vector4::new(1.0, 1.0, 1.0, 1.0);
        for _ in 0..20 {
            w = (near * w).normalize();
        }
        assert!(
            (a.transpose() * w - w * pole).norm() < 1e-9,
            "w is the left eigenvector"
        );
        let expected =
            w.dot(&b).abs() * plant.robot.motor.command_full_scale / (pole * w.dot(&Vector4::from(push)).abs());
        let limit = ideal_push_limit(&plant, 0.0);
        assert!((limit - expected).abs() < 1e-9 * expected, "{limit} vs {expected}");
    }

    #[test]
    fn lqr_gains_lose_stability_with_the_ir_latency() {
        let (_, _, lqr_gains) = documented_design();
        let prompt = ClosedLoop {
            ir_latency: 0,
            motor_refresh: 1,
            ..realistic(lqr_gains)
        };
        let radius = |latency: usize| {
            ClosedLoop {
                ir_latency: latency,
                ..prompt
            }
            .spectral_radius()
        };
        println!(
            "LQR gains: spectral radius {} at 0 ms, {} at 19 ms, {} at 38 ms",
            radius(0),
            radius(19),
            radius(38)
        );
        assert!(radius(0) < 1.0 && radius(19) > 1.0 && radius(38) > 1.0);
    }

    #[test]
    fn default_gains_are_stable_with_every_effect_and_latency_to_spare() {
        let l = realistic(DEFAULT_GAINS);
        let reserve = ClosedLoop {
            ir_latency: l.ir_latency + LATENCY_RESERVE,
            ..l
        };
        for (name, closed_loop) in [("ideal", l.ideal()), ("realistic", l), ("reserve", reserve)] {
            let rho = closed_loop.spectral_radius();
            println!(
                "{name}: spectral radius {rho:.6}, decay rate {:.3} 1/s",
                closed_loop.decay_rate()
            );
            assert!(
                closed_loop.decay_rate() < -1.0,
                "{name}: slowest mode too slow, spectral radius {rho}"
            );
        }
        // Without the motor's back-EMF the same gains would be a different loop: the model matters.
        let (a, _) = LinearPlant::default().continuous();
        assert!(a[(2, 2)] < -100.0);
    }

    #[test]
    fn docs_show_the_latency_margin_of_the_default_gains() {
        let table = latency_margin_table(&realistic(DEFAULT_GAINS), &MARGIN_TABLE_EXTRAS);
        assert_eq!(table.lines().count(), 2 + MARGIN_TABLE_EXTRAS.len(), "{table}");
        let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/controller.md")).unwrap();
        assert!(
            docs.contains(&table),
            "docs/controller.md should contain the table:\n{table}"
        );
    }

    #[test]
    fn the_shipped_lqr_and_pid_defaults_balance_the_realistic_loop() {
        // The table's defaults of each mode, on the loop with every effect (the gains
        // `cargo robot design --defaults` wrote into mode_defaults.rs).
        for mode in [2, 3] {
            let mut settings = fmi2_export::instance::Saved::<crate::PdController>::fresh()
                .model
                .settings;
            settings.mode = mode;
            let closed_loop = ClosedLoop::realistic(LinearPlant::default(), Law::of(&settings), DEFAULT_ALPHA);
            let rho = closed_loop.spectral_radius();
            println!(
                "mode {mode}: spectral radius {rho:.6}, decay rate {:.3} 1/s",
                closed_loop.decay_rate()
            );
            assert!(rho < 1.0, "mode {mode}: spectral radius {rho}");
        }
    }

    /// Fig. 5's law on the sensor signals of a state, as its doc writes it:
    /// −k_position·(p + rθ) + k_tilt·2aθ + k_tilt_rate·2aθ̇ + k_speed·(ṗ + rθ̇).
    fn fig5_command(gains: &Gains, plant: &LinearPlant, x: &Vector4<f64>) -> f64 {
        let (r, two_a) = (plant.wheel_radius(), 2.0 * plant.ir_sensor_distance);
        -gains.k_position * (x[0] + r * x[1])
            + gains.k_tilt * two_a * x[1]
            + gains.k_tilt_rate * two_a * x[3]
            + gains.k_speed * (x[2] + r * x[3])
    }

    #[test]
    fn fig5_gains_realise_the_state_feedback_on_every_state() {
        let plant = LinearPlant::default();
        let k = Vector4::new(-3.0, -70.0, -11.0, -5.0);
        let gains = fig5_gains(&k, &plant);
        for x in [
            Vector4::new(1.0, 0.0, 0.0, 0.0),
            Vector4::new(0.0, 1.0, 0.0, 0.0),
            Vector4::new(0.0, 0.0, 1.0, 0.0),
            Vector4::new(0.0, 0.0, 0.0, 1.0),
            Vector4::new(0.2, -0.05, 0.3, 0.7),
        ] {
            let (fig5, state_feedback) = (fig5_command(&gains, &plant, &x), -k.dot(&x));
            assert!(close(fig5, state_feedback), "x = {x:?}: {fig5} vs {state_feedback}");
        }
        assert_eq!(gains.command_limit, 127.0);
    }

    #[test]
    fn the_input_gain_scales_the_battery_and_with_it_only_the_command_column() {
        let nominal = realistic(DEFAULT_GAINS);
        let (a, b) = nominal.plant.continuous();
        let halved = nominal.with_input_gain(0.5);
        assert_eq!(halved.plant.robot.motor.battery_voltage, 3.6);
        let (a_half, b_half) = halved.plant.continuous();
        assert!(
            (a_half - a).abs().max() < 1e-12,
            "the back-EMF damping does not depend on the battery"
        );
        assert!(
            (b_half - b * 0.5).abs().max() < 1e-12 * b.abs().max(),
            "{b_half} vs {b}"
        );
        // The corners are the battery range's voltages, from any nominal voltage.
        let mut charged = nominal;
        charged.plant.robot.motor.battery_voltage = 8.0;
        for closed_loop in [nominal, charged] {
            let volts = closed_loop
                .battery_corners()
                .map(|c| c.plant.robot.motor.battery_voltage);
            assert!(
                close(volts[0], BATTERY_RANGE[0]) && close(volts[1], BATTERY_RANGE[1]),
                "{volts:?}"
            );
        }
    }

    #[test]
    fn the_ideal_loop_reads_and_commands_every_sample_without_latency() {
        let ideal = realistic(DEFAULT_GAINS).ideal();
        assert_eq!((ideal.ir_hold, ideal.ir_latency, ideal.motor_refresh), (1, 0, 1));
        assert_eq!(
            (ideal.samples_per_period(), ideal.monodromy().nrows()),
            (1, CLOSED_LOOP_STATES - 2)
        );
    }

    /// One sample of the loop worked from the doc comments, on any prior `state`
    /// (IR reading arriving, no latency): the sensor signals d = 2aθ and x = p + rθ, the
    /// paper's filters y = α·y + (1 − α)/T·(input − previous input), then each law's
    /// command on them (for `lqr`/`pid`: θ̂ = d/2a, θ̂̇ = y_d/2a, p̂ = x − rθ̂,
    /// ṗ̂ = y_v − rθ̂̇, integrals of −p̂ and −θ̂ over T). Returns the command and the
    /// two integrals after the sample.
    fn one_sample_by_hand(closed_loop: &ClosedLoop, state: &DVector<f64>) -> [f64; 3] {
        let plant = closed_loop.plant;
        let (r, two_a, alpha, period) = (
            plant.wheel_radius(),
            2.0 * plant.ir_sensor_distance,
            closed_loop.alpha,
            closed_loop.period,
        );
        let (d, x) = (two_a * state[1], state[0] + r * state[1]);
        let y_d = alpha * state[TILT_FILTER] + (1.0 - alpha) / period * (d - state[TILT_BEFORE]);
        let y_v = alpha * state[SPEED_FILTER] + (1.0 - alpha) / period * (x - state[POSITION_BEFORE]);
        match closed_loop.law {
            Law::Fig5(g) => [
                -g.k_position * x + g.k_tilt * d + g.k_tilt_rate * y_d + g.k_speed * y_v,
                0.0,
                0.0,
            ],
            Law::State(law) => {
                let (angle, rate) = (d / two_a, y_d / two_a);
                let estimate = [x - r * angle, angle, y_v - r * rate, rate];
                let position_integral = state[POSITION_INTEGRAL] - estimate[0] * period;
                let tilt_integral = state[TILT_INTEGRAL] - angle * period;
                let feedback: f64 = law.k.iter().zip(estimate).map(|(k, e)| k * e).sum();
                let command = -feedback + law.ki_position * position_integral + law.ki_tilt * tilt_integral;
                [command, position_integral, tilt_integral]
            }
        }
    }

    #[test]
    fn one_sample_of_the_loop_is_the_controller_worked_by_hand() {
        let pid = Law::State(StateLaw {
            k: [-2.0, -60.0, -3.0, -4.0],
            ki_position: -1.5,
            ki_tilt: 7.0,
        });
        for law in [Law::Fig5(DEFAULT_GAINS), pid] {
            let closed_loop = ClosedLoop::realistic(LinearPlant::default(), law, DEFAULT_ALPHA).ideal();
            let state = DVector::from_fn(CLOSED_LOOP_STATES, |i, _| {
                0.1 * (i as f64 + 1.0) * (-1.0_f64).powi(i as i32)
            });
            let [command, position_integral, tilt_integral] = one_sample_by_hand(&closed_loop, &state);
            for motor_takes in [true, false] {
                let next = closed_loop.step_matrix(true, motor_takes) * &state;
                assert!(close(next[COMMAND], command), "{law:?}: {} vs {command}", next[COMMAND]);
                if let Law::State(_) = law {
                    assert!(close(next[POSITION_INTEGRAL], position_integral));
                    assert!(close(next[TILT_INTEGRAL], tilt_integral));
                }
                // The plant moves under the command the motor controller holds or takes.
                let applied = state[if motor_takes { COMMAND } else { MOTOR_HELD }];
                let (ad, bd) = closed_loop.plant.discrete(closed_loop.period);
                let plant_next = ad * state.fixed_rows::<4>(0) + bd * applied;
                assert!((next.fixed_rows::<4>(0) - plant_next).abs().max() < 1e-12);
                assert_eq!(next[MOTOR_HELD], applied);
            }
        }
    }

    /// The monodromy matrix is the period's steps in order, a reading arriving at every
    /// sample k·ir_hold + ir_latency (its doc), here with a latency that is no multiple of
    /// the hold and a motor refresh that divides neither.
    #[test]
    fn the_monodromy_takes_each_reading_where_its_latency_brings_it() {
        let closed_loop = ClosedLoop {
            ir_hold: 5,
            ir_latency: 23,
            motor_refresh: 4,
            ..realistic(DEFAULT_GAINS)
        };
        assert_eq!(closed_loop.samples_per_period(), 20);
        let arrives = |sample: usize| (sample as i64 - 23).rem_euclid(5) == 0;
        assert_eq!((0..20).filter(|&s| arrives(s)).collect::<Vec<_>>(), [3, 8, 13, 18]);
        let n = CLOSED_LOOP_STATES + 23;
        let by_hand = (0..20).fold(DMatrix::identity(n, n), |phi, sample| {
            closed_loop.step_matrix(arrives(sample), sample % 4 == 0) * phi
        });
        let by_hand = closed_loop
            .law
            .without_unused_integrals(by_hand, [POSITION_INTEGRAL, TILT_INTEGRAL]);
        assert_eq!(closed_loop.monodromy(), by_hand);
    }

    #[test]
    fn the_first_simplex_scales_each_coordinate_by_1_2_or_sets_a_zero_to_1() {
        // No iteration: the best of `first` and the vertices one coordinate off it.
        assert_eq!(minimise(|x: &[f64; 2]| -x[1], [0.0, 2.0], 0), [0.0, 2.0 * 1.2]);
        assert_eq!(minimise(|x: &[f64; 2]| -x[0], [0.0, 2.0], 0), [1.0, 2.0]);
        assert_eq!(minimise(|x: &[f64; 2]| x[0] + x[1], [0.0, 2.0], 0), [0.0, 2.0]);
    }

    #[test]
    fn nelder_mead_finds_the_minimum_of_a_bowl() {
        let bowl = |x: &[f64; 3]| (x[0] - 1.0).powi(2) + 10.0 * (x[1] + 2.0).powi(2) + (x[2] - 3.0).powi(2) * 0.5;
        let found = minimise(bowl, [0.3, 0.4, 0.5], SEARCH_ITERATIONS);
        for (got, expected) in found.iter().zip([1.0, -2.0, 3.0]) {
            assert!((got - expected).abs() < 1e-6, "{found:?}");
        }
        let few = minimise(bowl, [0.3, 0.4, 0.5], 10);
        assert!(
            bowl(&few) < bowl(&[0.3, 0.4, 0.5]) && bowl(&few) > bowl(&found),
            "{few:?}"
        );
    }

    /// One step on the simplex a = (1, 1), b = (2, 1), w = (1, 2) (costs 0, 1, 3), whose
    /// trial points are exact: the reflection r = (2, 0), the expansion e = (2.5, −1), the
    /// contraction k = (1.25, 1.5), and the shrunk b, w = (1.5, 1), (1, 1.5). `trials` are
    /// the costs of the points the step may ask for; any other point asked for fails.
    fn one_step(trials: &[([f64; 2], f64)]) -> Vec<[f64; 2]> {
        let known = [([1.0, 1.0], 0.0), ([2.0, 1.0], 1.0), ([1.0, 2.0], 3.0)];
        let cost = |p: &[f64; 2]| {
            let found = known.iter().chain(trials).find(|(q, _)| q == p);
            found.unwrap_or_else(|| panic!("the step asked for {p:?}")).1
        };
        // Unsorted: the step sorts by cost first.
        let mut simplex = [[1.0, 2.0], [2.0, 1.0], [1.0, 1.0]].map(|v| (v, cost(&v)));
        nelder_mead_iteration(&mut simplex, &cost);
        simplex.iter().map(|(vertex, _)| *vertex).collect()
    }

    #[test]
    fn a_nelder_mead_step_reflects_expands_contracts_or_shrinks_by_the_rules() {
        let (a, b) = ([1.0, 1.0], [2.0, 1.0]);
        let (r, e, k) = ([2.0, 0.0], [2.5, -1.0], [1.25, 1.5]);
        // r better than the best: expanded, e kept when better still, else r.
        assert_eq!(one_step(&[(r, -1.0), (e, -2.0)]), [a, b, e]);
        assert_eq!(one_step(&[(r, -1.0), (e, -1.0)]), [a, b, r]);
        // r no better than the best but better than the second worst: r, without expanding.
        assert_eq!(one_step(&[(r, 0.5)]), [a, b, r]);
        assert_eq!(one_step(&[(r, 0.0)]), [a, b, r], "a tie with the best is not expanded");
        // r no better than the second worst: contracted, k kept when better than w.
        assert_eq!(one_step(&[(r, 1.0), (k, 2.5)]), [a, b, k], "a tie with b is contracted");
        assert_eq!(one_step(&[(r, 2.0), (k, 2.5)]), [a, b, k]);
        // k no better than w: every vertex halfway to the best.
        let (b_shrunk, w_shrunk) = ([1.5, 1.0], [1.0, 1.5]);
        let trials = [(r, 2.0), (k, 3.0), (b_shrunk, 0.7), (w_shrunk, 0.8)];
        assert_eq!(one_step(&trials), [a, b_shrunk, w_shrunk]);
    }

    /// Far from the minimum a reflection better than the best vertex is expanded, so the
    /// simplex doubles its stride: 20 steps travel from 1 past 100 (reflections alone, of
    /// the first simplex's 0.2, would reach about 5).
    #[test]
    fn nelder_mead_expands_towards_a_far_minimum() {
        let found = minimise(|x: &[f64; 1]| (x[0] - 1000.0).powi(2), [1.0], 20);
        assert!(found[0] > 100.0, "{found:?}");
    }

    #[test]
    fn the_worst_decay_is_that_of_the_law_asked_for_on_the_slowest_loop() {
        let wrong = Gains {
            k_tilt: -DEFAULT_GAINS.k_tilt,
            ..DEFAULT_GAINS
        };
        let loops = [realistic(DEFAULT_GAINS), realistic(DEFAULT_GAINS).ideal()];
        let decays = loops.map(|l| {
            ClosedLoop {
                law: Law::Fig5(wrong),
                ..l
            }
            .decay_rate()
        });
        assert_eq!(worst_decay(&loops, |_| Law::Fig5(wrong)), decays[0].max(decays[1]));
        assert!(worst_decay(&loops, |_| Law::Fig5(wrong)) > 0.0);
    }

    #[test]
    fn the_design_loops_are_the_realistic_one_its_ideal_twin_the_reserve_and_the_battery_ends() {
        let base = realistic(DEFAULT_GAINS);
        let loops = design_loops(base);
        let fields = |l: &ClosedLoop| {
            (
                l.ir_hold,
                l.ir_latency,
                l.motor_refresh,
                l.plant.robot.motor.battery_voltage,
            )
        };
        let nominal = base.plant.robot.motor.battery_voltage;
        assert_eq!(
            loops.each_ref().map(fields),
            [
                (38, 38, 20, nominal),
                (1, 0, 1, nominal),
                (38, 38 + LATENCY_RESERVE, 20, nominal),
                (38, 38, 20, nominal * (BATTERY_RANGE[0] / nominal)),
                (38, 38, 20, nominal * (BATTERY_RANGE[1] / nominal)),
            ]
        );
    }

    /// retune is its doc's two searches: first the loop and its ideal twin, then from there
    /// with the reserve loop, [`LATENCY_RESERVE`] samples more IR latency, as well. On a
    /// loop of one sample a period (a reading and a command every sample, 2 samples of
    /// latency) so that it takes a second, on the two tilt gains.
    #[test]
    fn retune_searches_the_loop_and_its_ideal_twin_then_adds_the_reserve() {
        let quick = ClosedLoop {
            ir_hold: 1,
            ir_latency: 2,
            motor_refresh: 1,
            ..realistic(DEFAULT_GAINS)
        };
        let law = |v: &[f64; 2]| {
            Law::Fig5(Gains {
                k_tilt: v[0],
                k_tilt_rate: v[1],
                ..DEFAULT_GAINS
            })
        };
        let start = [DEFAULT_GAINS.k_tilt, DEFAULT_GAINS.k_tilt_rate];
        let reserve = ClosedLoop {
            ir_latency: 2 + LATENCY_RESERVE,
            ..quick
        };
        let two = |v: &[f64; 2]| worst_decay(&[quick, quick.ideal()], |_| law(v));
        let three = |v: &[f64; 2]| worst_decay(&[quick, quick.ideal(), reserve], |_| law(v));
        let expected = minimise(three, minimise(two, start, SEARCH_ITERATIONS), SEARCH_ITERATIONS);
        let retuned = retune(&quick, start, law);
        assert_eq!(retuned, expected);
        assert!(
            three(&retuned) < three(&start),
            "{} vs {}",
            three(&retuned),
            three(&start)
        );
    }

    /// Restarts end at the first that gains less than 1e-9: on a bowl the first run reaches
    /// the bottom, so the second gains nothing and is the last (two runs' evaluations, where
    /// eight restarts would take four times as many).
    #[test]
    fn converge_restarts_until_a_restart_gains_nothing() {
        let evaluations = std::cell::Cell::new(0);
        let bowl = |x: &[f64; 2]| {
            evaluations.set(evaluations.get() + 1);
            (x[0] - 1.0).powi(2) + 4.0 * (x[1] + 0.5).powi(2) + 1.0
        };
        let found = converge(bowl, [3.0, 2.0]);
        assert!(
            (found[0] - 1.0).abs() < 1e-6 && (found[1] + 0.5).abs() < 1e-6,
            "{found:?}"
        );
        let converged = evaluations.replace(0);
        minimise(bowl, [3.0, 2.0], SEARCH_ITERATIONS);
        let one_run = evaluations.get();
        assert!(converged < 4 * one_run, "{converged} evaluations, {one_run} in one run");
    }

    #[test]
    fn unstable_gains_are_detected() {
        // Positive tilt gain (driving away from the lean) must come out unstable.
        let wrong = Gains {
            k_tilt: -DEFAULT_GAINS.k_tilt,
            ..DEFAULT_GAINS
        };
        assert!(realistic(wrong).spectral_radius() > 1.0);
    }

    #[test]
    fn search_does_not_make_the_loop_slower() {
        let loops = [realistic(DEFAULT_GAINS)];
        let before = loops[0].decay_rate();
        let d = DEFAULT_GAINS;
        let to_law = |v: &[f64; 4]| {
            Law::Fig5(Gains {
                k_position: v[0],
                k_tilt: v[1],
                k_tilt_rate: v[2],
                k_speed: v[3],
                ..d
            })
        };
        let cost = |v: &[f64; 4]| worst_decay(&loops, |_| to_law(v));
        let found = minimise(cost, [d.k_position, d.k_tilt, d.k_tilt_rate, d.k_speed], 40);
        let after = cost(&found);
        assert!(after <= before + 1e-12, "{before} -> {after}");
    }
}
