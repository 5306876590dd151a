//! The design optimisation of the report case (least ripple over pole pitch × coil length,
//! compared with a dense grid): its landscape and waveform figures, table and rows.

use super::plan::Plan;
use crate::commands::report::reference::{reference, Key};
use crate::commands::report::{ReportCases, Section};
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::optimize::{landscape_figure, waveform_figure, Landscape};
use maglev_damping::model::Maglev;
use maglev_damping::optimize::evaluate::{design_states, start_and_best_states};
use maglev_damping::optimize::{
    grid_search, optimize, DesignField, GridResult, OptimizeError, OptimizeResult, Problem,
    Settings,
};
use maglev_damping::report::{Chart, CsvTable, CsvValue};
use maglev_damping::steady::equilibrium_gap;

/// The design optimisation of the report case: least ripple over pole pitch × coil length at
/// 10 m/s and the equilibrium gap there, with the dense grid it is compared with.
pub(crate) struct OptStudy {
    pub(crate) result: OptimizeResult,
    pub(crate) grid: GridResult,
    /// Lift and drag ripple peak-to-peak (fractions) of the case's design and of the optimum.
    pub(crate) start_ripple: (f64, f64),
    pub(crate) best_ripple: (f64, f64),
    pub(crate) gap: f64,
}

/// Speed (m/s) of the design optimisation.
const OPT_SPEED: f64 = 10.0;

/// The design fields of the optimisation and their bounds (m).
const DESIGN_FIELDS: [(&str, f64, f64); 2] = [
    ("magnets.pole_pitch_m", 1.5, 2.4),
    ("guideway.coil_length_m", 0.3, 0.6),
];

fn optimisation(base: &Case, plan: &Plan) -> Result<OptStudy, AppError> {
    let fail = |e: OptimizeError| AppError::Failed(format!("report: the optimisation: {e}"));
    let m = Maglev::from_case(base);
    let gap = equilibrium_gap(
        &m,
        OPT_SPEED,
        base.operating.gap_min_m,
        base.operating.gap_max_m,
    )
    .gap()
    .ok_or_else(|| {
        AppError::Failed(format!(
            "report: the optimisation: no equilibrium gap at {OPT_SPEED} m/s"
        ))
    })?;
    let fields = DESIGN_FIELDS
        .iter()
        .map(|&(name, lo, hi)| DesignField {
            name: name.into(),
            lo,
            hi,
        })
        .collect();
    let problem = Problem::new(base, fields, vec![OPT_SPEED], gap).map_err(fail)?;
    let settings = Settings {
        starts: plan.opt_starts,
        ..Settings::default()
    };
    let result = optimize(&problem, &settings).map_err(fail)?;
    let best = result.best.as_ref().ok_or_else(|| {
        AppError::Failed("report: the optimisation: no start could be evaluated".into())
    })?;
    let n = plan.opt_landscape;
    let grid = grid_search(&problem, 0, Some((1, n)), n, &best.x);
    let ripple = |x: &[f64]| -> Result<(f64, f64), AppError> {
        let s = design_states(&problem, x)?;
        Ok((
            s[0].lift_ripple.peak_to_peak_over_mean,
            s[0].drag_ripple.peak_to_peak_over_mean,
        ))
    };
    let start_ripple = ripple(&problem.base_design())?;
    let best_ripple = ripple(&best.x)?;
    Ok(OptStudy {
        result,
        grid,
        start_ripple,
        best_ripple,
        gap,
    })
}

impl OptStudy {
    /// The landscape and waveform figures.
    fn figures(&self, s: &mut Section, captions: [(&str, &str); 2]) -> Result<(), AppError> {
        let p = &self.result.problem;
        let best = self.result.best.as_ref().map(|b| b.x.as_slice());
        let title = format!(
            "Ripple objective over the design, two SCMs, {OPT_SPEED} m/s, gap {:.1} mm",
            self.gap * 1e3
        );
        let landscape: Chart =
            match landscape_figure(p, &self.grid, &self.result.runs, best, &title) {
                Landscape::Map(h) => h.into(),
                Landscape::Line(l) => l.into(),
            };
        s.figure(
            "optimize_landscape",
            landscape,
            captions[0].0,
            captions[0].1,
        );
        let states = start_and_best_states(p, best, ["report design", "least ripple"])?;
        let labelled: Vec<(String, _)> = states.iter().map(|(l, s)| (l.clone(), s)).collect();
        let title = format!(
            "Lift and drag over one coil period, two SCMs, {OPT_SPEED} m/s, gap {:.1} mm",
            self.gap * 1e3
        );
        let waveforms = waveform_figure(&title, &labelled);
        s.figure(
            "optimize_waveforms",
            waveforms,
            captions[1].0,
            captions[1].1,
        );
        Ok(())
    }

    /// The optimum's design and objective and the grid's best objective (NaN where there is
    /// none).
    fn bests(&self) -> (Vec<f64>, f64, f64) {
        let best = self.result.best.as_ref();
        (
            best.map_or(vec![f64::NAN; 2], |b| b.x.clone()),
            best.map_or(f64::NAN, |b| b.objective),
            self.grid.best.as_ref().map_or(f64::NAN, |b| b.objective),
        )
    }

    /// The objective of the case's own design (NaN if it could not be evaluated).
    fn start_objective(&self) -> Option<f64> {
        self.result
            .runs
            .first()
            .and_then(|r| r.start.as_ref())
            .map(|e| e.objective)
    }

    /// `optimization.csv`: the report design, the optimum and the grid's best.
    fn table(&self) -> CsvTable {
        let mut t = CsvTable::new([
            "design",
            "pole_pitch_m",
            "coil_length_m",
            "objective",
            "lift_ripple_pp",
            "drag_ripple_pp",
            "steady_states",
        ]);
        let base = self.result.problem.base_design();
        let b = self.result.best.as_ref();
        t.push(vec![
            "report design".into(),
            base[0].into(),
            base[1].into(),
            self.start_objective().into(),
            self.start_ripple.0.into(),
            self.start_ripple.1.into(),
            CsvValue::Empty,
        ]);
        t.push(vec![
            "SCP optimum".into(),
            b.map(|e| e.x[0]).into(),
            b.map(|e| e.x[1]).into(),
            b.map(|e| e.objective).into(),
            self.best_ripple.0.into(),
            self.best_ripple.1.into(),
            self.result.steady_states.into(),
        ]);
        let g = self.grid.best.as_ref();
        t.push(vec![
            format!("grid best ({0} x {0})", self.grid.x.len()).into(),
            g.map(|e| e.x[0]).into(),
            g.map(|e| e.x[1]).into(),
            g.map(|e| e.objective).into(),
            CsvValue::Empty,
            CsvValue::Empty,
            self.grid.steady_states.into(),
        ]);
        t
    }
}

/// The design optimisation: its figures, table and rows.
pub(crate) fn optimisation_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let opt = optimisation(&c.two, plan)?;
    let mut s = Section::default();
    let (bx, bf, gf) = opt.bests();
    let ([p, l], g) = (DESIGN_FIELDS, &c.two.guideway);
    let vary = format!(
        "--vary {}={}:{} --vary {}={}:{}",
        p.0, p.1, p.2, l.0, l.1, l.2
    );
    let caption = format!(
        "Design optimisation: ripple objective (root-sum-square of the first {} harmonics of lift and drag, % of the mean) over pole pitch {}-{} m × coil length {}-{} m (coil spacing held at {} m, so the coil pitch is the coil length + {} m), two SCMs at {OPT_SPEED} m/s and the report design's equilibrium gap {:.1} mm, lift ≥ weight; on a {n} × {n} grid, with the paths of the sequential convex programming (Clarabel subproblems, trust region) from {starts} starts and its optimum: pole pitch {:.3} m, coil length {:.3} m, objective {:.2} % ({} steady states against {} for the grid, whose best is {:.2} %).",
        opt.result.problem.harmonics,
        p.1,
        p.2,
        l.1,
        l.2,
        g.coil_spacing_m,
        g.coil_spacing_m,
        opt.gap * 1e3,
        bx[0],
        bx[1],
        100.0 * bf,
        opt.result.steady_states,
        opt.grid.steady_states,
        100.0 * gf,
        n = opt.grid.x.len(),
        starts = opt.result.runs.len(),
    );
    let command = format!(
        "maglev-damping optimize {} {vary} --speeds {OPT_SPEED}",
        c.two.name
    );
    let landscape_command = format!(
        "{command} --starts {} --landscape {}",
        plan.opt_starts, plan.opt_landscape
    );
    let waveforms = format!(
        "Lift and drag over one coil period at {OPT_SPEED} m/s: the report design (pole pitch {} m, {} m coils) against the least-ripple design of the optimisation, at the same gap.",
        c.two.magnets.pole_pitch_m, g.coil_length_m
    );
    opt.figures(
        &mut s,
        [(&caption, &landscape_command), (&waveforms, &command)],
    )?;
    s.tables.push(("optimization.csv", opt.table()));
    optimisation_rows(&mut s, c, &opt);
    Ok(s)
}

/// The optimisation's rows: the least-ripple design, the objective and the ripple.
fn optimisation_rows(s: &mut Section, c: &ReportCases, opt: &OptStudy) {
    let (bx, bf, gf) = opt.bests();
    let g = &c.two.guideway;
    s.row(
        &format!("least-ripple design at {OPT_SPEED} m/s (pole pitch, coil length)"),
        &format!(
            "- (the report compares {} m and {} m coils)",
            g.coil_length_m, c.c04.guideway.coil_length_m
        ),
        format!("{:.3} m, {:.3} m", bx[0], bx[1]),
        String::from("-"),
    );
    s.row(
        "ripple objective: report design → optimum (grid best)",
        "-",
        format!(
            "{:.2} % → {:.2} % ({:.2} %)",
            100.0 * opt.start_objective().unwrap_or(f64::NAN),
            100.0 * bf,
            100.0 * gf
        ),
        format!("{:+.2} % optimum against the grid", 100.0 * (bf / gf - 1.0)),
    );
    let (a, b) = (opt.start_ripple, opt.best_ripple);
    s.row(
        &format!("lift / drag ripple p-p at {OPT_SPEED} m/s: report design → optimum"),
        &format!(
            "{} by {} m coils",
            reference(Key::RippleCoil04).stated,
            c.c04.guideway.coil_length_m
        ),
        format!(
            "{:.1} % / {:.1} % → {:.1} % / {:.1} %",
            100.0 * a.0,
            100.0 * a.1,
            100.0 * b.0,
            100.0 * b.1
        ),
        String::from("-"),
    );
}
