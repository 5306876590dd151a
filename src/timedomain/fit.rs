//! Least-squares fit of a damped sinusoid `y(t) = c + A e^{σs} cos(ωs + φ)`, `s = t - t_0`.
//!
//! Written as `c + e^{σs}(a cos ωs + b sin ωs)` (`a = A cos φ`, `b = -A sin φ`), the model is
//! linear in `(c, a, b)` and nonlinear in `(σ, ω)`. Start: `ω` from the mean spacing of the
//! crossings of the data mean (`π / spacing`), `σ` from a log-linear regression of the
//! half-cycle extrema (log decrement), then `(c, a, b)` by linear least squares. Then
//! Levenberg-Marquardt ([`super::levenberg`]: Marquardt's diagonal scaling, stopping when the
//! cost stalls) on all five parameters with the analytic Jacobian.

use super::levenberg::{minimize, Limits};
use nalgebra::{Matrix3, Vector3};

/// Iteration limit of Levenberg-Marquardt.
const LIMITS: Limits = Limits {
    max_iterations: 200,
};

/// A fitted damped sinusoid.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SinusoidFit {
    /// Time origin `t_0` of the fit (s).
    pub t_ref: f64,
    /// Offset `c` (the equilibrium value).
    pub offset: f64,
    /// Amplitude `A` at `t_0`.
    pub amplitude: f64,
    /// Phase `φ` (rad).
    pub phase: f64,
    /// Growth rate `σ` (1/s; negative: decaying).
    pub sigma: f64,
    /// Angular frequency `ω` (rad/s).
    pub omega: f64,
    /// RMS of the residuals (units of `y`).
    pub rms_residual: f64,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
}

impl SinusoidFit {
    /// `ζ = -σ / sqrt(σ² + ω²)` ([`crate::periodic::damping_factor`] of `λ = σ + iω`).
    pub fn zeta(&self) -> f64 {
        crate::periodic::damping_factor(num_complex::Complex64::new(self.sigma, self.omega))
    }

    /// `ω / 2π` (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.omega / (2.0 * std::f64::consts::PI)
    }

    /// The fitted curve at `t`.
    pub fn eval(&self, t: f64) -> f64 {
        let s = t - self.t_ref;
        self.offset + self.amplitude * (self.sigma * s).exp() * (self.omega * s + self.phase).cos()
    }
}

/// Fit `(t, y)` (at least 8 points spanning at least one oscillation); `None` when the data
/// show no oscillation to fit (fewer than three crossings of their mean) or the fit fails.
pub fn fit_damped_sinusoid(t: &[f64], y: &[f64]) -> Option<SinusoidFit> {
    assert_eq!(t.len(), y.len(), "fit: t and y differ in length");
    if t.len() < 8 {
        return None;
    }
    let (sigma, omega) = start_rates(t, y)?;
    fit_from(t, y, sigma, omega)
}

/// As [`fit_damped_sinusoid`] from given starting rates `σ`, `ω`.
pub fn fit_from(t: &[f64], y: &[f64], sigma: f64, omega: f64) -> Option<SinusoidFit> {
    let t0 = t[0];
    let (c, a, b) = linear_part(t0, t, y, sigma, omega)?;
    let start = vec![c, a, b, sigma, omega];
    let min = minimize(start, t.len(), LIMITS, |p, k, grad| {
        model_and_jacobian(t[k] - t0, p, grad) - y[k]
    });
    let (p, cost, iterations) = (min.params, min.cost, min.iterations);
    let fit = SinusoidFit {
        t_ref: t0,
        offset: p[0],
        amplitude: p[1].hypot(p[2]),
        phase: (-p[2]).atan2(p[1]),
        sigma: p[3],
        omega: p[4],
        rms_residual: (cost / t.len() as f64).sqrt(),
        iterations,
    };
    (fit.omega > 0.0 && fit.rms_residual.is_finite()).then_some(fit)
}

/// Starting `(σ, ω)` from the crossings of the mean and the half-cycle extrema.
fn start_rates(t: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let d: Vec<f64> = y.iter().map(|v| v - mean).collect();
    let mut crossings = Vec::new();
    for k in 1..d.len() {
        if d[k - 1] == 0.0 || d[k - 1].signum() != d[k].signum() {
            crossings.push((
                k,
                t[k - 1] + (t[k] - t[k - 1]) * d[k - 1] / (d[k - 1] - d[k]),
            ));
        }
    }
    if crossings.len() < 3 {
        return None;
    }
    let (first, last) = (crossings[0].1, crossings[crossings.len() - 1].1);
    let omega = std::f64::consts::PI * (crossings.len() - 1) as f64 / (last - first);
    // Half-cycle extrema: ln|d| against time, least-squares slope.
    let peaks: Vec<(f64, f64)> = crossings
        .windows(2)
        .filter_map(|w| {
            (w[0].0..w[1].0)
                .map(|k| (t[k], d[k].abs()))
                .max_by(|a, b| a.1.total_cmp(&b.1))
        })
        .filter(|(_, v)| *v > 0.0)
        .map(|(tk, v)| (tk, v.ln()))
        .collect();
    let sigma = if peaks.len() >= 2 {
        let n = peaks.len() as f64;
        let (mt, ml) = (
            peaks.iter().map(|p| p.0).sum::<f64>() / n,
            peaks.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxy: f64 = peaks.iter().map(|p| (p.0 - mt) * (p.1 - ml)).sum();
        let sxx: f64 = peaks.iter().map(|p| (p.0 - mt).powi(2)).sum();
        if sxx > 0.0 {
            sxy / sxx
        } else {
            0.0
        }
    } else {
        0.0
    };
    Some((sigma, omega))
}

/// Least-squares `(c, a, b)` at fixed `(σ, ω)`.
fn linear_part(t0: f64, t: &[f64], y: &[f64], sigma: f64, omega: f64) -> Option<(f64, f64, f64)> {
    let mut ata = Matrix3::zeros();
    let mut aty = Vector3::zeros();
    for (&tk, &yk) in t.iter().zip(y) {
        let s = tk - t0;
        let e = (sigma * s).exp();
        let row = Vector3::new(1.0, e * (omega * s).cos(), e * (omega * s).sin());
        ata += row * row.transpose();
        aty += row * yk;
    }
    let x = ata.lu().solve(&aty)?;
    Some((x[0], x[1], x[2]))
}

/// The model at `s = t - t_0` and its gradient (into `grad`) in `p = [c, a, b, σ, ω]`.
fn model_and_jacobian(s: f64, p: &[f64], grad: &mut [f64]) -> f64 {
    let (e, c, sn) = ((p[3] * s).exp(), (p[4] * s).cos(), (p[4] * s).sin());
    let osc = p[1] * c + p[2] * sn;
    grad.copy_from_slice(&[
        1.0,
        e * c,
        e * sn,
        s * e * osc,
        s * e * (-p[1] * sn + p[2] * c),
    ]);
    p[0] + e * osc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_damped_sinusoid() {
        // Exact data (no noise): the fit must return the parameters to ~1e-9 (LM stops when
        // the cost stalls at round-off).
        let (c, amp, phi, sigma, omega) = (0.15, 0.008, 0.4, -0.47, 10.9);
        let t: Vec<f64> = (0..90).map(|k| 0.3 + 0.06 * k as f64).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&tk| c + amp * (sigma * (tk - 0.3)).exp() * (omega * (tk - 0.3) + phi).cos())
            .collect();
        let fit = fit_damped_sinusoid(&t, &y).unwrap();
        assert!(
            (fit.sigma - sigma).abs() < 1e-9 && (fit.omega - omega).abs() < 1e-9,
            "{fit:?}"
        );
        assert!((fit.offset - c).abs() < 1e-12 && (fit.amplitude - amp).abs() < 1e-11);
        let lambda = num_complex::Complex64::new(sigma, omega);
        assert!((fit.zeta() - (-lambda.re / lambda.norm())).abs() < 1e-10);
        assert!(fit_damped_sinusoid(&t, &vec![1.0; t.len()]).is_none());
    }
}
