//! The scaled state vector of the time domain: the shared
//! [`crate::effects::StateLayout`] (currents, free coordinates, rates, controller states), then
//! the period integrals of the coordinates and of the powers, with the scales that keep its
//! entries of order one.

use super::rhs::Instant;
use crate::effects::StateLayout;
use crate::geometry::Dof;

/// Length scale of translations (m) and angles (rad) in the scaled state.
const POSE_SCALE: f64 = 1e-2;
/// Rate scale of the pose velocities (1/s).
const RATE_SCALE: f64 = 10.0;
/// Number of power integrals: propulsion, resistive, vertical, damper, and with a car body
/// its suspension dampers' ([`Layout::powers`]).
pub(crate) const N_POWERS: usize = 5;

/// Offsets and scales of the state vector: the shared [`StateLayout`] (currents, free
/// coordinates, rates), then the period integrals of the coordinates and of the powers.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    pub state: StateLayout,
    pub i_scale: f64,
    pub e_scale: f64,
    pub period: f64,
}

impl Layout {
    /// Window coil currents of all rows.
    pub fn n(&self) -> usize {
        self.state.coils
    }
    pub fn free(&self) -> &[Dof] {
        &self.state.free
    }
    pub fn nf(&self) -> usize {
        self.state.nf()
    }
    pub fn dim(&self) -> usize {
        self.state.dim() + self.nf() + self.powers()
    }
    /// Power integrals in the state: [`N_POWERS`] with a car body, one fewer without (so
    /// that a rigid vehicle's runs are those of the state without the suspension's).
    pub fn powers(&self) -> usize {
        N_POWERS - usize::from(self.state.body.is_empty())
    }
    pub fn pos(&self, a: usize) -> usize {
        self.state.pos(a)
    }
    pub fn vel(&self, a: usize) -> usize {
        self.state.vel(a)
    }
    pub fn qint(&self, a: usize) -> usize {
        self.state.dim() + a
    }
    pub fn power(&self, p: usize) -> usize {
        self.state.dim() + self.nf() + p
    }
    pub fn pose_scale(&self) -> f64 {
        POSE_SCALE
    }
    pub fn rate_scale(&self) -> f64 {
        POSE_SCALE * RATE_SCALE
    }
    /// The controller states (SI: m) of the scaled state `y`.
    pub fn controllers(&self, y: &[f64]) -> Vec<f64> {
        y[self.state.controller_block()]
            .iter()
            .map(|s| s * POSE_SCALE)
            .collect()
    }
    /// Coordinate `a` (the bogie's free dofs, then the car body's) and its rate as the state
    /// holds them: their values, or for a free surge its departure `x - v τ`, `ẋ - v` from
    /// the steady motion.
    pub fn departure(&self, now: &Instant, a: usize, speed: f64, tau: f64) -> (f64, f64) {
        let Some(d) = self.state.bogie_dof(a) else {
            let d = self.state.body[a - self.state.n_bogie_coordinates()].index();
            return (now.p[d], now.pd[d]);
        };
        let (q, qd) = match a / self.free().len() {
            0 => (now.q[d.index()], now.qd[d.index()]),
            g => (
                now.others[g - 1].q[d.index()],
                now.others[g - 1].qd[d.index()],
            ),
        };
        if d == Dof::X {
            (q - speed * tau, qd - speed)
        } else {
            (q, qd)
        }
    }
}
