//! Mode identification: which Floquet (or Hill) eigenvalue belongs to which degree of freedom,
//! and on which branch of `Im λ` its exponent lies.
//!
//! For an eigenvector `v = [δi | δq | δq']` the energy-like weights are
//! `E_e = ½ L0 Σ_k |δi_k|²` (coils) and `E_a = ½ m_a (|δq'_a|² + ω_ref² |δq_a|²)` (dof `a`);
//! the participation of dof `a` is `E_a / (E_e + Σ_b E_b)`. Among the eigenvalues with
//! `Im μ >= 0` (one of each conjugate pair), the free dofs are matched to distinct eigenvalues
//! by descending participation ([`match_dofs`]). The runner-up participation is kept: when it
//! is close to the winner the identification is ambiguous and is reported as such. Each mode
//! also lists the shares of every free dof (its dominant dofs).
//!
//! Real multipliers. Inside a parametric-resonance tongue (`ω ≈ jΩ/2`) a dof's conjugate pair
//! splits into two real multipliers of one sign, and a static instability is a real pair
//! `μ > 1 > μ'` (a saddle). Either way the dof owns two real eigenvalues of similar
//! participation; the **least damped** (largest `|μ|`) decides stability and is reported.
//!
//! Branch. The exponent's copy `λ + ikΩ` is chosen from the harmonics of the mode's periodic
//! part ([`crate::periodic::branch`]); a real multiplier whose dominant harmonic pair is not
//! `k = 0` is a parametric resonance (frequency `jΩ/2`), a parametric instability when
//! `|μ| > 1`; a real growing exponent at `k = 0` is a static instability.

use super::linear::LinearModel;
use super::StabilityError;
use crate::periodic::{damping_factor, frequency_hz, Branch, Multiplier};
use faer::{c64, MatRef};

/// Runner-up / winner participation ratio above which a mode identification is ambiguous.
pub const AMBIGUITY_RATIO: f64 = 0.5;

/// Smallest share of the dof, relative to the matched real multiplier's, for an untaken real
/// multiplier of the same sign to count as the other member of a split pair (or saddle) and
/// replace it when it is less damped. Looser than [`AMBIGUITY_RATIO`]: inside a tongue the
/// members share the dof unevenly (1.2 m coils at 3.0 m/s: μ = -0.1784 with share 0.945 and
/// the less damped μ = -0.2151 with 0.40, which the Hill route reports); 0.25 takes it.
pub const SPLIT_MEMBER_RATIO: f64 = 0.25;

/// Shares below this fraction of a mode's largest are not listed among its dominant dofs.
pub const DOMINANT_SHARE: f64 = 0.1;

/// `|Im λ| / |λ|` below which an exponent is real: with `Re λ > 0` a static instability
/// (negative stiffness: the motion diverges without oscillating). Real multipliers give an
/// imaginary part of exactly zero on the principal branch; the margin covers round-off.
pub const REAL_EXPONENT: f64 = 1e-9;

/// The energy share of one degree of freedom in a mode.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct DofShare {
    /// The dof.
    pub dof: String,
    /// Its energy participation (0..1; the rest is in the coil currents and other dofs).
    pub share: f64,
}

/// One mode of the linearised motion.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Mode {
    /// The degree of freedom the mode is attributed to (one mode per free dof).
    pub dof: String,
    /// Real part of the exponent λ (1/s).
    pub exponent_re: f64,
    /// Imaginary part of the exponent λ (rad/s), on the branch of the dominant harmonic.
    pub exponent_im: f64,
    /// Damping factor ζ = -Re λ / |λ|.
    pub zeta: f64,
    /// Frequency |Im λ| / 2π (Hz).
    pub frequency_hz: f64,
    /// Energy participation of the attributed dof (0..1).
    pub participation: f64,
    /// Participation of the next-best eigenvalue in the same dof.
    pub runner_up: f64,
    /// The identification is ambiguous: runner-up / winner > [`AMBIGUITY_RATIO`], or two
    /// harmonics of the periodic part hold comparable energy
    /// ([`crate::periodic::BRANCH_AMBIGUITY`]); `ambiguity` says which.
    pub ambiguous: bool,
    /// Why the mode is ambiguous, when it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ambiguity: Option<String>,
    /// A real, growing exponent: static instability (negative stiffness), ζ = -1.
    pub static_instability: bool,
    /// The dof's pair has split onto the real axis of the multipliers (a parametric-resonance
    /// tongue): the mode oscillates at exactly `jΩ/2` and the least-damped member is reported.
    pub parametric_resonance: bool,
    /// A parametric resonance with `|μ| > 1`: the motion grows at `jΩ/2`.
    pub parametric_instability: bool,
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

    /// The outcome tag of the mode in tables: `static_instability`, `parametric_instability`,
    /// `parametric_resonance` or `modes`.
    pub fn tag(&self) -> &'static str {
        if self.static_instability {
            "static_instability"
        } else if self.parametric_instability {
            "parametric_instability"
        } else if self.parametric_resonance {
            "parametric_resonance"
        } else {
            "modes"
        }
    }
}

/// The eigenvalue matched to one free dof by [`match_dofs`].
#[derive(Clone, Debug, PartialEq)]
pub struct Match {
    /// Index of the eigenvalue in the given multipliers.
    pub eig: usize,
    /// Energy participation of the dof in it.
    pub participation: f64,
    /// Best participation of the dof in any other eigenvalue (not the real partner of a split
    /// pair or a saddle).
    pub runner_up: f64,
    /// Energy shares of every free dof, largest first.
    pub shares: Vec<DofShare>,
}

/// Match every free dof to a distinct eigenvalue from multipliers `mu` and right eigenvectors
/// `u` (columns), by the energy shares of the module docs.
///
/// Dofs are matched greedily by descending share (the strongest pair first), so two dofs of
/// one coupled motion get the two eigenvalues of that motion. Where the matched multiplier is
/// real, the untaken real multiplier of the same sign with the largest `|μ|` among those with
/// a share of at least [`SPLIT_MEMBER_RATIO`] of it replaces it: the least-damped
/// member of a split pair, the growing member of a saddle.
pub fn match_dofs(
    lin: &LinearModel,
    mu: &[c64],
    u: MatRef<'_, c64>,
    omega_ref: f64,
) -> Result<Vec<Match>, StabilityError> {
    let nf = lin.layout.nf();
    let weights = candidate_shares(lin, mu, u, omega_ref);
    let (chosen, mut taken) = greedy_match(&weights, nf);
    let mut out = Vec::with_capacity(nf);
    for a in 0..nf {
        let Some(w) = chosen[a] else {
            return Err(StabilityError::NoMode {
                dof: lin.layout.mode_name(a),
            });
        };
        let (w, partner) = if mu[weights[w].0].im == 0.0 {
            real_partner(mu, &weights, &mut taken, a, w)
        } else {
            (w, None)
        };
        let runner_up = weights
            .iter()
            .enumerate()
            .filter(|(w2, _)| *w2 != w && Some(*w2) != partner)
            .map(|(_, (_, s))| s[a])
            .fold(0.0, f64::max);
        let mut shares: Vec<DofShare> = (0..nf)
            .zip(&weights[w].1)
            .map(|(d, s)| DofShare {
                dof: lin.layout.mode_name(d),
                share: *s,
            })
            .collect();
        shares.sort_by(|x, y| y.share.total_cmp(&x.share));
        out.push(Match {
            eig: weights[w].0,
            participation: weights[w].1[a],
            runner_up,
            shares,
        });
    }
    Ok(out)
}

/// The candidates of [`match_dofs`] with the energy shares of every free dof: each multiplier
/// of the upper half plane (one of each complex pair) but the neutral translation, with
/// `E_a = ½ m_a (|δq̇_a|² + ω_ref² |δq_a|²)` over the total including the coils' `½ L0 |δi|²`,
/// in the mode coordinates ([`crate::effects::StateLayout::to_mode_coordinates`]).
fn candidate_shares(
    lin: &LinearModel,
    mu: &[c64],
    u: MatRef<'_, c64>,
    omega_ref: f64,
) -> Vec<(usize, Vec<f64>)> {
    let (n, nf) = (lin.n_coils(), lin.layout.nf());
    let l0 = lin.circuit_inductance();
    // Diagonal of the mass matrix (the generalised masses without a centre-of-mass offset).
    let masses: Vec<f64> = (0..nf).map(|a| lin.mechanics.mass[(a, a)]).collect();
    let neutral = neutral_translation(lin, u);
    (0..mu.len())
        .filter(|&k| mu[k].norm() > 1e-300 && mu[k].im >= 0.0 && Some(k) != neutral)
        .map(|k| {
            let col = u.col(k);
            let e_coils: f64 = 0.5 * l0 * (0..n).map(|i| col[i].norm_sqr()).sum::<f64>();
            // In the mode coordinates (mirror pairs of bogies; the coordinates themselves
            // with one bogie).
            let mut q: Vec<c64> = (0..nf).map(|a| col[n + a]).collect();
            let mut qd: Vec<c64> = (0..nf).map(|a| col[n + nf + a]).collect();
            lin.layout.to_mode_coordinates(&mut q);
            lin.layout.to_mode_coordinates(&mut qd);
            let e_dofs: Vec<f64> = (0..nf)
                .map(|a| {
                    0.5 * masses[a] * (qd[a].norm_sqr() + omega_ref * omega_ref * q[a].norm_sqr())
                })
                .collect();
            let total = e_coils + e_dofs.iter().sum::<f64>();
            (k, e_dofs.iter().map(|e| e / total).collect())
        })
        .collect()
}

/// Dof `a` matched to candidate `w` whose multiplier is real: its other real candidate of the
/// same sign with a comparable share (the partner of a split pair or saddle, left out of the
/// runner-up), and the untaken one with the largest `|μ|` among those with at least
/// [`SPLIT_MEMBER_RATIO`] of its share, which replaces it when larger (`taken` updated). Returns
/// the candidate kept and the partner.
fn real_partner(
    mu: &[c64],
    weights: &[(usize, Vec<f64>)],
    taken: &mut [bool],
    a: usize,
    w: usize,
) -> (usize, Option<usize>) {
    let same_sign = |k: usize, k2: usize| mu[k2].im == 0.0 && (mu[k].re > 0.0) == (mu[k2].re > 0.0);
    let part = weights[w].1[a];
    let k = weights[w].0;
    let mut partner = weights
        .iter()
        .enumerate()
        .filter(|(w2, (k2, s))| *w2 != w && same_sign(k, *k2) && s[a] >= AMBIGUITY_RATIO * part)
        .max_by(|x, y| x.1 .1[a].total_cmp(&y.1 .1[a]))
        .map(|(w2, _)| w2);
    let least_damped = weights
        .iter()
        .enumerate()
        .filter(|(w2, (k2, s))| {
            *w2 != w && !taken[*w2] && same_sign(k, *k2) && s[a] >= SPLIT_MEMBER_RATIO * part
        })
        .max_by(|x, y| mu[x.1 .0].norm().total_cmp(&mu[y.1 .0].norm()));
    if let Some((w2, _)) = least_damped {
        if mu[weights[w2].0].norm() > mu[k].norm() {
            taken[w] = false;
            taken[w2] = true;
            partner = Some(w);
            return (w2, partner);
        }
    }
    (w, partner)
}

/// The eigenvector of the neutral translation of a free surge: `e_x` exactly, multiplier 1
/// (the position `δx` enters no equation, [`crate::effects::magnetic`]); the column of `u`
/// with the largest `|δx|` component relative to its norm. It is no mode and is left out of
/// the matching. `None` without a free surge.
pub fn neutral_translation(lin: &LinearModel, u: MatRef<'_, c64>) -> Option<usize> {
    let x = lin
        .layout
        .pos(lin.layout.position_of(crate::geometry::Dof::X)?);
    (0..u.ncols())
        .map(|k| {
            let norm: f64 = (0..u.nrows()).map(|i| u[(i, k)].norm_sqr()).sum();
            (k, u[(x, k)].norm_sqr() / norm.max(f64::MIN_POSITIVE))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
}

/// Greedy matching of `nf` dofs to distinct candidates by descending share: the chosen
/// candidate of each dof and which candidates are taken.
fn greedy_match(weights: &[(usize, Vec<f64>)], nf: usize) -> (Vec<Option<usize>>, Vec<bool>) {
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
    (chosen, taken)
}

/// A mode from its exponent and participations (shares: the attributed dof only), with no
/// branch information (the exponent is taken as given, complex kind).
pub fn mode(dof: &str, lambda: c64, participation: f64, runner_up: f64) -> Mode {
    let ambiguous = runner_up > AMBIGUITY_RATIO * participation;
    Mode {
        dof: dof.to_string(),
        exponent_re: lambda.re,
        exponent_im: lambda.im,
        zeta: damping_factor(lambda),
        frequency_hz: frequency_hz(lambda),
        participation,
        runner_up,
        ambiguous,
        ambiguity: ambiguous.then(|| identification_reason(runner_up, participation)),
        static_instability: lambda.re > 0.0 && lambda.im.abs() <= REAL_EXPONENT * lambda.norm(),
        parametric_resonance: false,
        parametric_instability: false,
        shares: vec![DofShare {
            dof: dof.to_string(),
            share: participation,
        }],
    }
}

/// A mode from a chosen [`Branch`] of a multiplier of kind `kind`; `omega` is `Ω = 2π/T`.
pub fn mode_from_branch(
    dof: &str,
    branch: &Branch,
    kind: Multiplier,
    omega: f64,
    participation: f64,
    runner_up: f64,
) -> Mode {
    let mut m = mode(dof, branch.lambda, participation, runner_up);
    let parametric = kind != Multiplier::Complex && branch.parametric;
    m.parametric_resonance = parametric;
    m.parametric_instability = parametric && branch.lambda.re > 0.0;
    m.static_instability = !parametric && m.static_instability;
    if let Some(reason) = branch.ambiguity_reason(omega) {
        m.ambiguous = true;
        m.ambiguity = Some(match m.ambiguity.take() {
            Some(first) => format!("{first}; {reason}"),
            None => reason,
        });
    }
    m
}

/// The reason text of an ambiguous identification.
fn identification_reason(runner_up: f64, participation: f64) -> String {
    format!(
        "identification: another eigenvalue holds {:.3} of this one's energy participation (> {AMBIGUITY_RATIO})",
        runner_up / participation
    )
}
