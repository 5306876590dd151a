//! Vehicle magnets in any plane of module `loops`, and their flux through the loops of a
//! guideway unit.
//!
//! A [`NetMagnet`] is a filament loop in the **body frame** ([`PlaneLoop`]: horizontal, under
//! or over the vehicle as today, or in a sidewall plane `y = ±b` facing a sidewall) with its
//! signed magnetomotive force `I_s` (A-turns, positive along the loop's positive circulation,
//! module `loops`). At pose `q` (module `geometry`: `p_w = t + Rz Ry Rx p_b`) the flux of loop
//! `k` of unit `j` is
//! $$ \Psi_{jk}(q) = \sum_s I_s\, M\big(T_q\,\text{magnet}_s,\ \text{loop}_k + j p\,\hat x\big), $$
//! and its pose derivatives are exact. Routes per magnet-loop pair ([`pair_jet`]):
//! - both horizontal: [`crate::inductance::mutual_jet`] on the loops as [`RectLoop`](crate::geometry::RectLoop)s;
//! - both in sidewall planes `y = const` (either wall each), unrotated pose:
//!   [`crate::inductance::exchanged_jet`] on their images under the exchange
//!   `S: (x, y, z) ↦ (x, z, y)` (its module docs: translations and rotations mapped, the
//!   pitch-yaw commutator term). `S` maps a right-wall loop's corners
//!   `(c_x + p_x, c_y, c_z + p_y)` onto the [`RectLoop`](crate::geometry::RectLoop) centred at `(c_x, c_z, c_y)` in its
//!   own circulation (sign `+1`), a left-wall loop's `(c_x + p_x, c_y, c_z − p_y)` onto the
//!   same rectangle circulated the other way (sign `−1`); the pair's jet is the product of
//!   the two signs times the exchanged jet;
//! - otherwise (mixed planes, or sidewall loops at a rotated pose):
//!   [`crate::inductance::circuit_jet`] (dual numbers over the segments; any orientation).
//!
//! The routes agree to ~1e-12 relative (`tests/sidewall_jets.rs`).
//!
//! **Mirror symmetry.** Let `P: y ↦ −y` and `A^P` the mirror image of a loop `A` taken with
//! positive circulation ([`PlaneLoop::mirrored_y`]: `P A = −A^P` as oriented curves). When
//! every loop `k` has a partner `k' = k^P` in the unit and every magnet `s` one `s' = s^P`
//! with `I_{s'} = σ I_s` (`σ = −1` for [`Pairing::Mirror`], `+1` for `Opposed`), then from
//! `M(A, B) = M(P A, P B)` and `P T_q = T_{Pq} P`, with `P R(θx, θy, θz) P = R(−θx, θy, −θz)`
//! (same factor order),
//! $$ \Psi_{k'}(q) = \sigma\,\Psi_k(Pq),\qquad Pq = (x, -y, z, -\theta_x, \theta_y, -\theta_z) . $$
//! At a pose with `y = θx = θz = 0` (`Pq = q`: every steady state of the height search and the
//! linearisation's table) the partner's jet is `σ` times `Ψ_k`'s with the signs
//! `(+, −, +, −, +, −)` on each gradient index and their products on the Hessian's; exact,
//! so [`loop_flux_jets`] evaluates only one loop of each pair there.
//!
//! The mesh fluxes are
//! `Ψ_mesh = Cᵀ Wᵀ Ψ_loop` ([`super::unit`]), and so are their derivatives (the map is linear
//! and constant).
//!
//! Rows ([`MagnetRow`]): `count` equal magnets at pole pitch `τ_p`, magnet `s` centred at
//! `x_s = (s − (count−1)/2) τ_p` (as [`crate::vehicle::Vehicle`]), alternating `(−1)^s I`. On
//! both sides ([`sidewall_rows`]) the right row is the left one's mirror image in `y ↦ −y`;
//! [`super::figure_eight::Pairing`] says how the right magnets' moments point: `Mirror` (the
//! same moment along y as the left magnet: mmf `−I_s` on the right loop, whose positive
//! normal is `−y`) or `Opposed` (`+I_s`).
//!
//! Submodules: [`jets`] (the flux jets of the loops and meshes, route per pair), `mirror`
//! (the mirror map of a symmetric unit and magnets), [`shifts`] (the loops' jets over a grid
//! of offsets from the rows' base magnets, [`loop_flux_profile`]), `far_field` (a pair's jets
//! far from where the magnet passes the loop from Chebyshev panels).

mod far_field;
pub mod jets;
mod mirror;
pub mod shifts;

pub use jets::{
    fast_pair_jet, loop_flux_jets, mesh_flux_jets, mesh_flux_jets_in, pair_jet, MagnetCircuits,
};
pub use shifts::{loop_flux_grid, loop_flux_profile, mesh_flux_profile, GridEval, OffsetGrid};

use super::figure_eight::Pairing;
use super::loops::{Plane, PlaneLoop, Wall};
use super::unit::Unit;
use crate::vehicle::Vehicle;
use nalgebra::Point3;

/// One vehicle magnet: its filament loop in the body frame and its signed MMF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetMagnet {
    /// The loop, body frame.
    pub shape: PlaneLoop,
    /// Signed magnetomotive force (A-turns).
    pub mmf: f64,
}

/// A row of equal magnets at a pole pitch (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagnetRow {
    /// The plane of the row's loops.
    pub plane: Plane,
    /// Centre of the row (body frame, m).
    pub center: Point3<f64>,
    /// Number of magnets.
    pub count: usize,
    /// Side along x (m).
    pub length_x: f64,
    /// Side across: along y (horizontal) or z (sidewall) (m).
    pub width: f64,
    /// Pole pitch `τ_p` (m).
    pub pole_pitch: f64,
    /// MMF of magnet 0 (A-turns).
    pub mmf: f64,
    /// Consecutive magnets of opposite polarity.
    pub alternating: bool,
}

impl MagnetRow {
    /// The magnets, rear to front.
    pub fn magnets(&self) -> Vec<NetMagnet> {
        let l = self.count;
        (0..l)
            .map(|s| {
                let x = (s as f64 - 0.5 * (l as f64 - 1.0)) * self.pole_pitch;
                let sign = if self.alternating && s % 2 == 1 {
                    -1.0
                } else {
                    1.0
                };
                let c = Point3::new(self.center.x + x, self.center.y, self.center.z);
                NetMagnet {
                    shape: PlaneLoop {
                        center: c,
                        length_x: self.length_x,
                        width: self.width,
                        plane: self.plane,
                    },
                    mmf: sign * self.mmf,
                }
            })
            .collect()
    }
}

/// Magnet rows on both sides of the vehicle: `left` (a row on [`Wall::Left`], `y < 0`) and its
/// mirror image facing the right wall, the right MMFs by `pairing` (module docs).
pub fn sidewall_rows(left: &MagnetRow, pairing: Pairing) -> Vec<NetMagnet> {
    let sign = match pairing {
        Pairing::Mirror => -1.0,
        Pairing::Opposed => 1.0,
    };
    let mut out = left.magnets();
    let right: Vec<NetMagnet> = out
        .iter()
        .map(|m| NetMagnet {
            shape: m.shape.mirrored_y(),
            mmf: sign * m.mmf,
        })
        .collect();
    out.extend(right);
    out
}

/// Today's magnets of a [`Vehicle`] (horizontal loops in the body plane `z = 0`).
pub fn from_vehicle(v: &Vehicle) -> Vec<NetMagnet> {
    v.magnets
        .iter()
        .map(|m| NetMagnet {
            shape: PlaneLoop::from_rect(&m.body_loop),
            mmf: m.mmf,
        })
        .collect()
}

/// Half the extent along x of the magnets from the body origin (m).
pub fn half_extent_x(magnets: &[NetMagnet]) -> f64 {
    magnets
        .iter()
        .map(|m| m.shape.center.x.abs() + 0.5 * m.shape.length_x)
        .fold(0.0, f64::max)
}

/// Where a magnet stands on or beyond a sidewall loop's plane: `Some((magnet, loop))` for the
/// first magnet (at the reference pose `y = 0`, no rotation) whose outline on the wall's side
/// reaches the wall plane of a sidewall loop of that side, with `clearance` (m) to spare (the
/// conductor's half side): a magnet inside or behind a sidewall.
pub fn magnet_in_wall(
    magnets: &[NetMagnet],
    unit: &Unit,
    clearance: f64,
) -> Option<(usize, usize)> {
    for (s, m) in magnets.iter().enumerate() {
        // The magnet's largest |y| reach on each side.
        let reach = match m.shape.plane {
            Plane::Sidewall(_) => (m.shape.center.y, m.shape.center.y),
            Plane::Horizontal => (
                m.shape.center.y - 0.5 * m.shape.width,
                m.shape.center.y + 0.5 * m.shape.width,
            ),
        };
        for (k, l) in unit.spec.loops.iter().enumerate() {
            if let Plane::Sidewall(wall) = l.shape.plane {
                let wall_y = l.shape.center.y;
                let bad = match wall {
                    Wall::Right => reach.1 >= wall_y - clearance,
                    Wall::Left => reach.0 <= wall_y + clearance,
                };
                if bad {
                    return Some((s, k));
                }
            }
        }
    }
    None
}
