//! Mode identification: which Floquet (or Hill) eigenvalue belongs to which degree of freedom.
//!
//! For an eigenvector `v = [δi | δq | δq']` the energy-like weights are
//! `E_e = ½ L0 Σ_k |δi_k|²` (coils) and `E_a = ½ m_a (|δq'_a|² + ω_ref² |δq_a|²)` (dof `a`);
//! the participation of dof `a` is `E_a / (E_e + Σ_b E_b)`. Each free dof takes, among the
//! eigenvalues with `Im μ >= 0` (one of each conjugate pair), the one with the largest
//! participation. The runner-up participation is kept: when it is close to the winner the
//! identification is ambiguous and is reported as such.

use super::linear::LinearModel;
use super::StabilityError;
use crate::geometry::Dof;
use crate::periodic::{damping_factor, floquet_exponent, frequency_hz, BranchRule};
use faer::{c64, MatRef};

/// Runner-up / winner participation ratio above which a mode identification is ambiguous.
pub const AMBIGUITY_RATIO: f64 = 0.5;

/// One mode of the linearised motion.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Mode {
    /// The degree of freedom that dominates the mode.
    pub dof: String,
    /// Real part of the exponent λ (1/s).
    pub exponent_re: f64,
    /// Imaginary part of the exponent λ (rad/s), on the branch nearest the reference frequency.
    pub exponent_im: f64,
    /// Damping factor ζ = -Re λ / |λ|.
    pub zeta: f64,
    /// Frequency |Im λ| / 2π (Hz).
    pub frequency_hz: f64,
    /// Energy participation of the dominant dof (0..1).
    pub participation: f64,
    /// Participation of the next-best eigenvalue in the same dof.
    pub runner_up: f64,
    /// The identification is ambiguous (runner-up / winner > [`AMBIGUITY_RATIO`]).
    pub ambiguous: bool,
}

/// Identify one mode per free dof from multipliers `mu` and right eigenvectors `u` (columns).
pub fn identify_modes(
    lin: &LinearModel,
    mu: &[c64],
    u: MatRef<'_, c64>,
    omega_ref: f64,
) -> Result<Vec<Mode>, StabilityError> {
    let (n, nf) = (lin.n_coils, lin.free.len());
    let l0 = lin.model().guideway.self_inductance;
    let masses: Vec<f64> = lin
        .free
        .iter()
        .map(|d| lin.model().vehicle.generalised_mass(*d))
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
    let mut modes = Vec::with_capacity(nf);
    for (a, dof) in lin.free.iter().enumerate() {
        let mut ranked: Vec<(usize, f64)> = weights.iter().map(|(k, w)| (*k, w[a])).collect();
        ranked.sort_by(|x, y| y.1.total_cmp(&x.1));
        let Some(&(best, part)) = ranked.first() else {
            return Err(StabilityError::NoMode {
                dof: dof.name().to_string(),
            });
        };
        let runner_up = ranked.get(1).map_or(0.0, |r| r.1);
        let rule = if *dof == Dof::Z {
            BranchRule::NearestFrequency(omega_ref)
        } else {
            BranchRule::Principal
        };
        let lambda = floquet_exponent(mu[best], lin.period, rule)?;
        modes.push(mode(dof.name(), lambda, part, runner_up));
    }
    Ok(modes)
}

/// A mode from its exponent and participations.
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
    }
}
