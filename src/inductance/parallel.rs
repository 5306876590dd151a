//! Neumann integral of two parallel straight filaments in closed form (Grover).
//!
//! Put both filaments on a common axis $\hat u$ (the direction of the second one), at
//! perpendicular distance $d$, the first running from axial coordinate $a_1$ to $b_1$ and the
//! second from $a_2$ to $b_2$ (oriented limits: an antiparallel filament has $b < a$). Then
//! $d\mathbf l_1 \cdot d\mathbf l_2 = ds\,dt$ and
//! $$ \int_{a_1}^{b_1}\int_{a_2}^{b_2} \frac{ds\,dt}{\sqrt{(s-t)^2 + d^2}}
//!    = G(b_1 - a_2) - G(a_1 - a_2) - G(b_1 - b_2) + G(a_1 - b_2), $$
//! $$ G(z) = z \,\mathrm{asinh}(z/d) - \sqrt{z^2 + d^2}, $$
//! since $G'' = 1/\sqrt{z^2+d^2}$. For two aligned filaments of length $l$ this is Grover's
//! $2l\,[\mathrm{asinh}(l/d) - \sqrt{1 + d^2/l^2} + d/l]$ (Grover, *Inductance
//! Calculations*, 1946, ch. 5, eq. 1, without the factor $\mu_0/4\pi$).
//!
//! Colinear filaments ($d = 0$): if they do not overlap, every argument $z$ has the same sign
//! and the $\ln d$ parts of $G$ cancel, leaving $G_0(z) = |z| \ln|z| - |z|$; overlapping
//! colinear filaments give `NaN` (the integral diverges).

use super::vec3::{Scalar, V3};

/// Relative perpendicular distance `d / (l1 + l2)` below which a pair is treated as colinear.
const COLINEAR_TOL: f64 = 1e-14;

/// Neumann double integral (without $\mu_0/4\pi$) of the filament `p[0] -> p[1]` and the
/// parallel (or antiparallel) filament `q[0] -> q[1]`.
///
/// The caller guarantees parallelism; the axis is taken from `q` (constant), so the result is
/// exact in `T` for motions that keep the pair parallel (translations).
pub(crate) fn parallel_integral<T: Scalar>(p: [V3<T>; 2], q: [V3<f64>; 2]) -> T {
    let axis = q[1] - q[0];
    let l2 = axis.norm();
    let zero = T::from(0.0);
    if l2 == 0.0 || (p[1] - p[0]).re().norm() == 0.0 {
        return zero;
    }
    let u = axis * (1.0 / l2);
    let q0 = V3::<T>::new(T::from(q[0].x), T::from(q[0].y), T::from(q[0].z));
    let rel_a = p[0] - q0;
    let rel_b = p[1] - q0;
    let a1 = rel_a.dot_f(&u);
    let b1 = rel_b.dot_f(&u);
    // Perpendicular offset, from the mid-point of the first filament.
    let mid = (rel_a + rel_b) * 0.5;
    let w = mid - V3::new(T::from(u.x), T::from(u.y), T::from(u.z)).scale(mid.dot_f(&u));
    let d2 = w.dot(&w);
    let z = [b1, a1, b1 - l2, a1 - l2];
    let c = [1.0, -1.0, -1.0, 1.0];
    let scale = l2 + (b1.re() - a1.re()).abs();
    if d2.re().sqrt() <= COLINEAR_TOL * scale {
        return colinear_sum(&z, &c);
    }
    let d = d2.sqrt();
    let mut sum = zero;
    for (zi, ci) in z.iter().zip(c) {
        let r = (*zi * *zi + d2).sqrt();
        sum += (*zi * (*zi / d).asinh() - r) * ci;
    }
    sum
}

/// The colinear form $\sum_i c_i G_0(z_i)$, or `NaN` if the filaments overlap.
fn colinear_sum<T: Scalar>(z: &[T; 4], c: &[f64; 4]) -> T {
    let all_pos = z.iter().all(|zi| zi.re() >= 0.0);
    let all_neg = z.iter().all(|zi| zi.re() <= 0.0);
    if !(all_pos || all_neg) {
        return T::from(f64::NAN);
    }
    let mut sum = T::from(0.0);
    for (zi, ci) in z.iter().zip(c) {
        if zi.re() != 0.0 {
            let a = zi.abs();
            sum += (a * a.ln() - a) * *ci;
        }
    }
    sum
}

/// Neumann double integral (without $\mu_0/4\pi$) of two aligned, equally oriented parallel
/// filaments of length `l` at distance `d`:
/// $2\,[l\,\mathrm{asinh}(l/d) - \sqrt{l^2+d^2} + d]$.
pub(crate) fn aligned_pair(l: f64, d: f64) -> f64 {
    2.0 * (l * (l / d).asinh() - (l * l + d * d).sqrt() + d)
}
