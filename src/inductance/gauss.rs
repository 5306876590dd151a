//! Gauss-Legendre rules on `[-1, 1]`.
//!
//! The nodes and weights are those of [`crate::quadrature::gauss_legendre`] (one definition); this
//! module keeps them as a rule value and caches the kernel's rule. The rule integrates
//! polynomials of degree $2n - 1$ exactly; for a function analytic inside the Bernstein ellipse
//! with parameter $\rho$ the error decays like $\rho^{-2n}$.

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
    /// The `n`-point rule (`n >= 1`), from [`crate::quadrature::gauss_legendre`].
    pub fn new(n: usize) -> GaussLegendre {
        assert!(n >= 1, "Gauss-Legendre rule needs at least one node");
        let (nodes, weights) = crate::quadrature::gauss_legendre(n);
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

/// Order of the rule used on every panel of the general segment kernel.
pub(crate) const KERNEL_ORDER: usize = 16;

/// The shared rule of order [`KERNEL_ORDER`], computed once.
pub(crate) fn kernel_rule() -> &'static GaussLegendre {
    static RULE: OnceLock<GaussLegendre> = OnceLock::new();
    RULE.get_or_init(|| GaussLegendre::new(KERNEL_ORDER))
}
