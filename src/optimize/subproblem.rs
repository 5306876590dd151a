//! The convex subproblems, solved by Clarabel: the trust-region SOCP step of the sequential
//! convex programme, and the projection of a start onto the linear constraints.
//!
//! Variables of the step `z = (d, t, s)`: the step `d ∈ ℝⁿ` in normalised coordinates, the
//! epigraph variable `t` of `max_v ‖r_v + J_v d‖₂`, and elastic slacks `s ∈ ℝᵐ` of the
//! linearised constraints. Clarabel's form is `A z + σ = b`, `σ ∈ K`; every cone row below is
//! written so that `σ` is the quantity that must lie in the cone.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Geometric constraints are imposed with this margin (normalised units): Clarabel's interior
/// points meet the constraints to ~1e-8, and the case validation rejects any overlap.
const GEOMETRY_MARGIN: f64 = 1e-7;

/// The model of the objective and constraints about the current iterate.
#[derive(Clone, Debug, Default)]
pub struct Linearisation {
    /// `r_v`, one vector per speed.
    pub residuals: Vec<Vec<f64>>,
    /// `J_v`, rows of `∂r_v / ∂u`, one matrix per speed.
    pub jacobians: Vec<Vec<Vec<f64>>>,
    /// `c_i` (≥ 0 when satisfied).
    pub constraints: Vec<f64>,
    /// `∇c_i` with respect to `u`.
    pub gradients: Vec<Vec<f64>>,
}

impl Linearisation {
    /// The model merit `max_v ‖r_v + J_v d‖₂ + μ Σ max(0, −(c_i + ∇c_i·d))`.
    pub fn model_merit(&self, d: &[f64], penalty: f64) -> f64 {
        let dot = |g: &[f64]| g.iter().zip(d).map(|(g, d)| g * d).sum::<f64>();
        let norm = |(r, j): (&Vec<f64>, &Vec<Vec<f64>>)| {
            r.iter()
                .zip(j)
                .map(|(r, row)| (r + dot(row)).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let f = self
            .residuals
            .iter()
            .zip(&self.jacobians)
            .map(norm)
            .fold(0.0, f64::max);
        let v: f64 = self
            .constraints
            .iter()
            .zip(&self.gradients)
            .map(|(c, g)| (-(c + dot(g))).max(0.0))
            .sum();
        f + penalty * v
    }
}

/// The outcome of one subproblem.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Step {
    /// The step `d` (normalised coordinates); zero unless solved.
    pub d: Vec<f64>,
    /// Clarabel's status, e.g. `Solved`.
    pub status: String,
    /// Whether the status is `Solved` (or `AlmostSolved`).
    pub solved: bool,
    /// Interior-point iterations.
    pub solver_iterations: u32,
}

/// Rows of `A z ≤ b` (nonnegative cone) or of a second-order cone, collected as triplets.
#[derive(Default)]
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    /// Append the row `Σ (col, val) · z + σ = rhs`.
    fn push(&mut self, entries: impl IntoIterator<Item = (usize, f64)>, rhs: f64) {
        let row = self.b.len();
        for (col, val) in entries {
            if val != 0.0 {
                self.i.push(row);
                self.j.push(col);
                self.v.push(val);
            }
        }
        self.b.push(rhs);
    }
}

/// Clarabel's own default iteration limit, used unless [`solve_step_with`] is given another.
pub const CLARABEL_MAX_ITERATIONS: u32 = 200;

fn quiet_settings(max_iter: u32) -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        max_iter,
        ..DefaultSettings::default()
    }
}

/// Solve `min ½ zᵀPz + qᵀz` over the cones; `(x, status, iterations)`.
fn solve(
    p: CscMatrix<f64>,
    q: &[f64],
    rows: Rows,
    cones: &[SupportedConeT<f64>],
    max_iter: u32,
) -> (Vec<f64>, SolverStatus, u32) {
    let a = CscMatrix::new_from_triplets(rows.b.len(), q.len(), rows.i, rows.j, rows.v);
    match DefaultSolver::new(&p, q, &a, &rows.b, cones, quiet_settings(max_iter)) {
        Ok(mut solver) => {
            solver.solve();
            let s = &solver.solution;
            (s.x.clone(), s.status, s.iterations)
        }
        // Dimensions are built consistently above; a rejected problem counts as unsolved.
        Err(_) => (vec![0.0; q.len()], SolverStatus::Unsolved, 0),
    }
}

/// The trust-region SOCP step at normalised `u` with radius `radius` (∞-norm) and penalty `μ`;
/// `linear` holds the geometric rows `(a, b)` with `a·u + b ≥ 0`.
pub fn solve_step(
    lin: &Linearisation,
    linear: &[(Vec<f64>, f64)],
    u: &[f64],
    radius: f64,
    penalty: f64,
) -> Step {
    solve_step_with(lin, linear, u, radius, penalty, CLARABEL_MAX_ITERATIONS)
}

/// As [`solve_step`] with at most `max_iter` Clarabel iterations; a subproblem not solved
/// within them (status `MaxIterations`) gives a zero step with `solved = false`.
pub fn solve_step_with(
    lin: &Linearisation,
    linear: &[(Vec<f64>, f64)],
    u: &[f64],
    radius: f64,
    penalty: f64,
    max_iter: u32,
) -> Step {
    let n = u.len();
    let m = lin.constraints.len();
    let (t, s0) = (n, n + 1);
    let nv = n + 1 + m;
    let mut q = vec![0.0; nv];
    q[t] = 1.0;
    q[s0..].iter_mut().for_each(|x| *x = penalty);

    let mut rows = Rows::default();
    for (j, &uj) in u.iter().enumerate() {
        rows.push([(j, 1.0)], radius.min(1.0 - uj).max(0.0));
        rows.push([(j, -1.0)], radius.min(uj).max(0.0));
    }
    for (a, b) in linear {
        let lhs: f64 = a.iter().zip(u).map(|(a, u)| a * u).sum::<f64>() + b;
        rows.push(
            a.iter().enumerate().map(|(j, &a)| (j, -a)),
            (lhs - GEOMETRY_MARGIN).max(0.0),
        );
    }
    for (i, (c, g)) in lin.constraints.iter().zip(&lin.gradients).enumerate() {
        let entries = g
            .iter()
            .enumerate()
            .map(|(j, &g)| (j, -g))
            .chain([(s0 + i, -1.0)]);
        rows.push(entries, *c);
        rows.push([(s0 + i, -1.0)], 0.0);
    }
    let mut cones = vec![SupportedConeT::NonnegativeConeT(rows.b.len())];
    for (r, jac) in lin.residuals.iter().zip(&lin.jacobians) {
        rows.push([(t, -1.0)], 0.0);
        for (rk, row) in r.iter().zip(jac) {
            rows.push(row.iter().enumerate().map(|(j, &g)| (j, -g)), *rk);
        }
        cones.push(SupportedConeT::SecondOrderConeT(1 + r.len()));
    }
    let (x, status, iterations) = solve(CscMatrix::zeros((nv, nv)), &q, rows, &cones, max_iter);
    let solved = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved);
    let d = if solved {
        x[..n].to_vec()
    } else {
        vec![0.0; n]
    };
    Step {
        d,
        status: format!("{status:?}"),
        solved,
        solver_iterations: iterations,
    }
}

/// The point of `[0, 1]ⁿ ∩ {a·u + b ≥ 0}` nearest to `u0` (a QP), or Clarabel's status when it
/// is not solved (e.g. `PrimalInfeasible`: the constraints leave no design in the box).
pub fn project_start(u0: &[f64], linear: &[(Vec<f64>, f64)]) -> Result<Vec<f64>, String> {
    let n = u0.len();
    let q: Vec<f64> = u0.iter().map(|u| -u).collect();
    let mut rows = Rows::default();
    for j in 0..n {
        rows.push([(j, 1.0)], 1.0);
        rows.push([(j, -1.0)], 0.0);
    }
    for (a, b) in linear {
        rows.push(
            a.iter().enumerate().map(|(j, &a)| (j, -a)),
            b - GEOMETRY_MARGIN,
        );
    }
    let cones = [SupportedConeT::NonnegativeConeT(rows.b.len())];
    let (x, status, _) = solve(
        CscMatrix::identity(n),
        &q,
        rows,
        &cones,
        CLARABEL_MAX_ITERATIONS,
    );
    match status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Ok(x.iter().map(|v| v.clamp(0.0, 1.0)).collect())
        }
        other => Err(format!("{other:?}")),
    }
}

/// The linear-programme step of the damper-group design ([`super::damper_groups`]):
/// `min_{d,s} wᵀd + μ Σ s_i` subject to `c_i + ∇c_i·d + s_i ≥ 0`, `s_i ≥ 0`,
/// `max(-Δ, -u_j) ≤ d_j ≤ Δ` (the rates stay non-negative). `constraints` holds `(c_i, ∇c_i)`.
pub fn solve_linear_step(
    weights: &[f64],
    constraints: &[(f64, Vec<f64>)],
    u: &[f64],
    radius: f64,
    penalty: f64,
) -> Step {
    let n = u.len();
    let m = constraints.len();
    let mut q = weights.to_vec();
    q.extend(std::iter::repeat_n(penalty, m));
    let mut rows = Rows::default();
    for (j, &uj) in u.iter().enumerate() {
        rows.push([(j, 1.0)], radius);
        rows.push([(j, -1.0)], radius.min(uj).max(0.0));
    }
    for (i, (c, g)) in constraints.iter().enumerate() {
        let entries = g
            .iter()
            .enumerate()
            .map(|(j, &g)| (j, -g))
            .chain([(n + i, -1.0)]);
        rows.push(entries, *c);
        rows.push([(n + i, -1.0)], 0.0);
    }
    let cones = [SupportedConeT::NonnegativeConeT(rows.b.len())];
    let nv = n + m;
    let (x, status, iterations) = solve(
        CscMatrix::zeros((nv, nv)),
        &q,
        rows,
        &cones,
        CLARABEL_MAX_ITERATIONS,
    );
    let solved = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved);
    Step {
        d: if solved {
            x[..n].to_vec()
        } else {
            vec![0.0; n]
        },
        status: format!("{status:?}"),
        solved,
        solver_iterations: iterations,
    }
}
