//! Aerodynamic drag on a free surge (report Eq. 14, `F_ad`):
//!
//! ```text
//! Q_x = -k ẋ |ẋ|,   ∂Q_x/∂ẋ = -2 k |ẋ|,   power Q_x ẋ = -k |ẋ|³ (dissipated)
//! ```
//! with `k = ½ ρ C_d A` (`propulsion.aero_drag_n_s2_m2`). With the speed held the propulsion
//! supplies it and it does not enter the vehicle's equations.

use super::{MechanicalEffect, Pose6};
use crate::geometry::Dof;

/// Quadratic drag on `x`, coefficient `k` (N s²/m²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroDrag {
    /// `k = ½ ρ C_d A` (N s²/m²); zero when the surge is held.
    pub coefficient: f64,
}

impl AeroDrag {
    /// The drag force magnitude at speed `v` (N, positive retarding for `v > 0`).
    pub fn drag(&self, v: f64) -> f64 {
        self.coefficient * v * v.abs()
    }
}

impl MechanicalEffect for AeroDrag {
    fn name(&self) -> &'static str {
        "aerodynamic drag"
    }

    fn add_force(&self, _q: &Pose6, qd: &Pose6, out: &mut Pose6) {
        out[Dof::X.index()] -= self.drag(qd[Dof::X.index()]);
    }

    fn add_jacobian(&self, _q: &Pose6, qd: &Pose6, _k: &mut [Pose6; 6], d: &mut [Pose6; 6]) {
        let x = Dof::X.index();
        d[x][x] -= 2.0 * self.coefficient * qd[x].abs();
    }

    fn potential(&self, _q: &Pose6) -> Option<f64> {
        None
    }
}
