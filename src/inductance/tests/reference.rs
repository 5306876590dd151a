//! Reference values computed independently of the kernels under test.
//!
//! * [`neumann_segments`]: the Neumann double integral by a tensor Gauss-Legendre rule on
//!   panels of both filaments, integrating $d\mathbf l_1\cdot d\mathbf l_2/r$ directly (no
//!   closed form, no graded panels). With panels no longer than the filament distance the
//!   integrand's complex singularities lie outside a Bernstein ellipse of parameter >= 2.4
//!   in each variable, so 20 nodes give ~1e-15; the test `reference_quadrature_is_converged`
//!   checks this by refinement.
//! * [`dipole_mutual`]: the far-field limit of two small loops.

use super::super::gauss::GaussLegendre;
use super::super::MU0_OVER_4PI;
use crate::geometry::{Pose, RectLoop, Segment};
use nalgebra::{Point3, Vector3};

/// Panel nodes of a segment: (point, weight * tangent) pairs, `order` nodes per panel.
fn nodes(s: &Segment, order: usize, max_panel: f64) -> Vec<(Point3<f64>, Vector3<f64>)> {
    let rule = GaussLegendre::new(order);
    let len = s.length();
    let panels = ((len / max_panel).ceil() as usize).max(1);
    let tangent = s.b - s.a;
    let mut out = Vec::with_capacity(panels * order);
    for k in 0..panels {
        let (lo, hi) = (k as f64 / panels as f64, (k + 1) as f64 / panels as f64);
        for (x, w) in rule.nodes.iter().zip(&rule.weights) {
            let sigma = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x;
            out.push((s.a + tangent * sigma, tangent * (0.5 * (hi - lo) * w)));
        }
    }
    out
}

/// Mutual inductance (H) of two segments by tensor Gauss-Legendre quadrature of Neumann's
/// integral, `order` nodes per panel, panels at most `max_panel` long.
pub fn neumann_segments(s1: &Segment, s2: &Segment, order: usize, max_panel: f64) -> f64 {
    let n1 = nodes(s1, order, max_panel);
    let n2 = nodes(s2, order, max_panel);
    let mut sum = 0.0;
    for (p, dp) in &n1 {
        for (q, dq) in &n2 {
            sum += dp.dot(dq) / (p - q).norm();
        }
    }
    MU0_OVER_4PI * sum
}

/// Sum of [`neumann_segments`] over all pairs of two filament circuits.
pub fn neumann_loops(a: &[Segment], b: &[Segment], order: usize, max_panel: f64) -> f64 {
    a.iter()
        .map(|s1| {
            b.iter()
                .map(|s2| neumann_segments(s1, s2, order, max_panel))
                .sum::<f64>()
        })
        .sum()
}

/// Sides of `body` moved by `pose`.
pub fn moved_sides(body: &RectLoop, pose: &Pose) -> Vec<Segment> {
    body.segments()
        .iter()
        .map(|s| s.transformed(pose))
        .collect()
}

/// Mutual inductance (H) of two magnetic dipoles $\mathbf m_1$, $\mathbf m_2$ (unit current,
/// $\mathbf m = $ area times normal) at separation $\mathbf r$:
/// $\frac{\mu_0}{4\pi}\,[3(\mathbf m_1\cdot\hat r)(\mathbf m_2\cdot\hat r) - \mathbf m_1\cdot\mathbf m_2]/r^3$
/// (flux of dipole 1's field through loop 2; positive for coaxial, negative side by side).
pub fn dipole_mutual(m1: Vector3<f64>, m2: Vector3<f64>, r: Vector3<f64>) -> f64 {
    let d = r.norm();
    let u = r / d;
    MU0_OVER_4PI * (3.0 * m1.dot(&u) * m2.dot(&u) - m1.dot(&m2)) / d.powi(3)
}

/// Relative difference `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
