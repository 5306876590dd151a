//! The flux jets of the magnets through the loops of a unit (module [`super`]): per
//! magnet-loop pair by a closed form (two horizontal loops: [`crate::inductance::mutual_jet`];
//! two sidewall loops at an unrotated pose: [`crate::inductance::exchanged_jet`] on their
//! images under the y-z exchange, times the product of the circulation signs) or else by
//! [`crate::inductance::circuit_jet`]; summed over the magnets with their MMFs, the mirror
//! partners' jets by the mirror map, and the mesh jets `Cᵀ Wᵀ Ψ_loop`.

use super::mirror::{loop_partners, mirror_sign, mirrored_jet};
use super::NetMagnet;
use crate::geometry::{Dof, Pose, RectLoop, Segment};
use crate::inductance::{circuit_jet, exchanged_jet, mutual_jet, JetOrder, MutualJet};
use crate::network::loops::{Plane, PlaneLoop, Wall};
use crate::network::unit::Unit;
use nalgebra::Point3;

/// The magnets (body frame), their segments and MMFs, ready for [`loop_flux_jets`], and the
/// sign `σ` of their mirror symmetry (module docs), if they have it.
#[derive(Clone, Debug)]
pub struct MagnetCircuits {
    circuits: Vec<(PlaneLoop, [Segment; 4], f64)>,
    mirror_sign: Option<f64>,
}

impl MagnetCircuits {
    /// From the magnets.
    pub fn new(magnets: &[NetMagnet]) -> MagnetCircuits {
        MagnetCircuits {
            circuits: magnets
                .iter()
                .map(|m| (m.shape, m.shape.segments(), m.mmf))
                .collect(),
            mirror_sign: mirror_sign(magnets),
        }
    }
}

/// The horizontal [`RectLoop`] of a loop and the sign of its circulation on it: the loop
/// itself (horizontal), or its image under the y-z exchange (sidewall, module docs).
fn as_rect(l: &PlaneLoop) -> (RectLoop, f64) {
    let c = l.center;
    match l.plane {
        Plane::Horizontal => (RectLoop::new(c, l.length_x, l.width), 1.0),
        Plane::Sidewall(wall) => {
            let sign = match wall {
                Wall::Right => 1.0,
                Wall::Left => -1.0,
            };
            let image = Point3::new(c.x, c.z, c.y);
            (RectLoop::new(image, l.length_x, l.width), sign)
        }
    }
}

/// The jet of `magnet` (body frame, moved by `pose`) with `target` by a closed-form route
/// when one applies (module docs), else `None`.
pub fn fast_pair_jet(
    magnet: &PlaneLoop,
    target: &PlaneLoop,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> Option<MutualJet> {
    let (body, sb) = as_rect(magnet);
    let (fixed, sf) = as_rect(target);
    let mut jet = match (magnet.plane, target.plane) {
        (Plane::Horizontal, Plane::Horizontal) => mutual_jet(&body, &fixed, pose, dofs, order),
        (Plane::Sidewall(_), Plane::Sidewall(_)) => {
            exchanged_jet(&body, &fixed, pose, dofs, order)?
        }
        _ => return None,
    };
    let sign = sb * sf;
    if sign != 1.0 {
        let mut scaled = ZERO_JET;
        add_scaled(&mut scaled, sign, &jet);
        jet = scaled;
    }
    Some(jet)
}

/// The jet of `magnet` (body frame, moved by `pose`) with `target`: [`fast_pair_jet`], or
/// [`circuit_jet`] of the segments (module docs).
pub fn pair_jet(
    magnet: &PlaneLoop,
    target: &PlaneLoop,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> MutualJet {
    fast_pair_jet(magnet, target, pose, dofs, order)
        .unwrap_or_else(|| circuit_jet(&magnet.segments(), &target.segments(), pose, dofs, order))
}

/// Accumulate `w · jet` into `total`.
pub(crate) fn add_scaled(total: &mut MutualJet, w: f64, jet: &MutualJet) {
    add_scaled_live(total, w, jet, Live::All);
}

/// The entries of the jets being summed that can be non-zero: derivatives in the dofs asked
/// for only ([`MutualJet`]'s contract), so a sum over the others adds zeros.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Live {
    /// Derivatives in the translations x, y, z only: the value, `grad[..3]`, `hess[..3][..3]`
    /// (13 of the 43 entries).
    Translations,
    /// Any entry.
    All,
}

impl Live {
    /// The live entries of jets with derivatives in `dofs`.
    pub(crate) fn of(dofs: &[Dof]) -> Live {
        if dofs.iter().all(|d| !d.is_rotation()) {
            Live::Translations
        } else {
            Live::All
        }
    }
}

/// [`add_scaled`] over the `live` entries only: the same bits when the others are zero in
/// `jet` (they stay zero in `total`).
#[inline]
pub(crate) fn add_scaled_live(total: &mut MutualJet, w: f64, jet: &MutualJet, live: Live) {
    match live {
        Live::Translations => add_scaled_first::<3>(total, w, jet),
        Live::All => add_scaled_first::<6>(total, w, jet),
    }
}

/// `total += w · jet` on the value and the derivatives in the first `N` coordinates.
#[inline]
fn add_scaled_first<const N: usize>(total: &mut MutualJet, w: f64, jet: &MutualJet) {
    total.value += w * jet.value;
    for a in 0..N {
        total.grad[a] += w * jet.grad[a];
        for b in 0..N {
            total.hess[a][b] += w * jet.hess[a][b];
        }
    }
}

/// The zero jet.
pub(crate) const ZERO_JET: MutualJet = MutualJet {
    value: 0.0,
    grad: [0.0; 6],
    hess: [[0.0; 6]; 6],
};

/// Flux jets `Ψ_k` of every loop of unit `j` at `pose` (Wb and its exact derivatives in
/// `dofs`, by [`pair_jet`]'s routes, module docs); at a mirror-symmetric pose of a
/// mirror-symmetric system, the partner loops' jets by the mirror map (module docs).
pub fn loop_flux_jets(
    unit: &Unit,
    magnets: &MagnetCircuits,
    j: i64,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> Vec<MutualJet> {
    let symmetric_pose = pose.q[1] == 0.0 && pose.q[3] == 0.0 && pose.q[5] == 0.0;
    let mirror = magnets
        .mirror_sign
        .filter(|_| symmetric_pose)
        .and_then(|sigma| loop_partners(unit).map(|p| (p, sigma)));
    let n = unit.spec.loops.len();
    let mut jets = vec![ZERO_JET; n];
    for (k, jet) in jets.iter_mut().enumerate() {
        if !matches!(&mirror, Some((partner, _)) if partner[k] < k) {
            *jet = direct_flux_jet(unit, magnets, j, k, pose, dofs, order);
        }
    }
    if let Some((partner, sigma)) = mirror {
        for k in 0..n {
            if partner[k] < k {
                jets[k] = mirrored_jet(sigma, &jets[partner[k]]);
            }
        }
    }
    jets
}

/// `Ψ_k` of loop `k` of unit `j` summed over the magnets.
fn direct_flux_jet(
    unit: &Unit,
    magnets: &MagnetCircuits,
    j: i64,
    k: usize,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> MutualJet {
    let target = unit.loop_at(j, k);
    let segments = target.segments();
    let mut total = ZERO_JET;
    for (shape, segs, mmf) in &magnets.circuits {
        let m = fast_pair_jet(shape, &target, pose, dofs, order)
            .unwrap_or_else(|| circuit_jet(segs, &segments, pose, dofs, order));
        add_scaled(&mut total, *mmf, &m);
    }
    total
}

/// Mesh flux jets `Cᵀ Wᵀ Ψ_loop` from the loop jets.
pub fn mesh_flux_jets(unit: &Unit, loop_jets: &[MutualJet]) -> Vec<MutualJet> {
    mesh_flux_jets_in(unit, loop_jets, &Dof::ALL)
}

/// [`mesh_flux_jets`] of loop jets with derivatives in `dofs` only (the sums skip the entries
/// that are zero: the same bits).
pub fn mesh_flux_jets_in(unit: &Unit, loop_jets: &[MutualJet], dofs: &[Dof]) -> Vec<MutualJet> {
    let (t, live) = (&unit.mesh_from_loops, Live::of(dofs));
    (0..unit.n_meshes())
        .map(|q| {
            let mut total = ZERO_JET;
            for (k, jet) in loop_jets.iter().enumerate() {
                let w = t[(q, k)];
                if w != 0.0 {
                    add_scaled_live(&mut total, w, jet, live);
                }
            }
            total
        })
        .collect()
}
