//! The report's free-surge study (issue 16, report Eq. 14): heave damping against speed with the
//! speed held, with constant thrust and with PI speed loops of three bandwidths, for one and two
//! SCMs; the surge mode itself against the closed form `-(dF_d/dv)/m`; the propulsion power of
//! a time-domain run (Figure 9's analogue) with the surge free; and the bound on what the
//! neglected speed ripple of the steady motion can move.

use super::studies::{method_name, Plan};
use super::{range_text, ReportCases, Section};
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::report::{CsvTable, CsvValue, LineChart, Series, SeriesKind, Stacked};
use maglev_damping::stability::curve::{stability_curve, Method, Outcome, StabilityPoint};
use maglev_damping::steady::{equilibrium_gap, steady_spectral};
use maglev_damping::timedomain::{reference_operating_point, simulate, SimSpec};

/// The speed loops of the study (Hz).
pub(super) const LOOP_BANDWIDTHS: [f64; 3] = [0.1, 0.5, 2.0];
/// Speed of the time-domain run (m/s): above the critical speed, where the heave grows.
const RUN_SPEED: f64 = 25.0;
/// Release offset above the equilibrium gap of the run (m).
const RUN_OFFSET: f64 = 0.005;
/// Half step of the central differences of the mean drag for `-(dF_d/dv)/m` (m/s).
const DRAG_STEP: f64 = 0.05;
/// Route of the curves (Floquet = Hill to 1e-6 with the surge free, `tests/surge.rs`).
const METHOD: Method = Method::Hill;

/// One propulsion model of the study: its label and the case's `[propulsion]`.
struct Model {
    label: String,
    case: Case,
}

fn models(base: &Case) -> Vec<Model> {
    let with = |model: &str, bw: Option<f64>| {
        let mut case = base.clone();
        case.propulsion.model = model.into();
        case.propulsion.bandwidth_hz = bw;
        case
    };
    let mut out = vec![
        Model {
            label: "speed held".into(),
            case: base.clone(),
        },
        Model {
            label: "constant thrust".into(),
            case: with("constant_thrust", None),
        },
    ];
    out.extend(LOOP_BANDWIDTHS.iter().map(|&f| Model {
        label: format!("speed loop {f} Hz"),
        case: with("speed_control", Some(f)),
    }));
    out
}

/// The mode `dof` of a point, when computed.
fn mode_of<'a>(
    p: &'a StabilityPoint,
    dof: &str,
) -> Option<&'a maglev_damping::stability::modes::Mode> {
    match &p.outcome {
        Outcome::Modes { modes } => modes.iter().find(|m| m.dof == dof),
        _ => None,
    }
}

fn series_of(
    points: &[StabilityPoint],
    dof: &str,
    f: impl Fn(&maglev_damping::stability::modes::Mode) -> f64,
) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|p| (p.speed_m_s, mode_of(p, dof).map_or(f64::NAN, &f)))
        .collect()
}

/// The curves of every model for one case.
pub(super) struct Curves {
    models: Vec<Model>,
    points: Vec<Vec<StabilityPoint>>,
}

impl Curves {
    fn compute(base: &Case, speeds: &[f64], range: (f64, f64)) -> Curves {
        let models = models(base);
        let points = models
            .iter()
            .map(|m| stability_curve(&Maglev::from_case(&m.case), speeds, range, METHOD))
            .collect();
        Curves { models, points }
    }

    /// ζ of the heave against speed, and its difference from the held speed's (the models
    /// differ by ~1e-3, too little to see on the first panel).
    fn heave_figure(&self, title: &str) -> Stacked {
        let v_label = "speed v (m/s)";
        let mut chart = LineChart::new("", v_label, "heave damping factor ζ (-)");
        let mut diff = LineChart::new("", v_label, "ζ - ζ(speed held) (-)");
        let held = series_of(&self.points[0], "z", |m| m.zeta);
        for (k, (m, pts)) in self.models.iter().zip(&self.points).enumerate() {
            let z = series_of(pts, "z", |m| m.zeta);
            let d = z.iter().zip(&held).map(|(a, b)| (a.0, a.1 - b.1)).collect();
            chart
                .series
                .push(Series::line(m.label.clone(), z).with_color(k));
            diff.series
                .push(Series::line(m.label.clone(), d).with_color(k));
        }
        chart.hlines = vec![0.0];
        diff.hlines = vec![0.0];
        Stacked {
            title: title.to_string(),
            panels: vec![chart, diff],
        }
    }

    /// ζ of `dof` of model `k` at `speed` (NaN when not computed).
    fn zeta(&self, k: usize, dof: &str, speed: f64) -> f64 {
        self.points[k]
            .iter()
            .find(|p| p.speed_m_s == speed)
            .and_then(|p| mode_of(p, dof))
            .map_or(f64::NAN, |m| m.zeta)
    }
}

/// `-(dF_d/dv)/m` along the equilibrium gap: the constant-thrust surge exponent of a
/// quasi-static heave (`tests/surge.rs` checks the mode against it to 2 %).
fn surge_closed_form(model: &Maglev, v: f64, range: (f64, f64)) -> f64 {
    let drag = |v: f64| {
        equilibrium_gap(model, v, range.0, range.1)
            .gap()
            .map_or(f64::NAN, |g| steady_spectral(model, v, g).drag_ripple.mean)
    };
    -(drag(v + DRAG_STEP) - drag(v - DRAG_STEP)) / (2.0 * DRAG_STEP) / model.vehicle.mass
}

/// The surge's exponent against speed, two SCMs, with the closed form as markers.
fn surge_figure(two: &Curves, markers: Vec<(f64, f64)>) -> LineChart {
    let mut chart = LineChart::new(
        "Surge mode with the surge free, two SCMs",
        "speed v (m/s)",
        "surge exponent Re λ_x (1/s)",
    );
    for (k, (m, pts)) in two.models.iter().zip(&two.points).enumerate().skip(1) {
        chart.series.push(
            Series::line(m.label.clone(), series_of(pts, "x", |m| m.exponent_re)).with_color(k),
        );
    }
    chart.series.push(
        Series::new(
            "-(dF_d/dv)/m along the equilibrium",
            markers,
            SeriesKind::Markers,
        )
        .with_color(two.models.len()),
    );
    chart.hlines = vec![0.0];
    chart
}

/// A run from `RUN_OFFSET` above the equilibrium with the operating point's thrust.
fn run_of(
    case: &Case,
    seconds: f64,
    range: (f64, f64),
) -> Result<maglev_damping::timedomain::Run, AppError> {
    let model = Maglev::from_case(case);
    let gap = equilibrium_gap(&model, RUN_SPEED, range.0, range.1)
        .gap()
        .ok_or_else(|| AppError::Failed(format!("no equilibrium at {RUN_SPEED} m/s")))?;
    let mut spec = SimSpec::new(&model, RUN_SPEED, gap + RUN_OFFSET, seconds);
    (spec.trim, spec.thrust) = reference_operating_point(&model, RUN_SPEED, gap);
    simulate(&model, &spec, &mut |_, _| {})
        .map_err(|e| AppError::Failed(format!("propulsion run at {RUN_SPEED} m/s: {e}")))
}

/// Figure 9's analogue: the propulsion power and the speed departure, speed held against
/// constant thrust and the 0.5 Hz loop.
fn power_figure(runs: &[(String, maglev_damping::timedomain::Run)]) -> Stacked {
    let t_label = "time t (s)";
    let mut power = LineChart::new("", t_label, "propulsion power F_p v (kW)");
    let mut speed = LineChart::new("", t_label, "speed departure v - v0 (mm/s)");
    for (k, (label, run)) in runs.iter().enumerate() {
        let pts = |f: &dyn Fn(&maglev_damping::timedomain::Sample) -> f64| {
            run.samples.iter().map(|s| (s.t, f(s))).collect::<Vec<_>>()
        };
        power
            .series
            .push(Series::line(label.clone(), pts(&|s| s.propulsion_power / 1e3)).with_color(k));
        speed
            .series
            .push(Series::line(label.clone(), pts(&|s| (s.qd[0] - RUN_SPEED) * 1e3)).with_color(k));
    }
    Stacked {
        title: format!(
            "Propulsion power, two SCMs at {RUN_SPEED} m/s from {} mm above equilibrium",
            RUN_OFFSET * 1e3
        ),
        panels: vec![power, speed],
    }
}

/// Every curve as one table: `case, model, speed, heave ζ, surge Re λ, surge ζ` (empty where
/// the point has no such mode: no equilibrium, a failed point).
fn table(cases: &[(&str, &Curves)]) -> CsvTable {
    let mut t = CsvTable::new([
        "case",
        "propulsion",
        "speed_m_s",
        "heave_zeta",
        "heave_frequency_hz",
        "surge_exponent_re",
        "surge_exponent_im",
        "surge_zeta",
    ]);
    for (name, curves) in cases {
        for (m, pts) in curves.models.iter().zip(&curves.points) {
            for p in pts {
                let z = mode_of(p, "z");
                let x = mode_of(p, "x");
                let opt = |v: Option<f64>| match v {
                    Some(v) => CsvValue::from(v),
                    None => CsvValue::from(""),
                };
                t.push(vec![
                    (*name).into(),
                    m.label.as_str().into(),
                    p.speed_m_s.into(),
                    opt(z.map(|m| m.zeta)),
                    opt(z.map(|m| m.frequency_hz)),
                    opt(x.map(|m| m.exponent_re)),
                    opt(x.map(|m| m.exponent_im)),
                    opt(x.map(|m| m.zeta)),
                ]);
            }
        }
    }
    t
}

/// The free-surge section of the report.
pub(super) fn propulsion_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let range = c.range();
    let speeds = &plan.stability_speeds;
    let two = Curves::compute(&c.two, speeds, range);
    let one = Curves::compute(&c.one, speeds, range);
    let mut s = Section::default();
    let route = method_name(METHOD);
    let loops: Vec<String> = LOOP_BANDWIDTHS.iter().map(|f| f.to_string()).collect();
    let command = format!(
        "maglev-damping stability <case with [propulsion]> --speeds {} --method hill",
        range_text(speeds)
    );
    for (stem, curves, who) in [
        ("propulsion_two_scm", &two, "two SCMs"),
        ("propulsion_one_scm", &one, "one SCM"),
    ] {
        s.figure(
            stem,
            curves.heave_figure(&format!("Heave damping with the surge free, {who} ({route})")),
            &format!("Free surge (report Eq. 14): heave damping factor against speed, {who}, with the speed held (the report's study), constant thrust, and PI speed loops of {} Hz bandwidth (damping ratio 1/√2).", loops.join(", ")),
            &command,
        );
    }
    let model = Maglev::from_case(&models(&c.two)[1].case);
    let marks: Vec<(f64, f64)> = speeds
        .iter()
        .step_by((speeds.len() / 8).max(1))
        .map(|&v| (v, surge_closed_form(&model, v, range)))
        .collect();
    s.figure(
        "propulsion_surge",
        surge_figure(&two, marks.clone()),
        "The surge mode itself, two SCMs: with constant thrust a real exponent, -(dF_d/dv)/m along the equilibrium gap (markers: central differences of the mean drag), positive (unstable) wherever the drag falls with speed; the speed loops damp it.",
        &command,
    );
    let seconds = 4.0 * plan.run_scale.max(0.25);
    let runs = vec![
        ("speed held".to_string(), run_of(&c.two, seconds, range)?),
        (
            "constant thrust".to_string(),
            run_of(&models(&c.two)[1].case, seconds, range)?,
        ),
        (
            "speed loop 0.5 Hz".to_string(),
            run_of(&models(&c.two)[3].case, seconds, range)?,
        ),
    ];
    s.figure(
        "propulsion_power_25ms",
        power_figure(&runs),
        &format!("Report Figure 9's analogue with the surge free: propulsion power F_p v and the speed departure, two SCMs at {RUN_SPEED} m/s released {} mm above equilibrium ({seconds} s).", RUN_OFFSET * 1e3),
        &format!("maglev-damping simulate <case with [propulsion]> --speed {RUN_SPEED} --duration {seconds}"),
    );
    s.tables.push((
        "propulsion.csv",
        table(&[(&c.two.name, &two), (&c.one.name, &one)]),
    ));
    rows(&mut s, &two, &one, &marks, &model, range);
    Ok(s)
}

/// The comparison-table rows: heave ζ at the first speed and at 25 m/s by model, and the
/// surge exponent against its closed form.
fn rows(
    s: &mut Section,
    two: &Curves,
    one: &Curves,
    marks: &[(f64, f64)],
    model: &Maglev,
    range: (f64, f64),
) {
    let report = "- (the report holds the speed: Eq. 14 not studied)";
    for (curves, who) in [(two, "two SCMs"), (one, "one SCM")] {
        for v in [10.0, RUN_SPEED] {
            let z: Vec<String> = (0..curves.models.len())
                .map(|k| format!("{:.4}", curves.zeta(k, "z", v)))
                .collect();
            let labels: Vec<&str> = curves.models.iter().map(|m| m.label.as_str()).collect();
            s.row(
                &format!("heave ζ at {v} m/s, {who}: {}", labels.join(" / ")),
                report,
                z.join(" / "),
                format!(
                    "{:+.4} (constant thrust - held)",
                    curves.zeta(1, "z", v) - curves.zeta(0, "z", v)
                ),
            );
        }
    }
    if let Some(&(v, closed)) = marks.iter().find(|(v, _)| *v >= 10.0) {
        let got = two.points[1]
            .iter()
            .find(|p| p.speed_m_s == v)
            .and_then(|p| mode_of(p, "x"))
            .map_or(f64::NAN, |m| m.exponent_re);
        s.row(
            &format!("surge exponent at {v} m/s, two SCMs, constant thrust"),
            report,
            format!("{got:.4} 1/s (static instability of x)"),
            format!(
                "{:+.1e} relative to -(dF_d/dv)/m = {closed:.4} 1/s",
                got / closed - 1.0
            ),
        );
    }
    for v in [10.0, RUN_SPEED] {
        let (ripple, bound) = ripple_bound(model, two, v, range);
        s.row(
            &format!("neglected speed ripple of the steady motion at {v} m/s, two SCMs, constant thrust: Σ_h F_h / (m h Ω), and abs(dζ/dv) times it"),
            report,
            format!("{ripple:.2e} m/s"),
            format!("moves the heave ζ by at most {bound:.1e}"),
        );
    }
}

/// The speed ripple a free surge would have on the steady motion, `Σ_h |F_h| / (m h Ω)` from
/// the drag harmonics `F_h` at the equilibrium gap, and the most it can move the heave ζ to first
/// order: `|dζ/dv|` (central differences of the constant-thrust curve over its grid) times it.
/// A ripple of zero mean moves ζ less than a steady speed change of its amplitude would.
pub(super) fn ripple_bound(model: &Maglev, two: &Curves, v: f64, range: (f64, f64)) -> (f64, f64) {
    let Some(gap) = equilibrium_gap(model, v, range.0, range.1).gap() else {
        return (f64::NAN, f64::NAN);
    };
    let ripple = steady_spectral(model, v, gap).speed_ripple(model.vehicle.mass);
    let pts = &two.points[1];
    let at = |k: usize| {
        (
            pts[k].speed_m_s,
            mode_of(&pts[k], "z").map_or(f64::NAN, |m| m.zeta),
        )
    };
    let k = pts
        .iter()
        .position(|p| p.speed_m_s >= v)
        .unwrap_or(0)
        .clamp(1, pts.len() - 2);
    let ((v0, z0), (v1, z1)) = (at(k - 1), at(k + 1));
    (ripple, ((z1 - z0) / (v1 - v0)).abs() * ripple)
}
