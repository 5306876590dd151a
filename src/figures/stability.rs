//! Figure 11 analogue: damping factor of the least-damped mode against speed.

use crate::report::{LineChart, Series, SeriesKind};
use crate::stability::curve::StabilityPoint;

/// `(speed, ζ)` of the least-damped mode; speeds without a result give NaN (a gap in the line).
pub fn zeta_points(points: &[StabilityPoint]) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|p| (p.speed_m_s, p.least_damped().map_or(f64::NAN, |m| m.zeta)))
        .collect()
}

/// ζ against speed for several labelled curves, plus optional marker series (e.g. time-domain
/// fits), with the ζ = 0 line.
pub fn damping_figure(
    title: &str,
    curves: &[(String, &[StabilityPoint])],
    markers: &[(String, Vec<(f64, f64)>)],
) -> LineChart {
    let mut chart = LineChart::new(title, "speed v (m/s)", "damping factor ζ (-)");
    for (label, pts) in curves {
        chart
            .series
            .push(Series::line(label.clone(), zeta_points(pts)));
    }
    for (k, (label, pts)) in markers.iter().enumerate() {
        chart.series.push(
            Series::new(label.clone(), pts.clone(), SeriesKind::Markers)
                .with_color(curves.len() + k),
        );
    }
    chart.hlines = vec![0.0];
    chart
}
