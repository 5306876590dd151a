//! Added vertical damping between the vehicle and the ground (the `--target-zeta` design
//! variable, `vehicle.added_damping_n_s_m`):
//!
//! ```text
//! Q_z = -c ż,   ∂Q_z/∂ż = -c,   power Q_z ż = -c ż² (dissipated)
//! ```

use super::{MechanicalEffect, Pose6};
use crate::geometry::Dof;

/// A linear damper on the heave coordinate, rate `c` (N s/m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damper {
    /// Damping rate (N s/m).
    pub rate: f64,
}

impl MechanicalEffect for Damper {
    fn name(&self) -> &'static str {
        "added damping"
    }

    fn add_force(&self, _q: &Pose6, qd: &Pose6, out: &mut Pose6) {
        out[Dof::Z.index()] -= self.rate * qd[Dof::Z.index()];
    }

    fn add_jacobian(&self, _q: &Pose6, _qd: &Pose6, _k: &mut [Pose6; 6], d: &mut [Pose6; 6]) {
        let z = Dof::Z.index();
        d[z][z] -= self.rate;
    }

    fn potential(&self, _q: &Pose6) -> Option<f64> {
        None
    }
}
