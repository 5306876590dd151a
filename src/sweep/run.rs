//! Evaluating the points of a map in parallel.
//!
//! Each point is computed by [`evaluate`] on its own, from its own case and model, so its
//! numbers do not depend on which thread runs it or in which order; results come back ordered
//! as the list of points asked for.

use super::grid::GridSpec;
use super::point::{evaluate, PointRow};
use crate::case::Case;
use crate::model::Maglev;
use rayon::prelude::*;

/// The model of every combination that one of the points `todo` needs (`None` elsewhere),
/// built in parallel from `cases` ([`GridSpec::cases`]).
pub fn build_models(spec: &GridSpec, cases: &[Case], todo: &[usize]) -> Vec<Option<Maglev>> {
    let mut needed = vec![false; cases.len()];
    for &i in todo {
        needed[spec.split(i).1] = true;
    }
    cases
        .par_iter()
        .zip(needed)
        .map(|(case, need)| need.then(|| Maglev::from_case(case)))
        .collect()
}

/// Evaluates the points `todo` in parallel, handing each finished row to `on_done` (which may
/// record it and fails the run by returning an error); returns the rows in the order of `todo`.
///
/// # Panics
/// If `models` lacks the model of a point's combination (a caller's bug).
#[track_caller]
pub fn run_points<E: Send>(
    spec: &GridSpec,
    cases: &[Case],
    models: &[Option<Maglev>],
    todo: &[usize],
    on_done: impl Fn(&PointRow) -> Result<(), E> + Sync,
) -> Result<Vec<PointRow>, E> {
    assert_eq!(models.len(), cases.len(), "one model slot per combination");
    todo.par_iter()
        .map(|&i| {
            let combo = spec.split(i).1;
            let model = models[combo]
                .as_ref()
                .expect("model built for every point to run");
            let row = evaluate(spec, i, model, &cases[combo]);
            on_done(&row).map(|()| row)
        })
        .collect()
}
