//! The two-row vehicle on one bogie per magnet row under a car body (issue 19,
//! `cases/two-row-vehicle-bogies.toml`): the smallest vertical secondary damper giving every
//! mode `ζ ≥` [`TARGET_ZETA`] over the speed grid (Floquet), the least ζ over the modes
//! against speed without a damper, at the found rate and at 95 % of it, and every mode at
//! the found rate (the bogies' in-phase and anti-phase heave and pitch, the body's bounce,
//! roll and pitch).

use super::suspension::{curve_table, designed_curves, least, zeta_of, Curves, TARGET_ZETA};
use super::{range_text, Section};
use crate::commands::AppError;
use maglev_damping::case::{Case, TWO_BOGIE_CASE_TOML};
use maglev_damping::model::Maglev;
use maglev_damping::report::{LineChart, Series};
use maglev_damping::stability::curve::StabilityPoint;

/// `(speed, least ζ over the modes)` along a curve (NaN where no mode).
fn least_of(points: &[StabilityPoint]) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|p| {
            let z = p.least_damped().map_or(f64::NAN, |m| m.zeta);
            (p.speed_m_s, z)
        })
        .collect()
}

fn least_figure(curves: &Curves) -> LineChart {
    let mut chart = LineChart::new(
        "Two bogies under a car body: least damping factor over the modes (Floquet)",
        "speed v (m/s)",
        "least ζ over the modes (-)",
    );
    for (k, (label, _, pts)) in curves.iter().enumerate() {
        chart
            .series
            .push(Series::line(label.clone(), least_of(pts)).with_color(k));
    }
    chart.hlines = vec![0.0, TARGET_ZETA];
    chart
}

fn modes_figure(points: &[StabilityPoint], names: &[String], c: f64) -> LineChart {
    let mut chart = LineChart::new(
        format!("Two bogies under a car body: every mode at {c:.0} N s/m per element"),
        "speed v (m/s)",
        "damping factor ζ (-)",
    );
    for (k, name) in names.iter().enumerate() {
        let s = Series::line(name.clone(), zeta_of(points, name));
        chart.series.push(s.with_color(k));
    }
    chart.hlines = vec![0.0, TARGET_ZETA];
    chart
}

/// The two-bogie section at `speeds` (the design's and its curves').
pub(super) fn two_bogie_section(speeds: &[f64]) -> Result<Section, AppError> {
    let case = Case::from_toml_str(TWO_BOGIE_CASE_TOML, "two-row-vehicle-bogies")?;
    let model = Maglev::from_case(&case);
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let (design, curves) = designed_curves(&model, speeds, range, "two-bogie damper design")?;
    let c = design.damper_n_s_m;
    let names = model.vehicle.mode_names();
    let (binding, at) = (
        design.binding_mode.as_deref().unwrap_or("-"),
        design.binding_speed_m_s.unwrap_or(f64::NAN),
    );
    let command = format!(
        "maglev-damping design-damper cases/two-row-vehicle-bogies.toml --target-zeta {TARGET_ZETA} --speeds {}",
        range_text(speeds)
    );
    let mut s = Section::default();
    s.figure(
        "two_bogie_least",
        least_figure(&curves),
        &format!("The two-row vehicle on two 2000 kg bogies (one per magnet row) under an 8000 kg car body on four air springs: the least damping factor over its seven modes against speed without a secondary damper, with the smallest vertical damper giving every mode ζ ≥ {TARGET_ZETA} ({c:.0} N s/m per element, binding {binding} at {at} m/s) and with 95 % of it."),
        &command,
    );
    s.figure(
        "two_bogie_modes",
        modes_figure(&curves[1].2, &names, c),
        "Every mode of the two-bogie vehicle at the designed rate: the bogies heaving and pitching alike (bogie1+2, joined by the body's bounce and pitch) or against each other (bogie1-2, joined by the body's roll).",
        &command,
    );
    s.tables
        .push(("two_bogies.csv", curve_table(&curves, &names)));
    let (without, with, below) = (
        least(&curves[0].2),
        least(&curves[1].2),
        least(&curves[2].2),
    );
    s.row(
        &format!("two bogies under a car body: smallest vertical damper for every mode ζ ≥ {TARGET_ZETA}"),
        "- (the report's vehicle is one rigid body)",
        format!("{c:.0} N s/m per element (4 elements), binding {binding} at {at} m/s"),
        format!("least ζ {without:.4} without it, {with:.5} at the rate, {below:.5} at 95 % of it"),
    );
    Ok(s)
}
