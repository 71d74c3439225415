//! The cart-pendulum of the paper in its nonlinear form (Åström & Murray, *Feedback
//! Systems* §2.1), with θ = 0 upright.
//!
//! Convention, used everywhere in this crate: the body's centre of mass is at
//! (p − l·sinθ, l·cosθ) relative to the axle, so a positive θ leans the body towards −p.
//! This is the convention whose linearisation gives exactly the paper's A and B.
//!
//! ```text
//! (M+m) p̈ − m l cosθ θ̈ = −b ṗ − m l sinθ θ̇² + F + F_d
//! (J+ml²) θ̈ − m l cosθ p̈ = m g l sinθ + τ − F_d l cosθ
//! ```
//! F is the horizontal force on the base, τ a torque on the body (the motors' reaction)
//! and F_d a horizontal push at the centre of mass.

use serde::{Deserialize, Serialize};

/// The pendulum constants, with the paper's names.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Pendulum {
    /// Mass of the base (cart, wheels, motors), kg.
    pub base_mass: f64,
    /// Mass of the balanced body, kg.
    pub body_mass: f64,
    /// Moment of inertia of the body about its centre of mass, kg·m².
    pub inertia: f64,
    /// Distance from the axle to the body's centre of mass, m.
    pub length: f64,
    /// Viscous friction between wheels and floor, N·s/m.
    pub friction: f64,
    pub gravity: f64,
}

/// The mechanical state (p, θ, ṗ, θ̇).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub p: f64,
    pub theta: f64,
    pub p_dot: f64,
    pub theta_dot: f64,
}

/// Generalised forces acting during one solver step.
#[derive(Clone, Copy, Debug, Default)]
pub struct Forces {
    /// Horizontal force on the base, N.
    pub base: f64,
    /// Torque on the body about the axle, N·m (positive increases θ).
    pub body_torque: f64,
    /// Horizontal push at the body's centre of mass, N.
    pub push: f64,
}

impl Pendulum {
    /// The inverted-pendulum tutorial values quoted in the seed summary.
    pub const TUTORIAL: Pendulum = Pendulum {
        base_mass: 0.5,
        body_mass: 0.2,
        inertia: 0.006,
        length: 0.3,
        friction: 0.1,
        gravity: 9.8,
    };

    /// The accelerations (p̈, θ̈) from the 2×2 mass matrix, solved in closed form.
    pub fn accelerations(&self, s: &State, f: &Forces) -> (f64, f64) {
        self.accelerations_with_sin_cos(s, f, s.theta.sin_cos())
    }

    /// [`Pendulum::accelerations`] with `(sin θ, cos θ)` of the state already known.
    pub fn accelerations_with_sin_cos(&self, s: &State, f: &Forces, sin_cos: (f64, f64)) -> (f64, f64) {
        let (mass, rhs) = self.equations(s, f, sin_cos);
        solve(&mass, rhs)
    }

    /// The equations of motion as mass matrix · (p̈, θ̈) = right-hand side.
    pub fn equations(&self, s: &State, f: &Forces, (sin, cos): (f64, f64)) -> ([[f64; 2]; 2], [f64; 2]) {
        let Pendulum {
            base_mass: big_m,
            body_mass: m,
            inertia: j,
            length: l,
            friction: b,
            gravity: g,
        } = *self;
        let a11 = big_m + m;
        let a12 = -m * l * cos;
        let a22 = j + m * l * l;
        let r1 = -b * s.p_dot - m * l * sin * s.theta_dot * s.theta_dot + f.base + f.push;
        let r2 = m * g * l * sin + f.body_torque - f.push * l * cos;
        ([[a11, a12], [a12, a22]], [r1, r2])
    }

    pub fn derivative(&self, s: &State, f: &Forces) -> State {
        self.derivative_with_sin_cos(s, f, s.theta.sin_cos())
    }

    /// [`Pendulum::derivative`] with `(sin θ, cos θ)` of the state already known.
    pub fn derivative_with_sin_cos(&self, s: &State, f: &Forces, sin_cos: (f64, f64)) -> State {
        let (p_ddot, theta_ddot) = self.accelerations_with_sin_cos(s, f, sin_cos);
        State {
            p: s.p_dot,
            theta: s.theta_dot,
            p_dot: p_ddot,
            theta_dot: theta_ddot,
        }
    }

    /// Kinetic plus potential energy (zero potential at the axle height), J.
    pub fn energy(&self, s: &State) -> f64 {
        let Pendulum {
            base_mass: big_m,
            body_mass: m,
            inertia: j,
            length: l,
            gravity: g,
            ..
        } = *self;
        0.5 * (big_m + m) * s.p_dot * s.p_dot - m * l * s.theta.cos() * s.p_dot * s.theta_dot
            + 0.5 * (j + m * l * l) * s.theta_dot * s.theta_dot
            + m * g * l * s.theta.cos()
    }
}

/// The solution of the symmetric 2×2 system `mass · x = rhs`, in closed form.
pub fn solve(mass: &[[f64; 2]; 2], [r1, r2]: [f64; 2]) -> (f64, f64) {
    let [[a11, a12], [_, a22]] = *mass;
    let det = a11 * a22 - a12 * a12;
    ((a22 * r1 - a12 * r2) / det, (a11 * r2 - a12 * r1) / det)
}

impl State {
    pub fn as_array(&self) -> [f64; 4] {
        [self.p, self.theta, self.p_dot, self.theta_dot]
    }

    pub fn from_array(x: [f64; 4]) -> Self {
        State {
            p: x[0],
            theta: x[1],
            p_dot: x[2],
            theta_dot: x[3],
        }
    }

    /// `self + k·d`, the building block of the Runge–Kutta stages.
    pub fn plus(&self, d: &State, k: f64) -> State {
        State {
            p: self.p + k * d.p,
            theta: self.theta + k * d.theta,
            p_dot: self.p_dot + k * d.p_dot,
            theta_dot: self.theta_dot + k * d.theta_dot,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accelerations_solve_the_equations_of_motion() {
        let pendulum = Pendulum::TUTORIAL;
        let s = State {
            p: 0.3,
            theta: 0.7,
            p_dot: -0.4,
            theta_dot: 1.3,
        };
        let f = Forces {
            base: 2.0,
            body_torque: -0.3,
            push: 0.5,
        };
        let (pdd, tdd) = pendulum.accelerations(&s, &f);
        let (m, l, big_m, j) = (0.2, 0.3, 0.5, 0.006);
        let r1 = (big_m + m) * pdd - m * l * s.theta.cos() * tdd + 0.1 * s.p_dot + m * l * s.theta.sin() * 1.3 * 1.3
            - 2.0
            - 0.5;
        let r2 = (j + m * l * l) * tdd - m * l * s.theta.cos() * pdd - m * 9.8 * l * s.theta.sin()
            + 0.3
            + 0.5 * l * s.theta.cos();
        assert!(r1.abs() < 1e-12 && r2.abs() < 1e-12, "residuals {r1} {r2}");
        // The state moves at its velocities, which change at these accelerations.
        let expected = State {
            p: -0.4,
            theta: 1.3,
            p_dot: pdd,
            theta_dot: tdd,
        };
        assert_eq!(pendulum.derivative(&s, &f), expected);
    }

    /// A Runge–Kutta stage moves every component, the position p too (nothing in the
    /// dynamics reads p, so only this shows it): (1, 2, 3, 4) + 0.25·(0.5, −1, 2, −3).
    #[test]
    fn a_stage_adds_k_times_the_derivative_to_every_component() {
        let s = State::from_array([1.0, 2.0, 3.0, 4.0]);
        let d = State::from_array([0.5, -1.0, 2.0, -3.0]);
        assert_eq!(s.plus(&d, 0.25).as_array(), [1.125, 1.75, 3.5, 3.25]);
    }

    /// The energy from the geometry: the base at speed ṗ, the body's centre of mass at
    /// (p − l·sinθ, l·cosθ) moving at (ṗ − l·cosθ·θ̇, −l·sinθ·θ̇) and turning at θ̇, its
    /// height l·cosθ above the axle.
    #[test]
    fn energy_is_the_kinetic_energy_of_base_and_body_plus_the_bodys_height() {
        let pendulum = Pendulum::TUTORIAL;
        let (big_m, m, j, l, g) = (0.5, 0.2, 0.006, 0.3, 9.8);
        for (theta, p_dot, theta_dot) in [(0.7, -0.4, 1.3), (-0.2, 0.9, 0.5), (2.5, 0.3, -2.0)] {
            let s = State {
                p: 0.3,
                theta,
                p_dot,
                theta_dot,
            };
            let (vx, vz) = (p_dot - l * theta.cos() * theta_dot, -l * theta.sin() * theta_dot);
            let kinetic = 0.5 * big_m * p_dot * p_dot + 0.5 * m * (vx * vx + vz * vz) + 0.5 * j * theta_dot * theta_dot;
            let expected = kinetic + m * g * l * theta.cos();
            let energy = pendulum.energy(&s);
            assert!((energy - expected).abs() < 1e-12, "{s:?}: {energy} vs {expected}");
        }
    }
}
