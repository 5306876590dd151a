//! The network model of the steady state (module [`super`]): a unit, the vehicle's magnets
//! and the numerics; the influence half-length `x_edge` (where every loop's `Ψ_k²` has fallen
//! below `tol` of its peak) and the slowest free decay `τ_slow = max_θ λ_max(R_mesh⁻¹ Λ(θ))`
//! (the unit's, [`Unit::slowest_time_constant`]) that size the ring.

use crate::case::Case;
use crate::geometry::Pose;
use crate::inductance::JetOrder;
use crate::network::magnets::{half_extent_x, loop_flux_jets, MagnetCircuits, NetMagnet};
use crate::network::unit::{Unit, UnitError, UnitOptions, UnitSpec};
use crate::vehicle::Vehicle;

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
        })
    }

    /// Unit pitch `p` (m).
    pub fn pitch(&self) -> f64 {
        self.unit.spec.pitch
    }

    /// Half-length around the vehicle where a loop's flux matters (module docs) at `pose`
    /// (its x ignored) (m).
    pub fn influence_half_length(&self, pose: &Pose) -> f64 {
        let circuits = MagnetCircuits::new(&self.magnets);
        let psi2 = |xi: f64| {
            let mut at = *pose;
            at.q[0] = xi;
            loop_flux_jets(&self.unit, &circuits, 0, &at, &[], JetOrder::Value)
                .iter()
                .map(|j| j.value * j.value)
                .fold(0.0, f64::max)
        };
        let step = 0.25 * self.pitch();
        let reach = self
            .unit
            .spec
            .loops
            .iter()
            .map(|l| l.shape.center.x.abs() + 0.5 * l.shape.length_x)
            .fold(0.0, f64::max);
        let start = half_extent_x(&self.magnets) + reach;
        crate::model::influence_walk(psi2, start, step, self.tolerance)
    }

    /// The slowest free decay of the endless row of units (s): the unit's
    /// [`Unit::slowest_time_constant`], computed once when the unit is built.
    pub fn slowest_time_constant(&self) -> f64 {
        self.unit.slowest_time_constant
    }
}
