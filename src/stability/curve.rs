//! Damping factor against speed (report Figure 11) and the critical speeds where the least-damped
//! mode crosses ζ = 0.
//!
//! At each speed: the equilibrium gap
//! ([`crate::steady::equilibrium::equilibrium_with_profile`]), the linearisation there, the
//! modes by the chosen route (the Hill route takes its spectra from the equilibrium search's last
//! flux profile when that was evaluated at the gap). Points are independent and computed in
//! parallel; each is computed the same way whatever the thread count. Critical speeds are roots of
//! `ζ_min(v)` found by Brent's method between grid speeds where its sign changes.

use super::floquet::{floquet_modes, MONODROMY_TOL};
use super::hill::{hill_modes_adaptive_from, network_hill_modes_adaptive, GroupSplit};
use super::linear::LinearModel;
use super::modes::Mode;
use super::StabilityError;
use crate::model::Maglev;
use crate::network::equilibrium::{height_equilibrium, HeightEquilibrium};
use crate::network::steady::NetworkModel;
use crate::quadrature::brent_root;
use crate::steady::equilibrium::equilibrium_with_profile;
use crate::steady::Equilibrium;
use rayon::prelude::*;

/// Largest accepted Liouville residual `|ln|det Φ(T)| - ∫ tr A dt|` of the Floquet route. The
/// monodromy is integrated to [`MONODROMY_TOL`]; measured residuals are ~1e-9 and below on the
/// report's cases and the two-row vehicle (tests/sixdof.rs asserts < 1e-7). The determinant
/// itself limits the check: with strongly damped multipliers (e.g. 3e6 N s/m of added damping,
/// `|μ| ~ e^-30`) LU round-off alone moves `ln|det Φ|` by ~1e-4. 1e-3 therefore flags a broken
/// integration (a sign error in the trace, a failed step) without failing such points; the
/// residual is reported with every Floquet point.
pub const LIOUVILLE_TOL: f64 = 1e-3;

/// Absolute tolerance of a critical speed (m/s).
pub const CRITICAL_SPEED_TOL: f64 = 1e-6;

/// Which eigenvalue route computes the modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Monodromy of the window system with the coil shift.
    Floquet,
    /// Harmonic balance with the shift symmetry, truncated at [`HILL_HARMONICS`].
    Hill,
}

/// Largest truncation of the Hill route in curves (adaptive: K = 2, then 4, then 8 while the
/// outermost harmonics hold too much energy, see [`hill_modes_adaptive`]): K = 4 agrees with
/// Floquet to < 1e-7 in ζ over 5-60 m/s for the report's cases (tests/hill.rs); below about
/// 3 m/s the heave frequency exceeds the coil-passing frequency and K = 8 is needed for 1e-6
/// (measured at 2.4-2.6 m/s: K = 4 errs by 2e-5, K = 7 by 3e-7).
pub const HILL_HARMONICS: usize = 8;

/// What one speed point produced.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    /// Modes were computed.
    Modes {
        /// One mode per free degree of freedom.
        modes: Vec<Mode>,
    },
    /// No equilibrium gap in the case's range at this speed.
    NoEquilibrium {
        /// Why (lift below or above the weight over the range).
        reason: String,
    },
    /// A numerical failure (integration, eigenvalues).
    Failed {
        /// The message.
        message: String,
    },
}

/// One speed of a stability curve.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StabilityPoint {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Equilibrium gap (m), when found.
    pub gap_m: Option<f64>,
    /// Quasi-static heave frequency sqrt(k/m) (Hz), when found.
    pub quasi_static_hz: Option<f64>,
    /// Route used.
    pub method: Method,
    /// Floquet route: `ln|det Φ(T)| - ∫ tr A dt` of the monodromy before the coil shift
    /// (Liouville's formula; checked against [`LIOUVILLE_TOL`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub liouville_residual: Option<f64>,
    /// Result.
    #[serde(flatten)]
    pub outcome: Outcome,
}

impl StabilityPoint {
    /// The least-damped mode, when modes were computed.
    pub fn least_damped(&self) -> Option<&Mode> {
        match &self.outcome {
            Outcome::Modes { modes } => modes.iter().min_by(|a, b| a.zeta.total_cmp(&b.zeta)),
            _ => None,
        }
    }
}

/// Stability at one speed by `method`.
pub fn stability_point(
    model: &Maglev,
    speed: f64,
    gap_range: (f64, f64),
    method: Method,
) -> StabilityPoint {
    // The equilibrium's last flux profile serves the Hill spectra when it is at the gap.
    let (eq, profile) = equilibrium_with_profile(model, speed, gap_range.0, gap_range.1);
    let Equilibrium::Found { gap, stiffness } = eq else {
        let reason = match eq {
            Equilibrium::LiftBelowWeight {
                lift_at_min_gap,
                weight,
            } => {
                format!("lift {lift_at_min_gap:.1} N at the smallest gap is below the weight {weight:.1} N")
            }
            Equilibrium::LiftAboveWeight {
                lift_at_max_gap,
                weight,
            } => {
                format!("lift {lift_at_max_gap:.1} N at the largest gap exceeds the weight {weight:.1} N")
            }
            Equilibrium::Found { .. } => unreachable!(),
        };
        return StabilityPoint {
            speed_m_s: speed,
            gap_m: None,
            quasi_static_hz: None,
            method,
            liouville_residual: None,
            outcome: Outcome::NoEquilibrium { reason },
        };
    };
    // Each bogie carries its share of the lift stiffness.
    let bogies = model.vehicle.n_bogies();
    let omega_ref = (stiffness.max(0.0) / (bogies as f64 * model.vehicle.mass)).sqrt();
    let result = match method {
        Method::Hill if bogies > 1 => Err(StabilityError::HillUnsupported(format!(
            "a vehicle of {bogies} bogies (suspension.bogies = \"per_row\")"
        ))),
        Method::Floquet => floquet_modes(
            &LinearModel::new(model, speed, gap),
            omega_ref,
            MONODROMY_TOL,
        )
        .map(|r| (r.modes, Some(r.liouville_residual))),
        Method::Hill => hill_modes_adaptive_from(
            model,
            speed,
            gap,
            profile.as_ref(),
            HILL_HARMONICS,
            omega_ref,
        )
        .map(|(m, _)| (m, None)),
    };
    point_of(speed, gap, omega_ref, method, result)
}

/// The point at `speed` with the equilibrium `gap` (m), the reference frequency `omega_ref`
/// (rad/s) and the route's modes and Liouville residual (checked against [`LIOUVILLE_TOL`]).
fn point_of(
    speed: f64,
    gap: f64,
    omega_ref: f64,
    method: Method,
    result: Result<(Vec<Mode>, Option<f64>), super::StabilityError>,
) -> StabilityPoint {
    let (outcome, liouville_residual) = match result {
        Ok((_, Some(res))) if res.is_nan() || res.abs() > LIOUVILLE_TOL => (
            Outcome::Failed {
                message: format!(
                    "Liouville check failed: ln|det Φ(T)| - ∫ tr A dt = {res:e}, allowed {LIOUVILLE_TOL:e} (monodromy inaccurate)"
                ),
            },
            Some(res),
        ),
        Ok((modes, res)) => (Outcome::Modes { modes }, res),
        Err(e) => (
            Outcome::Failed {
                message: e.to_string(),
            },
            None,
        ),
    };
    StabilityPoint {
        speed_m_s: speed,
        gap_m: Some(gap),
        quasi_static_hz: Some(omega_ref / (2.0 * std::f64::consts::PI)),
        method,
        liouville_residual,
        outcome,
    }
}

/// Stability at one speed on the coil network `net` by the Floquet route
/// ([`network_stability_point_by`] with [`Method::Floquet`]).
pub fn network_stability_point(
    model: &Maglev,
    net: &NetworkModel,
    speed: f64,
    z_range: (f64, f64),
) -> StabilityPoint {
    network_stability_point_by(model, net, speed, z_range, Method::Floquet)
}

/// Stability at one speed on the coil network `net` by `method`: the height `z` in `z_range`
/// where the lift carries the weight ([`height_equilibrium`], `y = 0`), then the Floquet
/// route on the linearisation there ([`LinearModel::network`]) or the Hill route on the mesh
/// currents ([`network_hill_modes_adaptive`], the ladder up to [`HILL_HARMONICS`]); `gap_m` is
/// that height. `omega_ref = √(k/m)` from the equilibrium's vertical stiffness.
pub fn network_stability_point_by(
    model: &Maglev,
    net: &NetworkModel,
    speed: f64,
    z_range: (f64, f64),
    method: Method,
) -> StabilityPoint {
    let weight = model.vehicle.total_weight();
    let no_equilibrium = |reason: String| StabilityPoint {
        speed_m_s: speed,
        gap_m: None,
        quasi_static_hz: None,
        method,
        liouville_residual: None,
        outcome: Outcome::NoEquilibrium { reason },
    };
    let equilibrium = height_equilibrium(net, speed, 0.0, weight, z_range);
    let (z, stiffness) = match equilibrium.height_and_stiffness(weight) {
        Ok(found) => found,
        Err(reason) => return no_equilibrium(reason),
    };
    // The routes take the equilibrium's last profile again (bitwise what they would compute).
    let held = match &equilibrium {
        HeightEquilibrium::Found { steady, .. } => steady.held.clone(),
        _ => None,
    };
    let net = &net.holding(held);
    let omega_ref = (stiffness.max(0.0) / model.vehicle.mass).sqrt();
    let result = match method {
        Method::Floquet => {
            let lin = LinearModel::network(model, net, speed, z);
            floquet_modes(&lin, omega_ref, MONODROMY_TOL)
                .map(|r| (r.modes, Some(r.liouville_residual)))
        }
        Method::Hill => {
            let ladder = (HILL_HARMONICS, GroupSplit::MirrorGroups);
            network_hill_modes_adaptive(model, net, (speed, z), ladder, omega_ref)
                .map(|(m, _)| (m, None))
        }
    };
    point_of(speed, z, omega_ref, method, result)
}

/// [`network_stability_point_by`] at every speed (parallel, order preserved).
pub fn network_stability_curve_by(
    model: &Maglev,
    net: &NetworkModel,
    speeds: &[f64],
    z_range: (f64, f64),
    method: Method,
) -> Vec<StabilityPoint> {
    speeds
        .par_iter()
        .map(|&v| network_stability_point_by(model, net, v, z_range, method))
        .collect()
}

/// [`network_stability_curve_by`] by the Floquet route.
pub fn network_stability_curve(
    model: &Maglev,
    net: &NetworkModel,
    speeds: &[f64],
    z_range: (f64, f64),
) -> Vec<StabilityPoint> {
    network_stability_curve_by(model, net, speeds, z_range, Method::Floquet)
}

/// Stability at every speed (parallel, order preserved).
pub fn stability_curve(
    model: &Maglev,
    speeds: &[f64],
    gap_range: (f64, f64),
    method: Method,
) -> Vec<StabilityPoint> {
    speeds
        .par_iter()
        .map(|&v| stability_point(model, v, gap_range, method))
        .collect()
}

/// Speeds where the least-damped ζ changes sign between neighbouring grid points, refined by
/// Brent's method on `v -> ζ_min(v)`.
pub fn critical_speeds(
    model: &Maglev,
    points: &[StabilityPoint],
    gap_range: (f64, f64),
    method: Method,
) -> Vec<f64> {
    critical_speeds_by(points, |v| stability_point(model, v, gap_range, method))
}

/// [`critical_speeds`] on the coil network `net` by the Floquet route.
pub fn network_critical_speeds(
    model: &Maglev,
    net: &NetworkModel,
    points: &[StabilityPoint],
    z_range: (f64, f64),
) -> Vec<f64> {
    network_critical_speeds_by(model, net, points, z_range, Method::Floquet)
}

/// [`critical_speeds`] on the coil network `net` by `method` ([`network_stability_point_by`]).
pub fn network_critical_speeds_by(
    model: &Maglev,
    net: &NetworkModel,
    points: &[StabilityPoint],
    z_range: (f64, f64),
    method: Method,
) -> Vec<f64> {
    critical_speeds_by(points, |v| {
        network_stability_point_by(model, net, v, z_range, method)
    })
}

/// The roots of `ζ_min(v)` of the points `point(v)` between the grid points of `points` where it
/// changes sign.
fn critical_speeds_by(
    points: &[StabilityPoint],
    point: impl Fn(f64) -> StabilityPoint + Sync,
) -> Vec<f64> {
    let zeta = |p: &StabilityPoint| p.least_damped().map(|m| m.zeta);
    let brackets: Vec<(f64, f64)> = points
        .windows(2)
        .filter_map(|w| match (zeta(&w[0]), zeta(&w[1])) {
            (Some(a), Some(b)) if a * b < 0.0 => Some((w[0].speed_m_s, w[1].speed_m_s)),
            _ => None,
        })
        .collect();
    brackets
        .par_iter()
        .filter_map(|&(a, b)| {
            let f = |v: f64| point(v).least_damped().map_or(f64::NAN, |m| m.zeta);
            brent_root(f, a, b, CRITICAL_SPEED_TOL)
        })
        .collect()
}

/// Largest `|ζ_Floquet - ζ_Hill|` of the least-damped mode at which the two routes agree: the
/// agreement the tests demand of them (tests/hill.rs, tests/stability.rs); a larger
/// difference marks the point.
pub const ROUTE_AGREEMENT: f64 = 1e-6;

/// A speed where the Floquet and Hill routes disagree.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RouteDifference {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Least-damped ζ of the Floquet route, when it has modes.
    pub zeta_floquet: Option<f64>,
    /// Least-damped ζ of the Hill route, when it has modes.
    pub zeta_hill: Option<f64>,
    /// Why the point is marked.
    pub reason: String,
}

/// The speeds of two curves over the same speeds (Floquet, Hill) whose least-damped ζ differ by
/// more than [`ROUTE_AGREEMENT`], or where one route has modes and the other not.
pub fn route_differences(
    floquet: &[StabilityPoint],
    hill: &[StabilityPoint],
) -> Vec<RouteDifference> {
    floquet
        .iter()
        .zip(hill)
        .filter_map(|(f, h)| {
            let (zf, zh) = (
                f.least_damped().map(|m| m.zeta),
                h.least_damped().map(|m| m.zeta),
            );
            let ambiguous = |p: &StabilityPoint| p.least_damped().is_some_and(|m| m.ambiguous);
            let reason = match (zf, zh) {
                (Some(a), Some(b)) if (a - b).abs() > ROUTE_AGREEMENT => {
                    let mut r = format!(
                        "|ζ_Floquet - ζ_Hill| = {:.3e} > {ROUTE_AGREEMENT:e}",
                        (a - b).abs()
                    );
                    if ambiguous(f) || ambiguous(h) {
                        r.push_str(" (a route's mode is ambiguous)");
                    }
                    if let (Some(mf), Some(mh)) = (f.least_damped(), h.least_damped()) {
                        if let Some(why) = split_members_differ(mf, mh) {
                            r.push_str(&format!(" ({why})"));
                        }
                    }
                    r
                }
                (Some(_), None) => "the Hill route has no modes".to_string(),
                (None, Some(_)) => "the Floquet route has no modes".to_string(),
                _ => return None,
            };
            Some(RouteDifference {
                speed_m_s: f.speed_m_s,
                zeta_floquet: zf,
                zeta_hill: zh,
                reason,
            })
        })
        .collect()
}

/// Relative frequency difference within which two routes' parametric resonances are at the
/// same line `jΩ/2` (both report exactly `jΩ/2`: measured equal to ~1e-12 relative).
const SAME_LINE: f64 = 1e-9;

/// Relative difference of the real parts above which two routes' split-pair exponents are
/// different members: the members measured differ by 12-115 % (1.2 m coils at 3.0 m/s, 0.7 m
/// coils at 4 m/s), the routes' numerical disagreement on one member is below 2e-4 relative
/// (1.2 m coils at 2.6 m/s, K = 8).
const DIFFERENT_MEMBERS: f64 = 1e-2;

/// Why two parametric resonances at the same frequency have different ζ: the routes report
/// different members of the split pair (the real parts differ), naming the less damped. The
/// Floquet route takes a split partner only when it holds at least
/// [`AMBIGUITY_RATIO`](super::modes::AMBIGUITY_RATIO) of the matched member's energy share
/// (`modes::match_dofs`); on 1.2 m coils at 3.0 m/s the less damped member holds 0.40 against
/// 0.945, and the Hill route, which takes the largest real part on the line, finds it.
fn split_members_differ(floquet: &Mode, hill: &Mode) -> Option<String> {
    let same_line = (floquet.frequency_hz - hill.frequency_hz).abs()
        <= SAME_LINE * floquet.frequency_hz.abs().max(hill.frequency_hz.abs());
    let apart = (floquet.exponent_re - hill.exponent_re).abs()
        > DIFFERENT_MEMBERS * floquet.exponent_re.abs().max(hill.exponent_re.abs());
    if !(floquet.parametric_resonance && hill.parametric_resonance && same_line && apart) {
        return None;
    }
    let less_damped = if hill.exponent_re > floquet.exponent_re {
        "Hill's; the Floquet route takes a split partner only with at least half the matched member's energy share"
    } else {
        "Floquet's"
    };
    Some(format!(
        "both routes find the split pair at {:.4} Hz but report different members, Re λ = {:.4} (Floquet) and {:.4} (Hill) 1/s; the less damped is {less_damped}",
        floquet.frequency_hz, floquet.exponent_re, hill.exponent_re
    ))
}
