//! Pose derivatives of the mutual inductance of two filament circuits in any orientation.
//!
//! [`super::mutual_jet`] takes horizontal [`crate::geometry::RectLoop`]s (its fast routes,
//! modules `fast` and `attitude`, rely on that); this is the same dual-number route over
//! circuits given as segments: the body circuit's segments (body frame) are moved by
//! $\mathbf T_{\mathbf q}\,\mathbf p = \mathbf t + R_z R_y R_x\,\mathbf p$ with the pose
//! coordinates as (hyper-)dual numbers, and every segment pair goes through the dispatch of
//! module `filament` (perpendicular: 0; parallel: Grover's closed form, exact in the dual parts
//! for translations; otherwise the semi-analytic quadrature, and always so when rotations are
//! differentiated). For horizontal loops it equals [`super::mutual_jet`] to round-off of the
//! quadrature (~1e-12 relative).

use super::filament::{ends, side_integral};
use super::jet::{JetOrder, MutualJet};
use super::vec3::{Scalar, V3};
use super::MU0_OVER_4PI;
use crate::geometry::{Dof, Pose, Segment};
use nalgebra::{Const, U1};
use num_dual::{Dual2SVec64, DualSVec64};

/// Mutual inductance (H) of the circuit `body` (segments in the body frame, moved by `pose`)
/// with the circuit `fixed` (world frame), with exact derivatives with respect to the pose
/// coordinates `dofs` (repeats ignored, 0 for unlisted ones; symmetric Hessian). Touching
/// filaments give `NaN` entries.
pub fn circuit_jet(
    body: &[Segment],
    fixed: &[Segment],
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> MutualJet {
    let mut unique: Vec<Dof> = Vec::with_capacity(6);
    for d in dofs {
        if !unique.contains(d) {
            unique.push(*d);
        }
    }
    let vary = unique.iter().any(|d| d.is_rotation());
    let fixed: Vec<[V3<f64>; 2]> = fixed.iter().map(ends).collect();
    let mut out = MutualJet {
        value: 0.0,
        grad: [0.0; 6],
        hess: [[0.0; 6]; 6],
    };
    macro_rules! dispatch {
        ($f:ident) => {
            match unique.len() {
                1 => $f::<1>(body, &fixed, pose, &unique, vary, &mut out),
                2 => $f::<2>(body, &fixed, pose, &unique, vary, &mut out),
                3 => $f::<3>(body, &fixed, pose, &unique, vary, &mut out),
                4 => $f::<4>(body, &fixed, pose, &unique, vary, &mut out),
                5 => $f::<5>(body, &fixed, pose, &unique, vary, &mut out),
                _ => $f::<6>(body, &fixed, pose, &unique, vary, &mut out),
            }
        };
    }
    match order {
        _ if unique.is_empty() || order == JetOrder::Value => {
            out.value = MU0_OVER_4PI * integral::<f64>(body, &fixed, &pose.q, false);
        }
        JetOrder::Gradient => dispatch!(gradient),
        _ => dispatch!(hessian),
    }
    out
}

fn gradient<const N: usize>(
    body: &[Segment],
    fixed: &[[V3<f64>; 2]],
    pose: &Pose,
    dofs: &[Dof],
    vary: bool,
    out: &mut MutualJet,
) {
    let mut q = pose.q.map(DualSVec64::<N>::from);
    for (i, d) in dofs.iter().enumerate() {
        q[d.index()] = DualSVec64::<N>::from(pose.q[d.index()]).derivative(i);
    }
    let m = integral(body, fixed, &q, vary);
    let g = m.eps.unwrap_generic(Const::<N>, U1);
    out.value = MU0_OVER_4PI * m.re;
    for (i, d) in dofs.iter().enumerate() {
        out.grad[d.index()] = MU0_OVER_4PI * g[i];
    }
}

fn hessian<const N: usize>(
    body: &[Segment],
    fixed: &[[V3<f64>; 2]],
    pose: &Pose,
    dofs: &[Dof],
    vary: bool,
    out: &mut MutualJet,
) {
    let mut q = pose.q.map(Dual2SVec64::<N>::from);
    for (i, d) in dofs.iter().enumerate() {
        q[d.index()] = Dual2SVec64::<N>::from(pose.q[d.index()]).derivative(i);
    }
    let m = integral(body, fixed, &q, vary);
    let g = m.v1.unwrap_generic(U1, Const::<N>);
    let h = m.v2.unwrap_generic(Const::<N>, Const::<N>);
    out.value = MU0_OVER_4PI * m.re;
    for (i, a) in dofs.iter().enumerate() {
        out.grad[a.index()] = MU0_OVER_4PI * g[i];
        for (j, b) in dofs.iter().enumerate() {
            out.hess[a.index()][b.index()] = MU0_OVER_4PI * 0.5 * (h[(i, j)] + h[(j, i)]);
        }
    }
}

/// Neumann integral (without $\mu_0/4\pi$) of `body` moved by the pose `q` and `fixed`.
fn integral<T: Scalar>(body: &[Segment], fixed: &[[V3<f64>; 2]], q: &[T; 6], vary: bool) -> T {
    let (sx, cx) = q[3].sin_cos();
    let (sy, cy) = q[4].sin_cos();
    let (sz, cz) = q[5].sin_cos();
    let r = [
        [cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
        [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
        [-sy, cy * sx, cy * cx],
    ];
    let moved = |p: &nalgebra::Point3<f64>| {
        let row = |k: usize| q[k] + r[k][0] * p.x + r[k][1] * p.y + r[k][2] * p.z;
        V3::new(row(0), row(1), row(2))
    };
    let mut sum = T::from(0.0);
    for s in body {
        sum += side_integral([moved(&s.a), moved(&s.b)], fixed, vary);
    }
    sum
}
