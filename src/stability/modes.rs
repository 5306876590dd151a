//! Mode identification: which Floquet (or Hill) eigenvalue belongs to which degree of freedom.
//!
//! For an eigenvector `v = [δi | δq | δq']` the energy-like weights are
//! `E_e = ½ L0 Σ_k |δi_k|²` (coils) and `E_a = ½ m_a (|δq'_a|² + ω_ref² |δq_a|²)` (dof `a`);
//! the participation of dof `a` is `E_a / (E_e + Σ_b E_b)`. Among the eigenvalues with
//! `Im μ >= 0` (one of each conjugate pair), the free dofs are matched to distinct eigenvalues
//! by descending participation ([`identify_modes`]). The runner-up participation is kept: when it is close to the winner the
//! identification is ambiguous and is reported as such. Each mode also lists the shares of
//! every free dof (its dominant dofs) and whether it is a static instability.

use super::linear::LinearModel;
use super::StabilityError;
use crate::geometry::Dof;
use crate::periodic::{damping_factor, floquet_exponent, frequency_hz, BranchRule};
use faer::{c64, MatRef};

/// Runner-up / winner participation ratio above which a mode identification is ambiguous.
pub const AMBIGUITY_RATIO: f64 = 0.5;

/// Shares below this fraction of a mode's largest are not listed among its dominant dofs.
pub const DOMINANT_SHARE: f64 = 0.1;

/// `|Im λ| / |λ|` below which an exponent is real: with `Re λ > 0` a static instability
/// (negative stiffness: the motion diverges without oscillating). Real multipliers give an
/// imaginary part of exactly zero on the principal branch; the margin covers round-off.
pub const REAL_EXPONENT: f64 = 1e-9;

/// The energy share of one degree of freedom in a mode.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DofShare {
    /// The dof.
    pub dof: String,
    /// Its energy participation (0..1; the rest is in the coil currents and other dofs).
    pub share: f64,
}

/// One mode of the linearised motion.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Mode {
    /// The degree of freedom the mode is attributed to (one mode per free dof).
    pub dof: String,
    /// Real part of the exponent λ (1/s).
    pub exponent_re: f64,
    /// Imaginary part of the exponent λ (rad/s), on the branch nearest the reference frequency.
    pub exponent_im: f64,
    /// Damping factor ζ = -Re λ / |λ|.
    pub zeta: f64,
    /// Frequency |Im λ| / 2π (Hz).
    pub frequency_hz: f64,
    /// Energy participation of the attributed dof (0..1).
    pub participation: f64,
    /// Participation of the next-best eigenvalue in the same dof.
    pub runner_up: f64,
    /// The identification is ambiguous (runner-up / winner > [`AMBIGUITY_RATIO`]).
    pub ambiguous: bool,
    /// A real, growing exponent: static instability (negative stiffness), ζ = -1.
    pub static_instability: bool,
    /// Energy shares of every free dof in this mode, largest first.
    pub shares: Vec<DofShare>,
}

impl Mode {
    /// The dofs whose share is at least [`DOMINANT_SHARE`] of the largest, joined by `+`
    /// (e.g. `roll+y`); the attributed dof alone when no shares are known.
    pub fn dominant(&self) -> String {
        let top = self.shares.first().map_or(0.0, |s| s.share);
        let names: Vec<&str> = self
            .shares
            .iter()
            .filter(|s| s.share >= DOMINANT_SHARE * top && s.share > 0.0)
            .map(|s| s.dof.as_str())
            .collect();
        if names.is_empty() {
            self.dof.clone()
        } else {
            names.join("+")
        }
    }
}

/// Identify one mode per free dof from multipliers `mu` and right eigenvectors `u` (columns).
///
/// Every eigenvalue with `Im μ >= 0` gets the energy shares of the module docs. Dofs are then
/// matched to distinct eigenvalues greedily by descending share (the strongest pair first), so
/// two dofs of one coupled motion get the two eigenvalues of that motion. A real exponent pair
/// `±σ` (a saddle) has two candidates of similar share: the growing one is reported.
pub fn identify_modes(
    lin: &LinearModel,
    mu: &[c64],
    u: MatRef<'_, c64>,
    omega_ref: f64,
) -> Result<Vec<Mode>, StabilityError> {
    let (n, nf) = (lin.n_coils, lin.free.len());
    let l0 = lin.model().guideway.self_inductance;
    // Diagonal of the mass matrix (the generalised masses without a centre-of-mass offset).
    let full = lin.model().vehicle.mass_matrix();
    let masses: Vec<f64> = lin
        .free
        .iter()
        .map(|d| full[d.index()][d.index()])
        .collect();
    let weights: Vec<(usize, Vec<f64>)> = (0..mu.len())
        .filter(|&k| mu[k].norm() > 1e-300 && mu[k].im >= 0.0)
        .map(|k| {
            let col = u.col(k);
            let e_coils: f64 = 0.5 * l0 * (0..n).map(|i| col[i].norm_sqr()).sum::<f64>();
            let e_dofs: Vec<f64> = (0..nf)
                .map(|a| {
                    0.5 * masses[a]
                        * (col[n + nf + a].norm_sqr()
                            + omega_ref * omega_ref * col[n + a].norm_sqr())
                })
                .collect();
            let total = e_coils + e_dofs.iter().sum::<f64>();
            (k, e_dofs.iter().map(|e| e / total).collect())
        })
        .collect();
    // Greedy matching of dofs to distinct eigenvalues.
    let mut pairs: Vec<(usize, usize, f64)> = weights
        .iter()
        .enumerate()
        .flat_map(|(w, (_, shares))| shares.iter().enumerate().map(move |(a, s)| (w, a, *s)))
        .collect();
    pairs.sort_by(|x, y| y.2.total_cmp(&x.2).then(x.0.cmp(&y.0)).then(x.1.cmp(&y.1)));
    let mut chosen: Vec<Option<usize>> = vec![None; nf];
    let mut taken = vec![false; weights.len()];
    for (w, a, _) in pairs {
        if chosen[a].is_none() && !taken[w] {
            chosen[a] = Some(w);
            taken[w] = true;
        }
    }
    let mut modes = Vec::with_capacity(nf);
    for (a, dof) in lin.free.iter().enumerate() {
        let Some(mut w) = chosen[a] else {
            return Err(StabilityError::NoMode {
                dof: dof.name().to_string(),
            });
        };
        // A real positive multiplier is a real exponent (Im λ = 0): the principal branch, whatever
        // the reference frequency (else a static instability could land on Im λ = ±2π/T).
        let real_positive = |k: usize| mu[k].im == 0.0 && mu[k].re > 0.0;
        let rule_for = |k: usize| {
            if *dof == Dof::Z && !real_positive(k) {
                BranchRule::NearestFrequency(omega_ref)
            } else {
                BranchRule::Principal
            }
        };
        let mut lambda = floquet_exponent(mu[weights[w].0], lin.period, rule_for(weights[w].0))?;
        // A saddle: prefer the growing member of the real pair, when the other is free.
        if lambda.im.abs() <= REAL_EXPONENT * lambda.norm() && lambda.re < 0.0 {
            let part = weights[w].1[a];
            for (w2, (k2, shares)) in weights.iter().enumerate() {
                if taken[w2] || shares[a] < AMBIGUITY_RATIO * part {
                    continue;
                }
                let l2 = floquet_exponent(mu[*k2], lin.period, rule_for(*k2))?;
                if l2.im.abs() <= REAL_EXPONENT * l2.norm() && l2.re > 0.0 {
                    taken[w] = false;
                    taken[w2] = true;
                    (w, lambda) = (w2, l2);
                    break;
                }
            }
        }
        let part = weights[w].1[a];
        // The runner-up among the other eigenvalues; for a saddle not its own real partner.
        let real = |k: usize| mu[k].im == 0.0 && mu[k].re > 0.0;
        let k = weights[w].0;
        let saddle = real(k) && mu[k].norm() > 1.0;
        let partner = |k2: usize| saddle && real(k2) && mu[k2].norm() < 1.0;
        let runner_up = weights
            .iter()
            .enumerate()
            .filter(|(w2, (k2, _))| *w2 != w && !partner(*k2))
            .map(|(_, (_, s))| s[a])
            .fold(0.0, f64::max);
        let mut shares: Vec<DofShare> = lin
            .free
            .iter()
            .zip(&weights[w].1)
            .map(|(d, s)| DofShare {
                dof: d.name().to_string(),
                share: *s,
            })
            .collect();
        shares.sort_by(|x, y| y.share.total_cmp(&x.share));
        let mut m = mode(dof.name(), lambda, part, runner_up);
        m.shares = shares;
        modes.push(m);
    }
    Ok(modes)
}

/// A mode from its exponent and participations (shares: the attributed dof only).
pub fn mode(dof: &str, lambda: c64, participation: f64, runner_up: f64) -> Mode {
    Mode {
        dof: dof.to_string(),
        exponent_re: lambda.re,
        exponent_im: lambda.im,
        zeta: damping_factor(lambda),
        frequency_hz: frequency_hz(lambda),
        participation,
        runner_up,
        ambiguous: runner_up > AMBIGUITY_RATIO * participation,
        static_instability: lambda.re > 0.0 && lambda.im.abs() <= REAL_EXPONENT * lambda.norm(),
        shares: vec![DofShare {
            dof: dof.to_string(),
            share: participation,
        }],
    }
}
