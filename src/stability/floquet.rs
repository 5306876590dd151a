//! Floquet route: monodromy of the linearised window system over one coil period, followed by
//! the coil shift, and its eigenvalues.
//!
//! `M = S Φ(T)` with `Φ' = A(t) Φ`, `Φ(0) = I` ([`crate::periodic::monodromy`]); the multipliers
//! `μ` of `M` give the exponents `λ = ln μ / T`, the branch of `Im λ` chosen from the harmonics
//! of each mode's eigensolution over one period ([`eigen_trajectories`],
//! [`crate::periodic::branch_from_harmonics`]). The state is scaled before integration so that the error control treats all
//! entries alike: currents by the current induced per millimetre of gap change, displacements
//! by 1 mm, velocities by 1 mm times the reference frequency. Scaling is a similarity
//! transform: the multipliers do not change.
//!
//! Cost. The coil block `-R L_w^{-1}` of `A` is constant and symmetric-definite: with
//! `L_w = V diag(ℓ) Vᵀ` (orthogonal `V`) the coil currents in modal coordinates `Vᵀ δi` decay
//! independently (`-R / ℓ_m`) and `A` is diagonal but for the `2 n_f` mechanical rows and
//! columns, so `A Φ` costs `O(n²)` instead of the `O(n³)` of a dense product; the step's
//! modal coefficients `Vᵀ C`, `Vᵀ B`, `Vᵀ E` and the coil and `q''` rows over all columns are
//! matrix products ([`faer::linalg::matmul::matmul`], vectorised: `Modal::rhs` went from 45 %
//! to ~12 % of a two-row point, ζ within 4e-14 of the loops it replaced). The flux jets of
//! `A(t)` are interpolated from a table on the steady pulse's grid
//! ([`LinearModel::coil_terms`]) instead of evaluated at every stage of every step. The
//! dense route with direct jets ([`monodromy_matrix_dense`]) is kept as the reference: the
//! two agree to ~1e-12 in ζ (measured at 5-60 m/s, see benches/README.md).

use super::linear::{CoilTerms, LinearModel};
use super::modes::{match_dofs, mode_from_branch, Match, Mode};
use super::StabilityError;
use crate::geometry::Dof;
use crate::ode::simd::vectorised;
use crate::ode::{integrate, OdeSystem, Options};
use crate::periodic::{
    branch_from_harmonics, floquet_exponent, monodromy, periodic_part_harmonics, BranchRule,
    Multiplier, PeriodicError, PeriodicSystem,
};
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatMut, MatRef, Par};

/// Relative and absolute tolerance of the monodromy integration (scaled state). 1e-10 moves ζ
/// by < 2e-11 from 1e-11 or 1e-12 (measured at 5, 25, 60 m/s) with 20 % fewer steps.
pub const MONODROMY_TOL: f64 = 1e-10;

/// The monodromy's first step is `T / MONODROMY_FIRST_STEPS`: its accepted steps are
/// `T/13`-`T/24` at 5-60 m/s (heave and the two-row vehicle), so the first attempt is accepted,
/// where `HINIT`'s guess (`T/2.3` at 25 m/s) cost three rejections.
pub const MONODROMY_FIRST_STEPS: f64 = 16.0;

/// DOP853's options for the modal system over one period `period` at tolerance `tol`: the
/// step memory ([`Options::step_memory`]: the error constant oscillates with the coil
/// passages; 25-50 % rejected attempts without it, none to one with it) and the first step
/// [`MONODROMY_FIRST_STEPS`]. Heave, 25 m/s: 169 right-hand sides instead of 247; ζ within
/// 1.2e-10 of the plain controller over 3-60 m/s, both within 1.2e-10 of tolerance 1e-13.
fn modal_options(tol: f64, period: f64) -> Options {
    Options {
        rtol: tol,
        atol: tol,
        step_memory: true,
        h_init: period / MONODROMY_FIRST_STEPS,
        ..Options::default()
    }
}

/// The linear model in scaled variables `x = D^{-1} y`, as a [`PeriodicSystem`].
struct Scaled<'a, 'b> {
    lin: &'b LinearModel<'a>,
    scale: Vec<f64>,
    buf: Vec<f64>,
}

impl PeriodicSystem for Scaled<'_, '_> {
    fn dim(&self) -> usize {
        self.lin.dim()
    }
    fn period(&self) -> f64 {
        self.lin.period
    }
    fn matrix(&mut self, t: f64, a: &mut [f64]) {
        let n = self.lin.dim();
        self.lin.fill_matrix(t, &mut self.buf);
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = self.buf[i * n + j] * self.scale[j] / self.scale[i];
            }
        }
    }
}

/// Scale of each state component (A, m, m/s), see the module docs.
pub fn state_scale(lin: &LinearModel, omega_ref: f64) -> Vec<f64> {
    let dq = 1e-3;
    let peak = lin.peak_current();
    let di = (peak * dq / lin.gap).max(f64::MIN_POSITIVE);
    let nf = lin.layout.nf();
    let mut s = vec![di; lin.n_coils()];
    s.extend(std::iter::repeat_n(dq, nf));
    s.extend(std::iter::repeat_n(dq * omega_ref.max(1.0), nf));
    // Controller states (the integral of the speed error, m).
    s.extend(std::iter::repeat_n(dq, lin.layout.controllers));
    s
}

/// Result of the Floquet route at one speed.
#[derive(Clone, Debug)]
pub struct FloquetModes {
    /// One mode per free degree of freedom.
    pub modes: Vec<Mode>,
    /// Dimension of the monodromy matrix.
    pub dim: usize,
    /// Determinant check: `ln|det Φ(T)|` against `∫ tr A dt` (Liouville), their difference.
    pub liouville_residual: f64,
}

/// Monodromy (physical variables) of `lin`, including the coil shift, and `Φ(T)`.
///
/// Integrated in modal coil coordinates (module docs): `Φ(T) = P Φ_w(T) Pᵀ`,
/// `P = diag(V, I)`.
pub fn monodromy_matrix(
    lin: &LinearModel,
    omega_ref: f64,
    tol: f64,
) -> Result<(Mat<f64>, Mat<f64>), StabilityError> {
    let n = lin.dim();
    let nc = lin.n_coils();
    let scale = state_scale(lin, omega_ref);
    let mut sys = Modal::new(lin, &scale);
    let opts = modal_options(tol, lin.period);
    let mut w = vec![0.0; n * n];
    for i in 0..n {
        w[i * n + i] = 1.0;
    }
    integrate(&mut sys, 0.0, &mut w, lin.period, &opts, &[], |_, _| {})
        .map_err(|e| StabilityError::Periodic(PeriodicError::from(e)))?;
    // Back to physical variables: unscale, then Φ = P Φ_w Pᵀ; then apply the shift.
    let phi_w = Mat::from_fn(n, n, |i, j| w[j * n + i] * scale[i] / scale[j]);
    let (v, _) = lin.window_modes();
    let p = coil_block(v, n, nc);
    let phi = match lin.window_modes_inverse() {
        None => &p * &phi_w * p.transpose(),
        Some(v_inv) => &p * &phi_w * coil_block(v_inv, n, nc),
    };
    let m = lin.shift_map() * &phi;
    Ok((m, phi))
}

/// `diag(V, I)` (`n x n`) with the coil block `V` (`nc x nc`) of the modal circuit coordinates.
fn coil_block(v: &Mat<f64>, n: usize, nc: usize) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| {
        if i < nc && j < nc {
            v[(i, j)]
        } else if i == j {
            1.0
        } else {
            0.0
        }
    })
}

/// As [`monodromy_matrix`] by the dense route: `A(t)` assembled from directly evaluated flux
/// jets ([`LinearModel::fill_matrix`]) and multiplied as a dense matrix, in physical
/// coordinates. About 30 times slower; kept as the reference of the modal route.
pub fn monodromy_matrix_dense(
    lin: &LinearModel,
    omega_ref: f64,
    tol: f64,
) -> Result<(Mat<f64>, Mat<f64>), StabilityError> {
    let n = lin.dim();
    let scale = state_scale(lin, omega_ref);
    let mut sys = Scaled {
        lin,
        scale: scale.clone(),
        buf: vec![0.0; n * n],
    };
    let opts = Options {
        rtol: tol,
        atol: tol,
        ..Options::default()
    };
    let phi_scaled = monodromy(&mut sys, &opts, None)?;
    // Back to physical variables: Φ = D Φ_s D^{-1}; then apply the shift.
    let phi = Mat::from_fn(n, n, |i, j| phi_scaled[(i, j)] * scale[i] / scale[j]);
    let m = lin.shift_map() * &phi;
    Ok((m, phi))
}

/// The scaled variational equation in modal coil coordinates, `W' = A_w(t) W` for the
/// `n x n` matrix `W` (column-major, one state vector for DOP853).
struct Modal<'a, 'b> {
    lin: &'b LinearModel<'a>,
    /// Number of state vectors integrated side by side (`n` for the monodromy).
    cols: usize,
    /// `-R / ℓ_m` ([`crate::effects::circuit::modal_decay`]).
    decay: Vec<f64>,
    /// `1 / ℓ_m`.
    inv_ell: Vec<f64>,
    /// Scales of the coil, displacement and velocity components.
    sc: f64,
    sq: Vec<f64>,
    sv: Vec<f64>,
    /// `M^{-1} D` of the mechanical effects, scaled (row a, column b; constant).
    dv: Vec<f64>,
    /// `M^{-1} H` (row a, controller state c) and `G` (row c, column b), scaled; constant.
    hs: Vec<f64>,
    gs: Vec<f64>,
    terms: CoilTerms,
    /// `[C | B | E]` of the current step (`n x 3 n_f`, scratch).
    cbe: Mat<f64>,
    /// `Vᵀ [C | B | E]` of the current step (`n x 3 n_f`, scratch), formed block by block of
    /// `V` (block diagonal by coil row).
    vcbe: Mat<f64>,
    /// Coil rows of the current step: coil mode `m` from `q_b` (columns `0..n_f`) and `q'_b`
    /// (`n_f..2 n_f`), scaled.
    from: Mat<f64>,
    /// The `q''` rows of the current step over the whole state (`n_f x dim`): from the coil
    /// modes `M^{-1} Bᵀ V`, then `M^{-1} K`, `M^{-1} D`, `M^{-1} H`, scaled.
    accel: Mat<f64>,
    /// `G` (row c, column b), scaled, as a matrix.
    gm: Mat<f64>,
}

impl<'a, 'b> Modal<'a, 'b> {
    fn new(lin: &'b LinearModel<'a>, scale: &[f64]) -> Modal<'a, 'b> {
        let (n, nf) = (lin.n_coils(), lin.layout.nf());
        let (_, ell) = lin.window_modes();
        let (sq, sv) = (
            scale[n..n + nf].to_vec(),
            scale[n + nf..n + 2 * nf].to_vec(),
        );
        let minv = &lin.mechanics.mass_inv;
        let d = &lin.mechanical_damping;
        let dv = (0..nf * nf)
            .map(|i| {
                let (a, b) = (i / nf, i % nf);
                let md: f64 = (0..nf).map(|c| minv[(a, c)] * d[(c, b)]).sum();
                md * sv[b] / sv[a]
            })
            .collect();
        let nc = lin.layout.controllers;
        let ss = &scale[n + 2 * nf..];
        let (h, g) = &lin.controller;
        let hs = (0..nf * nc)
            .map(|i| {
                let (a, c) = (i / nc, i % nc);
                let mh: f64 = (0..nf).map(|b| minv[(a, b)] * h[(b, c)]).sum();
                mh * ss[c] / sv[a]
            })
            .collect();
        let gs = (0..nc * nf)
            .map(|i| {
                let (c, b) = (i / nf, i % nf);
                g[(c, b)] * sv[b] / ss[c]
            })
            .collect();
        let mut modal = Modal {
            lin,
            hs,
            gs,
            cols: lin.dim(),
            decay: lin.window_decay().to_vec(),
            inv_ell: ell.iter().map(|l| 1.0 / l).collect(),
            sc: scale[0],
            sq,
            sv,
            dv,
            terms: CoilTerms::zeros(n, nf),
            cbe: Mat::zeros(n, 3 * nf),
            vcbe: Mat::zeros(n, 3 * nf),
            from: Mat::zeros(n, 2 * nf),
            accel: Mat::zeros(nf, lin.dim()),
            gm: Mat::zeros(nc, nf),
        };
        modal.constant_blocks();
        modal
    }

    /// The constant parts: `M^{-1} D`, `M^{-1} H` in the `q''` rows, `G` in the controller rows.
    fn constant_blocks(&mut self) {
        let (n, nf, nc) = (
            self.lin.n_coils(),
            self.lin.layout.nf(),
            self.lin.layout.controllers,
        );
        for a in 0..nf {
            for b in 0..nf {
                self.accel[(a, n + nf + b)] = self.dv[a * nf + b];
            }
            for c in 0..nc {
                self.accel[(a, n + 2 * nf + c)] = self.hs[a * nc + c];
            }
        }
        for c in 0..nc {
            for b in 0..nf {
                self.gm[(c, b)] = self.gs[c * nf + b];
            }
        }
    }

    /// The coefficients of the step at `t`: the coil terms in modal coordinates (`Vᵀ C`,
    /// `Vᵀ B`, `Vᵀ E`), scaled, into `from` and the `q''` rows of `accel`.
    fn step_coefficients(&mut self, t: f64) {
        let (n, nf) = (self.lin.n_coils(), self.lin.layout.nf());
        self.lin.coil_terms(t, &mut self.terms);
        let (v, _) = self.lin.window_modes();
        for (o, src) in [&self.terms.c, &self.terms.b, &self.terms.e]
            .into_iter()
            .enumerate()
        {
            self.cbe.subcols_mut(o * nf, nf).copy_from(src);
        }
        // `V` is block diagonal by coil row (one block on a network).
        let np = self.lin.n_per_row;
        for r in 0..n / np {
            let block = v.submatrix(r * np, r * np, np, np);
            matmul(
                self.vcbe.subrows_mut(r * np, np),
                Accum::Replace,
                block.transpose(),
                self.cbe.subrows(r * np, np),
                1.0,
                Par::Seq,
            );
        }
        let (vc, vb, ve) = (
            self.vcbe.subcols(0, nf),
            self.vcbe.subcols(nf, nf),
            self.vcbe.subcols(2 * nf, nf),
        );
        let minv = &self.lin.mechanics.mass_inv;
        // Column by column (contiguous in `from`).
        for a in 0..nf {
            for m in 0..n {
                let g = self.inv_ell[m] / self.sc;
                self.from[(m, a)] = -vc[(m, a)] * g * self.sq[a];
            }
            for m in 0..n {
                let g = self.inv_ell[m] / self.sc;
                self.from[(m, nf + a)] = -ve[(m, a)] * g * self.sv[a];
            }
        }
        for a in 0..nf {
            let f = self.sc / self.sv[a];
            for m in 0..n {
                let acc: f64 = (0..nf).map(|c| minv[(a, c)] * vb[(m, c)]).sum();
                self.accel[(a, m)] = acc * f;
            }
            // M^{-1} K, scaled.
            for bb in 0..nf {
                let mk: f64 = (0..nf).map(|c| minv[(a, c)] * self.terms.k[(c, bb)]).sum();
                self.accel[(a, n + bb)] = mk * self.sq[bb] / self.sv[a];
            }
        }
    }
}

impl OdeSystem for Modal<'_, '_> {
    fn dim(&self) -> usize {
        self.lin.dim() * self.cols
    }

    /// `W' = A_w W` for all columns at once: the coil rows `decay ⊙ W_c + from [W_q; W_q']`
    /// ([`coil_rows`]), `q' = q'`, the `q''` rows `accel W` and the controller rows `G W_q'`.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let (n, nf, dim) = (self.lin.n_coils(), self.lin.layout.nf(), self.lin.dim());
        self.step_coefficients(t);
        for (yj, dj) in y.chunks_exact(dim).zip(dydt.chunks_exact_mut(dim)) {
            let (yc, mech) = yj.split_at(n);
            let (dc, dq) = dj.split_at_mut(n);
            coil_rows(dc, yc, &self.decay, &self.from, &mech[..2 * nf]);
            for a in 0..nf {
                dq[a] = mech[nf + a] * self.sv[a] / self.sq[a];
            }
        }
        let cols = y.len() / dim;
        let y = MatRef::from_column_major_slice(y, dim, cols);
        let dy = MatMut::from_column_major_slice_mut(dydt, dim, cols);
        let (_, rest) = dy.split_at_row_mut(n + nf);
        let (dv, ds) = rest.split_at_row_mut(nf);
        matmul(dv, Accum::Replace, self.accel.as_ref(), y, 1.0, Par::Seq);
        if self.lin.layout.controllers > 0 {
            let rates = y.subrows(n + nf, nf);
            matmul(ds, Accum::Replace, self.gm.as_ref(), rates, 1.0, Par::Seq);
        }
    }
}

vectorised! {
    /// The coil rows of one column of `W' = A_w W`: `dc = decay ⊙ w_c + Σ_p from[:, p] w_p`
    /// over the mechanical components `w_p` = `mech` (`q`, then `q'`), element-wise over the
    /// coils (dispatched to the widest vector unit, [`crate::ode::simd`]).
    fn coil_rows / coil_rows_portable(
        dc: &mut [f64],
        yc: &[f64],
        decay: &[f64],
        from: &Mat<f64>,
        mech: &[f64],
    ) {
        for ((d, y), r) in dc.iter_mut().zip(yc).zip(decay) {
            *d = r * y;
        }
        for (p, w) in mech.iter().enumerate() {
            for (d, f) in dc.iter_mut().zip(from.col_as_slice(p)) {
                *d += f * w;
            }
        }
    }
}

/// Samples per period of the eigensolutions whose harmonics choose the branch of `Im λ`.
pub const BRANCH_SAMPLES: usize = 32;
/// Harmonics `|k| <= BRANCH_HARMONICS` of the periodic part compared for the branch
/// (`2 K < N`; the periodic part of a displacement is smooth and its harmonics fall off fast).
pub const BRANCH_HARMONICS: usize = 8;

/// Floquet modes of the linear model; `omega_ref` (rad/s) is the quasi-static heave frequency
/// used for the mode-energy weights and as the potential-energy weight of the harmonics.
///
/// Each dof's matched eigenvector ([`match_dofs`]) is integrated over one period
/// ([`eigen_trajectories`]); the harmonics of its displacement's periodic part choose the
/// branch of `Im λ` ([`branch_from_harmonics`]).
pub fn floquet_modes(
    lin: &LinearModel,
    omega_ref: f64,
    tol: f64,
) -> Result<FloquetModes, StabilityError> {
    floquet_modes_with(lin, omega_ref, tol, BranchSearch::WhereNeeded)
}

/// Tolerance of the eigenfunctions' integration for the branch (the monodromy's when that is
/// looser): they only choose the integer branch `k` of `Im λ` by the energies of their
/// harmonics, which a 1e-8 relative error cannot reorder unless two harmonics tie to 1e-8, an
/// ambiguous branch either way ([`crate::periodic::BRANCH_AMBIGUITY`]). Against
/// [`MONODROMY_TOL`]: 2.4x fewer steps (`(1e2)^(1/8)`), ~4 % of a two-row point; every mode's
/// ζ, `Im λ` and ambiguity the same on the default case at 1.5-7 m/s, the two-row vehicle at
/// 8-60 m/s, its bogie variant and the pitch bogie case (also at 1e-7), test
/// `tests::branch_tolerance_keeps_the_branches`.
pub const BRANCH_TOL: f64 = 1e-8;

/// When [`floquet_modes_with`] integrates a mode's eigenfunction for its branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BranchSearch {
    /// Every mode (the reference).
    Always,
    /// Not for a heave mode whose branch is obvious: a complex multiplier whose principal
    /// exponent and quasi-static frequency both lie within [`OBVIOUS_BRANCH`]` Ω` of zero.
    WhereNeeded,
}

/// See [`BranchSearch::WhereNeeded`]. The other copies `|Im λ₀ ± jΩ|` are then at least
/// `0.8 Ω`, four times the quasi-static frequency, while the dynamic heave frequency exceeds
/// the quasi-static one by at most 1.8x (measured: 1.74x at 2.3 m/s, less at higher speed);
/// `tests/low_speed.rs` checks that both settings give the same modes over 2-60 m/s.
pub const OBVIOUS_BRANCH: f64 = 0.2;

/// The principal branch taken without harmonics (an obvious heave branch).
fn principal_branch(lambda0: c64) -> crate::periodic::Branch {
    crate::periodic::Branch {
        lambda: lambda0,
        harmonic: 0,
        runner_up_ratio: 0.0,
        runner_up_harmonic: 0,
        parametric: false,
    }
}

/// As [`floquet_modes`], choosing which modes' eigenfunctions are integrated.
pub fn floquet_modes_with(
    lin: &LinearModel,
    omega_ref: f64,
    tol: f64,
    search: BranchSearch,
) -> Result<FloquetModes, StabilityError> {
    floquet_modes_at(lin, omega_ref, (tol, tol.max(BRANCH_TOL)), search)
}

/// As [`floquet_modes_with`] with the tolerances `(monodromy, eigenfunctions)`.
fn floquet_modes_at(
    lin: &LinearModel,
    omega_ref: f64,
    (tol, branch_tol): (f64, f64),
    search: BranchSearch,
) -> Result<FloquetModes, StabilityError> {
    let (m, phi) = monodromy_matrix(lin, omega_ref, tol)?;
    let n = lin.dim();
    let liouville_residual = liouville(lin, &phi);
    let evd = m.eigen().map_err(|_| StabilityError::Eigen { dim: n })?;
    let mu: Vec<_> = (0..n).map(|k| evd.S().column_vector()[k]).collect();
    let u = evd.U();
    let matches = match_dofs(lin, &mu, u, omega_ref)?;
    let omega = std::f64::consts::TAU / lin.period;
    let principal = |m: &Match| floquet_exponent(mu[m.eig], lin.period, BranchRule::Principal);
    // Which modes need their eigenfunction (module docs of `floquet_modes`).
    let mut needs = Vec::with_capacity(matches.len());
    for (a, m) in matches.iter().enumerate() {
        let obvious = lin.layout.bogie_dof(a) == Some(Dof::Z)
            && Multiplier::of(mu[m.eig]) == Multiplier::Complex
            && principal(m)?.im.abs() <= OBVIOUS_BRANCH * omega
            && omega_ref <= OBVIOUS_BRANCH * omega;
        needs.push(search == BranchSearch::Always || !obvious);
    }
    let vectors: Vec<Vec<c64>> = matches
        .iter()
        .zip(&needs)
        .filter(|(_, need)| **need)
        .map(|(m, _)| (0..n).map(|i| u[(i, m.eig)]).collect())
        .collect();
    let mut samples = if vectors.is_empty() {
        Vec::new()
    } else {
        eigen_trajectories(lin, omega_ref, branch_tol, &vectors, BRANCH_SAMPLES)?
    }
    .into_iter();
    let modes = matches
        .iter()
        .zip(&needs)
        .enumerate()
        .map(|(a, (m, need))| {
            let lambda0 = principal(m)?;
            let kind = Multiplier::of(mu[m.eig]);
            // `samples` holds the needed modes' trajectories, in order.
            let branch = match need.then(|| samples.next()).flatten() {
                Some(x) => {
                    let c = periodic_part_harmonics(lambda0, lin.period, &x[a], BRANCH_HARMONICS);
                    branch_from_harmonics(lambda0, omega, &c, omega_ref, kind)
                }
                None => principal_branch(lambda0),
            };
            let name = lin.layout.mode_name(a);
            let name = name.as_str();
            let (part, runner_up) = (m.participation, m.runner_up);
            let mut mode = mode_from_branch(name, &branch, kind, omega, part, runner_up);
            mode.shares = m.shares.clone();
            Ok(mode)
        })
        .collect::<Result<Vec<_>, StabilityError>>()?;
    Ok(FloquetModes {
        modes,
        dim: n,
        liouville_residual,
    })
}

/// The free dofs' displacements along the solutions `x(t) = Φ(t) v` of the linear model from
/// the (complex, physical) vectors `vectors`, at `t_j = j T / samples`, `j < samples`:
/// `out[v][a][j]` = `δq_a(t_j)`. Integrated like [`monodromy_matrix`] (modal coil
/// coordinates, scaled), the real and imaginary parts as separate columns.
pub fn eigen_trajectories(
    lin: &LinearModel,
    omega_ref: f64,
    tol: f64,
    vectors: &[Vec<c64>],
    samples: usize,
) -> Result<Vec<Vec<Vec<c64>>>, StabilityError> {
    let (n, nc, nf) = (lin.dim(), lin.n_coils(), lin.layout.nf());
    let scale = state_scale(lin, omega_ref);
    let mut sys = Modal::new(lin, &scale);
    sys.cols = 2 * vectors.len();
    let (v, _) = lin.window_modes();
    let v_inv = lin.window_modes_inverse();
    // w0 = D^{-1} Pᵀ x0: the coil part in modal coordinates Vᵀ x0_c, then scaled.
    let mut w = vec![0.0; n * sys.cols];
    for (c, x0) in vectors.iter().enumerate() {
        for part in 0..2 {
            let col = &mut w[(2 * c + part) * n..(2 * c + part + 1) * n];
            let pick = |z: c64| if part == 0 { z.re } else { z.im };
            for (m, slot) in col.iter_mut().enumerate().take(nc) {
                let z: f64 = match v_inv {
                    None => (0..nc).map(|i| v[(i, m)] * pick(x0[i])).sum(),
                    Some(w) => (0..nc).map(|i| w[(m, i)] * pick(x0[i])).sum(),
                };
                *slot = z / scale[m];
            }
            for i in nc..n {
                col[i] = pick(x0[i]) / scale[i];
            }
        }
    }
    let times: Vec<f64> = (0..samples)
        .map(|j| j as f64 * lin.period / samples as f64)
        .collect();
    let mut out = vec![vec![vec![c64::new(0.0, 0.0); samples]; nf]; vectors.len()];
    let mut j = 0;
    let opts = modal_options(tol, lin.period);
    integrate(&mut sys, 0.0, &mut w, lin.period, &opts, &times, |_, y| {
        for (c, dofs) in out.iter_mut().enumerate() {
            for (a, x) in dofs.iter_mut().enumerate() {
                let i = nc + a;
                x[j] = c64::new(y[2 * c * n + i], y[(2 * c + 1) * n + i]) * scale[i];
            }
        }
        j += 1;
    })
    .map_err(|e| StabilityError::Periodic(PeriodicError::from(e)))?;
    Ok(out)
}

/// `ln|det Φ(T)| - ∫_0^T tr A(t) dt`, the latter by Gauss-Legendre on 8 panels of 8 points.
fn liouville(lin: &LinearModel, phi: &Mat<f64>) -> f64 {
    let n = lin.dim();
    let det_ln = phi.determinant().abs().ln();
    // tr A(t) does not depend on t (the time-varying terms are off the diagonal: coil-mechanical
    // couplings and the stiffness in the velocity rows), so ∫ tr A = T tr A(0); the
    // interpolated A has the same diagonal as the direct one.
    let mut a = vec![0.0; n * n];
    lin.fill_matrix_interpolated(0.0, &mut a);
    det_ln - lin.period * (0..n).map(|k| a[k * n + k]).sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::model::Maglev;
    use crate::steady::{equilibrium_gap, Equilibrium};

    /// ζ of the modal route with its step memory and first step ([`modal_options`]) at
    /// [`MONODROMY_TOL`] against tolerance 1e-13, default case at 3 m/s (the speed where the
    /// plain controller was furthest off, 1.1e-10) and 25 m/s; measured 4.8e-12 and 6.2e-12,
    /// bound issue 20's 1e-9.
    #[test]
    fn step_memory_keeps_zeta() {
        let model = Maglev::from_case(&Case::default_case());
        for speed in [3.0, 25.0] {
            let Equilibrium::Found { gap, stiffness } = equilibrium_gap(&model, speed, 0.05, 0.5)
            else {
                panic!("no equilibrium at {speed} m/s");
            };
            let omega_ref = (stiffness / model.vehicle.mass).sqrt();
            let lin = LinearModel::new(&model, speed, gap);
            let zeta = |tol| floquet_modes(&lin, omega_ref, tol).unwrap().modes[0].zeta;
            let d = (zeta(MONODROMY_TOL) - zeta(1e-13)).abs();
            assert!(d < 1e-9, "{speed} m/s: ζ moved by {d:e}");
        }
    }

    /// [`BRANCH_TOL`] against the eigenfunctions at [`MONODROMY_TOL`]: every mode's branch
    /// (so `Im λ` and ζ to the bit, the multiplier being the same) and ambiguity, every mode's
    /// eigenfunction integrated, default case at 2.5 and 4 m/s and the two-row vehicle at 30 m/s.
    #[test]
    fn branch_tolerance_keeps_the_branches() {
        let text = std::fs::read_to_string("cases/two-row-vehicle.toml").unwrap();
        let two_row = Case::from_toml_str(&text, "two-row-vehicle").unwrap();
        let cases = [
            (Case::default_case(), vec![2.5, 4.0]),
            (two_row, vec![30.0]),
        ];
        for (case, speeds) in cases {
            let model = Maglev::from_case(&case);
            let range = (case.operating.gap_min_m, case.operating.gap_max_m);
            for speed in speeds {
                let Equilibrium::Found { gap, stiffness } =
                    equilibrium_gap(&model, speed, range.0, range.1)
                else {
                    panic!("no equilibrium at {speed} m/s");
                };
                let omega_ref = (stiffness / model.vehicle.mass).sqrt();
                let lin = LinearModel::new(&model, speed, gap);
                let modes = |branch_tol| {
                    let tols = (MONODROMY_TOL, branch_tol);
                    floquet_modes_at(&lin, omega_ref, tols, BranchSearch::Always)
                        .unwrap()
                        .modes
                };
                for (a, b) in modes(BRANCH_TOL).iter().zip(&modes(MONODROMY_TOL)) {
                    let same = a.exponent_im.to_bits() == b.exponent_im.to_bits()
                        && a.zeta.to_bits() == b.zeta.to_bits()
                        && a.ambiguous == b.ambiguous;
                    assert!(same, "{speed} m/s, {}: {a:?} vs {b:?}", a.dof);
                }
            }
        }
    }
}
