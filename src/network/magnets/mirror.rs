//! The mirror map `P: y ↦ −y` of a unit and magnets symmetric under it (module [`super`],
//! "Mirror symmetry"): each magnet's image with `I_{s'} = σ I_s`, each loop's partner, and the
//! partner's jet `σ Ψ_k(P q)` at a pose with `P q = q`, the signs `(+, −, +, −, +, −)` on the
//! gradient indices and their products on the Hessian's.

use super::jets::ZERO_JET;
use super::NetMagnet;
use crate::inductance::MutualJet;
use crate::network::unit::Unit;

/// `σ` when every magnet `s` has exactly one mirror image `s'` among the magnets
/// (`shape_{s'}` = `shape_s` mirrored in `y ↦ −y`) with `I_{s'} = σ I_s`, one `σ = ±1` for all.
pub(super) fn mirror_sign(magnets: &[NetMagnet]) -> Option<f64> {
    let mut sign = None;
    for m in magnets {
        let image = m.shape.mirrored_y();
        let mut images = magnets.iter().filter(|p| p.shape == image);
        let (Some(partner), None) = (images.next(), images.next()) else {
            return None;
        };
        let s = partner.mmf / m.mmf;
        if s.abs() != 1.0 || sign.is_some_and(|v| v != s) {
            return None;
        }
        sign = Some(s);
    }
    sign
}

/// Each loop's mirror partner in the unit (`loop_{k'}` = `loop_k` mirrored in `y ↦ −y`, `k`
/// itself for a loop on `y = 0`), if every loop has exactly one.
pub(super) fn loop_partners(unit: &Unit) -> Option<Vec<usize>> {
    let loops = &unit.spec.loops;
    loops
        .iter()
        .map(|l| {
            let image = l.shape.mirrored_y();
            let mut found = (0..loops.len()).filter(|&k| loops[k].shape == image);
            match (found.next(), found.next()) {
                (Some(k), None) => Some(k),
                _ => None,
            }
        })
        .collect()
}

/// Signs of the pose coordinates under the mirror `y ↦ −y`: `P q = (x, −y, z, −θx, θy, −θz)`.
const MIRROR_SIGNS: [f64; 6] = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0];

/// The jet `σ Ψ_k(P q)` of the mirror partner at a pose with `P q = q` (module docs).
pub(super) fn mirrored_jet(sigma: f64, jet: &MutualJet) -> MutualJet {
    let mut out = ZERO_JET;
    out.value = sigma * jet.value;
    for (a, sa) in MIRROR_SIGNS.iter().enumerate() {
        out.grad[a] = sigma * sa * jet.grad[a];
        for (b, sb) in MIRROR_SIGNS.iter().enumerate() {
            out.hess[a][b] = sigma * sa * sb * jet.hess[a][b];
        }
    }
    out
}
