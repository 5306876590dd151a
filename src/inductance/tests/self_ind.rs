//! Geometric mean distance and thick-conductor self inductance.

use super::super::gauss::GaussLegendre;
use super::super::{gmd_square, mutual_loops, rect_self_inductance, MU0_OVER_4PI};
use super::reference::{neumann_segments, rel};
use crate::geometry::{RectLoop, Segment};
use nalgebra::Point3;

/// Table 1 conductor: 80 cm^2 square cross-section, sigma = 3e7 S/m.
const AREA: f64 = 80e-4;
const SIGMA: f64 = 3e7;

/// L/R (s) of a coil with centre-line sides `l`, `w`.
fn time_constant(l: f64, w: f64) -> f64 {
    let inductance = rect_self_inductance(l, w, gmd_square(AREA.sqrt()));
    let resistance = 2.0 * (l + w) / (SIGMA * AREA);
    inductance / resistance
}

/// Mean of ln|p - q| over pairs of points of the unit square, by the reduction to the
/// difference density (1-|u|)(1-|v|) and a Duffy split of the corner singularity:
/// 4 int_0^1 int_0^1 (1-u)(1-ut) u [2 ln u + ln(1+t^2)] dt du, with geometric panels in u.
fn mean_log_distance_unit_square(order: usize) -> f64 {
    let rule = GaussLegendre::new(order);
    let mut total = 0.0;
    for k in 0..60 {
        let (lo, hi) = (0.5f64.powi(k + 1), 0.5f64.powi(k));
        total += rule.integrate(lo, hi, |u| {
            rule.integrate(0.0, 1.0, |t| {
                (1.0 - u) * (1.0 - u * t) * u * (2.0 * u.ln() + (1.0 + t * t).ln())
            })
        });
    }
    4.0 * total
}

#[test]
fn gmd_square_matches_numerical_log_integral() {
    // The quadrature converges to ~1e-15 (checked by raising the order); 1e-10 leaves room.
    let numeric = mean_log_distance_unit_square(20).exp();
    assert!((mean_log_distance_unit_square(30).exp() - numeric).abs() < 1e-13);
    assert!(
        (gmd_square(1.0) - numeric).abs() < 1e-10,
        "{} vs {numeric}",
        gmd_square(1.0)
    );
    // The literal quoted by Grover, 0.44705, to its five digits.
    assert!((gmd_square(2.0) / 2.0 - 0.44705).abs() < 5e-6);
}

#[test]
fn thick_loop_time_constants_match_calibration_and_report() {
    // DESIGN.md calibration: 87.9 ms (0.5 m coil) and 82.7 ms (0.4 m x 0.5 m), to 0.5 %,
    // the rounding of those quoted figures plus a margin; the report itself gives 87.7 ms
    // and 82 ms (two to three digits), met to 1 %.
    let (big, small) = (time_constant(0.5, 0.5), time_constant(0.4, 0.5));
    assert!(rel(big, 0.0879) < 0.005, "L/R = {big}");
    assert!(rel(small, 0.0827) < 0.005, "L/R = {small}");
    assert!(rel(big, 0.0877) < 0.01, "L/R = {big}");
    assert!(rel(small, 0.082) < 0.01, "L/R = {small}");
    assert_eq!(time_constant(0.4, 0.5), time_constant(0.5, 0.4));
}

fn seg(a: [f64; 3], b: [f64; 3]) -> Segment {
    Segment::new(Point3::from(a), Point3::from(b))
}

#[test]
fn rect_self_inductance_matches_quadrature_of_partial_inductances() {
    // Partial self inductances as Neumann integrals of two filaments at distance g, and the
    // side-side mutuals of the filament loop, all by the reference quadrature (converged to
    // ~1e-13 with panels of g/2); the brief's 1e-8.
    for (l, w) in [(0.5f64, 0.5f64), (0.4, 0.5), (1.5, 0.5)] {
        let g = gmd_square(AREA.sqrt());
        let sides = RectLoop::new(Point3::origin(), l, w).segments();
        let mut want = 0.0;
        for (i, si) in sides.iter().enumerate() {
            let len = si.length();
            want += neumann_segments(
                &seg([0.0, 0.0, 0.0], [len, 0.0, 0.0]),
                &seg([0.0, g, 0.0], [len, g, 0.0]),
                20,
                0.5 * g,
            );
            for (j, sj) in sides.iter().enumerate() {
                if i != j {
                    want += neumann_segments(si, sj, 20, 0.05);
                }
            }
        }
        let got = rect_self_inductance(l, w, g);
        assert!(rel(got, want) < 1e-8, "{l} x {w}: {got} vs {want}");
    }
}

#[test]
fn rect_self_inductance_matches_thin_wire_rectangle_formula() {
    // Grover's rectangle of thin wire with radius -> g:
    // (mu0/pi)[l ln(2l/g) + w ln(2w/g) - 2(l+w) + 2 diag - l asinh(l/w) - w asinh(w/l)].
    // Ours keeps the O(g/l) terms, +(mu0/4pi) 8 g; what is left is O(g^2/l), below (g/l)^2 L.
    for (l, w) in [(0.5f64, 0.5f64), (0.4, 0.5), (1.5, 0.5)] {
        let g = gmd_square(AREA.sqrt());
        let diag = (l * l + w * w).sqrt();
        let grover = 4.0
            * MU0_OVER_4PI
            * (l * (2.0 * l / g).ln() + w * (2.0 * w / g).ln() - 2.0 * (l + w) + 2.0 * diag
                - l * (l / w).asinh()
                - w * (w / l).asinh());
        let ours = rect_self_inductance(l, w, g);
        let short = l.min(w);
        assert!(
            rel(ours, grover + MU0_OVER_4PI * 8.0 * g) < (g / short).powi(2),
            "{l} x {w}: {ours} vs {grover}"
        );
    }
    assert!(rect_self_inductance(0.5, -0.5, 0.01).is_nan());
    assert!(rect_self_inductance(0.5, 0.5, 0.0).is_nan());
}

#[test]
fn gmd_method_agrees_with_filament_averaging() {
    // Independent physics check: split the square conductor into n x n filament loops (each
    // cell's own loop with the cell GMD), average all mutual inductances. The GMD method
    // neglects the corners and the length difference of inner and outer filaments; their
    // effect is O((a/l)^2) ~ 3 % at most, observed ~0.1 %: tolerance 0.5 %.
    let (l, w, a, n) = (0.5, 0.5, AREA.sqrt(), 6);
    let cell = a / n as f64;
    let offsets: Vec<(f64, f64)> = (0..n * n)
        .map(|k| {
            (
                (((k % n) as f64 + 0.5) * cell - 0.5 * a),
                (((k / n) as f64 + 0.5) * cell - 0.5 * a),
            )
        })
        .collect();
    let filament =
        |(dr, dz): (f64, f64)| RectLoop::new(Point3::new(0.0, 0.0, dz), l + 2.0 * dr, w + 2.0 * dr);
    let mut sum = 0.0;
    for (i, p) in offsets.iter().enumerate() {
        for (j, q) in offsets.iter().enumerate() {
            sum += if i == j {
                rect_self_inductance(l + 2.0 * p.0, w + 2.0 * p.0, gmd_square(cell))
            } else {
                mutual_loops(&filament(*p).segments(), &filament(*q).segments())
            };
        }
    }
    let averaged = sum / (offsets.len() * offsets.len()) as f64;
    let gmd = rect_self_inductance(l, w, gmd_square(a));
    assert!(
        rel(gmd, averaged) < 5e-3,
        "GMD {gmd} vs filaments {averaged}"
    );
}
