//! Algebraic Riccati equations of the LQR, solved here (no control library): the one
//! solver of the kit, for the controller's documented design and `robot design` alike.
//!
//! - Continuous ([`care`]): AᵀX + XA − XBR⁻¹BᵀX + Q = 0. The matrix sign function of the
//!   Hamiltonian (Newton iteration with determinant scaling) gives the stabilising
//!   solution; Newton–Kleinman steps (one Lyapunov equation each) then refine it until the
//!   relative residual stops falling below [`RESIDUAL_GOAL`].
//! - Discrete ([`dare`]): X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q, by the structure-preserving
//!   doubling algorithm (quadratic convergence; stops when X changes by less than 1e-15
//!   relative), then Hewer's Newton steps (one Stein equation each) while the relative
//!   residual falls and is above [`RESIDUAL_GOAL`]: at T = 1 ms X has a condition number
//!   near 1e9, and the doubling alone leaves a residual of 1e-12.
//!
//! Both return the gain K of u = −K·x and the relative residual of their equation:
//! ‖residual‖_F / (sum of the norms of the equation's terms).

use nalgebra::DMatrix;

/// The relative residual the refinements aim at (the tests want ≤ 1e-9).
pub const RESIDUAL_GOAL: f64 = 1e-13;

/// A Riccati solution: X, the LQR gain K (u = −K·x), and the relative residual.
#[derive(Clone, Debug)]
pub struct Solution {
    pub cost: DMatrix<f64>,
    pub gain: DMatrix<f64>,
    pub residual: f64,
}

/// Why no stabilising solution was found.
#[derive(Clone, Debug, PartialEq)]
pub struct NoSolution(pub String);

impl std::fmt::Display for NoSolution {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

fn invert(matrix: DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, NoSolution> {
    matrix
        .try_inverse()
        .ok_or_else(|| NoSolution(format!("{what} is singular")))
}

/// The residual of the continuous equation and its relative size.
pub fn care_residual(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let Ok(r_inverse) = invert(r.clone(), "R") else {
        return f64::INFINITY;
    };
    let quadratic = x * b * r_inverse * b.transpose() * x;
    let linear = a.transpose() * x;
    let residual = &linear + linear.transpose() - &quadratic + q;
    residual.norm() / (2.0 * linear.norm() + quadratic.norm() + q.norm())
}

/// The matrix sign function by the scaled Newton iteration Z ← (Z/c + c·Z⁻¹)/2,
/// c = |det Z|^(1/N); stops when a step changes Z by less than 1e-13 relative.
fn sign(matrix: &DMatrix<f64>) -> Result<DMatrix<f64>, NoSolution> {
    let size = matrix.nrows() as f64;
    let mut z = matrix.clone();
    for _ in 0..100 {
        let inverse = z.clone().try_inverse().ok_or_else(|| {
            NoSolution("the Hamiltonian has an eigenvalue on the imaginary axis (is every unstable or marginal mode weighted in Q?)".into())
        })?;
        let scale = z.determinant().abs().powf(1.0 / size);
        let next = (&z / scale + inverse * scale) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if change < 1e-13 {
            return Ok(z);
        }
    }
    Err(NoSolution("the sign iteration did not converge".into()))
}

/// X of the Lyapunov equation Aᵀ X + X A = −M, through the Kronecker form (small n).
fn lyapunov(a: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<DMatrix<f64>, NoSolution> {
    let identity = DMatrix::<f64>::identity(a.nrows(), a.nrows());
    let operator = identity.kronecker(&a.transpose()) + a.transpose().kronecker(&identity);
    kronecker_solution(operator, &-m, "the Lyapunov equation of a Newton step")
}

/// X of the Stein equation X = AᵀXA + M, through the Kronecker form (small n).
fn stein(a: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<DMatrix<f64>, NoSolution> {
    let n = a.nrows();
    let operator = DMatrix::<f64>::identity(n * n, n * n) - a.transpose().kronecker(&a.transpose());
    kronecker_solution(operator, m, "the Stein equation of a Newton step")
}

/// The symmetric X with `operator`·vec(X) = vec(`right`).
fn kronecker_solution(operator: DMatrix<f64>, right: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, NoSolution> {
    let n = right.nrows();
    let solution = operator
        .lu()
        .solve(&DMatrix::from_column_slice(n * n, 1, right.as_slice()))
        .ok_or_else(|| NoSolution(format!("{what} is singular")))?;
    Ok(symmetric(&DMatrix::from_column_slice(n, n, solution.as_slice())))
}

/// (X + Xᵀ)/2: the solutions are symmetric, their computed values only nearly.
fn symmetric(x: &DMatrix<f64>) -> DMatrix<f64> {
    (x + x.transpose()) * 0.5
}

/// The stabilising solution of the continuous-time algebraic Riccati equation.
pub fn care(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<Solution, NoSolution> {
    let n = a.nrows();
    let r_inverse = invert(r.clone(), "R")?;
    let g = b * &r_inverse * b.transpose();
    let mut hamiltonian = DMatrix::zeros(2 * n, 2 * n);
    hamiltonian.view_mut((0, 0), (n, n)).copy_from(a);
    hamiltonian.view_mut((0, n), (n, n)).copy_from(&-&g);
    hamiltonian.view_mut((n, 0), (n, n)).copy_from(&-q);
    hamiltonian.view_mut((n, n), (n, n)).copy_from(&-a.transpose());
    let w = sign(&hamiltonian)?;
    // The stable subspace [I; X] is the kernel of W + I.
    let identity = DMatrix::<f64>::identity(n, n);
    let mut left = DMatrix::zeros(2 * n, n);
    left.view_mut((0, 0), (n, n)).copy_from(&w.view((0, n), (n, n)));
    left.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + &identity));
    let mut right = DMatrix::zeros(2 * n, n);
    right
        .view_mut((0, 0), (n, n))
        .copy_from(&-(w.view((0, 0), (n, n)) + &identity));
    right.view_mut((n, 0), (n, n)).copy_from(&-w.view((n, 0), (n, n)));
    let x = left
        .svd(true, true)
        .solve(&right, 1e-14)
        .map_err(|e| NoSolution(format!("no stable subspace: {e}")))?;
    let mut x = symmetric(&x);
    let mut residual = care_residual(a, b, q, r, &x);
    // Newton–Kleinman: each step solves (A − BK)ᵀX + X(A − BK) = −(Q + KᵀRK).
    for _ in 0..20 {
        if residual <= RESIDUAL_GOAL {
            break;
        }
        let k = &r_inverse * b.transpose() * &x;
        let closed = a - b * &k;
        let next = lyapunov(&closed, &(q + k.transpose() * r * &k))?;
        let next_residual = care_residual(a, b, q, r, &next);
        if next_residual >= residual {
            break;
        }
        (x, residual) = (next, next_residual);
    }
    let gain = &r_inverse * b.transpose() * &x;
    let poles = (a - b * &gain).complex_eigenvalues();
    if residual > 1e-9 || poles.iter().any(|pole| pole.re >= 0.0) {
        return Err(NoSolution(format!(
            "no stabilising solution (relative residual {residual:.1e}): is (A, B) stabilisable?"
        )));
    }
    Ok(Solution {
        cost: x,
        gain,
        residual,
    })
}

/// The residual of the discrete equation and its relative size.
pub fn dare_residual(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let Ok(inner) = invert(r + b.transpose() * x * b, "R + BᵀXB") else {
        return f64::INFINITY;
    };
    let propagated = a.transpose() * x * a;
    let correction = a.transpose() * x * b * inner * b.transpose() * x * a;
    let residual = &propagated - &correction + q - x;
    residual.norm() / (propagated.norm() + correction.norm() + q.norm() + x.norm())
}

/// The stabilising solution of the discrete-time algebraic Riccati equation.
pub fn dare(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<Solution, NoSolution> {
    let n = a.nrows();
    let identity = DMatrix::<f64>::identity(n, n);
    let (mut a_k, mut g_k, mut h_k) = (a.clone(), b * invert(r.clone(), "R")? * b.transpose(), q.clone());
    let mut converged = false;
    for _ in 0..100 {
        let w = invert(&identity + &g_k * &h_k, "I + GH in the doubling")?;
        let a_w = &a_k * &w;
        let next_g = &g_k + &a_w * &g_k * a_k.transpose();
        let next_h = &h_k + a_k.transpose() * &h_k * &w * &a_k;
        let next_a = &a_w * &a_k;
        let change = (&next_h - &h_k).norm() / next_h.norm();
        (a_k, g_k, h_k) = (next_a, next_g, next_h);
        if change < 1e-15 {
            converged = true;
            break;
        }
    }
    if !converged || !h_k.iter().all(|v| v.is_finite()) {
        return Err(NoSolution(
            "the doubling did not converge (is (A, B) stabilisable?)".into(),
        ));
    }
    let mut x = symmetric(&h_k);
    let gain_of = |x: &DMatrix<f64>| -> Result<DMatrix<f64>, NoSolution> {
        Ok(invert(r + b.transpose() * x * b, "R + BᵀXB")? * b.transpose() * x * a)
    };
    let mut residual = dare_residual(a, b, q, r, &x);
    // Hewer's Newton steps: each solves X = (A − BK)ᵀX(A − BK) + Q + KᵀRK.
    for _ in 0..20 {
        if residual <= RESIDUAL_GOAL {
            break;
        }
        let k = gain_of(&x)?;
        let next = stein(&(a - b * &k), &(q + k.transpose() * r * &k))?;
        let next_residual = dare_residual(a, b, q, r, &next);
        if next_residual >= residual {
            break;
        }
        (x, residual) = (next, next_residual);
    }
    let gain = gain_of(&x)?;
    if (a - b * &gain)
        .complex_eigenvalues()
        .iter()
        .any(|pole| pole.norm() >= 1.0)
    {
        return Err(NoSolution("the solution does not stabilise (A, B)".into()));
    }
    Ok(Solution {
        cost: x,
        gain,
        residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::close;

    /// A 1 × 1 matrix.
    fn scalar(value: f64) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, value)
    }

    /// A double integrator: the continuous LQR with Q = I, R = 1 is known in closed form,
    /// K = (1, √3).
    #[test]
    fn continuous_double_integrator_matches_the_closed_form() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let solution = care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        assert!((solution.gain[0] - 1.0).abs() < 1e-12 && (solution.gain[1] - 3f64.sqrt()).abs() < 1e-12);
        assert!(solution.residual <= 1e-9, "{}", solution.residual);
    }

    /// A scalar discrete system x' = a x + b u: X solves b²X² + (r(1 − a²) − q b²)X − q r = 0.
    #[test]
    fn discrete_scalar_matches_the_quadratic() {
        let (a, b, q, r) = (1.2, 0.5, 2.0, 0.3);
        let solution = dare(&scalar(a), &scalar(b), &scalar(q), &scalar(r)).unwrap();
        let (qa, qb, qc) = (b * b, r * (1.0 - a * a) - q * b * b, -q * r);
        let x = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        assert!((solution.cost[0] - x).abs() < 1e-12 * x, "{} vs {x}", solution.cost[0]);
        assert!((a - b * solution.gain[0]).abs() < 1.0, "the closed loop is stable");
        assert!(solution.residual <= 1e-12);
    }

    #[test]
    fn an_unstabilisable_system_is_refused() {
        // An unstable mode the input cannot reach.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let (q, r) = (DMatrix::identity(2, 2), DMatrix::identity(1, 1));
        assert!(care(&a, &b, &q, &r).is_err());
        let ad = DMatrix::from_row_slice(2, 2, &[1.5, 0.0, 0.0, 0.5]);
        assert!(dare(&ad, &b, &q, &r).is_err());
    }

    #[test]
    fn the_residuals_are_the_equations_errors_over_the_sum_of_their_terms_sizes() {
        // Scalars a = 1, b = 2, q = 3, r = 4 at x = 0.5 (no solution of either).
        let (a, b, q, r, x) = (1.0, 2.0, 3.0, 4.0, 0.5);
        // Continuous: 2ax − x²b²/r + q over 2|ax| + x²b²/r + |q|.
        let (linear, quadratic) = (a * x, x * x * b * b / r);
        let continuous = (2.0 * linear - quadratic + q) / (2.0 * linear + quadratic + q);
        assert!(close(
            care_residual(&scalar(a), &scalar(b), &scalar(q), &scalar(r), &scalar(x)),
            continuous
        ));
        // Discrete: a²x − a²x²b²/(r + b²x) + q − x over the sum of the four terms' sizes.
        let (propagated, correction) = (a * a * x, a * a * x * x * b * b / (r + b * b * x));
        let discrete = (propagated - correction + q - x) / (propagated + correction + q + x);
        assert!(close(
            dare_residual(&scalar(a), &scalar(b), &scalar(q), &scalar(r), &scalar(x)),
            discrete
        ));
        // A singular R (or R + BᵀXB) has no residual to speak of.
        assert_eq!(
            care_residual(&scalar(a), &scalar(b), &scalar(q), &scalar(0.0), &scalar(x)),
            f64::INFINITY
        );
        assert_eq!(
            dare_residual(&scalar(a), &scalar(0.0), &scalar(q), &scalar(0.0), &scalar(x)),
            f64::INFINITY
        );
    }

    /// A scalar continuous system: 2ax − x²b²/r + q = 0 has the stabilising root
    /// x = r·(a + √(a² + b²q/r))/b², and K = b·x/r.
    #[test]
    fn continuous_scalar_matches_the_quadratic() {
        let (a, b, q, r) = (0.7, 1.5, 2.0, 0.4);
        let solution = care(&scalar(a), &scalar(b), &scalar(q), &scalar(r)).unwrap();
        let x = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!(close(solution.cost[0], x), "{} vs {x}", solution.cost[0]);
        assert!(close(solution.gain[0], b * x / r));
    }

    #[test]
    fn the_sign_function_maps_each_eigenvalue_to_its_sign() {
        // M² = I, so sign(M) = M; a diagonal matrix goes to the signs of its entries.
        let involution = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, -1.0]);
        let diagonal = DMatrix::from_row_slice(3, 3, &[4.0, 0.0, 0.0, 0.0, -0.25, 0.0, 0.0, 0.0, 9.0]);
        let signs = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0]);
        for (matrix, expected) in [(involution.clone(), involution), (diagonal, signs)] {
            let sign = sign(&matrix).unwrap();
            assert!((&sign - &expected).norm() < 1e-12, "{sign}");
        }
    }

    #[test]
    fn the_lyapunov_and_stein_solutions_satisfy_their_equations() {
        // Three states: n² = 9 unknowns (a 2 × 2 case has n·n = n + n).
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.5, 0.0, -0.3, -2.0, 0.2, 0.1, 0.0, -0.5]);
        let m = DMatrix::from_row_slice(3, 3, &[2.0, 0.4, 0.0, 0.4, 1.0, -0.1, 0.0, -0.1, 3.0]);
        let x = lyapunov(&a, &m).unwrap();
        assert!((a.transpose() * &x + &x * &a + &m).norm() < 1e-12, "AᵀX + XA = −M: {x}");
        let discrete = &a * 0.3;
        let x = stein(&discrete, &m).unwrap();
        assert!(
            (discrete.transpose() * &x * &discrete + &m - &x).norm() < 1e-12,
            "X = AᵀXA + M: {x}"
        );
    }

    #[test]
    fn a_refusal_reads_as_its_reason() {
        let refusal = NoSolution("R is singular".into());
        assert_eq!(refusal.to_string(), "R is singular");
        assert_eq!(
            care(&scalar(1.0), &scalar(1.0), &scalar(1.0), &scalar(0.0)).unwrap_err(),
            refusal
        );
    }

    /// The robot's own LQR (docs/controller.md: Q = diag(20000, 100, 0, 0), R = 1), whose X
    /// is ill-conditioned: the refinements bring both equations to the residual goal.
    #[test]
    fn the_robots_lqr_is_refined_to_the_residual_goal() {
        let plant = crate::design::LinearPlant::default();
        let dynamic = |m: &nalgebra::Matrix4<f64>| DMatrix::from_column_slice(4, 4, m.as_slice());
        let column = |v: &nalgebra::Vector4<f64>| DMatrix::from_column_slice(4, 1, v.as_slice());
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![20000.0, 100.0, 0.0, 0.0]));
        let r = DMatrix::identity(1, 1);
        let (a, b) = plant.continuous();
        let continuous = care(&dynamic(&a), &column(&b), &q, &r).unwrap();
        let (ad, bd) = plant.discrete(1e-3);
        let discrete = dare(&dynamic(&ad), &column(&bd), &q, &r).unwrap();
        println!(
            "residuals: continuous {:e}, discrete {:e}",
            continuous.residual, discrete.residual
        );
        assert!(continuous.residual <= RESIDUAL_GOAL, "{}", continuous.residual);
        assert!(discrete.residual <= RESIDUAL_GOAL, "{}", discrete.residual);
    }
}
