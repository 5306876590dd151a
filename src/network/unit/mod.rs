//! A guideway unit: filament loops grouped into branches between nodes, repeated at the coil
//! pitch along x, and its branch and mesh matrices.
//!
//! # Equations
//! Loop `k` of unit `j` is the unit's loop `k` moved by `j p` along x. A branch is loops in series,
//! loop `k` entering with winding sign `s_k = ±1` (its positive circulation, module `loops`, is
//! traversed along (`+1`) or against (`−1`) the branch current), plus an optional cable resistance
//! `R_c` and inductance `L_c` (no magnetic coupling to anything). With the winding matrix `W`
//! (loops × branches, `W[k, b] = s_k` for loop `k` in branch `b`):
//! - loop matrices: `M⁽ᵐ⁾[k, k'] = M(loop k of unit 0, loop k' of unit m)`, the self inductance
//!   `L_k` (GMD of the square conductor, [`rect_self_inductance`](crate::inductance::rect_self_inductance)) on the diagonal of `M⁽⁰⁾`;
//!   neighbours `m = 1, 2, ...` are kept while `max |M⁽ᵐ⁾| ≥ tol · max_k L_k`
//!   (as [`crate::guideway::Guideway`] keeps `|L_m| ≥ tol L0`; `M⁽⁻ᵐ⁾ = M⁽ᵐ⁾ᵀ`);
//! - branch matrices: `L_b⁽ᵐ⁾ = Wᵀ M⁽ᵐ⁾ W (+ diag L_c for m = 0)`,
//!   `R_b = diag(Σ_{k∈b} R_k + R_c)`, `R_k = perimeter / (σ A)`; branch flux `Ψ_b = Wᵀ Ψ_loop`;
//! - meshes (cycle basis `C`, branches × meshes, module `topology`): branch currents
//!   `i_b = C i_mesh`, and Kirchhoff's voltage law around every mesh,
//!   `Σ_m L_mesh⁽ᵐ⁾ di_mesh,j+m/dt + R_mesh i_mesh,j = −dΨ_mesh,j/dt` with
//!   `L_mesh⁽ᵐ⁾ = Cᵀ L_b⁽ᵐ⁾ C`, `R_mesh = Cᵀ R_b C`, `Ψ_mesh = Cᵀ Ψ_b = Cᵀ Wᵀ Ψ_loop`;
//!   the EMF of the meshes is `−Cᵀ Wᵀ dΨ_loop/dt`.
//!
//! The window of `n` consecutive units has the block-Toeplitz inductance matrix with blocks
//! `(j, k) = L⁽ᵏ⁻ʲ⁾` (`k ≥ j`) or `L⁽ʲ⁻ᵏ⁾ᵀ`; a travelling excitation `i_j = i e^{−i j θ}`
//! (`θ = ωT`, unit `j` lagging by `jT`) sees the Hermitian symbol
//! `Λ(θ) = L⁽⁰⁾ + Σ_m (L⁽ᵐ⁾ e^{−imθ} + L⁽ᵐ⁾ᵀ e^{imθ})` (for one loop `L0 + 2 Σ L_m cos mθ`,
//! [`crate::guideway::Guideway::symbol`]).
//!
//! Today's flat coil is the unit of one horizontal loop in one branch closed on itself
//! ([`UnitSpec::flat_coil`]): one mesh, `C = [1]`, and every matrix is that of the guideway.

//!
//! Submodules: [`spec`] (the description: loops, conductors, branches, options, errors),
//! `assemble` (the winding `W`, the basis `C`, the loop blocks `M⁽ᵐ⁾`, the branch matrices),
//! [`congruence`] (the Cholesky congruence `G⁻¹ A G⁻ᵀ` of the time constants, shared with
//! the steady state and the modal circuits).

mod assemble;
pub mod congruence;
pub mod spec;

use super::loops::PlaneLoop;
use super::topology::Topology;
use crate::geometry::Segment;
use crate::inductance::mutual_loops;
use assemble::{branch_matrices, cycle_basis, loop_matrices, winding_matrix};
pub use congruence::{inverse_cholesky_factor, mean_diagonal, symmetric_part};
use faer::{c64, Col, Mat, Side};
pub use spec::{Branch, Conductor, UnitError, UnitLoop, UnitOptions, UnitSpec};

/// A built unit: topology, winding, and every matrix of the module docs.
#[derive(Clone, Debug)]
pub struct Unit {
    /// The description.
    pub spec: UnitSpec,
    /// The graph.
    pub topology: Topology,
    /// Winding matrix `W` (loops × branches).
    pub winding: Mat<f64>,
    /// Cycle basis `C` (branches × meshes).
    pub basis: Mat<f64>,
    /// Loop resistances `R_k` (Ω).
    pub loop_resistance: Vec<f64>,
    /// Loop matrices `M⁽ᵐ⁾`, `m = 0..=neighbours` (H).
    pub loop_inductance: Vec<Mat<f64>>,
    /// Branch resistance `R_b` (diagonal, Ω).
    pub branch_resistance: Mat<f64>,
    /// Branch matrices `L_b⁽ᵐ⁾` (H).
    pub branch_inductance: Vec<Mat<f64>>,
    /// `R_mesh = Cᵀ R_b C` (Ω).
    pub mesh_resistance: Mat<f64>,
    /// `L_mesh⁽ᵐ⁾ = Cᵀ L_b⁽ᵐ⁾ C` (H).
    pub mesh_inductance: Vec<Mat<f64>>,
    /// `Cᵀ Wᵀ` (meshes × loops): mesh fluxes from loop fluxes, [`Unit::mesh_fluxes`] (formed
    /// once: the mesh flux jets apply it at every offset of a profile).
    pub mesh_from_loops: Mat<f64>,
    /// [`Unit::slowest_time_constant`], computed once by [`Unit::new`] (private: it is a
    /// function of the matrices above).
    slowest_decay: f64,
}

impl Unit {
    /// Build the unit's matrices (module docs); errors name the branch, loop or node at fault.
    /// Stages (module `assemble`): the graph, the winding `W` (`winding_matrix`), the basis `C`
    /// (`cycle_basis`), the loop blocks `M⁽ᵐ⁾` (`loop_matrices`), then the branch and mesh
    /// matrices (`branch_matrices`).
    pub fn new(spec: UnitSpec, opts: &UnitOptions) -> Result<Unit, UnitError> {
        let topology = Topology::new(
            spec.nodes,
            spec.branches.iter().map(|b| (b.from, b.to)).collect(),
        )?;
        let winding = winding_matrix(&spec)?;
        let basis = cycle_basis(&spec, &topology)?;
        let loop_resistance: Vec<f64> = spec.loops.iter().map(UnitLoop::resistance).collect();
        let loop_inductance = loop_matrices(&spec, opts)?;
        let (branch_resistance, branch_inductance) =
            branch_matrices(&spec, &winding, &loop_resistance, &loop_inductance);
        let mesh_resistance = basis.transpose() * &branch_resistance * &basis;
        let mesh_inductance = branch_inductance
            .iter()
            .map(|lb| basis.transpose() * lb * &basis)
            .collect();
        let mesh_from_loops = basis.transpose() * winding.transpose();
        let mut unit = Unit {
            spec,
            topology,
            winding,
            basis,
            loop_resistance,
            loop_inductance,
            branch_resistance,
            branch_inductance,
            mesh_resistance,
            mesh_inductance,
            mesh_from_loops,
            slowest_decay: f64::NAN,
        };
        unit.slowest_decay = unit.slowest_free_decay();
        Ok(unit)
    }

    /// Number of meshes.
    pub fn n_meshes(&self) -> usize {
        self.basis.ncols()
    }

    /// Number of neighbour units coupled (`L⁽ᵐ⁾`, `m = 1..=neighbours`).
    pub fn neighbours(&self) -> usize {
        self.mesh_inductance.len() - 1
    }

    /// Loop `k` of unit `j` (moved by `j p`).
    pub fn loop_at(&self, j: i64, k: usize) -> PlaneLoop {
        self.spec.loops[k]
            .shape
            .shifted_x(j as f64 * self.spec.pitch)
    }

    /// Flux linkages `Ψ_k = Σ_s I_s M(source_s, loop k of unit j)` of unit `j`'s loops with the
    /// filament circuits `sources` (segments, current) (Wb, positive circulation).
    pub fn loop_fluxes(&self, j: i64, sources: &[(&[Segment], f64)]) -> Col<f64> {
        Col::from_fn(self.spec.loops.len(), |k| {
            let target = self.loop_at(j, k).segments();
            sources
                .iter()
                .map(|(s, current)| current * mutual_loops(s, &target))
                .sum()
        })
    }

    /// Branch fluxes `Ψ_b = Wᵀ Ψ_loop` (Wb).
    pub fn branch_fluxes(&self, loop_fluxes: &Col<f64>) -> Col<f64> {
        self.winding.transpose() * loop_fluxes
    }

    /// Mesh fluxes `Ψ_mesh = Cᵀ Wᵀ Ψ_loop` (Wb); the mesh EMF is minus their rate.
    pub fn mesh_fluxes(&self, loop_fluxes: &Col<f64>) -> Col<f64> {
        self.basis.transpose() * self.branch_fluxes(loop_fluxes)
    }

    /// Branch currents `C i_mesh` (A).
    pub fn branch_currents(&self, mesh_currents: &Col<f64>) -> Col<f64> {
        &self.basis * mesh_currents
    }

    /// Mesh inductance block between units `j` and `k`: `L⁽ᵏ⁻ʲ⁾` or its transpose (H).
    pub fn mesh_coupling(&self, j: i64, k: i64) -> Mat<f64> {
        let m = (k - j).unsigned_abs() as usize;
        match self.mesh_inductance.get(m) {
            None => Mat::zeros(self.n_meshes(), self.n_meshes()),
            Some(block) if k >= j => block.clone(),
            Some(block) => block.transpose().to_owned(),
        }
    }

    /// Block-Toeplitz mesh inductance matrix of `n` consecutive units (H).
    pub fn mesh_window_matrix(&self, n: usize) -> Mat<f64> {
        let q = self.n_meshes();
        let mut out = Mat::zeros(n * q, n * q);
        for j in 0..n {
            for k in 0..n {
                out.submatrix_mut(j * q, k * q, q, q)
                    .copy_from(&self.mesh_coupling(j as i64, k as i64));
            }
        }
        out
    }

    /// Mean self inductance of the meshes, the mean diagonal of `L_mesh⁽⁰⁾` (H).
    pub fn mean_mesh_inductance(&self) -> f64 {
        mean_diagonal(&self.mesh_inductance[0])
    }

    /// Mesh inductance symbol `Λ(θ)` of the travelling excitation (module docs) (H).
    pub fn mesh_symbol(&self, theta: f64) -> Mat<c64> {
        let l0 = &self.mesh_inductance[0];
        let mut out = Mat::from_fn(l0.nrows(), l0.ncols(), |a, b| c64::new(l0[(a, b)], 0.0));
        let q = l0.nrows();
        for (m, block) in self.mesh_inductance.iter().enumerate().skip(1) {
            let e = c64::from_polar(1.0, -(m as f64) * theta);
            for a in 0..q {
                for b in 0..q {
                    out[(a, b)] += block[(a, b)] * e + block[(b, a)] * e.conj();
                }
            }
        }
        out
    }

    /// The slowest free decay of the endless row of units: the largest eigenvalue of
    /// `R_mesh⁻¹ Λ(θ)` over 513 samples of `θ ∈ [0, π]` (s), by the congruence of
    /// [`congruence`].
    fn slowest_free_decay(&self) -> f64 {
        let u = self;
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

    /// The slowest free decay of the endless row of units, `max_θ λ_max(R_mesh⁻¹ Λ(θ))` over
    /// 513 samples of `θ ∈ [0, π]` (s): it sizes every steady-state ring, so [`Unit::new`]
    /// computes it once.
    pub fn slowest_time_constant(&self) -> f64 {
        self.slowest_decay
    }

    /// Free-decay time constants of one isolated unit: the eigenvalues of `R_mesh⁻¹ L_mesh⁽⁰⁾`,
    /// ascending (s).
    pub fn time_constants(&self) -> Vec<f64> {
        let n = self.n_meshes();
        let Some(g_inv) = inverse_cholesky_factor(&self.mesh_resistance) else {
            return vec![f64::NAN; n];
        };
        let s = symmetric_part(&(&g_inv * &self.mesh_inductance[0] * g_inv.transpose()));
        let Ok(mut tau) = s.self_adjoint_eigenvalues(Side::Lower) else {
            return vec![f64::NAN; n];
        };
        tau.sort_by(f64::total_cmp);
        tau
    }
}
