//! `maglev-damping optimize [CASE] --vary FIELD=LO:HI ... [--speeds ...] [--gap G] [--starts N]
//! [--lift-drag-min X] [--zeta-min Z] [--out DIR] [--json]`: geometry that minimises the lift
//! and drag ripple (sequential convex programming with Clarabel, several starts).

use super::args::{check_gap, load_case, out_dir, parse_speeds};
use super::AppError;
use maglev_damping::figures::optimize::{landscape_figure, waveform_figure};
use maglev_damping::optimize::evaluate::{start_and_best_states, DesignModel};
use maglev_damping::optimize::{
    grid_search, optimize, DesignField, GridResult, OptimizeError, OptimizeResult, Problem,
    Settings, StopReason,
};
use maglev_damping::report::output::OutputBatch;
use maglev_damping::report::{open_output_dir, write_json, CsvTable, CsvValue};
use std::path::{Path, PathBuf};

/// Most design speeds: each design is evaluated at every one of them.
const MAX_DESIGN_SPEEDS: usize = 100;
/// Most subproblems per start (`--max-iterations`).
const MAX_SUBPROBLEMS: usize = 10_000;

/// Arguments of `optimize`.
#[derive(clap::Args)]
pub struct OptimizeArgs {
    /// Case file (TOML) or embedded case name; default: the embedded report Table 1 case.
    case: Option<PathBuf>,
    /// A design field and its bounds, `FIELD=LO:HI` (field units), e.g.
    /// `magnets.pole_pitch_m=1.5:2.4`; repeat for several fields.
    #[arg(long, required = true)]
    vary: Vec<String>,
    /// Design speeds, `A:B:STEP` (m/s) or a comma list: the objective is the worst over them.
    #[arg(long, default_value = "10")]
    speeds: String,
    /// Design gap (m) for the ripple and the lift >= weight constraint (a `[network]` case:
    /// the height z of the magnets' centres); default: the case's equilibrium at the lowest
    /// design speed.
    #[arg(long)]
    gap: Option<f64>,
    /// Harmonics of the coil-passing frequency in the objective (1-8).
    #[arg(long, default_value_t = 4)]
    harmonics: usize,
    /// Number of starts (the case's design, then a Latin hypercube).
    #[arg(long, default_value_t = 6)]
    starts: usize,
    /// Most subproblems per start.
    #[arg(long, default_value_t = 30)]
    max_iterations: usize,
    /// Iteration limit of each Clarabel subproblem (1-10000); a subproblem not solved within
    /// it stops its run with `subproblem_failed`.
    #[arg(long, default_value_t = maglev_damping::optimize::subproblem::CLARABEL_MAX_ITERATIONS)]
    clarabel_max_iterations: u32,
    /// Floor on mean lift / mean drag at every design speed.
    #[arg(long)]
    lift_drag_min: Option<f64>,
    /// Floor on the least-damped ζ at every design speed (Hill route at the equilibrium gap,
    /// ~0.1 s per speed and design: slow; a `[network]` case: Floquet on the mesh currents,
    /// ~1-2 s per speed and design).
    #[arg(long)]
    zeta_min: Option<f64>,
    /// Grid points per axis of the landscape figure (0: no landscape).
    #[arg(long, default_value_t = 25)]
    landscape: usize,
    /// Output folder (default reports/optimize/<case>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    json: bool,
}

fn input(e: OptimizeError) -> AppError {
    AppError::Input(e.to_string())
}

/// `FIELD=LO:HI` → a design field.
fn parse_vary(text: &str) -> Result<DesignField, AppError> {
    let bad = || {
        AppError::Input(format!("--vary `{text}`: expected FIELD=LO:HI with numbers LO < HI, e.g. magnets.pole_pitch_m=1.5:2.4"))
    };
    let (name, range) = text.split_once('=').ok_or_else(bad)?;
    let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
    let (lo, hi) = (
        lo.trim().parse::<f64>().map_err(|_| bad())?,
        hi.trim().parse::<f64>().map_err(|_| bad())?,
    );
    Ok(DesignField {
        name: name.trim().to_string(),
        lo,
        hi,
    })
}

/// Check every argument and build the problem (no output written yet).
pub(super) fn problem(a: &OptimizeArgs) -> Result<(Problem, Settings), AppError> {
    let case = load_case(&a.case)?;
    let base =
        DesignModel::of(&case).map_err(|e| AppError::Input(format!("case {}: {e}", case.name)))?;
    if a.zeta_min.is_some() {
        // The damping floor runs the Floquet route, which has no free surge on a network.
        super::network::check_routes(&case, "optimize --zeta-min")?;
    }
    let speeds = parse_speeds(&a.speeds)?;
    let fields = a
        .vary
        .iter()
        .map(|v| parse_vary(v))
        .collect::<Result<Vec<_>, _>>()?;
    if speeds.len() > MAX_DESIGN_SPEEDS {
        return Err(AppError::Input(format!(
            "--speeds `{}` gives {} design speeds: at most {MAX_DESIGN_SPEEDS} are allowed (every design is evaluated at each)",
            a.speeds,
            speeds.len()
        )));
    }
    if a.starts == 0 || a.starts > 1000 {
        return Err(AppError::Input(format!(
            "--starts = {} is not allowed: must be in [1, 1000]",
            a.starts
        )));
    }
    if a.max_iterations == 0 || a.max_iterations > MAX_SUBPROBLEMS {
        return Err(AppError::Input(format!(
            "--max-iterations = {} is not allowed: must be in [1, {MAX_SUBPROBLEMS}]",
            a.max_iterations
        )));
    }
    if !(1..=10_000).contains(&a.clarabel_max_iterations) {
        return Err(AppError::Input(format!(
            "--clarabel-max-iterations = {} is not allowed: must be in [1, 10000]",
            a.clarabel_max_iterations
        )));
    }
    if a.landscape == 1 || a.landscape > 200 {
        return Err(AppError::Input(format!(
            "--landscape = {} is not allowed: 0 (none) or 2..=200",
            a.landscape
        )));
    }
    let gap = match a.gap {
        Some(g) => check_gap("--gap", g, &case)?,
        None => {
            let v = speeds.iter().copied().fold(f64::INFINITY, f64::min);
            let range = (case.operating.gap_min_m, case.operating.gap_max_m);
            base.equilibrium(v, range).map_err(|why| {
                AppError::Input(format!(
                    "the case has no equilibrium gap at {v} m/s ({why}); give --gap"
                ))
            })?
        }
    };
    let p = Problem::new(&case, fields, speeds, gap)
        .and_then(|p| p.with_harmonics(a.harmonics))
        .and_then(|p| p.with_lift_drag_min(a.lift_drag_min))
        .and_then(|p| p.with_zeta_min(a.zeta_min))
        .map_err(input)?;
    let settings = Settings {
        starts: a.starts,
        max_iterations: a.max_iterations,
        clarabel_max_iterations: a.clarabel_max_iterations,
        ..Settings::default()
    };
    Ok((p, settings))
}

#[derive(serde::Serialize)]
struct Summary<'a> {
    case: &'a str,
    result: &'a OptimizeResult,
    /// The landscape grid of the figure, when drawn.
    landscape: Option<&'a GridResult>,
}

/// Run `optimize`.
pub fn run(a: OptimizeArgs) -> Result<(), AppError> {
    let (p, settings) = problem(&a)?;
    let result = optimize(&p, &settings).map_err(input)?;
    let best_x = result.best.as_ref().map(|e| e.x.clone());
    let held = best_x.clone().unwrap_or_else(|| p.base_design());
    let grid = (a.landscape >= 2).then(|| {
        grid_search(
            &p,
            0,
            (p.dim() > 1).then_some((1, a.landscape)),
            a.landscape,
            &held,
        )
    });

    let (dir, _lock) = open_output_dir(&out_dir(&a.out, "optimize", &p.base), "optimize")?;
    // All files or none: a failure midway leaves the previous files of `dir` as they were.
    let batch = OutputBatch::begin();
    history_table(&result).write(&dir.join("history.csv"))?;
    let summary = Summary {
        case: &p.base.name,
        result: &result,
        landscape: grid.as_ref(),
    };
    write_json(&dir.join("optimize.json"), &summary)?;
    if let Some(g) = &grid {
        let title = format!(
            "Ripple objective over the design, {} ({} m/s, gap {:.0} mm)",
            p.base.name,
            speeds_text(&p.speeds),
            p.gap * 1e3
        );
        landscape_figure(&p, g, &result.runs, best_x.as_deref(), &title)
            .write(&dir.join("landscape"))?;
    }
    write_waveforms(&p, &dir, best_x.as_deref())?;
    batch.commit()?;
    if a.json {
        super::print_json(&summary)?;
    } else {
        report(&result, &dir);
    }
    Ok(())
}

fn speeds_text(speeds: &[f64]) -> String {
    speeds
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Lift and drag over one coil period of the case's design and the optimum, at the lowest speed.
fn write_waveforms(p: &Problem, dir: &Path, best: Option<&[f64]>) -> Result<(), AppError> {
    let states = start_and_best_states(p, best, ["start (case)", "optimised"])?;
    let labelled: Vec<(String, _)> = states.iter().map(|(l, s)| (l.clone(), s)).collect();
    let (period, gap) = match p.base.network {
        Some(_) => ("unit", "height z"),
        None => ("coil", "gap"),
    };
    let title = format!(
        "Lift and drag over one {period} period, {} m/s, {gap} {:.0} mm",
        p.speeds[0],
        p.gap * 1e3
    );
    waveform_figure(&title, &labelled).write(&dir.join("waveforms"))?;
    Ok(())
}

fn report(r: &OptimizeResult, dir: &Path) {
    // Runs cut short by Clarabel: the status of the failed subproblem is in history.csv.
    for (k, run) in r.runs.iter().enumerate() {
        if run.stop == StopReason::SubproblemFailed {
            let status = run.history.last().map_or("?", |it| it.step.status.as_str());
            eprintln!(
                "run {k}: stopped, Clarabel did not solve subproblem {} (status {status})",
                run.history.len().saturating_sub(1)
            );
        }
    }
    let fields: Vec<&str> = r.problem.fields.iter().map(|f| f.name.as_str()).collect();
    match &r.best {
        Some(b) => eprintln!(
            "best design {} = {:?}: ripple objective {:.4} ({}); {} runs, {} subproblems (all solved: {}), {} steady states, {} stability points; wrote {}",
            fields.join(", "),
            b.x,
            b.objective,
            if r.feasible { "feasible" } else { "INFEASIBLE" },
            r.runs.len(),
            r.subproblems,
            r.all_subproblems_solved,
            r.steady_states,
            r.stability_points,
            dir.display()
        ),
        None => eprintln!("no start could be evaluated; wrote {}", dir.display()),
    }
}

fn history_table(r: &OptimizeResult) -> CsvTable {
    let names: Vec<String> = r.problem.fields.iter().map(|f| f.name.clone()).collect();
    let mut header = vec!["run".to_string(), "iteration".into()];
    header.extend(names.iter().cloned());
    header.extend(
        [
            "objective",
            "violation",
            "radius",
            "clarabel_status",
            "clarabel_iterations",
            "predicted",
            "actual",
            "accepted",
            "steady_states",
        ]
        .map(String::from),
    );
    let mut t = CsvTable::new(header);
    for (k, run) in r.runs.iter().enumerate() {
        for it in &run.history {
            let mut row: Vec<CsvValue> = vec![k.into(), it.iteration.into()];
            row.extend(it.x.iter().map(|&x| CsvValue::from(x)));
            row.extend([
                it.objective.into(),
                it.violation.into(),
                it.radius.into(),
                it.step.status.clone().into(),
                (it.step.solver_iterations as usize).into(),
            ]);
            // A failed subproblem has no predicted or actual reduction: an empty cell (the
            // status column says why), never a non-finite number.
            let reduction = |v: f64| {
                if v.is_finite() {
                    CsvValue::from(v)
                } else {
                    CsvValue::Empty
                }
            };
            row.extend([
                reduction(it.predicted),
                reduction(it.actual),
                (if it.accepted { "yes" } else { "no" }).into(),
                it.steady_states.into(),
            ]);
            t.push(row);
        }
    }
    t
}
