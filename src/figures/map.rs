//! Stability maps: ζ of the least-damped mode over speed × the first varied field (heat map
//! with the ζ = 0 contour and the root-found critical speeds), and a cut at one field value.
//!
//! With more than one varied field, one heat map is drawn per combination of the other fields
//! (`others`: their value indices), and the cut has one line per such combination. Points
//! without a damping factor are NaN: grey hatched cells, gaps in the cut's lines.

use crate::report::{Heatmap, LineChart, Series, SeriesKind};
use crate::sweep::{CriticalSpeed, GridSpec, PointRow};

/// Palette index of the critical-speed overlay (bluish green: distinct from the black contour
/// and from both ends of the diverging colour map).
const CRITICAL_COLOR: usize = 2;

/// Combination index of first-axis value `i` with the other axes at `others`.
fn combo(spec: &GridSpec, i: usize, others: &[usize]) -> usize {
    let mut idx = vec![i];
    idx.extend_from_slice(others);
    spec.combo_of(&idx)
}

/// Unit of a case field from the suffix of its dotted path (the case-file convention: keys
/// carry their unit), `-` for counts and flags.
pub fn field_unit(field: &str) -> &'static str {
    const SUFFIXES: [(&str, &str); 10] = [
        ("_n_s_m", "N s/m"),
        ("_m_s2", "m/s²"),
        ("_m_s", "m/s"),
        ("_s_m", "S/m"),
        ("_kg_m2", "kg m²"),
        ("_kg", "kg"),
        ("_a", "A"),
        ("_m", "m"),
        ("_s", "s"),
        ("_hz", "Hz"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| field.ends_with(s))
        .map_or("-", |(_, u)| u)
}

/// Axis label of a varied case field: its dotted path and unit.
pub fn field_label(field: &str) -> String {
    format!("{field} ({})", field_unit(field))
}

/// `field = value` for the other axes at `others`, joined by commas (empty for one axis).
pub fn others_label(spec: &GridSpec, others: &[usize]) -> String {
    let parts: Vec<String> = spec.vary[1..]
        .iter()
        .zip(others)
        .map(|(a, &i)| format!("{} = {}", a.field, a.values[i]))
        .collect();
    parts.join(", ")
}

/// Every combination of value indices of the axes after the first (one empty list for one axis).
pub fn other_combinations(spec: &GridSpec) -> Vec<Vec<usize>> {
    spec.vary[1..].iter().fold(vec![Vec::new()], |acc, axis| {
        acc.iter()
            .flat_map(|head| (0..axis.values.len()).map(move |i| [head.clone(), vec![i]].concat()))
            .collect()
    })
}

/// ζ as `z[first-axis index][speed index]` with the other axes at `others` (NaN: no result).
pub fn zeta_grid(spec: &GridSpec, rows: &[PointRow], others: &[usize]) -> Vec<Vec<f64>> {
    let nv = spec.speeds_m_s.len();
    (0..spec.vary[0].values.len())
        .map(|i| {
            let c = combo(spec, i, others);
            rows[c * nv..(c + 1) * nv]
                .iter()
                .map(PointRow::zeta_or_nan)
                .collect()
        })
        .collect()
}

/// The critical-speed curves over (speed, first field): one polyline per crossing branch.
fn critical_series(spec: &GridSpec, critical: &[CriticalSpeed], others: &[usize]) -> Vec<Series> {
    let n = spec.vary[0].values.len();
    let mine: Vec<&CriticalSpeed> = critical
        .iter()
        .filter(|c| (0..n).any(|i| combo(spec, i, others) == c.combo))
        .collect();
    let branches = mine.iter().map(|c| c.branch + 1).max().unwrap_or(0);
    (0..branches)
        .map(|b| {
            let pts = mine
                .iter()
                .filter(|c| c.branch == b)
                .map(|c| (c.speed_m_s, c.values[0]))
                .collect();
            let name = if b == 0 {
                "critical speed (root-found)"
            } else {
                ""
            };
            // Markers only, so that the ζ = 0 contour they lie on stays visible between them.
            Series::new(name, pts, SeriesKind::Markers).with_color(CRITICAL_COLOR)
        })
        .collect()
}

/// The ζ heat map over speed × first field, other axes at `others`.
pub fn zeta_map(
    spec: &GridSpec,
    rows: &[PointRow],
    critical: &[CriticalSpeed],
    others: &[usize],
) -> Heatmap {
    let rest = others_label(spec, others);
    let sep = if rest.is_empty() { "" } else { ", " };
    Heatmap {
        title: format!(
            "Damping factor of the least-damped mode, {} ({:?}){sep}{rest}",
            spec.case.name, spec.method
        ),
        x_label: "speed v (m/s)".into(),
        y_label: field_label(&spec.vary[0].field),
        colorbar_label: "ζ (-)".into(),
        x: spec.speeds_m_s.clone(),
        y: spec.vary[0].values.clone(),
        z: zeta_grid(spec, rows, others),
        contour_level: Some(0.0),
        contour_label: "ζ = 0 (grid interpolation)".into(),
        overlays: critical_series(spec, critical, others),
    }
}

/// ζ against speed at first-axis value index `cut`, one line per combination of the other
/// axes, with the critical speeds there as markers on ζ = 0.
pub fn zeta_cut(
    spec: &GridSpec,
    rows: &[PointRow],
    critical: &[CriticalSpeed],
    cut: usize,
) -> LineChart {
    let axis = &spec.vary[0];
    let title = format!(
        "Damping factor against speed, {} ({:?}), {} = {}",
        spec.case.name, spec.method, axis.field, axis.values[cut]
    );
    let mut chart = LineChart::new(title, "speed v (m/s)", "damping factor ζ (-)");
    let mut roots = Vec::new();
    for others in other_combinations(spec) {
        let zeta = &zeta_grid(spec, rows, &others)[cut];
        let label = others_label(spec, &others);
        let name = if label.is_empty() {
            "least-damped mode".to_string()
        } else {
            label
        };
        chart.series.push(Series::new(
            name,
            spec.speeds_m_s
                .iter()
                .copied()
                .zip(zeta.iter().copied())
                .collect(),
            SeriesKind::LineMarkers,
        ));
        let c = combo(spec, cut, &others);
        roots.extend(
            critical
                .iter()
                .filter(|r| r.combo == c)
                .map(|r| (r.speed_m_s, 0.0)),
        );
    }
    if !roots.is_empty() {
        chart
            .series
            .push(Series::markers("critical speed", roots).with_color(6));
    }
    chart.hlines = vec![0.0];
    chart
}

/// Index of the first-axis value for the cut: the value nearest `wanted` (ties to the lower).
pub fn cut_index(spec: &GridSpec, wanted: f64) -> usize {
    let values = &spec.vary[0].values;
    (0..values.len())
        .min_by(|&a, &b| {
            (values[a] - wanted)
                .abs()
                .total_cmp(&(values[b] - wanted).abs())
        })
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_labels_carry_the_unit_of_the_key_suffix() {
        assert_eq!(
            field_label("magnets.pole_pitch_m"),
            "magnets.pole_pitch_m (m)"
        );
        assert_eq!(field_unit("guideway.conductivity_s_m"), "S/m");
        assert_eq!(field_unit("vehicle.added_damping_n_s_m"), "N s/m");
        assert_eq!(field_unit("vehicle.gravity_m_s2"), "m/s²");
        assert_eq!(field_unit("vehicle.mass_kg"), "kg");
        assert_eq!(field_unit("magnets.mmf_a"), "A");
        assert_eq!(field_unit("magnets.count"), "-");
    }
}
