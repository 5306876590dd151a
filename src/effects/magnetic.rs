//! Magnetic coupling of one guideway coil and the vehicle's magnets through the coil's flux
//! linkage `Ψ(q) = Σ_s I_s M_s(q)` and its pose derivatives (a [`MutualJet`] of the flux).
//!
//! ```text
//! generalised force    Q_a = i ∂Ψ/∂q_a
//! flux rate (EMF)      Ψ̇   = Σ_a ∂Ψ/∂q_a q̇_a
//! power on the vehicle Q·q̇ = i Ψ̇
//! ```
//!
//! Linearised about the steady motion (`x = v t`, current `i0(t)`), for the free dofs `a, b`:
//!
//! ```text
//! ∂Q_a/∂i = b_a = ∂Ψ/∂q_a        ∂Q_a/∂q_b = i0 h_ab,  h_ab = ∂²Ψ/∂q_a∂q_b
//! ∂Ψ̇/∂q̇_a = b_a                  ∂Ψ̇/∂q_a  = c_a = v ∂²Ψ/∂x∂q_a
//! ```
//!
//! These coefficients ([`Coupling`]) are linear in the jet, so the routes that interpolate
//! jets (the Floquet table) or transform them (the Hill spectra) interpolate or transform the
//! coupling instead.

use crate::geometry::Dof;
use crate::inductance::MutualJet;

/// Largest number of free dofs.
pub const MAX_FREE: usize = 6;

/// Linear coupling coefficients of one coil at one instant, indexed by free-dof position.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coupling {
    /// `b_a = ∂Ψ/∂q_a` (Wb/m, Wb/rad).
    pub b: [f64; MAX_FREE],
    /// `c_a = v ∂²Ψ/∂x∂q_a`.
    pub c: [f64; MAX_FREE],
    /// `h_ab = ∂²Ψ/∂q_a∂q_b`.
    pub h: [[f64; MAX_FREE]; MAX_FREE],
}

impl Coupling {
    /// The coefficients of `jet` at `speed` for the free dofs `free`.
    pub fn of(jet: &MutualJet, speed: f64, free: &[Dof]) -> Coupling {
        let mut out = Coupling::default();
        let x = Dof::X.index();
        for (a, da) in free.iter().enumerate() {
            out.b[a] = jet.grad[da.index()];
            out.c[a] = speed * jet.hess[x][da.index()];
            for (b, db) in free.iter().enumerate() {
                out.h[a][b] = jet.hess[da.index()][db.index()];
            }
        }
        out
    }

    /// `self += w · Coupling::of(jet, speed, free)` without forming it (the interpolation of the
    /// coefficients from a table of jets).
    #[inline]
    pub fn add_jet(&mut self, w: f64, jet: &MutualJet, speed: f64, free: &[Dof]) {
        let x = Dof::X.index();
        for (a, da) in free.iter().enumerate() {
            self.b[a] += w * jet.grad[da.index()];
            self.c[a] += w * speed * jet.hess[x][da.index()];
            for (b, db) in free.iter().enumerate() {
                self.h[a][b] += w * jet.hess[da.index()][db.index()];
            }
        }
    }
}

/// Generalised force `Q_a = i ∂Ψ/∂q_a` of a coil current `i` (A) on all six coordinates.
pub fn generalised_force(current: f64, jet: &MutualJet) -> [f64; 6] {
    jet.grad.map(|g| current * g)
}

/// Flux rate `Ψ̇ = Σ_a ∂Ψ/∂q_a q̇_a` (V) at the pose rates `qd`.
pub fn flux_rate(jet: &MutualJet, qd: &[f64; 6]) -> f64 {
    jet.grad.iter().zip(qd).map(|(g, v)| g * v).sum()
}

/// Power of the coil's force on the vehicle, `Q·q̇ = i Ψ̇` (W).
pub fn power(current: f64, jet: &MutualJet, qd: &[f64; 6]) -> f64 {
    current * flux_rate(jet, qd)
}
