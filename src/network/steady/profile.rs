//! The mesh flux jets of unit 0 over the offsets `ξ_m = m · step`, `|ξ_m| ≤ x_edge`, of the
//! steady state (module [`super`]): `φ(ξ) = Cᵀ Wᵀ Ψ_loop` with the vehicle at `x = ξ` and the
//! rest of the pose held, and its exact pose derivatives
//! ([`crate::network::magnets::mesh_flux_profile`]: the mesh jets of the loops' jets of
//! [`crate::network::magnets::loop_flux_profile`], from the rows' base magnets at shifted
//! offsets where they are whole steps apart).

//!
//! A profile is served again without evaluating jets where it can be: from the model's height
//! table ([`super::heights`]) in a sweep, and from the profile the model holds
//! ([`HeldProfile`]: the equilibrium's last evaluation, at its pose) for the Hill and Floquet
//! routes at that pose. The held profile's entries in the dofs asked for are bitwise those a
//! fresh evaluation gives (each pair jet's translation derivatives are computed alike whatever
//! else is asked; test), so serving it changes no number.

use super::NetworkModel;
use crate::geometry::{Dof, Pose};
use crate::inductance::{JetOrder, MutualJet};
use crate::network::magnets::mesh_flux_profile;

/// Offsets of the Floquet window's interpolation margin beyond the influence edge
/// (`stability::mesh_window`): the held profile and the height table reach that far.
pub const WINDOW_MARGIN_STEPS: usize = crate::stability::mesh_window::MESH_INTERP_POINTS + 2;

/// Mesh flux jets of unit 0 at the offsets `ξ_m = m step`, `|ξ_m| ≤ x_edge`, the rest of the
/// pose held.
#[derive(Clone)]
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
    /// The dofs of the derivatives (0 in the others).
    pub dofs: Vec<Dof>,
    /// The derivatives' order.
    pub order: JetOrder,
}

impl std::fmt::Debug for MeshProfile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshProfile")
            .field("pose", &self.pose)
            .field("step", &self.step)
            .field("x_edge", &self.x_edge)
            .field("m_edge", &self.m_edge)
            .field("dofs", &self.dofs)
            .field("order", &self.order)
            .finish_non_exhaustive()
    }
}

/// A profile the model holds to serve again ([`NetworkModel::holding`]): computed to the
/// Floquet window's margin beyond the influence edge `x_edge` of the walk at its pose.
#[derive(Clone, Debug)]
pub struct HeldProfile {
    /// The model it was computed on ([`super::heights::model_key`]).
    key: u64,
    /// The walk's influence half-length at the pose (m).
    pub x_edge: f64,
    /// The profile, to `x_edge` plus [`WINDOW_MARGIN_STEPS`] steps.
    pub profile: MeshProfile,
}

impl HeldProfile {
    /// The profile of `model` at `pose` to the walk's edge there plus [`WINDOW_MARGIN_STEPS`]
    /// steps of `step`, with `dofs` to `order`.
    pub fn new(
        model: &NetworkModel,
        pose: &Pose,
        step: f64,
        dofs: &[Dof],
        order: JetOrder,
    ) -> HeldProfile {
        let x_edge = model.influence_half_length(pose);
        let reach = x_edge + WINDOW_MARGIN_STEPS as f64 * step;
        HeldProfile {
            key: super::heights::model_key(model),
            x_edge,
            profile: MeshProfile::new(model, pose, step, reach, dofs, order),
        }
    }

    /// The profile to the walk's edge `x_edge` (what [`HeldProfile::serve`] gives at the held
    /// pose, step, dofs and order: the same rows, moved rather than copied) and the margin's
    /// rows, to put back with [`Margin::rejoin`].
    pub(super) fn split_at_edge(self) -> (MeshProfile, Margin) {
        let HeldProfile {
            key,
            x_edge,
            mut profile,
        } = self;
        let e = edge_steps(x_edge, profile.step);
        let cut = profile.m_edge.saturating_sub(e).min(profile.jets.len() / 2);
        let high = profile.jets.split_off(profile.jets.len() - cut);
        let low: Vec<Vec<MutualJet>> = profile.jets.drain(..cut).collect();
        let reach = profile.x_edge;
        profile.m_edge -= cut;
        profile.x_edge = x_edge;
        let margin = Margin {
            key,
            reach,
            low,
            high,
        };
        (profile, margin)
    }

    /// Whether it was computed on `model`'s unit and magnets.
    fn fits(&self, model: &NetworkModel) -> bool {
        self.key == super::heights::model_key(model)
    }

    /// The walk's edge at `pose` when it is the held profile's pose and model.
    pub(super) fn edge_at(&self, model: &NetworkModel, pose: &Pose) -> Option<f64> {
        (same_pose(pose, &self.profile.pose) && self.fits(model)).then_some(self.x_edge)
    }

    /// The profile at `pose` on the grid `step` to `x_edge` with `dofs` to `order` from the
    /// held one: its every `d`-th offset (`step = d · its step`), the entries outside `dofs`
    /// and `order` zeroed; `None` when the pose differs, the dofs or order exceed the held
    /// ones, the step is no whole multiple, or the edge reaches beyond.
    pub(super) fn serve(
        &self,
        model: &NetworkModel,
        pose: &Pose,
        step: f64,
        x_edge: f64,
        dofs: &[Dof],
        order: JetOrder,
    ) -> Option<MeshProfile> {
        let held = &self.profile;
        let covered = dofs.iter().all(|d| held.dofs.contains(d));
        if !same_pose(pose, &held.pose) || !covered || rank(order) > rank(held.order) {
            return None;
        }
        if !self.fits(model) {
            return None;
        }
        let d = whole_ratio(step, held.step)?;
        let m_edge = edge_steps(x_edge, step);
        if m_edge * d > held.m_edge {
            return None;
        }
        // The entries kept: gradients in `dofs` (to a gradient order), Hessians in pairs of
        // them (to the Hessian); formed once, applied as selections.
        let mut grad_kept = [false; 6];
        for f in dofs {
            grad_kept[f.index()] = order != JetOrder::Value;
        }
        let hess_kept: [[bool; 6]; 6] = std::array::from_fn(|a| {
            std::array::from_fn(|b| grad_kept[a] && grad_kept[b] && order == JetOrder::Hessian)
        });
        let keep = |jet: &MutualJet| {
            let mut out = *jet;
            for a in 0..6 {
                out.grad[a] = if grad_kept[a] { jet.grad[a] } else { 0.0 };
                for (o, (&kept, &h)) in out.hess[a]
                    .iter_mut()
                    .zip(hess_kept[a].iter().zip(&jet.hess[a]))
                {
                    *o = if kept { h } else { 0.0 };
                }
            }
            out
        };
        // Asked for the held dofs and order: its entries as they are (the others are 0).
        let same = order == held.order && held.dofs.iter().all(|f| dofs.contains(f));
        let e = m_edge as i64;
        let jets = (-e..=e)
            .map(|m| {
                let row = held.at(m * d as i64).unwrap_or(&[]);
                if same {
                    row.to_vec()
                } else {
                    row.iter().map(keep).collect()
                }
            })
            .collect();
        Some(MeshProfile::assembled(
            pose,
            (step, x_edge),
            jets,
            dofs,
            order,
        ))
    }
}

/// The margin rows of a held profile split at its edge ([`HeldProfile::split_at_edge`]).
pub(super) struct Margin {
    key: u64,
    /// The held profile's reach (m).
    reach: f64,
    /// Rows below and above the edge's.
    low: Vec<Vec<MutualJet>>,
    high: Vec<Vec<MutualJet>>,
}

impl Margin {
    /// The held profile again from its rows to the edge.
    pub(super) fn rejoin(self, mut profile: MeshProfile) -> HeldProfile {
        let x_edge = profile.x_edge;
        let cut = self.low.len();
        let mut jets = self.low;
        jets.append(&mut profile.jets);
        jets.extend(self.high);
        profile.jets = jets;
        profile.m_edge += cut;
        profile.x_edge = self.reach;
        HeldProfile {
            key: self.key,
            x_edge,
            profile,
        }
    }
}

/// Equal poses apart from x (bit for bit).
fn same_pose(a: &Pose, b: &Pose) -> bool {
    (1..6).all(|i| a.q[i].to_bits() == b.q[i].to_bits())
}

/// 0, 1, 2 for value, gradient, Hessian.
pub(super) fn rank(order: JetOrder) -> u8 {
    match order {
        JetOrder::Value => 0,
        JetOrder::Gradient => 1,
        JetOrder::Hessian => 2,
    }
}

/// `d` when `step = d · base` for a whole `d ≥ 1` (to 1e-9 relative: the grids `p / S` and
/// `p / (S / d)` agree to round-off).
pub(super) fn whole_ratio(step: f64, base: f64) -> Option<usize> {
    let ratio = step / base;
    let d = ratio.round();
    (d >= 1.0 && (ratio - d).abs() <= 1e-9 * d).then_some(d as usize)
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
        if let Some(held) = &model.held_profile {
            if let Some(profile) = held.serve(model, pose, step, x_edge, dofs, order) {
                return profile;
            }
        }
        if let Some(table) = model.height_table.as_ref().filter(|t| t.fits(model)) {
            if let Some(profile) = table.profile(pose, step, x_edge, dofs, order) {
                return profile;
            }
        }
        let m_edge = edge_steps(x_edge, step);
        let (unit, magnets) = (&model.unit, &model.magnets);
        let panel_step = Some(model.pitch() / model.samples_per_period as f64);
        let jets = mesh_flux_profile(
            unit,
            magnets,
            pose,
            (step, m_edge),
            (dofs, order),
            panel_step,
        );
        MeshProfile::assembled(pose, (step, x_edge), jets, dofs, order)
    }

    /// A profile of `jets` (`2 m_edge + 1` rows, offsets `−m_edge..=m_edge`) on the grid `step`
    /// to `x_edge`, with derivatives in `dofs` to `order`.
    pub(super) fn assembled(
        pose: &Pose,
        (step, x_edge): (f64, f64),
        jets: Vec<Vec<MutualJet>>,
        dofs: &[Dof],
        order: JetOrder,
    ) -> MeshProfile {
        MeshProfile {
            pose: *pose,
            step,
            x_edge,
            m_edge: jets.len() / 2,
            jets,
            dofs: dofs.to_vec(),
            order,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::network::from_case::network_model;

    fn bits(p: &MeshProfile) -> Vec<u64> {
        p.jets
            .iter()
            .flatten()
            .flat_map(|j| {
                std::iter::once(j.value)
                    .chain(j.grad)
                    .chain(j.hess.into_iter().flatten())
            })
            .map(f64::to_bits)
            .collect()
    }

    /// A held profile split at its edge gives the rows it serves at its own pose, step, dofs
    /// and order, bit for bit, and put back together it is the held profile again (rows,
    /// edge and reach), on `scmaglev-like` at 16 samples per period.
    #[test]
    fn split_at_the_edge_is_what_the_held_profile_serves() {
        let path = format!("{}/cases/scmaglev-like.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(path).expect("shipped case");
        let case = Case::from_toml_str(&text, "scmaglev-like").expect("valid case");
        let mut net = network_model(&case).expect("network").expect("unit");
        net.samples_per_period = 16;
        let pose = Pose {
            q: [0.0, 0.0, 0.27, 0.0, 0.0, 0.0],
        };
        let (dofs, order) = ([Dof::X, Dof::Y, Dof::Z], JetOrder::Hessian);
        let step = net.pitch() / 16.0;
        let held = HeldProfile::new(&net, &pose, step, &dofs, order);
        let served = held
            .serve(&net, &pose, step, held.x_edge, &dofs, order)
            .expect("its own pose");
        let (rows, reach, m_edge) = (
            bits(&held.profile),
            held.profile.x_edge,
            held.profile.m_edge,
        );
        let (edge, margin) = held.split_at_edge();
        assert_eq!(bits(&edge), bits(&served));
        assert_eq!(
            (edge.m_edge, edge.x_edge.to_bits()),
            (served.m_edge, served.x_edge.to_bits())
        );
        assert_eq!(margin.low.len(), margin.high.len());
        assert_eq!(edge.m_edge + margin.low.len(), m_edge);
        let again = margin.rejoin(edge);
        assert_eq!(bits(&again.profile), rows);
        assert_eq!(
            (again.profile.m_edge, again.profile.x_edge),
            (m_edge, reach)
        );
        assert!(again
            .serve(&net, &pose, step, again.x_edge, &dofs, order)
            .is_some());
    }
}
