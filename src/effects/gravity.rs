//! Gravity on a vehicle whose centre of mass sits at `c` in the body frame (origin in the
//! magnet plane), exact in the attitude (`R = Rz Ry Rx`, only `θx`, `θy` move `(R c)_z`):
//!
//! ```text
//! V(q)      = m g (z + (R c)_z),   (R c)_z = -sin θy c_x + cos θy sin θx c_y + cos θy cos θx c_z
//! Q         = -∂V/∂q
//! ∂Q/∂q     = -∂²V/∂q∂q            (at zero angles: m g c_z on roll and on pitch, zero elsewhere)
//! ```
//!
//! In the sign of the linearised `M δq'' = ... + K δq`, a positive `K` destabilises: a centre of
//! mass above the magnets is an inverted pendulum.

use super::{MechanicalEffect, Pose6};
use crate::geometry::Dof;

/// Gravity: weight `m g` (N) and centre-of-mass offset `c` (m, body frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gravity {
    /// `m g` (N).
    pub weight: f64,
    /// Centre of mass in the body frame (m).
    pub center_of_mass: [f64; 3],
}

impl Gravity {
    /// `(sin θx, cos θx, sin θy, cos θy)` of `q`.
    fn trig(q: &Pose6) -> (f64, f64, f64, f64) {
        let (sa, ca) = q[Dof::Roll.index()].sin_cos();
        let (sb, cb) = q[Dof::Pitch.index()].sin_cos();
        (sa, ca, sb, cb)
    }
}

impl MechanicalEffect for Gravity {
    fn name(&self) -> &'static str {
        "gravity"
    }

    fn add_force(&self, q: &Pose6, _qd: &Pose6, out: &mut Pose6) {
        let [cx, cy, cz] = self.center_of_mass;
        let (sa, ca, sb, cb) = Self::trig(q);
        let w = self.weight;
        out[Dof::Z.index()] -= w;
        out[Dof::Roll.index()] -= w * (cb * ca * cy - cb * sa * cz);
        out[Dof::Pitch.index()] -= w * (-cb * cx - sb * sa * cy - sb * ca * cz);
    }

    fn add_jacobian(&self, q: &Pose6, _qd: &Pose6, k: &mut [Pose6; 6], _d: &mut [Pose6; 6]) {
        let [cx, cy, cz] = self.center_of_mass;
        let (sa, ca, sb, cb) = Self::trig(q);
        let w = self.weight;
        let (r, p) = (Dof::Roll.index(), Dof::Pitch.index());
        let cross = w * sb * (ca * cy - sa * cz);
        k[r][r] += w * cb * (sa * cy + ca * cz);
        k[r][p] += cross;
        k[p][r] += cross;
        k[p][p] += w * (-sb * cx + cb * (sa * cy + ca * cz));
    }

    fn potential(&self, q: &Pose6) -> Option<f64> {
        let [cx, cy, cz] = self.center_of_mass;
        let (sa, ca, sb, cb) = Self::trig(q);
        Some(self.weight * (q[Dof::Z.index()] - sb * cx + cb * sa * cy + cb * ca * cz))
    }
}
