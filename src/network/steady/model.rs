//! The network model of the steady state (module [`super`]): a unit, the vehicle's magnets
//! and the numerics; the influence half-length `x_edge` (where every loop's `Ψ_k²` has fallen
//! below `tol` of its peak) and the slowest free decay `τ_slow = max_θ λ_max(R_mesh⁻¹ Λ(θ))`
//! (513 samples of `θ ∈ [0, π]`, by the congruence of [`crate::network::unit::congruence`])
//! that size the ring.

use crate::case::Case;
use crate::geometry::Pose;
use crate::inductance::JetOrder;
use crate::network::magnets::{half_extent_x, loop_flux_jets, MagnetCircuits, NetMagnet};
use crate::network::unit::{inverse_cholesky_factor, Unit, UnitError, UnitOptions, UnitSpec};
use crate::vehicle::Vehicle;
use faer::{c64, Mat, Side};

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

    /// The slowest free decay of the endless row of units: the largest eigenvalue of
    /// `R_mesh⁻¹ Λ(θ)` over 513 samples of `θ ∈ [0, π]` (s).
    pub fn slowest_time_constant(&self) -> f64 {
        let u = &self.unit;
        let n = 512;
        let thetas = (0..=n).map(|k| std::f64::consts::PI * k as f64 / n as f64);
        if u.n_meshes() == 1 {
            let r = u.mesh_resistance[(0, 0)];
            return thetas
                .map(|t| u.mesh_symbol(t)[(0, 0)].re)
                .fold(f64::MIN, f64::max)
                / r;
        }
        let Some(g_inv) = inverse_cholesky_factor(&u.mesh_resistance) else {
            return f64::NAN;
        };
        let q = u.n_meshes();
        let g_inv = Mat::from_fn(q, q, |i, j| c64::new(g_inv[(i, j)], 0.0));
        thetas
            .map(|t| {
                let s = &g_inv * u.mesh_symbol(t) * g_inv.transpose();
                let s = Mat::from_fn(q, q, |i, j| 0.5 * (s[(i, j)] + s[(j, i)].conj()));
                s.self_adjoint_eigenvalues(Side::Lower)
                    .map_or(f64::NAN, |e| e.iter().copied().fold(f64::MIN, f64::max))
            })
            .fold(f64::MIN, f64::max)
    }
}
