//! Every mode's damping factor against speed (six-degree-of-freedom vehicles): one line per
//! free degree of freedom; statically unstable modes (ζ = -1) are listed in the legend instead
//! of squashing the ζ axis.

use crate::report::{LineChart, Series};
use crate::stability::curve::{Outcome, StabilityPoint};

/// `(speed, ζ)` of the mode attributed to `dof` (NaN where it is missing, statically unstable or
/// the point has no modes), and the speeds where it is statically unstable.
pub fn mode_points(points: &[StabilityPoint], dof: &str) -> (Vec<(f64, f64)>, Vec<f64>) {
    let mut line = Vec::with_capacity(points.len());
    let mut unstable = Vec::new();
    for p in points {
        let m = match &p.outcome {
            Outcome::Modes { modes } => modes.iter().find(|m| m.dof == dof),
            _ => None,
        };
        match m {
            Some(m) if m.static_instability => {
                unstable.push(p.speed_m_s);
                line.push((p.speed_m_s, f64::NAN));
            }
            Some(m) => line.push((p.speed_m_s, m.zeta)),
            None => line.push((p.speed_m_s, f64::NAN)),
        }
    }
    (line, unstable)
}

/// ζ of every free dof's mode against speed, with the ζ = 0 line; `dofs` in legend order.
pub fn modes_figure(title: &str, points: &[StabilityPoint], dofs: &[String]) -> LineChart {
    let mut chart = LineChart::new(title, "speed v (m/s)", "damping factor ζ (-)");
    for dof in dofs {
        let (line, unstable) = mode_points(points, dof);
        let label = match (unstable.first(), unstable.last()) {
            (Some(a), Some(b)) if unstable.len() == points.len() => {
                format!("{dof}: statically unstable at every speed ({a}-{b} m/s)")
            }
            (Some(_), Some(_)) => {
                format!("{dof} (statically unstable at {} speeds)", unstable.len())
            }
            _ => dof.clone(),
        };
        chart.series.push(Series::line(label, line));
    }
    chart.hlines = vec![0.0];
    chart
}
