//! Design-optimisation figures: the ripple landscape with the optimiser's paths, and the lift and
//! drag waveforms over one coil period of several designs.

use crate::optimize::{GridResult, Problem, Run};
use crate::report::{marching_squares, Heatmap, LineChart, Series, SeriesKind, Stacked};
use crate::steady::SteadyState;

/// The landscape: a heat map over two design fields, or a line over one.
#[derive(Debug, Clone, PartialEq)]
pub enum Landscape {
    /// Two fields vary on the grid.
    Map(Heatmap),
    /// One field varies.
    Line(LineChart),
}

impl Landscape {
    /// Writes `stem.svg` and `stem.png`.
    pub fn write(
        &self,
        stem: &std::path::Path,
    ) -> Result<Vec<std::path::PathBuf>, crate::report::PlotError> {
        match self {
            Landscape::Map(h) => h.write(stem),
            Landscape::Line(l) => l.write(stem),
        }
    }
}

/// Palette colours of the optimiser's paths: those that stand out on the colour map.
const PATH_COLORS: [usize; 6] = [1, 5, 2, 3, 4, 0];

/// Axis label of design field `k`.
fn field_label(problem: &Problem, k: usize) -> String {
    super::map::field_label(&problem.fields[k].name)
}

/// Polylines joined into one series, separated by NaN points (which break the line).
fn joined(lines: Vec<Vec<(f64, f64)>>) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for l in lines {
        if !out.is_empty() {
            out.push((f64::NAN, f64::NAN));
        }
        out.extend(l);
    }
    out
}

/// The objective (%) on `grid`, the feasibility boundary (min constraint = 0) and each run's
/// accepted path projected on the grid's fields; the best end point as a marker.
pub fn landscape_figure(
    problem: &Problem,
    grid: &GridResult,
    runs: &[Run],
    best: Option<&[f64]>,
    title: &str,
) -> Landscape {
    let (kx, ky) = (grid.x_field, grid.y_field);
    let project = |x: &[f64]| (x[kx], ky.map_or(f64::NAN, |k| x[k]));
    let mut overlays = Vec::new();
    for (i, run) in runs.iter().enumerate() {
        let path: Vec<(f64, f64)> = run.path().iter().map(|x| project(x)).collect();
        let name = if i == 0 {
            "SCP paths (one colour per start)"
        } else {
            ""
        };
        overlays.push(
            Series::new(name, path, SeriesKind::LineMarkers)
                .with_color(PATH_COLORS[i % PATH_COLORS.len()]),
        );
    }
    let best_pt: Vec<(f64, f64)> = best.map(project).into_iter().collect();
    let Some(ky) = ky else {
        return Landscape::Line(landscape_line(problem, grid, runs, title));
    };
    let boundary = joined(marching_squares(
        &grid.x,
        &grid.y,
        &grid.min_constraint,
        0.0,
    ));
    // A sparse stipple (about 10 dots per axis) marks the infeasible side without hiding the map.
    let stride = grid.x.len().max(grid.y.len()).div_ceil(10);
    let infeasible: Vec<(f64, f64)> = (0..grid.y.len())
        .step_by(stride)
        .flat_map(|iy| (0..grid.x.len()).step_by(stride).map(move |ix| (iy, ix)))
        // NaN (invalid design) counts as infeasible.
        .filter(|&(iy, ix)| {
            grid.min_constraint[iy][ix].is_nan() || grid.min_constraint[iy][ix] < 0.0
        })
        .map(|(iy, ix)| (grid.x[ix], grid.y[iy]))
        .collect();
    let mut marks = vec![Series::markers("infeasible", infeasible).with_color(6)];
    if !boundary.is_empty() {
        marks.push(Series::line("feasibility boundary", boundary).with_color(6));
    }
    overlays.splice(0..0, marks);
    if !best_pt.is_empty() {
        overlays.push(Series::new("optimum", best_pt, SeriesKind::Markers).with_color(7));
    }
    Landscape::Map(Heatmap {
        title: title.to_string(),
        x_label: field_label(problem, kx),
        y_label: field_label(problem, ky),
        colorbar_label: "ripple objective (% of mean)".into(),
        x: grid.x.clone(),
        y: grid.y.clone(),
        z: grid
            .objective
            .iter()
            .map(|r| r.iter().map(|z| 100.0 * z).collect())
            .collect(),
        overlays,
        ..Default::default()
    })
}

/// The landscape of one design field: the grid's objective against it, with each run's path
/// on the curve.
fn landscape_line(problem: &Problem, grid: &GridResult, runs: &[Run], title: &str) -> LineChart {
    let kx = grid.x_field;
    let row = |z: &[Vec<f64>]| {
        grid.x
            .iter()
            .zip(&z[0])
            .map(|(x, z)| (*x, 100.0 * z))
            .collect::<Vec<_>>()
    };
    let mut chart = LineChart::new(
        title,
        field_label(problem, kx),
        "ripple objective (% of mean)",
    );
    chart
        .series
        .push(Series::line("grid", row(&grid.objective)));
    for (i, run) in runs.iter().enumerate() {
        // Each iterate at its own objective (not on the grid's interpolant, which a coarse
        // grid puts above a narrow minimum).
        let path = run
            .path_objectives()
            .iter()
            .map(|(x, f)| (x[kx], 100.0 * f))
            .collect();
        chart
            .series
            .push(Series::new(format!("run {i}"), path, SeriesKind::LineMarkers).with_color(1 + i));
    }
    chart
}

/// `(t / T, F / 1000)` over one period, closed at `t / T = 1`.
fn waveform(s: &SteadyState, f: &[f64]) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = s
        .times
        .iter()
        .zip(f)
        .map(|(t, f)| (t / s.period, f / 1e3))
        .collect();
    if let Some(&first) = f.first() {
        pts.push((1.0, first / 1e3));
    }
    pts
}

/// Lift and drag (kN) over one coil period (t / T) of labelled steady states, stacked.
pub fn waveform_figure(title: &str, states: &[(String, &SteadyState)]) -> Stacked {
    let mut lift = LineChart::new("", "time over one coil period t / T (-)", "lift (kN)");
    let mut drag = LineChart::new("", "time over one coil period t / T (-)", "drag (kN)");
    for (label, s) in states {
        let pp = |r: &crate::steady::Ripple| 100.0 * r.peak_to_peak_over_mean;
        lift.series.push(Series::line(
            format!("{label}: {:.1} % p-p", pp(&s.lift_ripple)),
            waveform(s, &s.lift),
        ));
        drag.series.push(Series::line(
            format!("{label}: {:.1} % p-p", pp(&s.drag_ripple)),
            waveform(s, &s.drag),
        ));
    }
    lift.x_range = Some((0.0, 1.0));
    Stacked {
        title: title.to_string(),
        panels: vec![lift, drag],
    }
}
