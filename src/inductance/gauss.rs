//! Gauss-Legendre rules on `[-1, 1]`.
//!
//! The `n` nodes are the roots of the Legendre polynomial $P_n$, found by Newton's method from
//! the Tricomi initial guess $x_i \approx \cos(\pi (i - 1/4)/(n + 1/2))$, with weights
//! $w_i = 2 / ((1 - x_i^2) P_n'(x_i)^2)$. The rule integrates polynomials of degree
//! $2n - 1$ exactly; for a function analytic inside the Bernstein ellipse with parameter
//! $\rho$ the error decays like $\rho^{-2n}$.

use std::sync::OnceLock;

/// Nodes and weights of an `n`-point Gauss-Legendre rule.
#[derive(Clone, Debug)]
pub(crate) struct GaussLegendre {
    /// Nodes in `(-1, 1)`, ascending.
    pub nodes: Vec<f64>,
    /// Positive weights, summing to 2.
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    /// The `n`-point rule (`n >= 1`).
    pub fn new(n: usize) -> GaussLegendre {
        assert!(n >= 1, "Gauss-Legendre rule needs at least one node");
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for i in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre_and_derivative(n, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, d) = legendre_and_derivative(n, x);
            dp = if d.is_finite() { d } else { dp };
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[i] = -x;
            nodes[n - 1 - i] = x;
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        if n % 2 == 1 {
            nodes[n / 2] = 0.0;
        }
        GaussLegendre { nodes, weights }
    }

    /// Integral of `f` over `[lo, hi]` by this rule.
    #[cfg(test)]
    pub fn integrate(&self, lo: f64, hi: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let sum: f64 = self
            .nodes
            .iter()
            .zip(&self.weights)
            .map(|(x, w)| w * f(mid + half * x))
            .sum();
        half * sum
    }
}

/// $P_n(x)$ and $P_n'(x)$ by the three-term recurrence.
fn legendre_and_derivative(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// Order of the rule used on every panel of the general segment kernel.
pub(crate) const KERNEL_ORDER: usize = 16;

/// The shared rule of order [`KERNEL_ORDER`], computed once.
pub(crate) fn kernel_rule() -> &'static GaussLegendre {
    static RULE: OnceLock<GaussLegendre> = OnceLock::new();
    RULE.get_or_init(|| GaussLegendre::new(KERNEL_ORDER))
}
