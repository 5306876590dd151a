//! The smallest added vertical viscous damping `c` (N s/m, case field
//! `vehicle.added_damping_n_s_m`) for which the least-damped mode has `ζ ≥ ζ_target` at every
//! speed of a grid.
//!
//! The equilibrium gap does not depend on `c` (a damper carries no static load), so each speed's
//! gap and quasi-static frequency `ω_v = sqrt(k_v / m)` are found once, and each check runs the
//! Hill route there with the model's damping set to `c`. With `g(c) = min_v ζ_v(c) − ζ_target`,
//! monotone increasing in `c` (the damper only removes energy from the heave), the answer is the
//! root of `g`, bracketed from the light-damping estimate `ζ_v(c) ≈ ζ_v(0) + c / (2 m ω_v)` and
//! refined by the Illinois variant of regula falsi (a safeguarded bisection) to a relative width
//! of `rel_tol`. The reported `c` is the bracket's upper end, so it always meets the target.
//! On a coil network ([`smallest_added_damping_network`]) the same search runs the Floquet
//! route on the mesh currents at each speed's equilibrium height.

use crate::model::Maglev;
use crate::network::equilibrium::{height_equilibrium, HeightEquilibrium};
use crate::network::steady::heights::TABLE_MIN_SPEEDS;
use crate::network::steady::NetworkModel;
use crate::stability::curve::HILL_HARMONICS;
use crate::stability::floquet::{floquet_modes, MONODROMY_TOL};
use crate::stability::hill::hill_modes_adaptive;
use crate::stability::linear::LinearModel;
use crate::steady::{equilibrium_gap, Equilibrium};
use rayon::prelude::*;

/// Most bracket doublings before the target is declared out of reach.
const MAX_DOUBLINGS: usize = 30;
/// Most refinement checks.
const MAX_REFINEMENTS: usize = 60;
/// A doubling of the damping that raises a negative `g` by less than this has stalled: a mode
/// the damper does not reach binds (a sway or yaw mode of a vehicle symmetric about `y = 0`
/// is decoupled from a vertical damper, so its ζ moves by round-off only; 1e-9 is the
/// agreement asked of the routes' ζ).
const STALL_TOL: f64 = 1e-9;

/// How the search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingStatus {
    /// `damping_n_s_m` is the smallest damping meeting the target, to `rel_tol`.
    Found,
    /// The target holds without added damping.
    MetWithoutDamping,
    /// Even `damping_n_s_m` (the largest tried) does not meet it (e.g. another free mode binds).
    NotReached,
    /// No speed has an equilibrium in the gap range.
    NoSpeedChecked,
}

impl DampingStatus {
    /// The name in outputs (as serialised): `found`, `met_without_damping`, `not_reached`,
    /// `no_speed_checked`.
    pub fn name(self) -> &'static str {
        match self {
            DampingStatus::Found => "found",
            DampingStatus::MetWithoutDamping => "met_without_damping",
            DampingStatus::NotReached => "not_reached",
            DampingStatus::NoSpeedChecked => "no_speed_checked",
        }
    }
}

/// One speed of the result.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DampingPoint {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Equilibrium gap (m), when found (speeds without one are not checked).
    pub gap_m: Option<f64>,
    /// Least-damped ζ with no added damping (`c = 0`, whatever the case sets).
    pub zeta_without: Option<f64>,
    /// Least-damped ζ with `damping_n_s_m`.
    pub zeta_with: Option<f64>,
}

/// The smallest added damping for a target ζ.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AddedDamping {
    /// The target ζ.
    pub target_zeta: f64,
    /// Smallest `vehicle.added_damping_n_s_m` (N s/m) meeting the target (see `status`).
    pub damping_n_s_m: f64,
    /// The speed with the least ζ at that damping (the one that binds).
    pub binding_speed_m_s: Option<f64>,
    /// Relative width of the final bracket.
    pub rel_tol: f64,
    /// Outcome.
    pub status: DampingStatus,
    /// Per speed: gap, ζ without and with the damping.
    pub points: Vec<DampingPoint>,
    /// Checks of the whole speed grid.
    pub checks: usize,
}

/// Equilibrium gap and `ω_v` at each speed (`None`: no equilibrium).
fn equilibria(model: &Maglev, speeds: &[f64], gap_range: (f64, f64)) -> Vec<Option<(f64, f64)>> {
    speeds
        .par_iter()
        .map(
            |&v| match equilibrium_gap(model, v, gap_range.0, gap_range.1) {
                Equilibrium::Found { gap, stiffness } => {
                    Some((gap, (stiffness.max(0.0) / model.vehicle.mass).sqrt()))
                }
                _ => None,
            },
        )
        .collect()
}

/// Least-damped ζ at each checked speed with added damping `c` (NaN where the Hill route fails).
fn zetas(model: &Maglev, speeds: &[f64], eq: &[Option<(f64, f64)>], c: f64) -> Vec<Option<f64>> {
    let mut m = model.clone();
    m.vehicle.added_damping = c;
    speeds
        .par_iter()
        .zip(eq)
        .map(|(&v, e)| {
            let (gap, omega) = (*e)?;
            let modes = hill_modes_adaptive(&m, v, gap, HILL_HARMONICS, omega)
                .ok()
                .map(|(modes, _)| modes);
            Some(least_zeta(modes))
        })
        .collect()
}

/// `min_v ζ_v − target` (NaN-safe: a failed point counts as not meeting the target).
fn margin(z: &[Option<f64>], target: f64) -> f64 {
    z.iter()
        .flatten()
        .map(|z| if z.is_nan() { f64::NEG_INFINITY } else { *z })
        .fold(f64::INFINITY, f64::min)
        - target
}

/// Smallest added vertical damping for `ζ ≥ target` at every speed (Hill route at the
/// equilibrium gaps within `gap_range`), to relative bracket width `rel_tol`.
pub fn smallest_added_damping(
    model: &Maglev,
    speeds: &[f64],
    gap_range: (f64, f64),
    target: f64,
    rel_tol: f64,
) -> AddedDamping {
    let eq = equilibria(model, speeds, gap_range);
    let mass = model.vehicle.mass;
    added_damping(speeds, &eq, mass, target, rel_tol, |c| {
        zetas(model, speeds, &eq, c)
    })
}

/// As [`smallest_added_damping`] on a coil network: the Floquet route on the mesh currents
/// ([`LinearModel::network`]) at each speed's equilibrium height within `z_range` (the
/// height, like the gap, does not depend on the damper), linearised again at every check.
pub fn smallest_added_damping_network(
    model: &Maglev,
    net: &NetworkModel,
    speeds: &[f64],
    z_range: (f64, f64),
    target: f64,
    rel_tol: f64,
) -> AddedDamping {
    let weight = model.vehicle.total_weight();
    let net = &net.clone().for_sweep(z_range, speeds.len());
    // Each speed's equilibrium and the network holding its last profile: every check's
    // linearisation there takes it again (bitwise the same numbers, `NetworkSteady::held`).
    // With the sweep's height table the table serves it alike, so the profiles (~4 MB each)
    // are held only below its speed count.
    let hold = speeds.len() < TABLE_MIN_SPEEDS;
    let found: Vec<Option<((f64, f64), NetworkModel)>> = speeds
        .par_iter()
        .map(|&v| {
            let eq = height_equilibrium(net, v, 0.0, weight, z_range);
            let (z_m, stiffness) = eq.height_and_stiffness(weight).ok()?;
            let held = match &eq {
                HeightEquilibrium::Found { steady, .. } if hold => steady.held.clone(),
                _ => None,
            };
            let omega = (stiffness.max(0.0) / model.vehicle.mass).sqrt();
            Some(((z_m, omega), net.holding(held)))
        })
        .collect();
    let eq: Vec<Option<(f64, f64)>> = found.iter().map(|f| f.as_ref().map(|f| f.0)).collect();
    let mass = model.vehicle.mass;
    added_damping(speeds, &eq, mass, target, rel_tol, |c| {
        let mut m = model.clone();
        m.vehicle.added_damping = c;
        speeds
            .par_iter()
            .zip(&found)
            .map(|(&v, f)| {
                let ((z, omega), net) = f.as_ref()?;
                let lin = LinearModel::network(&m, net, v, *z);
                let omega = *omega;
                let modes = floquet_modes(&lin, omega, MONODROMY_TOL).ok();
                Some(least_zeta(modes.map(|r| r.modes)))
            })
            .collect()
    })
}

/// The least ζ of `modes` (NaN when the route failed).
fn least_zeta(modes: Option<Vec<crate::stability::modes::Mode>>) -> f64 {
    modes
        .and_then(|ms| ms.iter().map(|m| m.zeta).min_by(f64::total_cmp))
        .unwrap_or(f64::NAN)
}

/// The search of [`smallest_added_damping`] given each speed's equilibrium `eq` (gap or
/// height, `ω_v`) and `zetas(c)`, the least-damped ζ at each speed with the damping `c`.
fn added_damping(
    speeds: &[f64],
    eq: &[Option<(f64, f64)>],
    mass: f64,
    target: f64,
    rel_tol: f64,
    zetas: impl Fn(f64) -> Vec<Option<f64>>,
) -> AddedDamping {
    let z0 = zetas(0.0);
    let mut out = AddedDamping {
        target_zeta: target,
        damping_n_s_m: 0.0,
        binding_speed_m_s: None,
        rel_tol,
        status: DampingStatus::Found,
        points: vec![],
        checks: 1,
    };
    let (c, z, status) = if eq.iter().all(Option::is_none) {
        (0.0, z0.clone(), DampingStatus::NoSpeedChecked)
    } else if margin(&z0, target) >= 0.0 {
        (0.0, z0.clone(), DampingStatus::MetWithoutDamping)
    } else {
        search(eq, mass, &z0, target, rel_tol, &mut out.checks, &zetas)
    };
    out.damping_n_s_m = c;
    out.status = status;
    out.binding_speed_m_s = z
        .iter()
        .zip(speeds)
        .filter_map(|(z, v)| z.map(|z| (z, *v)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|p| p.1);
    out.points = speeds
        .iter()
        .enumerate()
        .map(|(k, &v)| DampingPoint {
            speed_m_s: v,
            gap_m: eq[k].map(|e| e.0),
            zeta_without: z0[k],
            zeta_with: z[k],
        })
        .collect();
    out
}

/// Bracket and refine the root of `g(c)`; returns `(c, ζ at c, status)`.
fn search(
    eq: &[Option<(f64, f64)>],
    mass: f64,
    z0: &[Option<f64>],
    target: f64,
    rel_tol: f64,
    checks: &mut usize,
    zetas: &impl Fn(f64) -> Vec<Option<f64>>,
) -> (f64, Vec<Option<f64>>, DampingStatus) {
    let estimate = z0
        .iter()
        .zip(eq)
        .filter_map(|(z, e)| Some((target - (*z)?) * 2.0 * mass * (*e)?.1))
        .fold(0.0_f64, f64::max)
        .max(1.0);
    smallest_root(margin(z0, target), 1.25 * estimate, rel_tol, |c| {
        *checks += 1;
        let z = zetas(c);
        (margin(&z, target), z)
    })
}

/// The smallest `c > 0` with `g(c) ≥ 0` for `g(0) = g0 < 0` and `g` increasing up to its
/// first root: `check(c) = (g(c), what c gives)`. Brackets from `first`, doubling
/// ([`MAX_DOUBLINGS`] at most, else [`DampingStatus::NotReached`] at the last; also
/// `NotReached` as soon as a doubling lowers a negative `g` or raises it by less than
/// [`STALL_TOL`]: past its maximum, the target is out of reach when `g` rises to one maximum
/// and falls, as for a secondary damper, or when another mode binds), then refines
/// by the Illinois variant of regula falsi to a relative width `rel_tol`
/// ([`MAX_REFINEMENTS`] at most); returns the bracket's upper end (it meets the target).
pub(crate) fn smallest_root<T>(
    g0: f64,
    first: f64,
    rel_tol: f64,
    mut check: impl FnMut(f64) -> (f64, T),
) -> (f64, T, DampingStatus) {
    let (mut lo, mut g_lo) = (0.0, g0);
    let mut hi = first;
    let (mut g_hi, mut z_hi) = check(hi);
    let mut doublings = 0;
    while g_hi < 0.0 {
        if doublings == MAX_DOUBLINGS {
            return (hi, z_hi, DampingStatus::NotReached);
        }
        (lo, g_lo) = (hi, g_hi);
        hi *= 2.0;
        (g_hi, z_hi) = check(hi);
        doublings += 1;
        if g_hi < 0.0 && g_hi < g_lo + STALL_TOL {
            return (hi, z_hi, DampingStatus::NotReached);
        }
    }
    // Illinois: halve the weight of an end point that stays twice in a row.
    let (mut w_lo, mut w_hi, mut last) = (1.0, 1.0, 0);
    for _ in 0..MAX_REFINEMENTS {
        if hi - lo <= rel_tol * hi {
            break;
        }
        let (a, b) = (w_lo * g_lo, w_hi * g_hi);
        let mut c = if b - a > 0.0 && a.is_finite() {
            lo - a * (hi - lo) / (b - a)
        } else {
            0.5 * (lo + hi)
        };
        // Keep the trial strictly inside, at least a quarter of the tolerance from either end.
        let guard = 0.25 * rel_tol * hi;
        c = c.clamp(lo + guard, hi - guard);
        let (g, z) = check(c);
        if g >= 0.0 {
            (hi, g_hi, z_hi) = (c, g, z);
            w_hi = 1.0;
            w_lo = if last == -1 { 0.5 * w_lo } else { 1.0 };
            last = -1;
        } else {
            (lo, g_lo) = (c, g);
            w_lo = 1.0;
            w_hi = if last == 1 { 0.5 * w_hi } else { 1.0 };
            last = 1;
        }
    }
    (hi, z_hi, DampingStatus::Found)
}

#[cfg(test)]
mod tests {
    use super::DampingStatus;

    /// The printed name of each status is its serialised one (JSON and CSV readers see one
    /// spelling).
    #[test]
    fn status_names_are_the_serialised_ones() {
        for s in [
            DampingStatus::Found,
            DampingStatus::MetWithoutDamping,
            DampingStatus::NotReached,
            DampingStatus::NoSpeedChecked,
        ] {
            assert_eq!(serde_json::to_value(s).unwrap(), s.name());
        }
    }
}
