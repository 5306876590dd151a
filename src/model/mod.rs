//! The coupled electromagnetic model (report Eqs. 13-20) built from a case: guideway coils,
//! vehicle magnets, and the flux that the magnets put through each coil.
//!
//! With `M_sj(q)` the mutual inductance of magnet `s` and coil `j` at vehicle pose `q`, the flux
//! linkage of coil `j` is `Ψ_j(q) = Σ_s I_s M_sj(q)`. Coil currents obey
//! `Σ_k L_jk di_k/dt + R i_j + dΨ_j/dt = 0` and the generalised magnetic force on the vehicle is
//! `Q_a = Σ_j i_j ∂Ψ_j/∂q_a` (co-energy derivative at constant currents).
//!
//! Signs: lift = `Q_z` (positive pushes the vehicle up, away from the guideway), drag = `-Q_x`
//! (positive retards forward motion), lateral force = `Q_y`.

use crate::case::Case;
use crate::geometry::{Dof, Pose, RectLoop};
use crate::guideway::Guideway;
use crate::inductance::{mutual_jet, JetOrder, MutualJet};
use crate::vehicle::Vehicle;

/// Guideway + vehicle + the numerical resolution settings of the case.
#[derive(Clone, Debug)]
pub struct Maglev {
    /// The coil row.
    pub guideway: Guideway,
    /// The magnets and mass properties.
    pub vehicle: Vehicle,
    /// Relative size of neglected influences (window edges, neighbour mutuals).
    pub tolerance: f64,
    /// Time samples per coil period.
    pub samples_per_period: usize,
}

impl Maglev {
    /// Build the model from a validated case.
    pub fn from_case(case: &Case) -> Maglev {
        let tolerance = case.numerics.window_tolerance;
        Maglev {
            guideway: Guideway::from_spec(&case.guideway, case.numerics.coupling_tolerance),
            vehicle: Vehicle::from_case(case),
            tolerance,
            samples_per_period: case.numerics.samples_per_period,
        }
    }

    /// Number of coil rows.
    pub fn n_rows(&self) -> usize {
        self.guideway.rows_y.len()
    }

    /// The model seen by coil row `r` alone: the same vehicle over that row only (its coil 0 at
    /// `(0, y_r, 0)`). Rows are electrically independent, so every quantity of a multi-row
    /// guideway (currents, forces, powers, linearised couplings) is the sum over these.
    #[track_caller]
    pub fn row(&self, r: usize) -> Maglev {
        let y = self.guideway.rows_y[r];
        let mut m = self.clone();
        m.guideway.coil.center.y = y;
        m.guideway.rows_y = vec![y];
        m
    }

    /// The model of coil row `r` and the magnets of bogie `g` alone, in the bogie's frame
    /// (its origin at the vehicle frame's `y_g`, so the coil row sits at `y_r - y_g`): the
    /// flux of row `r` is the sum over the bogies of these, each at its own bogie's pose.
    /// With one bogie it is [`Maglev::row`].
    pub fn part(&self, r: usize, g: usize) -> Maglev {
        let mut m = self.row(r);
        if self.vehicle.n_bogies() > 1 {
            let y = self.guideway.rows_y[r] - self.vehicle.bogie_y[g];
            m.guideway.coil.center.y = y;
            m.guideway.rows_y = vec![y];
            m.vehicle = self.vehicle.bogie(g);
        }
        m
    }

    /// The single-row models of [`Maglev::row`], one per row.
    pub fn rows(&self) -> Vec<Maglev> {
        (0..self.n_rows()).map(|r| self.row(r)).collect()
    }

    /// The same model with the coil-to-coil coupling removed (`coupling = false`).
    pub fn without_coupling(&self) -> Maglev {
        let mut m = self.clone();
        m.guideway.neighbour_mutuals.clear();
        m
    }

    /// Flux linkage `Ψ = Σ_s I_s M_s` of `coil` (world frame) at vehicle `pose`, with its
    /// derivatives with respect to the pose coordinates `dofs` (Wb, Wb/m, Wb/m²).
    pub fn flux_jet(
        &self,
        coil: &RectLoop,
        pose: &Pose,
        dofs: &[Dof],
        order: JetOrder,
    ) -> MutualJet {
        let mut total = MutualJet {
            value: 0.0,
            grad: [0.0; 6],
            hess: [[0.0; 6]; 6],
        };
        for magnet in &self.vehicle.magnets {
            let m = mutual_jet(&magnet.body_loop, coil, pose, dofs, order);
            total.value += magnet.mmf * m.value;
            for a in 0..6 {
                total.grad[a] += magnet.mmf * m.grad[a];
                for b in 0..6 {
                    total.hess[a][b] += magnet.mmf * m.hess[a][b];
                }
            }
        }
        total
    }

    /// Flux jet of coil 0 (at the origin) with the vehicle at longitudinal offset `xi` (vehicle
    /// centre minus coil centre) and gap `gap`, other pose coordinates zero (row 0's coil).
    pub fn flux_at_offset(&self, xi: f64, gap: f64, dofs: &[Dof], order: JetOrder) -> MutualJet {
        self.flux_jet(&self.guideway.coil, &Pose::at(xi, gap), dofs, order)
    }

    /// Half-length of the region around the vehicle centre where a coil's flux matters: beyond
    /// it `Ψ(ξ)^2 < tolerance · max Ψ^2` (energy-like measure, so the neglected force and power
    /// are of relative size `tolerance`) (m).
    pub fn influence_half_length(&self, gap: f64) -> f64 {
        if self.n_rows() > 1 {
            // One window for all rows: the widest.
            return self
                .rows()
                .iter()
                .map(|row| row.influence_half_length(gap))
                .fold(0.0, f64::max);
        }
        let psi2 = |xi: f64| {
            self.flux_at_offset(xi, gap, &[], JetOrder::Value)
                .value
                .powi(2)
        };
        let step = 0.25 * self.guideway.pitch;
        let start = self.vehicle.half_extent_x() + 0.5 * self.guideway.coil.length_x;
        influence_walk(psi2, start, step, self.tolerance)
    }
}

/// The influence walk shared by the flat rows and coil networks: from `start` (m), the flux
/// measure `psi2(ξ)` (the square of a coil's flux at offset ξ) peaks within `[-start, start]`
/// (sampled at `step`); walk outwards in steps of `step` until both `psi2(ξ)` and `psi2(-ξ)`
/// are below `tolerance` times that peak for two consecutive steps (at most to 10 km). Returns
/// the half-length reached (m). Each offset evaluated alone ([`influence_walk_batched`] with
/// chunks of one).
pub(crate) fn influence_walk(
    psi2: impl Fn(f64) -> f64,
    start: f64,
    step: f64,
    tolerance: f64,
) -> f64 {
    let batch = |origin: f64, first: i64, count: usize| {
        (0..count)
            .map(|i| psi2(origin + (first + i as i64) as f64 * step))
            .collect()
    };
    influence_walk_batched(batch, start, step, tolerance, 1)
}

/// [`influence_walk`] with the flux measure evaluated on grids,
/// `psi2(origin, first, count)` = the measure at `origin + (first + i) step`, `i = 0..count`
/// (a coil network's rows evaluate a grid at once, `network::magnets::loop_flux_grid`): the
/// peak's offsets as one grid, the outward steps `chunk` at a time on each side (the walk
/// stops within the chunk; the offsets past its end are evaluated and not used).
pub(crate) fn influence_walk_batched(
    psi2: impl Fn(f64, i64, usize) -> Vec<f64>,
    start: f64,
    step: f64,
    tolerance: f64,
    chunk: usize,
) -> f64 {
    let sides = |n: i64| {
        (
            psi2(start, n + 1, chunk),
            psi2(-start, -(n + chunk as i64), chunk),
        )
    };
    walk_outwards(&psi2, sides, (start, step, tolerance, chunk))
}

/// [`influence_walk_batched`] with the two sides' chunks evaluated side by side
/// (`rayon::join`; each offset's value is computed alike, so the half-length is the same).
pub(crate) fn influence_walk_batched_parallel(
    psi2: impl Fn(f64, i64, usize) -> Vec<f64> + Sync,
    start: f64,
    step: f64,
    tolerance: f64,
    chunk: usize,
) -> f64 {
    let sides = |n: i64| {
        rayon::join(
            || psi2(start, n + 1, chunk),
            || psi2(-start, -(n + chunk as i64), chunk),
        )
    };
    walk_outwards(&psi2, sides, (start, step, tolerance, chunk))
}

/// The walk of [`influence_walk_batched`]: the peak on `psi2`'s grid over `[-start, start]`,
/// then `sides(n)`, the chunks ahead (`start + (n + 1 + i) step`) and behind
/// (`-start - (n + chunk - i) step`), until two steps on both sides are below `tolerance` of it.
fn walk_outwards(
    psi2: &impl Fn(f64, i64, usize) -> Vec<f64>,
    mut sides: impl FnMut(i64) -> (Vec<f64>, Vec<f64>),
    (start, step, tolerance, chunk): (f64, f64, f64, usize),
) -> f64 {
    let k_max = (start / step).ceil() as i64;
    let peak = psi2(0.0, -k_max, 2 * k_max as usize + 1)
        .into_iter()
        .fold(0.0, f64::max);
    let (mut xi, mut quiet, mut n) = (start, 0, 0_i64);
    while quiet < 2 && xi < 1e4 {
        let (ahead, behind) = sides(n);
        for i in 0..chunk {
            if quiet >= 2 || xi >= 1e4 {
                break;
            }
            xi += step;
            if ahead[i].max(behind[chunk - 1 - i]) < tolerance * peak {
                quiet += 1;
            } else {
                quiet = 0;
            }
        }
        n += chunk as i64;
    }
    xi
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With one bogie per row, the bogies' parts of a coil row sum to the row seen by the whole
    /// vehicle: flux and translation gradient (a common translation moves every bogie alike)
    /// to 1e-12 relative (round-off of a sum of a few terms; the part shifts y by exact
    /// values). A bogie's own row dominates the other's, which is 2 m away.
    #[test]
    fn bogie_parts_sum_to_the_row() {
        let text = include_str!("../../cases/two-row-vehicle-bogies.toml");
        let model =
            Maglev::from_case(&Case::from_toml_str(text, "two-row-vehicle-bogies").unwrap());
        assert_eq!(model.vehicle.n_bogies(), 2);
        let dofs = [Dof::X, Dof::Y, Dof::Z];
        for r in 0..2 {
            for xi in [-1.3, 0.0, 0.47] {
                let whole = model
                    .row(r)
                    .flux_at_offset(xi, 0.15, &dofs, JetOrder::Gradient);
                let parts: Vec<MutualJet> = (0..2)
                    .map(|g| {
                        model
                            .part(r, g)
                            .flux_at_offset(xi, 0.15, &dofs, JetOrder::Gradient)
                    })
                    .collect();
                let scale = whole.value.abs() + whole.grad.iter().map(|g| g.abs()).sum::<f64>();
                let sum = parts[0].value + parts[1].value;
                assert!(
                    (sum - whole.value).abs() <= 1e-12 * scale,
                    "row {r} at {xi}: flux"
                );
                for a in 0..3 {
                    let sum = parts[0].grad[a] + parts[1].grad[a];
                    assert!(
                        (sum - whole.grad[a]).abs() <= 1e-12 * scale,
                        "row {r} at {xi}: {a}"
                    );
                }
                assert!(parts[r].value.abs() > 100.0 * parts[1 - r].value.abs());
            }
        }
    }
}
