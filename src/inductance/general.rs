//! Neumann integral of two straight filaments in any relative position: inner integral in
//! closed form, outer Gauss-Legendre quadrature on graded panels.
//!
//! With $I(\mathbf P) = \int ds/|\mathbf P - \mathbf r(s)|$ the closed-form potential of the
//! inner filament (unit direction $\hat u$, module `line_potential`) and the outer filament
//! $\mathbf P(\sigma) = \mathbf p_0 + \sigma\,\mathbf d$, $\sigma\in[0,1]$:
//! $$ \int\!\!\int \frac{d\mathbf l_1\cdot d\mathbf l_2}{r}
//!   = (\mathbf d\cdot\hat u)\,F(\mathbf p_0, \mathbf d),\qquad
//!   F = \int_0^1 I(\mathbf p_0 + \sigma\mathbf d)\,d\sigma . $$
//!
//! Derivatives: the moving filament is always the outer one. The quadrature accumulates, in
//! `f64`, $F$ and its exact first and second derivatives in $(\mathbf p_0, \mathbf d)$,
//! $$ \partial_{\mathbf p_0}F = \int\nabla I,\quad \partial_{\mathbf d}F = \int\sigma\nabla I,
//!   \quad \partial^2_{\mathbf p_0\mathbf p_0}F = \int\nabla^2 I,\quad
//!   \partial^2_{\mathbf p_0\mathbf d}F = \int\sigma\nabla^2 I,\quad
//!   \partial^2_{\mathbf d\mathbf d}F = \int\sigma^2\nabla^2 I, $$
//! and the dual-number value is then the second-order Taylor polynomial of $F$ in the dual
//! parts of $(\mathbf p_0, \mathbf d)$, which is exact in (hyper-)dual arithmetic. So the cost
//! per quadrature node does not grow with the number of differentiated coordinates; the
//! coefficients of all general pairs of one moving side,
//! $\Phi = \sum_j (\mathbf d\cdot\hat u_j) F_j$, are summed in `f64` and lifted once. For
//! plain `f64` the shorter filament is taken as the outer one.
//!
//! Quadrature error: as a function of complex $\sigma$, $I$ is singular exactly where
//! $|\mathbf P(\sigma) - \mathbf r(s)|^2 = 0$ for some real $s$; the distance from a real
//! point to that set is the Euclidean distance $D$ from $\mathbf P$ to the inner filament.
//! A panel of half-length $h$ (in metres) is accepted when $D(\text{mid}) \ge 2h$, so every
//! singularity lies at least $h$ from the panel and outside the Bernstein ellipse
//! $\rho = 1 + \sqrt 2$; with 16 nodes the error factor is $\rho^{-32} \approx 6\cdot10^{-13}$.
//! Panels are bisected until accepted, which grades them toward the closest approach.
//! Touching or intersecting filaments (minimum distance 0) give `NaN`.

use super::gauss::kernel_rule;
use super::line_potential::{potential, potential_jet};
use super::vec3::{point_segment_distance, segment_segment_distance, Scalar, V3};

/// Deepest bisection level of the panel refinement (panel length `2^-MAX_DEPTH` of the filament).
const MAX_DEPTH: u32 = 40;

/// Relative minimum distance `dmin / (l1 + l2)` below which filaments count as touching.
const TOUCH_TOL: f64 = 1e-12;

/// Sum of the Neumann double integrals of `moving` with each filament of `fixed`. For dual
/// scalars the Taylor coefficients of all pairs are added in `f64` and lifted to `T` once.
pub(crate) fn general_side<T: Scalar>(
    moving: [V3<T>; 2],
    fixed: impl Iterator<Item = [V3<f64>; 2]>,
) -> T {
    let mr = [moving[0].re(), moving[1].re()];
    if T::NDERIV == 0 {
        return T::from(fixed.map(|f| value_integral(mr, f)).sum::<f64>());
    }
    let second = T::NDERIV >= 2;
    let mut side = SideTaylor::default();
    for f in fixed {
        side.add_pair(mr, f, second);
    }
    side.lift(moving[0], moving[1] - moving[0], second)
}

/// Value-only kernel with `f64` geometry, the shorter filament outer.
fn value_integral(p: [V3<f64>; 2], q: [V3<f64>; 2]) -> f64 {
    let (lp, lq) = ((p[1] - p[0]).norm(), (q[1] - q[0]).norm());
    if lp == 0.0 || lq == 0.0 {
        return 0.0;
    }
    if segment_segment_distance(p, q) <= TOUCH_TOL * (lp + lq) {
        return f64::NAN;
    }
    let (outer, inner, l_inner) = if lp <= lq { (p, q, lq) } else { (q, p, lp) };
    let dir = outer[1] - outer[0];
    let panels = Panels { outer, inner };
    let mut sum = 0.0;
    panels.nodes(0.0, 1.0, 0, &mut |sigma, w| {
        sum += w * potential(&(outer[0] + dir * sigma), &inner[0], &inner[1], l_inner);
    });
    dir.dot(&(inner[1] - inner[0])) / l_inner * sum
}

/// Value, gradient and Hessian in $(\mathbf p_0, \mathbf d)$ (6 coordinates) of
/// $\Phi = \sum_{\text{pairs}} (\mathbf d\cdot\hat u_j) F_j(\mathbf p_0, \mathbf d)$.
#[derive(Default)]
struct SideTaylor {
    value: f64,
    grad: [f64; 6],
    hess: [[f64; 6]; 6],
}

impl SideTaylor {
    /// Adds the pair of the outer filament `outer` with the inner filament `inner`.
    #[allow(clippy::needless_range_loop)] // index arithmetic over matrix blocks
    fn add_pair(&mut self, outer: [V3<f64>; 2], inner: [V3<f64>; 2], second: bool) {
        let dir = outer[1] - outer[0];
        let l_inner = (inner[1] - inner[0]).norm();
        let (lo, scale) = (dir.norm(), dir.norm() + l_inner);
        if lo == 0.0 || l_inner == 0.0 {
            return;
        }
        if segment_segment_distance(outer, inner) <= TOUCH_TOL * scale {
            self.value = f64::NAN;
            return;
        }
        let u = (inner[1] - inner[0]) * (1.0 / l_inner);
        let uv = [u.x, u.y, u.z];
        let m = SideTaylor::pair_moments(outer, inner, l_inner, second);
        let c = dir.dot(&u);
        self.value += c * m.value;
        for i in 0..3 {
            self.grad[i] += c * m.grad[i];
            self.grad[i + 3] += c * m.grad[i + 3] + uv[i] * m.value;
        }
        if second {
            for i in 0..6 {
                for j in 0..6 {
                    let mut h = c * m.hess[i][j];
                    if i >= 3 {
                        h += uv[i - 3] * m.grad[j];
                    }
                    if j >= 3 {
                        h += m.grad[i] * uv[j - 3];
                    }
                    self.hess[i][j] += h;
                }
            }
        }
    }

    /// $F = \int_0^1 I\,d\sigma$ of one pair and its derivatives in $(\mathbf p_0, \mathbf d)$.
    fn pair_moments(
        outer: [V3<f64>; 2],
        inner: [V3<f64>; 2],
        l_inner: f64,
        second: bool,
    ) -> SideTaylor {
        let dir = outer[1] - outer[0];
        let panels = Panels { outer, inner };
        let mut m = SideTaylor::default();
        panels.nodes(0.0, 1.0, 0, &mut |sigma, w| {
            let jet = potential_jet(
                &(outer[0] + dir * sigma),
                &inner[0],
                &inner[1],
                l_inner,
                second,
            );
            m.value += w * jet.value;
            let ws = w * sigma;
            for i in 0..3 {
                m.grad[i] += w * jet.grad[i];
                m.grad[i + 3] += ws * jet.grad[i];
                if second {
                    for j in 0..3 {
                        let h = jet.hess[i][j];
                        m.hess[i][j] += w * h;
                        m.hess[i][j + 3] += ws * h;
                        m.hess[i + 3][j + 3] += ws * sigma * h;
                    }
                }
            }
        });
        for i in 0..3 {
            for j in 0..3 {
                m.hess[i + 3][j] = m.hess[j][i + 3];
            }
        }
        m
    }

    /// $\Phi(\mathbf p_0, \mathbf d)$ in `T`: the Taylor polynomial in the dual parts.
    fn lift<T: Scalar>(&self, p0: V3<T>, dir: V3<T>, second: bool) -> T {
        let nil = |v: T| v - T::from(v.re());
        let x = [
            nil(p0.x),
            nil(p0.y),
            nil(p0.z),
            nil(dir.x),
            nil(dir.y),
            nil(dir.z),
        ];
        let mut out = T::from(self.value);
        for i in 0..6 {
            let mut slope = T::from(self.grad[i]);
            if second {
                for (j, xj) in x.iter().enumerate().skip(i) {
                    let h = if j == i {
                        0.5 * self.hess[i][j]
                    } else {
                        self.hess[i][j]
                    };
                    slope += *xj * h;
                }
            }
            out += x[i] * slope;
        }
        out
    }
}

/// Real geometry that decides the panel refinement.
struct Panels {
    outer: [V3<f64>; 2],
    inner: [V3<f64>; 2],
}

impl Panels {
    /// Calls `f(sigma, weight)` for every node of the accepted panels of `[lo, hi]`.
    fn nodes<F: FnMut(f64, f64)>(&self, lo: f64, hi: f64, depth: u32, f: &mut F) {
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let step = self.outer[1] - self.outer[0];
        let centre = self.outer[0] + step * mid;
        let dist = point_segment_distance(&centre, &self.inner[0], &self.inner[1]);
        if dist >= 2.0 * half * step.norm() || depth >= MAX_DEPTH {
            let rule = kernel_rule();
            for (x, w) in rule.nodes.iter().zip(&rule.weights) {
                f(mid + half * x, half * w);
            }
        } else {
            self.nodes(lo, mid, depth + 1, f);
            self.nodes(mid, hi, depth + 1, f);
        }
    }
}
