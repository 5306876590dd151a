//! The window circuits of the linearisation on a coil network (DESIGN §9, "Coil circuits"):
//! the mesh currents of a window of guideway units, with their flux jets tabulated over the
//! steady motion.
//!
//! # Equations
//! Unit `j` of the window carries the `n_mesh` mesh currents `i_j`; the window of `n_u`
//! consecutive units has the block-Toeplitz mesh inductance `L_w` (blocks `L⁽ᵏ⁻ʲ⁾` of
//! [`crate::network::unit::Unit::mesh_window_matrix`], full rather than block diagonal) and the
//! block-diagonal `R_w = diag(R_mesh, ..., R_mesh)`. Linearised as the coil rows
//! ([`super::linear`]): `L_w δi' = −R_w δi − C δq − E δq'`, `B_ka = ∂φ_k/∂q_a` with `φ_k` the
//! mesh flux `Cᵀ Wᵀ Ψ_loop` of window circuit `k` ([`crate::network::magnets::mesh_flux_jets`],
//! exact jets), `K_ab = Σ_k i0_k ∂²φ_k/∂q_a∂q_b`. The steady mesh currents `i0_k(t) = g_q(t − jT)`
//! are the spectral ring solution of [`crate::network::steady::mesh_currents`].
//!
//! Modal circuit coordinates: with `L_w` symmetric positive definite and `R_w` symmetric, one
//! congruence diagonalises both, `Vᵀ L_w V = ℓ₀ I`, `Vᵀ R_w V = ℓ₀ diag(ρ)` (Cholesky
//! `L_w = G Gᵀ`, `G⁻¹ R_w G⁻ᵀ = U diag(ρ) Uᵀ`, `V = √ℓ₀ G⁻ᵀ U`, `ℓ₀` the mean diagonal of `L_w`
//! so that `V` is of order one). Then `δi = V z`, `z = V⁻¹ δi = Vᵀ L_w δi / ℓ₀`, and the modal
//! currents decay independently at `−ρ_m` ([`ModalCircuits`]); for one loop per unit
//! (`R_w = R I`) this is the orthogonal decomposition of the coil rows up to scaling.

use crate::geometry::{Dof, Pose};
use crate::inductance::{JetOrder, MutualJet};
use crate::network::magnets::{loop_flux_jets, mesh_flux_jets, MagnetCircuits};
use crate::network::steady::profile::WINDOW_MARGIN_STEPS;
use crate::network::steady::{steady_and_currents, MeshProfile, NetworkModel, NetworkSteady};
pub use crate::network::unit::congruence::{congruent_modes, ModalCircuits};
use crate::steady::PulseGrid;
use faer::Mat;

/// A window of network units: the mesh jet table, the steady mesh currents and the matrices.
#[derive(Clone, Debug)]
pub struct MeshWindow {
    /// The network (unit, magnets, numerics).
    pub net: NetworkModel,
    /// Meshes per unit.
    pub n_mesh: usize,
    /// Samples per coil period of the table and the ring (`net.samples_per_period`).
    pub s_per: usize,
    /// Mesh flux jets (Hessians in the linearised dofs) on the grid `p / s_per`, a few points
    /// beyond the influence edge.
    pub table: MeshProfile,
    /// Steady current of each mesh on the ring grid.
    pub pulses: Vec<PulseGrid>,
    /// The steady state at the reference pose.
    pub steady: NetworkSteady,
}

/// Points of the local Lagrange interpolation of the mesh jets (the rule of the coil rows).
pub const MESH_INTERP_POINTS: usize = 10;

impl MeshWindow {
    /// The table at `pose` (x ignored) with jets in `dofs` to `x_edge` plus the interpolation
    /// margin, the steady state and mesh currents at `speed` from the same table cut at the
    /// edge, and the mean generalised forces `mean Q_a = (1/S) Σ_m Σ_q g_q(τ_m) ∂φ_q/∂q_a(ξ_m)`
    /// added to `mean_forces` for `dofs`.
    pub fn new(
        net: &NetworkModel,
        speed: f64,
        pose: &Pose,
        x_edge: f64,
        dofs: &[Dof],
        mean_forces: &mut [f64; 6],
    ) -> MeshWindow {
        let s_per = net.samples_per_period;
        let step = net.pitch() / s_per as f64;
        let margin = WINDOW_MARGIN_STEPS as f64 * step;
        let table = MeshProfile::new(net, pose, step, x_edge + margin, dofs, JetOrder::Hessian);
        let mut m_cut = (x_edge / step).floor().max(0.0) as usize;
        if m_cut as f64 * step > x_edge {
            m_cut = m_cut.saturating_sub(1);
        }
        let e = m_cut as i64;
        let cut = MeshProfile {
            pose: *pose,
            step,
            x_edge,
            m_edge: m_cut,
            dofs: table.dofs.clone(),
            order: table.order,
            jets: (-e..=e)
                .map(|m| table.at(m).map_or_else(Vec::new, <[_]>::to_vec))
                .collect(),
        };
        let (steady, ring, g) = steady_and_currents(net, speed, &cut, s_per);
        let ns = ring.ns as i64;
        for m in -e..=e {
            let k = m + ring.k0 as i64;
            if !(0..ns).contains(&k) {
                continue;
            }
            for (q, jet) in cut.at(m).unwrap_or(&[]).iter().enumerate() {
                for d in dofs {
                    mean_forces[d.index()] += g[q][k as usize] * jet.grad[d.index()] / s_per as f64;
                }
            }
        }
        let pulses = g
            .into_iter()
            .map(|g| PulseGrid {
                dt: ring.dt,
                k0: ring.k0,
                g,
            })
            .collect();
        MeshWindow {
            n_mesh: net.unit.n_meshes(),
            net: net.clone(),
            s_per,
            table,
            pulses,
            steady,
        }
    }

    /// Window inductance `L_w` and resistance `R_w` of `n_units` units (H, Ω).
    pub fn matrices(&self, n_units: usize) -> (Mat<f64>, Mat<f64>) {
        let u = &self.net.unit;
        let q = self.n_mesh;
        let mut r = Mat::zeros(n_units * q, n_units * q);
        for j in 0..n_units {
            r.submatrix_mut(j * q, j * q, q, q)
                .copy_from(&u.mesh_resistance);
        }
        (u.mesh_window_matrix(n_units), r)
    }

    /// The mesh jets of unit 0 at table offset `m` (the stencil stays inside the margin).
    pub fn jets_at(&self, m: i64) -> &[MutualJet] {
        self.table.at(m).unwrap_or(&[])
    }

    /// Mesh flux jets of unit 0 with the vehicle at `xi` along the track, evaluated directly
    /// (the reference of the table).
    pub fn direct_jets(&self, xi: f64, dofs: &[Dof]) -> Vec<MutualJet> {
        let mut pose = self.table.pose;
        pose.q[0] = xi;
        let circuits = MagnetCircuits::new(&self.net.magnets);
        let loops = loop_flux_jets(&self.net.unit, &circuits, 0, &pose, dofs, JetOrder::Hessian);
        mesh_flux_jets(&self.net.unit, &loops)
    }

    /// The largest steady mesh current over the ring (A).
    pub fn peak_current(&self) -> f64 {
        self.steady
            .peak_mesh_current
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }
}
