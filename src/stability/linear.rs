//! Linearisation of the maglev equations about the periodic steady state (speed held).
//!
//! Perturb the coil currents of a moving window, `i = i0(t) + δi`, and the free pose
//! coordinates `q = q0 + δq` (x = v t is held). To first order (Eqs. 13 and 15-19 of the report):
//!
//! ```text
//! L_w δi' = -R δi - C(t) δq - B(t) δq'          B_kb = ∂Ψ_k/∂q_b,  C_kb = v ∂²Ψ_k/∂x∂q_b
//! M δq''  = Bᵀ(t) δi + K(t) δq - c δq'           K_ab = Σ_k i0_k(t) ∂²Ψ_k/∂q_a∂q_b + K^g_ab
//! ```
//! with `Ψ_k` the flux of window coil `k` along the steady motion, `i0_k(t) = g(t - j_k T)` the
//! steady current (spectral pulse, interpolated), `M` the mass matrix of the free dofs
//! (diagonal unless the centre of mass is off the body origin), `K^g` the gravity force
//! derivative of an offset centre of mass, and `c` the added vertical damping. State layout: `[δi (n coils) | δq (n_f) | δq' (n_f)]`. The matrix is
//! `T`-periodic in the vehicle frame up to the coil shift (the window moves by one coil per period).
//!
//! Window: coils ahead up to the influence edge `x_edge` of [`Maglev::influence_half_length`];
//! behind, the influence edge plus the coupling range (a perturbation current behind the
//! vehicle produces no force; it acts only through the mutual inductances `L_m`).
//!
//! Several coil rows: each row has its own window of the same coils (rows are not coupled),
//! so `L_w` is block diagonal and the current block of the state is row after row:
//! `δi = [row 0 coils | row 1 coils | ...]`. The mechanical rows sum over every row's coils.
//!
//! Reference attitude and trim: the steady motion is linearised at `y = 0`, no rotation, at
//! the given gap. Where the mean magnetic generalised force of a free dof other than `z` does
//! not vanish there (the pitch moment of front and rear magnets that see different currents),
//! the vehicle is taken as held at that attitude by a constant trim force `-mean Q_a`
//! ([`LinearModel::mean_forces`]); a constant force does not enter the Jacobian. The
//! time-domain simulator applies the same trim.

use crate::geometry::Dof;
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::quadrature::lagrange_weights;
use crate::steady::profile::FluxProfile;
use crate::steady::spectral::steady_from_profile;
use crate::steady::{PulseGrid, SteadyState};
use nalgebra::DMatrix;

/// Points of the local Lagrange interpolation of the flux jets in [`LinearModel::coil_terms`]
/// (the same rule and grid as the steady pulse, [`PulseGrid::at`]).
const JET_INTERP_POINTS: usize = 10;

/// Samples per coil period of the steady pulse used for `i0(t)` (interpolation error < 1e-12).
pub const PULSE_SAMPLES: usize = 256;

/// One coil row's part of the linearisation: its jet table and steady pulse.
#[derive(Clone, Debug)]
struct RowTerms {
    /// The single-row model of this row ([`Maglev::row`]).
    model: Maglev,
    /// Steady current pulse of the row's coils.
    pulse: PulseGrid,
    /// Flux jets on the pulse grid (`pitch / PULSE_SAMPLES`), a few points beyond the influence
    /// edge so that the interpolation stencil never reaches the cut.
    table: FluxProfile,
}

/// The linear periodic system of the perturbations at one speed and gap.
#[derive(Clone, Debug)]
pub struct LinearModel<'a> {
    model: &'a Maglev,
    /// Speed (m/s).
    pub speed: f64,
    /// Gap about which the system is linearised (m).
    pub gap: f64,
    /// Coil period T = p / v (s).
    pub period: f64,
    /// Free pose coordinates, in state order.
    pub free: Vec<Dof>,
    /// World index of the rear window coil at t = 0 (the front one is `j_rear + n_per_row - 1`).
    pub j_rear: i64,
    /// Number of window coils of all rows (`n_rows · n_per_row`).
    pub n_coils: usize,
    /// Window coils per row.
    pub n_per_row: usize,
    x_edge: f64,
    /// Inverse of one row's window inductance matrix (every row's block of `L_w^{-1}`).
    l_inv: DMatrix<f64>,
    rows: Vec<RowTerms>,
    /// Eigen-decomposition of the window inductance matrix `L_w = V diag(ℓ) Vᵀ`: `V`
    /// (row-major `n x n`, block diagonal by row) and `ℓ`.
    modal: (Vec<f64>, Vec<f64>),
    /// Mean magnetic generalised forces `mean Q_a` of the steady motion over all rows, in
    /// [`Dof`] order (N, N m), for the translations and the free rotations (zero otherwise).
    pub mean_forces: [f64; 6],
    /// The steady state about which the system is linearised (all rows summed).
    pub steady: SteadyState,
    /// Inverse of the free dofs' mass matrix ([`crate::vehicle::Vehicle::free_mass_matrix`]),
    /// row-major `n_f x n_f` (diagonal without a centre-of-mass offset).
    pub mass_inv: Vec<f64>,
    /// Gravity force derivative `∂Q_a/∂q_b` of the free dofs (row-major `n_f x n_f`), added to
    /// the magnetic `K` ([`crate::vehicle::Vehicle::gravity_force_derivative`]).
    pub gravity_k: Vec<f64>,
}

impl<'a> LinearModel<'a> {
    /// Linearise `model` at `speed` (m/s) and `gap` (m).
    pub fn new(model: &'a Maglev, speed: f64, gap: f64) -> LinearModel<'a> {
        let p = model.guideway.pitch;
        let x_edge = model.influence_half_length(gap);
        let reach = (x_edge / p).ceil() as i64 + 1;
        let j_rear = -(reach + model.guideway.neighbour_mutuals.len() as i64);
        let n_per_row = (reach - j_rear + 1) as usize;
        let n_rows = model.n_rows();
        let window = model.guideway.window_matrix(n_per_row);
        let l_inv = window
            .clone()
            .try_inverse()
            .unwrap_or_else(|| DMatrix::from_element(n_per_row, n_per_row, f64::NAN));
        // One table of Hessian jets per row serves the steady state (cut at the edge) and the
        // interpolated coefficients of the monodromy (a margin beyond the edge).
        let step = p / PULSE_SAMPLES as f64;
        let mut dofs = vec![Dof::X, Dof::Y, Dof::Z];
        dofs.extend(
            model
                .vehicle
                .free_dofs
                .iter()
                .copied()
                .filter(|d| d.is_rotation()),
        );
        let margin = (JET_INTERP_POINTS + 2) as f64 * step;
        let m_cut = (x_edge / step).floor() as usize;
        let m_cut = if m_cut as f64 * step > x_edge {
            m_cut - 1
        } else {
            m_cut
        };
        let mut states = Vec::with_capacity(n_rows);
        let mut rows = Vec::with_capacity(n_rows);
        let mut mean_forces = [0.0; 6];
        for row_model in model.rows() {
            let table = FluxProfile::with_edge(
                &row_model,
                gap,
                step,
                x_edge + margin,
                &dofs,
                JetOrder::Hessian,
            );
            let cut_jets = (-(m_cut as i64)..=m_cut as i64)
                .map(|m| *table.at(m))
                .collect();
            let cut = FluxProfile::from_jets(gap, step, x_edge, m_cut, cut_jets);
            let (steady, pulse) = steady_from_profile(&row_model, speed, &cut, PULSE_SAMPLES);
            // mean Q_a = (1/S) Σ_m g(τ_m) ∂Ψ/∂q_a(ξ_m), as the steady forces.
            let ns = pulse.g.len() as i64;
            for m in -(m_cut as i64)..=m_cut as i64 {
                let k = m + pulse.k0 as i64;
                if (0..ns).contains(&k) {
                    let jet = cut.at(m);
                    for d in &dofs {
                        mean_forces[d.index()] +=
                            pulse.g[k as usize] * jet.grad[d.index()] / PULSE_SAMPLES as f64;
                    }
                }
            }
            states.push(steady);
            rows.push(RowTerms {
                model: row_model,
                pulse,
                table,
            });
        }
        let eig = nalgebra::SymmetricEigen::new(window);
        let n_coils = n_rows * n_per_row;
        let mut v_rows = vec![0.0; n_coils * n_coils];
        let mut ell = Vec::with_capacity(n_coils);
        for r in 0..n_rows {
            let o = r * n_per_row;
            for i in 0..n_per_row {
                for j in 0..n_per_row {
                    v_rows[(o + i) * n_coils + o + j] = eig.eigenvectors[(i, j)];
                }
            }
            ell.extend(eig.eigenvalues.iter().copied());
        }
        let free = model.vehicle.free_dofs.clone();
        let (_, mass_inv) = model.vehicle.free_mass_matrix(&free);
        let gravity_k = free
            .iter()
            .flat_map(|a| {
                free.iter()
                    .map(|b| model.vehicle.gravity_force_derivative(*a, *b))
            })
            .collect();
        // The gravity moment of an offset centre of mass is part of the mean forces (trimmed
        // with them): -∂V/∂q at the reference attitude.
        let g = model.vehicle.gravity_force(&[0.0, 0.0, gap, 0.0, 0.0, 0.0]);
        for d in [Dof::Roll, Dof::Pitch] {
            if dofs.contains(&d) {
                mean_forces[d.index()] += g[d.index()];
            }
        }
        LinearModel {
            model,
            speed,
            gap,
            period: p / speed,
            free,
            mass_inv,
            gravity_k,
            j_rear,
            n_coils,
            n_per_row,
            x_edge,
            l_inv,
            rows,
            modal: (v_rows, ell),
            mean_forces,
            steady: SteadyState::sum_rows(states),
        }
    }

    /// Number of coil rows.
    pub fn n_rows(&self) -> usize {
        self.rows.len()
    }

    /// Row and world coil index `(r, j)` of window coil `k` (state order).
    fn coil_of(&self, k: usize) -> (usize, i64) {
        (
            k / self.n_per_row,
            self.j_rear + (k % self.n_per_row) as i64,
        )
    }

    /// Eigenvectors `V` (row-major, column `i` the `i`-th mode) and eigenvalues `ℓ` (H) of the
    /// window inductance matrix, `L_w = V diag(ℓ) Vᵀ`.
    pub fn window_modes(&self) -> (&[f64], &[f64]) {
        (&self.modal.0, &self.modal.1)
    }

    /// The coefficients of [`LinearModel::fill_matrix`] at time `t` from the jet table by local
    /// Lagrange interpolation (10 points on the 256-per-period grid, the rule of the steady
    /// pulse; agrees with the direct jets to ~1e-13 of the peak): `b[k n_f + a] = ∂Ψ_k/∂q_a`,
    /// `c[k n_f + a] = v ∂²Ψ_k/∂x∂q_a`, `kmat[a n_f + b] = Σ_k i0_k ∂²Ψ_k/∂q_a∂q_b`. Coils beyond
    /// the influence edge get zeros, as in the direct evaluation.
    pub fn coil_terms(&self, t: f64, b: &mut [f64], c: &mut [f64], kmat: &mut [f64]) {
        let (n, nf) = (self.n_coils, self.free.len());
        let s_per = PULSE_SAMPLES as i64;
        b.iter_mut().for_each(|x| *x = 0.0);
        c.iter_mut().for_each(|x| *x = 0.0);
        kmat.iter_mut().for_each(|x| *x = 0.0);
        // Grid position u = t / dt; the same fraction for every coil, row and pulse.
        let u = t / self.rows[0].pulse.dt;
        let half = JET_INTERP_POINTS as i64 / 2 - 1;
        let base = u.floor() as i64 - half;
        let w = lagrange_weights::<JET_INTERP_POINTS>(u, base as f64);
        let x = Dof::X.index();
        let p = self.model.guideway.pitch;
        for k in 0..n {
            let (r, j) = self.coil_of(k);
            let RowTerms { pulse, table, .. } = &self.rows[r];
            let ns = pulse.g.len() as i64;
            let xi = self.speed * t - j as f64 * p;
            if xi.abs() > self.x_edge {
                continue;
            }
            let m0 = base - j * s_per;
            let mut i0 = 0.0;
            for (a, wa) in w.iter().enumerate() {
                let m = m0 + a as i64;
                let jet = table.at(m);
                i0 += wa * pulse.g[(m + pulse.k0 as i64).rem_euclid(ns) as usize];
                for (ia, da) in self.free.iter().enumerate() {
                    b[k * nf + ia] += wa * jet.grad[da.index()];
                    c[k * nf + ia] += wa * jet.hess[x][da.index()];
                }
            }
            for ia in 0..nf {
                c[k * nf + ia] *= self.speed;
            }
            for (a, wa) in w.iter().enumerate() {
                let jet = table.at(m0 + a as i64);
                for (ia, da) in self.free.iter().enumerate() {
                    for (ib, db) in self.free.iter().enumerate() {
                        kmat[ia * nf + ib] += i0 * wa * jet.hess[da.index()][db.index()];
                    }
                }
            }
        }
        kmat.iter_mut()
            .zip(&self.gravity_k)
            .for_each(|(k, g)| *k += g);
    }

    /// `A(t)` as [`LinearModel::fill_matrix`], with the flux jets interpolated
    /// ([`LinearModel::coil_terms`]) instead of evaluated.
    pub fn fill_matrix_interpolated(&self, t: f64, a: &mut [f64]) {
        let (n, nf) = (self.n_coils, self.free.len());
        let mut b = vec![0.0; n * nf];
        let mut c = vec![0.0; n * nf];
        let mut kmat = vec![0.0; nf * nf];
        self.coil_terms(t, &mut b, &mut c, &mut kmat);
        self.assemble(&b, &c, &kmat, a);
    }

    /// State dimension `n + 2 n_f`.
    pub fn dim(&self) -> usize {
        self.n_coils + 2 * self.free.len()
    }

    /// The model linearised.
    pub fn model(&self) -> &Maglev {
        self.model
    }

    /// Steady current of window coil `k` at time `t` (A).
    pub fn steady_current(&self, k: usize, t: f64) -> f64 {
        let (r, j) = self.coil_of(k);
        self.rows[r].pulse.at(t - j as f64 * self.period)
    }

    /// Write `A(t)` (row-major, `dim x dim`) into `a`.
    pub fn fill_matrix(&self, t: f64, a: &mut [f64]) {
        let (n, nf) = (self.n_coils, self.free.len());
        let mut dofs = vec![Dof::X];
        dofs.extend(self.free.iter().copied().filter(|d| *d != Dof::X));
        // Flux derivatives B, C of every window coil, and the stiffness K.
        let mut b = vec![0.0; n * nf];
        let mut c = vec![0.0; n * nf];
        let mut kmat = vec![0.0; nf * nf];
        for k in 0..n {
            let (r, j) = self.coil_of(k);
            let xi = self.speed * t - j as f64 * self.model.guideway.pitch;
            if xi.abs() > self.x_edge {
                continue;
            }
            let jet = self.rows[r]
                .model
                .flux_at_offset(xi, self.gap, &dofs, JetOrder::Hessian);
            let i0 = self.steady_current(k, t);
            for (ia, da) in self.free.iter().enumerate() {
                b[k * nf + ia] = jet.grad[da.index()];
                c[k * nf + ia] = self.speed * jet.hess[Dof::X.index()][da.index()];
                for (ib, db) in self.free.iter().enumerate() {
                    kmat[ia * nf + ib] += i0 * jet.hess[da.index()][db.index()];
                }
            }
        }
        kmat.iter_mut()
            .zip(&self.gravity_k)
            .for_each(|(k, g)| *k += g);
        self.assemble(&b, &c, &kmat, a);
    }

    /// Write `A` from the coefficients `b`, `c`, `kmat` (layout of [`LinearModel::coil_terms`]).
    fn assemble(&self, b: &[f64], c: &[f64], kmat: &[f64], a: &mut [f64]) {
        let (n, nf, dim) = (self.n_coils, self.free.len(), self.dim());
        let r = self.model.guideway.resistance;
        a.iter_mut().for_each(|x| *x = 0.0);
        let np = self.n_per_row;
        for row in 0..n {
            // Block of this coil row in L_w^{-1}.
            let (o, lr) = (row / np * np, row % np);
            for lc in 0..np {
                a[row * dim + o + lc] = -r * self.l_inv[(lr, lc)];
            }
            for ib in 0..nf {
                let (mut sc, mut sb) = (0.0, 0.0);
                for lk in 0..np {
                    sc += self.l_inv[(lr, lk)] * c[(o + lk) * nf + ib];
                    sb += self.l_inv[(lr, lk)] * b[(o + lk) * nf + ib];
                }
                a[row * dim + n + ib] = -sc;
                a[row * dim + n + nf + ib] = -sb;
            }
        }
        // q'' = M^{-1} (Bᵀ δi + K δq - c ż e_z).
        let vehicle = &self.model.vehicle;
        let minv = &self.mass_inv;
        let iz = self.free.iter().position(|d| *d == Dof::Z);
        for ia in 0..nf {
            a[(n + ia) * dim + n + nf + ia] = 1.0;
            let row = (n + nf + ia) * dim;
            for k in 0..n {
                a[row + k] = (0..nf).map(|ic| minv[ia * nf + ic] * b[k * nf + ic]).sum();
            }
            for ib in 0..nf {
                a[row + n + ib] = (0..nf)
                    .map(|ic| minv[ia * nf + ic] * kmat[ic * nf + ib])
                    .sum();
            }
            if let Some(iz) = iz {
                a[row + n + nf + iz] = -vehicle.added_damping * minv[ia * nf + iz];
            }
        }
    }

    /// The map applied after each period: in every coil row the window shifts by one (the rear
    /// coil leaves, a coil with zero perturbation current enters in front); mechanical states
    /// unchanged.
    pub fn shift_map(&self) -> DMatrix<f64> {
        let (n, dim, np) = (self.n_coils, self.dim(), self.n_per_row);
        DMatrix::from_fn(dim, dim, |row, col| {
            if row < n {
                if col == row + 1 && row % np + 1 < np {
                    1.0
                } else {
                    0.0
                }
            } else if row == col {
                1.0
            } else {
                0.0
            }
        })
    }
}
