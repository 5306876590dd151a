//! The height where the mean lift of a network carries the weight (for null-flux coils: the
//! sag of the magnets below the null line).
//!
//! `f(z) = F_lift(v, y, z) − W` is bracketed on `[z_lo, z_hi]` (`f(z_lo) > 0 > f(z_hi)`: the
//! lift falls as the magnets rise) and solved by regula falsi with the Illinois step (each
//! evaluation a steady state of module `steady`) until the bracket is shorter than
//! [`HEIGHT_TOLERANCE`]. The vertical stiffness `k = −dF_lift/dz` there is a central difference
//! over `±`[`STIFFNESS_STEP`] (truncation `k''' h²/6`: with lift close to linear in the sag,
//! below 1e-6 relative, `tests/network.rs`).

use super::steady::{network_steady, NetworkModel, NetworkSteady};
use crate::geometry::Pose;

/// Bracket length at which the search stops (m).
pub const HEIGHT_TOLERANCE: f64 = 1e-7;
/// Step of the stiffness difference (m).
pub const STIFFNESS_STEP: f64 = 1e-4;
/// Most regula-falsi steps.
const MAX_STEPS: usize = 100;

/// The outcome of the search.
#[derive(Clone, Debug, serde::Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum HeightEquilibrium {
    /// Lift = weight at `z`.
    Found {
        /// Height of the body origin (m).
        z_m: f64,
        /// `−dF_lift/dz` (N/m).
        stiffness_n_m: f64,
        /// The steady state there (not serialised).
        #[serde(skip)]
        steady: Box<NetworkSteady>,
    },
    /// The lift at the lowest height is below the weight.
    LiftBelowWeight {
        /// Lift at `z_lo` (N).
        lift_at_lowest_n: f64,
    },
    /// The lift at the highest height is above the weight.
    LiftAboveWeight {
        /// Lift at `z_hi` (N).
        lift_at_highest_n: f64,
    },
}

/// Search `z ∈ [z_lo, z_hi]` at `speed` and lateral offset `y` for lift = `weight` (module docs).
pub fn height_equilibrium(
    model: &NetworkModel,
    speed: f64,
    y: f64,
    weight: f64,
    (z_lo, z_hi): (f64, f64),
) -> HeightEquilibrium {
    let at = |z: f64| {
        network_steady(
            model,
            speed,
            &Pose {
                q: [0.0, y, z, 0.0, 0.0, 0.0],
            },
        )
    };
    let (mut a, mut b) = (z_lo, z_hi);
    let (mut fa, mut fb) = (at(a).lift() - weight, at(b).lift() - weight);
    if fa < 0.0 {
        return HeightEquilibrium::LiftBelowWeight {
            lift_at_lowest_n: fa + weight,
        };
    }
    if fb > 0.0 {
        return HeightEquilibrium::LiftAboveWeight {
            lift_at_highest_n: fb + weight,
        };
    }
    let mut side = 0;
    for _ in 0..MAX_STEPS {
        if b - a <= HEIGHT_TOLERANCE {
            break;
        }
        let c = ((a * fb - b * fa) / (fb - fa)).clamp(a, b);
        let fc = at(c).lift() - weight;
        if fc == 0.0 {
            (a, b) = (c, c);
            break;
        }
        if fc > 0.0 {
            (a, fa) = (c, fc);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            (b, fb) = (c, fc);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    let z = if fa.abs() < fb.abs() { a } else { b };
    let h = STIFFNESS_STEP;
    let stiffness = -(at(z + h).lift() - at(z - h).lift()) / (2.0 * h);
    HeightEquilibrium::Found {
        z_m: z,
        stiffness_n_m: stiffness,
        steady: Box::new(at(z)),
    }
}
