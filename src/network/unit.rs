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
//!   `L_k` (GMD of the square conductor, [`rect_self_inductance`]) on the diagonal of `M⁽⁰⁾`;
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

use super::close::{section_averaged_mutual, CloseConductors};
use super::loops::PlaneLoop;
use super::topology::{Topology, TopologyError};
use crate::case::GuidewaySpec;
use crate::geometry::Segment;
use crate::inductance::{gmd_square, mutual_loops, rect_self_inductance};
use faer::{c64, Col, Mat, Side};
use nalgebra::Point3;

/// Safety cap on the number of neighbour units coupled (as the guideway's).
const MAX_NEIGHBOURS: usize = 400;

/// A conductor of square cross-section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    /// Cross-section (m²), a square of side `√area`.
    pub area: f64,
    /// Conductivity (S/m).
    pub conductivity: f64,
}

/// One loop of a unit and its conductor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitLoop {
    /// The filament (conductor centre line).
    pub shape: PlaneLoop,
    /// The conductor.
    pub conductor: Conductor,
}

impl UnitLoop {
    /// Resistance `perimeter / (σ A)` (Ω).
    pub fn resistance(&self) -> f64 {
        self.shape.perimeter() / (self.conductor.conductivity * self.conductor.area)
    }

    /// Self inductance with the conductor's GMD (H).
    pub fn self_inductance(&self) -> f64 {
        let gmd = gmd_square(self.conductor.area.sqrt());
        rect_self_inductance(self.shape.length_x, self.shape.width, gmd)
    }
}

/// Loops in series between two nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// Node the branch current leaves.
    pub from: usize,
    /// Node it enters (`from` for a branch closed on itself).
    pub to: usize,
    /// `(loop index, winding sign ±1)` in series.
    pub loops: Vec<(usize, f64)>,
    /// Cable resistance in series (Ω).
    pub cable_resistance: f64,
    /// Cable inductance in series (H), uncoupled.
    pub cable_inductance: f64,
}

impl Branch {
    /// Branch of `loops` from `from` to `to`, no cable.
    pub fn new(from: usize, to: usize, loops: Vec<(usize, f64)>) -> Branch {
        Branch {
            from,
            to,
            loops,
            cable_resistance: 0.0,
            cable_inductance: 0.0,
        }
    }

    /// A cable (no loop) from `from` to `to`.
    pub fn cable(from: usize, to: usize, resistance: f64, inductance: f64) -> Branch {
        Branch {
            from,
            to,
            loops: Vec::new(),
            cable_resistance: resistance,
            cable_inductance: inductance,
        }
    }
}

/// The description of a unit: loops, branches, nodes, pitch, optionally its meshes.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitSpec {
    /// The loops of unit 0.
    pub loops: Vec<UnitLoop>,
    /// The branches.
    pub branches: Vec<Branch>,
    /// Number of nodes.
    pub nodes: usize,
    /// Unit pitch along x (m).
    pub pitch: f64,
    /// Cycle basis (branches × meshes); `None`: the fundamental basis of the spanning forest
    /// (module `topology`).
    pub meshes: Option<Mat<f64>>,
}

/// How the unit's mutual inductances are formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitOptions {
    /// Couple neighbouring units (`false`: only the unit's own loops couple).
    pub coupling: bool,
    /// Neighbours kept while `max |M⁽ᵐ⁾| ≥ tol · max L_k` (the guideway's 1e-5).
    pub tolerance: f64,
    /// Average mutuals over the conductor sections (module `close`); `None`: filaments.
    pub close: Option<CloseConductors>,
}

impl Default for UnitOptions {
    /// Coupled, tolerance 1e-5, filament mutuals: today's guideway.
    fn default() -> UnitOptions {
        UnitOptions {
            coupling: true,
            tolerance: 1e-5,
            close: None,
        }
    }
}

/// A unit that cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// Graph or basis error.
    #[error(transparent)]
    Topology(#[from] TopologyError),
    /// A branch names a loop that does not exist.
    #[error("branch {branch} names loop {loop_index}, but there are only {loops} loops")]
    MissingLoop {
        /// Branch.
        branch: usize,
        /// Loop named.
        loop_index: usize,
        /// Number of loops.
        loops: usize,
    },
    /// A loop in two branches (or twice in one).
    #[error("loop {loop_index} appears in more than one place (branches {first} and {second})")]
    LoopReused {
        /// The loop.
        loop_index: usize,
        /// First branch naming it.
        first: usize,
        /// Second branch naming it.
        second: usize,
    },
    /// A winding sign other than ±1.
    #[error("branch {branch}: winding sign {sign} of loop {loop_index} is not +1 or -1")]
    BadSign {
        /// Branch.
        branch: usize,
        /// Loop.
        loop_index: usize,
        /// The sign given.
        sign: f64,
    },
    /// Two loops (in the unit or a neighbour) touch or cross: infinite mutual inductance.
    #[error("loop {a} and loop {b} of neighbour {neighbour} touch or intersect")]
    LoopsTouch {
        /// Loop of unit 0.
        a: usize,
        /// Loop of unit `neighbour`.
        b: usize,
        /// Neighbour index (0: the same unit).
        neighbour: usize,
    },
}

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
}

impl UnitSpec {
    /// Today's flat coil of a guideway row as a one-loop, one-branch unit (the loop of
    /// [`crate::guideway::Guideway::coil`], row 0).
    pub fn flat_coil(spec: &GuidewaySpec) -> UnitSpec {
        let y = spec.rows_y_m.first().copied().unwrap_or(0.0);
        UnitSpec {
            loops: vec![UnitLoop {
                shape: PlaneLoop::horizontal(
                    Point3::new(0.0, y, 0.0),
                    spec.coil_length_m,
                    spec.coil_width_m,
                ),
                conductor: Conductor {
                    area: spec.conductor_area_m2,
                    conductivity: spec.conductivity_s_m,
                },
            }],
            branches: vec![Branch::new(0, 0, vec![(0, 1.0)])],
            nodes: 1,
            pitch: spec.coil_length_m + spec.coil_spacing_m,
            meshes: None,
        }
    }
}

impl Unit {
    /// Build the unit's matrices (module docs); errors name the branch, loop or node at fault.
    /// Stages: the graph, the winding `W` ([`winding_matrix`]), the basis `C`
    /// ([`cycle_basis`]), the loop blocks `M⁽ᵐ⁾` ([`loop_matrices`]), then the branch and
    /// mesh matrices ([`branch_matrices`]).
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
        Ok(Unit {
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
        })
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

/// The winding matrix `W` (loops × branches): `W[k, b] = s_k` for loop `k` in branch `b`;
/// errors for a missing loop, a sign other than ±1 and a loop named twice.
fn winding_matrix(spec: &UnitSpec) -> Result<Mat<f64>, UnitError> {
    let n_loops = spec.loops.len();
    let mut winding = Mat::zeros(n_loops, spec.branches.len());
    let mut owner: Vec<Option<usize>> = vec![None; n_loops];
    for (b, branch) in spec.branches.iter().enumerate() {
        for &(k, sign) in &branch.loops {
            if k >= n_loops {
                return Err(UnitError::MissingLoop {
                    branch: b,
                    loop_index: k,
                    loops: n_loops,
                });
            }
            if sign != 1.0 && sign != -1.0 {
                return Err(UnitError::BadSign {
                    branch: b,
                    loop_index: k,
                    sign,
                });
            }
            if let Some(first) = owner[k] {
                return Err(UnitError::LoopReused {
                    loop_index: k,
                    first,
                    second: b,
                });
            }
            owner[k] = Some(b);
            winding[(k, b)] = sign;
        }
    }
    Ok(winding)
}

/// The cycle basis `C`: the given one, checked, or the fundamental basis.
fn cycle_basis(spec: &UnitSpec, topology: &Topology) -> Result<Mat<f64>, UnitError> {
    Ok(match &spec.meshes {
        Some(c) => {
            topology.check_basis(c)?;
            c.clone()
        }
        None => topology.fundamental_basis()?,
    })
}

/// The loop blocks `M⁽ᵐ⁾`, `m = 0, 1, ...` while `max |M⁽ᵐ⁾| ≥ tol · max L_k` (only `m = 0`
/// without coupling).
fn loop_matrices(spec: &UnitSpec, opts: &UnitOptions) -> Result<Vec<Mat<f64>>, UnitError> {
    let selfs: Vec<f64> = spec.loops.iter().map(UnitLoop::self_inductance).collect();
    let largest = selfs.iter().copied().fold(0.0, f64::max);
    let mut blocks = vec![loop_block(spec, 0, &selfs, opts)?];
    if opts.coupling {
        for m in 1..=MAX_NEIGHBOURS {
            let block = loop_block(spec, m, &selfs, opts)?;
            if block.norm_max() < opts.tolerance * largest {
                break;
            }
            blocks.push(block);
        }
    }
    Ok(blocks)
}

/// `R_b = diag(Σ_{k∈b} R_k + R_c)` and `L_b⁽ᵐ⁾ = Wᵀ M⁽ᵐ⁾ W (+ diag L_c for m = 0)`.
fn branch_matrices(
    spec: &UnitSpec,
    winding: &Mat<f64>,
    loop_resistance: &[f64],
    loop_inductance: &[Mat<f64>],
) -> (Mat<f64>, Vec<Mat<f64>>) {
    let nb = spec.branches.len();
    let resistance = Mat::from_fn(nb, nb, |a, b| {
        if a != b {
            return 0.0;
        }
        let branch = &spec.branches[b];
        branch
            .loops
            .iter()
            .map(|&(k, _)| loop_resistance[k])
            .sum::<f64>()
            + branch.cable_resistance
    });
    let inductance = loop_inductance
        .iter()
        .enumerate()
        .map(|(m, block)| {
            let mut lb = winding.transpose() * block * winding;
            if m == 0 {
                for (b, branch) in spec.branches.iter().enumerate() {
                    lb[(b, b)] += branch.cable_inductance;
                }
            }
            lb
        })
        .collect();
    (resistance, inductance)
}

/// `M⁽ᵐ⁾`: loop `k` of unit 0 with loop `k'` of unit `m` (self inductances on the diagonal of
/// `m = 0`); [`UnitError::LoopsTouch`] for a non-finite entry.
fn loop_block(
    spec: &UnitSpec,
    m: usize,
    selfs: &[f64],
    opts: &UnitOptions,
) -> Result<Mat<f64>, UnitError> {
    let n = spec.loops.len();
    let shift = m as f64 * spec.pitch;
    let mut out = Mat::zeros(n, n);
    for a in 0..n {
        for b in 0..n {
            if m == 0 && b < a {
                out[(a, b)] = out[(b, a)];
                continue;
            }
            let value = if m == 0 && a == b {
                selfs[a]
            } else {
                let (la, lb) = (&spec.loops[a], &spec.loops[b]);
                let target = lb.shape.shifted_x(shift);
                match &opts.close {
                    None => la.shape.mutual(&target),
                    Some(close) => section_averaged_mutual(
                        &la.shape,
                        la.conductor.area.sqrt(),
                        &target,
                        lb.conductor.area.sqrt(),
                        close,
                    ),
                }
            };
            if !value.is_finite() {
                return Err(UnitError::LoopsTouch { a, b, neighbour: m });
            }
            out[(a, b)] = value;
        }
    }
    Ok(out)
}
