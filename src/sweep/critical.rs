//! Critical speeds of a map: for each combination of the varied fields, the speeds where the
//! least-damped ζ crosses zero, root-found between grid speeds by
//! [`crate::stability::curve::critical_speeds`] (Brent's method on fresh stability points).

use super::grid::GridSpec;
use super::point::PointRow;
use super::run::PointModel;
use crate::case::Case;
use crate::stability::curve::{Outcome, StabilityPoint};
use crate::stability::modes::Mode;
use rayon::prelude::*;
use serde::Serialize;

/// One zero crossing of ζ against speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalSpeed {
    /// Combination index of the varied fields.
    pub combo: usize,
    /// Field values of the combination, one per axis.
    pub values: Vec<f64>,
    /// 0 for the lowest crossing of this combination, 1 for the next, ...
    pub branch: usize,
    /// Critical speed (m/s).
    pub speed_m_s: f64,
}

/// The row as a stability point carrying only what the bracket search reads: the least-damped
/// mode's ζ (other mode data of the row are copied; unknowns are NaN).
fn as_stability_point(row: &PointRow, spec: &GridSpec) -> StabilityPoint {
    let outcome = match row.zeta {
        Some(zeta) => Outcome::Modes {
            modes: vec![Mode {
                dof: row.mode.clone().unwrap_or_default(),
                exponent_re: row.exponent_re.unwrap_or(f64::NAN),
                exponent_im: f64::NAN,
                zeta,
                frequency_hz: row.frequency_hz.unwrap_or(f64::NAN),
                participation: f64::NAN,
                runner_up: f64::NAN,
                ambiguous: row.ambiguous.unwrap_or(false),
                ..Mode::default()
            }],
        },
        None => Outcome::Failed {
            message: row.message.clone(),
        },
    };
    StabilityPoint {
        speed_m_s: row.speed_m_s,
        gap_m: row.gap_m,
        quasi_static_hz: row.quasi_static_hz,
        method: spec.method.primary(),
        liouville_residual: None,
        outcome,
    }
}

/// Critical speeds of every combination of a complete map (`rows` ordered by point index, one
/// per point), ordered by combination and speed.
///
/// # Panics
/// If `rows` is not the complete table of `spec` (a caller's bug).
#[track_caller]
pub fn critical_speeds_of_map(
    spec: &GridSpec,
    cases: &[Case],
    rows: &[PointRow],
) -> Vec<CriticalSpeed> {
    assert_eq!(rows.len(), spec.n_points(), "one row per grid point");
    let nv = spec.speeds_m_s.len();
    let per_combo: Vec<Vec<CriticalSpeed>> = (0..spec.n_combos())
        .into_par_iter()
        .map(|combo| {
            let points: Vec<StabilityPoint> = rows[combo * nv..(combo + 1) * nv]
                .iter()
                .map(|r| as_stability_point(r, spec))
                .collect();
            let case = &cases[combo];
            let model = PointModel::for_sweep(case, super::run::table_speeds(spec));
            let range = (case.operating.gap_min_m, case.operating.gap_max_m);
            let values = spec.combo_values(combo);
            let mut speeds = model.critical_speeds(&points, range, spec.method.primary());
            speeds.sort_by(f64::total_cmp);
            let at = |(branch, speed_m_s)| CriticalSpeed {
                combo,
                values: values.clone(),
                branch,
                speed_m_s,
            };
            speeds.into_iter().enumerate().map(at).collect()
        })
        .collect();
    per_combo.concat()
}

/// Points of the interpolating polynomial used by [`grid_zero_crossings`]: 4 (cubic), so that
/// the interpolation error of ζ(v) is `O(h⁴ ζ⁗)` for a speed step `h`.
pub const GRID_INTERPOLATION_POINTS: usize = 4;

/// The speeds where ζ crosses zero, read from a map's own grid without new stability points:
/// between neighbouring speeds with ζ of opposite signs, the root of the cubic through the four
/// nearest grid points (Lagrange form, the stencil shifted inwards at the ends of the axis),
/// found by Brent's method to 1e-12 m/s. Where a stencil point has no damping factor (NaN) the
/// crossing falls back to the straight line between the two bracketing points.
///
/// `speeds` must be strictly increasing and of the length of `zeta`.
pub fn grid_zero_crossings(speeds: &[f64], zeta: &[f64]) -> Vec<f64> {
    let n = speeds.len().min(zeta.len());
    let mut roots = Vec::new();
    for k in 0..n.saturating_sub(1) {
        let (a, b) = (zeta[k], zeta[k + 1]);
        if !(a.is_finite() && b.is_finite()) || a * b > 0.0 {
            continue;
        }
        if a == 0.0 {
            roots.push(speeds[k]);
            continue;
        }
        if b == 0.0 {
            if k + 2 == n {
                roots.push(speeds[k + 1]);
            }
            continue;
        }
        let start = k
            .saturating_sub(1)
            .min(n.saturating_sub(GRID_INTERPOLATION_POINTS));
        let stencil = start..(start + GRID_INTERPOLATION_POINTS).min(n);
        let cubic = stencil.len() == GRID_INTERPOLATION_POINTS
            && stencil.clone().all(|i| zeta[i].is_finite());
        let (xs, ys): (&[f64], &[f64]) = if cubic {
            (&speeds[stencil.clone()], &zeta[stencil])
        } else {
            (&speeds[k..k + 2], &zeta[k..k + 2])
        };
        let p = |v: f64| crate::quadrature::lagrange_interpolate(xs, ys, v);
        if let Some(v) = crate::quadrature::brent_root(p, speeds[k], speeds[k + 1], 1e-12) {
            roots.push(v);
        }
    }
    roots
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_crossings_are_exact_for_cubics_and_lines() {
        // A cubic with one root in (1.5, 2.5): the 4-point interpolation reproduces it exactly.
        let f = |v: f64| (v - 2.2) * (v * v + 1.0);
        let speeds: Vec<f64> = (0..8).map(|k| 0.5 + 0.5 * k as f64).collect();
        let z: Vec<f64> = speeds.iter().map(|&v| f(v)).collect();
        let r = grid_zero_crossings(&speeds, &z);
        assert_eq!(r.len(), 1);
        assert!((r[0] - 2.2).abs() < 1e-11, "{r:?}");
        // NaN next to the bracket: the straight line between the bracketing points.
        let mut z2 = z.clone();
        z2[2] = f64::NAN;
        let r = grid_zero_crossings(&speeds, &z2);
        let (a, b) = (z[3], z[4]);
        let line = speeds[3] - a * (speeds[4] - speeds[3]) / (b - a);
        assert!((r[0] - line).abs() < 1e-11, "{r:?} vs {line}");
        // Two crossings, one at the end of the axis, and none without a sign change.
        let z3 = [1.0, -1.0, -2.0, 1.0];
        assert_eq!(grid_zero_crossings(&[0.0, 1.0, 2.0, 3.0], &z3).len(), 2);
        assert!(grid_zero_crossings(&[0.0, 1.0], &[1.0, 2.0]).is_empty());
        assert_eq!(grid_zero_crossings(&[0.0, 1.0], &[1.0, 0.0]), vec![1.0]);
    }
}
