//! The closed-form six-dof jets at the reference attitude (module `attitude`) against the
//! dual-number kernel (module `jet`, every side pair by quadrature) and the translation fast
//! path.
//!
//! Tolerance `ATTITUDE_TOL` = 1e-12 of each entry's scale: the scale of an entry (the value,
//! one gradient component, one Hessian entry) is its largest magnitude over the offsets of one
//! configuration (loop pair, gap, row offset), so entries that cross zero along the track are
//! measured against their own peak. Budget: the dual kernel's quadrature is accurate to about
//! 1e-13 of the value, amplified by differentiation to a few 1e-13 of the derivatives' scale;
//! the closed form loses about `ε (|w|/Δ)^3` to the polynomial growth of its antiderivatives
//! near the loops (module docs), and far pairs take the quadrature rule (error ~1e-17). Measured
//! worst: 4.5e-13 (the dual kernel was confirmed right where the closed form alone differed by
//! up to 4e-10 before the far-pair rule, by 40-digit `mpmath` quadrature). Entries that vanish by
//! symmetry: see `SYMMETRY_FLOOR`.

use super::super::attitude::attitude_jet;
use super::super::fast::translation_jet;
use super::super::jet::general_jet;
use super::super::{mutual_jet, JetOrder, MutualJet};
use crate::geometry::{Dof, Pose, RectLoop};
use nalgebra::Point3;

const ATTITUDE_TOL: f64 = 1e-12;

/// Entries that vanish by symmetry (e.g. the y derivative of loops centred on one line) are
/// round-off in both kernels; their scale is this fraction of the largest entry of their kind
/// (value, gradient, Hessian).
const SYMMETRY_FLOOR: f64 = 1e-3;

fn entries(j: &MutualJet) -> Vec<f64> {
    let mut v = vec![j.value];
    v.extend(j.grad);
    v.extend(j.hess.iter().flatten());
    v
}

/// Compares closed form and dual kernel over `xs` for one configuration; returns the worst
/// error relative to the entry scales.
fn compare(body: &RectLoop, coil: &RectLoop, xs: &[f64], y: f64, gap: f64) -> f64 {
    let mut closed = Vec::new();
    let mut dual = Vec::new();
    for &x in xs {
        let pose = Pose {
            q: [x, y, gap, 0.0, 0.0, 0.0],
        };
        let c = attitude_jet(body, coil, [x, y, gap], true).expect("not coplanar");
        let d = general_jet(body, coil, &pose, &Dof::ALL, JetOrder::Hessian, false);
        closed.push(entries(&c));
        dual.push(entries(&d));
    }
    let n = closed[0].len();
    let peak = |k: usize| dual.iter().map(|e| e[k].abs()).fold(0.0, f64::max);
    let kind_peak = [
        peak(0),
        (1..7).map(peak).fold(0.0, f64::max),
        (7..n).map(peak).fold(0.0, f64::max),
    ];
    let mut worst: f64 = 0.0;
    for k in 0..n {
        let kind = if k == 0 {
            0
        } else if k < 7 {
            1
        } else {
            2
        };
        let scale = peak(k).max(SYMMETRY_FLOOR * kind_peak[kind]);
        for ((c, d), x) in closed.iter().zip(&dual).zip(xs) {
            let err = (c[k] - d[k]).abs() / scale;
            assert!(
                err <= ATTITUDE_TOL,
                "entry {k} at x {x}, y {y}, gap {gap}: {} vs {} ({err:e} of {scale:e})",
                c[k],
                d[k]
            );
            worst = worst.max(err);
        }
    }
    worst
}

#[test]
fn closed_form_equals_dual_kernel() {
    // The model's loops: 1.5 m x 0.5 m magnets over 0.5 m coils, magnet rows over coil rows
    // (y = 0) and beside them (row offsets), the magnet off the body origin as in a vehicle
    // (x_s = 0.9 m, rows at y = ±1 m), gaps 0.05-0.4 m; plus narrower and wider loops.
    let xs: Vec<f64> = (-24..=24)
        .map(|k| 0.137 * k as f64)
        .chain([6.1, -9.3])
        .collect();
    let mut worst: f64 = 0.0;
    for (magnet, coil) in [
        (
            RectLoop::new(Point3::new(0.0, 0.0, 0.0), 1.5, 0.5),
            RectLoop::new(Point3::new(0.0, 0.0, 0.0), 0.5, 0.5),
        ),
        (
            RectLoop::new(Point3::new(0.9, -1.0, 0.0), 1.5, 0.5),
            RectLoop::new(Point3::new(0.0, -1.0, 0.0), 0.5, 0.5),
        ),
        (
            RectLoop::new(Point3::new(-0.9, 1.0, 0.0), 1.5, 0.5),
            RectLoop::new(Point3::new(0.0, -1.0, 0.0), 0.5, 0.5),
        ),
        (
            RectLoop::new(Point3::new(0.05, 0.1, 0.02), 0.8, 0.3),
            RectLoop::new(Point3::new(0.1, -0.05, 0.0), 0.4, 0.8),
        ),
    ] {
        for gap in [0.05, 0.15, 0.4] {
            for y in [0.0, 0.03, -0.2] {
                let w = compare(&magnet, &coil, &xs, y, gap);
                worst = worst.max(w);
            }
        }
    }
    eprintln!("closed form vs dual kernel: worst {worst:e} of the entry scales");
}

#[test]
fn translation_block_equals_fast_path_and_routes_agree() {
    // Same quantity as the translation fast path (Grover's derivatives) to round-off, 1e-13 of
    // the largest entry of each kind over the offsets; and `mutual_jet` takes the closed form
    // for rotational dofs at unrotated poses.
    let magnet = RectLoop::new(Point3::new(0.9, -1.0, 0.0), 1.5, 0.5);
    let coil = RectLoop::new(Point3::new(0.0, -1.0, 0.0), 0.5, 0.5);
    for gap in [0.07, 0.2] {
        let ts: Vec<[f64; 3]> = [-5.0, -2.0, -0.4, 0.0, 0.31, 1.7]
            .iter()
            .map(|&x| [x, 0.02, gap])
            .collect();
        let closed: Vec<_> = ts
            .iter()
            .map(|&t| attitude_jet(&magnet, &coil, t, true).unwrap())
            .collect();
        let fast: Vec<_> = ts
            .iter()
            .map(|&t| translation_jet(&magnet, &coil, t, true))
            .collect();
        let peak = |f: &dyn Fn(&super::super::TranslationJet) -> f64| {
            fast.iter().map(f).fold(0.0_f64, |a, b| a.max(b.abs()))
        };
        let vs = peak(&|j| j.value);
        let gs = peak(&|j| j.grad.iter().fold(0.0_f64, |a, b| a.max(b.abs())));
        let hs = peak(&|j| j.hess.iter().flatten().fold(0.0_f64, |a, b| a.max(b.abs())));
        for ((c, f), t) in closed.iter().zip(&fast).zip(&ts) {
            assert!((c.value - f.value).abs() <= 1e-13 * vs, "{t:?}");
            for a in 0..3 {
                assert!(
                    (c.grad[a] - f.grad[a]).abs() <= 1e-13 * gs,
                    "{t:?} grad {a}"
                );
                for b in 0..3 {
                    let d = (c.hess[a][b] - f.hess[a][b]).abs();
                    assert!(d <= 1e-13 * hs, "{t:?} hess {a}{b}: {d:e}");
                }
            }
            let pose = Pose {
                q: [t[0], t[1], t[2], 0.0, 0.0, 0.0],
            };
            let dofs = [Dof::Yaw, Dof::Z, Dof::Pitch];
            let routed = mutual_jet(&magnet, &coil, &pose, &dofs, JetOrder::Hessian);
            for a in Dof::ALL {
                let want = if dofs.contains(&a) {
                    c.grad[a.index()]
                } else {
                    0.0
                };
                assert_eq!(routed.grad[a.index()], want);
            }
        }
    }
}
