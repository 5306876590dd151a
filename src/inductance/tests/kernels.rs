//! Segment kernels against the reference quadrature, exact zeros, symmetry, degenerate input.

use super::super::gauss::GaussLegendre;
use super::super::{mutual_segments, MU0_OVER_4PI};
use super::reference::{neumann_segments, rel};
use crate::geometry::Segment;
use nalgebra::Point3;

/// Tolerance of the closed forms and of the general kernel against the reference: the
/// reference is converged to ~1e-14 (see `reference_quadrature_is_converged`), the parallel
/// closed form loses at most ~3 digits to cancellation for these separations, and the
/// general kernel's panel rule is designed for ~1e-13. The brief asks 1e-8 for the parallel
/// form; both meet 1e-11.
const KERNEL_TOL: f64 = 1e-11;

fn seg(a: [f64; 3], b: [f64; 3]) -> Segment {
    Segment::new(Point3::from(a), Point3::from(b))
}

#[test]
fn gauss_rule_integrates_polynomials_exactly() {
    // Degree 2n-1 is exact in exact arithmetic; 1e-14 allows for round-off of the node sum.
    for n in 1..=24 {
        let rule = GaussLegendre::new(n);
        assert!(
            (rule.weights.iter().sum::<f64>() - 2.0).abs() < 1e-14,
            "n = {n}"
        );
        for k in 0..(2 * n) {
            let exact = if k % 2 == 0 {
                2.0 / (k as f64 + 1.0)
            } else {
                0.0
            };
            let got = rule.integrate(-1.0, 1.0, |x| x.powi(k as i32));
            assert!(
                (got - exact).abs() < 1e-14,
                "n = {n}, k = {k}: {got} vs {exact}"
            );
        }
    }
    let two = GaussLegendre::new(2);
    assert!((two.nodes[1] - 1.0 / 3f64.sqrt()).abs() < 1e-15);
}

#[test]
fn reference_quadrature_is_converged() {
    // Refining panels and order changes the reference by less than 1e-13 relative.
    let (s1, s2) = (
        seg([0.0, 0.0, 0.1], [1.5, 0.0, 0.1]),
        seg([0.3, 0.05, 0.0], [0.8, 0.05, 0.0]),
    );
    let coarse = neumann_segments(&s1, &s2, 20, 0.1);
    let fine = neumann_segments(&s1, &s2, 24, 0.05);
    assert!(rel(coarse, fine) < 1e-13, "{coarse} vs {fine}");
}

#[test]
fn parallel_closed_form_matches_numerical_neumann() {
    let cases = [
        // aligned, equal length, gap 0.1
        (
            seg([0.0, 0.0, 0.1], [0.5, 0.0, 0.1]),
            seg([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        ),
        // offset along the axis and sideways, different lengths
        (
            seg([-0.7, 0.25, 0.15], [0.8, 0.25, 0.15]),
            seg([0.1, -0.25, 0.0], [0.6, -0.25, 0.0]),
        ),
        // antiparallel
        (
            seg([0.5, 0.2, 0.2], [0.0, 0.2, 0.2]),
            seg([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        ),
        // colinear, not overlapping (0.1 apart end to end), and antiparallel colinear
        (
            seg([0.6, 0.0, 0.0], [1.1, 0.0, 0.0]),
            seg([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        ),
        (
            seg([1.1, 0.0, 0.0], [0.6, 0.0, 0.0]),
            seg([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        ),
        // oblique common direction, not axis aligned
        (
            seg([0.0, 0.3, 0.1], [0.4, 0.6, 0.1]),
            seg([0.2, 0.0, -0.2], [1.0, 0.6, -0.2]),
        ),
        // far apart
        (
            seg([0.0, 3.0, 0.2], [0.5, 3.0, 0.2]),
            seg([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        ),
    ];
    for (s1, s2) in cases {
        let got = mutual_segments(&s1, &s2);
        let want = neumann_segments(&s1, &s2, 20, 0.05);
        assert!(
            rel(got, want) < KERNEL_TOL,
            "{s1:?} {s2:?}: {got} vs {want}"
        );
    }
}

#[test]
fn general_kernel_matches_numerical_neumann() {
    let cases = [
        // skew in 3D
        (
            seg([0.0, 0.0, 0.1], [0.5, 0.1, 0.12]),
            seg([0.1, -0.2, 0.0], [0.3, 0.4, -0.05]),
        ),
        // nearly parallel (1e-6 rad) and nearly perpendicular
        (
            seg([0.0, 0.0, 0.1], [0.5, 5e-7, 0.1]),
            seg([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        ),
        (
            seg([0.25, -0.3, 0.1], [0.25 + 1e-6, 0.3, 0.1]),
            seg([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        ),
        // coplanar, lines cross outside the segments
        (
            seg([0.6, 0.0, 0.0], [1.0, 0.4, 0.0]),
            seg([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]),
        ),
        // long magnet side over a tilted short coil side, close (1 cm)
        (
            seg([-0.75, 0.25, 0.01], [0.75, 0.27, 0.012]),
            seg([0.0, 0.25, 0.0], [0.5, 0.24, 0.0]),
        ),
        // rotated pose of a magnet side, all angles nonzero
        (
            seg([-0.2, 0.1, 0.18], [0.3, 0.14, 0.2]),
            seg([0.2, 0.25, 0.0], [-0.3, 0.25, 0.0]),
        ),
    ];
    for (s1, s2) in cases {
        let got = mutual_segments(&s1, &s2);
        let want = neumann_segments(&s1, &s2, 20, 0.004);
        assert!(
            rel(got, want) < KERNEL_TOL,
            "{s1:?} {s2:?}: {got} vs {want}"
        );
    }
}

#[test]
fn perpendicular_pairs_are_exactly_zero() {
    let s1 = seg([0.0, 0.0, 0.1], [0.5, 0.0, 0.1]);
    let s2 = seg([0.2, -0.3, 0.0], [0.2, 0.4, 0.0]);
    assert_eq!(mutual_segments(&s1, &s2), 0.0);
    let s3 = seg([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    assert_eq!(mutual_segments(&s1, &s3), 0.0);
}

#[test]
fn mutual_segments_is_symmetric() {
    // Swapping roles changes the axis (parallel) or the outer filament (general): round-off
    // in the first case, quadrature error (~1e-13) in the second.
    let pairs = [
        (
            seg([0.0, 0.0, 0.1], [1.5, 0.0, 0.1]),
            seg([0.3, 0.05, 0.0], [0.8, 0.05, 0.0]),
        ),
        (
            seg([0.0, 0.0, 0.1], [0.5, 0.1, 0.12]),
            seg([0.1, -0.2, 0.0], [0.3, 0.4, -0.05]),
        ),
        (
            seg([0.0, 0.0, 0.1], [0.5, 0.0, 0.1]),
            seg([0.1, 0.0, 0.0], [0.6, 0.05, 0.0]),
        ),
    ];
    for (a, b) in pairs {
        let (ab, ba) = (mutual_segments(&a, &b), mutual_segments(&b, &a));
        assert!(rel(ab, ba) < 1e-13, "{ab} vs {ba}");
    }
}

#[test]
fn degenerate_inputs_return_nan_or_documented_value() {
    let unit = seg([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    // Crossing or touching (non-parallel) and overlapping colinear filaments: NaN.
    assert!(mutual_segments(&unit, &seg([0.3, -0.5, -0.1], [0.7, 0.5, 0.1])).is_nan());
    assert!(mutual_segments(&unit, &seg([1.0, 0.0, 0.0], [1.5, 0.5, 0.0])).is_nan());
    assert!(mutual_segments(&unit, &seg([0.5, -0.5, 0.0], [0.6, 0.5, 0.0])).is_nan());
    assert!(mutual_segments(&unit, &seg([0.5, 0.0, 0.0], [1.5, 0.0, 0.0])).is_nan());
    // Colinear, sharing an end point: finite, (mu0/4pi) * int_0^1 int_1^2 dt ds/(t-s) = 2 ln 2.
    let next = seg([1.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
    let want = MU0_OVER_4PI * 2.0 * std::f64::consts::LN_2;
    assert!(rel(mutual_segments(&unit, &next), want) < 1e-14);
    // Zero-length segments contribute nothing.
    let point = seg([0.3, 0.2, 0.1], [0.3, 0.2, 0.1]);
    assert_eq!(mutual_segments(&unit, &point), 0.0);
    assert_eq!(mutual_segments(&point, &unit), 0.0);
}
