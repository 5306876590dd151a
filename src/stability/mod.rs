//! Stability of the steady motion: linearisation about the periodic steady state, Floquet and
//! Hill eigenvalues, the damping factor of each mode, and damping against speed.
//!
//! Damping factor: `ζ = -Re λ / |λ|` for the mode exponent `λ`; it equals `δ / sqrt(4π² + δ²)`
//! for the logarithmic decrement `δ` of the free oscillation. Positive: the motion decays.

pub mod curve;
pub mod floquet;
pub mod hill;
pub mod linear;
pub mod mesh_window;
pub mod modes;

use crate::periodic::PeriodicError;
use thiserror::Error;

/// Numerical failures of the stability routes (reported as outcomes by the callers).
#[derive(Debug, Error)]
pub enum StabilityError {
    /// The monodromy integration or the Floquet exponent failed.
    #[error("Floquet route failed: {0}")]
    Periodic(#[from] PeriodicError),
    /// The eigenvalue solver failed.
    #[error("eigenvalue solver failed on a {dim}x{dim} matrix")]
    Eigen {
        /// Matrix dimension.
        dim: usize,
    },
    /// The secant iteration of the Hill characteristic equation did not converge.
    #[error(
        "Hill root not converged after {iterations} iterations (relative residual {residual:e})"
    )]
    HillNotConverged {
        /// Iterations done.
        iterations: usize,
        /// `|f(s)| / (m |s|²)` at the last iterate.
        residual: f64,
    },
    /// The Hill truncation has not converged: the outermost harmonics hold too much energy.
    #[error("Hill truncation not converged at K = {harmonics}: the outermost harmonics hold {share:e} of the mode energy, allowed {tolerance:e} (raise K or use the Floquet route)")]
    HillTruncation {
        /// The truncation K.
        harmonics: usize,
        /// Energy share of `|k| = K`.
        share: f64,
        /// The allowed share.
        tolerance: f64,
    },
    /// Two unknowns of the Hill route converged to one root (a bogie's start reached the car
    /// body's root).
    #[error("Hill route: the roots of {dof} and {other} are one root (the secant from {dof}'s start reached {other}'s mode); use the Floquet route")]
    HillSameRoot {
        /// The unknown whose root repeats.
        dof: String,
        /// The unknown that had it first.
        other: String,
    },
    /// The Hill route does not cover this vehicle.
    #[error("Hill route: {0} is not supported; use the Floquet route")]
    HillUnsupported(String),
    /// No eigenvalue could be attributed to a degree of freedom.
    #[error("no mode found for degree of freedom {dof}")]
    NoMode {
        /// The dof.
        dof: String,
    },
}
