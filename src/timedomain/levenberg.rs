//! One Levenberg-Marquardt driver for the least-squares fits of the time domain ([`super::fit`]:
//! one damped sinusoid, [`super::fit_sum`]: a sum of them).
//!
//! A problem is its residuals `r_k(p) = model_k(p) - y_k`, `k < n`, each with its gradient
//! `∂r_k/∂p` (the analytic Jacobian row), given by a closure. Each iteration forms the normal
//! equations `JᵀJ`, `Jᵀr` at the current parameters and solves, with Marquardt's diagonal
//! scaling,
//!
//! ```text
//! (JᵀJ + λ diag(JᵀJ)) δ = -Jᵀr        (Cholesky; a diagonal entry 0 counts as f64::MIN_POSITIVE)
//! ```
//! The trial `p + δ` is accepted when its cost `Σ r_k²` is finite and not larger; then
//! `λ ← max(λ/3, LAMBDA_MIN)`, otherwise `λ ← 4λ` (start [`LAMBDA_START`]).
//!
//! Stopping rules, the first that holds:
//! - an accepted step decreased the cost by less than [`COST_TOL`] relative to it (the cost
//!   stalls at round-off);
//! - `λ` grew beyond [`LAMBDA_MAX`] (no step along the gradient decreases the cost);
//! - the damped matrix is not positive definite (Cholesky fails);
//! - [`Limits::max_iterations`] iterations (a rejected trial counts as one).

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Relative cost decrease of an accepted step below which the iteration stops.
pub const COST_TOL: f64 = 1e-13;
/// Starting damping `λ`.
pub const LAMBDA_START: f64 = 1e-3;
/// Smallest damping `λ` (it is divided by 3 after each accepted step).
pub const LAMBDA_MIN: f64 = 1e-12;
/// Damping `λ` (multiplied by 4 after each rejected trial) beyond which the iteration stops.
pub const LAMBDA_MAX: f64 = 1e12;

/// The iteration limit of one problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Iterations (normal equations formed) at most.
    pub max_iterations: usize,
}

/// Where the iteration stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct Minimum {
    /// The parameters of the last accepted step (the start if none was).
    pub params: Vec<f64>,
    /// Their cost `Σ r_k²`.
    pub cost: f64,
    /// Iterations made.
    pub iterations: usize,
}

/// Minimise `Σ_k r_k(p)²` over `points` residuals from `start` (module docs).
/// `residual(p, k, grad)` returns `r_k(p)` and writes `∂r_k/∂p` into `grad` (`p.len()` long).
pub fn minimize(
    start: Vec<f64>,
    points: usize,
    limits: Limits,
    residual: impl Fn(&[f64], usize, &mut [f64]) -> f64,
) -> Minimum {
    let mut p = start;
    let mut cost = cost_of(&p, points, &residual);
    let (mut lambda, mut iterations) = (LAMBDA_START, 0);
    while iterations < limits.max_iterations {
        iterations += 1;
        let (jtj, jtr) = normal_equations(&p, points, &residual);
        let mut damped = jtj.clone();
        for k in 0..p.len() {
            damped[(k, k)] += lambda * jtj[(k, k)].max(f64::MIN_POSITIVE);
        }
        let Ok(llt) = damped.llt(Side::Lower) else {
            break;
        };
        let step = llt.solve(-&jtr);
        let trial: Vec<f64> = p
            .iter()
            .enumerate()
            .map(|(k, pk)| pk + step[(k, 0)])
            .collect();
        let trial_cost = cost_of(&trial, points, &residual);
        if trial_cost.is_finite() && trial_cost <= cost {
            let decrease = (cost - trial_cost) / cost.max(f64::MIN_POSITIVE);
            (p, cost) = (trial, trial_cost);
            lambda = (lambda / 3.0).max(LAMBDA_MIN);
            if decrease < COST_TOL {
                break;
            }
        } else {
            lambda *= 4.0;
            if lambda > LAMBDA_MAX {
                break;
            }
        }
    }
    Minimum {
        params: p,
        cost,
        iterations,
    }
}

/// `Σ_k r_k(p)²`.
fn cost_of(p: &[f64], points: usize, residual: &impl Fn(&[f64], usize, &mut [f64]) -> f64) -> f64 {
    let mut grad = vec![0.0; p.len()];
    (0..points).map(|k| residual(p, k, &mut grad).powi(2)).sum()
}

/// `JᵀJ` and `Jᵀr` at `p`, summed point by point.
fn normal_equations(
    p: &[f64],
    points: usize,
    residual: &impl Fn(&[f64], usize, &mut [f64]) -> f64,
) -> (Mat<f64>, Mat<f64>) {
    let n = p.len();
    let (mut jtj, mut jtr) = (Mat::zeros(n, n), Mat::zeros(n, 1));
    let mut grad = vec![0.0; n];
    for k in 0..points {
        let r = residual(p, k, &mut grad);
        for a in 0..n {
            for b in 0..n {
                jtj[(a, b)] += grad[a] * grad[b];
            }
            jtr[(a, 0)] += grad[a] * r;
        }
    }
    (jtj, jtr)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exponential `y = 2 e^{-0.7 t}` from a start 50 % off: the exact parameters to
    /// round-off (1e-10), in fewer iterations than the limit, and the limit honoured.
    #[test]
    fn fits_an_exponential_and_honours_the_limit() {
        let t: Vec<f64> = (0..40).map(|k| 0.1 * k as f64).collect();
        let y: Vec<f64> = t.iter().map(|s| 2.0 * (-0.7 * s).exp()).collect();
        let residual = |p: &[f64], k: usize, g: &mut [f64]| {
            let e = (p[1] * t[k]).exp();
            (g[0], g[1]) = (e, p[0] * t[k] * e);
            p[0] * e - y[k]
        };
        let start = vec![1.0, -0.35];
        let min = minimize(
            start.clone(),
            t.len(),
            Limits {
                max_iterations: 100,
            },
            residual,
        );
        assert!((min.params[0] - 2.0).abs() < 1e-10 && (min.params[1] + 0.7).abs() < 1e-10);
        assert!(min.iterations < 100 && min.cost < 1e-20, "{min:?}");
        let one = minimize(start, t.len(), Limits { max_iterations: 1 }, residual);
        assert_eq!(one.iterations, 1);
    }
}
