//! Figure 6 analogue: time-averaged lift and drag against speed, lift/drag, and ripple.

use crate::report::{LineChart, Series, Stacked};
use crate::steady::ForceRow;

/// Lift and drag (kN) and lift/drag against speed, stacked.
pub fn forces_figure(rows: &[ForceRow], case_name: &str) -> Stacked {
    let gap = rows.first().map_or(f64::NAN, |r| r.gap_m);
    let pts =
        |f: fn(&ForceRow) -> f64| rows.iter().map(|r| (r.speed_m_s, f(r))).collect::<Vec<_>>();
    let mut forces = LineChart::new("", "speed v (m/s)", "force (kN)");
    forces
        .series
        .push(Series::line("lift", pts(|r| r.lift_n / 1e3)));
    forces
        .series
        .push(Series::line("drag", pts(|r| r.drag_n / 1e3)));
    let mut ratio = LineChart::new("", "speed v (m/s)", "lift / drag (-)");
    ratio
        .series
        .push(Series::line("lift/drag", pts(|r| r.lift_to_drag)).with_color(2));
    Stacked {
        title: format!(
            "Time-averaged magnetic force, {case_name}, gap {:.0} mm",
            gap * 1e3
        ),
        panels: vec![forces, ratio],
    }
}

/// Lift and drag ripple (peak-to-peak / mean, first harmonic / mean) against speed.
pub fn ripple_figure(rows: &[ForceRow], case_name: &str) -> LineChart {
    let pts = |f: &dyn Fn(&ForceRow) -> f64| {
        rows.iter()
            .map(|r| (r.speed_m_s, 100.0 * f(r)))
            .collect::<Vec<_>>()
    };
    let first = |h: &[f64]| h.first().copied().unwrap_or(f64::NAN);
    let mut chart = LineChart::new(
        format!("Force ripple over one coil period, {case_name}"),
        "speed v (m/s)",
        "ripple (% of mean)",
    );
    chart.series.push(Series::line(
        "lift, peak-to-peak",
        pts(&|r| r.lift_ripple_pp),
    ));
    chart.series.push(Series::line(
        "drag, peak-to-peak",
        pts(&|r| r.drag_ripple_pp),
    ));
    chart.series.push(Series::line(
        "lift, 1st harmonic",
        pts(&|r| first(&r.lift_harmonics)),
    ));
    chart.series.push(Series::line(
        "drag, 1st harmonic",
        pts(&|r| first(&r.drag_harmonics)),
    ));
    chart
}
