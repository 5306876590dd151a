//! Equilibrium gap at a speed: the gap where the mean lift equals the weight.
//!
//! The mean lift of an EDS suspension falls with the gap, so the equilibrium is the root of
//! `F_lift(z) - m g` on the case's gap range `[gap_min, gap_max]` (Brent's method on the spectral
//! steady state, to [`GAP_TOLERANCE`]). Without a sign change there is no equilibrium in the
//! range: too slow or too heavy (lift below the weight even at `gap_min`), or lift above the
//! weight even at `gap_max`. Both are outcomes, not errors.

use super::steady_spectral;
use crate::model::Maglev;
use crate::quadrature::brent_root;

/// Absolute tolerance of the equilibrium gap (m).
pub const GAP_TOLERANCE: f64 = 1e-10;

/// Outcome of the equilibrium search at one speed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Equilibrium {
    /// Mean lift equals the weight at `gap`.
    Found {
        /// Equilibrium gap (m).
        gap: f64,
        /// Vertical stiffness `-dF_lift/dz` there (N/m), by a central difference of the
        /// steady state (step 1e-5 m).
        stiffness: f64,
    },
    /// Even at the smallest gap of the range the lift is below the weight.
    LiftBelowWeight {
        /// Mean lift at `gap_min` (N).
        lift_at_min_gap: f64,
        /// Weight (N).
        weight: f64,
    },
    /// Even at the largest gap of the range the lift exceeds the weight.
    LiftAboveWeight {
        /// Mean lift at `gap_max` (N).
        lift_at_max_gap: f64,
        /// Weight (N).
        weight: f64,
    },
}

impl Equilibrium {
    /// The gap when found.
    pub fn gap(&self) -> Option<f64> {
        match self {
            Equilibrium::Found { gap, .. } => Some(*gap),
            _ => None,
        }
    }
}

/// Search the equilibrium gap at `speed` within `[gap_min, gap_max]`.
pub fn equilibrium_gap(model: &Maglev, speed: f64, gap_min: f64, gap_max: f64) -> Equilibrium {
    let weight = model.vehicle.weight();
    let excess = |z: f64| steady_spectral(model, speed, z).mean_lift() - weight;
    let at_min = excess(gap_min);
    if at_min < 0.0 {
        return Equilibrium::LiftBelowWeight { lift_at_min_gap: at_min + weight, weight };
    }
    let at_max = excess(gap_max);
    if at_max > 0.0 {
        return Equilibrium::LiftAboveWeight { lift_at_max_gap: at_max + weight, weight };
    }
    match brent_root(excess, gap_min, gap_max, GAP_TOLERANCE) {
        Some(gap) => {
            let h = 1e-5;
            let stiffness = -(excess(gap + h) - excess(gap - h)) / (2.0 * h);
            Equilibrium::Found { gap, stiffness }
        }
        // A sign change was established above, so Brent always returns a root.
        None => Equilibrium::LiftBelowWeight { lift_at_min_gap: at_min + weight, weight },
    }
}
