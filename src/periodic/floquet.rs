//! Floquet multipliers, exponents and eigenvectors of a monodromy matrix, and the damping
//! factor and frequency of a mode.
//!
//! Multipliers $\mu_j$ and right eigenvectors $v_j$ ($M v_j = \mu_j v_j$) come from faer's dense
//! real eigendecomposition. Exponents are
//! $\lambda = (\ln|\mu| + i(\arg\mu + 2\pi k))/T$ with $\arg\mu \in (-\pi, \pi]$ and $k$ set
//! by the [`BranchRule`]. Only $\mathrm{Re}\,\lambda$ is intrinsic; the imaginary part is
//! defined modulo $\Omega = 2\pi/T$, and a physical mode frequency above $\Omega/2$ (the
//! quasi-static heave frequency can exceed half the coil-passing frequency at low speed)
//! needs [`BranchRule::NearestFrequency`].
//!
//! Damping factor $\zeta = -\mathrm{Re}\,\lambda / |\lambda|$: for $\lambda = \sigma + i\omega$
//! the free oscillation $e^{\sigma t}\cos\omega t$ has logarithmic decrement
//! $\delta = -2\pi\sigma/\omega$ per cycle and $\zeta = \delta/\sqrt{4\pi^2 + \delta^2}$, the
//! same number. It therefore depends on the branch of $\mathrm{Im}\,\lambda$.
use std::f64::consts::PI;

use faer::{c64, Mat};

use super::PeriodicError;

/// How the integer $k$ in $\mathrm{Im}\,\lambda = (\arg\mu + 2\pi k)/T$ is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BranchRule {
    /// $k = 0$: $\mathrm{Im}\,\lambda \in (-\Omega/2, \Omega/2]$.
    Principal,
    /// $k$ such that $|\mathrm{Im}\,\lambda|$ is nearest the given angular frequency
    /// $\omega_{ref} \ge 0$ (rad/s), i.e. $\mathrm{Im}\,\lambda$ nearest $+\omega_{ref}$ or
    /// $-\omega_{ref}$, whichever is closer (ties go to $+\omega_{ref}$). Conjugate multipliers
    /// thus keep conjugate exponents, except at exact ties (real multipliers).
    NearestFrequency(f64),
}

/// Floquet decomposition of a monodromy matrix.
#[derive(Clone, Debug)]
pub struct Floquet {
    /// Period $T$ (s) used for the exponents.
    pub period: f64,
    /// Multipliers $\mu_j$, sorted by decreasing $|\mu|$ (least damped first), ties by
    /// decreasing $\mathrm{Im}\,\mu$.
    pub multipliers: Vec<c64>,
    /// Exponents $\lambda_j$ (1/s), in the order of `multipliers`.
    pub exponents: Vec<c64>,
    /// Right eigenvectors as columns, in the same order (faer's normalisation, unit 2-norm).
    pub vectors: Mat<c64>,
}

impl Floquet {
    /// Damping factor of mode `j`, see [`damping_factor`].
    pub fn damping_factor(&self, j: usize) -> f64 {
        damping_factor(self.exponents[j])
    }

    /// Frequency (Hz) of mode `j`, see [`frequency_hz`].
    pub fn frequency_hz(&self, j: usize) -> f64 {
        frequency_hz(self.exponents[j])
    }
}

/// Multipliers, exponents and eigenvectors of `m` (the monodromy over `period`).
///
/// # Panics
/// If `m` is not square.
#[track_caller]
pub fn floquet(m: &Mat<f64>, period: f64, rule: BranchRule) -> Result<Floquet, PeriodicError> {
    assert_eq!(m.nrows(), m.ncols(), "floquet: monodromy must be square");
    let n = m.nrows();
    let evd = m
        .eigen()
        .map_err(|_| PeriodicError::EigenFailed { dim: n })?;
    let s = evd.S().column_vector();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (s[i], s[j]);
        b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im))
    });
    let multipliers: Vec<c64> = order.iter().map(|&i| s[i]).collect();
    let exponents = multipliers
        .iter()
        .enumerate()
        .map(|(j, &mu)| floquet_exponent(mu, period, rule).map_err(|e| with_index(e, j)))
        .collect::<Result<Vec<_>, _>>()?;
    let u = evd.U();
    let vectors = Mat::from_fn(n, n, |i, j| u[(i, order[j])]);
    Ok(Floquet {
        period,
        multipliers,
        exponents,
        vectors,
    })
}

/// Sets the multiplier index of a [`PeriodicError::ZeroMultiplier`].
fn with_index(e: PeriodicError, index: usize) -> PeriodicError {
    match e {
        PeriodicError::ZeroMultiplier { modulus, .. } => {
            PeriodicError::ZeroMultiplier { index, modulus }
        }
        other => other,
    }
}

/// Exponent $\lambda = \ln(\mu)/T$ of one multiplier on the branch chosen by `rule`.
/// A zero or non-finite multiplier gives [`PeriodicError::ZeroMultiplier`] (index 0).
pub fn floquet_exponent(mu: c64, period: f64, rule: BranchRule) -> Result<c64, PeriodicError> {
    let modulus = mu.norm();
    if modulus == 0.0 || !modulus.is_finite() {
        return Err(PeriodicError::ZeroMultiplier { index: 0, modulus });
    }
    let re = modulus.ln() / period;
    let im0 = mu.arg() / period;
    let im = match rule {
        BranchRule::Principal => im0,
        BranchRule::NearestFrequency(w_ref) => {
            let omega = 2.0 * PI / period;
            let up = im0 + omega * ((w_ref - im0) / omega).round();
            let down = im0 + omega * ((-w_ref - im0) / omega).round();
            if (up - w_ref).abs() <= (down + w_ref).abs() {
                up
            } else {
                down
            }
        }
    };
    Ok(c64::new(re, im))
}

/// Damping factor $\zeta = -\mathrm{Re}\,\lambda / |\lambda|$ (the ratio to critical damping
/// of an equivalent second-order oscillator; equal to $\delta/\sqrt{4\pi^2+\delta^2}$ for the
/// logarithmic decrement $\delta$). Positive means decaying; 0 for $\lambda = 0$.
pub fn damping_factor(lambda: c64) -> f64 {
    let r = lambda.norm();
    if r == 0.0 {
        0.0
    } else {
        -lambda.re / r
    }
}

/// Oscillation frequency $|\mathrm{Im}\,\lambda| / (2\pi)$ in Hz.
pub fn frequency_hz(lambda: c64) -> f64 {
    lambda.im.abs() / (2.0 * PI)
}
