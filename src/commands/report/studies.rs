//! The studies of the report beyond the report's own figures: pole-pitch sensitivity, the
//! stability map over speed × pole pitch, and the design optimisation (each computes, then
//! writes its figures and tables).

use super::super::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::map::{resonance_map, zeta_grid, zeta_map, PointMark};
use maglev_damping::figures::optimize::{landscape_figure, waveform_figure};
use maglev_damping::model::Maglev;
use maglev_damping::optimize::evaluate::{design_states, start_and_best_states};
use maglev_damping::optimize::{
    grid_search, optimize, DesignField, GridResult, OptimizeError, OptimizeResult, Problem,
    Settings,
};
use maglev_damping::report::{CsvTable, CsvValue};
use maglev_damping::stability::curve::Method;
use maglev_damping::steady::equilibrium_gap;
use maglev_damping::sweep::{
    build_models, critical_speeds_of_map, grid_zero_crossings, run_points, Axis, CriticalSpeed,
    GridSpec, MapMethod, OutcomeTag, PointRow,
};
use std::path::Path;

/// ζ(10 m/s), ζ(25 m/s) and the critical speed against the pole pitch, coupling on and off.
pub(super) struct PolePitchStudy {
    /// (pole pitch, ζ(10), ζ(25), critical speed), coupling on.
    pub(super) rows: Vec<(f64, f64, f64, f64)>,
    /// The same with the coupling off.
    pub(super) uncoupled: Vec<(f64, f64, f64, f64)>,
}

pub(super) const POLE_PITCHES: [f64; 7] = [1.5, 1.65, 1.8, 1.95, 2.1, 2.25, 2.4];

pub(super) fn pole_pitch_study(
    base: &Case,
    range: (f64, f64),
    pitches: &[f64],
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
            let vc = brent_root(z, 6.0, 30.0, 1e-3).unwrap_or(f64::NAN);
            (tau, z(10.0), z(25.0), vc)
        })
        .collect();
    let (on, off): (Vec<_>, Vec<_>) = results.iter().zip(&configs).partition(|(_, c)| c.1);
    Ok(PolePitchStudy {
        rows: on.into_iter().map(|x| *x.0).collect(),
        uncoupled: off.into_iter().map(|x| *x.0).collect(),
    })
}

impl PolePitchStudy {
    pub(super) fn figure(&self) -> maglev_damping::report::Stacked {
        use maglev_damping::report::{LineChart, Series, SeriesKind, Stacked};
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
        let mut z25 = panel(
            "ζ at 25 m/s (-)",
            |r| r.2,
            ("report, 25 m/s (-0.0015)", -0.0015),
        );
        z25.hlines = vec![0.0];
        Stacked {
            title: "Sensitivity to the unstated pole pitch, two SCMs".into(),
            panels: vec![
                panel(
                    "ζ at 10 m/s (-)",
                    |r| r.1,
                    ("report, 10 m/s (0.043)", 0.043),
                ),
                z25,
                panel(
                    "critical speed (m/s)",
                    |r| r.3,
                    ("report (about 18 m/s)", 18.0),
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
}

/// Pole pitch of the report geometry (m): the case's own value, on every pole-pitch grid.
pub(super) const REPORT_POLE_PITCH: f64 = 1.8;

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
            }
        } else {
            Plan {
                quick,
                stability_speeds: range(5, 60, 1, 1.0),
                force_speeds: range(2, 100, 2, 1.0),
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
        .ok_or_else(|| AppError::Output("the map's pole pitches miss 1.8 m".into()))?;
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
    pub(super) fn write(&self, root: &Path, fig_dir: &Path) -> Result<(), AppError> {
        let mut table = CsvTable::new(PointRow::header(&["magnets.pole_pitch_m".to_string()]));
        table.rows = self.rows.iter().map(PointRow::csv_values).collect();
        table.write(&root.join("stability_map.csv"))?;
        let mut crit = CsvTable::new(["pole_pitch_m", "branch", "critical_speed_m_s"]);
        for c in &self.critical {
            crit.push(vec![
                c.values[0].into(),
                c.branch.into(),
                c.speed_m_s.into(),
            ]);
        }
        crit.write(&root.join("stability_map_critical.csv"))?;
        let mut map = zeta_map(&self.spec, &self.rows, &self.critical, &[]);
        map.title = format!(
            "Damping factor over speed and pole pitch, two SCMs ({})",
            method_name(self.spec.method.primary())
        );
        map.write(&fig_dir.join("stability_map"))?;
        Ok(())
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
    pub(super) fn write(&self, root: &Path, fig_dir: &Path) -> Result<(), AppError> {
        let mut table = CsvTable::new(PointRow::header(&["guideway.coil_length_m".to_string()]));
        table.rows = self.rows.iter().map(PointRow::csv_values).collect();
        table.write(&root.join("low_speed_map.csv"))?;
        let title = format!(
            "Damping factor at low speed over speed and coil length, two SCMs ({})",
            self.spec.method.label()
        );
        resonance_map(&self.spec, &self.rows, &self.pitches, &title)
            .write(&fig_dir.join("low_speed_map"))?;
        Ok(())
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

pub(super) fn method_name(m: Method) -> &'static str {
    match m {
        Method::Floquet => "Floquet",
        Method::Hill => "Hill, K = 2-4",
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

pub(super) fn optimisation(base: &Case, plan: &Plan) -> Result<OptStudy, AppError> {
    let fail = |e: OptimizeError| AppError::Output(format!("optimisation: {e}"));
    let m = Maglev::from_case(base);
    let gap = equilibrium_gap(&m, 10.0, base.operating.gap_min_m, base.operating.gap_max_m)
        .gap()
        .ok_or_else(|| AppError::Output("no equilibrium gap at 10 m/s".into()))?;
    let fields = vec![
        DesignField {
            name: "magnets.pole_pitch_m".into(),
            lo: 1.5,
            hi: 2.4,
        },
        DesignField {
            name: "guideway.coil_length_m".into(),
            lo: 0.3,
            hi: 0.6,
        },
    ];
    let problem = Problem::new(base, fields, vec![10.0], gap).map_err(fail)?;
    let settings = Settings {
        starts: plan.opt_starts,
        ..Settings::default()
    };
    let result = optimize(&problem, &settings).map_err(fail)?;
    let best = result
        .best
        .as_ref()
        .ok_or_else(|| AppError::Output("optimisation: no start could be evaluated".into()))?;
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
    pub(super) fn write(&self, root: &Path, fig_dir: &Path) -> Result<(), AppError> {
        let p = &self.result.problem;
        let best = self.result.best.as_ref().map(|b| b.x.as_slice());
        let title = format!(
            "Ripple objective over the design, two SCMs, 10 m/s, gap {:.1} mm",
            self.gap * 1e3
        );
        landscape_figure(p, &self.grid, &self.result.runs, best, &title)
            .write(&fig_dir.join("optimize_landscape"))?;
        let states = start_and_best_states(p, best, ["report design", "least ripple"])?;
        let labelled: Vec<(String, _)> = states.iter().map(|(l, s)| (l.clone(), s)).collect();
        let title = format!(
            "Lift and drag over one coil period, two SCMs, 10 m/s, gap {:.1} mm",
            self.gap * 1e3
        );
        waveform_figure(&title, &labelled).write(&fig_dir.join("optimize_waveforms"))?;
        let mut t = CsvTable::new([
            "design",
            "pole_pitch_m",
            "coil_length_m",
            "objective",
            "lift_ripple_pp",
            "drag_ripple_pp",
            "steady_states",
        ]);
        let base = p.base_design();
        let b = self.result.best.as_ref();
        t.push(vec![
            "report design".into(),
            base[0].into(),
            base[1].into(),
            self.result
                .runs
                .first()
                .and_then(|r| r.start.as_ref())
                .map(|e| e.objective)
                .into(),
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
        t.write(&root.join("optimization.csv"))?;
        Ok(())
    }
}
