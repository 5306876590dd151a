//! Least-squares fit of a sum of damped sinusoids, for a record that carries several modes
//! at once (a car body's bounce and the bogie's heave, [`crate::effects::suspension`]):
//!
//! ```text
//! y(t) = c + Σ_m e^{σ_m s} (a_m cos ω_m s + b_m sin ω_m s),   s = t - t_0
//! ∂y/∂a_m = e^{σ_m s} cos ω_m s,   ∂y/∂b_m = e^{σ_m s} sin ω_m s
//! ∂y/∂σ_m = s e^{σ_m s} (a_m cos ω_m s + b_m sin ω_m s)
//! ∂y/∂ω_m = s e^{σ_m s} (b_m cos ω_m s - a_m sin ω_m s)
//! ```
//! Levenberg-Marquardt ([`super::levenberg`]) with this analytic Jacobian from given
//! starting rates `(σ_m, ω_m)` (the linear part `c, a_m, b_m` first by linear least squares). [`peeled_starts`] finds starting rates from the record alone:
//! the mode that lasts longest is fitted ([`super::fit_damped_sinusoid`]) to the record's
//! last `1/M` part, subtracted, the next to the last `2/M` of the remainder, and so on.

use super::dealias::least_squares;
use super::fit::fit_damped_sinusoid;
use super::levenberg::{minimize, Limits};
use faer::Mat;

/// Iteration limit of Levenberg-Marquardt.
const LIMITS: Limits = Limits {
    max_iterations: 400,
};

/// One mode of a [`SumFit`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FittedMode {
    /// Growth rate `σ` (1/s; negative: decaying).
    pub sigma: f64,
    /// Angular frequency `ω` (rad/s).
    pub omega: f64,
    /// Amplitude `sqrt(a² + b²)` at `t_0`.
    pub amplitude: f64,
}

impl FittedMode {
    /// `ζ = -σ / sqrt(σ² + ω²)` ([`crate::periodic::damping_factor`]).
    pub fn zeta(&self) -> f64 {
        crate::periodic::damping_factor(num_complex::Complex64::new(self.sigma, self.omega))
    }

    /// `ω / 2π` (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.omega / std::f64::consts::TAU
    }
}

/// A fitted sum of damped sinusoids.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SumFit {
    /// Time origin `t_0` (s).
    pub t_ref: f64,
    /// Offset `c`.
    pub offset: f64,
    /// The modes, in the order of the starting rates.
    pub modes: Vec<FittedMode>,
    /// RMS of the residuals (units of `y`).
    pub rms_residual: f64,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
}

/// The model at `s = t - t_0` and its gradient (into `grad`) in the parameters
/// `p = [c, (a, b, σ, ω) per mode]`.
fn model(p: &[f64], s: f64, grad: &mut [f64]) -> f64 {
    let m = (p.len() - 1) / 4;
    let mut y = p[0];
    grad[0] = 1.0;
    for k in 0..m {
        let (a, b, sigma, omega) = (p[1 + 4 * k], p[2 + 4 * k], p[3 + 4 * k], p[4 + 4 * k]);
        let e = (sigma * s).exp();
        let (sn, cs) = (omega * s).sin_cos();
        let v = e * (a * cs + b * sn);
        y += v;
        grad[1 + 4 * k] = e * cs;
        grad[2 + 4 * k] = e * sn;
        grad[3 + 4 * k] = s * v;
        grad[4 + 4 * k] = s * e * (b * cs - a * sn);
    }
    y
}

/// Singular values of the linear part's design matrix (columns of order one) below this are
/// dropped from its least-squares solution.
const LINEAR_SINGULAR_TOL: f64 = 1e-14;

/// The linear part `[c, a_m, b_m]` at the rates `starts` by least squares (thin SVD).
fn linear_start(t: &[f64], y: &[f64], starts: &[(f64, f64)]) -> Option<Vec<f64>> {
    let n = 1 + 2 * starts.len();
    let a = Mat::from_fn(t.len(), n, |i, j| {
        let s = t[i] - t[0];
        match j {
            0 => 1.0,
            _ => {
                let (sigma, omega) = starts[(j - 1) / 2];
                let e = (sigma * s).exp();
                e * if j % 2 == 1 {
                    (omega * s).cos()
                } else {
                    (omega * s).sin()
                }
            }
        }
    });
    let x = least_squares(&a, y, LINEAR_SINGULAR_TOL)?;
    let mut p = vec![0.0; 1 + 4 * starts.len()];
    p[0] = x[0];
    for (k, (sigma, omega)) in starts.iter().enumerate() {
        (p[1 + 4 * k], p[2 + 4 * k]) = (x[1 + 2 * k], x[2 + 2 * k]);
        (p[3 + 4 * k], p[4 + 4 * k]) = (*sigma, *omega);
    }
    Some(p)
}

/// Fit `(t, y)` by `starts.len()` damped sinusoids from the starting rates `(σ_m, ω_m)`;
/// `None` when there are fewer than `8` points per mode, or the fit fails (a frequency not
/// positive, a non-finite residual).
pub fn fit_damped_sinusoids(t: &[f64], y: &[f64], starts: &[(f64, f64)]) -> Option<SumFit> {
    assert_eq!(t.len(), y.len(), "fit: t and y differ in length");
    if starts.is_empty() || t.len() < 8 * starts.len() {
        return None;
    }
    let start = linear_start(t, y, starts)?;
    let min = minimize(start, t.len(), LIMITS, |p, k, grad| {
        model(p, t[k] - t[0], grad) - y[k]
    });
    let (p, c, iterations) = (min.params, min.cost, min.iterations);
    let modes: Vec<FittedMode> = (0..starts.len())
        .map(|k| FittedMode {
            sigma: p[3 + 4 * k],
            omega: p[4 + 4 * k],
            amplitude: p[1 + 4 * k].hypot(p[2 + 4 * k]),
        })
        .collect();
    let fit = SumFit {
        t_ref: t[0],
        offset: p[0],
        modes,
        rms_residual: (c / t.len() as f64).sqrt(),
        iterations,
    };
    let ok = fit.rms_residual.is_finite() && fit.modes.iter().all(|m| m.omega > 0.0);
    ok.then_some(fit)
}

/// Starting rates of `count` modes from the record alone (module docs): mode `k` fitted as
/// one damped sinusoid to the last `(k + 1) / count` of what the modes before it leave.
pub fn peeled_starts(t: &[f64], y: &[f64], count: usize) -> Option<Vec<(f64, f64)>> {
    let mut rest = y.to_vec();
    let mut starts = Vec::with_capacity(count);
    for k in 0..count {
        let from = t.len() - t.len() * (k + 1) / count;
        let one = fit_damped_sinusoid(&t[from..], &rest[from..])?;
        for (r, ti) in rest.iter_mut().zip(t) {
            *r -= one.eval(*ti) - one.offset;
        }
        starts.push((one.sigma, one.omega));
    }
    Some(starts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two modes of a synthetic record (rates 10 % off as the start): recovered to the
    /// optimiser's round-off (1e-8 relative in σ and ω).
    #[test]
    fn recovers_two_modes() {
        let t: Vec<f64> = (0..600).map(|k| k as f64 * 0.01).collect();
        let truth = [(-0.5, 5.6), (-1.5, 19.0)];
        let y: Vec<f64> = t
            .iter()
            .map(|s| {
                0.19 + 3e-3 * (truth[0].0 * s).exp() * (truth[0].1 * s + 0.3).cos()
                    + 1e-3 * (truth[1].0 * s).exp() * (truth[1].1 * s - 1.0).cos()
            })
            .collect();
        let starts = [(-0.45, 5.0), (-1.7, 21.0)];
        let fit = fit_damped_sinusoids(&t, &y, &starts).unwrap();
        for (m, (s, w)) in fit.modes.iter().zip(truth) {
            assert!((m.sigma / s - 1.0).abs() < 1e-8, "{m:?}");
            assert!((m.omega / w - 1.0).abs() < 1e-8, "{m:?}");
        }
        let peeled = peeled_starts(&t, &y, 2).unwrap();
        let again = fit_damped_sinusoids(&t, &y, &peeled).unwrap();
        assert!(
            (again.modes[0].omega / truth[0].1 - 1.0).abs() < 1e-8,
            "{peeled:?}"
        );
        assert!(
            (again.modes[1].omega / truth[1].1 - 1.0).abs() < 1e-8,
            "{peeled:?}"
        );
    }
}
