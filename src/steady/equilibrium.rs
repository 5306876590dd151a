//! Equilibrium gap at a speed: the gap where the mean lift equals the weight.
//!
//! The mean lift of an EDS suspension falls with the gap, so the equilibrium is the root of
//! `F_lift(z) - m g` on the case's gap range `[gap_min, gap_max]` (safeguarded Newton's method on
//! the spectral mean lift with its exact gap derivative, to [`GAP_TOLERANCE`]; see
//! [`equilibrium_gap`]). Without a sign change there is no equilibrium in the
//! range: too slow or too heavy (lift below the weight even at `gap_min`), or lift above the
//! weight even at `gap_max`. Both are outcomes, not errors.

use super::profile::FluxProfile;
use super::spectral::mean_lift_and_slope;
use crate::geometry::Dof;
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::quadrature::brent_root;

/// Absolute tolerance of the equilibrium gap (m).
pub const GAP_TOLERANCE: f64 = 1e-10;

/// A fine Newton step below this (m) is taken as the last one (its own error is ~1e-15 m).
const FINAL_STEP: f64 = 1e-8;

/// Outcome of the equilibrium search at one speed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Equilibrium {
    /// Mean lift equals the weight at `gap`.
    Found {
        /// Equilibrium gap (m).
        gap: f64,
        /// Vertical stiffness `-dF_lift/dz` there (N/m): the exact derivative of the spectral
        /// mean lift (Hessian flux jets), see [`mean_lift_and_slope`].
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
    /// One sentence for the outputs: the gap, or why there is none in `[gap_min, gap_max]`.
    pub fn message(&self, gap_min: f64, gap_max: f64) -> String {
        match self {
            Equilibrium::Found { gap, stiffness } => format!(
                "equilibrium gap {gap:.6} m (vertical stiffness {stiffness:.4e} N/m)"
            ),
            Equilibrium::LiftBelowWeight {
                lift_at_min_gap,
                weight,
            } => format!(
                "no equilibrium in the gap range [{gap_min}, {gap_max}] m: lift {lift_at_min_gap:.1} N at the smallest gap is below the weight {weight:.1} N (too slow or too heavy)"
            ),
            Equilibrium::LiftAboveWeight {
                lift_at_max_gap,
                weight,
            } => format!(
                "no equilibrium in the gap range [{gap_min}, {gap_max}] m: lift {lift_at_max_gap:.1} N at the largest gap exceeds the weight {weight:.1} N (raise operating.gap_max_m)"
            ),
        }
    }

    /// The gap when found.
    pub fn gap(&self) -> Option<f64> {
        match self {
            Equilibrium::Found { gap, .. } => Some(*gap),
            _ => None,
        }
    }
}

/// Mean lift (N) and its gap derivative (N/m) at one gap on `s_per` samples per period with
/// influence half-length `x_edge` (m).
fn lift_at(model: &Maglev, speed: f64, gap: f64, s_per: usize, x_edge: f64) -> (f64, f64) {
    if model.n_rows() > 1 {
        // Independent coil rows: lifts and slopes add.
        return model.rows().iter().fold((0.0, 0.0), |acc, row| {
            let (f, s) = lift_at(row, speed, gap, s_per, x_edge);
            (acc.0 + f, acc.1 + s)
        });
    }
    let step = model.guideway.pitch / s_per as f64;
    let profile = FluxProfile::with_edge(
        model,
        gap,
        step,
        x_edge,
        &[Dof::X, Dof::Y, Dof::Z],
        JetOrder::Hessian,
    );
    mean_lift_and_slope(model, speed, &profile, s_per)
}

/// Lift and slope on the case's grid (the definition of the equilibrium).
fn fine_lift(model: &Maglev, speed: f64, gap: f64) -> (f64, f64) {
    lift_at(
        model,
        speed,
        gap,
        model.samples_per_period,
        model.influence_half_length(gap),
    )
}

/// A bracket `[a, b]` of the root of `F - W` (`F` falls with the gap), with flags telling
/// whether the sign of `F - W` has been evaluated at each end.
struct Bracket {
    a: f64,
    b: f64,
    a_known: bool,
    b_known: bool,
}

impl Bracket {
    fn update(&mut self, z: f64, lift: f64, weight: f64) {
        if lift > weight {
            (self.a, self.a_known) = (z, true);
        } else {
            (self.b, self.b_known) = (z, true);
        }
    }

    /// Next iterate from the Newton step on `ln(F / W)` at `z`: the step when it stays inside
    /// the bracket; an unevaluated end of the range when the step goes beyond it; else the
    /// midpoint.
    fn next(&self, z: f64, lift: f64, slope: f64, weight: f64) -> f64 {
        let newton = if lift > 0.0 && slope < 0.0 {
            z - (lift / weight).ln() * lift / slope
        } else {
            f64::NAN
        };
        if !newton.is_finite() {
            0.5 * (self.a + self.b)
        } else if newton <= self.a {
            if self.a_known {
                0.5 * (self.a + self.b)
            } else {
                self.a
            }
        } else if newton >= self.b {
            if self.b_known {
                0.5 * (self.a + self.b)
            } else {
                self.b
            }
        } else {
            newton
        }
    }
}

/// Search the equilibrium gap at `speed` within `[gap_min, gap_max]`.
///
/// Method: the mean lift and its exact gap derivative come from one spectral solve
/// ([`mean_lift_and_slope`]); the root of `ln(F / W)` (nearly linear in the gap) is found by
/// Newton's method kept inside a bracket (bisection otherwise; an end of the range is evaluated
/// only when a step goes beyond it, and classifies the outcome there), first on a coarse grid
/// (`S / 4` samples per period, influence edge held: a quarter of the flux jets, lift within
/// ~1e-7 relative at the equilibrium gaps) from the middle of the range, then on the case's
/// grid until the Newton step is below 1e-8 m, which is then taken as the last correction
/// (error ~1e-15 m, well inside [`GAP_TOLERANCE`]): usually four coarse evaluations and one
/// fine one instead of the ~19 fine ones of Brent's method. The stiffness is the exact `-dF/dz`
/// there. Outcomes
/// decided on the coarse grid are confirmed on the fine one; a failed Newton iteration falls
/// back to Brent's method on the fine lift. Assumes, like the bracket test it replaces, that
/// the lift falls with the gap.
pub fn equilibrium_gap(model: &Maglev, speed: f64, gap_min: f64, gap_max: f64) -> Equilibrium {
    let weight = model.vehicle.weight();
    let fine = model.samples_per_period;
    let coarse = if fine.is_multiple_of(4) && fine >= 32 {
        fine / 4
    } else {
        fine
    };
    let mut z = 0.5 * (gap_min + gap_max);
    let mut bracket = Bracket {
        a: gap_min,
        b: gap_max,
        a_known: false,
        b_known: false,
    };
    // Coarse stage, with the influence edge of the middle of the range held (the coarse lift
    // only has to bring the fine iteration within its last step).
    let x_edge = model.influence_half_length(z);
    for _ in 0..60 {
        let (lift, slope) = lift_at(model, speed, z, coarse, x_edge);
        bracket.update(z, lift, weight);
        if z == gap_min && lift < weight {
            let (lift_at_min_gap, ..) = fine_lift(model, speed, gap_min);
            if lift_at_min_gap < weight {
                return Equilibrium::LiftBelowWeight {
                    lift_at_min_gap,
                    weight,
                };
            }
        }
        if z == gap_max && lift > weight {
            let (lift_at_max_gap, ..) = fine_lift(model, speed, gap_max);
            if lift_at_max_gap > weight {
                return Equilibrium::LiftAboveWeight {
                    lift_at_max_gap,
                    weight,
                };
            }
        }
        let next = bracket.next(z, lift, slope, weight);
        let done = (next - z).abs() < 1e-7 || coarse == fine;
        z = next;
        if done {
            break;
        }
    }
    // Fine stage; the coarse bracket may miss the fine root by the coarse error, so the fine
    // iteration has its own bracket over the whole range.
    let mut bracket = Bracket {
        a: gap_min,
        b: gap_max,
        a_known: false,
        b_known: false,
    };
    for _ in 0..30 {
        let (lift, slope) = fine_lift(model, speed, z);
        bracket.update(z, lift, weight);
        if z == gap_min && lift < weight {
            return Equilibrium::LiftBelowWeight {
                lift_at_min_gap: lift,
                weight,
            };
        }
        if z == gap_max && lift > weight {
            return Equilibrium::LiftAboveWeight {
                lift_at_max_gap: lift,
                weight,
            };
        }
        let next = bracket.next(z, lift, slope, weight);
        if (next - z).abs() < FINAL_STEP && lift > 0.0 && slope < 0.0 {
            // The Newton step itself is the last correction: its error is ~ f''/(2f') Δ² with
            // f = ln F nearly linear (< 1e-14 m for Δ < 1e-8 m). The slope moves to first order
            // as for an exponential lift, F'' = F'² / F (error ~ Δ |f''| / |f'| relative).
            let gap = next;
            let slope_at_gap = slope + (gap - z) * slope * slope / lift;
            return Equilibrium::Found {
                gap,
                stiffness: -slope_at_gap,
            };
        }
        z = next;
    }
    // Not converged (a lift that does not fall with the gap?): the bracket test and Brent's
    // method on the fine lift.
    let excess = |z: f64| fine_lift(model, speed, z).0 - weight;
    let at_min = excess(gap_min);
    if at_min < 0.0 {
        return Equilibrium::LiftBelowWeight {
            lift_at_min_gap: at_min + weight,
            weight,
        };
    }
    let at_max = excess(gap_max);
    if at_max > 0.0 {
        return Equilibrium::LiftAboveWeight {
            lift_at_max_gap: at_max + weight,
            weight,
        };
    }
    match brent_root(excess, gap_min, gap_max, GAP_TOLERANCE) {
        Some(gap) => Equilibrium::Found {
            gap,
            stiffness: -fine_lift(model, speed, gap).1,
        },
        None => Equilibrium::LiftBelowWeight {
            lift_at_min_gap: at_min + weight,
            weight,
        },
    }
}
