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
//! roots and 40 logarithms; 16 and 22 for loops centred on the same line along x (mirror
//! pairs, [`translation_jet`]).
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

/// One orientation (x-x or y-y) of side pairs: the axial arguments `(z_i, c_i)` and the side
/// pairs `(e_1, w)` (across offset, orientation signs times multiplicity), `dz` the height
/// difference. Derivatives come in the local order (axial, across, height).
///
/// `mirrored_axial`: the arguments stand for the pairs `±z_i` (loops centred on the same line
/// across the sides, see [`translation_jet`]), so the sums of the odd functions `asinh(z/d)` and
/// `z / R` vanish and are not formed; the weights `c_i` then carry the factor 2.
fn side_pairs(
    axial: &[(f64, f64)],
    pairs: &[(f64, f64)],
    dz: f64,
    mirrored_axial: bool,
    jet: &mut TranslationJet,
    derivs: bool,
) {
    for &(e1, sign) in pairs {
        let e2 = dz;
        let d2 = e1 * e1 + e2 * e2;
        if d2 == 0.0 {
            // Only reached by the general (unmirrored) call: the mirrored one needs dz != 0.
            let z = [axial[0].0, axial[1].0, axial[2].0, axial[3].0];
            jet.value += sign * colinear_value(z);
            if derivs {
                jet.grad = [f64::NAN; 3];
                jet.hess = [[f64::NAN; 3]; 3];
            }
            continue;
        }
        let ln_d = 0.5 * d2.ln();
        let (mut sg, mut sa, mut sr, mut sri, mut szri) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(z, c) in axial {
            let r = (z * z + d2).sqrt();
            let az = z.abs();
            let asinh = ((az + r).ln() - ln_d).copysign(z);
            sg += c * (z * asinh - r);
            if derivs {
                let inv_r = 1.0 / r;
                sr += c * r;
                sri += c * inv_r;
                if !mirrored_axial {
                    sa += c * asinh;
                    szri += c * z * inv_r;
                }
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
                    jet.hess[j + 1][k + 1] += sign * (-ee * sri - delta + 2.0 * sr * ee * inv_d2);
                }
            }
        }
    }
}

/// Zero the entries of a jet that are odd in the across offset `e_1` (local index 1): the
/// side pairs came as `±e_1` with equal weights, so these sums vanish exactly.
fn drop_odd_across(jet: &mut TranslationJet) {
    jet.grad[1] = 0.0;
    jet.hess[0][1] = 0.0;
    jet.hess[1][0] = 0.0;
    jet.hess[1][2] = 0.0;
    jet.hess[2][1] = 0.0;
}

/// $\sum_i c_i G_0(z_i)$ for a colinear side pair (`NaN` if the sides overlap).
fn colinear_value(axial: [f64; 4]) -> f64 {
    // Reuse the parallel kernel on an equivalent pair along x: sides [z2, z1] and [0, 0 + l].
    let (b1, a1, l2) = (axial[0], axial[1], axial[0] - axial[2]);
    let p = [V3::new(a1, 0.0, 0.0), V3::new(b1, 0.0, 0.0)];
    let q = [V3::new(0.0, 0.0, 0.0), V3::new(l2, 0.0, 0.0)];
    parallel_integral::<f64>(p, q)
}

/// The four axial arguments $z_i$ with their coefficients $c_i$ for intervals `[b0, b1]`
/// (body side) and `[f0, f1]` (fixed).
fn axial_args(body_mid: f64, body_half: f64, fixed_mid: f64, fixed_half: f64) -> [(f64, f64); 4] {
    let (b0, b1) = (body_mid - body_half, body_mid + body_half);
    let (f0, f1) = (fixed_mid - fixed_half, fixed_mid + fixed_half);
    [
        (b1 - f0, 1.0),
        (b0 - f0, -1.0),
        (b1 - f1, -1.0),
        (b0 - f1, 1.0),
    ]
}

/// The four side pairs `(e_1, sign)` of the body sides `b` and fixed sides `f`, each given as
/// (position across the side direction, orientation sign), body-major.
fn across_pairs(b: [(f64, f64); 2], f: [(f64, f64); 2]) -> [(f64, f64); 4] {
    [
        (b[0].0 - f[0].0, b[0].1 * f[0].1),
        (b[0].0 - f[1].0, b[0].1 * f[1].1),
        (b[1].0 - f[0].0, b[1].1 * f[0].1),
        (b[1].0 - f[1].0, b[1].1 * f[1].1),
    ]
}

/// Jet of $M$ (H) in the translation for `body` moved by `t` without rotation, against
/// `fixed`. With `derivs == false` only the value is computed.
///
/// When the two loops are centred on the same line along x (equal `y`, the report's cases and
/// every coil row under its magnet row) and not coplanar, the side pairs come in mirror pairs:
/// the x-directed sides at `±e_1` (equal signs), the axial arguments of the y-directed sides at
/// `±z_i` (equal coefficients). Each mirror pair is evaluated once with weight 2 and the odd
/// sums (the y derivative and its mixed terms, exactly zero by symmetry) are not formed:
/// 22 logarithms and 16 square roots per loop pair instead of 40 and 32, same value to
/// round-off (`tests::mirrored_path_equals_general_path`).
pub(crate) fn translation_jet(
    body: &RectLoop,
    fixed: &RectLoop,
    t: [f64; 3],
    derivs: bool,
) -> TranslationJet {
    jet_with(body, fixed, t, derivs, true)
}

/// [`translation_jet`], with the mirror-pair evaluation allowed or not (tests compare both).
fn jet_with(
    body: &RectLoop,
    fixed: &RectLoop,
    t: [f64; 3],
    derivs: bool,
    allow_mirror: bool,
) -> TranslationJet {
    let b = body.center + Vector3::from(t);
    let f: Point3<f64> = fixed.center;
    let (hxb, hyb) = (0.5 * body.length_x, 0.5 * body.width_y);
    let (hxf, hyf) = (0.5 * fixed.length_x, 0.5 * fixed.width_y);
    let dz = b.z - f.z;
    // x-directed sides: bottom (-y side, +x direction) and top (+y side, -x direction); their
    // axial arguments along x.
    let ax = axial_args(b.x, hxb, f.x, hxf);
    // y-directed sides: right (+x side, +y direction) and left (-x side, -y direction).
    let y_pairs = across_pairs(
        [(b.x + hxb, 1.0), (b.x - hxb, -1.0)],
        [(f.x + hxf, 1.0), (f.x - hxf, -1.0)],
    );
    let mut xx = TranslationJet::default();
    let mut yy = TranslationJet::default();
    if allow_mirror && b.y == f.y && dz != 0.0 {
        // Mirror pairs (see above): the x-x pairs are `e_1 = ±(hyb - hyf)` (sign +1) and
        // `±(hyb + hyf)` (sign -1); the y-y arguments `±(hyb + hyf)` (c = +1) and
        // `±(hyb - hyf)` (c = -1).
        let x_half = [(hyb - hyf, 2.0), (hyb + hyf, -2.0)];
        side_pairs(&ax, &x_half, dz, false, &mut xx, derivs);
        drop_odd_across(&mut xx);
        let y_half = [(hyb + hyf, 2.0), (hyb - hyf, -2.0)];
        side_pairs(&y_half, &y_pairs, dz, true, &mut yy, derivs);
    } else {
        let x_pairs = across_pairs(
            [(b.y - hyb, 1.0), (b.y + hyb, -1.0)],
            [(f.y - hyf, 1.0), (f.y + hyf, -1.0)],
        );
        side_pairs(&ax, &x_pairs, dz, false, &mut xx, derivs);
        side_pairs(
            &axial_args(b.y, hyb, f.y, hyf),
            &y_pairs,
            dz,
            false,
            &mut yy,
            derivs,
        );
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn loop_at(x: f64, y: f64, z: f64, length_x: f64, width_y: f64) -> RectLoop {
        RectLoop::new(Point3::new(x, y, z), length_x, width_y)
    }

    /// The mirror-pair evaluation equals the eight-pair sum to round-off: 1e-13 of the largest
    /// entry of each kind (value, gradient, Hessian), over offsets along x, gaps, and body loops
    /// narrower, wider and as wide as the coil; the y gradient and its mixed terms, exactly 0 on
    /// the mirrored route, are round-off on the general one.
    #[test]
    fn mirrored_path_equals_general_path() {
        let coil = loop_at(0.0, 0.3, 0.0, 0.6, 0.5);
        let max_abs = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0_f64, |a, b| a.max(b.abs()));
        for (length, width) in [(1.5, 0.5), (1.5, 0.3), (0.4, 0.8), (0.6, 0.5)] {
            let body = loop_at(0.0, 0.3, 0.0, length, width);
            for &gap in &[0.05, 0.15, 0.4] {
                let ts: Vec<[f64; 3]> = (-40..=40).map(|k| [0.037 * k as f64, 0.0, gap]).collect();
                let mirrored: Vec<_> = ts
                    .iter()
                    .map(|&t| jet_with(&body, &coil, t, true, true))
                    .collect();
                let general: Vec<_> = ts
                    .iter()
                    .map(|&t| jet_with(&body, &coil, t, true, false))
                    .collect();
                let vmax = max_abs(&mut general.iter().map(|g| g.value));
                let gmax = max_abs(&mut general.iter().flat_map(|g| g.grad));
                let hmax = max_abs(&mut general.iter().flat_map(|g| g.hess.into_iter().flatten()));
                for (k, (m, g)) in mirrored.iter().zip(&general).enumerate() {
                    let at = format!("loop {length} x {width}, gap {gap}, offset {k}");
                    assert!((m.value - g.value).abs() <= 1e-13 * vmax, "{at}");
                    for i in 0..3 {
                        assert!(
                            (m.grad[i] - g.grad[i]).abs() <= 1e-13 * gmax,
                            "{at} grad[{i}]"
                        );
                        for j in 0..3 {
                            let d = (m.hess[i][j] - g.hess[i][j]).abs();
                            assert!(d <= 1e-13 * hmax, "{at} hess[{i}][{j}]: {d:e}");
                        }
                    }
                    assert_eq!(m.grad[1], 0.0);
                    assert_eq!(m.hess[0][1], 0.0);
                    assert_eq!(m.hess[1][2], 0.0);
                    // The value alone takes the same route.
                    let v = jet_with(&body, &coil, ts[k], false, true);
                    assert_eq!(v.value, m.value, "{at}");
                }
            }
        }
    }
}
