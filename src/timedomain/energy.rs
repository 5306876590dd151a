//! The energy balance of a run (report Eq. 1; DESIGN.md section 2).
//!
//! With the magnet currents constant, over `[0, t]`
//!
//! ```text
//! W_p = ΔE_mag + E_out + W_R + W_c + W_s + ΔE_mech
//! W_p   = ∫ F_p ẋ dt              propulsion work (speed held: F_p = drag = -Q_x, ẋ = v)
//! ΔE_mag = ½ iᵀ L_w i |_0^t       stored magnetic energy of the window coils
//! E_out = Σ ΔE_out                energy carried out by the coils leaving the window
//! W_R   = ∫ Σ R i² dt             resistive loss in the window
//! W_c   = ∫ (c ż² + k_ad ẋ³) dt   added damper and aerodynamic loss (free surge)
//! W_s   = ∫ Σ c_s Δ̇² dt           secondary suspension dampers (with a car body)
//! ΔE_mech = ½ q̇ᵀ M q̇ + V_g(q) - T · q + ½ Σ m_b ṗ² + ½ Σ k_s Δ² + m_b g p_z |_0^t
//!           (free dofs: x only when the surge is free; V_g = m g (z + (R c)_z); T: trim;
//!            the car body's terms over its free dofs `p`, with its springs and weight)
//! ```
//! The residual `W_p - (right-hand side)` vanishes for the exact solution; it measures the
//! integration error and is reported relative to the dissipated energy `W_R + E_out + W_c`.
//! The vertical work `∫ Q_z ż dt` is reported too: the work of the lift on the vertical
//! motion. Positive means the vertical motion gains energy from the magnetic field (the
//! suspension pumps it: negative damping); negative means the coils take energy from it
//! (damped).

/// Energy terms accumulated over a run (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct EnergyBudget {
    /// `∫ F_p v dt`, the work taken from the longitudinal motion.
    pub propulsion_work: f64,
    /// `∫ Σ R i² dt` of the window coils.
    pub resistive_loss: f64,
    /// Energy stored in the coils when they left the window (dissipated later, behind).
    pub carried_out: f64,
    /// `∫ c ż² dt` of the added damper, plus the aerodynamic loss `∫ k_ad ẋ³ dt` of a
    /// free surge.
    pub damper_loss: f64,
    /// `∫ Σ c_s Δ̇² dt` of the secondary suspension's dampers (zero without a car body).
    pub suspension_loss: f64,
    /// `∫ Q_z ż dt`, work of the lift on the vertical motion (positive: the motion gains
    /// energy, i.e. negative damping).
    pub vertical_work: f64,
    /// Stored magnetic energy at the start.
    pub stored_start: f64,
    /// Stored magnetic energy at the end.
    pub stored_end: f64,
    /// Mechanical energy (kinetic of the free coordinates + `m g z`, and a car body's
    /// kinetic energy, springs and weight) at the start.
    pub mechanical_start: f64,
    /// Mechanical energy at the end.
    pub mechanical_end: f64,
}

impl EnergyBudget {
    /// Energy dissipated (or carried away to be dissipated): `W_R + E_out + W_c + W_s`.
    pub fn dissipated(&self) -> f64 {
        self.resistive_loss + self.carried_out + self.damper_loss + self.suspension_loss
    }

    /// `W_p - (ΔE_mag + E_out + W_R + W_c + W_s + ΔE_mech)` (J).
    pub fn residual(&self) -> f64 {
        self.propulsion_work
            - (self.stored_end - self.stored_start)
            - self.dissipated()
            - (self.mechanical_end - self.mechanical_start)
    }

    /// [`Self::residual`] relative to [`Self::dissipated`].
    pub fn relative_residual(&self) -> f64 {
        self.residual() / self.dissipated()
    }

    /// Fraction of the dissipated energy that left the window with the coils.
    pub fn carried_out_fraction(&self) -> f64 {
        self.carried_out / self.dissipated()
    }

    /// Add one period's power integrals `[W_p, W_R, W_z, W_c, W_s]`.
    pub(crate) fn add_period(&mut self, powers: [f64; 5]) {
        self.propulsion_work += powers[0];
        self.resistive_loss += powers[1];
        self.vertical_work += powers[2];
        self.damper_loss += powers[3];
        self.suspension_loss += powers[4];
    }
}
