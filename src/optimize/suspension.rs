//! Design of the secondary damping: the smallest damper rate `c` (N s/m, the same on every
//! element of `[suspension]`, along one axis) for which every mode of the bogie and car body
//! has `ζ ≥ ζ_target` at every speed of a grid, with the speed and mode that bind.
//!
//! One variable, so a documented 1-D search instead of a constrained program (issue 19): with
//! `g(c) = min_v min_modes ζ(v, c) − ζ_target` (Floquet route at each speed's equilibrium gap,
//! which no damper moves), the answer is the first root of `g`. `g` is not monotone over all
//! `c`: a damper far stiffer than the springs locks the body to the bogie and the modes tend to
//! the rigid vehicle's (negative ζ above ~20 m/s in the report's case), so `g` rises to a
//! maximum and falls again ([`least_zeta_against_rate`] draws it). The search
//! ([`super::damping::smallest_root`], shared with the added damping to the ground) brackets
//! from the damper that gives the body bounce `ζ_target` with the bogie held,
//! `c_0 = 2 max(ζ_target, 0.01) sqrt(Σ k m_b) / n` (`n` elements, `Σ k` the springs along the
//! axis), doubling until `g ≥ 0` (or, past the maximum, until a doubling lowers `g`: the target
//! is out of reach, `NotReached`), then refines by Illinois regula falsi to the relative width
//! `rel_tol`; it assumes `g` increasing below its first root, which the verification at the
//! found rate and at 95 % of it checks (`tests/bogies.rs`). The reported `c` is the bracket's
//! upper end: it meets the target.

use super::damping::{smallest_root, DampingStatus};
use crate::geometry::Dof;
use crate::model::Maglev;
use crate::stability::curve::{stability_curve, Method, Outcome};

/// Why a secondary damper cannot be designed for a model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SuspensionDesignError {
    /// The case has no `[suspension]`.
    #[error("the case has no car body ([suspension]): there is no secondary damper to design")]
    NoCarBody,
    /// The axis is not a translation.
    #[error("the damper axis must be x, y or z, not {0}")]
    NotAnAxis(&'static str),
    /// The elements' dampers along the axis act on no free coordinate.
    #[error("the dampers along {axis} act on no free coordinate (bogie {bogie:?}, body {body:?})")]
    AxisActsOnNothing {
        /// The axis.
        axis: &'static str,
        /// The bogie's free dofs.
        bogie: Vec<&'static str>,
        /// The car body's free dofs.
        body: Vec<&'static str>,
    },
}

/// The least-damped mode at one speed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LeastMode {
    /// Its ζ.
    pub zeta: f64,
    /// Its coordinate's name (`bogie.z`, `body.z`).
    pub mode: String,
    /// Its frequency (Hz).
    pub frequency_hz: f64,
}

/// One speed of a check: the equilibrium gap and the least-damped mode (`None` with a gap:
/// the point failed, which counts as missing the target).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SpeedCheck {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Equilibrium gap (m); `None`: no equilibrium, the speed is not checked.
    pub gap_m: Option<f64>,
    /// The least-damped mode.
    pub least: Option<LeastMode>,
}

/// One speed of the result: without secondary damping and with the designed rate.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DesignPoint {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Equilibrium gap (m).
    pub gap_m: Option<f64>,
    /// The least-damped mode with no damper along the axis.
    pub without: Option<LeastMode>,
    /// The least-damped mode with the designed rate.
    pub with: Option<LeastMode>,
}

/// The smallest secondary damper rate for a target ζ.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SecondaryDamper {
    /// The target ζ.
    pub target_zeta: f64,
    /// The damper axis (`x`, `y`, `z`).
    pub axis: &'static str,
    /// The smallest rate per element (N s/m) meeting the target (see `status`).
    pub damper_n_s_m: f64,
    /// Number of elements.
    pub elements: usize,
    /// The case's own rate along the axis (N s/m per element).
    pub case_damper_n_s_m: f64,
    /// The speed with the least ζ at the found rate (the one that binds).
    pub binding_speed_m_s: Option<f64>,
    /// The mode that binds there.
    pub binding_mode: Option<String>,
    /// Relative width of the final bracket.
    pub rel_tol: f64,
    /// Outcome.
    pub status: DampingStatus,
    /// Per speed: gap, least-damped mode without and with the rate.
    pub points: Vec<DesignPoint>,
    /// Checks of the whole speed grid (Floquet curves).
    pub checks: usize,
}

/// `model` with every element's damper along `axis` set to `c` (N s/m).
pub fn with_secondary_damper(model: &Maglev, axis: Dof, c: f64) -> Maglev {
    let mut m = model.clone();
    if let Some(body) = m.vehicle.body.as_mut() {
        body.elements
            .iter_mut()
            .for_each(|e| e.damper[axis.index()] = c);
    }
    m
}

/// The least-damped mode at each speed with the rate `c` along `axis` (Floquet route).
pub fn check_rate(
    model: &Maglev,
    speeds: &[f64],
    gap_range: (f64, f64),
    axis: Dof,
    c: f64,
) -> Vec<SpeedCheck> {
    check_model(&with_secondary_damper(model, axis, c), speeds, gap_range)
}

/// The least-damped mode at each speed with the model's own rates (Floquet route).
pub fn check_model(model: &Maglev, speeds: &[f64], gap_range: (f64, f64)) -> Vec<SpeedCheck> {
    stability_curve(model, speeds, gap_range, Method::Floquet)
        .iter()
        .map(|p| SpeedCheck {
            speed_m_s: p.speed_m_s,
            gap_m: p.gap_m,
            least: match &p.outcome {
                Outcome::Modes { .. } => p.least_damped().map(|l| LeastMode {
                    zeta: l.zeta,
                    mode: l.dof.clone(),
                    frequency_hz: l.frequency_hz,
                }),
                _ => None,
            },
        })
        .collect()
}

/// `min_v ζ − target` over the checked speeds (a failed point: `-∞`; none checked: `+∞`).
pub fn margin(points: &[SpeedCheck], target: f64) -> f64 {
    points
        .iter()
        .filter(|p| p.gap_m.is_some())
        .map(|p| p.least.as_ref().map_or(f64::NEG_INFINITY, |l| l.zeta))
        .fold(f64::INFINITY, f64::min)
        - target
}

/// The binding point of a check: the speed and mode with the least ζ.
pub fn binding(points: &[SpeedCheck]) -> Option<(f64, &LeastMode)> {
    points
        .iter()
        .filter_map(|p| p.least.as_ref().map(|l| (p.speed_m_s, l)))
        .min_by(|a, b| a.1.zeta.total_cmp(&b.1.zeta))
}

/// Whether a secondary damper along `axis` can be designed for `model`: a car body, a
/// translation axis, dampers along it acting on a free coordinate.
pub fn check_axis(model: &Maglev, axis: Dof) -> Result<(), SuspensionDesignError> {
    elements_along(model, axis).map(|_| ())
}

/// The model's elements along `axis`: `(n, Σ k, the case's rate)`, after checking that their
/// dampers act on a free coordinate.
pub(crate) fn elements_along(
    model: &Maglev,
    axis: Dof,
) -> Result<(usize, f64, f64), SuspensionDesignError> {
    let body = model
        .vehicle
        .body
        .as_ref()
        .ok_or(SuspensionDesignError::NoCarBody)?;
    if axis.is_rotation() {
        return Err(SuspensionDesignError::NotAnAxis(axis.name()));
    }
    let a = axis.index();
    let mut unit = body.clone();
    for e in &mut unit.elements {
        e.damper = [0.0; 3];
        e.damper[a] = 1.0;
    }
    let (_, d) = unit.jacobian(&model.vehicle.free_dofs);
    let n = d.nrows();
    if (0..n).all(|i| (0..n).all(|j| d[(i, j)] == 0.0)) {
        return Err(SuspensionDesignError::AxisActsOnNothing {
            axis: axis.name(),
            bogie: model.vehicle.free_dofs.iter().map(|d| d.name()).collect(),
            body: body.free.iter().map(|d| d.name()).collect(),
        });
    }
    let k: f64 = body.elements.iter().map(|e| e.spring[a]).sum();
    let case = body.elements.first().map_or(0.0, |e| e.damper[a]);
    Ok((body.elements.len(), k, case))
}

/// Smallest secondary damper rate along `axis` for `ζ ≥ target` at every speed (module docs).
pub fn smallest_secondary_damper(
    model: &Maglev,
    speeds: &[f64],
    gap_range: (f64, f64),
    axis: Dof,
    target: f64,
    rel_tol: f64,
) -> Result<SecondaryDamper, SuspensionDesignError> {
    let (n, k, case_rate) = elements_along(model, axis)?;
    let m_b = model.vehicle.body.as_ref().map_or(0.0, |b| b.mass);
    let without = check_rate(model, speeds, gap_range, axis, 0.0);
    let mut checks = 1;
    let g0 = margin(&without, target);
    let (c, with, status) = if without.iter().all(|p| p.gap_m.is_none()) {
        (0.0, without.clone(), DampingStatus::NoSpeedChecked)
    } else if g0 >= 0.0 {
        (0.0, without.clone(), DampingStatus::MetWithoutDamping)
    } else {
        let first = (2.0 * target.max(0.01) * (k * m_b).sqrt() / n as f64).max(1.0);
        smallest_root(g0, first, rel_tol, |c| {
            checks += 1;
            let z = check_rate(model, speeds, gap_range, axis, c);
            (margin(&z, target), z)
        })
    };
    let bind = binding(&with);
    Ok(SecondaryDamper {
        target_zeta: target,
        axis: axis.name(),
        damper_n_s_m: c,
        elements: n,
        case_damper_n_s_m: case_rate,
        binding_speed_m_s: bind.map(|b| b.0),
        binding_mode: bind.map(|b| b.1.mode.clone()),
        rel_tol,
        status,
        points: without
            .into_iter()
            .zip(with)
            .map(|(a, b)| DesignPoint {
                speed_m_s: a.speed_m_s,
                gap_m: a.gap_m,
                without: a.least,
                with: b.least,
            })
            .collect(),
        checks,
    })
}

/// One rate of [`least_zeta_against_rate`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RatePoint {
    /// Damper rate per element (N s/m).
    pub damper_n_s_m: f64,
    /// Least ζ over the speeds and modes (`None`: no speed checked; `-∞` for a failed point
    /// is reported as `None` too).
    pub least_zeta: Option<f64>,
    /// Where it is reached.
    pub binding_speed_m_s: Option<f64>,
    /// Which mode.
    pub binding_mode: Option<String>,
}

/// The least ζ over `speeds` against the damper rate along `axis` (the design's landscape).
pub fn least_zeta_against_rate(
    model: &Maglev,
    speeds: &[f64],
    gap_range: (f64, f64),
    axis: Dof,
    rates: &[f64],
) -> Result<Vec<RatePoint>, SuspensionDesignError> {
    elements_along(model, axis)?;
    Ok(rates
        .iter()
        .map(|&c| {
            let z = check_rate(model, speeds, gap_range, axis, c);
            let g = margin(&z, 0.0);
            let bind = binding(&z);
            RatePoint {
                damper_n_s_m: c,
                least_zeta: g.is_finite().then_some(g),
                binding_speed_m_s: bind.map(|b| b.0),
                binding_mode: bind.map(|b| b.1.mode.clone()),
            }
        })
        .collect())
}
