//! Fast path of the pose jet: unrotated vehicle, translational coordinates only.
//!
//! Both loops have their sides along x and y and translations keep them so; only the
//! x-x and y-y side pairs couple (x-y pairs are perpendicular: 0 with all derivatives).
//! For a pair with axial arguments $z_i$ (coefficients $c_i = +1, -1, -1, +1$, module
//! `parallel`) and perpendicular offset $\mathbf e = (e_1, e_2)$, $d = |\mathbf e|$,
//! $R_i = \sqrt{z_i^2 + d^2}$, the Neumann integral is $\sum_i c_i G(z_i, \mathbf e)$ with
//! $G = z\,\mathrm{asinh}(z/d) - R$ and, exactly,
//! $$ G_z = \mathrm{asinh}(z/d),\quad G_{e_k} = -\frac{R e_k}{d^2},\quad
//!    G_{zz} = \frac1R,\quad G_{z e_k} = -\frac{z e_k}{d^2 R}, $$
//! $$ G_{e_j e_k} = -\frac{e_j e_k}{R d^2} - \frac{R\,\delta_{jk}}{d^2} +
//!    \frac{2 R e_j e_k}{d^4} $$
//! (harmonic: $G_{zz} + G_{e_1e_1} + G_{e_2e_2} = 0$). The axial coordinate moves with the
//! translation along the side, $e_1$ with the other in-plane translation, $e_2$ with the
//! gap, all with unit slope, so these are the derivatives with respect to $(x, y, z)$ after a
//! permutation. $\mathrm{asinh}(z/d) = \mathrm{sign}(z)\,[\ln(|z| + R) - \ln d]$, exact to an
//! absolute $\sim\epsilon$, which is all the sums need. Per loop pair: 8 side pairs, 32 square
//! roots and 40 logarithms.
//!
//! Colinear side pairs ($d = 0$, coplanar loops sharing a side line): the value uses the
//! colinear form of module `parallel`; derivatives are then `NaN`.

use super::parallel::parallel_integral;
use super::vec3::V3;
use super::MU0_OVER_4PI;
use crate::geometry::RectLoop;
use nalgebra::{Point3, Vector3};

/// Value, gradient and Hessian of $M$ in the translation $(x, y, z)$.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct TranslationJet {
    pub value: f64,
    pub grad: [f64; 3],
    pub hess: [[f64; 3]; 3],
}

/// One orientation (x-x or y-y) of side pairs. `axial` are the four $z_i$; `body` and
/// `fixed` hold (position across the side direction, orientation sign) of the two sides of
/// each loop; `dz` is the height difference. Derivatives come in the local order
/// (axial, across, height).
fn side_pairs(
    axial: [f64; 4],
    body: [(f64, f64); 2],
    fixed: [(f64, f64); 2],
    dz: f64,
    jet: &mut TranslationJet,
    derivs: bool,
) {
    const C: [f64; 4] = [1.0, -1.0, -1.0, 1.0];
    for (pb, sb) in body {
        for (pf, sf) in fixed {
            let sign = sb * sf;
            let (e1, e2) = (pb - pf, dz);
            let d2 = e1 * e1 + e2 * e2;
            if d2 == 0.0 {
                jet.value += sign * colinear_value(axial);
                if derivs {
                    jet.grad = [f64::NAN; 3];
                    jet.hess = [[f64::NAN; 3]; 3];
                }
                continue;
            }
            let ln_d = 0.5 * d2.ln();
            let (mut sg, mut sa, mut sr, mut sri, mut szri) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (z, c) in axial.into_iter().zip(C) {
                let r = (z * z + d2).sqrt();
                let az = z.abs();
                let asinh = ((az + r).ln() - ln_d).copysign(z);
                sg += c * (z * asinh - r);
                if derivs {
                    let inv_r = 1.0 / r;
                    sa += c * asinh;
                    sr += c * r;
                    sri += c * inv_r;
                    szri += c * z * inv_r;
                }
            }
            jet.value += sign * sg;
            if derivs {
                let inv_d2 = 1.0 / d2;
                let e = [e1, e2];
                jet.grad[0] += sign * sa;
                jet.hess[0][0] += sign * sri;
                for j in 0..2 {
                    jet.grad[j + 1] -= sign * sr * e[j] * inv_d2;
                    jet.hess[0][j + 1] -= sign * szri * e[j] * inv_d2;
                    for k in 0..2 {
                        let delta = if j == k { sr * inv_d2 } else { 0.0 };
                        let ee = e[j] * e[k] * inv_d2;
                        jet.hess[j + 1][k + 1] +=
                            sign * (-ee * sri - delta + 2.0 * sr * ee * inv_d2);
                    }
                }
            }
        }
    }
}

/// $\sum_i c_i G_0(z_i)$ for a colinear side pair (`NaN` if the sides overlap).
fn colinear_value(axial: [f64; 4]) -> f64 {
    // Reuse the parallel kernel on an equivalent pair along x: sides [z2, z1] and [0, 0 + l].
    let (b1, a1, l2) = (axial[0], axial[1], axial[0] - axial[2]);
    let p = [V3::new(a1, 0.0, 0.0), V3::new(b1, 0.0, 0.0)];
    let q = [V3::new(0.0, 0.0, 0.0), V3::new(l2, 0.0, 0.0)];
    parallel_integral::<f64>(p, q)
}

/// The four axial arguments $z_i$ for intervals `[b0, b1]` (body side) and `[f0, f1]` (fixed).
fn axial_args(body_mid: f64, body_half: f64, fixed_mid: f64, fixed_half: f64) -> [f64; 4] {
    let (b0, b1) = (body_mid - body_half, body_mid + body_half);
    let (f0, f1) = (fixed_mid - fixed_half, fixed_mid + fixed_half);
    [b1 - f0, b0 - f0, b1 - f1, b0 - f1]
}

/// Jet of $M$ (H) in the translation for `body` moved by `t` without rotation, against
/// `fixed`. With `derivs == false` only the value is computed.
pub(crate) fn translation_jet(
    body: &RectLoop,
    fixed: &RectLoop,
    t: [f64; 3],
    derivs: bool,
) -> TranslationJet {
    let b = body.center + Vector3::from(t);
    let f: Point3<f64> = fixed.center;
    let (hxb, hyb) = (0.5 * body.length_x, 0.5 * body.width_y);
    let (hxf, hyf) = (0.5 * fixed.length_x, 0.5 * fixed.width_y);
    let dz = b.z - f.z;
    // x-directed sides: bottom (-y side, +x direction) and top (+y side, -x direction).
    let mut xx = TranslationJet::default();
    let ax = axial_args(b.x, hxb, f.x, hxf);
    side_pairs(
        ax,
        [(b.y - hyb, 1.0), (b.y + hyb, -1.0)],
        [(f.y - hyf, 1.0), (f.y + hyf, -1.0)],
        dz,
        &mut xx,
        derivs,
    );
    // y-directed sides: right (+x side, +y direction) and left (-x side, -y direction).
    let mut yy = TranslationJet::default();
    let ay = axial_args(b.y, hyb, f.y, hyf);
    side_pairs(
        ay,
        [(b.x + hxb, 1.0), (b.x - hxb, -1.0)],
        [(f.x + hxf, 1.0), (f.x - hxf, -1.0)],
        dz,
        &mut yy,
        derivs,
    );
    combine(&xx, &yy)
}

/// Sum of the two orientations in world order: x-x local (axial, across, height) is
/// (x, y, z); y-y local is (y, x, z). Scaled by $\mu_0/4\pi$, Hessian symmetrised.
#[allow(clippy::needless_range_loop)] // index arithmetic over matrix blocks
fn combine(xx: &TranslationJet, yy: &TranslationJet) -> TranslationJet {
    const PERM_YY: [usize; 3] = [1, 0, 2];
    let mut out = TranslationJet {
        value: MU0_OVER_4PI * (xx.value + yy.value),
        ..Default::default()
    };
    for (i, &pi) in PERM_YY.iter().enumerate() {
        out.grad[i] += xx.grad[i];
        out.grad[pi] += yy.grad[i];
        for j in i..3 {
            out.hess[i][j] += xx.hess[i][j];
            let pj = PERM_YY[j];
            let (r, c) = if pi <= pj { (pi, pj) } else { (pj, pi) };
            out.hess[r][c] += yy.hess[i][j];
        }
    }
    for i in 0..3 {
        out.grad[i] *= MU0_OVER_4PI;
        for j in i..3 {
            out.hess[i][j] *= MU0_OVER_4PI;
            out.hess[j][i] = out.hess[i][j];
        }
    }
    out
}
