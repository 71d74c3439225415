//! The design of `cargo robot design`: linearise the plant's own equations at upright
//! (`Robot::linearize`), the continuous LQR, the discrete LQR at the controller's sample
//! period (ZOH), the LQI of the `pid` mode (the same plant with the integral of p), and
//! the check of each law in the loop as it is sampled (`pd_controller::design::ClosedLoop`,
//! the one model of the loop: IR hold and latency, motor refresh, filters, one-step delay),
//! and the search that retunes the `lqr`/`pid` laws for that loop.

use crate::setup::Setup;
use nalgebra::{Complex, DMatrix};
use pd_controller::design::{ClosedLoop, Law, StateLaw, retune, zoh};
use pd_controller::modes::{PidGains, StateGains};
use pd_controller::riccati::{Solution, care, dare};
use robot_physics::robot::Input;

/// The weights: Q = diag(q) on (p, θ, ṗ, θ̇), R on the input, and, for the `pid` mode's
/// LQI, the weight on ∫p dt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    pub q: [f64; 4],
    pub r: f64,
    pub integral: f64,
}

/// The weights of the default gains: the PD derivation's Q = diag(20000, 100, 0, 0),
/// R = 1 count², and 20000 on ∫p (an integral time of a few seconds).
pub const DEFAULT_WEIGHTS: Weights = Weights {
    q: [20000.0, 100.0, 0.0, 0.0],
    r: 1.0,
    integral: 20000.0,
};

/// A law in the loop as it is sampled: spectral radius over the loop's period (the common
/// period of IR hold and motor refresh, `samples` controller samples), decay rate.
#[derive(Clone, Copy, Debug)]
pub struct Check {
    pub spectral_radius: f64,
    pub decay_rate: f64,
    pub samples: usize,
}

impl Check {
    pub fn of(closed_loop: &ClosedLoop) -> Check {
        Check {
            spectral_radius: closed_loop.spectral_radius(),
            decay_rate: closed_loop.decay_rate(),
            samples: closed_loop.samples_per_period(),
        }
    }
}

/// What the motor-command design gives beyond the LQR: the modes' gains, retuned for the
/// sampled loop, with their checks, and the checks of the laws as designed.
#[derive(Clone, Debug)]
pub struct ModeGains {
    pub lqr: StateGains,
    pub lqr_check: Check,
    pub pid: PidGains,
    pub pid_check: Check,
    /// The discrete LQR and the LQI in the sampled loop, before the search.
    pub designed_lqr_check: Check,
    pub designed_pid_check: Check,
    /// The controller's `pd` gains (its defaults, or the parameter files') in the same loop.
    pub pd_check: Check,
}

/// Every result of one design.
#[derive(Clone, Debug)]
pub struct Design {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub continuous: Solution,
    pub period: f64,
    pub discrete: Solution,
    /// Only for the motor command (u in counts): the gains the controller FMU takes.
    pub modes: Option<ModeGains>,
}

/// Poles sorted by real part, then imaginary part.
pub fn poles(matrix: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut poles: Vec<Complex<f64>> = matrix.complex_eigenvalues().iter().copied().collect();
    poles.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    poles
}

fn weight_matrix(diagonal: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(diagonal))
}

/// The linearised plant for `input`: (A, B) of ẋ = A x + B u on (p, θ, ṗ, θ̇).
pub fn linear_plant(setup: &Setup, input: Input) -> (DMatrix<f64>, DMatrix<f64>) {
    let (a, b) = setup.robot.linearize(input);
    (
        DMatrix::from_fn(4, 4, |i, j| a[i][j]),
        DMatrix::from_column_slice(4, 1, &b),
    )
}

/// The whole design for `input` at the setup's sample period.
pub fn design(setup: &Setup, input: Input, weights: &Weights) -> Result<Design, String> {
    let (a, b) = linear_plant(setup, input);
    let (q, r) = (weight_matrix(&weights.q), weight_matrix(&[weights.r]));
    let continuous = care(&a, &b, &q, &r).map_err(|e| format!("continuous LQR: {e}"))?;
    let period = setup.sample_period;
    let (ad, bd) = zoh(&a, &b, period);
    let discrete = dare(&ad, &bd, &q, &r).map_err(|e| format!("discrete LQR: {e}"))?;
    let modes = match input {
        Input::MotorCommand => Some(mode_gains(setup, &ad, &bd, &discrete, weights)?),
        Input::ExternalForce | Input::Push => None,
    };
    Ok(Design {
        a,
        b,
        continuous,
        period,
        discrete,
        modes,
    })
}

/// The discrete LQI of the `pid` mode: the plant with ∫p as a fifth state, z' = z + T·p,
/// weighted by `weights.integral`.
fn lqi(ad: &DMatrix<f64>, bd: &DMatrix<f64>, period: f64, weights: &Weights) -> Result<Solution, String> {
    let mut a_integral = DMatrix::identity(5, 5);
    a_integral.view_mut((0, 0), (4, 4)).copy_from(ad);
    a_integral[(4, 0)] = period;
    let b_integral = bd.clone().insert_row(4, 0.0);
    let mut diagonal = weights.q.to_vec();
    diagonal.push(weights.integral);
    dare(
        &a_integral,
        &b_integral,
        &weight_matrix(&diagonal),
        &weight_matrix(&[weights.r]),
    )
    .map_err(|e| format!("discrete LQI of the pid mode: {e}"))
}

/// The `lqr` law on the estimate from a vector (K).
fn lqr_law(vector: &[f64; 4]) -> Law {
    Law::State(StateLaw {
        k: *vector,
        ki_position: 0.0,
        ki_tilt: 0.0,
    })
}

/// The `pid` law from a vector (K, then ki_position; the tilt integral stays 0).
fn pid_law(vector: &[f64; 5]) -> Law {
    Law::State(StateLaw {
        k: [vector[0], vector[1], vector[2], vector[3]],
        ki_position: vector[4],
        ki_tilt: 0.0,
    })
}

/// The `lqr` gains (the discrete K) and the `pid` gains (the LQI with ∫p), each checked in
/// the sampled loop as designed, then [`retune`]d for it (the LQR assumes exact, prompt
/// state: with the 38 ms IR latency it is unstable).
fn mode_gains(
    setup: &Setup,
    ad: &DMatrix<f64>,
    bd: &DMatrix<f64>,
    discrete: &Solution,
    weights: &Weights,
) -> Result<ModeGains, String> {
    let lqi = lqi(ad, bd, setup.sample_period, weights)?;
    let designed_lqr: [f64; 4] = std::array::from_fn(|i| discrete.gain[i]);
    let designed_pid: [f64; 5] = std::array::from_fn(|i| lqi.gain[i]);
    let designed_lqr_loop = setup.closed_loop(lqr_law(&designed_lqr));
    let designed_pid_loop = setup.closed_loop(pid_law(&designed_pid));
    let k = retune(&designed_lqr_loop, designed_lqr, lqr_law);
    // The LQI as designed is too far from stable for the search to start there: start from
    // the retuned lqr K with the LQI's integral time (ki_position / k_position kept).
    let integral = designed_pid[4] * k[0] / designed_pid[0];
    let p = retune(&designed_pid_loop, [k[0], k[1], k[2], k[3], integral], pid_law);
    Ok(ModeGains {
        lqr: StateGains {
            k_position: k[0],
            k_tilt: k[1],
            k_speed: k[2],
            k_tilt_rate: k[3],
        },
        lqr_check: Check::of(&setup.closed_loop(lqr_law(&k))),
        pid: PidGains {
            kp_position: p[0],
            ki_position: p[4],
            kd_position: p[2],
            kp_tilt: p[1],
            ki_tilt: 0.0,
            kd_tilt: p[3],
        },
        pid_check: Check::of(&setup.closed_loop(pid_law(&p))),
        designed_lqr_check: Check::of(&designed_lqr_loop),
        designed_pid_check: Check::of(&designed_pid_loop),
        pd_check: Check::of(&setup.closed_loop(Law::Fig5(setup.pd_gains))),
    })
}
