//! Dense grid search over one or two design fields (the others held), used as the reference the
//! optimiser is compared with and as the ripple landscape of the figures.

use super::design::Problem;
use super::evaluate::{Evaluation, Evaluator};
use rayon::prelude::*;

/// Objective and feasibility on a grid; `[iy][ix]`, one row when only one field varies.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GridResult {
    /// Index of the field along x.
    pub x_field: usize,
    /// Index of the field along y, if two vary.
    pub y_field: Option<usize>,
    /// Values of the x field.
    pub x: Vec<f64>,
    /// Values of the y field (one dummy value when only x varies).
    pub y: Vec<f64>,
    /// Objective; NaN where the design is invalid (e.g. overlapping magnets).
    pub objective: Vec<Vec<f64>>,
    /// Smallest normalised constraint `min_i c_i` (≥ 0: feasible); NaN where invalid.
    pub min_constraint: Vec<Vec<f64>>,
    /// The feasible grid point with the least objective.
    pub best: Option<Evaluation>,
    /// Steady states computed.
    pub steady_states: usize,
}

/// Evaluate `problem` on `nx` (× `ny`) equally spaced values of fields `x_field` (and `y_field`)
/// over their bounds, the other fields at the physical design `held`.
pub fn grid_search(
    problem: &Problem,
    x_field: usize,
    y_field: Option<(usize, usize)>,
    nx: usize,
    held: &[f64],
) -> GridResult {
    assert!(
        nx >= 2 && y_field.is_none_or(|(_, ny)| ny >= 2),
        "a grid needs at least 2 points per axis"
    );
    let ev = Evaluator::new(problem);
    let axis = |k: usize, n: usize| -> Vec<f64> {
        let f = &problem.fields[k];
        (0..n)
            .map(|i| f.lo + (f.hi - f.lo) * i as f64 / (n - 1) as f64)
            .collect()
    };
    let x = axis(x_field, nx);
    let y = y_field.map_or(vec![0.0], |(k, ny)| axis(k, ny));
    let cells: Vec<(usize, usize)> = (0..y.len())
        .flat_map(|iy| (0..nx).map(move |ix| (iy, ix)))
        .collect();
    let results: Vec<Option<Evaluation>> = cells
        .par_iter()
        .map(|&(iy, ix)| {
            let mut design = held.to_vec();
            design[x_field] = x[ix];
            if let Some((k, _)) = y_field {
                design[k] = y[iy];
            }
            ev.evaluate(&problem.to_unit(&design))
        })
        .collect();
    let feasible_tol = super::scp::Settings::default().feasibility_tolerance;
    let best = results
        .iter()
        .flatten()
        .filter(|e| e.violation() <= feasible_tol)
        .min_by(|a, b| a.objective.total_cmp(&b.objective))
        .cloned();
    let field = |f: &dyn Fn(&Evaluation) -> f64| -> Vec<Vec<f64>> {
        results
            .chunks(nx)
            .map(|row| row.iter().map(|e| e.as_ref().map_or(f64::NAN, f)).collect())
            .collect()
    };
    let min_c = |e: &Evaluation| e.constraints.iter().copied().fold(f64::INFINITY, f64::min);
    GridResult {
        x_field,
        y_field: y_field.map(|(k, _)| k),
        objective: field(&|e| e.objective),
        min_constraint: field(&min_c),
        x,
        y,
        best,
        steady_states: ev.steady_states(),
    }
}
