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
//!
//! A free surge is linearised along the track position instead of the time (the exact
//! surge-heave coupling of an endless guideway, [`surge_rate_emf`]): the position `δx` along
//! the track enters no equation (`c_x = 0`, `h_ax = 0`; the whole motion shifted along the
//! track is again a solution, so `δx` is neutral: multiplier 1, eigenvector `e_x`, no mode),
//! and a speed change `δẋ` enters the coil circuits through `e_x = -R i0 / v` instead of
//! `b_x`, the force on the vehicle through `b_x` as any rate.
//!
//! Why not `δx` in time: the steady motion the routes linearise about holds the pose at its
//! mean (the ripple of the motion itself is neglected), so the linearised system is not exactly
//! translation invariant; the neutral pair (translation and speed) is degenerate, and the
//! neglected ripple split it by its square root: `Re λ = +0.095 s⁻¹` at 10 m/s (two SCMs,
//! constant thrust), larger than the physical surge exponent `-(dF_d/dv)/m` itself. Along the
//! track (independent variable `ξ = x`, `d/dt = ẋ d/dξ`, written in the reference time
//! `τ = ξ / v`) no neutral direction exists and the same neglect stays of second order.

use crate::geometry::Dof;
use crate::inductance::MutualJet;

/// Rate coefficient of a free surge in a coil circuit, `e_x` (V per m/s) of
/// `L δi' = -R δi - Σ_b c_b δq_b - Σ_b e_b δq̇_b` with `e_b = b_b` for every other dof.
///
/// Along the track (module docs) the circuit is `(R/ẋ) i + L di/dξ = -∂Ψ/∂x - Σ_a ∂Ψ/∂q_a
/// (q̇_a/ẋ)`; perturbing `ẋ = v + δẋ` about the steady current `i0` gives the forcing
/// `(R/v) i0 δẋ` (in `τ = ξ/v`): a faster vehicle sees the same flux along the track in less
/// time, so the circuit's resistance weighs less against its inductance. It holds both the
/// amplitude and the frequency change of the EMF that a time-domain linearisation carries in
/// `b_x δẋ` and in the growth of `δx`.
pub fn surge_rate_emf(resistance: f64, steady_current: f64, speed: f64) -> f64 {
    -resistance * steady_current / speed
}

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
        out.add_jet(1.0, jet, speed, free);
        out
    }

    /// `self += w · Coupling::of(jet, speed, free)` without forming it (the interpolation of the
    /// coefficients from a table of jets).
    #[inline]
    pub fn add_jet(&mut self, w: f64, jet: &MutualJet, speed: f64, free: &[Dof]) {
        let x = Dof::X.index();
        for (a, da) in free.iter().enumerate() {
            self.b[a] += w * jet.grad[da.index()];
            // The position of a free surge is neutral (module docs).
            if *da == Dof::X {
                continue;
            }
            self.c[a] += w * speed * jet.hess[x][da.index()];
            for (b, db) in free.iter().enumerate() {
                self.h[b][a] += w * jet.hess[db.index()][da.index()];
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
