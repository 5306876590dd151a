//! Critical speeds of a map: for each combination of the varied fields, the speeds where the
//! least-damped ζ crosses zero, root-found between grid speeds by
//! [`crate::stability::curve::critical_speeds`] (Brent's method on fresh stability points).

use super::grid::GridSpec;
use super::point::PointRow;
use crate::case::Case;
use crate::model::Maglev;
use crate::stability::curve::{critical_speeds, Outcome, StabilityPoint};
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
                static_instability: false,
                shares: Vec::new(),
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
        method: spec.method,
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
            let model = Maglev::from_case(case);
            let range = (case.operating.gap_min_m, case.operating.gap_max_m);
            let values = spec.combo_values(combo);
            let mut speeds = critical_speeds(&model, &points, range, spec.method);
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
