//! Mutual inductance of close conductors: the filament formula averaged over the square
//! cross-sections of both conductors.
//!
//! A point of a conductor's section (side `a`) is the offset `(u, w) ∈ [-a/2, a/2]²`: `w` along
//! the loop's normal `n̂`, `u` in the loop's plane, outwards. With uniform current density
//! over the section, two models of the thick loop ([`SectionModel`]):
//! - **bars** (partial inductances, the model of [`crate::inductance::rect_self_inductance`]):
//!   each side is a straight bar of centre-line length along its segment, its section point
//!   the segment moved by `u ê + w n̂` (`ê = d̂ × n̂` the side's outward in-plane direction);
//!   current continuity at the corners is not modelled. Each side pair is averaged on its own:
//!   $$ \bar M = \sum_{i,j}\big\langle M_{ij}(u_1, w_1; u_2, w_2)\big\rangle ; $$
//!   the loop's dipole moment is that of the centre line, and far apart
//!   `M̄ / M − 1 ≈ 2 (a/D)²` (today's coils: 1.2e-3 at the sixth neighbour, D = 3.6 m).
//! - **frame** (a uniform-current frame): the section point `(u, w)` is the whole rectangle of
//!   sides `l + 2u`, `w + 2u` moved by `w n̂`; the average of the loop-loop filament mutual over
//!   both sections. Its mean enclosed area is `lw + a²/3`, so far apart
//!   `M̄ / M → (1 + a²/3l₁w₁)(1 + a²/3l₂w₂)` (today's coils: 1.0215), not 1, the rest
//!   falling like `(a/D)²/2`.
//!
//! The four-fold mean `⟨·⟩ = a₁⁻² a₂⁻² ∫∫∫∫ du₁ dw₁ du₂ dw₂` is a tensor Gauss-Legendre rule of
//! `n` points on `p` equal panels per coordinate. Its nearest singularity is the touching of
//! the conductors: for a clear gap `g` and panels of width `a/p` it lies at `x = 1 + 2g p / a`
//! on a panel's `[-1, 1]`, the error falls like `ρ^{-2n}`, `ρ = x + √(x² − 1)`, and the rule is
//! chosen per loop pair as the cheapest `(n, p)` with `ρ^{-2n} ≤ tolerance` (`p ≤ 4`,
//! `n ≤ 24`): far pairs take 2-4 points, today's nearest flat neighbours (g = 1.06 cm, a = 8.94
//! cm) one panel of 18 points (the achieved error is within ~20x of the target: 1.4e-9 for
//! 1e-10, measured against a 1e-13 rule). Conductors that touch or overlap (`g ≤ 0`) give `NaN`.
//!
//! Today's flat coils (0.5 m square, 0.1 m between centre lines, 80 cm² square conductor): the
//! nearest-neighbour mutual is −60.254 nH at the centre lines, −61.763 nH as bars, −61.932 nH
//! as frames (the "−61.9 nH").

use super::loops::PlaneLoop;
use crate::geometry::Segment;
use crate::inductance::{mutual_loops, mutual_segments};
use crate::quadrature::gauss_legendre;
use nalgebra::Vector3;

/// How the conductor's section is spread (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SectionModel {
    /// Straight bars of centre-line length, side pair by side pair (far field: the filament).
    Bars,
    /// Nested rectangles of a uniform-current frame (far field: the mean-area loop).
    Frame,
}

/// Options of the section average.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CloseConductors {
    /// The section model.
    pub model: SectionModel,
    /// Target relative quadrature error of each loop pair (module docs).
    pub tolerance: f64,
}

impl Default for CloseConductors {
    /// Bars (consistent with the GMD self inductance and the centre-line far field), 1e-10.
    fn default() -> CloseConductors {
        CloseConductors {
            model: SectionModel::Bars,
            tolerance: 1e-10,
        }
    }
}

/// The cheapest `(points, panels)` for a clear gap `gap` between sections of side `side`.
fn rule_size(gap: f64, side: f64, tolerance: f64) -> (usize, usize) {
    let mut best = (24, 4);
    for panels in 1..=4 {
        let x = 1.0 + 2.0 * gap * panels as f64 / side;
        let rho = x + (x * x - 1.0).sqrt();
        let n = ((1.0 / tolerance).ln() / (2.0 * rho.ln())).ceil().max(2.0) as usize;
        if n <= 24 && n * panels < best.0 * best.1 {
            best = (n, panels);
        }
    }
    best
}

/// Nodes and weights of the averaging rule on `[-1/2, 1/2]`, weights summing to 1.
fn unit_rule(points: usize, panels: usize) -> Vec<(f64, f64)> {
    let (x, w) = gauss_legendre(points);
    let h = 1.0 / panels as f64;
    let mut out = Vec::with_capacity(points * panels);
    for p in 0..panels {
        let mid = -0.5 + (p as f64 + 0.5) * h;
        for (xi, wi) in x.iter().zip(&w) {
            out.push((mid + 0.5 * h * xi, 0.5 * h * wi));
        }
    }
    out
}

/// Product rule over a section: `((u, w), weight)`, weights summing to 1.
fn section_rule(rule: &[(f64, f64)]) -> Vec<((f64, f64), f64)> {
    let mut out = Vec::with_capacity(rule.len() * rule.len());
    for &(u, wu) in rule {
        for &(w, ww) in rule {
            out.push(((u, w), wu * ww));
        }
    }
    out
}

/// Mutual inductance (H) of the loops `a` and `b` (positive circulations) with square conductor
/// sections of sides `side_a` and `side_b` (m), averaged over both sections (module docs).
pub fn section_averaged_mutual(
    a: &PlaneLoop,
    side_a: f64,
    b: &PlaneLoop,
    side_b: f64,
    opts: &CloseConductors,
) -> f64 {
    let gap = centre_line_distance(a, b) - 0.5 * (side_a + side_b);
    if gap.is_nan() || gap <= 0.0 {
        return f64::NAN;
    }
    let (points, panels) = rule_size(gap, side_a.max(side_b), opts.tolerance);
    let rule = section_rule(&unit_rule(points, panels));
    match opts.model {
        SectionModel::Bars => bars(a, side_a, b, side_b, &rule),
        SectionModel::Frame => frames(a, side_a, b, side_b, &rule),
    }
}

fn bars(a: &PlaneLoop, side_a: f64, b: &PlaneLoop, side_b: f64, rule: &[((f64, f64), f64)]) -> f64 {
    let offsets = |s: &Segment, n: &Vector3<f64>, side: f64| -> Vec<(Vector3<f64>, f64)> {
        let e = s.direction().cross(n);
        rule.iter()
            .map(|&((u, w), wt)| (side * (u * e + w * n), wt))
            .collect()
    };
    let (na, nb) = (a.normal(), b.normal());
    let mut total = 0.0;
    for sa in a.segments() {
        let oa = offsets(&sa, &na, side_a);
        for sb in b.segments() {
            if (sa.b - sa.a).dot(&(sb.b - sb.a)) == 0.0 {
                continue;
            }
            let ob = offsets(&sb, &nb, side_b);
            let mut pair = 0.0;
            for (da, wa) in &oa {
                let s1 = Segment::new(sa.a + da, sa.b + da);
                let inner: f64 = ob
                    .iter()
                    .map(|(db, wb)| wb * mutual_segments(&s1, &Segment::new(sb.a + db, sb.b + db)))
                    .sum();
                pair += wa * inner;
            }
            total += pair;
        }
    }
    total
}

fn frames(
    a: &PlaneLoop,
    side_a: f64,
    b: &PlaneLoop,
    side_b: f64,
    rule: &[((f64, f64), f64)],
) -> f64 {
    let nested = |l: &PlaneLoop, side: f64, u: f64, w: f64| {
        let mut f = l.translated(side * w * l.normal());
        f.length_x += 2.0 * side * u;
        f.width += 2.0 * side * u;
        f.segments()
    };
    let sb: Vec<([Segment; 4], f64)> = rule
        .iter()
        .map(|&((u, w), wt)| (nested(b, side_b, u, w), wt))
        .collect();
    rule.iter()
        .map(|&((u, w), wa)| {
            let fa = nested(a, side_a, u, w);
            wa * sb
                .iter()
                .map(|(fb, wb)| wb * mutual_loops(&fa, fb))
                .sum::<f64>()
        })
        .sum()
}

/// Smallest distance between the centre lines of two loops' sides (m).
pub fn centre_line_distance(a: &PlaneLoop, b: &PlaneLoop) -> f64 {
    let mut best = f64::INFINITY;
    for sa in a.segments() {
        for sb in b.segments() {
            best = best.min(segment_distance(&sa, &sb));
        }
    }
    best
}

/// Distance between two segments (m): the closest points of the two lines, clamped to the
/// segments (Ericson, *Real-Time Collision Detection*, 5.1.9).
fn segment_distance(p: &Segment, q: &Segment) -> f64 {
    let (d1, d2, r) = (p.b - p.a, q.b - q.a, p.a - q.a);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (b, c) = (d1.dot(&d2), d1.dot(&r));
    let clamp = |t: f64| t.clamp(0.0, 1.0);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-14 * a * e {
        clamp((b * f - c * e) / denom)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = clamp(-c / a);
    } else if t > 1.0 {
        t = 1.0;
        s = clamp((b - c) / a);
    }
    ((p.a + s * d1) - (q.a + t * d2)).norm()
}

#[cfg(test)]
mod tests {
    use super::super::loops::Wall;
    use super::*;
    use nalgebra::Point3;

    fn coil(x: f64) -> PlaneLoop {
        PlaneLoop::horizontal(Point3::new(x, 0.0, 0.0), 0.5, 0.5)
    }

    fn averaged(x: f64, model: SectionModel, tolerance: f64) -> f64 {
        let side = 80e-4_f64.sqrt();
        let opts = CloseConductors { model, tolerance };
        section_averaged_mutual(&coil(0.0), side, &coil(x), side, &opts)
    }

    /// Today's flat coils (0.5 m square, 0.6 m pitch, 80 cm² square conductor): the nearest
    /// neighbour's mutual moves from the centre-line -60.25 nH towards -61.9 nH.
    #[test]
    fn nearest_flat_neighbour_moves_towards_the_averaged_value() {
        let filament = coil(0.0).mutual(&coil(0.6));
        assert!((filament + 60.254e-9).abs() < 0.001e-9, "{filament}");
        let bars = averaged(0.6, SectionModel::Bars, 1e-10);
        let frame = averaged(0.6, SectionModel::Frame, 1e-10);
        // Converged: a rule for 1e-13 changes the values by less than 1e-8 relative (the
        // estimate of the rule size has no prefactor: measured 1.4e-9 and 1.6e-9).
        let bars_fine = averaged(0.6, SectionModel::Bars, 1e-13);
        let frame_fine = averaged(0.6, SectionModel::Frame, 1e-13);
        eprintln!(
            "filament {filament:e} bars {bars:e} ({bars_fine:e}) frame {frame:e} ({frame_fine:e})"
        );
        assert!(((bars - bars_fine) / bars).abs() < 1e-8);
        assert!(((frame - frame_fine) / frame).abs() < 1e-8);
        assert!((bars + 61.763e-9).abs() < 0.001e-9, "{bars}");
        assert!((frame + 61.932e-9).abs() < 0.001e-9, "{frame}");
        assert!(filament > bars && bars > frame);
    }

    #[test]
    fn far_apart_the_average_tends_to_the_filament_value() {
        let side = 80e-4_f64.sqrt();
        let mean_area = 1.0 + side * side / (3.0 * 0.25);
        let mut last = f64::INFINITY;
        for m in 1..=8 {
            let x = 0.6 * m as f64;
            let filament = coil(0.0).mutual(&coil(x));
            let bars = averaged(x, SectionModel::Bars, 1e-10) / filament - 1.0;
            let frame = averaged(x, SectionModel::Frame, 1e-10) / filament;
            eprintln!(
                "m = {m}: bars - 1 = {bars:e}, frame / mean-area^2 - 1 = {:e}",
                frame / mean_area.powi(2) - 1.0
            );
            assert!(
                bars > 0.0 && bars < last,
                "the difference falls with distance"
            );
            let (ratio, frame_ratio) = (
                bars * (x / side).powi(2),
                (frame / mean_area.powi(2) - 1.0) * (x / side).powi(2),
            );
            eprintln!("   bars: (M/M_f - 1)(D/a)^2 = {ratio}, frame: {frame_ratio}");
            if m >= 3 {
                // Bars: M/M_f - 1 -> 2 (a/D)^2; frames: M/(M_f (1 + a^2/3lw)^2) - 1 -> (a/D)^2 / 2.
                assert!((ratio - 2.0).abs() < 0.05, "m = {m}: {ratio}");
                assert!((frame_ratio - 0.5).abs() < 0.03, "m = {m}: {frame_ratio}");
            }
            last = bars;
        }
        assert!(last < 1e-3);
    }

    #[test]
    fn touching_conductors_and_distances() {
        assert!((centre_line_distance(&coil(0.0), &coil(0.6)) - 0.1).abs() < 1e-15);
        let wall = PlaneLoop::sidewall(Wall::Right, Point3::new(0.0, 1.0, 0.3), 0.5, 0.3);
        let near = wall.translated(Vector3::new(0.0, -0.05, 0.0));
        assert!((centre_line_distance(&wall, &near) - 0.05).abs() < 1e-15);
        let opts = CloseConductors::default();
        assert!(section_averaged_mutual(&wall, 0.06, &near, 0.06, &opts).is_nan());
        assert!(section_averaged_mutual(&wall, 0.04, &near, 0.04, &opts).is_finite());
    }
}
