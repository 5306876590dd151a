//! Guideway coil circuits: each window coil is a loop of resistance `R` coupled to its
//! neighbours through the window inductance matrix `L_w`
//! ([`crate::guideway::Guideway::window_matrix`]) and driven by its flux rate:
//!
//! ```text
//! L_w di/dt = -R i - Ψ̇          ∂(di/dt)/∂i = -R L_w⁻¹          dissipated power Σ R i²
//! d/dt(½ iᵀ L_w i) = -Σ R i² - Σ i Ψ̇
//! ```
//!
//! On the ring of the Hill route the same circuit is the symbol `D(s, ω) = R + (s + iω) Λ(ω)`
//! ([`crate::guideway::Guideway::symbol`]); with `L_w = V diag(ℓ) Vᵀ` the currents decay in
//! modal coordinates at `-R / ℓ_m` (the Floquet modal system).

/// Voltage balance: the right-hand side `-R i - Ψ̇` of `L_w di/dt` for one coil.
pub fn driving_voltage(resistance: f64, current: f64, flux_rate: f64) -> f64 {
    -(resistance * current + flux_rate)
}

/// Power dissipated in the coils, `Σ R i²` (W).
pub fn resistive_power(resistance: f64, currents: impl IntoIterator<Item = f64>) -> f64 {
    currents.into_iter().map(|i| resistance * i * i).sum()
}

/// Decay rates `-R / ℓ_m` of the modal currents for the eigenvalues `ℓ` of `L_w`.
pub fn modal_decay(resistance: f64, ell: &[f64]) -> Vec<f64> {
    ell.iter().map(|l| -resistance / l).collect()
}

/// `∂(di/dt)/∂i = -R L_w⁻¹` of the window circuits, from `L_w⁻¹`.
pub fn current_jacobian(resistance: f64, l_inv: &faer::Mat<f64>) -> faer::Mat<f64> {
    faer::Mat::from_fn(l_inv.nrows(), l_inv.ncols(), |i, j| {
        -resistance * l_inv[(i, j)]
    })
}

/// `∂(di/dt)/∂i = -R_w L_w⁻¹` of window circuits with a resistance matrix `R_w` (the meshes of
/// a coil network, [`crate::network::unit`]), from `L_w⁻¹`.
pub fn mesh_current_jacobian(
    resistance: &faer::Mat<f64>,
    l_inv: &faer::Mat<f64>,
) -> faer::Mat<f64> {
    -(resistance * l_inv)
}
