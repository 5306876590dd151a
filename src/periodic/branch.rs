//! The physical branch of a Floquet exponent, read from the harmonics of its periodic part.
//!
//! A Floquet solution is `x(t) = e^{λ₀t} p(t)` with `p` `T`-periodic, and `λ₀` is defined only
//! modulo `iΩ` (`Ω = 2π/T`): `e^{λ₀t} p(t) = e^{(λ₀+ikΩ)t} (e^{-ikΩt} p(t))` for every integer
//! `k`. With `p(t) = Σ_k c_k e^{ikΩt}` the solution is a sum of oscillations
//! `c_k e^{(λ₀+ikΩ)t}`; the physical exponent is the copy `λ₀ + ik*Ω` whose harmonic carries the
//! most energy ([`branch_from_harmonics`]). For a mechanical coordinate of generalised mass
//! `m` the energy of harmonic `k` is taken as `½ m (|λ₀ + ikΩ|² + ω_w²) |c_k|²` (kinetic plus
//! potential at the weight frequency `ω_w`, the quasi-static frequency); `m` is common to all
//! harmonics and drops out.
//!
//! Real multipliers (`μ = e^{λ₀T}` real) have real solutions, so their harmonics come in
//! mirror pairs of equal energy: `k` and `-k` for `μ > 0` (`Im λ₀ = 0`), `k` and `-k-1` for
//! `μ < 0` (`Im λ₀ = Ω/2`). Either member gives the same `|Im λ|` and `ζ`; the pair is one
//! candidate ([`Multiplier`]). A real multiplier whose dominant pair is not `k = 0` is a
//! **parametric resonance**: the mode's conjugate pair has split onto the real axis inside a
//! tongue `ω ≈ jΩ/2`, and it oscillates at `jΩ/2` exactly (`j` odd for `μ < 0`: period
//! doubling).
//!
//! When the second candidate holds more than [`BRANCH_AMBIGUITY`] of the first one's energy,
//! the choice is fragile (the mode sits near `Ω/2` mod `Ω`, where two copies are equally
//! physical) and is reported as ambiguous.

use faer::c64;

/// Energy ratio (second candidate / first) above which the branch is ambiguous. Chosen as
/// [`crate::stability::modes::AMBIGUITY_RATIO`]: a runner-up holding more than half the
/// winner's energy is not a minor sideband. On the report's cases no heave mode from 5 to
/// 60 m/s is flagged by it (`examples/route_agreement.rs`, `tests/low_speed.rs`).
pub const BRANCH_AMBIGUITY: f64 = 0.5;

/// Kind of a Floquet multiplier, for grouping mirror harmonics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Multiplier {
    /// Not real: every harmonic is its own candidate.
    Complex,
    /// Real and positive (`Im λ₀ = 0`): harmonics `k` and `-k` are one candidate.
    RealPositive,
    /// Real and negative (`Im λ₀ = Ω/2`): harmonics `k` and `-k-1` are one candidate.
    RealNegative,
}

impl Multiplier {
    /// The kind of `mu` (exactly real multipliers only: a real eigenvalue of a real matrix has
    /// an imaginary part of exactly zero in faer's real eigendecomposition).
    pub fn of(mu: c64) -> Multiplier {
        if mu.im != 0.0 {
            Multiplier::Complex
        } else if mu.re > 0.0 {
            Multiplier::RealPositive
        } else {
            Multiplier::RealNegative
        }
    }

    /// The canonical (non-negative frequency) member of harmonic `k`'s mirror candidate.
    fn canonical(self, k: i64) -> i64 {
        match self {
            Multiplier::Complex => k,
            Multiplier::RealPositive => k.abs(),
            Multiplier::RealNegative => {
                if k >= 0 {
                    k
                } else {
                    -k - 1
                }
            }
        }
    }
}

/// The branch chosen for one exponent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    /// The physical exponent `λ₀ + ik*Ω` (1/s).
    pub lambda: c64,
    /// `k*` relative to the given `λ₀`.
    pub harmonic: i64,
    /// Energy of the runner-up candidate over the winner's (0 when there is only one).
    pub runner_up_ratio: f64,
    /// The runner-up harmonic (canonical member), for messages.
    pub runner_up_harmonic: i64,
    /// A real multiplier whose dominant candidate is not `k = 0`: a parametric resonance at
    /// `|Im λ| = jΩ/2`, `j >= 1`.
    pub parametric: bool,
}

impl Branch {
    /// The branch is ambiguous ([`BRANCH_AMBIGUITY`]).
    pub fn ambiguous(&self) -> bool {
        self.runner_up_ratio > BRANCH_AMBIGUITY
    }

    /// Why the branch is ambiguous, when it is.
    pub fn ambiguity_reason(&self, omega: f64) -> Option<String> {
        self.ambiguous().then(|| {
            let f = |k: i64| (self.lambda.im + (k - self.harmonic) as f64 * omega).abs();
            format!(
                "branch of Im λ: harmonics at {:.4} Hz and {:.4} Hz hold comparable energy (ratio {:.3} > {BRANCH_AMBIGUITY}); the mode sits near half the coil-passing frequency {:.4} Hz (mod {:.4} Hz)",
                f(self.harmonic) / std::f64::consts::TAU,
                f(self.runner_up_harmonic) / std::f64::consts::TAU,
                self.runner_up_ratio,
                omega / (2.0 * std::f64::consts::TAU),
                omega / std::f64::consts::TAU,
            )
        })
    }
}

/// Choose the branch of `lambda0` from the harmonics `coeffs` of the periodic part of one
/// coordinate: `coeffs[j]` is harmonic `k = j - K`, `K = (coeffs.len() - 1) / 2` (odd length).
/// `omega` is `Ω = 2π/T`, `weight_omega` the potential-energy frequency `ω_w` of the module
/// docs. Ties go to the smaller `|k|`, then to the larger `k`.
///
/// # Panics
/// If `coeffs` has even length.
#[track_caller]
pub fn branch_from_harmonics(
    lambda0: c64,
    omega: f64,
    coeffs: &[c64],
    weight_omega: f64,
    kind: Multiplier,
) -> Branch {
    assert!(coeffs.len() % 2 == 1, "branch: odd number of harmonics");
    let kmax = (coeffs.len() / 2) as i64;
    // Energy of each candidate (canonical harmonic).
    let mut groups: Vec<(i64, f64)> = Vec::new();
    for (j, c) in coeffs.iter().enumerate() {
        let k = j as i64 - kmax;
        let sk = lambda0 + c64::new(0.0, k as f64 * omega);
        let e = (sk.norm_sqr() + weight_omega * weight_omega) * c.norm_sqr();
        let g = kind.canonical(k);
        match groups.iter_mut().find(|(h, _)| *h == g) {
            Some(slot) => slot.1 += e,
            None => groups.push((g, e)),
        }
    }
    groups.sort_by(|a, b| {
        b.1.total_cmp(&a.1)
            .then(a.0.abs().cmp(&b.0.abs()))
            .then(b.0.cmp(&a.0))
    });
    let (k, e1) = groups.first().copied().unwrap_or((0, 0.0));
    let (k2, e2) = groups.get(1).copied().unwrap_or((k, 0.0));
    let ratio = if e1 > 0.0 { e2 / e1 } else { 0.0 };
    Branch {
        lambda: lambda0 + c64::new(0.0, k as f64 * omega),
        harmonic: k,
        runner_up_ratio: ratio,
        runner_up_harmonic: k2,
        parametric: kind != Multiplier::Complex && (kind == Multiplier::RealNegative || k != 0),
    }
}

/// Harmonics `c_k`, `|k| <= kmax`, of the periodic part `p(t_j) = e^{-λ₀ t_j} x(t_j)` of
/// samples `x(t_j)`, `t_j = j T / N` (`N = samples.len()`, `N > 2 kmax`): the partial DFT
/// `c_k = (1/N) Σ_j p(t_j) e^{-ikΩt_j}` (exact for trigonometric polynomials of degree
/// `< N - kmax`).
///
/// # Panics
/// If `N <= 2 kmax`.
#[track_caller]
pub fn periodic_part_harmonics(
    lambda0: c64,
    period: f64,
    samples: &[c64],
    kmax: usize,
) -> Vec<c64> {
    let n = samples.len();
    assert!(
        n > 2 * kmax,
        "branch: {n} samples cannot resolve |k| <= {kmax}"
    );
    let omega = std::f64::consts::TAU / period;
    let p: Vec<c64> = samples
        .iter()
        .enumerate()
        .map(|(j, x)| x * (-lambda0 * (j as f64 * period / n as f64)).exp())
        .collect();
    (-(kmax as i64)..=kmax as i64)
        .map(|k| {
            let s: c64 = p
                .iter()
                .enumerate()
                .map(|(j, pj)| {
                    let phase = -(k as f64) * omega * j as f64 * period / n as f64;
                    pj * c64::new(phase.cos(), phase.sin())
                })
                .sum();
            s / n as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const OMEGA: f64 = 2.0;

    /// Harmonic series of `e^{-λ₀t} Σ amp_j e^{(λ₀ + i k_j Ω)t}`: the amplitudes at `k_j`.
    fn series(kmax: usize, entries: &[(i64, c64)]) -> Vec<c64> {
        let mut c = vec![c64::new(0.0, 0.0); 2 * kmax + 1];
        for &(k, a) in entries {
            c[(k + kmax as i64) as usize] += a;
        }
        c
    }

    #[test]
    fn dominant_harmonic_is_chosen() {
        let l0 = c64::new(-0.1, 0.3);
        let c = series(3, &[(0, c64::new(0.2, 0.0)), (-1, c64::new(1.0, 0.0))]);
        let b = branch_from_harmonics(l0, OMEGA, &c, 0.0, Multiplier::Complex);
        assert_eq!(b.harmonic, -1);
        assert_eq!(b.lambda, c64::new(-0.1, 0.3 - OMEGA));
        assert!(!b.ambiguous() && !b.parametric);
        // Energies (|s_k|² + 0) |c_k|²: k=0: 0.1·0.04 = 0.004; k=-1: (0.01+2.89)·1 = 2.9.
        assert!((b.runner_up_ratio - 0.004 / 2.9).abs() < 1e-15);
    }

    #[test]
    fn comparable_harmonics_are_ambiguous() {
        let l0 = c64::new(-0.1, 0.9);
        // |s_0|² = 0.82, |s_-1|² = 1.22: equal amplitudes give ratio 0.82/1.22 > 0.5.
        let c = series(2, &[(0, c64::new(1.0, 0.0)), (-1, c64::new(0.0, 1.0))]);
        let b = branch_from_harmonics(l0, OMEGA, &c, 0.0, Multiplier::Complex);
        assert_eq!(b.harmonic, -1);
        assert!(b.ambiguous());
        assert!(b.ambiguity_reason(OMEGA).unwrap().contains("comparable"));
    }

    #[test]
    fn real_negative_pairs_mirror_harmonics() {
        // μ < 0: harmonics k and -k-1 mirror; the pair {1, -2} dominates: |Im λ| = 3Ω/2.
        let l0 = c64::new(-0.2, OMEGA / 2.0);
        let a = c64::new(0.7, 0.1);
        let c = series(
            3,
            &[
                (0, c64::new(0.1, 0.0)),
                (-1, c64::new(0.1, 0.0)),
                (1, a),
                (-2, a.conj()),
            ],
        );
        let b = branch_from_harmonics(l0, OMEGA, &c, 0.0, Multiplier::RealNegative);
        assert_eq!(b.harmonic, 1);
        assert!((b.lambda.im - 1.5 * OMEGA).abs() < 1e-15);
        assert!(b.parametric && !b.ambiguous());
        assert_eq!(b.runner_up_harmonic, 0);
    }

    #[test]
    fn real_positive_at_k0_is_not_parametric() {
        let l0 = c64::new(-0.5, 0.0);
        let c = series(1, &[(0, c64::new(1.0, 0.0)), (1, c64::new(0.01, 0.0))]);
        let b = branch_from_harmonics(l0, OMEGA, &c, 1.0, Multiplier::RealPositive);
        assert_eq!(b.harmonic, 0);
        assert!(!b.parametric);
        // A dominant |k| = 1 pair: a split pair in the second tongue, frequency Ω.
        let c = series(
            1,
            &[
                (0, c64::new(0.1, 0.0)),
                (1, c64::new(1.0, 0.0)),
                (-1, c64::new(1.0, 0.0)),
            ],
        );
        let b = branch_from_harmonics(l0, OMEGA, &c, 1.0, Multiplier::RealPositive);
        assert_eq!(b.harmonic, 1);
        assert!(b.parametric);
    }

    #[test]
    fn partial_dft_recovers_harmonics() {
        let (period, l0) = (std::f64::consts::PI, c64::new(-0.3, 0.4));
        let omega = std::f64::consts::TAU / period;
        let amps = [
            (0_i64, c64::new(1.0, 0.5)),
            (-2, c64::new(0.25, -0.1)),
            (1, c64::new(0.0, 0.3)),
        ];
        let n = 16;
        let samples: Vec<c64> = (0..n)
            .map(|j| {
                let t = j as f64 * period / n as f64;
                amps.iter()
                    .map(|&(k, a)| a * (l0 * t + c64::new(0.0, k as f64 * omega * t)).exp())
                    .sum()
            })
            .collect();
        let c = periodic_part_harmonics(l0, period, &samples, 3);
        for &(k, a) in &amps {
            assert!((c[(k + 3) as usize] - a).norm() < 1e-14, "k = {k}");
        }
        assert!(c[6].norm() < 1e-14);
    }
}
