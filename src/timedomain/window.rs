//! The moving window of guideway circuits: its size, the factorised inductance matrix, the
//! stored magnetic energy and the energy that leaves with the rear coil (or unit).
//!
//! Size (the same rule as [`crate::stability::linear`]): with `x_edge` the influence half-length
//! of [`Maglev::influence_half_length`] (beyond it `Ψ² < tol · max Ψ²`, so a coil there neither
//! feels a voltage nor exerts a force above the relative size `tol`), the window reaches
//! `reach = ⌈x_edge / p⌉ + 1` coils ahead of the vehicle (a coil entering there with zero
//! current is correct to `tol`), and `reach + n_c` coils behind, `n_c` the number of neighbour
//! mutuals kept (`|L_m| ≥ coupling_tolerance · L_0`): a coil behind the influence region
//! acts on the forces only through the mutual inductances, so beyond `n_c` more coils it
//! leaves. The current it still carries is dissipated behind the vehicle; its stored energy at
//! exit is booked by [`Window::exit_energy`].
//!
//! The window matrix `L_w` (`L_jk = L_{|j-k|}`, symmetric positive definite, banded with
//! bandwidth `n_c`) is factorised once, `L_w = C Cᵀ`; the factor keeps the band, so a solve
//! costs `O(n n_c)`.
//!
//! On a coil network ([`Window::mesh`], [`crate::network`]) the window holds the `n_mesh` mesh
//! currents of each of `n_u` consecutive units (unit after unit, mesh after mesh), sized by the
//! same rule with the network's influence edge and its `n_c` coupled neighbour units (as
//! [`crate::stability::linear::LinearModel::network`]). `L_w` is the block-Toeplitz mesh
//! inductance ([`crate::network::unit::Unit::mesh_window_matrix`], bandwidth
//! `(n_c + 1) n_mesh − 1`), `R_w = diag(R_mesh, ...)`; the voltage is `−R_w i − φ̇`, the
//! dissipation `Σ_j i_jᵀ R_mesh i_j`, the stored energy `½ iᵀ L_w i`, and the energy leaving
//! with the rear unit `i_0ᵀ (½ L⁽⁰⁾ i_0 + Σ_m L⁽ᵐ⁾ i_m)`, the drop of the stored energy when
//! its currents are removed. The shift moves `n_mesh` currents.

use crate::effects::circuit;
use crate::model::Maglev;
use crate::network::steady::NetworkModel;
use faer::Mat;

/// Window of `n` consecutive circuits (coils, or the meshes of units), rear coil or unit
/// `j_rear` (world index) in the first period.
#[derive(Clone, Debug)]
pub struct Window {
    /// World index of the rear coil (unit) at `t = 0`.
    pub j_rear: i64,
    /// Number of circuits of a row (coils, or units times meshes).
    pub n: usize,
    /// Circuits per coil (unit): 1, or `n_mesh` on a network.
    pub per_unit: usize,
    /// Coil (unit) pitch (m).
    pub pitch: f64,
    /// Influence half-length used (m).
    pub x_edge: f64,
    /// The circuits' inductance and resistance.
    circuits: Circuits,
    /// Bandwidth of `L_w`.
    bandwidth: usize,
    /// Lower Cholesky factor, row-major `n × n` (only the band is non-zero).
    chol: Vec<f64>,
}

/// Inductance and resistance of the window circuits.
#[derive(Clone, Debug)]
enum Circuits {
    /// Coils of a row: `[L_0, L_1, ...]` (H) and `R` (Ω).
    Coils { mutuals: Vec<f64>, resistance: f64 },
    /// Meshes of units: the full `L_w` (H) and `R_mesh` (Ω).
    Meshes { l_w: Mat<f64>, r_mesh: Mat<f64> },
}

impl Window {
    /// The window for a run whose gap stays near `gap` (m), see the module docs.
    pub fn new(model: &Maglev, gap: f64) -> Window {
        let g = &model.guideway;
        let x_edge = model.influence_half_length(gap);
        let reach = (x_edge / g.pitch).ceil() as i64 + 1;
        let j_rear = -(reach + g.neighbour_mutuals.len() as i64);
        let n = (reach - j_rear + 1) as usize;
        let mut mutuals = vec![g.self_inductance];
        mutuals.extend(&g.neighbour_mutuals);
        let bandwidth = mutuals.len() - 1;
        let chol = banded_cholesky(
            |j, k| mutuals.get(j.abs_diff(k)).copied().unwrap_or(0.0),
            bandwidth,
            n,
        );
        Window {
            j_rear,
            n,
            per_unit: 1,
            pitch: g.pitch,
            x_edge,
            circuits: Circuits::Coils {
                mutuals,
                resistance: g.resistance,
            },
            bandwidth,
            chol,
        }
    }

    /// The window of mesh currents of the network `net` for a run whose pose stays near
    /// `pose` (its x ignored), module docs.
    pub fn mesh(net: &NetworkModel, pose: &crate::geometry::Pose) -> Window {
        let p = net.pitch();
        let x_edge = net.influence_half_length(pose);
        let reach = (x_edge / p).ceil() as i64 + 1;
        let j_rear = -(reach + net.unit.neighbours() as i64);
        let n_units = (reach - j_rear + 1) as usize;
        let q = net.unit.n_meshes();
        let l_w = net.unit.mesh_window_matrix(n_units);
        let n = n_units * q;
        let bandwidth = ((net.unit.neighbours() + 1) * q - 1).min(n - 1);
        let chol = banded_cholesky(|j, k| l_w[(j, k)], bandwidth, n);
        Window {
            j_rear,
            n,
            per_unit: q,
            pitch: p,
            x_edge,
            circuits: Circuits::Meshes {
                l_w,
                r_mesh: net.unit.mesh_resistance.clone(),
            },
            bandwidth,
            chol,
        }
    }

    /// Number of coils (units) of a row.
    pub fn units(&self) -> usize {
        self.n / self.per_unit
    }

    /// Bandwidth of the inductance matrix (number of neighbour mutuals; on a network
    /// `(n_c + 1) n_mesh − 1`).
    pub fn bandwidth(&self) -> usize {
        self.bandwidth
    }

    /// `L_jk` of window circuits `j`, `k` (H).
    pub fn coupling(&self, j: usize, k: usize) -> f64 {
        match &self.circuits {
            Circuits::Coils { mutuals, .. } => mutuals.get(j.abs_diff(k)).copied().unwrap_or(0.0),
            Circuits::Meshes { l_w, .. } => l_w[(j, k)],
        }
    }

    /// The right-hand side `−R_w i − Ψ̇` of `L_w di/dt` for the currents `i` and flux rates
    /// `dpsi` of all rows, into `out` ([`circuit::driving_voltage`] per coil; on a network
    /// `−R_mesh i_j − φ̇_j` per unit).
    pub fn driving_voltages(&self, i: &[f64], dpsi: &[f64], out: &mut [f64]) {
        match &self.circuits {
            Circuits::Coils { resistance, .. } => {
                for ((o, i), d) in out.iter_mut().zip(i).zip(dpsi) {
                    *o = circuit::driving_voltage(*resistance, *i, *d);
                }
            }
            Circuits::Meshes { r_mesh, .. } => {
                let q = self.per_unit;
                for (u, o) in out.chunks_exact_mut(q).enumerate() {
                    for (a, o) in o.iter_mut().enumerate() {
                        let ri: f64 = (0..q).map(|b| r_mesh[(a, b)] * i[u * q + b]).sum();
                        *o = -(ri + dpsi[u * q + a]);
                    }
                }
            }
        }
    }

    /// Power dissipated in the window circuits of all rows, `Σ R i²` (on a network
    /// `Σ_j i_jᵀ R_mesh i_j`) (W).
    pub fn resistive_power(&self, i: &[f64]) -> f64 {
        match &self.circuits {
            Circuits::Coils { resistance, .. } => {
                circuit::resistive_power(*resistance, i.iter().copied())
            }
            Circuits::Meshes { r_mesh, .. } => {
                let q = self.per_unit;
                i.chunks_exact(q)
                    .map(|c| {
                        (0..q)
                            .map(|a| c[a] * (0..q).map(|b| r_mesh[(a, b)] * c[b]).sum::<f64>())
                            .sum::<f64>()
                    })
                    .sum()
            }
        }
    }

    /// A representative circuit resistance (Ω): `R`, or the mean diagonal of `R_mesh`.
    pub fn resistance_scale(&self) -> f64 {
        match &self.circuits {
            Circuits::Coils { resistance, .. } => *resistance,
            Circuits::Meshes { r_mesh, .. } => crate::network::unit::mean_diagonal(r_mesh),
        }
    }

    /// Overwrite `b` with `L_w⁻¹ b`.
    #[track_caller]
    pub fn solve_in_place(&self, b: &mut [f64]) {
        assert_eq!(b.len(), self.n, "window solve: wrong length");
        let (n, bw, c) = (self.n, self.bandwidth, &self.chol);
        for i in 0..n {
            let mut s = b[i];
            for k in i.saturating_sub(bw)..i {
                s -= c[i * n + k] * b[k];
            }
            b[i] = s / c[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..(i + bw + 1).min(n) {
                s -= c[k * n + i] * b[k];
            }
            b[i] = s / c[i * n + i];
        }
    }

    /// Stored magnetic energy of the window currents `½ iᵀ L_w i` (J).
    pub fn stored_energy(&self, i: &[f64]) -> f64 {
        let mutuals = match &self.circuits {
            Circuits::Coils { mutuals, .. } => mutuals,
            Circuits::Meshes { l_w, .. } => {
                return 0.5
                    * (0..self.n)
                        .map(|j| i[j] * row_dot(l_w, j, i, 0..self.n))
                        .sum::<f64>()
            }
        };
        let mut e = 0.0;
        for j in 0..self.n {
            e += 0.5 * mutuals[0] * i[j] * i[j];
            for (m, lm) in mutuals.iter().enumerate().skip(1) {
                if j + m < self.n {
                    e += lm * i[j] * i[j + m];
                }
            }
        }
        e
    }

    /// Energy that leaves with the rear coil: `½ L_0 i_0² + i_0 Σ_m L_m i_m`, the drop of
    /// [`Self::stored_energy`] when coil 0 is removed (J); on a network the rear unit's
    /// `i_0ᵀ (½ L⁽⁰⁾ i_0 + Σ_m L⁽ᵐ⁾ i_m)`.
    pub fn exit_energy(&self, i: &[f64]) -> f64 {
        let mutuals = match &self.circuits {
            Circuits::Coils { mutuals, .. } => mutuals,
            Circuits::Meshes { l_w, .. } => {
                let q = self.per_unit;
                return (0..q)
                    .map(|a| {
                        i[a] * (0.5 * row_dot(l_w, a, i, 0..q) + row_dot(l_w, a, i, q..self.n))
                    })
                    .sum();
            }
        };
        let cross: f64 = mutuals
            .iter()
            .enumerate()
            .skip(1)
            .filter(|(m, _)| *m < self.n)
            .map(|(m, lm)| lm * i[m])
            .sum();
        i[0] * (0.5 * mutuals[0] * i[0] + cross)
    }

    /// [`Self::stored_energy`] summed over the rows of `i` (row after row, `n` coils each).
    pub fn stored_energy_rows(&self, i: &[f64]) -> f64 {
        i.chunks_exact(self.n).map(|c| self.stored_energy(c)).sum()
    }

    /// [`Self::exit_energy`] summed over the rows of `i`.
    pub fn exit_energy_rows(&self, i: &[f64]) -> f64 {
        i.chunks_exact(self.n).map(|c| self.exit_energy(c)).sum()
    }

    /// [`Self::shift`] applied to every row of `i` (on a network: the rear unit's `n_mesh`
    /// currents leave, zeros enter in front).
    pub fn shift_rows(&self, i: &mut [f64]) {
        let q = self.per_unit;
        for row in i.chunks_exact_mut(self.n) {
            row.rotate_left(q);
            let n = row.len();
            row[n - q..].iter_mut().for_each(|c| *c = 0.0);
        }
    }

    /// Move the window one coil forward: the rear coil leaves, a coil with zero current enters
    /// in front.
    pub fn shift(i: &mut [f64]) {
        i.rotate_left(1);
        if let Some(last) = i.last_mut() {
            *last = 0.0;
        }
    }
}

/// `Σ_{b ∈ cols} L[a, b] i_b`.
fn row_dot(l: &Mat<f64>, a: usize, i: &[f64], cols: std::ops::Range<usize>) -> f64 {
    cols.map(|b| l[(a, b)] * i[b]).sum()
}

/// Cholesky factor of the symmetric `n × n` matrix `a(j, k)` of bandwidth `bw` (zero beyond
/// it), exploiting the band. A non-positive pivot (not an inductance matrix) gives `NaN`s.
fn banded_cholesky(a: impl Fn(usize, usize) -> f64, bw: usize, n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * n];
    for i in 0..n {
        for j in i.saturating_sub(bw)..=i {
            let mut s = a(i, j);
            for k in i.saturating_sub(bw).max(j.saturating_sub(bw))..j {
                s -= c[i * n + k] * c[j * n + k];
            }
            c[i * n + j] = if i == j { s.sqrt() } else { s / c[j * n + j] };
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    #[test]
    fn cholesky_solve_inverts_the_window_matrix() {
        let model = Maglev::from_case(&Case::default_case());
        let w = Window::new(&model, 0.15);
        let lmat = model.guideway.window_matrix(w.n);
        let x: Vec<f64> = (0..w.n).map(|k| (k as f64 * 0.7).sin()).collect();
        let mut b: Vec<f64> = (0..w.n)
            .map(|r| (0..w.n).map(|c| lmat[(r, c)] * x[c]).sum())
            .collect();
        w.solve_in_place(&mut b);
        // Condition number of L_w is ~1.5 (diagonally dominant): round-off level.
        for (a, e) in b.iter().zip(&x) {
            assert!((a - e).abs() < 1e-12, "{a} {e}");
        }
        // Exit energy equals the drop of the stored energy when coil 0 is removed.
        let before = w.stored_energy(&x);
        let mut after = x.clone();
        after[0] = 0.0;
        let drop = before - w.stored_energy(&after);
        assert!((drop - w.exit_energy(&x)).abs() < 1e-14 * before.abs());
    }
}
