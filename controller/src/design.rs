//! The derivation of the default gains (docs/controller.md explains every step).
//!
//! 1. [`LinearPlant::continuous`]: the plant's own equations (`robot-physics`) linearised at upright,
//!    driven by the two motors (voltage per command count, back-EMF included), state
//!    (p, θ, ṗ, θ̇), input the motor command in VEX counts (linear range |u| < 84).
//! 2. [`lqr`]: discrete LQR at the sample period (ZOH), u = −K·x.
//! 3. [`fig5_gains`]: K mapped onto the four gains of Fig. 5 through the sensor gains
//!    d ≈ 2aθ, x ≈ p + rθ, v ≈ ṗ + rθ̇, d' ≈ 2aθ̇.
//! 4. [`closed_loop`]: the *real* sampled loop: plant ZOH, IR sample-and-hold every
//!    `ir_hold` samples, the two filtered differentiators (eq. 2) and the one-sample delay
//!    of a fixed-step co-simulation, as a periodic linear system; its monodromy matrix
//!    over one IR period decides stability ([`ClosedLoop::spectral_radius`]).
//! 5. [`search`]: when the LQR gains do not survive the differentiator lag, a Nelder–Mead
//!    search on the four gains for the fastest decay of that periodic closed loop.

use crate::algorithm::Gains;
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

    /// Zero-order-hold discretisation at `period`: the exponential of [[A, B], [0, 0]]·T.
    pub fn discrete(&self, period: f64) -> (Matrix4<f64>, Vector4<f64>) {
        let (state_matrix, input_vector) = self.continuous();
        let mut augmented = DMatrix::zeros(5, 5);
        augmented.view_mut((0, 0), (4, 4)).copy_from(&(state_matrix * period));
        augmented.view_mut((0, 4), (4, 1)).copy_from(&(input_vector * period));
        let exponential = augmented.exp();
        (
            exponential.fixed_view::<4, 4>(0, 0).into_owned(),
            exponential.fixed_view::<4, 1>(0, 4).into_owned(),
        )
    }
}

/// Discrete LQR: the K of u = −K x minimising Σ xᵀQx + R u², by iterating the Riccati
/// difference equation to its fixed point.
pub fn lqr(ad: &Matrix4<f64>, bd: &Vector4<f64>, q: &Matrix4<f64>, r: f64) -> Vector4<f64> {
    let mut cost = *q;
    for _ in 0..200_000 {
        let input_cost = bd.transpose() * cost;
        let gain = (input_cost * ad) / (r + (input_cost * bd)[0]);
        let next = q + ad.transpose() * cost * ad - ad.transpose() * cost * bd * gain;
        let change = (next - cost).abs().max() / next.abs().max();
        cost = next;
        if change < 1e-13 {
            break;
        }
    }
    let input_cost = bd.transpose() * cost;
    ((input_cost * ad) / (r + (input_cost * bd)[0])).transpose()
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

/// The sampled closed loop of plant, sensors and controller, linearised.
#[derive(Clone, Copy, Debug)]
pub struct ClosedLoop {
    pub plant: LinearPlant,
    pub gains: Gains,
    pub alpha: f64,
    /// Controller sample period T (= t_d), s.
    pub period: f64,
    /// The IR readings are refreshed every `ir_hold` samples and held in between
    /// (38 for the plant's 38 ms at T = 1 ms; 1 for ideal sensors).
    pub ir_hold: usize,
}

/// Closed-loop state: p, θ, ṗ, θ̇, held d, y_d, y_v, previous d, previous x, applied u.
pub const CLOSED_LOOP_STATES: usize = 10;

impl ClosedLoop {
    /// The transition matrix of one sample; `refresh` when the IR value is re-read at its start.
    ///
    /// Order of events in a fixed-step co-simulation at t_k: the plant's outputs at t_k
    /// (IR refreshed or held) go to the controller, whose step (t_k, t_k+T] runs one
    /// sample on them; its command reaches the plant at t_k+T and acts during the plant's
    /// next step. So the plant moves with the command computed one sample earlier.
    pub fn step_matrix(&self, refresh: bool) -> DMatrix<f64> {
        let (ad, bd) = self.plant.discrete(self.period);
        let (two_a, r) = (2.0 * self.plant.ir_sensor_distance, self.plant.wheel_radius());
        let (alpha, period) = (self.alpha, self.period);
        let gains = &self.gains;
        let n = CLOSED_LOOP_STATES;
        // Measured d as a row over the state (after a possible refresh), measured x.
        let mut d_row = DVector::zeros(n);
        if refresh {
            d_row[1] = two_a;
        } else {
            d_row[4] = 1.0;
        }
        let mut x_row = DVector::zeros(n);
        x_row[0] = 1.0;
        x_row[1] = r;
        let mut prev_d = DVector::zeros(n);
        prev_d[7] = 1.0;
        let mut prev_x = DVector::zeros(n);
        prev_x[8] = 1.0;
        let mut y_d = DVector::zeros(n);
        y_d[5] = alpha;
        let y_d = y_d + (&d_row - &prev_d) * ((1.0 - alpha) / period);
        let mut y_v = DVector::zeros(n);
        y_v[6] = alpha;
        let y_v = y_v + (&x_row - &prev_x) * ((1.0 - alpha) / period);
        let command =
            &x_row * (-gains.k_position) + &d_row * gains.k_tilt + &y_d * gains.k_tilt_rate + &y_v * gains.k_speed;
        let mut transition = DMatrix::zeros(n, n);
        for i in 0..4 {
            for j in 0..4 {
                transition[(i, j)] = ad[(i, j)];
            }
            transition[(i, 9)] = bd[i];
        }
        transition.set_row(4, &d_row.transpose());
        transition.set_row(5, &y_d.transpose());
        transition.set_row(6, &y_v.transpose());
        transition.set_row(7, &d_row.transpose());
        transition.set_row(8, &x_row.transpose());
        transition.set_row(9, &command.transpose());
        transition
    }

    /// The monodromy matrix: the state after one IR period from the state before it.
    pub fn monodromy(&self) -> DMatrix<f64> {
        let hold = self.ir_hold.max(1);
        let refresh = self.step_matrix(true);
        let held = self.step_matrix(false);
        let mut phi = refresh;
        for _ in 1..hold {
            phi = &held * phi;
        }
        phi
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
        self.spectral_radius().ln() / (self.ir_hold.max(1) as f64 * self.period)
    }
}

/// A point of the gain search: (k_position, k_tilt, k_tilt_rate, k_speed).
type GainVector = [f64; 4];

/// Nelder–Mead on the four gains, minimising the worst decay rate of the periodic loops
/// in `loops` (all share the gains being searched); `iterations` simplex steps.
pub fn search(loops: &[ClosedLoop], start: Gains, iterations: usize) -> Gains {
    let to_gains = |vector: &GainVector| Gains {
        k_position: vector[0],
        k_tilt: vector[1],
        k_tilt_rate: vector[2],
        k_speed: vector[3],
        command_limit: start.command_limit,
    };
    let cost = |vector: &GainVector| {
        let gains = to_gains(vector);
        loops
            .iter()
            .map(|closed_loop| ClosedLoop { gains, ..*closed_loop }.decay_rate())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let first = [start.k_position, start.k_tilt, start.k_tilt_rate, start.k_speed];
    let mut simplex: Vec<(GainVector, f64)> = vec![(first, cost(&first))];
    for axis in 0..4 {
        let mut vertex = first;
        vertex[axis] = if vertex[axis] == 0.0 { 1.0 } else { vertex[axis] * 1.2 };
        simplex.push((vertex, cost(&vertex)));
    }
    for _ in 0..iterations {
        nelder_mead_iteration(&mut simplex, &cost);
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    to_gains(&simplex[0].0)
}

/// One Nelder–Mead step on a simplex of five (vertex, cost) pairs: reflect, expand or
/// contract the worst vertex, or shrink towards the best.
fn nelder_mead_iteration(simplex: &mut [(GainVector, f64)], cost: &impl Fn(&GainVector) -> f64) {
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut centroid = [0.0; 4];
    for (vertex, _) in &simplex[..4] {
        for axis in 0..4 {
            centroid[axis] += vertex[axis] / 4.0;
        }
    }
    let worst = simplex[4];
    let along = |factor: f64| {
        let mut vertex = [0.0; 4];
        for axis in 0..4 {
            vertex[axis] = centroid[axis] + factor * (worst.0[axis] - centroid[axis]);
        }
        vertex
    };
    let reflected = along(-1.0);
    let reflected_cost = cost(&reflected);
    if reflected_cost < simplex[0].1 {
        let expanded = along(-2.0);
        let expanded_cost = cost(&expanded);
        simplex[4] = if expanded_cost < reflected_cost {
            (expanded, expanded_cost)
        } else {
            (reflected, reflected_cost)
        };
    } else if reflected_cost < simplex[3].1 {
        simplex[4] = (reflected, reflected_cost);
    } else {
        let contracted = along(0.5);
        let contracted_cost = cost(&contracted);
        if contracted_cost < worst.1 {
            simplex[4] = (contracted, contracted_cost);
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
/// on the command (counts²), at T = 1 ms.
pub fn documented_design() -> (LinearPlant, Vector4<f64>, Gains) {
    let plant = LinearPlant::default();
    let (ad, bd) = plant.discrete(1e-3);
    let q = Matrix4::from_diagonal(&Vector4::new(20000.0, 100.0, 0.0, 0.0));
    let k = lqr(&ad, &bd, &q, 1.0);
    let gains = fig5_gains(&k, &plant);
    (plant, k, gains)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::{DEFAULT_ALPHA, DEFAULT_GAINS};

    fn sampled(gains: Gains, alpha: f64, ir_hold: usize) -> ClosedLoop {
        ClosedLoop {
            plant: LinearPlant::default(),
            gains,
            alpha,
            period: 1e-3,
            ir_hold,
        }
    }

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

    #[test]
    fn documented_derivation_gives_the_default_gains() {
        let (_, k, g) = documented_design();
        println!("K = {:?}, gains = {g:?}", k.as_slice());
        let d = DEFAULT_GAINS;
        for (derived, default) in [
            (g.k_position, d.k_position),
            (g.k_tilt, d.k_tilt),
            (g.k_tilt_rate, d.k_tilt_rate),
            (g.k_speed, d.k_speed),
        ] {
            assert!(
                (derived - default).abs() < 1e-4 * default.abs(),
                "derived {derived}, default {default}"
            );
        }
        // Signs (docs/controller.md): k_position, k_tilt, k_tilt_rate < 0 < k_speed.
        assert!(d.k_position < 0.0 && d.k_tilt < 0.0 && d.k_tilt_rate < 0.0 && d.k_speed > 0.0);
    }

    #[test]
    fn default_gains_give_stable_closed_loop_eigenvalues() {
        // The sampled loop with the paper's alpha = 0.99 differentiators, the one-sample
        // co-simulation delay and the IR hold of 38 samples (realistic) or 1 (ideal).
        for hold in [1, 38] {
            let l = sampled(DEFAULT_GAINS, DEFAULT_ALPHA, hold);
            let rho = l.spectral_radius();
            println!(
                "hold {hold}: spectral radius {rho:.6} over {hold} ms, decay rate {:.3} 1/s",
                l.decay_rate()
            );
            assert!(rho < 1.0, "unstable with IR hold {hold}: spectral radius {rho}");
            assert!(l.decay_rate() < -0.5, "slowest mode too slow: {}", l.decay_rate());
        }
        // Without the motor's back-EMF the same gains would be a different loop: the model matters.
        let (a, _) = LinearPlant::default().continuous();
        assert!(a[(2, 2)] < -100.0);
    }

    #[test]
    fn unstable_gains_are_detected() {
        // Positive tilt gain (driving away from the lean) must come out unstable.
        let wrong = Gains {
            k_tilt: -DEFAULT_GAINS.k_tilt,
            ..DEFAULT_GAINS
        };
        assert!(sampled(wrong, DEFAULT_ALPHA, 38).spectral_radius() > 1.0);
    }

    #[test]
    fn search_does_not_make_the_loop_slower() {
        let loops = [sampled(DEFAULT_GAINS, DEFAULT_ALPHA, 38)];
        let before = loops[0].decay_rate();
        let found = search(&loops, DEFAULT_GAINS, 40);
        let after = ClosedLoop {
            gains: found,
            ..loops[0]
        }
        .decay_rate();
        assert!(after <= before + 1e-12, "{before} -> {after}");
    }
}
