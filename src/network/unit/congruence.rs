//! The Cholesky congruence of two symmetric matrices: with `A = G Gᵀ` (positive definite,
//! `G` lower triangular), `S = G⁻¹ B G⁻ᵀ` is symmetric and its eigenvalues are those of
//! `A⁻¹ B` (the free-decay time constants of a unit, `A = R_mesh`, `B = L_mesh⁽⁰⁾`; the
//! modal circuits of a window, `A = L_w`, `B = R_w`, [`crate::stability::mesh_window`]).
//! `S` is formed as `G⁻¹ B G⁻ᵀ` and symmetrised (`½ (S + Sᵀ)`) against round-off before a
//! symmetric eigensolver.
//!
//! Modal circuit coordinates ([`congruent_modes`]): with `L_w` symmetric positive definite and
//! `R_w` symmetric, one congruence diagonalises both, `Vᵀ L_w V = ℓ₀ I`,
//! `Vᵀ R_w V = ℓ₀ diag(ρ)` (`L_w = G Gᵀ`, `G⁻¹ R_w G⁻ᵀ = U diag(ρ) Uᵀ`, `V = √ℓ₀ G⁻ᵀ U`, `ℓ₀`
//! the mean diagonal of `L_w` so that `V` is of order one); `δi = V z`,
//! `z = V⁻¹ δi = Vᵀ L_w δi / ℓ₀`, and the modal currents decay independently at `−ρ_m`. Used by
//! the Floquet route's window ([`crate::stability::mesh_window`]) and the network's window
//! steady state ([`crate::network::steady::window`]).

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

/// The modal decomposition of the window circuits used by the Floquet modal system:
/// `δi = V z`, `ℓ_m z_m' = −r_m z_m + (Vᵀ f)_m` for the forcing `f` of `L_w δi' = −R_w δi + f`.
#[derive(Clone, Debug)]
pub struct ModalCircuits {
    /// `V` (column `m` the `m`-th mode).
    pub v: Mat<f64>,
    /// `V⁻¹`; `None` when `V` is orthogonal (`V⁻¹ = Vᵀ`, the coil rows).
    pub v_inv: Option<Mat<f64>>,
    /// `ℓ_m` (H).
    pub ell: Vec<f64>,
    /// Decay rates `−r_m / ℓ_m` (1/s).
    pub decay: Vec<f64>,
}

impl ModalCircuits {
    /// `n` modes of `NaN`s: the outcome of a window matrix that cannot be decomposed.
    pub fn nan(n: usize) -> ModalCircuits {
        ModalCircuits {
            v: Mat::from_fn(n, n, |_, _| f64::NAN),
            v_inv: Some(Mat::from_fn(n, n, |_, _| f64::NAN)),
            ell: vec![f64::NAN; n],
            decay: vec![f64::NAN; n],
        }
    }
}

/// [`ModalCircuits`] of `L_w` and `R_w` by the congruence of the module docs (faer's Cholesky
/// and self-adjoint eigensolver: modes in ascending `ρ`); `None` when `L_w` is not positive
/// definite or the eigensolver fails.
pub fn congruent_modes(l_w: &Mat<f64>, r_w: &Mat<f64>) -> Option<ModalCircuits> {
    let n = l_w.nrows();
    let ell0 = mean_diagonal(l_w);
    let g_inv = inverse_cholesky_factor(l_w)?;
    let s = symmetric_part(&(&g_inv * r_w * g_inv.transpose()));
    let eig = s.self_adjoint_eigen(Side::Lower).ok()?;
    let gu = g_inv.transpose() * eig.U();
    let v = Mat::from_fn(n, n, |i, j| gu[(i, j)] * ell0.sqrt());
    let vl = v.transpose() * l_w;
    let v_inv = Mat::from_fn(n, n, |i, j| vl[(i, j)] / ell0);
    let rho = eig.S().column_vector();
    Some(ModalCircuits {
        v,
        v_inv: Some(v_inv),
        ell: vec![ell0; n],
        decay: (0..n).map(|m| -rho[m]).collect(),
    })
}
