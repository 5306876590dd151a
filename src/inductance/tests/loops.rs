//! Loop-loop mutual inductances: reference quadrature, symmetry, dipole limit, neighbours.

use super::super::{gmd_square, mutual_jet, mutual_loops, rect_self_inductance, JetOrder};
use super::reference::{dipole_mutual, moved_sides, neumann_loops, rel};
use crate::geometry::{Pose, RectLoop};
use nalgebra::{Point3, Vector3};

/// Loops against the reference quadrature: the brief's 1e-8. The reference is converged to
/// ~1e-14 and the kernels are good to ~1e-12 after the sum over 16 side pairs.
const LOOP_TOL: f64 = 1e-8;

/// The report's magnet (1.5 m x 0.5 m) and coil (0.5 m x 0.5 m).
fn magnet() -> RectLoop {
    RectLoop::new(Point3::origin(), 1.5, 0.5)
}

fn coil() -> RectLoop {
    RectLoop::new(Point3::origin(), 0.5, 0.5)
}

/// Twelve poses: unrotated, single rotations, and all three angles nonzero.
pub(super) const POSES: [[f64; 6]; 12] = [
    [0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
    [0.3, 0.05, 0.15, 0.0, 0.0, 0.0],
    [0.7, -0.1, 0.25, 0.0, 0.0, 0.0],
    [1.0, 0.2, 0.4, 0.0, 0.0, 0.0],
    [0.2, 0.0, 0.2, 0.05, 0.0, 0.0],
    [0.1, 0.03, 0.2, 0.0, 0.08, 0.0],
    [0.4, -0.05, 0.18, 0.0, 0.0, 0.07],
    [0.0, 0.0, 0.3, 0.05, -0.06, 0.09],
    [-0.5, 0.1, 0.12, -0.03, 0.04, -0.08],
    [0.9, -0.2, 0.35, 0.1, 0.1, 0.1],
    [0.25, 0.25, 0.2, 0.08, -0.02, 0.05],
    [-1.2, 0.0, 0.15, 0.02, 0.03, 0.01],
];

#[test]
fn loops_match_numerical_neumann_at_a_dozen_poses() {
    let fixed = coil().segments();
    for q in POSES {
        let pose = Pose { q };
        let moved = moved_sides(&magnet(), &pose);
        let got = mutual_loops(&moved, &fixed);
        let want = neumann_loops(&moved, &fixed, 16, 0.025);
        assert!(rel(got, want) < LOOP_TOL, "pose {q:?}: {got} vs {want}");
        // The jet's value is the same sum (round-off of the transformation only).
        let jet = mutual_jet(&magnet(), &coil(), &pose, &[], JetOrder::Value);
        assert!(
            rel(jet.value, got) < 1e-13,
            "pose {q:?}: {} vs {got}",
            jet.value
        );
    }
}

#[test]
fn mutual_is_symmetric_under_swapping_loops() {
    // Round-off for parallel pairs, quadrature error (~1e-13) for general ones.
    for q in POSES {
        let moved = moved_sides(&magnet(), &Pose { q });
        let fixed = coil().segments();
        let (ab, ba) = (mutual_loops(&moved, &fixed), mutual_loops(&fixed, &moved));
        assert!(rel(ab, ba) < 1e-12, "pose {q:?}: {ab} vs {ba}");
    }
}

/// Relative error of the filament sum against the dipole formula for loops of side `a` at
/// distance `r` along `dir`, the second loop turned by `angles`.
fn dipole_error(a: f64, r: f64, dir: Vector3<f64>, angles: [f64; 3]) -> f64 {
    let small = RectLoop::new(Point3::origin(), a, a);
    let offset = dir.normalize() * r;
    let pose = Pose {
        q: [
            offset.x, offset.y, offset.z, angles[0], angles[1], angles[2],
        ],
    };
    let m1 = Vector3::z() * small.area();
    let m2 = pose.rotation() * Vector3::z() * small.area();
    let exact = mutual_loops(&small.segments(), &moved_sides(&small, &pose));
    rel(exact, dipole_mutual(m1, m2, offset))
}

#[test]
fn far_field_matches_dipole_formula() {
    // Square loops are centrally symmetric, so the quadrupole term vanishes and the first
    // correction to the dipole term is relative O((a/r)^2). Tolerance: K (a/r)^2 with K = 2,
    // and the error must fall by 4 (between 3 and 5) when r doubles.
    let a = 0.02;
    let cases = [
        (Vector3::z(), [0.0, 0.0, 0.0]),
        (Vector3::x(), [0.0, 0.0, 0.0]),
        (Vector3::new(1.0, 0.5, 0.7), [0.3, -0.2, 0.5]),
        (Vector3::new(-0.2, 1.0, 0.4), [0.0, 0.6, 0.0]),
    ];
    for (dir, angles) in cases {
        let errs: Vec<f64> = [10.0, 20.0, 40.0]
            .iter()
            .map(|k| dipole_error(a, k * a, dir, angles))
            .collect();
        for (e, k) in errs.iter().zip([10.0, 20.0, 40.0]) {
            assert!(*e < 2.0 / (k * k), "dir {dir:?}: r/a = {k}, error {e}");
        }
        for w in errs.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                (3.0..5.0).contains(&ratio),
                "dir {dir:?}: error ratio {ratio} ({errs:?})"
            );
        }
    }
}

#[test]
fn coplanar_neighbouring_coils_couple_weakly_and_negatively() {
    // Table 1 guideway: 0.5 m x 0.5 m coils, 0.1 m spacing (pitch 0.6 m), one plane.
    let c0 = coil();
    let l0 = rect_self_inductance(0.5, 0.5, gmd_square(80e-4_f64.sqrt()));
    let mut previous = f64::INFINITY;
    for m in 1..=3 {
        let cm = c0.shifted_x(0.6 * m as f64);
        let got = mutual_loops(&c0.segments(), &cm.segments());
        let want = neumann_loops(&c0.segments(), &cm.segments(), 16, 0.025);
        assert!(rel(got, want) < LOOP_TOL, "m = {m}: {got} vs {want}");
        assert!(got < 0.0, "m = {m}: {got}");
        assert!(got.abs() < previous, "coupling must fall with distance");
        previous = got.abs();
    }
    let m1 = mutual_loops(&c0.segments(), &c0.shifted_x(0.6).segments());
    // "A few per cent": the first neighbour couples with 1-10 % of L0.
    let ratio = m1.abs() / l0;
    assert!((0.01..0.10).contains(&ratio), "|M1|/L0 = {ratio}");
}
