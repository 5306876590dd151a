//! Physical effects, each written once: its generalised force, its contribution to the Jacobian
//! of the linearised equations, and its power.
//!
//! Every route calls these and none re-derives a term: the time-domain right-hand side
//! ([`crate::timedomain`]) takes the forces and powers; the linearisation
//! ([`crate::stability::linear`]), the Floquet modal system and the Hill matrix
//! ([`crate::stability::hill`]) take the Jacobians.
//!
//! | file | effect | force | Jacobian | power |
//! |---|---|---|---|---|
//! | [`magnetic`] | flux coupling of a coil and the magnets | `Q_a = i ∂Ψ/∂q_a` | `∂Q_a/∂q_b = i ∂²Ψ/∂q_a∂q_b`, `∂Q_a/∂i = ∂Ψ/∂q_a`, `∂Ψ̇/∂q_a = v ∂²Ψ/∂x∂q_a`, `∂Ψ̇/∂q̇_a = ∂Ψ/∂q_a` | `Q·q̇ = i Ψ̇` |
//! | [`circuit`] | guideway coil circuits | `L di/dt = -R i - Ψ̇` | `-L⁻¹R` | `Σ R i²` dissipated |
//! | [`gravity`] | exact gravity of an offset centre of mass | `-∂V/∂q`, `V = m g (z + (R c)_z)` | `-∂²V/∂q∂q` | `-dV/dt` |
//! | [`damper`] | added vertical damping to the ground | `Q_z = -c ż` | `∂Q_z/∂ż = -c` | `-c ż²` |
//! | [`trim`] | constant trim of the reference attitude | `T` | 0 | `T·q̇ = -d(-T·q)/dt` |
//! | [`aero`] | aerodynamic drag of a free surge | `Q_x = -k ẋ|ẋ|` | `∂Q_x/∂ẋ = -2k|ẋ|` | `-k|ẋ|³` |
//! | [`suspension`] | secondary spring-damper between points `a` (body A) and `b` (body B) | `f = -(k Δ + c Δ̇)` on `b`, `-f` on `a`, `Δ = u_b - u_a`, `u = t + θ × r` | `-Jᵀ k J`, `-Jᵀ c J` over both bodies | `-Σ c Δ̇²` dissipated, `V = ½ Σ k Δ²` |
//! | [`propulsion`] | thrust of a free surge, PI speed loop | `F_p = F_0 + k_p (v_0 - ẋ) + k_i s`, `ṡ = v_0 - ẋ` | `-k_p`, `∂F_p/∂s = k_i`, `∂ṡ/∂ẋ = -1` | `F_p ẋ` |
//!
//! The inertia (mass matrix of the free dofs, kinetic energy) is [`Mechanics`]; the state
//! layout shared by the routes is [`StateLayout`].

pub mod aero;
pub mod circuit;
pub mod damper;
pub mod gravity;
pub mod magnetic;
mod mechanics;
pub mod propulsion;
mod state;
pub mod suspension;
pub mod trim;

#[cfg(test)]
mod tests;

pub use mechanics::{inverse, reference_motion, Mechanics};
pub use state::{coordinate_name, StateLayout};

/// Six pose coordinates or rates in [`crate::geometry::Dof`] order.
pub type Pose6 = [f64; 6];

/// A mechanical effect: a generalised force on the pose coordinates from the pose and its rates.
pub trait MechanicalEffect {
    /// Short name (diagnostics, tests).
    fn name(&self) -> &'static str;

    /// Add the generalised force `Q(q, q̇)` (N, N m; [`crate::geometry::Dof`] order) to `out`.
    fn add_force(&self, q: &Pose6, qd: &Pose6, out: &mut Pose6);

    /// Add `K_ab = ∂Q_a/∂q_b` and `D_ab = ∂Q_a/∂q̇_b` at `(q, q̇)` (all six coordinates).
    fn add_jacobian(&self, q: &Pose6, qd: &Pose6, k: &mut [Pose6; 6], d: &mut [Pose6; 6]);

    /// Potential `V(q)` (J) when the force is conservative (`Q = -∂V/∂q`), else `None`.
    fn potential(&self, q: &Pose6) -> Option<f64>;

    /// Power of the force on the moving vehicle, `Q·q̇` (W).
    fn power(&self, q: &Pose6, qd: &Pose6) -> f64 {
        let mut f = [0.0; 6];
        self.add_force(q, qd, &mut f);
        f.iter().zip(qd).map(|(f, v)| f * v).sum()
    }
}
