//! The mesh flux jets of unit 0 over the offsets `ξ_m = m · step`, `|ξ_m| ≤ x_edge`, of the
//! steady state (module [`super`]): `φ(ξ) = Cᵀ Wᵀ Ψ_loop` with the vehicle at `x = ξ` and the
//! rest of the pose held, and its exact pose derivatives
//! ([`crate::network::magnets::mesh_flux_jets`] of the loops' jets of
//! [`crate::network::magnets::loop_flux_profile`]: from the rows' base magnets at shifted
//! offsets where they are whole steps apart).

use super::NetworkModel;
use crate::geometry::{Dof, Pose};
use crate::inductance::{JetOrder, MutualJet};
use crate::network::magnets::{loop_flux_profile, mesh_flux_jets};
use rayon::prelude::*;

/// Mesh flux jets of unit 0 at the offsets `ξ_m = m step`, `|ξ_m| ≤ x_edge`, the rest of the
/// pose held.
#[derive(Clone, Debug)]
pub struct MeshProfile {
    /// The pose (its x is the offset).
    pub pose: Pose,
    /// Offset step (m).
    pub step: f64,
    /// Influence half-length (m).
    pub x_edge: f64,
    /// Largest `|m|` kept.
    pub m_edge: usize,
    /// `jets[m + m_edge][q]`: mesh `q`'s flux jet at offset `m`.
    pub jets: Vec<Vec<MutualJet>>,
}

/// The largest `m` with `m step ≤ x_edge` (0 at least).
pub(super) fn edge_steps(x_edge: f64, step: f64) -> usize {
    let mut m_edge = (x_edge / step).floor().max(0.0) as usize;
    if m_edge as f64 * step > x_edge {
        m_edge = m_edge.saturating_sub(1);
    }
    m_edge
}

impl MeshProfile {
    /// The profile at `pose` with gradients (and Hessians with `JetOrder::Hessian`) in
    /// `dofs`, offsets evaluated in parallel (each independently: thread-count independent);
    /// from the model's height table where it serves the request
    /// ([`super::heights::HeightTable::profile`]).
    pub fn new(
        model: &NetworkModel,
        pose: &Pose,
        step: f64,
        x_edge: f64,
        dofs: &[Dof],
        order: JetOrder,
    ) -> MeshProfile {
        if let Some(table) = model.height_table.as_ref().filter(|t| t.fits(model)) {
            if let Some(profile) = table.profile(pose, step, x_edge, dofs, order) {
                return profile;
            }
        }
        let m_edge = edge_steps(x_edge, step);
        let loops = loop_flux_profile(&model.unit, &model.magnets, pose, step, m_edge, dofs, order);
        let jets = loops
            .par_iter()
            .map(|l| mesh_flux_jets(&model.unit, l))
            .collect();
        MeshProfile {
            pose: *pose,
            step,
            x_edge,
            m_edge,
            jets,
        }
    }

    /// The mesh jets at offset `m` (zero beyond the edge).
    pub fn at(&self, m: i64) -> Option<&[MutualJet]> {
        let i = m + self.m_edge as i64;
        (0..self.jets.len() as i64)
            .contains(&i)
            .then(|| self.jets[i as usize].as_slice())
    }
}
