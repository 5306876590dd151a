//! Guideway coil circuits (DESIGN §9, "Coil circuits"): filament loops in horizontal or
//! sidewall planes, grouped into branches between nodes, repeated at the coil pitch; the
//! independent meshes and their matrices.
//!
//! # Equations
//! Branch currents `i_b` obey Kirchhoff's current law `A i_b = 0` (`A` the node incidence);
//! with a cycle basis `C` (branches × meshes, `A C = 0`, full rank; [`topology`]) they are
//! `i_b = C i_mesh`. A branch is loops in series with winding signs `s_k` (winding matrix `W`,
//! loops × branches) plus cable `R_c`, `L_c`; its flux is `Ψ_b = Σ_k s_k Ψ_k = (Wᵀ Ψ_loop)_b`.
//! Kirchhoff's voltage law around each mesh of unit `j`:
//! $$ \sum_m L_{\rm mesh}^{(m)}\,\frac{d i_{{\rm mesh},j+m}}{dt} + R_{\rm mesh}\, i_{{\rm mesh},j}
//!    = -\frac{d\Psi_{{\rm mesh},j}}{dt},\quad
//!    L_{\rm mesh}^{(m)} = C^{\mathsf T} L_b^{(m)} C,\ R_{\rm mesh} = C^{\mathsf T} R_b C,\
//!    \Psi_{\rm mesh} = C^{\mathsf T}\Psi_b, $$
//! `L_b⁽ᵐ⁾ = Wᵀ M⁽ᵐ⁾ W` from the loop self and mutual inductances between unit 0 and unit `m`
//! ([`mod@unit`]). The generalised force and the dissipation keep their form in mesh currents:
//! `Q_a = i_meshᵀ ∂Ψ_mesh/∂q_a = i_bᵀ ∂Ψ_b/∂q_a`, `i_bᵀ R_b i_b = i_meshᵀ R_mesh i_mesh`.
//!
//! Modules: [`loops`] (rectangles in a horizontal or sidewall plane), [`topology`] (graph,
//! incidence, cycle basis), [`mod@unit`] (loops, branches, matrices), [`figure_eight`] (null-flux
//! coils, facing and cross-connected pairs), [`close`] (mutuals averaged over the conductor
//! sections).
//!
//! Pose derivatives of the flux of loops in any plane ([`magnets::loop_flux_jets`], route per
//! magnet-loop pair in `magnets::pair_jet`): two horizontal rectangles go through
//! [`crate::inductance::mutual_jet`] and its closed forms, two sidewall rectangles through the
//! same after exchanging y and z (module `inductance::sidewall`, at the reference attitude),
//! a left-right symmetric unit copies the right wall's jets from the left's (mirror map), and
//! every other pair (mixed planes, a rotated pose) goes through
//! [`crate::inductance::circuit_jet`] (the dual-number route over segments).
//!
//! [`magnets`] (vehicle magnets in any plane, exact flux jets), [`steady`] (the periodic steady
//! state with mesh currents by the spectral route), [`equilibrium`] (the height where lift =
//! weight) and [`from_case`] (the model of a case's `[network]` block) serve `coil`, `forces`,
//! `equilibrium`, `stability` and `map` (the Floquet route on the mesh currents,
//! [`crate::stability::linear::LinearModel::network`], and the Hill route,
//! [`crate::stability::hill::HillSystem::network`]), `optimize` and `simulate` (the time domain
//! on the mesh currents, [`crate::timedomain::simulate_network`], also `stability
//! --check-time-domain`); a free surge is refused on a network.
pub mod close;
pub mod equilibrium;
pub mod figure_eight;
pub mod from_case;
pub mod loops;
pub mod magnets;
pub mod steady;
pub mod topology;
pub mod unit;
