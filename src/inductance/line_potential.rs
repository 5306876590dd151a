//! The inner Neumann integral in closed form: the "potential" of a straight filament at a
//! point, with its gradient and Hessian in the point.
//!
//! For the filament from $\mathbf a$ to $\mathbf b$ of length $L$ and a point $\mathbf P$ off
//! it, with $\mathbf A = \mathbf a - \mathbf P$, $\mathbf B = \mathbf b - \mathbf P$,
//! $S = |\mathbf A| + |\mathbf B|$:
//! $$ f(\mathbf P) = \int \frac{ds}{|\mathbf P - \mathbf r(s)|} = \ln\frac{S + L}{S - L}
//!    = \mathrm{ln1p}\Bigl(\frac{2L(S+L)}{D}\Bigr),\qquad
//!    D = S^2 - L^2 = |\mathbf A|\,|\mathbf B|\,|\hat A + \hat B|^2 , $$
//! the last form of $D$ (from $L^2 = |\mathbf A|^2 + |\mathbf B|^2 - 2\mathbf A\cdot\mathbf B$)
//! avoiding the cancellation of $S - L$ near the filament. $f$ depends on $\mathbf P$ through
//! $S$ only, $\nabla S = -\mathbf n$ with $\mathbf n = \hat A + \hat B$, so
//! $$ \nabla f = \frac{2L}{D}\,\mathbf n ,\qquad
//!    \nabla^2 f = \frac{4SL}{D^2}\,\mathbf n\mathbf n^T - \frac{2L}{D}
//!    \Bigl[\frac{I - \hat A\hat A^T}{|\mathbf A|} + \frac{I - \hat B\hat B^T}{|\mathbf B|}\Bigr]. $$

use super::vec3::V3;

/// Value, gradient and Hessian (symmetric, row-major) of $f$ at a point.
pub(crate) struct PotentialJet {
    pub value: f64,
    pub grad: [f64; 3],
    pub hess: [[f64; 3]; 3],
}

/// Geometry shared by value and derivatives.
struct Local {
    ra: f64,
    rb: f64,
    ua: [f64; 3],
    ub: [f64; 3],
    n: [f64; 3],
    d: f64,
    s: f64,
}

fn local(p: &V3<f64>, a: &V3<f64>, b: &V3<f64>) -> Local {
    let (av, bv) = (*a - *p, *b - *p);
    let (ra, rb) = (av.norm(), bv.norm());
    let ua = [av.x / ra, av.y / ra, av.z / ra];
    let ub = [bv.x / rb, bv.y / rb, bv.z / rb];
    let n = [ua[0] + ub[0], ua[1] + ub[1], ua[2] + ub[2]];
    let d = ra * rb * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    Local {
        ra,
        rb,
        ua,
        ub,
        n,
        d,
        s: ra + rb,
    }
}

/// $f(\mathbf P)$ for the filament `a -> b` of length `len`.
pub(crate) fn potential(p: &V3<f64>, a: &V3<f64>, b: &V3<f64>, len: f64) -> f64 {
    let g = local(p, a, b);
    (2.0 * len * (g.s + len) / g.d).ln_1p()
}

/// $f$, $\nabla f$ and (if `hessian`) $\nabla^2 f$ at `p` for the filament `a -> b` of length
/// `len`.
#[allow(clippy::needless_range_loop)] // index arithmetic over matrix blocks
pub(crate) fn potential_jet(
    p: &V3<f64>,
    a: &V3<f64>,
    b: &V3<f64>,
    len: f64,
    hessian: bool,
) -> PotentialJet {
    let g = local(p, a, b);
    let value = (2.0 * len * (g.s + len) / g.d).ln_1p();
    let gs = 2.0 * len / g.d;
    let grad = [gs * g.n[0], gs * g.n[1], gs * g.n[2]];
    let mut hess = [[0.0; 3]; 3];
    if hessian {
        let gss = 2.0 * g.s * gs / g.d;
        let (ia, ib) = (1.0 / g.ra, 1.0 / g.rb);
        for i in 0..3 {
            for j in i..3 {
                let delta = if i == j { ia + ib } else { 0.0 };
                let proj = delta - g.ua[i] * g.ua[j] * ia - g.ub[i] * g.ub[j] * ib;
                hess[i][j] = gss * g.n[i] * g.n[j] - gs * proj;
                hess[j][i] = hess[i][j];
            }
        }
    }
    PotentialJet { value, grad, hess }
}
