//! The network model of the steady state (module [`super`]): a unit, the vehicle's magnets
//! and the numerics; the influence half-length `x_edge` (where every loop's `Ψ_k²` has fallen
//! below `tol` of its peak) and the slowest free decay `τ_slow = max_θ λ_max(R_mesh⁻¹ Λ(θ))`
//! (the unit's, [`Unit::slowest_time_constant`]) that size the ring.

use super::heights::HeightTable;
use super::profile::HeldProfile;
use crate::case::Case;
use crate::geometry::Pose;
use crate::inductance::JetOrder;
use crate::network::magnets::{half_extent_x, loop_flux_grid, GridEval, NetMagnet, OffsetGrid};
use crate::network::unit::{Unit, UnitError, UnitOptions, UnitSpec};
use crate::vehicle::Vehicle;
use std::sync::Arc;

/// Outward steps of the influence walk evaluated together
/// ([`NetworkModel::influence_half_length`]): about the walk's length on the shipped sidewall
/// cases, so one chunk usually ends it. Criterion, scmaglev-like heave Hill point: 46.7 ms
/// evaluating every offset directly, 8: no change, 32: 42.2 ms, 64: 43.1 ms.
pub const WALK_CHUNK: usize = 32;

/// A guideway unit, the vehicle's magnets and the numerics of the steady state.
#[derive(Clone, Debug)]
pub struct NetworkModel {
    /// The unit, repeated at its pitch.
    pub unit: Unit,
    /// The magnets (body frame).
    pub magnets: Vec<NetMagnet>,
    /// Relative size of neglected influences (influence edge, ring wrap-around).
    pub tolerance: f64,
    /// Time samples per coil period `S`.
    pub samples_per_period: usize,
    /// The mesh flux jets tabulated in height, for sweeps ([`NetworkModel::with_height_table`];
    /// `None`: every profile evaluated directly).
    pub height_table: Option<Arc<HeightTable>>,
    /// A profile to serve again at its pose ([`NetworkModel::holding`]; `None`: none).
    pub held_profile: Option<Arc<HeldProfile>>,
}

impl NetworkModel {
    /// Today's flat-coil case as a one-loop unit with the vehicle's magnets (row 0 of the
    /// guideway), with the case's coupling, tolerances and samples.
    pub fn flat(case: &Case) -> Result<NetworkModel, UnitError> {
        let opts = UnitOptions {
            coupling: case.guideway.coupling,
            tolerance: case.numerics.coupling_tolerance,
            close: None,
        };
        Ok(NetworkModel {
            unit: Unit::new(UnitSpec::flat_coil(&case.guideway), &opts)?,
            magnets: crate::network::magnets::from_vehicle(&Vehicle::from_case(case)),
            tolerance: case.numerics.window_tolerance,
            samples_per_period: case.numerics.samples_per_period,
            height_table: None,
            held_profile: None,
        })
    }

    /// Unit pitch `p` (m).
    pub fn pitch(&self) -> f64 {
        self.unit.spec.pitch
    }

    /// Half-length around the vehicle where a loop's flux matters (module docs) at `pose`
    /// (its x ignored) (m): the walk of [`crate::model::influence_walk_batched_parallel`] (the peak of
    /// `max_k Ψ_k²` over `|ξ| ≤ start` on steps of `p/4`, then outward until two steps on both
    /// sides are below `tol` of it), its offsets evaluated as grids ([`loop_flux_grid`]: the
    /// rows' base magnets at shifted offsets), the outward ones [`WALK_CHUNK`] steps at a time;
    /// on the fluxes of the model's height table where it holds them.
    pub fn influence_half_length(&self, pose: &Pose) -> f64 {
        if let Some(edge) = self
            .held_profile
            .as_ref()
            .and_then(|h| h.edge_at(self, pose))
        {
            return edge;
        }
        let step = 0.25 * self.pitch();
        let mut at = *pose;
        at.q[0] = 0.0;
        // max_k Ψ_k² at the offsets origin + (first + i) step, i = 0..count.
        let table = self.height_table.as_ref().filter(|t| t.fits(self));
        let psi2 = |origin: f64, first: i64, count: usize| -> Vec<f64> {
            if let Some(values) = table.and_then(|t| t.walk_values(&at, (origin, first, count))) {
                return values;
            }
            let grid = OffsetGrid {
                origin,
                first,
                step,
                count,
            };
            loop_flux_grid(
                &self.unit,
                &self.magnets,
                &at,
                &grid,
                &[],
                JetOrder::Value,
                GridEval::SERIAL_DIRECT,
            )
            .iter()
            .map(|jets| jets.iter().map(|j| j.value * j.value).fold(0.0, f64::max))
            .collect()
        };
        let start = self.walk_start();
        crate::model::influence_walk_batched_parallel(psi2, start, step, self.tolerance, WALK_CHUNK)
    }

    /// This model holding `held` (its profile and walk edge served again at its pose,
    /// [`HeldProfile`]).
    pub fn holding(&self, held: Option<Arc<HeldProfile>>) -> NetworkModel {
        NetworkModel {
            held_profile: held,
            ..self.clone()
        }
    }

    /// Where the influence walk starts (m): the magnets' half extent along x plus the unit's
    /// reach (its loops' farthest x).
    pub(super) fn walk_start(&self) -> f64 {
        let reach = self
            .unit
            .spec
            .loops
            .iter()
            .map(|l| l.shape.center.x.abs() + 0.5 * l.shape.length_x)
            .fold(0.0, f64::max);
        half_extent_x(&self.magnets) + reach
    }

    /// The slowest free decay of the endless row of units (s): the unit's
    /// [`Unit::slowest_time_constant`], computed once when the unit is built.
    pub fn slowest_time_constant(&self) -> f64 {
        self.unit.slowest_time_constant()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::network::from_case::network_model;
    use crate::network::magnets::{loop_flux_jets, MagnetCircuits};

    /// The chunked walk on grids gives the half-length of [`crate::model::influence_walk`]
    /// with every offset evaluated directly, on the shipped sidewall cases on and off the
    /// centre line and at two heights. The values differ by round-off (2e-14), so the two
    /// walks could part only where a sample falls within that of `tol · peak`; no tested pose
    /// has one.
    #[test]
    fn chunked_walk_gives_the_direct_walk() {
        for name in ["scmaglev-like", "figure-eight-sidewall"] {
            let path = format!("{}/cases/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(path).expect("shipped case");
            let net = network_model(&Case::from_toml_str(&text, name).expect("valid"))
                .expect("network")
                .expect("unit");
            let circuits = MagnetCircuits::new(&net.magnets);
            for q in [
                [0.0, 0.0, 0.27, 0.0, 0.0, 0.0],
                [0.0, 0.004, 0.2, 0.0, 0.0, 0.0],
            ] {
                let pose = Pose { q };
                let psi2 = |xi: f64| {
                    let mut at = pose;
                    at.q[0] = xi;
                    loop_flux_jets(&net.unit, &circuits, 0, &at, &[], JetOrder::Value)
                        .iter()
                        .map(|j| j.value * j.value)
                        .fold(0.0, f64::max)
                };
                let start = net.walk_start();
                let direct =
                    crate::model::influence_walk(psi2, start, 0.25 * net.pitch(), net.tolerance);
                assert_eq!(net.influence_half_length(&pose), direct, "{name} at {q:?}");
            }
        }
    }
}
