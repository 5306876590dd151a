//! Evaluating the points of a map in parallel.
//!
//! Each point is computed by [`evaluate`] on its own, from its own case and model, so its
//! numbers do not depend on which thread runs it or in which order; results come back ordered
//! as the list of points asked for.

use super::grid::GridSpec;
use super::point::{evaluate, PointRow};
use crate::case::Case;
use crate::model::Maglev;
use crate::network::from_case::network_model;
use crate::network::steady::NetworkModel;
use crate::stability::curve::{
    critical_speeds, network_critical_speeds_by, network_stability_point_by, stability_point,
    Method, Outcome, StabilityPoint,
};
use rayon::prelude::*;

/// Most field combinations of a map whose coil networks get a height table (about 20 MB each
/// on `scmaglev-like`, kept for the run): a larger map computes its points without one.
pub const MAP_TABLE_COMBOS: usize = 64;

/// The speed count a map's models are tabulated for ([`PointModel::for_sweep`]): the grid's
/// speeds, or 0 (no table) beyond [`MAP_TABLE_COMBOS`] combinations. A function of the spec
/// alone, so a point's numbers do not depend on the run or shard computing it.
pub fn table_speeds(spec: &GridSpec) -> usize {
    if spec.n_combos() <= MAP_TABLE_COMBOS {
        spec.speeds_m_s.len()
    } else {
        0
    }
}

/// What the points of one field combination are computed on: the vehicle model and, for a
/// `[network]` case, its coil network (or why the network could not be built: its points
/// then fail with that message).
#[derive(Clone, Debug)]
pub struct PointModel {
    /// The vehicle and, for a flat-coil case, the guideway.
    pub maglev: Maglev,
    /// The coil network of a `[network]` case.
    pub network: Option<Result<NetworkModel, String>>,
}

impl PointModel {
    /// The model of `case`.
    pub fn from_case(case: &Case) -> PointModel {
        PointModel {
            maglev: Maglev::from_case(case),
            network: network_model(case).map(|r| r.map_err(|e| format!("[network]: {e}"))),
        }
    }

    /// The model of `case` for a map of `n_speeds` speeds ([`table_speeds`]): a coil network
    /// with its height table from [`crate::network::steady::heights::TABLE_MIN_SPEEDS`]
    /// speeds on (the grid's speed count, not the points a run or a shard computes: a point's
    /// numbers do not depend on the sharding).
    pub fn for_sweep(case: &Case, n_speeds: usize) -> PointModel {
        let mut model = PointModel::from_case(case);
        model.tabulate(case, n_speeds);
        model
    }

    /// [`PointModel::for_sweep`] on a built model.
    pub fn tabulate(&mut self, case: &Case, n_speeds: usize) {
        let range = (case.operating.gap_min_m, case.operating.gap_max_m);
        self.network = match self.network.take() {
            Some(Ok(net)) => Some(Ok(net.for_sweep(range, n_speeds))),
            other => other,
        };
    }

    /// Stability at `speed` by `method`: on a coil network by that route on the mesh currents
    /// ([`network_stability_point_by`]).
    pub fn stability_point(&self, speed: f64, range: (f64, f64), method: Method) -> StabilityPoint {
        match &self.network {
            None => stability_point(&self.maglev, speed, range, method),
            Some(Ok(net)) => network_stability_point_by(&self.maglev, net, speed, range, method),
            Some(Err(text)) => failed_point(speed, method, text.clone()),
        }
    }

    /// The critical speeds between the grid points of `points` ([`critical_speeds`]; none
    /// when the network could not be built).
    pub fn critical_speeds(
        &self,
        points: &[StabilityPoint],
        range: (f64, f64),
        method: Method,
    ) -> Vec<f64> {
        match &self.network {
            None => critical_speeds(&self.maglev, points, range, method),
            Some(Ok(net)) => network_critical_speeds_by(&self.maglev, net, points, range, method),
            Some(Err(_)) => Vec::new(),
        }
    }
}

/// A point by `method` without modes that failed with `message`.
fn failed_point(speed: f64, method: Method, message: String) -> StabilityPoint {
    StabilityPoint {
        speed_m_s: speed,
        gap_m: None,
        quasi_static_hz: None,
        method,
        liouville_residual: None,
        outcome: Outcome::Failed { message },
    }
}

/// The model of every combination that one of the points `todo` needs (`None` elsewhere),
/// built in parallel from `cases` ([`GridSpec::cases`]).
pub fn build_models(spec: &GridSpec, cases: &[Case], todo: &[usize]) -> Vec<Option<PointModel>> {
    let mut needed = vec![false; cases.len()];
    for &i in todo {
        needed[spec.split(i).1] = true;
    }
    cases
        .par_iter()
        .zip(needed)
        .map(|(case, need)| need.then(|| PointModel::for_sweep(case, table_speeds(spec))))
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
    models: &[Option<PointModel>],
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
