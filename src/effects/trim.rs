//! Constant trim forces that hold the reference attitude (`T_a = -mean Q_a` of the steady
//! motion for the free dofs other than heave; module docs of [`crate::stability::linear`]):
//!
//! ```text
//! Q = T,   ∂Q/∂q = ∂Q/∂q̇ = 0,   V = -T·q,   power T·q̇ = -dV/dt
//! ```
//!
//! A constant force does not enter the Jacobian; its potential belongs to the mechanical
//! energy of the time-domain balance.

use super::{MechanicalEffect, Pose6};

/// Constant generalised forces `T` (N, N m) in [`crate::geometry::Dof`] order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Trim {
    /// The forces.
    pub forces: Pose6,
}

impl MechanicalEffect for Trim {
    fn name(&self) -> &'static str {
        "trim"
    }

    fn add_force(&self, _q: &Pose6, _qd: &Pose6, out: &mut Pose6) {
        out.iter_mut().zip(&self.forces).for_each(|(o, t)| *o += t);
    }

    fn add_jacobian(&self, _q: &Pose6, _qd: &Pose6, _k: &mut [Pose6; 6], _d: &mut [Pose6; 6]) {}

    fn potential(&self, q: &Pose6) -> Option<f64> {
        Some(-self.forces.iter().zip(q).map(|(t, q)| t * q).sum::<f64>())
    }
}
