//! Pose derivatives of `mutual_jet` against central differences, and the two routes against
//! each other.
//!
//! Error budget of the central differences with step `H = 1e-5`: truncation
//! $(h\,\ell_{lever}/\ell)^2/6 \lesssim 10^{-7}$ for the closest filament distance
//! $\ell \ge 0.03$ m of these poses; round-off $\epsilon\,\ell/h \approx 10^{-12}$; jumps of the
//! quadrature when the panel layout changes between the two evaluations, $10^{-13}\ell/h
//! \approx 10^{-9}$. The gradient is checked against differences of values, the Hessian
//! against differences of the exact gradient (same budget), both relative to the largest
//! entry: tolerances 1e-6 and 1e-5.

use super::super::jet::general_jet;
use super::super::{mutual_jet, JetOrder, MutualJet};
use crate::geometry::{Dof, Pose, RectLoop};
use nalgebra::Point3;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

const H: f64 = 1e-5;
const GRAD_TOL: f64 = 1e-6;
const HESS_TOL: f64 = 1e-5;

/// Vehicle loop (body frame, slightly off-centre) and guideway coil. Sized so that angles up
/// to 0.1 rad at the smallest gap (0.1 m) leave at least 3 cm between the filaments.
fn body() -> RectLoop {
    RectLoop::new(Point3::new(0.05, 0.0, 0.0), 0.8, 0.5)
}

fn coil() -> RectLoop {
    RectLoop::new(Point3::new(0.1, -0.05, 0.0), 0.5, 0.5)
}

fn jet(q: [f64; 6], dofs: &[Dof], order: JetOrder) -> MutualJet {
    mutual_jet(&body(), &coil(), &Pose { q }, dofs, order)
}

fn shifted(q: [f64; 6], k: usize, h: f64) -> [f64; 6] {
    let mut p = q;
    p[k] += h;
    p
}

fn max_abs<'a>(v: impl Iterator<Item = &'a f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

/// Checks gradient and Hessian of the jet at `q` for `dofs`, and zeros elsewhere.
fn check_against_differences(q: [f64; 6], dofs: &[Dof]) -> Result<(), TestCaseError> {
    let exact = jet(q, dofs, JetOrder::Hessian);
    let g_scale = max_abs(exact.grad.iter());
    let h_scale = max_abs(exact.hess.iter().flatten());
    prop_assert!(g_scale > 0.0 && h_scale > 0.0);
    for a in Dof::ALL {
        let k = a.index();
        if !dofs.contains(&a) {
            prop_assert!(exact.grad[k] == 0.0 && exact.hess[k].iter().all(|v| *v == 0.0));
            continue;
        }
        let value = |p| jet(p, &[], JetOrder::Value).value;
        let fd = (value(shifted(q, k, H)) - value(shifted(q, k, -H))) / (2.0 * H);
        prop_assert!(
            (fd - exact.grad[k]).abs() < GRAD_TOL * g_scale,
            "d/d{}: {} vs {fd}",
            a.name(),
            exact.grad[k]
        );
        let (gp, gm) = (
            jet(shifted(q, k, H), dofs, JetOrder::Gradient),
            jet(shifted(q, k, -H), dofs, JetOrder::Gradient),
        );
        for b in dofs {
            let j = b.index();
            let fd = (gp.grad[j] - gm.grad[j]) / (2.0 * H);
            prop_assert!(
                (fd - exact.hess[j][k]).abs() < HESS_TOL * h_scale,
                "d2/d{}d{}: {} vs {fd}",
                b.name(),
                a.name(),
                exact.hess[j][k]
            );
            prop_assert_eq!(exact.hess[j][k], exact.hess[k][j]);
        }
    }
    Ok(())
}

/// `cases` random cases; failing seeds are kept in `jets.regressions` beside this file.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    }
}

fn translation() -> impl Strategy<Value = [f64; 3]> {
    (-1.0..1.0f64, -1.0..1.0f64, 0.1..0.4f64).prop_map(|(x, y, z)| [x, y, z])
}

fn angles() -> impl Strategy<Value = [f64; 3]> {
    (-0.1..0.1f64, -0.1..0.1f64, -0.1..0.1f64).prop_map(|(a, b, c)| [a, b, c])
}

fn pose(t: [f64; 3], r: [f64; 3]) -> [f64; 6] {
    [t[0], t[1], t[2], r[0], r[1], r[2]]
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn fast_path_derivatives_match_central_differences(t in translation()) {
        check_against_differences(pose(t, [0.0; 3]), &[Dof::X, Dof::Y, Dof::Z])?;
        check_against_differences(pose(t, [0.0; 3]), &[Dof::Z, Dof::X])?;
    }
}

proptest! {
    #![proptest_config(config(24))]

    #[test]
    fn general_path_derivatives_match_central_differences(t in translation(), r in angles()) {
        check_against_differences(pose(t, r), &Dof::ALL)?;
        check_against_differences(pose(t, r), &[Dof::Z, Dof::X])?;
    }

    #[test]
    fn rotation_derivatives_at_unrotated_poses_match_central_differences(t in translation()) {
        // All pairs are parallel or perpendicular at the pose: the general kernel must
        // still see the rotation break that.
        check_against_differences(pose(t, [0.0; 3]), &Dof::ALL)?;
        check_against_differences(pose(t, [0.0; 3]), &[Dof::Pitch, Dof::Z])?;
    }

    #[test]
    fn fast_and_general_paths_agree(t in translation()) {
        // Same quantity: analytic Grover derivatives (fast), dual-number Grover (general,
        // round-off: 1e-12) and dual-number quadrature for every pair (1e-10, quadrature
        // error ~1e-13 of the value amplified by differentiation). M and its derivatives
        // cross zero by cancellation between side pairs, so the error is measured against
        // the joint scale s = |M| + l |grad M| + l^2 |hess M| with l = 0.1 m (the gap),
        // i.e. against s, s/l and s/l^2.
        let dofs = [Dof::X, Dof::Y, Dof::Z];
        let q = pose(t, [0.0; 3]);
        let fast = jet(q, &dofs, JetOrder::Hessian);
        let l = 0.1;
        let s = fast.value.abs() + l * max_abs(fast.grad.iter()) + l * l * max_abs(fast.hess.iter().flatten());
        for (force, tol) in [(false, 1e-12), (true, 1e-10)] {
            let general = general_jet(&body(), &coil(), &Pose { q }, &dofs, JetOrder::Hessian, force);
            prop_assert!((fast.value - general.value).abs() <= tol * s, "{} vs {} force {force}", fast.value, general.value);
            for i in 0..6 {
                prop_assert!((fast.grad[i] - general.grad[i]).abs() <= tol * s / l, "{i} force {force}");
                for j in 0..6 {
                    prop_assert!((fast.hess[i][j] - general.hess[i][j]).abs() <= tol * s / (l * l), "{i}{j} force {force}");
                }
            }
        }
    }
}

#[test]
fn orders_and_dof_lists_fill_only_what_is_asked() {
    for q in [
        [0.2, 0.1, 0.15, 0.0, 0.0, 0.0],
        [0.2, 0.1, 0.15, 0.02, -0.03, 0.04],
    ] {
        let full = jet(q, &[Dof::Z, Dof::X], JetOrder::Hessian);
        let value = jet(q, &[Dof::Z, Dof::X], JetOrder::Value);
        let grad = jet(q, &[Dof::Z, Dof::X], JetOrder::Gradient);
        assert_eq!(value.grad, [0.0; 6]);
        assert_eq!(grad.hess, [[0.0; 6]; 6]);
        assert!((value.value - full.value).abs() <= 1e-15 * full.value.abs());
        for k in 0..6 {
            assert!((grad.grad[k] - full.grad[k]).abs() <= 1e-14 * full.grad[k].abs());
        }
        // Repeated coordinates are ignored.
        let repeated = jet(q, &[Dof::Z, Dof::X, Dof::Z], JetOrder::Hessian);
        assert_eq!(repeated, full);
    }
}

#[test]
fn degenerate_geometry_gives_documented_values() {
    // Coplanar neighbouring coils: the x sides are colinear. Value finite (and equal to the
    // segment sum), derivatives NaN, as documented.
    let c = RectLoop::new(Point3::origin(), 0.5, 0.5);
    let pose = Pose::at(0.6, 0.0);
    let j = mutual_jet(&c, &c, &pose, &[Dof::X], JetOrder::Gradient);
    let want = super::super::mutual_loops(&c.shifted_x(0.6).segments(), &c.segments());
    assert!((j.value - want).abs() <= 1e-14 * want.abs());
    assert!(j.grad[0].is_nan());
    // A pitched vehicle loop whose side (world y = -0.3) cuts the coil's side y = -0.3 in
    // the coil plane: touching filaments, NaN, no panic.
    let through = Pose {
        q: [0.0, -0.05, 0.01, 0.0, 0.1, 0.0],
    };
    assert!(
        mutual_jet(&body(), &coil(), &through, &[Dof::Z], JetOrder::Hessian)
            .value
            .is_nan()
    );
}
