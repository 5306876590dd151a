//! Time-domain simulation of the coupled coil-vehicle equations (report Eqs. 13-20) on a moving
//! window of guideway coils, the energy balance (report Eq. 1), and the damping factor from a
//! fitted free oscillation (report Section 4.2, Figures 7-15).
//!
//! # Equations
//! With `Ψ_k(q)` the flux the magnets put through window coil `k` at vehicle pose `q`
//! ([`Maglev::flux_jet`]), the window currents `i` and the free pose coordinates `q_a` obey
//!
//! ```text
//! L_w di/dt = -R i - dΨ/dt,             dΨ_k/dt = v ∂Ψ_k/∂x + Σ_a ∂Ψ_k/∂q_a q̇_a   (Eq. 13)
//! M_a q̈_a   = Q_a + T_a - δ_az (m g + c ż),    Q_a = Σ_k i_k ∂Ψ_k/∂q_a               (Eqs. 15-20)
//! ```
//! with `L_w` the Toeplitz window inductance matrix, `M_a` the mass or moment of inertia and `c`
//! the case's added vertical damping, `T_a` a constant trim force ([`SimSpec::trim`]). With
//! several coil rows, each row has its own window (same coils, rows not coupled) and the
//! forces sum over all rows. With `propulsion.model = "held"` the speed is held (`x = v t`,
//! ideal propulsion control) and the propulsion force is `F_p = -Q_x` = drag; otherwise the
//! surge is free (report Eq. 14, `m ẍ = F_p + Q_x - F_ad`, the thrust and the controller
//! state of [`crate::effects::propulsion`], the drag of [`crate::effects::aero`]).
//! Signs as in [`crate::model`]: lift `Q_z`, drag `-Q_x`.
//!
//! With a car body (`[suspension]`, [`crate::effects::suspension::CarBody`]) the vehicle is
//! the bogie and the body's free coordinates `p` join the state after the bogie's:
//! `M_b p̈ = Q_s,body(q, q̇, p, ṗ) - m_b g e_z` and the bogie gains `Q_s,bogie`, the elements'
//! forces of [`crate::effects::Mechanics::suspension_forces`] (one definition with the
//! linearisation's `-Jᵀ k J`, `-Jᵀ c J`). The body starts at its static pose over the initial
//! pose of the bogie (`CarBody::static_pose`: the springs deflected by `m_b g / Σ k_z`), its
//! free coordinates displaced by [`SimSpec::body_offset`].
//!
//! # Moving window
//! Coil `j` sits at `x = j p`; the vehicle passes one coil per period `T = p / v`. In period `m`
//! the window holds coils `j_rear + m ..= j_rear + m + n - 1`, so in the local time `τ = t - m T`
//! the equations are the same in every period: the window matrix is factorised once (Cholesky)
//! and after each period the current vector is shifted by one coil (the rear coil leaves, a coil
//! with zero current enters in front). Window size from the model tolerance ([`window`]).
//!
//! # Energy (report Eq. 1, DESIGN.md section 2)
//! Multiplying the coil equations by `iᵀ` and using `iᵀ dΨ/dt = Q · q̇` gives, exactly,
//!
//! ```text
//! F_p v = d/dt(½ iᵀ L_w i) + Σ R i² + d/dt(½ Σ_a M_a q̇_a² + m g z) + c ż²
//!         [+ d/dt(½ Σ m_b ṗ² + ½ Σ k_s Δ² + m_b g p_z) + Σ c_s Δ̇²   with a car body]
//! ```
//! within each period; the energy `ΔE_out = ½ L_0 i_r² + i_r Σ_m L_m i_{r+m}` removed with the
//! leaving coil `r` at each shift is added to the dissipated budget (it is dissipated behind the
//! vehicle later). The integrals of the power terms are part of the ODE state ([`energy`]).
//!
//! # Coil networks (DESIGN §9, [`simulate_network`])
//! On a `[network]` case the window circuits are the `n_mesh` mesh currents of each of `n_u`
//! consecutive guideway units ([`Window::mesh`]), the state `[i (n_u n_mesh) | q | q̇ | ∫q |
//! powers]` of [`crate::effects::StateLayout`] with that current block, and
//!
//! ```text
//! L_w di/dt = -R_w i - dφ/dt,          dφ_k/dt = v ∂φ_k/∂x + Σ_a ∂φ_k/∂q_a q̇_a
//! M q̈ = Q + (mechanics),               Q_a = Σ_k i_k ∂φ_k/∂q_a
//! ```
//! with `L_w` the block-Toeplitz window mesh inductance
//! ([`crate::network::unit::Unit::mesh_window_matrix`], as [`crate::stability::mesh_window`]),
//! `R_w = diag(R_mesh, ...)`, `φ_k` the exact mesh flux jets `Cᵀ Wᵀ Ψ_loop` of unit `j` at the
//! current pose ([`crate::network::magnets::loop_flux_grid`], `mesh_flux_jets`: value and
//! gradient; the rows' base magnets at shifted units when the pose is unrotated), the forces and flux rates through [`crate::effects::magnetic`] and the mechanics
//! through [`crate::effects::Mechanics`] as on the coil rows. After each period the window moves
//! by one unit (`n_mesh` currents leave at the rear, zeros enter in front), the leaving energy
//! `i_0ᵀ (½ L⁽⁰⁾ i_0 + Σ_m L⁽ᵐ⁾ i_m)` booked as carried out. The steady start is the network's
//! spectral mesh currents at the initial height ([`mesh_pulses`], `i_j(0) = g(−jT)`); the energy
//! balance above holds with `Σ R i²` replaced by `Σ_j i_jᵀ R_mesh i_j`. The pose coordinate `z`
//! is the height of the magnets' centres (the network's). A free surge and a car body are not
//! handled ([`SimError::Input`]). The flat coil as a one-loop unit gives today's trajectory
//! (`tests/network_timedomain.rs`).
//!
//! # Damping factor
//! The coil-passing ripple is removed by averaging the gap over each coil period (exactly: the
//! period integral of `z` is part of the state). A boxcar average maps `e^{λt}` to
//! `e^{λ t_mid} sinh(λT/2)/(λT/2)`, so it keeps `λ = σ + iω` unchanged. The averages are fitted
//! by `z(t) = z_eq + A e^{σt} cos(ωt + φ)` ([`fit`]); `ζ = -σ / sqrt(σ² + ω²)` (the definition
//! of [`crate::periodic::damping_factor`]), frequency `ω / 2π`.
//!
//! | file | holds |
//! |---|---|
//! | `window.rs` | window size (coils, or the meshes of network units), Cholesky factor, voltages and dissipation, stored and leaving energy, the shift |
//! | `rhs.rs` | state layout and scaling, the right-hand side, forces at a state |
//! | `run.rs` | [`simulate`], [`simulate_network`]: period-by-period integration, the window shift, the initial state |
//! | `record.rs` | what a run records: [`Sample`], [`PeriodMean`], [`Run`] |
//! | `energy.rs` | [`EnergyBudget`]: the balance over a run |
//! | `levenberg.rs` | [`levenberg::minimize`]: the one Levenberg-Marquardt driver of the fits (damping update, stopping rules) |
//! | `fit.rs` | [`fit_damped_sinusoid`]: Levenberg-Marquardt fit of a damped sinusoid |
//! | `fit_sum.rs` | [`fit_damped_sinusoids`]: the same for a sum of them (several modes in one record) |
//! | `multimode.rs` | [`mode_estimates`]: ζ of every mode of a coordinate (a car body's bounce and the bogie's heave) |
//! | `damping.rs` | [`damping_estimate`], [`time_domain_zeta`]: ζ and its confidence |
//!
//! [`Maglev::flux_jet`]: crate::model::Maglev::flux_jet

mod damping;
pub mod dealias;
pub mod energy;
pub mod fit;
pub mod fit_sum;
mod layout;
pub mod levenberg;
mod multimode;
mod record;
mod rhs;
mod run;
pub mod window;

pub use damping::{
    damping_estimate, damping_estimate_of, network_time_domain_zeta_in, reference_operating_point,
    reference_trim, time_domain_zeta, time_domain_zeta_in, DampingEstimate, GAP_SEARCH,
};
pub use energy::EnergyBudget;
pub use fit::{fit_damped_sinusoid, SinusoidFit};
pub use fit_sum::{fit_damped_sinusoids, peeled_starts, FittedMode, SumFit};
pub use multimode::{mode_estimates, ModeEstimate};
pub use record::{Coordinate, PeriodMean, Run, RunStats, Sample};
pub use run::{mesh_pulses, simulate, simulate_network};
pub use window::Window;

use crate::ode::OdeError;

/// Initial condition of the coil currents.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// Steady currents of the initial gap: coil `j` carries `g(-j T)` at `t = 0` (the spectral
    /// pulse `g` of [`crate::steady::steady_spectral_grid`]). The default.
    Steady,
    /// The report's literal start: every coil current zero at `t = 0`.
    ZeroCurrents,
}

/// What to simulate.
#[derive(Clone, Debug, PartialEq)]
pub struct SimSpec {
    /// Held speed (m/s).
    pub speed: f64,
    /// Gap at `t = 0`, vehicle at rest vertically (m); on a coil network the height of the
    /// magnets' centres ([`simulate_network`]).
    pub initial_gap: f64,
    /// Number of coil periods `T = p / v` to integrate.
    pub periods: usize,
    /// Initial coil currents.
    pub start: Start,
    /// Coil periods during which the pose is held at its initial value before release.
    pub hold_periods: usize,
    /// Relative (and, on the scaled state, absolute) integrator tolerance.
    pub rtol: f64,
    /// Output samples per coil period.
    pub samples_per_period: usize,
    /// Constant external generalised forces on the free dofs in [`crate::geometry::Dof`] order
    /// (N, N m), e.g. the trim that holds the reference attitude
    /// ([`crate::stability::linear::LinearModel::mean_forces`]); zero by default. Their
    /// potential `-trim · q` is part of the mechanical energy.
    pub trim: [f64; 6],
    /// Steady thrust `F_0` of a free surge (N): the propulsion's thrust at the operating
    /// point; `None`: the mean drag of the steady state at `initial_gap` plus the aerodynamic
    /// drag ([`reference_trim`] gives the one of the stability routes' reference motion).
    pub thrust: Option<f64>,
    /// Initial displacement of the lateral and rotational coordinates (`y`, roll, pitch, yaw;
    /// m and rad) in [`crate::geometry::Dof`] order; `x` and `z` entries are ignored (the gap
    /// starts at `initial_gap`). A locked coordinate is held at its offset. Zero by default.
    pub initial_offset: [f64; 6],
    /// Initial displacement of the car body's free coordinates from their static pose over
    /// the initial bogie pose (m, rad) in [`crate::geometry::Dof`] order, to excite the body
    /// modes directly (a body bounce from `z`); entries of the body's locked coordinates, and
    /// every entry without a car body, are ignored. Zero by default.
    pub body_offset: [f64; 6],
}

/// Default integrator tolerance: the energy balance then closes to ~1e-9 of the dissipated
/// energy (tests/timedomain.rs).
pub const DEFAULT_RTOL: f64 = 1e-10;

/// Default output samples per coil period (resolves the coil-passing ripple of the figures).
pub const DEFAULT_SAMPLES_PER_PERIOD: usize = 32;

impl SimSpec {
    /// A run of `duration` seconds, rounded to whole coil periods (at least one), steady start,
    /// no hold, default tolerance and sampling.
    pub fn new(
        model: &crate::model::Maglev,
        speed: f64,
        initial_gap: f64,
        duration: f64,
    ) -> SimSpec {
        let period = model.guideway.pitch / speed;
        SimSpec {
            speed,
            initial_gap,
            periods: ((duration / period).round() as usize).max(1),
            start: Start::Steady,
            hold_periods: 0,
            rtol: DEFAULT_RTOL,
            samples_per_period: DEFAULT_SAMPLES_PER_PERIOD,
            trim: [0.0; 6],
            thrust: None,
            initial_offset: [0.0; 6],
            body_offset: [0.0; 6],
        }
    }

    /// As [`SimSpec::new`] on the coil network `net`: the duration rounded to whole periods
    /// of its unit pitch.
    pub fn on_network(
        model: &crate::model::Maglev,
        net: &crate::network::steady::NetworkModel,
        speed: f64,
        initial_height: f64,
        duration: f64,
    ) -> SimSpec {
        let mut spec = SimSpec::new(model, speed, initial_height, duration);
        let period = net.pitch() / speed;
        spec.periods = ((duration / period).round() as usize).max(1);
        spec
    }

    /// Coil period `p / v` (s) of the coil rows (on a network: the run's [`Run::period`]).
    pub fn period(&self, model: &crate::model::Maglev) -> f64 {
        model.guideway.pitch / self.speed
    }
}

/// Failures of a simulation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The specification is outside the allowed range (a programmer's or user's mistake that
    /// the command line catches first).
    #[error("invalid simulation input: {0}")]
    Input(String),
    /// The integrator failed (e.g. the magnets hit the coils).
    #[error("integration failed in coil period {period}: {source}")]
    Ode {
        /// Coil period in which it failed.
        period: usize,
        /// The integrator's error.
        source: OdeError,
    },
    /// The heave frequency of the run cannot be resolved from its samples (it sits near half
    /// the coil-passing frequency, [`dealias`]).
    #[error("no time-domain estimate at {speed} m/s: {reason}")]
    FrequencyUnresolved {
        /// Speed (m/s).
        speed: f64,
        /// Why.
        reason: dealias::Unresolved,
    },
    /// A free surge left the steady motion by more than the moving window allows.
    #[error("the surge departed {drift} m from the steady motion in coil period {period} (more than {limit} m: the window of coils moves with the steady motion)")]
    SurgeDrift {
        /// Coil period at whose end it was found.
        period: usize,
        /// The departure `x - v t` (m).
        drift: f64,
        /// The limit (m), [`run::SURGE_DRIFT_PITCHES`] coil pitches.
        limit: f64,
    },
    /// No equilibrium gap in the search range at this speed.
    #[error("no equilibrium gap in [{lo}, {hi}] m at {speed} m/s")]
    NoEquilibrium {
        /// Speed (m/s).
        speed: f64,
        /// Lower end of the search range (m).
        lo: f64,
        /// Upper end of the search range (m).
        hi: f64,
    },
}
