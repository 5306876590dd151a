//! Stability maps: ζ of the least-damped mode over speed × the first varied field (heat map
//! with the ζ = 0 contour and the root-found critical speeds), and a cut at one field value.
//!
//! With more than one varied field, one heat map is drawn per combination of the other fields
//! (`others`: their value indices), and the cut has one line per such combination. Points
//! without a damping factor are NaN: grey hatched cells, gaps in the cut's lines. Points whose
//! least-damped mode is a parametric resonance, and points flagged (an ambiguous mode, or the
//! routes of a map by both routes differing), are marked on the heat map.

use crate::report::{Heatmap, LineChart, Series, SeriesKind};
use crate::sweep::{CriticalSpeed, GridSpec, PointRow};

/// Palette index of the critical-speed overlay (bluish green: distinct from the black contour
/// and from both ends of the diverging colour map).
const CRITICAL_COLOR: usize = 2;
/// Palette index of the parametric-resonance markers (yellow: they lie at low speed, on the
/// red, well-damped end of the colour map, where yellow stands out).
pub const PARAMETRIC_COLOR: usize = 7;
/// Palette index of the flagged-point markers (black: on both ends of the colour map).
pub const FLAGGED_COLOR: usize = 6;

/// How a point is marked on a heat map, the most serious first: flagged (an ambiguous mode or
/// routes that differ: the reason is in the row's `note`), then parametric resonance (the
/// least-damped mode's pair has split at `jΩ/2`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointMark {
    /// Ambiguous, or the routes differ.
    Flagged,
    /// A parametric resonance or instability, not flagged.
    Parametric,
}

impl PointMark {
    /// The mark of `row`, if any.
    pub fn of(row: &PointRow) -> Option<PointMark> {
        if row.ambiguous == Some(true) || row.routes_differ == Some(true) {
            Some(PointMark::Flagged)
        } else if row.outcome.is_parametric() {
            Some(PointMark::Parametric)
        } else {
            None
        }
    }
}

/// Marker series of the flagged and the parametric-resonance points of `rows` (each point in
/// one series, [`PointMark`]) at (speed, `y(row)`); empty series are left out.
pub fn mark_series(rows: &[&PointRow], y: impl Fn(&PointRow) -> f64) -> Vec<Series> {
    [
        (PointMark::Parametric, "parametric", PARAMETRIC_COLOR),
        (PointMark::Flagged, "flagged", FLAGGED_COLOR),
    ]
    .into_iter()
    .filter_map(|(mark, name, color)| {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| PointMark::of(r) == Some(mark))
            .map(|r| (r.speed_m_s, y(r)))
            .collect();
        (!pts.is_empty()).then(|| Series::markers(name, pts).with_color(color))
    })
    .collect()
}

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

/// The rows of the heat map with the other axes at `others`.
fn map_rows<'a>(spec: &GridSpec, rows: &'a [PointRow], others: &[usize]) -> Vec<&'a PointRow> {
    let nv = spec.speeds_m_s.len();
    (0..spec.vary[0].values.len())
        .flat_map(|i| {
            let c = combo(spec, i, others);
            rows[c * nv..(c + 1) * nv].iter()
        })
        .collect()
}

/// `mode`, or `mode of z`, `mode of z, pitch` when the map's ζ is over some coordinates only.
fn modes_label(spec: &GridSpec) -> String {
    if spec.modes.is_empty() {
        "mode".into()
    } else {
        format!("mode of {}", spec.modes.join(", "))
    }
}

/// The ζ heat map over speed × first field, other axes at `others`, with the flagged and
/// parametric-resonance points marked ([`mark_series`]).
pub fn zeta_map(
    spec: &GridSpec,
    rows: &[PointRow],
    critical: &[CriticalSpeed],
    others: &[usize],
) -> Heatmap {
    let rest = others_label(spec, others);
    let sep = if rest.is_empty() { "" } else { ", " };
    let mut overlays = critical_series(spec, critical, others);
    overlays.extend(mark_series(&map_rows(spec, rows, others), |r| r.values[0]));
    Heatmap {
        title: format!(
            "Damping factor of the least-damped {}, {} ({}){sep}{rest}",
            modes_label(spec),
            spec.case.name,
            spec.method.label()
        ),
        x_label: "speed v (m/s)".into(),
        y_label: field_label(&spec.vary[0].field),
        colorbar_label: "ζ (-)".into(),
        x: spec.speeds_m_s.clone(),
        y: spec.vary[0].values.clone(),
        z: zeta_grid(spec, rows, others),
        contour_level: Some(0.0),
        contour_label: "ζ = 0 (grid interpolation)".into(),
        overlays,
    }
}

/// Palette indices of the lines heave frequency = `jΩ/2`, `j = 1, 2` (blue, sky blue: both
/// stand out on the red, well-damped end of the colour map where the tongues lie).
const RESONANCE_COLORS: [usize; 2] = [0, 5];

/// Largest ζ the colours of [`resonance_map`] show (the heave modes off the tongues stay below
/// 0.25 at 1-20 m/s; overdamped points have ζ = 1).
pub const RESONANCE_ZETA_CLIP: f64 = 0.3;

/// Where the least-damped mode's frequency `f` equals `j Ω/2 = j v / (2p)` along the speed axis
/// of each first-axis value `i` (coil pitch `pitches[i]`; one varied field): scanning down from
/// the highest speed (where `f < jΩ/2`), the first grid speed where `g = f - j v / (2p)` is no
/// longer negative, interpolated linearly with the speed before it (inside a tongue the
/// frequency is exactly `jΩ/2`, `g = 0`: the line then runs along the tongue's upper edge).
/// Points without modes are skipped; a value without a crossing gives NaN (a gap in the line).
/// Returns (speed, first-axis value) per value.
pub fn resonance_line(
    spec: &GridSpec,
    rows: &[PointRow],
    pitches: &[f64],
    j: u32,
) -> Vec<(f64, f64)> {
    let nv = spec.speeds_m_s.len();
    spec.vary[0]
        .values
        .iter()
        .zip(pitches)
        .enumerate()
        .map(|(i, (&y, &p))| {
            let g: Vec<(f64, f64)> = rows[i * nv..(i + 1) * nv]
                .iter()
                .filter_map(|r| {
                    let f = r.frequency_hz?;
                    Some((r.speed_m_s, f - f64::from(j) * r.speed_m_s / (2.0 * p)))
                })
                .collect();
            let crossing = g.windows(2).rev().find_map(|w| {
                let ((v0, g0), (v1, g1)) = (w[0], w[1]);
                (g1 < 0.0 && g0 >= 0.0).then(|| v1 - g1 * (v1 - v0) / (g1 - g0))
            });
            (crossing.unwrap_or(f64::NAN), y)
        })
        .collect()
}

/// The ζ heat map of a map over speed × one field that moves the coil pitch (`pitches[i]` at
/// first-axis value `i`): the ζ = 0 contour, the lines where the heave frequency equals `Ω/2`
/// and `Ω` ([`resonance_line`]), and the flagged and parametric-resonance points.
pub fn resonance_map(spec: &GridSpec, rows: &[PointRow], pitches: &[f64], title: &str) -> Heatmap {
    let mut overlays: Vec<Series> = [(1, "f = Ω/2"), (2, "f = Ω")]
        .into_iter()
        .zip(RESONANCE_COLORS)
        .map(|((j, name), color)| {
            Series::line(name, resonance_line(spec, rows, pitches, j)).with_color(color)
        })
        .collect();
    let all: Vec<&PointRow> = rows.iter().collect();
    overlays.extend(mark_series(&all, |r| r.values[0]));
    // Overdamped points (ζ = 1, flagged where they sit beside a tongue) would stretch the colour
    // scale over the whole map; the colours stop at RESONANCE_ZETA_CLIP (the tables keep ζ).
    let z = zeta_grid(spec, rows, &[])
        .into_iter()
        .map(|row| {
            row.into_iter()
                // NaN (no result) stays NaN: f64::min would return the clip.
                .map(|v| {
                    if v > RESONANCE_ZETA_CLIP {
                        RESONANCE_ZETA_CLIP
                    } else {
                        v
                    }
                })
                .collect()
        })
        .collect();
    Heatmap {
        title: title.into(),
        x_label: "speed v (m/s)".into(),
        y_label: field_label(&spec.vary[0].field),
        colorbar_label: format!("ζ (-), drawn at most {RESONANCE_ZETA_CLIP}"),
        x: spec.speeds_m_s.clone(),
        y: spec.vary[0].values.clone(),
        z,
        contour_level: Some(0.0),
        contour_label: "ζ = 0".into(),
        overlays,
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
        "Damping factor against speed, {} ({}), {} = {}",
        spec.case.name,
        spec.method.label(),
        axis.field,
        axis.values[cut]
    );
    let mut chart = LineChart::new(title, "speed v (m/s)", "damping factor ζ (-)");
    let mut roots = Vec::new();
    for others in other_combinations(spec) {
        let zeta = &zeta_grid(spec, rows, &others)[cut];
        let label = others_label(spec, &others);
        let name = if label.is_empty() {
            format!("least-damped {}", modes_label(spec))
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

    /// The line f = jΩ/2 = j v / (2p) of a heave frequency that falls linearly with speed,
    /// f = 4 - 0.1 v (Hz), on pitches 0.6 and 1.3 m: g = f - j v / (2p) is linear, so the
    /// interpolated crossing is exact, v = 4 / (0.1 + j / (2p)). A value whose frequency
    /// never meets the line (a row without modes) gives NaN; the highest crossing is taken.
    #[test]
    fn resonance_lines_cross_where_the_frequency_meets_j_half_omega() {
        use crate::case::Case;
        use crate::sweep::{Axis, OutcomeTag};
        let speeds: Vec<f64> = (2..=40).map(|k| k as f64 * 0.5).collect();
        let spec = GridSpec::new(
            Case::default_case(),
            crate::stability::curve::Method::Floquet,
            speeds.clone(),
            vec![Axis {
                field: "guideway.coil_length_m".into(),
                values: vec![0.5, 1.2, 1.3],
            }],
        )
        .unwrap();
        let pitches = [0.6, 1.3, 1.4];
        let mut rows = Vec::new();
        for (c, &y) in spec.vary[0].values.iter().enumerate() {
            for (i, &v) in speeds.iter().enumerate() {
                let mut f = 4.0 - 0.1 * v;
                if c == 1 && (v - 6.0).abs() < 0.3 {
                    f = v / (2.0 * pitches[1]); // a tongue point at exactly Ω/2
                }
                rows.push(PointRow {
                    index: c * speeds.len() + i,
                    speed_m_s: v,
                    values: vec![y],
                    gap_m: Some(0.1),
                    quasi_static_hz: Some(2.0),
                    mode: Some("z".into()),
                    zeta: Some(0.1),
                    frequency_hz: (c != 2).then_some(f),
                    exponent_re: Some(-1.0),
                    ambiguous: Some(false),
                    outcome: OutcomeTag::Modes,
                    zeta_hill: None,
                    route_difference: None,
                    routes_differ: None,
                    note: String::new(),
                    message: String::new(),
                });
            }
        }
        for j in [1_u32, 2] {
            let line = resonance_line(&spec, &rows, &pitches, j);
            let exact = |p: f64| 4.0 / (0.1 + f64::from(j) / (2.0 * p));
            assert!((line[0].0 - exact(0.6)).abs() < 1e-12, "{j}: {line:?}");
            assert_eq!(line[0].1, 0.5);
            assert!(line[2].0.is_nan(), "no modes, no crossing");
            // Below the crossing: the tongue point at 6 m/s on the 1.3 m pitch (f = Ω/2
            // exactly) does not move the highest crossing.
            assert!((line[1].0 - exact(1.3)).abs() < 1e-12, "{line:?}");
        }
        // The figure clips ζ above RESONANCE_ZETA_CLIP and keeps a missing result missing.
        rows[0].zeta = Some(1.0);
        rows[1].zeta = None;
        let map = resonance_map(&spec, &rows, &pitches, "t");
        assert_eq!(map.z[0][0], RESONANCE_ZETA_CLIP);
        assert!(map.z[0][1].is_nan());
        assert_eq!(map.z[0][2], 0.1);
    }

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
