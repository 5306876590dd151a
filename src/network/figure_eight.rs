//! Null-flux figure-eight coils on the sidewalls, alone or cross-connected across the track
//! (DESIGN §9).
//!
//! A figure-eight ([`FigureEight`]) is two equal loops stacked in a sidewall plane, the upper
//! one above the **null line** `z = z₀` and the lower one below it (mirror images in
//! `z ↦ 2z₀ − z`), in series with opposite winding: one branch `upper (+1), lower (−1)`. A
//! magnet loop centred on the null line links equal fluxes with the two loops (the mirror in
//! z maps the pair onto itself), so the branch links none: no EMF, no current, no force. A
//! vertical offset `δ` of the magnet gives a branch flux linear in `δ` (odd in `δ`).
//!
//! **Facing pair.** The right figure-eight is the image of the left one in `y ↦ −y`. Reflection
//! reverses circulation (module `loops`), so for **mirror** pairing ([`Pairing::Mirror`]) the right
//! loops enter with the left winding signs reversed; magnet pairs that are mirror images (their
//! moments point the same way along y) then induce the same flux in both figure-eights. For
//! magnets whose moments point opposite ways along y (both north poles facing the walls,
//! [`Pairing::Opposed`]) the right loops keep the left signs, which again makes the two sides'
//! fluxes equal. (Crossing the cables instead of choosing the signs is the same circuit.)
//!
//! **Cross-connection.** Cut each figure-eight at its crossing into the upper loop (terminal
//! `p` to `q`) and the lower loop (`q` back to `p`), and join `p_L` to `p_R` and `q_L` to `q_R`
//! by cables: four branches between two nodes, `UL: p→q`, `LL: q→p`, `UR: p→q`, `LR: q→p`,
//! three meshes (`4 − 2 + 1`). The basis given ([`cross_connected`]):
//! - levitation left `UL + LL`, levitation right `UR + LR` (each figure-eight's own circuit);
//! - guidance `UL − UR`: from `p` through the left upper loop to `q`, back through the right
//!   upper loop (and the cables).
//!
//! Null-flux identities (checked in `tests/network.rs`): with mirror-symmetric magnets
//! centred on the null lines every mesh flux vanishes (so does every current); a vertical
//! offset alone gives equal levitation fluxes and exactly no guidance flux (the two sides are
//! mirror images, so `Ψ_UL = Ψ_UR`); a lateral offset alone leaves both levitation fluxes null
//! (each side is still symmetric in z) and drives only the guidance mesh, its flux
//! `Ψ_UL − Ψ_UR` odd in the offset. With cables of impedance `(R_c, L_c)` each cable is a
//! branch of its own (4 nodes, 6 branches, still 3 meshes); the guidance mesh runs through
//! both, the levitation meshes through neither, so the cables carry exactly the guidance
//! current.

use super::loops::{PlaneLoop, Wall};
use super::unit::{Branch, Conductor, UnitLoop, UnitSpec};
use faer::Mat;
use nalgebra::Point3;

/// A figure-eight coil on one sidewall (dimensions at the conductor centre line).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FigureEight {
    /// The wall.
    pub wall: Wall,
    /// Distance of the wall plane from the track centre, `|y|` (m).
    pub wall_distance: f64,
    /// Height of the null line, `z₀` (m).
    pub null_z: f64,
    /// Loop side along x (m).
    pub length_x: f64,
    /// Loop side along z (m).
    pub loop_height: f64,
    /// Clear distance between the centre lines of the upper loop's lower side and the lower
    /// loop's upper side (m).
    pub separation: f64,
    /// Conductor of both loops.
    pub conductor: Conductor,
}

/// Which way the right figure-eight is wound relative to the left's mirror image (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pairing {
    /// The right coil is the mirror image of the left (for magnets with equal y moments).
    Mirror,
    /// The right coil's winding is the mirror image's reversed (for opposite y moments).
    Opposed,
}

impl FigureEight {
    /// The upper and lower loops (positive circulation) at unit 0.
    pub fn loops(&self) -> [UnitLoop; 2] {
        let y = self.wall.sign() * self.wall_distance;
        let dz = 0.5 * (self.loop_height + self.separation);
        let at = |z: f64| UnitLoop {
            shape: PlaneLoop::sidewall(
                self.wall,
                Point3::new(0.0, y, z),
                self.length_x,
                self.loop_height,
            ),
            conductor: self.conductor,
        };
        [at(self.null_z + dz), at(self.null_z - dz)]
    }

    /// The same coil on the other wall.
    pub fn on_wall(&self, wall: Wall) -> FigureEight {
        FigureEight { wall, ..*self }
    }
}

/// One figure-eight as a unit: two loops, one branch `upper (+1), lower (−1)` closed on itself.
pub fn single(coil: &FigureEight, pitch: f64) -> UnitSpec {
    UnitSpec {
        loops: coil.loops().to_vec(),
        branches: vec![Branch::new(0, 0, vec![(0, 1.0), (1, -1.0)])],
        nodes: 1,
        pitch,
        meshes: None,
    }
}

/// Winding sign of the right coil's loops relative to the left's (module docs).
fn right_sign(pairing: Pairing) -> f64 {
    match pairing {
        Pairing::Mirror => -1.0,
        Pairing::Opposed => 1.0,
    }
}

/// Facing figure-eights on both walls (`left` and its image on the right), not connected:
/// loops `[UL, LL, UR, LR]`, two branches closed on themselves, two meshes.
pub fn facing(left: &FigureEight, pairing: Pairing, pitch: f64) -> UnitSpec {
    let s = right_sign(pairing);
    let [ul, ll] = left.loops();
    let [ur, lr] = left.on_wall(left.wall.opposite()).loops();
    UnitSpec {
        loops: vec![ul, ll, ur, lr],
        branches: vec![
            Branch::new(0, 0, vec![(0, 1.0), (1, -1.0)]),
            Branch::new(1, 1, vec![(2, s), (3, -s)]),
        ],
        nodes: 2,
        pitch,
        meshes: None,
    }
}

/// Facing figure-eights cross-connected at their crossings (module docs): loops
/// `[UL, LL, UR, LR]`, branches `[UL: p→q, LL: q→p, UR: p→q, LR: q→p]` between the nodes
/// `p = 0`, `q = 1`, and with `cable = Some((R_c, L_c))` two cable branches
/// `p_L → p_R`, `q_L → q_R` (nodes `p_L, q_L, p_R, q_R`); meshes
/// `[levitation left, levitation right, guidance]`.
pub fn cross_connected(
    left: &FigureEight,
    pairing: Pairing,
    pitch: f64,
    cable: Option<(f64, f64)>,
) -> UnitSpec {
    let s = right_sign(pairing);
    let [ul, ll] = left.loops();
    let [ur, lr] = left.on_wall(left.wall.opposite()).loops();
    let (branches, nodes, meshes) = match cable {
        None => (
            vec![
                Branch::new(0, 1, vec![(0, 1.0)]),
                Branch::new(1, 0, vec![(1, -1.0)]),
                Branch::new(0, 1, vec![(2, s)]),
                Branch::new(1, 0, vec![(3, -s)]),
            ],
            2,
            basis_columns(&[
                [1.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 1.0],
                [1.0, 0.0, -1.0, 0.0],
            ]),
        ),
        Some((r, l)) => (
            vec![
                Branch::new(0, 1, vec![(0, 1.0)]),
                Branch::new(1, 0, vec![(1, -1.0)]),
                Branch::new(2, 3, vec![(2, s)]),
                Branch::new(3, 2, vec![(3, -s)]),
                Branch::cable(0, 2, r, l),
                Branch::cable(1, 3, r, l),
            ],
            4,
            basis_columns(&[
                [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 1.0, 0.0, 0.0],
                [1.0, 0.0, -1.0, 0.0, -1.0, 1.0],
            ]),
        ),
    };
    UnitSpec {
        loops: vec![ul, ll, ur, lr],
        branches,
        nodes,
        pitch,
        meshes: Some(meshes),
    }
}

/// A cycle basis (branches × meshes) from its columns, one per mesh.
fn basis_columns<const B: usize>(meshes: &[[f64; B]]) -> Mat<f64> {
    Mat::from_fn(B, meshes.len(), |b, m| meshes[m][b])
}
