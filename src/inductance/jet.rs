//! Mutual inductance between a vehicle loop and a guideway loop with exact pose derivatives.
//!
//! $M(\mathbf q) = \sum_{i,j} M(\mathbf T_{\mathbf q}\,s_i, c_j)$ over the sides $s_i$ of the
//! body loop, moved by $\mathbf T_{\mathbf q}\,\mathbf p = \mathbf t + R_z R_y R_x\,\mathbf p$
//! (module `geometry`), and the sides $c_j$ of the fixed loop. Returned: $M$,
//! $\partial M/\partial q_a$ and $\partial^2 M/\partial q_a \partial q_b$ for the requested
//! coordinates (0 for the others).
//!
//! Two routes, with the same value to round-off where both apply:
//! * unrotated pose, translations only: hand-written derivatives of Grover's formula
//!   (module `fast`), about a microsecond per loop pair;
//! * otherwise: the segment kernels (module `filament`) in forward-mode dual numbers
//!   (`DualSVec64<N>` for gradients, `Dual2SVec64<N>` for Hessians) over the `N` requested
//!   coordinates. When rotations are differentiated, every side pair uses the general kernel,
//!   because a rotation breaks the parallelism or perpendicularity that holds at the pose.
//!
//! The derivatives are those of the discretised integral; with the general kernel's
//! quadrature error of about $10^{-13}$ relative, they agree with the exact derivatives to
//! about $10^{-12}$ relative.

use super::attitude::attitude_jet;
use super::fast::translation_jet;
use super::filament::{ends, side_integral};
use super::vec3::{Scalar, V3};
use super::MU0_OVER_4PI;
use crate::geometry::{Dof, Pose, RectLoop};
use nalgebra::{Const, U1};
use num_dual::{Dual2SVec64, DualSVec64};

/// Value, gradient and Hessian of a mutual inductance with respect to the vehicle pose.
///
/// Units: H, H/m or H/rad, H/m^2, H/(m rad) or H/rad^2, in [`Dof`] order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MutualJet {
    /// Mutual inductance $M$ (H).
    pub value: f64,
    /// $\partial M / \partial q_a$; 0 for coordinates not requested.
    pub grad: [f64; 6],
    /// $\partial^2 M / \partial q_a \partial q_b$, symmetric; 0 for coordinates not requested.
    pub hess: [[f64; 6]; 6],
}

/// Highest derivative order that [`mutual_jet`] computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JetOrder {
    /// Only the value; gradient and Hessian are 0.
    Value,
    /// Value and gradient; Hessian 0.
    Gradient,
    /// Value, gradient and Hessian.
    Hessian,
}

impl MutualJet {
    fn value_only(value: f64) -> MutualJet {
        MutualJet {
            value,
            grad: [0.0; 6],
            hess: [[0.0; 6]; 6],
        }
    }
}

/// Mutual inductance (H) between `body_loop` (vehicle body frame, moved by `pose`) and
/// `fixed_loop` (world frame, a guideway coil), with exact derivatives with respect to the
/// pose coordinates listed in `dofs` (repeats ignored); entries for unlisted coordinates are
/// 0, and the Hessian is symmetric.
///
/// Fast analytic route for unrotated poses with translational `dofs`; dual numbers over the
/// same segment kernels otherwise (module docs). Degenerate geometry (touching filaments)
/// gives `NaN` entries; colinear side pairs (coplanar loops sharing a side line) have a
/// finite value but `NaN` derivatives.
pub fn mutual_jet(
    body_loop: &RectLoop,
    fixed_loop: &RectLoop,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> MutualJet {
    let mut buf = [Dof::X; 6];
    let mut n = 0;
    for d in dofs {
        if !buf[..n].contains(d) {
            buf[n] = *d;
            n += 1;
        }
    }
    let unique = &buf[..n];
    if pose.is_unrotated() {
        if unique.iter().all(|d| !d.is_rotation()) || order == JetOrder::Value {
            return fast_jet(body_loop, fixed_loop, pose, unique, order);
        }
        let t = [pose.q[0], pose.q[1], pose.q[2]];
        let second = order == JetOrder::Hessian;
        if let Some(full) = attitude_jet(body_loop, fixed_loop, t, second) {
            return select(&full, unique, second);
        }
    }
    general_jet(body_loop, fixed_loop, pose, unique, order, false)
}

/// The entries of `full` for `dofs` (the Hessian only if `second`), zeros elsewhere.
fn select(full: &MutualJet, dofs: &[Dof], second: bool) -> MutualJet {
    let mut out = MutualJet::value_only(full.value);
    for a in dofs {
        out.grad[a.index()] = full.grad[a.index()];
        if second {
            for b in dofs {
                out.hess[a.index()][b.index()] = full.hess[a.index()][b.index()];
            }
        }
    }
    out
}

/// The analytic translation route, scattered into [`MutualJet`].
fn fast_jet(
    body: &RectLoop,
    fixed: &RectLoop,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> MutualJet {
    let t = [pose.q[0], pose.q[1], pose.q[2]];
    let derivs = order != JetOrder::Value && !dofs.is_empty();
    let tj = translation_jet(body, fixed, t, derivs);
    let mut out = MutualJet::value_only(tj.value);
    if !derivs {
        return out;
    }
    for a in dofs {
        out.grad[a.index()] = tj.grad[a.index()];
        if order == JetOrder::Hessian {
            for b in dofs {
                out.hess[a.index()][b.index()] = tj.hess[a.index()][b.index()];
            }
        }
    }
    out
}

/// The dual-number route. `force_quadrature` sends every side pair to the general kernel
/// (used by tests to cross-check the parallel closed form and its derivatives).
pub(crate) fn general_jet(
    body: &RectLoop,
    fixed: &RectLoop,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
    force_quadrature: bool,
) -> MutualJet {
    let vary = force_quadrature || dofs.iter().any(|d| d.is_rotation());
    macro_rules! dispatch {
        ($f:ident) => {
            match dofs.len() {
                1 => $f::<1>(body, fixed, pose, dofs, vary),
                2 => $f::<2>(body, fixed, pose, dofs, vary),
                3 => $f::<3>(body, fixed, pose, dofs, vary),
                4 => $f::<4>(body, fixed, pose, dofs, vary),
                5 => $f::<5>(body, fixed, pose, dofs, vary),
                _ => $f::<6>(body, fixed, pose, dofs, vary),
            }
        };
    }
    match order {
        _ if dofs.is_empty() || order == JetOrder::Value => {
            MutualJet::value_only(MU0_OVER_4PI * loop_integral::<f64>(body, fixed, &pose.q, vary))
        }
        JetOrder::Gradient => dispatch!(gradient_jet),
        _ => dispatch!(hessian_jet),
    }
}

/// Gradient over `N` coordinates with `DualSVec64<N>`.
fn gradient_jet<const N: usize>(
    body: &RectLoop,
    fixed: &RectLoop,
    pose: &Pose,
    dofs: &[Dof],
    vary: bool,
) -> MutualJet {
    let mut q = pose.q.map(DualSVec64::<N>::from);
    for (i, d) in dofs.iter().enumerate() {
        q[d.index()] = DualSVec64::<N>::from(pose.q[d.index()]).derivative(i);
    }
    let m = loop_integral(body, fixed, &q, vary);
    let g = m.eps.unwrap_generic(Const::<N>, U1);
    let mut out = MutualJet::value_only(MU0_OVER_4PI * m.re);
    for (i, d) in dofs.iter().enumerate() {
        out.grad[d.index()] = MU0_OVER_4PI * g[i];
    }
    out
}

/// Gradient and Hessian over `N` coordinates with `Dual2SVec64<N>`.
fn hessian_jet<const N: usize>(
    body: &RectLoop,
    fixed: &RectLoop,
    pose: &Pose,
    dofs: &[Dof],
    vary: bool,
) -> MutualJet {
    let mut q = pose.q.map(Dual2SVec64::<N>::from);
    for (i, d) in dofs.iter().enumerate() {
        q[d.index()] = Dual2SVec64::<N>::from(pose.q[d.index()]).derivative(i);
    }
    let m = loop_integral(body, fixed, &q, vary);
    let g = m.v1.unwrap_generic(U1, Const::<N>);
    let h = m.v2.unwrap_generic(Const::<N>, Const::<N>);
    let mut out = MutualJet::value_only(MU0_OVER_4PI * m.re);
    for (i, a) in dofs.iter().enumerate() {
        out.grad[a.index()] = MU0_OVER_4PI * g[i];
        for (j, b) in dofs.iter().enumerate() {
            out.hess[a.index()][b.index()] = MU0_OVER_4PI * 0.5 * (h[(i, j)] + h[(j, i)]);
        }
    }
    out
}

/// $R_z(\theta_z) R_y(\theta_y) R_x(\theta_x)$ in `T`, row-major.
fn rotation<T: Scalar>(rx: T, ry: T, rz: T) -> [[T; 3]; 3] {
    let (sx, cx) = rx.sin_cos();
    let (sy, cy) = ry.sin_cos();
    let (sz, cz) = rz.sin_cos();
    [
        [cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
        [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
        [-sy, cy * sx, cy * cx],
    ]
}

/// Neumann integral (without $\mu_0/4\pi$) of `body` moved by the pose `q` and `fixed`.
fn loop_integral<T: Scalar>(body: &RectLoop, fixed: &RectLoop, q: &[T; 6], vary: bool) -> T {
    let r = rotation(q[3], q[4], q[5]);
    let corners = body.corners().map(|p| {
        let row = |k: usize| q[k] + r[k][0] * p.x + r[k][1] * p.y + r[k][2] * p.z;
        V3::new(row(0), row(1), row(2))
    });
    let fixed_sides = fixed.segments().map(|s| ends(&s));
    let mut sum = T::from(0.0);
    for k in 0..4 {
        sum += side_integral([corners[k], corners[(k + 1) % 4]], &fixed_sides, vary);
    }
    sum
}
