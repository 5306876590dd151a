//! The studies of the report beyond the report's own figures: pole-pitch sensitivity, the
//! stability map over speed × pole pitch, the low-speed map and the design optimisation (each
//! step computes its study and returns its [`Section`]), and the [`Plan`] of the whole report.

use super::reference::{reference, Key};
use super::{range_text, span_text, ReportCases, Section};
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::map::{
    resonance_map, zeta_grid, zeta_map, PointMark, RESONANCE_ZETA_CLIP,
};
use maglev_damping::figures::optimize::{landscape_figure, waveform_figure, Landscape};
use maglev_damping::model::Maglev;
use maglev_damping::optimize::evaluate::{design_states, start_and_best_states};
use maglev_damping::optimize::{
    grid_search, optimize, DesignField, GridResult, OptimizeError, OptimizeResult, Problem,
    Settings,
};
use maglev_damping::report::{Chart, CsvTable, CsvValue, Stacked};
use maglev_damping::stability::curve::{Method, ROUTE_AGREEMENT};
use maglev_damping::stability::hill::{ADAPTIVE_FIRST_HARMONICS, ADAPTIVE_MIDDLE_HARMONICS};
use maglev_damping::steady::equilibrium_gap;
use maglev_damping::sweep::{
    build_models, critical_speeds_of_map, grid_zero_crossings, run_points, Axis, CriticalSpeed,
    GridSpec, MapMethod, OutcomeTag, PointRow,
};

/// ζ(10 m/s), ζ(25 m/s) and the critical speed against the pole pitch, coupling on and off.
pub(super) struct PolePitchStudy {
    /// (pole pitch, ζ(10), ζ(25), critical speed), coupling on.
    pub(super) rows: Vec<(f64, f64, f64, f64)>,
    /// The same with the coupling off.
    pub(super) uncoupled: Vec<(f64, f64, f64, f64)>,
}

pub(super) const POLE_PITCHES: [f64; 7] = [1.5, 1.65, 1.8, 1.95, 2.1, 2.25, 2.4];

/// The pole pitches whose numbers join the comparison table.
const POLE_PITCH_ROWS: [f64; 3] = [1.8, 2.1, 2.4];

/// Bracket (m/s) of the critical speed at every pole pitch.
const CRITICAL_BRACKET: (f64, f64) = (6.0, 30.0);

/// ζ at the report's two speeds (`speeds`) and the critical speed against the pole pitch.
fn pole_pitch_study(
    base: &Case,
    range: (f64, f64),
    pitches: &[f64],
    speeds: (f64, f64),
) -> Result<PolePitchStudy, AppError> {
    use maglev_damping::quadrature::brent_root;
    use maglev_damping::stability::curve::stability_point;
    use rayon::prelude::*;
    let configs: Vec<(f64, bool)> = pitches
        .iter()
        .flat_map(|&t| [(t, true), (t, false)])
        .collect();
    let cases = configs
        .iter()
        .map(|&(tau, coupling)| {
            let mut c = base.with_field("magnets.pole_pitch_m", tau)?;
            c.guideway.coupling = coupling;
            Ok(c)
        })
        .collect::<Result<Vec<Case>, AppError>>()?;
    let results: Vec<(f64, f64, f64, f64)> = cases
        .par_iter()
        .zip(&configs)
        .map(|(c, &(tau, _))| {
            let m = Maglev::from_case(c);
            let z = |v: f64| {
                stability_point(&m, v, range, Method::Hill)
                    .least_damped()
                    .map_or(f64::NAN, |x| x.zeta)
            };
            let (lo, hi) = CRITICAL_BRACKET;
            let vc = brent_root(z, lo, hi, 1e-3).unwrap_or(f64::NAN);
            (tau, z(speeds.0), z(speeds.1), vc)
        })
        .collect();
    let (on, off): (Vec<_>, Vec<_>) = results.iter().zip(&configs).partition(|(_, c)| c.1);
    Ok(PolePitchStudy {
        rows: on.into_iter().map(|x| *x.0).collect(),
        uncoupled: off.into_iter().map(|x| *x.0).collect(),
    })
}

impl PolePitchStudy {
    fn figure(&self) -> Stacked {
        use maglev_damping::report::{LineChart, Series, SeriesKind};
        type Row = (f64, f64, f64, f64);
        let lo = self.rows.first().map_or(f64::NAN, |r| r.0);
        let hi = self.rows.last().map_or(f64::NAN, |r| r.0);
        // One panel per quantity: coupling on, coupling off and the report's value (its pole
        // pitch is unknown: a horizontal line).
        let panel = |y_label: &str, f: fn(&Row) -> f64, report: (&str, f64)| {
            let pts = |rows: &[Row]| rows.iter().map(|r| (r.0, f(r))).collect::<Vec<_>>();
            let mut c = LineChart::new("", "pole pitch τ_p (m)", y_label);
            c.series.push(
                Series::new("coupling on", pts(&self.rows), SeriesKind::LineMarkers).with_color(0),
            );
            c.series.push(
                Series::new(
                    "coupling off",
                    pts(&self.uncoupled),
                    SeriesKind::LineMarkers,
                )
                .with_color(1),
            );
            c.series
                .push(Series::line(report.0, vec![(lo, report.1), (hi, report.1)]).with_color(6));
            c
        };
        let (a, b, vc) = (
            reference(Key::Zeta10),
            reference(Key::Zeta25),
            reference(Key::CriticalSpeed),
        );
        let at = |r: &super::reference::Reference| {
            (
                format!("ζ at {} m/s (-)", r.speed_m_s),
                format!("report, {} m/s ({})", r.speed_m_s, r.stated),
            )
        };
        let ((a_axis, a_line), (b_axis, b_line)) = (at(a), at(b));
        let mut z25 = panel(&b_axis, |r| r.2, (&b_line, b.value));
        z25.hlines = vec![0.0];
        let vc_line = format!("report ({})", vc.stated);
        Stacked {
            title: "Sensitivity to the unstated pole pitch, two SCMs".into(),
            panels: vec![
                panel(&a_axis, |r| r.1, (&a_line, a.value)),
                z25,
                panel(
                    &format!("critical speed ({})", vc.unit),
                    |r| r.3,
                    (&vc_line, vc.value),
                ),
            ],
        }
    }
}

/// How much the report computes: the full study, or the reduced one of `--quick` (same files,
/// coarser grids and shorter runs; for tests of the pipeline and its determinism).
pub(super) struct Plan {
    pub(super) quick: bool,
    /// Speeds of the ζ-against-speed curves (Figure 11).
    pub(super) stability_speeds: Vec<f64>,
    /// Speeds of the force curve (Figure 6).
    pub(super) force_speeds: Vec<f64>,
    /// Gap of the force curve (m).
    pub(super) force_gap: f64,
    /// Speeds of the Hill markers and of the time-domain checks on Figure 11.
    pub(super) hill_speeds: Vec<f64>,
    pub(super) td_two: Vec<f64>,
    pub(super) td_one: Vec<f64>,
    /// Length of each time-domain check (s).
    pub(super) td_seconds: f64,
    /// Distance factor of the report's runs (1: the report's 58 m and 120 m).
    pub(super) run_scale: f64,
    /// The stability map: speeds, pole pitches, route.
    pub(super) map_speeds: Vec<f64>,
    pub(super) map_pitches: Vec<f64>,
    pub(super) map_method: Method,
    /// Pole pitches of the sensitivity figure.
    pub(super) pole_pitches: Vec<f64>,
    /// The low-speed map over speed × coil length (heave against Ω/2 and Ω): speeds, coil
    /// lengths, route(s).
    pub(super) low_speeds: Vec<f64>,
    pub(super) low_lengths: Vec<f64>,
    pub(super) low_method: MapMethod,
    /// The optimisation: starts and landscape points per axis.
    pub(super) opt_starts: usize,
    pub(super) opt_landscape: usize,
    /// The bogie's secondary damper: design speeds, the landscape's speeds and points.
    pub(super) suspension: (Vec<f64>, Vec<f64>, usize),
}

/// Pole pitch of the report geometry (m): the case's own value, on every pole-pitch grid.
pub(super) const REPORT_POLE_PITCH: f64 = 1.8;

/// Gap of the report's Figure 6 (m).
const FORCE_GAP: f64 = 0.2;

/// A time-domain run of the report: speed, initial gap and distance (at `run_scale` 1).
#[derive(Clone, Copy)]
pub(super) struct RunSpec {
    pub(super) speed_m_s: f64,
    pub(super) initial_gap_m: f64,
    pub(super) distance_m: f64,
}

/// The report's run at the lower speed (Figures 7-9 and 13-15).
pub(super) const SLOW_RUN: RunSpec = RunSpec {
    speed_m_s: 10.0,
    initial_gap_m: 0.16,
    distance_m: 58.0,
};

/// The report's run at the higher speed (Figures 10 and 12).
pub(super) const FAST_RUN: RunSpec = RunSpec {
    speed_m_s: 25.0,
    initial_gap_m: 0.20,
    distance_m: 120.0,
};

/// Offset (m) above the equilibrium gap of the time-domain checks on Figure 11.
pub(super) const TD_OFFSET_M: f64 = 0.005;

impl Plan {
    pub(super) fn new(quick: bool) -> Plan {
        let range = |a: i32, b: i32, step: i32, scale: f64| -> Vec<f64> {
            (a..=b)
                .step_by(step as usize)
                .map(|k| k as f64 / scale)
                .collect()
        };
        if quick {
            Plan {
                quick,
                stability_speeds: range(5, 60, 5, 1.0),
                force_speeds: range(4, 100, 8, 1.0),
                force_gap: FORCE_GAP,
                hill_speeds: vec![10.0, 25.0, 40.0],
                td_two: vec![10.0, 25.0],
                td_one: vec![25.0],
                td_seconds: 3.0,
                run_scale: 0.25,
                map_speeds: range(5, 80, 3, 1.0),
                map_pitches: range(160, 240, 20, 100.0),
                map_method: Method::Hill,
                pole_pitches: vec![1.5, 1.8, 2.1, 2.4],
                low_speeds: range(1, 19, 2, 1.0),
                low_lengths: range(30, 140, 55, 100.0),
                low_method: MapMethod::Both,
                opt_starts: 2,
                opt_landscape: 9,
                suspension: (range(10, 60, 10, 1.0), range(10, 60, 10, 1.0), 5),
            }
        } else {
            Plan {
                quick,
                stability_speeds: range(5, 60, 1, 1.0),
                force_speeds: range(2, 100, 2, 1.0),
                force_gap: FORCE_GAP,
                hill_speeds: range(5, 60, 5, 1.0),
                td_two: vec![10.0, 18.0, 25.0, 40.0],
                td_one: vec![10.0, 25.0, 40.0],
                td_seconds: 8.0,
                run_scale: 1.0,
                map_speeds: range(5, 80, 1, 1.0),
                map_pitches: range(160, 240, 5, 100.0),
                map_method: Method::Floquet,
                pole_pitches: POLE_PITCHES.to_vec(),
                low_speeds: range(2, 40, 1, 2.0),
                low_lengths: range(30, 140, 10, 100.0),
                low_method: MapMethod::Both,
                opt_starts: 6,
                opt_landscape: 41,
                suspension: (range(10, 120, 5, 2.0), range(5, 60, 5, 1.0), 11),
            }
        }
    }
}

/// The stability map of the report case over speed × pole pitch and what is read from it.
pub(super) struct MapStudy {
    pub(super) spec: GridSpec,
    pub(super) rows: Vec<PointRow>,
    pub(super) critical: Vec<CriticalSpeed>,
    /// Zero crossings of ζ along the speed axis at the report pole pitch, interpolated on the
    /// map's own grid ([`grid_zero_crossings`]).
    pub(super) from_grid: Vec<f64>,
    pub(super) seconds: f64,
}

pub(super) fn stability_map(base: &Case, plan: &Plan) -> Result<MapStudy, AppError> {
    let start = std::time::Instant::now();
    let axis = Axis {
        field: "magnets.pole_pitch_m".into(),
        values: plan.map_pitches.clone(),
    };
    let (spec, cases, rows) = run_map(base, plan.map_method.into(), &plan.map_speeds, axis)?;
    let critical = critical_speeds_of_map(&spec, &cases, &rows);
    let at = plan
        .map_pitches
        .iter()
        .position(|&t| t == REPORT_POLE_PITCH)
        .ok_or_else(|| {
            AppError::Failed(format!(
                "report: the map's pole pitches miss the report's {REPORT_POLE_PITCH} m"
            ))
        })?;
    let zeta = &zeta_grid(&spec, &rows, &[])[at];
    let from_grid = grid_zero_crossings(&spec.speeds_m_s, zeta);
    Ok(MapStudy {
        spec,
        rows,
        critical,
        from_grid,
        seconds: start.elapsed().as_secs_f64(),
    })
}

impl MapStudy {
    /// `stability_map.csv`, `stability_map_critical.csv` and the heat map.
    fn tables_and_map(&self, s: &mut Section, caption: &str, command: &str) {
        let mut table = CsvTable::new(PointRow::header(&["magnets.pole_pitch_m".to_string()]));
        table.rows = self.rows.iter().map(PointRow::csv_values).collect();
        s.tables.push(("stability_map.csv", table));
        let mut crit = CsvTable::new(["pole_pitch_m", "branch", "critical_speed_m_s"]);
        for c in &self.critical {
            crit.push(vec![
                c.values[0].into(),
                c.branch.into(),
                c.speed_m_s.into(),
            ]);
        }
        s.tables.push(("stability_map_critical.csv", crit));
        let mut map = zeta_map(&self.spec, &self.rows, &self.critical, &[]);
        map.title = format!(
            "Damping factor over speed and pole pitch, two SCMs ({})",
            method_name(self.spec.method.primary())
        );
        s.figure("stability_map", map, caption, command);
    }

    /// The root-found critical speeds (lowest branch) at the ends of the pole-pitch axis.
    pub(super) fn ends(&self) -> (f64, f64, f64, f64) {
        let lowest: Vec<&CriticalSpeed> = self.critical.iter().filter(|c| c.branch == 0).collect();
        match (lowest.first(), lowest.last()) {
            (Some(a), Some(b)) => (a.values[0], a.speed_m_s, b.values[0], b.speed_m_s),
            _ => (f64::NAN, f64::NAN, f64::NAN, f64::NAN),
        }
    }
}

/// The map of ζ over speed × coil length at low speed (issue 15): where the heave frequency
/// meets `Ω/2` and `Ω` (`Ω = 2π v / p`, coil pitch `p` = coil length + the case's 0.1 m
/// spacing, as [`Case::with_field`] sets it), computed by both routes.
pub(super) struct LowSpeedMap {
    pub(super) spec: GridSpec,
    pub(super) rows: Vec<PointRow>,
    /// Coil pitch (m) of each coil length.
    pub(super) pitches: Vec<f64>,
}

/// Evaluates every point of a one-field map of `base` (no journal: the report's maps are short).
fn run_map(
    base: &Case,
    method: MapMethod,
    speeds: &[f64],
    axis: Axis,
) -> Result<(GridSpec, Vec<Case>, Vec<PointRow>), AppError> {
    use super::super::map::sweep_error;
    let spec =
        GridSpec::new(base.clone(), method, speeds.to_vec(), vec![axis]).map_err(sweep_error)?;
    let cases = spec.cases().map_err(sweep_error)?;
    let all: Vec<usize> = (0..spec.n_points()).collect();
    let models = build_models(&spec, &cases, &all);
    let rows = run_points(&spec, &cases, &models, &all, |_| {
        Ok::<(), std::convert::Infallible>(())
    })
    .unwrap_or_else(|never| match never {});
    Ok((spec, cases, rows))
}

pub(super) fn low_speed_map(base: &Case, plan: &Plan) -> Result<LowSpeedMap, AppError> {
    let axis = Axis {
        field: "guideway.coil_length_m".into(),
        values: plan.low_lengths.clone(),
    };
    let (spec, cases, rows) = run_map(base, plan.low_method, &plan.low_speeds, axis)?;
    Ok(LowSpeedMap {
        spec,
        rows,
        pitches: cases.iter().map(Case::coil_pitch_m).collect(),
    })
}

impl LowSpeedMap {
    /// `low_speed_map.csv` and the heat map with the resonance lines.
    fn table_and_map(&self, s: &mut Section, caption: &str, command: &str) {
        let mut table = CsvTable::new(PointRow::header(&["guideway.coil_length_m".to_string()]));
        table.rows = self.rows.iter().map(PointRow::csv_values).collect();
        s.tables.push(("low_speed_map.csv", table));
        let title = format!(
            "Damping factor at low speed over speed and coil length, two SCMs ({})",
            self.spec.method.label()
        );
        let map = resonance_map(&self.spec, &self.rows, &self.pitches, &title);
        s.figure("low_speed_map", map, caption, command);
    }

    /// Points with modes, and among them: flagged (ambiguous or routes differing), parametric
    /// resonance (not flagged), routes differing; the largest route difference where the
    /// routes are not flagged as differing.
    pub(super) fn counts(&self) -> LowSpeedCounts {
        let with_modes: Vec<&PointRow> = self.rows.iter().filter(|r| r.zeta.is_some()).collect();
        let count = |m: PointMark| {
            with_modes
                .iter()
                .filter(|r| PointMark::of(r) == Some(m))
                .count()
        };
        LowSpeedCounts {
            points: self.rows.len(),
            with_modes: with_modes.len(),
            flagged: count(PointMark::Flagged),
            parametric: count(PointMark::Parametric),
            unstable: self
                .rows
                .iter()
                .filter(|r| r.outcome == OutcomeTag::ParametricInstability)
                .count(),
            differ: self
                .rows
                .iter()
                .filter(|r| r.routes_differ == Some(true))
                .count(),
            max_agreeing: self
                .rows
                .iter()
                .filter(|r| r.routes_differ == Some(false))
                .filter_map(|r| r.route_difference)
                .fold(0.0, f64::max),
        }
    }
}

/// What [`LowSpeedMap::counts`] counts.
pub(super) struct LowSpeedCounts {
    pub(super) points: usize,
    pub(super) with_modes: usize,
    pub(super) flagged: usize,
    pub(super) parametric: usize,
    /// Parametric instabilities (flagged or not).
    pub(super) unstable: usize,
    pub(super) differ: usize,
    pub(super) max_agreeing: f64,
}

/// The Hill route's adaptive truncation as the report's figures use it (`K = 2-4`).
pub(super) fn hill_ladder() -> String {
    format!("K = {ADAPTIVE_FIRST_HARMONICS}-{ADAPTIVE_MIDDLE_HARMONICS}")
}

pub(super) fn method_name(m: Method) -> String {
    match m {
        Method::Floquet => "Floquet".into(),
        Method::Hill => format!("Hill, {}", hill_ladder()),
    }
}

/// The design optimisation of the report case: least ripple over pole pitch × coil length at
/// 10 m/s and the equilibrium gap there, with the dense grid it is compared with.
pub(super) struct OptStudy {
    pub(super) result: OptimizeResult,
    pub(super) grid: GridResult,
    /// Lift and drag ripple peak-to-peak (fractions) of the case's design and of the optimum.
    pub(super) start_ripple: (f64, f64),
    pub(super) best_ripple: (f64, f64),
    pub(super) gap: f64,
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

/// The pole-pitch sensitivity: its figure and a row per pole pitch of [`POLE_PITCH_ROWS`].
pub(super) fn pole_pitch_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let (z10, z25, vc) = (
        reference(Key::Zeta10),
        reference(Key::Zeta25),
        reference(Key::CriticalSpeed),
    );
    let speeds = (z10.speed_m_s, z25.speed_m_s);
    let study = pole_pitch_study(&c.two, c.range(), &plan.pole_pitches, speeds)?;
    let mut s = Section::default();
    s.figure(
        "pole_pitch",
        study.figure(),
        &format!(
            "Pole-pitch sensitivity: how the report's damping numbers move with the unstated pole pitch and with the coil-to-coil coupling: ζ at {} and {} m/s (Hill, adaptive {}, at the equilibrium gap) and the critical speed (root of ζ = 0), two SCMs.",
            speeds.0,
            speeds.1,
            hill_ladder(),
        ),
        &format!(
            "maglev-damping stability {} --method hill (with magnets.pole_pitch_m and guideway.coupling varied)",
            c.two.name,
        ),
    );
    let stated = format!("{}, {}, ~{} {}", z10.value, z25.value, vc.value, vc.unit);
    for (tau, a, b, v) in study.rows.iter().filter(|r| POLE_PITCH_ROWS.contains(&r.0)) {
        s.row(
            &format!(
                "pole pitch {tau} m (coupling on): ζ({}), ζ({}), critical speed",
                speeds.0, speeds.1
            ),
            &stated,
            format!("{a:.4}, {b:.4}, {v:.2} {}", vc.unit),
            String::from("sensitivity"),
        );
    }
    Ok(s)
}

/// The stability map over speed × pole pitch: its tables, figure and rows (the critical speed
/// read from it against `root`, the stability command's). Returns its points and seconds too.
pub(super) fn stability_map_section(
    c: &ReportCases,
    plan: &Plan,
    root: f64,
) -> Result<(Section, usize, f64), AppError> {
    let map = stability_map(&c.two, plan)?;
    let mut s = Section::default();
    let (speeds, pitches) = (&plan.map_speeds, &plan.map_pitches);
    let step = speeds[1] - speeds[0];
    let (m, pitch) = (&c.two.magnets, c.two.magnets.pole_pitch_m);
    let caption = format!(
        "Stability map: damping factor ζ of the least-damped mode (heave) over speed {} m/s (step {step} m/s) and pole pitch {} m (step {} m), two SCMs (report Table 1, coupling on), {}, at the equilibrium gap of every point ({} points). Black: the ζ = 0 contour interpolated on the grid; green: the critical speed root-found at every pole pitch. Pole pitch range: the {} m magnets need a pitch above {} m plus a cryostat clearance ({:.1} m at {} m; the report geometry, {pitch} m, leaves {:.1} m).",
        span_text(speeds),
        span_text(pitches),
        pitches[1] - pitches[0],
        method_name(plan.map_method),
        map.rows.len(),
        m.length_m,
        m.length_m,
        pitches[0] - m.length_m,
        pitches[0],
        pitch - m.length_m,
    );
    let command = format!(
        "maglev-damping map {} --speeds {} --vary magnets.pole_pitch_m={} --method {}",
        c.two.name,
        range_text(speeds),
        range_text(pitches),
        format!("{:?}", plan.map_method).to_lowercase()
    );
    map.tables_and_map(&mut s, &caption, &command);
    let vc = reference(Key::CriticalSpeed);
    let from_map = map.from_grid.first().copied().unwrap_or(f64::NAN);
    s.row(
        &format!("critical speed at pole pitch {pitch} m read from the map (cubic interpolation along its {step} m/s speed axis)"),
        vc.stated,
        format!("{from_map:.4} m/s (stability root {root:.4} m/s)"),
        format!("{:+.1e} m/s against the root", from_map - root),
    );
    let (t0, v0, t1, v1) = map.ends();
    s.row(
        &format!("critical speed over pole pitch {t0}-{t1} m (map, root-found per pitch)"),
        vc.stated,
        format!("{v0:.2} m/s at {t0} m to {v1:.2} m/s at {t1} m"),
        String::from("sensitivity"),
    );
    Ok((s, map.rows.len(), map.seconds))
}

/// An axis as `a`, `b` and its step rounded to 1e-6 (`0.1`, not `0.09999999999999998`).
fn rounded_axis(v: &[f64]) -> (f64, f64, String) {
    let step = ((v[1] - v[0]) * 1e6).round() / 1e6;
    (
        v[0],
        v[v.len() - 1],
        maglev_damping::report::csv::format_f64(step),
    )
}

/// The low-speed map over speed × coil length: its table, figure and row.
pub(super) fn low_speed_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let low = low_speed_map(&c.two, plan)?;
    let mut s = Section::default();
    let n = low.counts();
    let ((v0, v1, dv), (l0, l1, dl)) = (
        rounded_axis(&plan.low_speeds),
        rounded_axis(&plan.low_lengths),
    );
    let (gap, agree) = (c.two.guideway.coil_spacing_m, ROUTE_AGREEMENT);
    let caption = format!(
        "Low speeds, parametric resonance: damping factor ζ of the heave mode over speed {v0}-{v1} m/s (step {dv} m/s) and coil length {l0}-{l1} m (step {dl} m), two SCMs, at the equilibrium gap of every point ({points} points), {method}. The coil spacing is held at the case's {gap} m, so the coil pitch is p = coil length + {gap} m and the coil-passing frequency Ω = 2π v / p. The passing coils make the linearised motion periodic, so a mode's frequency is defined only modulo Ω: the program takes the copy whose harmonic carries the most energy in the mode's eigenfunction. Where the heave frequency meets Ω/2 (blue line, the Floquet heave frequency against Ω/2 interpolated linearly along speed) the heave pair splits into two real negative multipliers: a period-doubling tongue, where the mode oscillates at exactly Ω/2 and the less damped member is reported (yellow markers: parametric resonance; it would be a parametric instability if it grew). Where it meets Ω (sky-blue line) a second tongue has real positive multipliers. Black markers: points flagged, either ambiguous (two harmonics or two eigenvalues hold comparable heave energy) or with Floquet and Hill differing by more than {agree:e} in ζ; low_speed_map.csv gives each one's reason (note). Colours stop at ζ = {clip} (overdamped points, ζ = 1, are drawn at {clip}; the table keeps ζ). Grey hatched: no equilibrium in the gap range (at the lowest speeds the lift stays below the weight). Of {with_modes} points with modes, {parametric} are parametric resonances not flagged ({unstable} of all the parametric points grow: parametric instability, ζ < 0 at Ω/2) and {flagged} are flagged; Floquet and Hill differ at {differ} points, each with its reason in the note (an ambiguous mode, a split pair whose members the routes pick differently, or only the difference itself, a few {agree:e} on long coils), and elsewhere agree to {max_ok:.1e} in ζ.",
        points = n.points,
        method = low.spec.method.label(),
        clip = RESONANCE_ZETA_CLIP,
        with_modes = n.with_modes,
        parametric = n.parametric,
        unstable = n.unstable,
        flagged = n.flagged,
        differ = n.differ,
        max_ok = n.max_agreeing,
    );
    let command = format!(
        "maglev-damping map {} --speeds {v0}:{v1}:{dv} --vary guideway.coil_length_m={l0}:{l1}:{dl} --method {}",
        c.two.name,
        low.spec.method.name()
    );
    low.table_and_map(&mut s, &caption, &command);
    s.row(
        &format!("low speeds {v0}-{v1} m/s × coil length {l0}-{l1} m: Floquet against Hill (ζ to {agree:e})"),
        &format!("- (the report {})", reference(Key::LowestSpeed).stated),
        format!(
            "{} of {} points differ ({} flagged: ambiguous or differing; {} parametric resonances, {} parametric instability points); elsewhere within {:.1e}",
            n.differ, n.with_modes, n.flagged, n.parametric, n.unstable, n.max_agreeing
        ),
        String::from("-"),
    );
    Ok(s)
}

/// The design optimisation: its figures, table and rows.
pub(super) fn optimisation_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let opt = optimisation(&c.two, plan)?;
    let mut s = Section::default();
    let bx = opt
        .result
        .best
        .as_ref()
        .map_or(vec![f64::NAN; 2], |b| b.x.clone());
    let bf = opt.result.best.as_ref().map_or(f64::NAN, |b| b.objective);
    let gf = opt.grid.best.as_ref().map_or(f64::NAN, |b| b.objective);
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
    let bx = opt
        .result
        .best
        .as_ref()
        .map_or(vec![f64::NAN; 2], |b| b.x.clone());
    let bf = opt.result.best.as_ref().map_or(f64::NAN, |b| b.objective);
    let gf = opt.grid.best.as_ref().map_or(f64::NAN, |b| b.objective);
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
