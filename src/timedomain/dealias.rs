//! The heave frequency of a run resolved against the samples within each coil period.
//!
//! The damping fit works on period means (one value per coil period `T`), which cannot tell a
//! frequency `ω` from its aliases `|ω + kΩ|` (`Ω = 2π/T`): a mode above `Ω/2` is read as
//! one below it, with a wrong `ζ` (`ζ` depends on `|λ|`). The run also holds
//! [`super::DEFAULT_SAMPLES_PER_PERIOD`] samples per period, which do resolve them. With the
//! growth rate `σ` and alias `ω_a` of the period-mean fit, the samples after the fit start are
//! fitted by linear least squares to
//!
//! ```text
//! y(t) = c + Σ_{k=1..R} (r_k cos kΩt + s_k sin kΩt)                      (steady ripple)
//!          + e^{σ(t-t₀)} Σ_j (a_j cos f_j(t-t₀) + b_j sin f_j(t-t₀)),   f_j = |ω_a + jΩ|, |j| <= J
//! ```
//!
//! (the transient `e^{λt} p(t)` of a Floquet mode is exactly a sum over such copies). The
//! physical frequency is the candidate whose term holds the most kinetic energy
//! `f_j² (a_j² + b_j²)` — the Floquet route's rule ([`crate::periodic::branch`]) with the
//! potential weight left out, since a run knows no reference stiffness. The estimate is
//! refused, with a message, when two candidates are not separable over the fit window
//! (`|f_i - f_j| D < `[`MIN_BEATS`]` · 2π` for the window length `D`: the mode sits near `0`
//! or `Ω/2` mod `Ω`) or when the runner-up holds more than
//! [`crate::periodic::BRANCH_AMBIGUITY`] of the winner's energy.

use crate::periodic::BRANCH_AMBIGUITY;
use faer::Mat;

/// Ripple harmonics `R` fitted alongside (the coil-passing ripple of the gap is the double
/// integral of the force ripple, so its harmonics fall off like `F_k / k²`; six leave the
/// residual to the higher ones).
pub const RIPPLE_HARMONICS: usize = 6;
/// Alias copies `|j| <= J` of the oscillation: the sidebands of the periodic part of a Floquet
/// mode's displacement, which fall off like the ripple; a choice, not a measured bound (the
/// 10 m/s overlay point keeps its period-mean ζ and frequency with it, copy 0).
pub const ALIAS_COPIES: i64 = 3;
/// Beat cycles over the fit window needed to separate two candidate frequencies.
pub const MIN_BEATS: f64 = 2.0;
/// Singular values of the basis at or below this are taken as zero in the least-squares
/// solve (a column the others reproduce gets no coefficient instead of a huge one); the
/// columns are of order one, so their singular values are of order `√(samples)`.
const SINGULAR_TOL: f64 = 1e-12;

/// Why a frequency could not be resolved.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Unresolved {
    /// Two aliases closer than [`MIN_BEATS`] beats over the window.
    Inseparable {
        /// The alias folded into `[0, Ω/2]` (Hz).
        folded_hz: f64,
        /// The coil-passing frequency `Ω/2π` (Hz).
        coil_hz: f64,
        /// The fit window (s).
        window_s: f64,
    },
    /// Two aliases hold comparable energy.
    Comparable {
        /// The winner's frequency (Hz).
        first_hz: f64,
        /// The runner-up's frequency (Hz).
        second_hz: f64,
        /// Their energy ratio.
        ratio: f64,
    },
    /// The least-squares solve failed.
    Solve,
    /// No oscillation left to fit after the fit start (a strongly damped mode decays within
    /// the electrical transients that the fit skips), see [`super::damping`].
    NoOscillation {
        /// Period means after the fit start.
        means: usize,
        /// Crossings of their mean (a fit needs 3).
        crossings: usize,
        /// The fit start after release (s).
        fit_start_s: f64,
    },
}

impl std::fmt::Display for Unresolved {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Unresolved::Inseparable { folded_hz, coil_hz, window_s } => write!(
                f,
                "the oscillation sits at {folded_hz:.4} Hz modulo the coil-passing frequency {coil_hz:.4} Hz, too near 0 or half of it: its aliases cannot be told apart over the {window_s:.2} s fit window (use the Floquet or Hill route)"
            ),
            Unresolved::Comparable { first_hz, second_hz, ratio } => write!(
                f,
                "two aliases of the oscillation, {first_hz:.4} Hz and {second_hz:.4} Hz, hold comparable energy (ratio {ratio:.3} > {BRANCH_AMBIGUITY}): the mode sits near half the coil-passing frequency (use the Floquet or Hill route)"
            ),
            Unresolved::Solve => write!(f, "the in-period least-squares fit failed"),
            Unresolved::NoOscillation { means, crossings, fit_start_s } if crossings >= 3 && means >= 8 => write!(
                f,
                "the damped-sinusoid fit of the {means} period means after the fit start {fit_start_s:.3} s after release failed ({crossings} crossings of their mean; use the Floquet or Hill route)"
            ),
            Unresolved::NoOscillation { means, crossings, fit_start_s } => write!(
                f,
                "no oscillation left to fit: {crossings} crossings of their mean in the {means} period means after the fit start {fit_start_s:.3} s after release (a fit needs 3 crossings and 8 means); a strongly damped mode decays within the electrical transients the fit skips (use the Floquet or Hill route)"
            ),
        }
    }
}

/// The resolved frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolved {
    /// The physical angular frequency (rad/s).
    pub omega: f64,
    /// Its alias index `j` (`f = |ω_a + jΩ|`).
    pub copy: i64,
    /// Energy of the runner-up candidate over the winner's.
    pub runner_up_ratio: f64,
}

/// Resolve the frequency of samples `(t, y)` (times after the fit start `t[0]`) with growth
/// rate `sigma` and period-mean frequency `omega_alias`, coil period `period`.
pub fn resolve_frequency(
    t: &[f64],
    y: &[f64],
    sigma: f64,
    omega_alias: f64,
    period: f64,
) -> Result<Resolved, Unresolved> {
    let big = std::f64::consts::TAU / period;
    // Fold the alias into [0, Ω/2].
    let folded = {
        let r = omega_alias.abs().rem_euclid(big);
        r.min(big - r)
    };
    let mut freqs: Vec<(i64, f64)> = (-ALIAS_COPIES..=ALIAS_COPIES)
        .map(|j| (j, (folded + j as f64 * big).abs()))
        .collect();
    freqs.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    freqs.dedup_by(|a, b| a.1 == b.1);
    let window = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
    let gap = freqs
        .windows(2)
        .map(|w| w[1].1 - w[0].1)
        .fold(f64::INFINITY, f64::min)
        .min(2.0 * folded);
    if gap * window < MIN_BEATS * std::f64::consts::TAU {
        return Err(Unresolved::Inseparable {
            folded_hz: folded / std::f64::consts::TAU,
            coil_hz: big / std::f64::consts::TAU,
            window_s: window,
        });
    }
    let x = least_squares(&design_matrix(t, sigma, big, &freqs), y, SINGULAR_TOL)
        .ok_or(Unresolved::Solve)?;
    let mut energy: Vec<(usize, f64)> = (0..freqs.len())
        .map(|j| {
            let (ca, cb) = (
                x[1 + 2 * RIPPLE_HARMONICS + 2 * j],
                x[2 + 2 * RIPPLE_HARMONICS + 2 * j],
            );
            (j, freqs[j].1.powi(2) * (ca * ca + cb * cb))
        })
        .collect();
    energy.sort_by(|p, q| q.1.total_cmp(&p.1));
    let (win, e1) = energy[0];
    let ratio = energy
        .get(1)
        .map_or(0.0, |e| if e1 > 0.0 { e.1 / e1 } else { 0.0 });
    if ratio > BRANCH_AMBIGUITY {
        return Err(Unresolved::Comparable {
            first_hz: freqs[win].1 / std::f64::consts::TAU,
            second_hz: freqs[energy[1].0].1 / std::f64::consts::TAU,
            ratio,
        });
    }
    Ok(Resolved {
        omega: freqs[win].1,
        copy: freqs[win].0,
        runner_up_ratio: ratio,
    })
}

/// The least-squares basis of the module docs at the times `t`: the constant, `R` ripple
/// harmonics of `Ω = big`, and the damped copies at `freqs` (cos and sin each).
fn design_matrix(t: &[f64], sigma: f64, big: f64, freqs: &[(i64, f64)]) -> Mat<f64> {
    let t0 = t[0];
    let cols = 1 + 2 * RIPPLE_HARMONICS + 2 * freqs.len();
    Mat::from_fn(t.len(), cols, |i, c| {
        let s = t[i] - t0;
        if c == 0 {
            1.0
        } else if c <= 2 * RIPPLE_HARMONICS {
            let k = c.div_ceil(2);
            let ph = k as f64 * big * t[i];
            if c % 2 == 1 {
                ph.cos()
            } else {
                ph.sin()
            }
        } else {
            let j = (c - 1 - 2 * RIPPLE_HARMONICS) / 2;
            let ph = freqs[j].1 * s;
            let env = (sigma * s).exp();
            if (c - 1 - 2 * RIPPLE_HARMONICS).is_multiple_of(2) {
                env * ph.cos()
            } else {
                env * ph.sin()
            }
        }
    })
}

/// The least-squares `x` of `a x ≈ y` by the thin SVD `a = U S Vᵀ`:
/// `x = Σ_{s_k > tol} v_k (u_kᵀ y) / s_k`; `None` if the SVD does not converge.
#[track_caller]
pub(super) fn least_squares(a: &Mat<f64>, y: &[f64], tol: f64) -> Option<Vec<f64>> {
    assert_eq!(a.nrows(), y.len(), "least squares: rows and data differ");
    let svd = a.thin_svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let mut x = vec![0.0; a.ncols()];
    for k in (0..s.nrows()).filter(|&k| s[k] > tol) {
        let c = (0..y.len()).map(|i| u[(i, k)] * y[i]).sum::<f64>() / s[k];
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += v[(j, k)] * c;
        }
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped oscillation above Ω/2 with a sideband and ripple, sampled 32 times per
    /// period: the period means alias it; the in-period fit recovers it.
    #[test]
    fn a_frequency_above_half_the_coil_frequency_is_recovered() {
        let period = 0.2;
        let big = std::f64::consts::TAU / period;
        let (sigma, omega) = (-0.4, 0.8 * big);
        let t: Vec<f64> = (0..32 * 60).map(|i| i as f64 * period / 32.0).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                0.1 + 1e-3 * (big * t).cos()
                    + (sigma * t).exp()
                        * (2e-3 * (omega * t).cos() + 3e-4 * ((omega - big) * t).sin())
            })
            .collect();
        // The period means see |ω - Ω| = 0.2 Ω.
        let r = resolve_frequency(&t, &y, sigma, 0.2 * big, period).unwrap();
        assert!((r.omega - omega).abs() < 1e-9 * omega, "{r:?}");
        assert!(r.runner_up_ratio < 0.1);
        // Near Ω/2 the aliases cannot be separated over a short window: refused.
        let near = resolve_frequency(&t[..320], &y[..320], sigma, 0.499 * big, period);
        let err = near.unwrap_err();
        assert!(matches!(err, Unresolved::Inseparable { .. }), "{err}");
        assert!(err.to_string().contains("cannot be told apart"));
    }

    /// The solve of an overdetermined full-rank system reproduces an exact solution, and a
    /// repeated column (rank deficient) gets the minimum-norm split, not a huge coefficient.
    #[test]
    fn least_squares_is_exact_and_minimum_norm() {
        let a = Mat::from_fn(5, 2, |i, j| if j == 0 { 1.0 } else { i as f64 });
        let y: Vec<f64> = (0..5).map(|i| 0.5 - 2.0 * i as f64).collect();
        let x = least_squares(&a, &y, SINGULAR_TOL).unwrap();
        assert!(
            (x[0] - 0.5).abs() < 1e-14 && (x[1] + 2.0).abs() < 1e-14,
            "{x:?}"
        );
        let twice = Mat::from_fn(4, 2, |_, _| 1.0);
        let x = least_squares(&twice, &[2.0; 4], SINGULAR_TOL).unwrap();
        assert!(
            (x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14,
            "{x:?}"
        );
    }
}
