//! Segment-pair dispatch and the public filament functions.
//!
//! $M = \frac{\mu_0}{4\pi}\int\!\!\int d\mathbf l_1\cdot d\mathbf l_2 / r$ for one pair of
//! straight filaments, chosen by the relative direction of the pair:
//! * $(\mathbf b_1 - \mathbf a_1)\cdot(\mathbf b_2 - \mathbf a_2) = 0$ exactly: 0;
//! * $|\hat u_1 \times \hat u_2| \le 10^{-14}$: parallel closed form (module `parallel`);
//!   the neglected tilt changes $M$ by a relative amount of that order;
//! * otherwise: closed inner integral with panelled Gauss-Legendre outer integral (module
//!   `general`).
//!
//! When the directions of the moving filament carry derivative parts (rotation coordinates
//! are differentiated), a pair that is parallel or perpendicular at the current pose is not
//! so at neighbouring poses; it then always goes to the general kernel, which is valid for
//! every non-touching pair.

use super::general::general_side;
use super::parallel::parallel_integral;
use super::vec3::{Scalar, V3};
use super::MU0_OVER_4PI;
use crate::geometry::Segment;

/// `|sin|` of the angle between two filaments below which they count as parallel.
const PARALLEL_TOL: f64 = 1e-14;

/// Which kernel a segment pair needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PairKind {
    /// Perpendicular or zero-length: exactly 0 with all derivatives.
    Zero,
    /// Parallel: Grover's closed form.
    Parallel,
    /// Anything else: closed inner integral, quadrature outer.
    General,
}

/// Kind of the pair with directions `d1` (moving) and `d2` (fixed); see the module docs.
fn classify(d1: V3<f64>, d2: V3<f64>, directions_vary: bool) -> PairKind {
    let (l1, l2) = (d1.norm(), d2.norm());
    if l1 == 0.0 || l2 == 0.0 {
        return PairKind::Zero;
    }
    if directions_vary {
        return PairKind::General;
    }
    if d1.dot(&d2) == 0.0 {
        return PairKind::Zero;
    }
    let cross = V3::new(
        d1.y * d2.z - d1.z * d2.y,
        d1.z * d2.x - d1.x * d2.z,
        d1.x * d2.y - d1.y * d2.x,
    );
    if cross.norm() <= PARALLEL_TOL * l1 * l2 {
        PairKind::Parallel
    } else {
        PairKind::General
    }
}

/// Sum of the Neumann double integrals (without $\mu_0/4\pi$) of the (possibly moving)
/// filament `moving` with each fixed filament in `fixed`. `directions_vary` says whether the
/// direction of `moving` has derivative parts (see the module docs). General pairs are
/// batched into one dual-number evaluation.
pub(crate) fn side_integral<T: Scalar>(
    moving: [V3<T>; 2],
    fixed: &[[V3<f64>; 2]],
    directions_vary: bool,
) -> T {
    let d1 = (moving[1] - moving[0]).re();
    let kind = |f: &[V3<f64>; 2]| classify(d1, f[1] - f[0], directions_vary);
    let mut sum = general_side(
        moving,
        fixed
            .iter()
            .filter(|f| kind(f) == PairKind::General)
            .copied(),
    );
    for f in fixed.iter().filter(|f| kind(f) == PairKind::Parallel) {
        sum += parallel_integral(moving, *f);
    }
    sum
}

/// Ends of a segment as a pair of constant vectors.
pub(crate) fn ends(s: &Segment) -> [V3<f64>; 2] {
    [V3::from_point(&s.a), V3::from_point(&s.b)]
}

/// Mutual inductance (H) of two straight filaments in any relative orientation:
/// $\frac{\mu_0}{4\pi}\int\!\!\int d\mathbf l_1\cdot d\mathbf l_2/|\mathbf r_1 - \mathbf r_2|$.
///
/// Perpendicular pairs give exactly 0; parallel pairs (also antiparallel, and colinear
/// non-overlapping ones) use Grover's closed form; all other pairs integrate the closed-form
/// inner integral by Gauss-Legendre quadrature on panels graded by the distance between the
/// filaments, to about $10^{-13}$ relative. Symmetric in its arguments to round-off.
///
/// Degenerate input: zero-length segments give 0; intersecting, touching (non-colinear) or
/// overlapping colinear filaments give `NaN` (the integral diverges or the quadrature cannot
/// resolve it); colinear filaments that only share an end point give their finite value.
pub fn mutual_segments(s1: &Segment, s2: &Segment) -> f64 {
    MU0_OVER_4PI * side_integral::<f64>(ends(s1), &[ends(s2)], false)
}

/// Mutual inductance (H) of two filament circuits given as lists of segments: the sum of
/// [`mutual_segments`] over all pairs.
pub fn mutual_loops(a: &[Segment], b: &[Segment]) -> f64 {
    a.iter()
        .map(|s1| b.iter().map(|s2| mutual_segments(s1, s2)).sum::<f64>())
        .sum()
}
