//! The moving window of guideway coils: its size, the factorised inductance matrix, the stored
//! magnetic energy and the energy that leaves with the rear coil.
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

use crate::model::Maglev;

/// Window of `n` consecutive coils, rear coil `j_rear` (world index) in the first period.
#[derive(Clone, Debug)]
pub struct Window {
    /// World index of the rear coil at `t = 0`.
    pub j_rear: i64,
    /// Number of coils.
    pub n: usize,
    /// Influence half-length used (m).
    pub x_edge: f64,
    /// `[L_0, L_1, ...]` (H).
    mutuals: Vec<f64>,
    /// Lower Cholesky factor, row-major `n × n` (only the band is non-zero).
    chol: Vec<f64>,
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
        let chol = banded_cholesky(&mutuals, n);
        Window {
            j_rear,
            n,
            x_edge,
            mutuals,
            chol,
        }
    }

    /// Bandwidth of the inductance matrix (number of neighbour mutuals).
    pub fn bandwidth(&self) -> usize {
        self.mutuals.len() - 1
    }

    /// `L_jk` of window coils `j`, `k` (H).
    pub fn coupling(&self, j: usize, k: usize) -> f64 {
        self.mutuals.get(j.abs_diff(k)).copied().unwrap_or(0.0)
    }

    /// Overwrite `b` with `L_w⁻¹ b`.
    #[track_caller]
    pub fn solve_in_place(&self, b: &mut [f64]) {
        assert_eq!(b.len(), self.n, "window solve: wrong length");
        let (n, bw, c) = (self.n, self.bandwidth(), &self.chol);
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
        let mut e = 0.0;
        for j in 0..self.n {
            e += 0.5 * self.mutuals[0] * i[j] * i[j];
            for (m, lm) in self.mutuals.iter().enumerate().skip(1) {
                if j + m < self.n {
                    e += lm * i[j] * i[j + m];
                }
            }
        }
        e
    }

    /// Energy that leaves with the rear coil: `½ L_0 i_0² + i_0 Σ_m L_m i_m`, the drop of
    /// [`Self::stored_energy`] when coil 0 is removed (J).
    pub fn exit_energy(&self, i: &[f64]) -> f64 {
        let cross: f64 = self
            .mutuals
            .iter()
            .enumerate()
            .skip(1)
            .filter(|(m, _)| *m < self.n)
            .map(|(m, lm)| lm * i[m])
            .sum();
        i[0] * (0.5 * self.mutuals[0] * i[0] + cross)
    }

    /// [`Self::stored_energy`] summed over the rows of `i` (row after row, `n` coils each).
    pub fn stored_energy_rows(&self, i: &[f64]) -> f64 {
        i.chunks_exact(self.n).map(|c| self.stored_energy(c)).sum()
    }

    /// [`Self::exit_energy`] summed over the rows of `i`.
    pub fn exit_energy_rows(&self, i: &[f64]) -> f64 {
        i.chunks_exact(self.n).map(|c| self.exit_energy(c)).sum()
    }

    /// [`Self::shift`] applied to every row of `i`.
    pub fn shift_rows(&self, i: &mut [f64]) {
        i.chunks_exact_mut(self.n).for_each(Window::shift);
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

/// Cholesky factor of the symmetric Toeplitz matrix `L_jk = l[|j-k|]` (zero beyond `l`),
/// exploiting the band. A non-positive pivot (not an inductance matrix) gives `NaN`s.
fn banded_cholesky(l: &[f64], n: usize) -> Vec<f64> {
    let bw = l.len() - 1;
    let a = |j: usize, k: usize| l.get(j.abs_diff(k)).copied().unwrap_or(0.0);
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
