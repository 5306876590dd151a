//! Sequential convex programming: the trust-region loop from one start, and the multi-start
//! driver (see the module doc of [`crate::optimize`] for the subproblem).

use super::design::Problem;
use super::evaluate::{Evaluation, Evaluator};
use super::subproblem::{
    project_start, solve_step_with, Linearisation, Step, CLARABEL_MAX_ITERATIONS,
};
use super::OptimizeError;
use rayon::prelude::*;

/// Algorithm settings (defaults are the tested values).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Settings {
    /// Number of starts: the case's own design, then a Latin hypercube.
    pub starts: usize,
    /// Most subproblems per start.
    pub max_iterations: usize,
    /// Initial trust radius (∞-norm, normalised units).
    pub initial_radius: f64,
    /// Stop when the trust radius falls below this (normalised units: 1e-3 of each range).
    pub min_radius: f64,
    /// Largest trust radius.
    pub max_radius: f64,
    /// Initial ℓ1 penalty μ on the normalised constraint violation.
    pub penalty: f64,
    /// A run that stops infeasible raises μ tenfold and continues, up to this.
    pub max_penalty: f64,
    /// Forward-difference step (normalised units).
    pub fd_step: f64,
    /// Accept a step when actual / predicted merit reduction ≥ this.
    pub accept_ratio: f64,
    /// Stop when the predicted merit reduction ≤ this × max(merit, 1e-3).
    pub tolerance: f64,
    /// A design is feasible when its total normalised violation ≤ this.
    pub feasibility_tolerance: f64,
    /// Iteration limit of each Clarabel subproblem (Clarabel's default, 200; the subproblems
    /// here solve in ~10-25). A subproblem not solved within it stops the run
    /// ([`StopReason::SubproblemFailed`]).
    pub clarabel_max_iterations: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            starts: 6,
            max_iterations: 30,
            initial_radius: 0.1,
            min_radius: 1e-3,
            max_radius: 0.5,
            // Objective values are O(0.1-1); a violation of 1 % of the weight then costs more than
            // any ripple reduction it could buy.
            penalty: 10.0,
            max_penalty: 1e4,
            // The steady state is smooth in the geometry to ~1e-9 relative (ring truncation at the
            // window tolerance), so a 1e-4 step gives derivatives to ~1e-5 relative.
            fd_step: 1e-4,
            accept_ratio: 0.1,
            tolerance: 1e-6,
            feasibility_tolerance: 1e-6,
            clarabel_max_iterations: CLARABEL_MAX_ITERATIONS,
        }
    }
}

/// One subproblem of a run and what its trial step gave.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Iterate {
    /// Subproblem number within the run (from 0).
    pub iteration: usize,
    /// Physical design at which the subproblem was built.
    pub x: Vec<f64>,
    /// Objective there.
    pub objective: f64,
    /// Constraint violation there.
    pub violation: f64,
    /// Trust radius of the subproblem.
    pub radius: f64,
    /// Penalty μ of the subproblem.
    pub penalty: f64,
    /// Physical trial design `x + step`.
    pub trial_x: Vec<f64>,
    /// The subproblem's step and Clarabel status.
    pub step: Step,
    /// Predicted merit reduction.
    pub predicted: f64,
    /// Actual merit reduction (NaN when the trial design could not be evaluated).
    pub actual: f64,
    /// Whether the trial point became the new iterate.
    pub accepted: bool,
    /// Steady states computed by this run so far.
    pub steady_states: usize,
}

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The model predicts no further reduction: a stationary point of the merit.
    Converged,
    /// The trust region shrank below [`Settings::min_radius`].
    SmallRadius,
    /// [`Settings::max_iterations`] subproblems were solved.
    MaxIterations,
    /// Clarabel did not solve a subproblem (its status is in the history).
    SubproblemFailed,
    /// The design or a finite-difference neighbour could not be evaluated.
    EvaluationFailed,
}

/// One start of the multi-start method.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Run {
    /// Physical start design.
    pub start_x: Vec<f64>,
    /// The start, evaluated.
    pub start: Option<Evaluation>,
    /// The last accepted iterate.
    pub end: Option<Evaluation>,
    /// Every subproblem.
    pub history: Vec<Iterate>,
    /// Why it stopped.
    pub stop: StopReason,
    /// Steady states computed by this run.
    pub steady_states: usize,
    /// Stability points computed by this run.
    pub stability_points: usize,
}

impl Run {
    /// The accepted path (physical designs), start first.
    pub fn path(&self) -> Vec<Vec<f64>> {
        let mut p: Vec<Vec<f64>> = self.start.iter().map(|e| e.x.clone()).collect();
        p.extend(
            self.history
                .iter()
                .filter(|i| i.accepted)
                .map(|i| i.trial_x.clone()),
        );
        p
    }

    /// The accepted path with the objective at each point (`(x, f)`, start first): the
    /// designs each subproblem was built at (a rejected step keeps it, so repeats are
    /// dropped), then the last accepted iterate.
    pub fn path_objectives(&self) -> Vec<(Vec<f64>, f64)> {
        let mut p: Vec<(Vec<f64>, f64)> = Vec::new();
        let points = self.history.iter().map(|i| (&i.x, i.objective));
        let start = self.start.iter().map(|e| (&e.x, e.objective));
        let end = self.end.iter().map(|e| (&e.x, e.objective));
        for (x, f) in start.chain(points).chain(end) {
            if p.last().is_none_or(|(last, _)| last != x) {
                p.push((x.clone(), f));
            }
        }
        p
    }
}

/// All runs and the best design.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OptimizeResult {
    /// The problem.
    pub problem: Problem,
    /// The settings.
    pub settings: Settings,
    /// Constraint names, in the order of [`Evaluation::constraints`].
    pub constraint_labels: Vec<String>,
    /// One run per start.
    pub runs: Vec<Run>,
    /// Index of the run that found [`OptimizeResult::best`].
    pub best_run: Option<usize>,
    /// The best end point: feasible with the least objective, else the least merit.
    pub best: Option<Evaluation>,
    /// Whether `best` is feasible.
    pub feasible: bool,
    /// Steady states computed, all runs.
    pub steady_states: usize,
    /// Stability points computed, all runs.
    pub stability_points: usize,
    /// Subproblems solved, all runs.
    pub subproblems: usize,
    /// Whether Clarabel returned `Solved` for every subproblem.
    pub all_subproblems_solved: bool,
}

/// Minimise the ripple of `problem` by SCP from `settings.starts` deterministic starts.
pub fn optimize(problem: &Problem, settings: &Settings) -> Result<OptimizeResult, OptimizeError> {
    optimize_from(
        problem,
        settings,
        &start_points(problem, settings.starts.max(1)),
    )
}

/// As [`optimize`] from the given normalised starts (each projected onto the linear
/// constraints first), e.g. to polish a grid point.
pub fn optimize_from(
    problem: &Problem,
    settings: &Settings,
    starts: &[Vec<f64>],
) -> Result<OptimizeResult, OptimizeError> {
    let linear = problem.linear_unit();
    let starts: Vec<Vec<f64>> = starts
        .iter()
        .map(|u| project_start(u, &linear))
        .collect::<Result<_, _>>()
        .map_err(|status| OptimizeError::EmptyDesignSpace {
            detail: format!("projection of a start: {status}"),
        })?;
    let runs: Vec<Run> = starts
        .par_iter()
        .map(|u| run_from(problem, settings, &linear, u))
        .collect();
    let tol = settings.feasibility_tolerance;
    let key = |r: &Run| {
        r.end.as_ref().map(|e| {
            (
                e.violation() > tol,
                if e.violation() > tol {
                    e.merit(settings.penalty)
                } else {
                    e.objective
                },
            )
        })
    };
    let best_run = (0..runs.len())
        .filter_map(|k| key(&runs[k]).map(|kk| (k, kk)))
        .min_by(|a, b| a.1 .0.cmp(&b.1 .0).then(a.1 .1.total_cmp(&b.1 .1)))
        .map(|(k, _)| k);
    let best = best_run.and_then(|k| runs[k].end.clone());
    let iterates = runs.iter().flat_map(|r| &r.history);
    Ok(OptimizeResult {
        problem: problem.clone(),
        settings: settings.clone(),
        constraint_labels: Evaluator::new(problem).constraint_labels(),
        feasible: best.as_ref().is_some_and(|e| e.violation() <= tol),
        best_run,
        best,
        steady_states: runs.iter().map(|r| r.steady_states).sum(),
        stability_points: runs.iter().map(|r| r.stability_points).sum(),
        subproblems: runs.iter().map(|r| r.history.len()).sum(),
        all_subproblems_solved: iterates.clone().all(|i| i.step.status == "Solved"),
        runs,
    })
}

/// Normalised starts: the case's own design, then a centred Latin hypercube of `count − 1`
/// points (fixed seed, so runs are reproducible).
pub fn start_points(problem: &Problem, count: usize) -> Vec<Vec<f64>> {
    let n = problem.dim();
    let mut out = vec![problem.to_unit(&problem.base_design())];
    let m = count - 1;
    let mut rng = SplitMix(0x6d61_676c_6576 ^ (n as u64) << 32 ^ m as u64);
    let columns: Vec<Vec<usize>> = (0..n)
        .map(|_| {
            let mut p: Vec<usize> = (0..m).collect();
            for i in (1..m).rev() {
                p.swap(i, (rng.next() % (i as u64 + 1)) as usize);
            }
            p
        })
        .collect();
    out.extend((0..m).map(|k| {
        columns
            .iter()
            .map(|c| (c[k] as f64 + 0.5) / m as f64)
            .collect()
    }));
    out
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny deterministic generator for the starts.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// The trust-region SCP loop from the normalised start `u0`.
fn run_from(problem: &Problem, s: &Settings, linear: &[(Vec<f64>, f64)], u0: &[f64]) -> Run {
    let ev = Evaluator::new(problem);
    let start = ev.evaluate(u0);
    let mut run = Run {
        start_x: problem.to_physical(u0),
        start: start.clone(),
        end: start.clone(),
        history: vec![],
        stop: StopReason::EvaluationFailed,
        steady_states: 0,
        stability_points: 0,
    };
    let Some(mut current) = start else {
        return finish(run, &ev);
    };
    let (mut radius, mut penalty) = (s.initial_radius, s.penalty);
    let mut lin = linearise(&ev, &current, linear, s.fd_step);
    run.stop = loop {
        let Some(model) = &lin else {
            break StopReason::EvaluationFailed;
        };
        if run.history.len() >= s.max_iterations {
            break StopReason::MaxIterations;
        }
        let step = solve_step_with(
            model,
            linear,
            &current.u,
            radius,
            penalty,
            s.clarabel_max_iterations,
        );
        let merit = current.merit(penalty);
        let predicted = merit - model.model_merit(&step.d, penalty);
        let mut it = Iterate::at(
            run.history.len(),
            &current,
            (radius, penalty),
            step,
            predicted,
        );
        if !it.step.solved || predicted <= s.tolerance * merit.max(1e-3) {
            let stop = if it.step.solved {
                StopReason::Converged
            } else {
                StopReason::SubproblemFailed
            };
            it.steady_states = ev.steady_states();
            run.history.push(it);
            if stop == StopReason::Converged
                && raise_penalty(&mut penalty, &mut radius, &current, s)
            {
                continue;
            }
            break stop;
        }
        let trial = try_step(problem, &ev, &current, &mut it, merit, penalty);
        let ratio = it.actual / predicted;
        let step_len = it.step.d.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        it.accepted = ratio >= s.accept_ratio;
        radius = next_radius(radius, step_len, ratio, s);
        if let (true, Some(t)) = (it.accepted, trial) {
            current = t;
            lin = linearise(&ev, &current, linear, s.fd_step);
        }
        it.steady_states = ev.steady_states();
        run.history.push(it);
        if radius < s.min_radius && !raise_penalty(&mut penalty, &mut radius, &current, s) {
            break StopReason::SmallRadius;
        }
    };
    run.end = Some(current);
    finish(run, &ev)
}

/// Evaluate the trial point of `it`'s step from `current` (clamped to the box), recording
/// its physical values and the actual merit decrease in `it`.
fn try_step(
    problem: &Problem,
    ev: &Evaluator<'_>,
    current: &Evaluation,
    it: &mut Iterate,
    merit: f64,
    penalty: f64,
) -> Option<Evaluation> {
    let u: Vec<f64> = current
        .u
        .iter()
        .zip(&it.step.d)
        .map(|(u, d)| (u + d).clamp(0.0, 1.0))
        .collect();
    it.trial_x = problem.to_physical(&u);
    let trial = ev.evaluate(&u);
    it.actual = trial
        .as_ref()
        .map_or(f64::NAN, |t| merit - t.merit(penalty));
    trial
}

impl Iterate {
    /// Iteration `iteration` from `current` with trust radius and penalty `(radius, penalty)`,
    /// the subproblem's `step` and its predicted merit decrease; not yet tried.
    fn at(
        iteration: usize,
        current: &Evaluation,
        (radius, penalty): (f64, f64),
        step: Step,
        predicted: f64,
    ) -> Iterate {
        Iterate {
            iteration,
            x: current.x.clone(),
            objective: current.objective,
            violation: current.violation(),
            radius,
            penalty,
            trial_x: current.x.clone(),
            step,
            predicted,
            actual: f64::NAN,
            accepted: false,
            steady_states: 0,
        }
    }
}

/// An infeasible stationary point of the merit: raise μ tenfold (restoring the initial radius)
/// while below [`Settings::max_penalty`]; `false` when it may not be raised.
fn raise_penalty(penalty: &mut f64, radius: &mut f64, current: &Evaluation, s: &Settings) -> bool {
    let raise = current.violation() > s.feasibility_tolerance && 10.0 * *penalty <= s.max_penalty;
    if raise {
        *penalty *= 10.0;
        *radius = s.initial_radius;
    }
    raise
}

fn finish(mut run: Run, ev: &Evaluator) -> Run {
    run.steady_states = ev.steady_states();
    run.stability_points = ev.stability_points();
    run
}

/// Trust-radius update from the reduction ratio (NaN: the trial failed, shrink).
fn next_radius(radius: f64, step_len: f64, ratio: f64, s: &Settings) -> f64 {
    if ratio.is_nan() || ratio < s.accept_ratio {
        0.5 * radius.min(step_len)
    } else if ratio < 0.25 {
        0.5 * radius
    } else if ratio > 0.75 && step_len >= 0.99 * radius {
        (2.0 * radius).min(s.max_radius)
    } else {
        radius
    }
}

/// Forward differences of the residuals and constraints about `e` (one design per coordinate,
/// evaluated in parallel); the step goes backwards where a forward step would leave the box or
/// the geometric constraints.
fn linearise(
    ev: &Evaluator,
    e: &Evaluation,
    linear: &[(Vec<f64>, f64)],
    h: f64,
) -> Option<Linearisation> {
    let n = e.u.len();
    let inside = |u: &[f64]| {
        u.iter().all(|v| (0.0..=1.0).contains(v))
            && linear
                .iter()
                .all(|(a, b)| a.iter().zip(u).map(|(a, u)| a * u).sum::<f64>() + b >= 0.0)
    };
    let columns: Vec<Option<(f64, Evaluation)>> = (0..n)
        .into_par_iter()
        .map(|j| {
            [h, -h].into_iter().find_map(|hj| {
                let mut u = e.u.clone();
                u[j] += hj;
                if !inside(&u) {
                    return None;
                }
                ev.evaluate(&u).map(|t| (hj, t))
            })
        })
        .collect();
    let columns: Vec<(f64, Evaluation)> = columns.into_iter().collect::<Option<_>>()?;
    let diff = |a: &[f64], b: &[f64], hj: f64| {
        a.iter()
            .zip(b)
            .map(|(a, b)| (a - b) / hj)
            .collect::<Vec<f64>>()
    };
    let jacobians = (0..e.residuals.len())
        .map(|v| {
            let cols: Vec<Vec<f64>> = columns
                .iter()
                .map(|(hj, t)| diff(&t.residuals[v], &e.residuals[v], *hj))
                .collect();
            (0..e.residuals[v].len())
                .map(|r| cols.iter().map(|c| c[r]).collect())
                .collect()
        })
        .collect();
    let cols: Vec<Vec<f64>> = columns
        .iter()
        .map(|(hj, t)| diff(&t.constraints, &e.constraints, *hj))
        .collect();
    let gradients = (0..e.constraints.len())
        .map(|i| cols.iter().map(|c| c[i]).collect())
        .collect();
    Some(Linearisation {
        residuals: e.residuals.clone(),
        jacobians,
        constraints: e.constraints.clone(),
        gradients,
    })
}
