//! The network model of a case with a `[network]` block (module [`crate::case::network`]):
//! its unit (loops with the `[guideway]` conductor, branches, nodes, the fundamental meshes),
//! its magnets (the `[magnets]` row under the vehicle, or on both sides facing the walls) and
//! the numerics.

use super::close::CloseConductors;
use super::figure_eight::Pairing;
use super::loops::{Plane, Wall};
use super::magnets::{self, MagnetRow, NetMagnet};
use super::steady::NetworkModel;
use super::unit::{Branch, Conductor, Unit, UnitError, UnitLoop, UnitOptions, UnitSpec};
use crate::case::network::NetworkSpec;
use crate::case::Case;
use crate::vehicle::Vehicle;
use nalgebra::Point3;

/// The unit described by `[network]`.
pub fn unit_spec(case: &Case, n: &NetworkSpec) -> UnitSpec {
    let conductor = Conductor {
        area: case.guideway.conductor_area_m2,
        conductivity: case.guideway.conductivity_s_m,
    };
    UnitSpec {
        loops: n
            .loops
            .iter()
            .map(|l| UnitLoop {
                shape: l.shape(),
                conductor,
            })
            .collect(),
        branches: n
            .branches
            .iter()
            .map(|b| Branch {
                from: b.from,
                to: b.to,
                loops: b
                    .loops
                    .iter()
                    .zip(&b.signs)
                    .map(|(&k, &s)| (k as usize, s))
                    .collect(),
                cable_resistance: b.cable_resistance_ohm,
                cable_inductance: b.cable_inductance_h,
            })
            .collect(),
        nodes: n.nodes,
        pitch: n.pitch_m,
        meshes: None,
    }
}

/// The magnets of a network case (module docs).
pub fn case_magnets(case: &Case, n: &NetworkSpec) -> Vec<NetMagnet> {
    let m = &case.magnets;
    match (n.magnets_plane.as_str(), n.magnets_y_m) {
        ("sidewalls", Some(y)) => {
            let left = MagnetRow {
                plane: Plane::Sidewall(Wall::Left),
                center: Point3::new(0.0, -y, 0.0),
                count: m.count,
                length_x: m.length_m,
                width: m.width_m,
                pole_pitch: m.pole_pitch_m,
                mmf: m.mmf_a,
                alternating: m.alternating,
            };
            let pairing = if n.magnets_pairing == "opposed" {
                Pairing::Opposed
            } else {
                Pairing::Mirror
            };
            magnets::sidewall_rows(&left, pairing)
        }
        _ => magnets::from_vehicle(&Vehicle::from_case(case)),
    }
}

/// The network model of a validated case with `[network]`; `None` without one.
pub fn network_model(case: &Case) -> Option<Result<NetworkModel, UnitError>> {
    let n = case.network.as_ref()?;
    let opts = UnitOptions {
        coupling: case.guideway.coupling,
        tolerance: case.numerics.coupling_tolerance,
        close: n.close_conductors.then(CloseConductors::default),
    };
    Some(
        Unit::new(unit_spec(case, n), &opts).map(|unit| NetworkModel {
            unit,
            magnets: case_magnets(case, n),
            tolerance: case.numerics.window_tolerance,
            samples_per_period: case.numerics.samples_per_period,
            height_table: None,
            held_profile: None,
        }),
    )
}
