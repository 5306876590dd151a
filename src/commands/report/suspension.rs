//! The report's bogie under a car body (issue 19, `cases/argonne-two-scm-bogie.toml`): the
//! secondary damper the vertical modes need. The smallest vertical damper rate per element
//! giving every mode `ζ ≥` [`TARGET_ZETA`] over the speed grid
//! ([`maglev_damping::optimize::suspension`], Floquet route); the body's bounce and the
//! bogie's heave against speed with no secondary damper, at the found rate and at 95 % of it
//! (the verification: the least ζ meets the target at the rate and not at 95 %); and the
//! least ζ over the speeds against the rate, which rises to a maximum and falls again as the
//! dampers lock the body to the bogie (the rigid vehicle's negative ζ).

use super::{range_text, Section};
use crate::commands::AppError;
use maglev_damping::case::{Case, BOGIE_CASE_TOML};
use maglev_damping::geometry::Dof;
use maglev_damping::model::Maglev;
use maglev_damping::optimize::suspension::{
    least_zeta_against_rate, smallest_secondary_damper, with_secondary_damper, RatePoint,
    SecondaryDamper,
};
use maglev_damping::optimize::DampingStatus;
use maglev_damping::report::{CsvTable, CsvValue, LineChart, Series};
use maglev_damping::stability::curve::{stability_curve, Method, Outcome, StabilityPoint};

/// The design target: every mode at least 5 % of critical damping.
pub(super) const TARGET_ZETA: f64 = 0.05;
/// Relative width of the rate's final bracket.
pub(super) const REL_TOL: f64 = 1e-3;
/// The verification's lower rate, relative to the found one.
pub(super) const BELOW: f64 = 0.95;
/// The modes of the vertical motion: the body's bounce, the bogie's heave.
const MODES: [&str; 2] = ["body.z", "bogie.z"];

/// ζ of mode `dof` along a curve (NaN where not computed).
pub(super) fn zeta_of(points: &[StabilityPoint], dof: &str) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|p| {
            let z = match &p.outcome {
                Outcome::Modes { modes } => modes.iter().find(|m| m.dof == dof).map(|m| m.zeta),
                _ => None,
            };
            (p.speed_m_s, z.unwrap_or(f64::NAN))
        })
        .collect()
}

/// Least ζ over the modes and speeds of a curve.
pub(super) fn least(points: &[StabilityPoint]) -> f64 {
    points
        .iter()
        .filter_map(|p| p.least_damped().map(|m| m.zeta))
        .fold(f64::INFINITY, f64::min)
}

/// Curves at the rates `(label, c)`.
pub(super) type Curves = Vec<(String, f64, Vec<StabilityPoint>)>;

fn curves_figure(curves: &Curves, title: &str) -> LineChart {
    let mut chart = LineChart::new(title, "speed v (m/s)", "damping factor ζ (-)");
    for (k, (label, _, pts)) in curves.iter().enumerate() {
        for (j, dof) in MODES.iter().enumerate() {
            let s = Series::line(format!("{dof}, {label}"), zeta_of(pts, dof));
            chart.series.push(s.with_color(2 * k + j));
        }
    }
    chart.hlines = vec![0.0, TARGET_ZETA];
    chart
}

fn landscape_figure(rates: &[RatePoint], d: &SecondaryDamper, speeds: &[f64]) -> LineChart {
    let mut chart = LineChart::new(
        format!(
            "Least damping factor over {} m/s against the secondary damper rate",
            super::span_text(speeds)
        ),
        "vertical damper rate per element c_z (kN s/m)",
        "least ζ over speeds and modes (-)",
    );
    let pts = rates
        .iter()
        .map(|r| (r.damper_n_s_m / 1e3, r.least_zeta.unwrap_or(f64::NAN)))
        .collect();
    chart.series.push(Series::line("least ζ", pts));
    chart.series.push(
        Series::markers(
            format!("design: {:.0} N s/m", d.damper_n_s_m),
            vec![(d.damper_n_s_m / 1e3, TARGET_ZETA)],
        )
        .with_color(3),
    );
    chart.hlines = vec![0.0, TARGET_ZETA];
    chart
}

/// The table of `curves`: one row per rate, mode of `modes` and speed (ζ empty where not
/// computed), under the columns what, damper_n_s_m, speed_m_s, mode, zeta.
pub(super) fn curve_table<S: AsRef<str>>(curves: &Curves, modes: &[S]) -> CsvTable {
    let mut t = CsvTable::new(["what", "damper_n_s_m", "speed_m_s", "mode", "zeta"]);
    for (label, c, pts) in curves {
        for dof in modes {
            for (v, z) in zeta_of(pts, dof.as_ref()) {
                let z = if z.is_nan() {
                    "".into()
                } else {
                    CsvValue::from(z)
                };
                t.push(vec![
                    label.as_str().into(),
                    (*c).into(),
                    v.into(),
                    dof.as_ref().into(),
                    z,
                ]);
            }
        }
    }
    t
}

fn table(curves: &Curves, rates: &[RatePoint]) -> CsvTable {
    let mut t = curve_table(curves, &MODES);
    for r in rates {
        let z = r.least_zeta.map_or(CsvValue::from(""), CsvValue::from);
        let v = r
            .binding_speed_m_s
            .map_or(CsvValue::from(""), CsvValue::from);
        let m = r.binding_mode.clone().unwrap_or_default();
        t.push(vec![
            "least over speeds".into(),
            r.damper_n_s_m.into(),
            v,
            m.into(),
            z,
        ]);
    }
    t
}

/// The smallest vertical secondary damper of `model` for every mode ζ ≥ [`TARGET_ZETA`] at
/// `speeds` (gap search in `range`), and the Floquet curves with no damper, at the found rate
/// and at [`BELOW`] of it; a design not found fails the report, named `what`.
pub(super) fn designed_curves(
    model: &Maglev,
    speeds: &[f64],
    range: (f64, f64),
    what: &str,
) -> Result<(SecondaryDamper, Curves), AppError> {
    let design = smallest_secondary_damper(model, speeds, range, Dof::Z, TARGET_ZETA, REL_TOL)
        .map_err(|e| AppError::Failed(format!("{what}: {e}")))?;
    if design.status != DampingStatus::Found {
        return Err(AppError::Failed(format!("{what}: {:?}", design.status)));
    }
    let c = design.damper_n_s_m;
    let curves: Curves = [
        ("no secondary damper".to_string(), 0.0),
        (format!("designed {c:.0} N s/m"), c),
        (format!("95 % of it, {:.0} N s/m", BELOW * c), BELOW * c),
    ]
    .into_iter()
    .map(|(label, rate)| {
        let m = with_secondary_damper(model, Dof::Z, rate);
        (
            label,
            rate,
            stability_curve(&m, speeds, range, Method::Floquet),
        )
    })
    .collect();
    Ok((design, curves))
}

/// The landscape's rates reach this many times the found rate.
const RATE_SPAN: f64 = 20.0;

/// The bogie-and-car-body section: `speeds` of the design and its curves, the landscape's
/// `landscape_points` rates from zero to [`RATE_SPAN`] times the found rate at
/// `landscape_speeds`.
pub(super) fn suspension_section(
    speeds: &[f64],
    landscape_speeds: &[f64],
    landscape_points: usize,
) -> Result<Section, AppError> {
    let case = Case::from_toml_str(BOGIE_CASE_TOML, "argonne-two-scm-bogie")?;
    let model = Maglev::from_case(&case);
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let (design, curves) = designed_curves(&model, speeds, range, "secondary damper design")?;
    let c = design.damper_n_s_m;
    let n = landscape_points.max(2);
    let rates: Vec<f64> = (0..n)
        .map(|k| RATE_SPAN * c * k as f64 / (n - 1) as f64)
        .collect();
    let landscape = least_zeta_against_rate(&model, landscape_speeds, range, Dof::Z, &rates)
        .map_err(|e| AppError::Failed(format!("damper landscape: {e}")))?;
    let mut s = Section::default();
    let command = format!(
        "maglev-damping design-damper cases/argonne-two-scm-bogie.toml --target-zeta {TARGET_ZETA} --speeds {}",
        range_text(speeds)
    );
    s.figure(
        "suspension_damping",
        curves_figure(&curves, "Bogie under a car body: vertical modes against speed (Floquet)"),
        &format!("The report's two SCMs on a 2000 kg bogie under a 4000 kg car body on two air springs (1 Hz body bounce): damping factor of the body's bounce (body.z) and the bogie's heave (bogie.z) against speed without a secondary damper, with the smallest vertical damper rate giving every mode ζ ≥ {TARGET_ZETA} ({c:.0} N s/m per element, binding {} at {} m/s), and with 95 % of it (below the target)." , design.binding_mode.as_deref().unwrap_or("-"), design.binding_speed_m_s.unwrap_or(f64::NAN)),
        &command,
    );
    s.figure(
        "suspension_landscape",
        landscape_figure(&landscape, &design, landscape_speeds),
        "Least damping factor over the speeds and both modes against the vertical damper rate per element: it rises through the target at the designed rate, peaks, and falls again as stiff dampers lock the body to the bogie (towards the rigid vehicle's negative ζ above ~20 m/s).",
        &command,
    );
    s.tables
        .push(("suspension.csv", table(&curves, &landscape)));
    rows(&mut s, &design, &curves);
    Ok(s)
}

fn rows(s: &mut Section, d: &SecondaryDamper, curves: &Curves) {
    let report = "- (the report's vehicle is one rigid body)";
    let (without, at, below) = (
        least(&curves[0].2),
        least(&curves[1].2),
        least(&curves[2].2),
    );
    s.row(
        "bogie case, no secondary damper: least ζ over the speeds (bogie heave, body bounce)",
        report,
        format!("{without:.4}"),
        if without < 0.0 {
            "unstable without it: the damping must come from the secondary damper".into()
        } else {
            "stable without it".into()
        },
    );
    s.row(
        &format!("smallest vertical secondary damper for every mode ζ ≥ {TARGET_ZETA}"),
        report,
        format!(
            "{:.0} N s/m per element ({} elements; the case has {:.0}), binding {} at {} m/s",
            d.damper_n_s_m,
            d.elements,
            d.case_damper_n_s_m,
            d.binding_mode.as_deref().unwrap_or("-"),
            d.binding_speed_m_s.unwrap_or(f64::NAN)
        ),
        format!(
            "least ζ {at:.5} at the rate, {below:.5} at 95 % of it ({} Floquet curves)",
            d.checks
        ),
    );
}
