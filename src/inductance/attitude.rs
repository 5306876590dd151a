//! Exact six-dof pose jets at the reference attitude: value, gradient and Hessian of the
//! mutual inductance in `(x, y, z, θx, θy, θz)` for an unrotated pose, in closed form.
//!
//! Both loops are horizontal rectangles with sides along x and y (the model's magnets over its
//! coils), at heights differing by `h ≠ 0`. The translation fast path (module `fast`) covers
//! translations; rotations turn the sides out of parallel (yaw) or out of plane (roll, pitch),
//! so here every side pair is differentiated with respect to its end points.
//!
//! # Equations
//! Moving side (body frame start `A_b`, direction `D_b`; world start `a = t + R A_b`, direction
//! `d = R D_b`), fixed side with unit direction `û` and line potential
//! $I(\mathbf P) = \int ds/|\mathbf P - \mathbf r(s)|$ (module `line_potential`):
//! $$ N = (\mathbf d\cdot\hat u)\,F(\mathbf a, \mathbf d),\qquad
//!    F = \int_0^1 I(\mathbf a + \sigma\mathbf d)\,d\sigma , $$
//! $$ \partial_{\mathbf a} N = c\,\mathbf m_0,\quad \partial_{\mathbf d} N = \hat u F + c\,\mathbf m_1,
//!    \quad \partial^2_{\mathbf{aa}} N = c\,M_0,\quad
//!    \partial^2_{\mathbf{ad}} N = \mathbf m_0 \hat u^T + c\,M_1,\quad
//!    \partial^2_{\mathbf{dd}} N = \hat u\mathbf m_1^T + \mathbf m_1\hat u^T + c\,M_2 , $$
//! with $c = \mathbf d\cdot\hat u$ and the moments along the side at the pose
//! $\mathbf m_k = \int_0^1 \sigma^k\nabla I\,d\sigma$, $M_k = \int_0^1\sigma^k\nabla^2 I\,d\sigma$.
//! At the reference attitude a side pair is either perpendicular ($c = 0$: only $F$,
//! $\mathbf m_0$, $\mathbf m_1$ enter) or parallel, and every moment is in closed form:
//!
//! **Local frame** of the fixed side on the interval $[s_0, s_1]$ of its axis: axial
//! coordinate $\zeta$, horizontal offset $e_1$, height $e_2 = h$, $\rho = |\mathbf e|$. Per end,
//! $w = \zeta - s_e$, $R = \sqrt{w^2+\rho^2}$, $I = \sum_e \epsilon_e A(w_e, \rho)$ with
//! $\epsilon = +1, -1$ and $A = \mathrm{asinh}(w/\rho)$.
//!
//! **Parallel pair** ($\zeta = \zeta_a + \sigma\Delta$, $\mathbf e$ constant): with
//! $f_1, f_2, f_3$ the first three antiderivatives of $f$ in $w$ and $[g] = g(w_b) - g(w_a)$,
//! $$ \int_0^1 f\,d\sigma = \frac{[f_1]}{\Delta},\quad
//!    \int_0^1\sigma f\,d\sigma = \frac{f_1(w_b)}{\Delta} - \frac{[f_2]}{\Delta^2},\quad
//!    \int_0^1\sigma^2 f\,d\sigma = \frac{f_1(w_b)}{\Delta} - \frac{2f_2(w_b)}{\Delta^2} +
//!    \frac{2[f_3]}{\Delta^3} , $$
//! and the antiderivative chain of $A$ (checked by differentiation),
//! $G = wA - R$, $H = (w^2/2 - \rho^2/4)A - \tfrac34 wR$,
//! $J = (w^3/6 - \rho^2 w/4)A - \tfrac{11}{36}R^3 + \tfrac5{12}\rho^2 R$, enters through
//! $$ A_\rho = -\frac{w}{\rho R},\ G_\rho = -\frac R\rho,\ G_{\rho\rho} = \frac R{\rho^2} - \frac1R,\
//!    H_\rho = -\frac{\rho A}2 - \frac{wR}{2\rho},\ H_{\rho\rho} = -\frac A2 + \frac{wR}{2\rho^2},\
//!    \frac{J_\rho}\rho = -\frac G2 - \frac{R^3}{6\rho^2},\ J_{\rho\rho} = -\frac G2 + \frac{R^3}{6\rho^2} ; $$
//! the $w$ derivatives lower the chain ($\partial_w A = 1/R$, $\partial_w G = A$, ...), the
//! transverse ones are $\partial_{e_k} g = g_\rho \hat e_k$,
//! $\partial^2_{e_je_k} g = g_{\rho\rho}\hat e_j\hat e_k + (g_\rho/\rho)(\delta_{jk} - \hat e_j\hat e_k)$.
//!
//! **Perpendicular pair** (the moving side runs along $e_1 = y_a + \sigma\Delta$ at fixed
//! $w$ and $h$): with $q = \sqrt{w^2+h^2}$, $A_w = \mathrm{asinh}(w/\sqrt{y^2+h^2})$,
//! $A_y = \mathrm{asinh}(y/q)$, $T = \mathrm{atan}(wy/(hR))$ and
//! $K = y A_w + w A_y - h T$ (so $\partial_y K = A_w$, $\partial_w K = A_y$,
//! $\partial_h K = -T$, $K(w, 0, h) = 0$):
//! $$ F = \sum_e\epsilon_e\frac{[K]}{\Delta},\quad
//!    \mathbf m_0 = \sum_e\epsilon_e\frac{([A_y], [A_w], -[T])}{\Delta},\quad
//!    \mathbf m_1 = \sum_e\epsilon_e\Bigl(\frac{A_y(y_b)}{\Delta} - \frac{[yA_y - R]}{\Delta^2},\
//!    \frac{A_w(y_b)}{\Delta} - \frac{[K]}{\Delta^2},\
//!    -\frac{T(y_b)}{\Delta} + \frac{[yT + hA_w]}{\Delta^2}\Bigr) $$
//! in $(\zeta, e_1, e_2)$.
//!
//! **Pose chain**: with $J_\alpha = (\partial\mathbf a/\partial q_\alpha,
//! \partial\mathbf d/\partial q_\alpha)$ — $(\mathbf e_\alpha, 0)$ for translations,
//! $(\mathbf e_r\times A_b, \mathbf e_r\times D_b)$ for rotations — and the second derivatives
//! of $R = R_zR_yR_x$ at 0, $S_{rr}\mathbf p = \mathbf e_r\times(\mathbf e_r\times\mathbf p)$,
//! $S_{rs}\mathbf p = \mathbf e_s\times(\mathbf e_r\times\mathbf p)$ for $r < s$:
//! $$ \partial_\alpha M = \nabla N\cdot J_\alpha,\qquad
//!    \partial^2_{\alpha\beta} M = J_\alpha^T\nabla^2 N J_\beta + \nabla N\cdot(S_{rs}A_b, S_{rs}D_b) . $$
//!
//! All 32 corner terms of a loop pair are functions of the 16 differences of a body x end and
//! a coil x end with a body y end and a coil y end: per difference one square root, two
//! logarithms and an arctangent (and 8 square roots and logarithms for the distances).
//!
//! **Far pairs.** The antiderivatives grow polynomially ($J \sim |w|^3$, and $R^3/\rho^2$ for
//! a side that passes close to the fixed side's line far beyond its end), and the moments are
//! their third divided differences: round-off about $\epsilon\,(|w|/\Delta)^3$ of the terms,
//! which reached 4e-10 of an entry's peak for a loop in the other row. So a pair whose moving
//! side's midpoint lies at least `FAR_RATIO` = 3 side lengths from the fixed side takes the
//! same moments by a `FAR_ORDER` = 10 point Gauss-Legendre rule over $\sigma$ of the closed-form
//! $I$, $\nabla I$, $\nabla^2 I$. Error: the integrand's singularities lie at least
//! $D(\sigma_0) \ge 5$ half-lengths from every real node, so it is analytic in the Bernstein
//! ellipse $\rho = 4 + \sqrt{17}$ (semi-minor axis 4) with at most $5^3$ times its size on the
//! side; the bound $\tfrac{64}{15} M \rho^{-2n}/(\rho^2-1)$ is $\approx 5\cdot10^{-18}$ of the
//! local size for $n = 10$. Near pairs: the closed forms, with $|w|/\Delta \lesssim 4.5$ for
//! the model's loops (coil sides no longer than the magnet's); beyond `NEAR_RATIO_MAX` = 6 the
//! caller falls back to the dual-number kernel.
//!
//! Accuracy (`tests::attitude`): against the dual-number kernel within 4.5e-13 of each entry's
//! scale (tested to 1e-12); the translation block equals the fast path to 1e-13.

use super::gauss::GaussLegendre;
use super::jet::MutualJet;
use super::line_potential::potential_jet;
use super::vec3::V3;
use super::MU0_OVER_4PI;
use crate::geometry::RectLoop;
use std::sync::OnceLock;

/// Quantities of one corner difference `(dx, dy)` at height `h`.
#[derive(Clone, Copy, Default)]
struct Corner {
    /// `sqrt(dx² + dy² + h²)`.
    r: f64,
    /// `asinh(dx / sqrt(dy² + h²))`.
    ax: f64,
    /// `asinh(dy / sqrt(dx² + h²))`.
    ay: f64,
    /// `atan(dx dy / (h r))`.
    t: f64,
}

/// The corner differences of a loop pair: `dx[2 ib + if] = xb[ib] - xf[if]` (body end `ib`,
/// fixed end `if`, 0 = low, 1 = high), `dy` likewise, and the corner quantities `c[ix][iy]`.
struct Corners {
    dx: [f64; 4],
    dy: [f64; 4],
    h: f64,
    /// `sqrt(dy² + h²)`: distance to an x-directed line.
    rho_dy: [f64; 4],
    /// `sqrt(dx² + h²)`.
    rho_dx: [f64; 4],
    c: [[Corner; 4]; 4],
}

/// `asinh(w / rho)` as `sign(w) (ln(|w| + r) - ln rho)` with `r = sqrt(w² + rho²)` given.
#[inline]
fn asinh_ratio(w: f64, r: f64, ln_rho: f64) -> f64 {
    ((w.abs() + r).ln() - ln_rho).copysign(w)
}

impl Corners {
    fn new(xb: [f64; 2], yb: [f64; 2], xf: [f64; 2], yf: [f64; 2], h: f64) -> Corners {
        let mut dx = [0.0; 4];
        let mut dy = [0.0; 4];
        for i in 0..2 {
            for f in 0..2 {
                dx[2 * i + f] = xb[i] - xf[f];
                dy[2 * i + f] = yb[i] - yf[f];
            }
        }
        let h2 = h * h;
        let rho_dy = dy.map(|v| (v * v + h2).sqrt());
        let rho_dx = dx.map(|v| (v * v + h2).sqrt());
        let ln_dy = rho_dy.map(f64::ln);
        let ln_dx = rho_dx.map(f64::ln);
        let mut c = [[Corner::default(); 4]; 4];
        for ix in 0..4 {
            for iy in 0..4 {
                let (x, y) = (dx[ix], dy[iy]);
                let r = (x * x + rho_dy[iy] * rho_dy[iy]).sqrt();
                c[ix][iy] = Corner {
                    r,
                    ax: asinh_ratio(x, r, ln_dy[iy]),
                    ay: asinh_ratio(y, r, ln_dx[ix]),
                    t: (x * y / (h * r)).atan(),
                };
            }
        }
        Corners {
            dx,
            dy,
            h,
            rho_dy,
            rho_dx,
            c,
        }
    }
}

/// Moments of one side pair in the local frame `(ζ, e1, e2)` of the fixed side, each times
/// the signed length `Δ` of the moving side: `df = Δ F`, `m[k] = Δ m_k`, `mm[k] = Δ M_k`.
#[derive(Default)]
struct Moments {
    df: f64,
    m: [[f64; 3]; 2],
    mm: [[[f64; 3]; 3]; 3],
}

/// Sums `Σ_e ε_e f(end, e)` at the moving side's start (`a`) and end (`b`).
#[derive(Clone, Copy, Default)]
struct EndSums {
    a: f64,
    b: f64,
}

impl EndSums {
    fn add(&mut self, end: usize, eps: f64, v: f64) {
        if end == 0 {
            self.a += eps * v;
        } else {
            self.b += eps * v;
        }
    }
    /// `[f] = f(b) - f(a)`.
    fn jump(&self) -> f64 {
        self.b - self.a
    }
}

/// `Δ ∫σ^k f` for k = 0, 1, 2 from the end sums of `f_1, f_2, f_3` (module docs).
fn moments3(f1: &EndSums, f2: &EndSums, f3: &EndSums, delta: f64) -> [f64; 3] {
    let inv = 1.0 / delta;
    [
        f1.jump(),
        f1.b - f2.jump() * inv,
        f1.b - 2.0 * f2.b * inv + 2.0 * f3.jump() * inv * inv,
    ]
}

/// Moments of a parallel pair. `pt(end, e)` gives `(w, r, A)` at the moving end `end` (0 =
/// start) and fixed end `e` (0 = low, `ε = +1`); `e1`, `e2` the transverse offset, `rho` its
/// length; `delta` the signed length of the moving side.
fn parallel_moments(
    pt: impl Fn(usize, usize) -> (f64, f64, f64),
    e1: f64,
    e2: f64,
    rho: f64,
    delta: f64,
    second: bool,
) -> Moments {
    let (inv_rho, inv_rho2) = (1.0 / rho, 1.0 / (rho * rho));
    let mut s = [EndSums::default(); 14];
    // Indices into s.
    const A: usize = 0;
    const G: usize = 1;
    const GR: usize = 2;
    const HR: usize = 3;
    const IR: usize = 4;
    const AR: usize = 5;
    const GRR: usize = 6;
    const HRR: usize = 7;
    const JRR: usize = 8;
    const GRP: usize = 9;
    const HRP: usize = 10;
    const JRP: usize = 11;
    for end in 0..2 {
        for e in 0..2 {
            let eps = if e == 0 { 1.0 } else { -1.0 };
            let (w, r, a) = pt(end, e);
            let g = w * a - r;
            let mut add = |k: usize, v: f64| s[k].add(end, eps, v);
            add(A, a);
            add(G, g);
            add(GR, -r * inv_rho);
            add(HR, -0.5 * (rho * a + w * r * inv_rho));
            if second {
                let ir = 1.0 / r;
                let wr2 = 0.5 * w * r * inv_rho2;
                let r3 = r * r * r * inv_rho2 / 6.0;
                add(IR, ir);
                add(AR, -w * inv_rho * ir);
                add(GRR, r * inv_rho2 - ir);
                add(HRR, -0.5 * a + wr2);
                add(JRR, -0.5 * g + r3);
                add(GRP, -r * inv_rho2);
                add(HRP, -0.5 * a - wr2);
                add(JRP, -0.5 * g - r3);
            }
        }
    }
    let inv = 1.0 / delta;
    let (u1, u2) = (e1 * inv_rho, e2 * inv_rho);
    let mut out = Moments {
        df: s[G].jump(),
        ..Moments::default()
    };
    let rho0 = s[GR].jump();
    let rho1 = s[GR].b - s[HR].jump() * inv;
    out.m[0] = [s[A].jump(), rho0 * u1, rho0 * u2];
    out.m[1] = [s[A].b - s[G].jump() * inv, rho1 * u1, rho1 * u2];
    if second {
        let ww = moments3(&s[IR], &s[A], &s[G], delta);
        let wr = moments3(&s[AR], &s[GR], &s[HR], delta);
        let rr = moments3(&s[GRR], &s[HRR], &s[JRR], delta);
        let pp = moments3(&s[GRP], &s[HRP], &s[JRP], delta);
        for k in 0..3 {
            let m = &mut out.mm[k];
            m[0][0] = ww[k];
            m[0][1] = wr[k] * u1;
            m[0][2] = wr[k] * u2;
            m[1][1] = rr[k] * u1 * u1 + pp[k] * (1.0 - u1 * u1);
            m[1][2] = (rr[k] - pp[k]) * u1 * u2;
            m[2][2] = rr[k] * u2 * u2 + pp[k] * (1.0 - u2 * u2);
            m[1][0] = m[0][1];
            m[2][0] = m[0][2];
            m[2][1] = m[1][2];
        }
    }
    out
}

/// Moments of a perpendicular pair (`df`, `m[0]`, `m[1]`; `c = 0` needs no more).
/// `pt(end, e)` gives `(w, y, r, A_w, A_y, T)`; `h` the height, `delta` the signed length.
fn perpendicular_moments(
    pt: impl Fn(usize, usize) -> (f64, f64, f64, f64, f64, f64),
    h: f64,
    delta: f64,
) -> Moments {
    let mut s = [EndSums::default(); 6];
    const K: usize = 0;
    const AY: usize = 1;
    const AW: usize = 2;
    const T: usize = 3;
    const P1: usize = 4;
    const P3: usize = 5;
    for end in 0..2 {
        for e in 0..2 {
            let eps = if e == 0 { 1.0 } else { -1.0 };
            let (w, y, r, aw, ay, t) = pt(end, e);
            let mut add = |k: usize, v: f64| s[k].add(end, eps, v);
            add(K, y * aw + w * ay - h * t);
            add(AY, ay);
            add(AW, aw);
            add(T, t);
            add(P1, y * ay - r);
            add(P3, y * t + h * aw);
        }
    }
    let inv = 1.0 / delta;
    Moments {
        df: s[K].jump(),
        m: [
            [s[AY].jump(), s[AW].jump(), -s[T].jump()],
            [
                s[AY].b - s[P1].jump() * inv,
                s[AW].b - s[K].jump() * inv,
                -s[T].b + s[P3].jump() * inv,
            ],
        ],
        mm: [[[0.0; 3]; 3]; 3],
    }
}

/// A side: axis (0 = x, 1 = y), end indices along the axis (start, end), index across.
#[derive(Clone, Copy)]
struct Side {
    axis: usize,
    from: usize,
    to: usize,
    across: usize,
}

/// The sides of [`RectLoop::segments`]: +x at y low, +y at x high, -x at y high, -y at x low.
const SIDES: [Side; 4] = [
    Side {
        axis: 0,
        from: 0,
        to: 1,
        across: 0,
    },
    Side {
        axis: 1,
        from: 0,
        to: 1,
        across: 1,
    },
    Side {
        axis: 0,
        from: 1,
        to: 0,
        across: 1,
    },
    Side {
        axis: 1,
        from: 1,
        to: 0,
        across: 0,
    },
];

/// Moments of one side pair in the world frame: `F`, `m_k` (k = 0, 1), `M_k` (k = 0, 1, 2).
#[derive(Default)]
struct PairMoments {
    f: f64,
    m: [[f64; 3]; 2],
    mm: [[[f64; 3]; 3]; 3],
}

impl PairMoments {
    /// From the local, `Δ`-scaled moments of a fixed side along `axis`.
    fn from_local(mo: &Moments, axis: usize, delta: f64, second: bool) -> PairMoments {
        let perm = [axis, 1 - axis, 2];
        let inv = 1.0 / delta;
        let mut out = PairMoments {
            f: mo.df * inv,
            ..PairMoments::default()
        };
        for (i, &pi) in perm.iter().enumerate() {
            out.m[0][pi] = mo.m[0][i] * inv;
            out.m[1][pi] = mo.m[1][i] * inv;
            if second {
                for (j, &pj) in perm.iter().enumerate() {
                    for k in 0..3 {
                        out.mm[k][pi][pj] = mo.mm[k][i][j] * inv;
                    }
                }
            }
        }
        out
    }
}

/// Gauss-Legendre nodes of the far-pair rule.
const FAR_ORDER: usize = 10;

/// A pair is far when the distance from the moving side's midpoint to the fixed side is at
/// least this multiple of the moving side's length.
const FAR_RATIO: f64 = 3.0;

/// Largest ratio of a corner offset along the moving side to the side's length for the closed
/// forms (round-off ~ `ε ratio³` of the terms, module docs); a near pair beyond it (a coil side
/// much longer than the magnet's) sends the loop pair to the dual-number kernel. The model's
/// loops stay below ~4.5.
const NEAR_RATIO_MAX: f64 = 6.0;

/// The far-pair rule on `[0, 1]`: `(σ_i, w_i)`.
fn far_rule() -> &'static [(f64, f64); FAR_ORDER] {
    static RULE: OnceLock<[(f64, f64); FAR_ORDER]> = OnceLock::new();
    RULE.get_or_init(|| {
        let g = GaussLegendre::new(FAR_ORDER);
        std::array::from_fn(|i| (0.5 * (1.0 + g.nodes[i]), 0.5 * g.weights[i]))
    })
}

/// Moments of a far pair by Gauss-Legendre quadrature of the closed-form `I`, `∇I`, `∇²I`
/// (module `line_potential`) along the moving side `a + σ d`; fixed side `[r0, r1]`.
fn far_moments(a: [f64; 3], d: [f64; 3], r0: V3<f64>, r1: V3<f64>, second: bool) -> PairMoments {
    let len = (r1 - r0).norm();
    let mut out = PairMoments::default();
    for &(s, w) in far_rule() {
        let p = V3::new(a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]);
        let j = potential_jet(&p, &r0, &r1, len, second);
        out.f += w * j.value;
        let ws = w * s;
        for i in 0..3 {
            out.m[0][i] += w * j.grad[i];
            out.m[1][i] += ws * j.grad[i];
            if second {
                for k in 0..3 {
                    let h = j.hess[i][k];
                    out.mm[0][i][k] += w * h;
                    out.mm[1][i][k] += ws * h;
                    out.mm[2][i][k] += ws * s * h;
                }
            }
        }
    }
    out
}

/// Adds the derivatives of one side pair's `N = c F` in `(a, d)` (6 coordinates) to `g`,
/// `hm` (module docs); `c = d·û`, `u` = `û`.
fn add_pair(
    pm: &PairMoments,
    c: f64,
    u: [f64; 3],
    g: &mut [f64; 6],
    hm: &mut [[f64; 6]; 6],
    second: bool,
) {
    for i in 0..3 {
        g[i] += c * pm.m[0][i];
        g[3 + i] += u[i] * pm.f + c * pm.m[1][i];
    }
    if !second {
        return;
    }
    for i in 0..3 {
        for j in 0..3 {
            hm[i][j] += c * pm.mm[0][i][j];
            let ad = pm.m[0][i] * u[j] + c * pm.mm[1][i][j];
            hm[i][3 + j] += ad;
            hm[3 + j][i] += ad;
            hm[3 + i][3 + j] += u[i] * pm.m[1][j] + pm.m[1][i] * u[j] + c * pm.mm[2][i][j];
        }
    }
}

/// `e_r × p`.
fn cross_axis(r: usize, p: [f64; 3]) -> [f64; 3] {
    match r {
        0 => [0.0, -p[2], p[1]],
        1 => [p[2], 0.0, -p[0]],
        _ => [-p[1], p[0], 0.0],
    }
}

/// Full six-dof jet (H, H/m, H/rad, ...) of the mutual inductance of `body` moved by the
/// translation `t` without rotation and `fixed`, both horizontal with sides along x and y;
/// `None` when the loops are coplanar (`h = 0`: colinear or touching sides) or a near side
/// pair is beyond [`NEAR_RATIO_MAX`]. With
/// `second == false` the Hessian is left 0.
pub(crate) fn attitude_jet(
    body: &RectLoop,
    fixed: &RectLoop,
    t: [f64; 3],
    second: bool,
) -> Option<MutualJet> {
    let (bx, by, bz) = (body.center.x, body.center.y, body.center.z);
    let h = bz + t[2] - fixed.center.z;
    if h == 0.0 || !h.is_finite() {
        return None;
    }
    let (hxb, hyb) = (0.5 * body.length_x, 0.5 * body.width_y);
    let (hxf, hyf) = (0.5 * fixed.length_x, 0.5 * fixed.width_y);
    // Body-frame end coordinates, and world ones.
    let body_ends = [[bx - hxb, bx + hxb], [by - hyb, by + hyb]];
    let xb = body_ends[0].map(|v| v + t[0]);
    let yb = body_ends[1].map(|v| v + t[1]);
    let (fx, fy) = (fixed.center.x, fixed.center.y);
    let xf = [fx - hxf, fx + hxf];
    let yf = [fy - hyf, fy + hyf];
    let pair = LoopPair {
        cs: Corners::new(xb, yb, xf, yf, h),
        f_ends: [xf, yf],
        fixed_z: fixed.center.z,
        h,
        second,
    };
    let world_ends = [xb, yb];
    let mut jet = MutualJet {
        value: 0.0,
        grad: [0.0; 6],
        hess: [[0.0; 6]; 6],
    };
    for bs in &SIDES {
        let delta = world_ends[bs.axis][bs.to] - world_ends[bs.axis][bs.from];
        let mut g = [0.0; 6];
        let mut hm = [[0.0; 6]; 6];
        let a_b = [
            body_ends[0][if bs.axis == 0 { bs.from } else { bs.across }],
            body_ends[1][if bs.axis == 1 { bs.from } else { bs.across }],
            bz,
        ];
        let mut d_b = [0.0; 3];
        d_b[bs.axis] = delta;
        let a_w = [a_b[0] + t[0], a_b[1] + t[1], a_b[2] + t[2]];
        for fs in &SIDES {
            let sigma_f = if fs.from < fs.to { 1.0 } else { -1.0 };
            let c = if bs.axis == fs.axis {
                sigma_f * delta
            } else {
                0.0
            };
            let mut u = [0.0; 3];
            u[fs.axis] = sigma_f;
            let pm = pair.side_moments(bs, fs, a_w, d_b, delta)?;
            jet.value += c * pm.f;
            add_pair(&pm, c, u, &mut g, &mut hm, second);
        }
        pose_chain(&mut jet, &g, &hm, (a_b, d_b), second);
    }
    Some(scaled_symmetric(jet))
}

/// The corner terms of a loop pair and the fixed loop's sides.
struct LoopPair {
    cs: Corners,
    /// The fixed loop's end coordinates along x and y, and its height.
    f_ends: [[f64; 2]; 2],
    fixed_z: f64,
    h: f64,
    second: bool,
}

impl LoopPair {
    /// The moments of the moving side `bs` (start `a_w`, direction `d_b`, length `delta`)
    /// against the fixed side `fs`: by the far-pair rule beyond [`FAR_RATIO`] side lengths,
    /// else in closed form (`None` beyond [`NEAR_RATIO_MAX`]).
    fn side_moments(
        &self,
        bs: &Side,
        fs: &Side,
        a_w: [f64; 3],
        d_b: [f64; 3],
        delta: f64,
    ) -> Option<PairMoments> {
        let parallel = bs.axis == fs.axis;
        let mid = [
            a_w[0] + 0.5 * d_b[0],
            a_w[1] + 0.5 * d_b[1],
            a_w[2] + 0.5 * d_b[2],
        ];
        // The fixed side: interval [lo, hi] along its axis, at `across` on the other.
        let (lo, hi) = (self.f_ends[fs.axis][0], self.f_ends[fs.axis][1]);
        let across = self.f_ends[1 - fs.axis][fs.across];
        let ax = mid[fs.axis];
        let excess = (lo - ax).max(ax - hi).max(0.0);
        let (e1, e2) = (mid[1 - fs.axis] - across, mid[2] - self.fixed_z);
        let dist2 = excess * excess + e1 * e1 + e2 * e2;
        if dist2 >= (FAR_RATIO * delta).powi(2) {
            let mut r0 = [0.0; 3];
            r0[fs.axis] = lo;
            r0[1 - fs.axis] = across;
            r0[2] = self.fixed_z;
            let mut r1 = r0;
            r1[fs.axis] = hi;
            let v = |p: [f64; 3]| V3::new(p[0], p[1], p[2]);
            return Some(far_moments(a_w, d_b, v(r0), v(r1), self.second && parallel));
        }
        // Offsets along the moving side of its ends from the fixed loop's ends.
        let along = if bs.axis == 0 { self.cs.dx } else { self.cs.dy };
        let along_max = along.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if along_max > NEAR_RATIO_MAX * delta.abs() {
            return None;
        }
        let mo = self.near_moments(bs, fs, delta);
        Some(PairMoments::from_local(
            &mo,
            fs.axis,
            delta,
            self.second && parallel,
        ))
    }

    /// The closed-form moments of a near side pair in the side's local frame.
    fn near_moments(&self, bs: &Side, fs: &Side, delta: f64) -> Moments {
        let (cs, h, second) = (&self.cs, self.h, self.second);
        let ends = [bs.from, bs.to];
        // ix = 2 i_body_x + i_fixed_x, iy likewise.
        if bs.axis == fs.axis {
            if bs.axis == 0 {
                let iy = 2 * bs.across + fs.across;
                let pt = |end: usize, e: usize| {
                    let ix = 2 * ends[end] + e;
                    let c = &cs.c[ix][iy];
                    (cs.dx[ix], c.r, c.ax)
                };
                parallel_moments(pt, cs.dy[iy], h, cs.rho_dy[iy], delta, second)
            } else {
                let ix = 2 * bs.across + fs.across;
                let pt = |end: usize, e: usize| {
                    let iy = 2 * ends[end] + e;
                    let c = &cs.c[ix][iy];
                    (cs.dy[iy], c.r, c.ay)
                };
                parallel_moments(pt, cs.dx[ix], h, cs.rho_dx[ix], delta, second)
            }
        } else if fs.axis == 0 {
            // Body side along y at body x end `across`; fixed side along x.
            let pt = |end: usize, e: usize| {
                let (ix, iy) = (2 * bs.across + e, 2 * ends[end] + fs.across);
                let c = &cs.c[ix][iy];
                (cs.dx[ix], cs.dy[iy], c.r, c.ax, c.ay, c.t)
            };
            perpendicular_moments(pt, cs.h, delta)
        } else {
            // Body side along x at body y end `across`; fixed side along y.
            let pt = |end: usize, e: usize| {
                let (ix, iy) = (2 * ends[end] + fs.across, 2 * bs.across + e);
                let c = &cs.c[ix][iy];
                (cs.dy[iy], cs.dx[ix], c.r, c.ay, c.ax, c.t)
            };
            perpendicular_moments(pt, cs.h, delta)
        }
    }
}

/// Add one moving side's gradient `g` and Hessian `hm` in its end point and direction
/// `(a, d)` to the pose jet (module docs): `J[α] = (∂a/∂q_α, ∂d/∂q_α)`, `∇ = Jᵀ g`,
/// `∇² = Jᵀ H J + g · ∂²(a, d)`.
#[allow(clippy::needless_range_loop)] // index arithmetic over matrix blocks
fn pose_chain(
    jet: &mut MutualJet,
    g: &[f64; 6],
    hm: &[[f64; 6]; 6],
    (a_b, d_b): ([f64; 3], [f64; 3]),
    second: bool,
) {
    let mut jm = [[0.0; 6]; 6];
    for (k, row) in jm.iter_mut().enumerate().take(3) {
        row[k] = 1.0;
    }
    for r in 0..3 {
        let (ja, jd) = (cross_axis(r, a_b), cross_axis(r, d_b));
        jm[3 + r][..3].copy_from_slice(&ja);
        jm[3 + r][3..].copy_from_slice(&jd);
    }
    for (alpha, ja) in jm.iter().enumerate() {
        jet.grad[alpha] += dot6(g, ja);
    }
    if !second {
        return;
    }
    let mut hj = [[0.0; 6]; 6]; // hj[β] = H J_β
    for (beta, jb) in jm.iter().enumerate() {
        for i in 0..6 {
            hj[beta][i] = dot6(&hm[i], jb);
        }
    }
    for alpha in 0..6 {
        for beta in alpha..6 {
            jet.hess[alpha][beta] += dot6(&jm[alpha], &hj[beta]);
        }
    }
    for r in 0..3 {
        for s in r..3 {
            let sa = cross_axis(s, cross_axis(r, a_b));
            let sd = cross_axis(s, cross_axis(r, d_b));
            let w = [sa[0], sa[1], sa[2], sd[0], sd[1], sd[2]];
            jet.hess[3 + r][3 + s] += dot6(g, &w);
        }
    }
}

/// The jet times `μ0 / 4π`, its Hessian completed from the upper triangle.
fn scaled_symmetric(mut jet: MutualJet) -> MutualJet {
    jet.value *= MU0_OVER_4PI;
    for a in 0..6 {
        jet.grad[a] *= MU0_OVER_4PI;
        for b in a..6 {
            jet.hess[a][b] *= MU0_OVER_4PI;
            jet.hess[b][a] = jet.hess[a][b];
        }
    }
    jet
}

fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
