//! Pose jets of loops in planes `y = const` (sidewall loops) by the horizontal routes of
//! [`super::mutual_jet`], after exchanging the y and z axes.
//!
//! # Equations
//! The exchange $S: (x, y, z) \mapsto (x, z, y)$ is orthogonal ($S = S^T = S^{-1}$,
//! $\det S = -1$). Neumann's integrand $d\mathbf l_1\cdot d\mathbf l_2/|\mathbf r_1 - \mathbf r_2|$
//! is invariant under any orthogonal map applied to both circuits, so
//! $M(A, B) = M(SA, SB)$. A rectangle in a plane `y = const` with sides along x and z is, under
//! $S$, a horizontal rectangle with sides along x and y: a [`RectLoop`] (with the circulation
//! the caller states).
//!
//! A body point sits at $\mathbf p_w = \mathbf t + R(\theta)\,\mathbf p_b$ with
//! $R = R_z(c)R_y(b)R_x(a)$ about the body origin (module `geometry`), so
//! $S\mathbf p_w = S\mathbf t + (SRS)(S\mathbf p_b)$: the exchanged body loop $S\,\text{body}$
//! moves by the translation $S\mathbf t = (x, z, y)$ and the rotation $SRS$. Conjugation by a
//! reflection maps a rotation about $\mathbf n$ by $\varphi$ to the rotation about
//! $S\mathbf n$ by $-\varphi$:
//! $$ S R_x(a) S = R_x(-a),\quad S R_y(b) S = R_z(-b),\quad S R_z(c) S = R_y(-c),\qquad
//!    SRS = R_y(-c)\,R_z(-b)\,R_x(-a) . $$
//! The horizontal routes parametrise $R_z(\gamma)R_y(\beta)R_x(\alpha)$: the order of the first
//! two factors differs. With the generators $L_k$ ($[L_y, L_z] = L_x$) and
//! Baker-Campbell-Hausdorff to second order,
//! $e^{-cL_y}e^{-bL_z} = e^{bc\,L_x}\,e^{-bL_z}e^{-cL_y} + O(3)$, and the second-order factor
//! commutes with the first-order ones up to third order, so
//! $$ SRS = R_z(-b)\,R_y(-c)\,R_x(-a + bc) + O(|\theta|^3) :\qquad
//!    \alpha = -a + bc,\quad \beta = -c,\quad \gamma = -b . $$
//! With $F(x', y', z', \alpha, \beta, \gamma)$ the jet of the exchanged loops and
//! $G(\mathbf q) = M$ the wanted one, at the reference attitude $\theta = 0$:
//! $$ \partial_i G = s_i\,\partial_{\pi(i)} F,\qquad
//!    \partial^2_{ij} G = s_i s_j\,\partial^2_{\pi(i)\pi(j)} F \;+\;
//!    [\{i, j\} = \{\theta_y, \theta_z\}]\;\partial_\alpha F , $$
//! with $\pi = (x, z, y, \alpha, \gamma, \beta)$ and $s = (+, +, +, -, -, -)$ for
//! $(x, y, z, \theta_x, \theta_y, \theta_z)$. The last term (the commutator of pitch and yaw, a
//! first-order roll) needs $\partial_\alpha F$, so roll is added to the exchanged request when
//! pitch and yaw Hessians are wanted and masked out of the result.
//!
//! At a rotated pose the ordering term enters every order and this route declines (`None`):
//! callers use the general dual-number route ([`super::circuit_jet`]) there.
//!
//! The exchanged loops go through [`super::mutual_jet`]: the closed-form translation route
//! (module `fast`) and the closed-form six-dof attitude route (module `attitude`) at the
//! reference attitude, which agree with the dual-number kernel to ~1e-12 relative.

use super::jet::{mutual_jet, JetOrder, MutualJet};
use crate::geometry::{Dof, Pose, RectLoop};

/// For each pose coordinate `i`: the exchanged frame's coordinate `π(i)` and the sign `s_i`
/// (module docs).
const EXCHANGED: [(Dof, f64); 6] = [
    (Dof::X, 1.0),
    (Dof::Z, 1.0),
    (Dof::Y, 1.0),
    (Dof::Roll, -1.0),
    (Dof::Yaw, -1.0),
    (Dof::Pitch, -1.0),
];

/// Jet of the mutual inductance of the y-z exchanged images of `body` (body frame, moved by
/// `pose`) and `fixed` (world frame), in the pose coordinates `dofs` with the semantics of
/// [`super::mutual_jet`] (repeats ignored, 0 for unlisted coordinates, symmetric Hessian).
///
/// `body` and `fixed` are the exchanged loops: the circuits whose jet is returned are
/// $S\,$`body` and $S\,$`fixed` (rectangles in planes `y = const`), each with the
/// circulation of the [`RectLoop`] carried over by $S$. `None` for a rotated pose (module
/// docs).
pub fn exchanged_jet(
    body: &RectLoop,
    fixed: &RectLoop,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> Option<MutualJet> {
    if !pose.is_unrotated() {
        return None;
    }
    let q = pose.q;
    let exchanged_pose = Pose {
        q: [q[0], q[2], q[1], 0.0, 0.0, 0.0],
    };
    let mut wanted = [false; 6];
    for d in dofs {
        wanted[d.index()] = true;
    }
    let commutator =
        order == JetOrder::Hessian && wanted[Dof::Pitch.index()] && wanted[Dof::Yaw.index()];
    let mut request = [Dof::X; 6];
    let mut n = 0;
    for (i, &(d, _)) in EXCHANGED.iter().enumerate() {
        if wanted[i] || (commutator && d == Dof::Roll) {
            request[n] = d;
            n += 1;
        }
    }
    let f = mutual_jet(body, fixed, &exchanged_pose, &request[..n], order);
    let mut out = MutualJet {
        value: f.value,
        grad: [0.0; 6],
        hess: [[0.0; 6]; 6],
    };
    for (i, &(pi, si)) in EXCHANGED.iter().enumerate() {
        if !wanted[i] {
            continue;
        }
        out.grad[i] = si * f.grad[pi.index()];
        for (j, &(pj, sj)) in EXCHANGED.iter().enumerate() {
            if wanted[j] {
                out.hess[i][j] = si * sj * f.hess[pi.index()][pj.index()];
            }
        }
    }
    if commutator {
        let (p, y) = (Dof::Pitch.index(), Dof::Yaw.index());
        let roll_slope = f.grad[Dof::Roll.index()];
        out.hess[p][y] += roll_slope;
        out.hess[y][p] += roll_slope;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Rotation3, Vector3};

    fn rz_ry_rx(a: f64, b: f64, c: f64) -> Matrix3<f64> {
        let r = |axis: Vector3<f64>, t: f64| {
            *Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), t).matrix()
        };
        r(Vector3::z(), c) * r(Vector3::y(), b) * r(Vector3::x(), a)
    }

    /// `S R(a, b, c) S = R(-a + bc, -c, -b) + O(ε³)`: the residual falls by 8 per halving.
    #[test]
    fn exchanged_rotation_is_reordered_to_second_order() {
        let s = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0);
        let residual = |eps: f64| {
            let (a, b, c) = (0.7 * eps, -1.3 * eps, 0.9 * eps);
            let lhs = s * rz_ry_rx(a, b, c) * s;
            (lhs - rz_ry_rx(-a + b * c, -c, -b)).norm()
        };
        let (r1, r2) = (residual(1e-2), residual(5e-3));
        assert!(r1 < 1e-5, "{r1}");
        let ratio = r1 / r2;
        assert!((ratio - 8.0).abs() < 0.5, "ratio {ratio}");
        // Without the commutator term the residual is second order.
        let plain = |eps: f64| {
            let (a, b, c) = (0.7 * eps, -1.3 * eps, 0.9 * eps);
            (s * rz_ry_rx(a, b, c) * s - rz_ry_rx(-a, -c, -b)).norm()
        };
        assert!((plain(1e-2) / plain(5e-3) - 4.0).abs() < 0.5);
    }
}
