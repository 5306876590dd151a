//! Design optimisation: geometry that minimises the force ripple (DESIGN §6).
//!
//! Design variables `x` are numeric case fields (e.g. `magnets.pole_pitch_m`,
//! `guideway.coil_length_m`, `guideway.coil_spacing_m`, `magnets.length_m`) within bounds
//! `lo ≤ x ≤ hi`; the optimiser works in the normalised box `u = (x − lo) / (hi − lo) ∈ [0, 1]ⁿ`.
//!
//! **Objective.** At each design speed `v` and the design gap `z` (on a `[network]` case: the
//! height `z` of the magnets' centres over the unit's loops, and one unit pitch for the coil
//! period), the steady lift and drag are sampled over one coil period; their complex Fourier coefficients of harmonic `h` of the
//! coil-passing frequency, relative to the mean, are
//! `c_h = (2/S) Σ_k F(t_k) e^{−2πi h k / S} / |F̄|` (so `|c_h|` is [`crate::steady::Ripple`]'s
//! amplitude). The residual `r_v ∈ ℝ^{4K}` stacks `Re c_h, Im c_h` of lift and drag, `h = 1..K`,
//! and the objective is
//! ```text
//! f(x) = max_v ‖r_v(x)‖₂ = max_v sqrt( Σ_h |c_h^lift|² + |c_h^drag|² ),
//! ```
//! the worst root-sum-square ripple over the speeds. The coefficients (not their amplitudes) are
//! linearised, so the model stays smooth where a harmonic cancels.
//!
//! **Constraints**, written `c_i(x) ≥ 0` and normalised to order one:
//! `F̄_lift(v, z) / (m g) − 1` (the design flies at least at gap `z`), optionally
//! `(F̄_lift / F̄_drag) / (L/D)_min − 1`, optionally `(ζ(v) − ζ_min) / max(ζ_min, 0.01)` with `ζ`
//! the least-damped mode by the Hill route at the equilibrium gap (on a `[network]` case:
//! the Floquet route on the mesh currents, [`evaluate::DesignModel`]); and the linear geometric
//! conditions `τ_p ≥ l_magnet` (magnets do not overlap), `spacing ≥ √A_conductor` (coils do not
//! overlap), plus the bounds.
//!
//! **Method: sequential convex programming** with an exact ℓ1 penalty (merit
//! `φ = f + μ Σ_i max(0, −c_i)`). At the iterate `u` the residuals and constraints are
//! linearised by forward differences (`J_v`, `∇c_i`), and the second-order-cone subproblem
//! ```text
//! min_{d,t,s}  t + μ Σ s_i
//!   t ≥ ‖r_v + J_v d‖₂          (one SecondOrderConeT(1 + 4K) per speed)
//!   c_i + ∇c_i·d + s_i ≥ 0, s_i ≥ 0, linear geometry at u + d, 0 ≤ u + d ≤ 1, ‖d‖_∞ ≤ Δ
//! ```
//! is solved by Clarabel. The step is accepted when the ratio `ρ` of actual to predicted merit
//! reduction exceeds [`Settings::accept_ratio`]; `Δ` halves when `ρ < 1/4` and doubles when
//! `ρ > 3/4` on the trust-region boundary. The ripple landscape has many basins (one per
//! pole-pitch to coil-pitch ratio), so the method runs from several deterministic starts (the
//! case's own design and a Latin hypercube) and keeps the best feasible end point.
//!
//! | file | holds |
//! |---|---|
//! | `design.rs` | [`Problem`], design fields and bounds, applying a design to a case, linear geometry |
//! | `evaluate.rs` | [`Evaluator`]: steady states → residuals, constraints; evaluation counters |
//! | `subproblem.rs` | the SOCP step and the projection of a start onto the linear constraints |
//! | `scp.rs` | the trust-region loop from one start, the multi-start driver |
//! | `grid.rs` | dense grid search and the ripple landscape over two fields |
//! | `damping.rs` | smallest added vertical damping for a damping-factor target |
//! | `suspension.rs` | smallest secondary damper rate (bogie and car body) for a damping-factor target, least ζ against the rate |

pub mod damper_groups;
pub mod damping;
pub mod design;
pub mod evaluate;
pub mod grid;
pub mod scp;
pub mod subproblem;
pub mod suspension;

pub use damping::{smallest_added_damping, AddedDamping, DampingPoint, DampingStatus};
pub use design::{DesignField, Problem};
pub use evaluate::{Evaluation, Evaluator, SpeedMetrics};
pub use grid::{grid_search, GridResult};
pub use scp::{optimize, optimize_from, Iterate, OptimizeResult, Run, Settings, StopReason};
pub use suspension::{
    least_zeta_against_rate, smallest_secondary_damper, SecondaryDamper, SuspensionDesignError,
};

use crate::case::CaseError;
use thiserror::Error;

/// Bad optimisation input (reported as exit code 2 by the command line).
#[derive(Debug, Error)]
pub enum OptimizeError {
    /// A design field is not a numeric field of the case.
    #[error("design field `{field}`: {message}")]
    Field {
        /// The dotted field path.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Bounds are not finite or not increasing.
    #[error("design field `{field}`: bounds {lo}:{hi} must be finite with lo < hi")]
    Bounds {
        /// The dotted field path.
        field: String,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// A scalar setting is out of range.
    #[error("{name} = {value} is not allowed: must be {allowed}")]
    Setting {
        /// The setting.
        name: String,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: String,
    },
    /// The geometric constraints leave no design inside the bounds.
    #[error("no design within the bounds satisfies the geometric constraints ({detail})")]
    EmptyDesignSpace {
        /// Which constraint or solver status.
        detail: String,
    },
    /// The base case is invalid with a design applied.
    #[error(transparent)]
    Case(#[from] CaseError),
}
