//! The Cholesky congruence of two symmetric matrices: with `A = G Gᵀ` (positive definite,
//! `G` lower triangular), `S = G⁻¹ B G⁻ᵀ` is symmetric and its eigenvalues are those of
//! `A⁻¹ B` (the free-decay time constants of a unit, `A = R_mesh`, `B = L_mesh⁽⁰⁾`; the
//! modal circuits of a window, `A = L_w`, `B = R_w`, [`crate::stability::mesh_window`]).
//! `S` is formed as `G⁻¹ B G⁻ᵀ` and symmetrised (`½ (S + Sᵀ)`) against round-off before a
//! symmetric eigensolver.

use faer::{Mat, Side};

/// `G⁻¹` for the Cholesky factor `a = G Gᵀ` of a symmetric positive definite `a` (lower
/// triangular); `None` when `a` is not positive definite or has a non-finite entry.
pub fn inverse_cholesky_factor(a: &Mat<f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    if (0..n).any(|i| (0..a.ncols()).any(|j| !a[(i, j)].is_finite())) {
        return None;
    }
    let chol = a.llt(Side::Lower).ok()?;
    let mut g_inv = Mat::identity(n, n);
    chol.L().solve_lower_triangular_in_place(&mut g_inv);
    Some(g_inv)
}

/// `½ (s + sᵀ)`: the symmetric part of a square matrix (removes the round-off asymmetry of a
/// congruence before a symmetric eigensolver).
pub fn symmetric_part(s: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(s.nrows(), s.ncols(), |i, j| 0.5 * (s[(i, j)] + s[(j, i)]))
}

/// The mean of the diagonal of a square matrix.
pub fn mean_diagonal(m: &Mat<f64>) -> f64 {
    let n = m.nrows();
    (0..n).map(|i| m[(i, i)]).sum::<f64>() / n as f64
}
