//! Mutual and self inductance of straight filaments and rectangular loops, with exact pose
//! derivatives.
//!
//! All quantities are SI: lengths in metres, inductances in henries, unit currents.
//!
//! # Equations
//! Neumann's formula for two filaments $C_1$, $C_2$:
//! $$ M = \frac{\mu_0}{4\pi} \int_{C_1}\int_{C_2} \frac{d\mathbf l_1 \cdot d\mathbf l_2}
//!        {|\mathbf r_1 - \mathbf r_2|}. $$
//! A rectangular loop is four straight segments, so loop-loop inductances are sums of
//! segment-segment terms ([`mutual_loops`]). Per segment pair ([`mutual_segments`]):
//! * perpendicular pairs ($d\mathbf l_1 \cdot d\mathbf l_2 = 0$) give exactly 0;
//! * parallel pairs use the closed form of Grover (module `parallel`);
//! * all other pairs use the inner integral in closed form (module `line_potential`) and an
//!   outer Gauss-Legendre rule on panels graded by the distance to the other filament
//!   (module `general`).
//!
//! The thick guideway conductor enters only through its geometric mean distance
//! ([`gmd_square`], [`rect_self_inductance`]).
//!
//! Pose derivatives ([`mutual_jet`]): for an unrotated pose and translational coordinates
//! only, all contributing pairs stay parallel and the derivatives of Grover's formula are
//! written out by hand (module `fast`); otherwise the same segment kernels are evaluated
//! in forward-mode (hyper-)dual numbers of `num-dual` over the requested coordinates.
//!
//! # Degenerate input
//! Filaments that intersect or overlap give an infinite Neumann integral; the functions
//! return `NaN` then (never panic). Colinear segments that merely share an end point have a
//! finite mutual inductance and get it. Zero-length segments contribute 0.

mod attitude;
mod circuit_jet;
mod fast;
mod filament;
mod gauss;
mod general;
mod jet;
mod line_potential;
mod parallel;
mod self_inductance;
mod sidewall;
mod vec3;

#[cfg(test)]
mod tests;

pub(crate) use attitude::attitude_jet;
pub use circuit_jet::circuit_jet;
pub(crate) use fast::{translation_jet, TranslationJet};
pub use filament::{mutual_loops, mutual_segments};
pub use jet::{mutual_jet, JetOrder, MutualJet};
pub use sidewall::exchanged_jet;

/// The dual-number kernel's six-dof Hessian jet (every side pair by quadrature), for tests of
/// the closed-form routes elsewhere in the crate.
#[cfg(test)]
pub(crate) fn dual_jet_for_tests(
    body: &crate::geometry::RectLoop,
    fixed: &crate::geometry::RectLoop,
    pose: &crate::geometry::Pose,
) -> MutualJet {
    jet::general_jet(
        body,
        fixed,
        pose,
        &crate::geometry::Dof::ALL,
        JetOrder::Hessian,
        false,
    )
}
pub use self_inductance::{gmd_square, rect_self_inductance};

/// $\mu_0 / 4\pi$ in H/m (the SI value to the precision used here).
pub const MU0_OVER_4PI: f64 = 1e-7;
