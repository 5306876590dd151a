//! Linearisation of the maglev equations about the periodic steady state (speed held).
//!
//! Perturb the coil currents of a moving window, `i = i0(t) + δi`, and the free pose
//! coordinates `q = q0 + δq` (x = v t is held). To first order (Eqs. 13 and 15-19 of the report):
//!
//! ```text
//! L_w δi' = -R δi - C(t) δq - E(t) δq'          B_kb = ∂Ψ_k/∂q_b,  C_kb = v ∂²Ψ_k/∂x∂q_b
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
//!
//! Coil networks ([`LinearModel::network`], [`super::mesh_window`]): the window circuits are the
//! `n_mesh` mesh currents of each of a window of guideway units (state order unit after unit,
//! mesh after mesh), `L_w` the full block-Toeplitz mesh inductance of the window and `R_w`
//! block diagonal (`R_mesh`), `B`, `C`, `K` from the mesh flux jets (value, pose gradient,
//! Hessian in `x` and the free dofs incl. `y`, roll, yaw) tabulated over one coil pitch on the
//! case's grid, `i0` the spectral ring's mesh currents ([`crate::network::steady`]). The
//! reference pose is `y = 0`, no rotation, at the height where lift = weight
//! ([`crate::network::equilibrium`]), trimmed as above; the shift moves the window by one unit
//! (`n_mesh` circuits). The Floquet modal system and the mode identification run on it
//! unchanged. The flat coil as a one-loop unit gives the rows' ζ to ~2e-12
//! (`tests/network_stability.rs`).

use super::mesh_window::{congruent_modes, MeshWindow, ModalCircuits};
use crate::effects::circuit::current_jacobian;
use crate::effects::circuit::mesh_current_jacobian;
use crate::effects::magnetic::{surge_rate_emf, Coupling, MAX_FREE};
use crate::effects::{Mechanics, StateLayout};
use crate::geometry::Dof;
use crate::geometry::Pose;
use crate::inductance::JetOrder;
use crate::inductance::MutualJet;
use crate::model::Maglev;
use crate::network::steady::NetworkModel;
use crate::quadrature::lagrange_weights;
use crate::steady::profile::FluxProfile;
use crate::steady::spectral::steady_from_profile;
use crate::steady::{PulseGrid, SteadyState};
use faer::Mat;

/// Points of the local Lagrange interpolation of the flux jets in [`LinearModel::coil_terms`]
/// (the same rule and grid as the steady pulse, [`PulseGrid::at`]).
const JET_INTERP_POINTS: usize = 10;

/// Samples per coil period of the time domain's steady pulse (interpolation error < 1e-12)
/// and of the linearisation's reference table ([`LinearModel::with_samples`]).
pub const PULSE_SAMPLES: usize = 256;

/// Samples per coil period of the linearisation's jet table and steady pulse on coil rows
/// (the grid of [`LinearModel::coil_terms`]' 10-point interpolation). Against 256 (the
/// [`PULSE_SAMPLES`] of the time domain) ζ moves by at most 2.2e-10 (2.5 m/s, default case;
/// < 8e-12 at 5-60 m/s, the bogie, surge and two-row cases; 96 samples: 2e-9), at 0.53x the
/// table's jets and ring; `tests::table_samples_keep_zeta` holds it to [`TABLE_ZETA_TOL`].
/// Used up to a coil pitch of [`TABLE_COARSE_PITCH_M`] ([`table_samples`]).
pub const TABLE_SAMPLES: usize = 128;

/// Longest coil pitch (m) on which the linearisation uses [`TABLE_SAMPLES`]: the report's
/// 0.6 m, where 128 samples are tested. On longer pitches the sample spacing grows with the
/// pitch and so does the interpolation error: the low-speed map's 1.4 m coils (1.5 m pitch) at
/// 3.5 m/s moved ζ by 7.7e-8 with 128 samples, so they keep [`PULSE_SAMPLES`].
pub const TABLE_COARSE_PITCH_M: f64 = 0.6 + 1e-9;

/// Samples per coil period of the linearisation's table at coil pitch `pitch` (m):
/// [`TABLE_SAMPLES`] up to [`TABLE_COARSE_PITCH_M`], [`PULSE_SAMPLES`] beyond.
pub fn table_samples(pitch: f64) -> usize {
    if pitch <= TABLE_COARSE_PITCH_M {
        TABLE_SAMPLES
    } else {
        PULSE_SAMPLES
    }
}

/// Largest ζ change allowed from the coarser [`TABLE_SAMPLES`] grid (issue 20: ζ unchanged
/// to 1e-9).
pub const TABLE_ZETA_TOL: f64 = 1e-9;

/// The time-varying coefficients of `A(t)` at one instant
/// ([`crate::effects::magnetic::Coupling`] of every window coil, summed stiffness).
#[derive(Clone, Debug)]
pub struct CoilTerms {
    /// `B_ka = ∂Ψ_k/∂q_a` (`n x n_f`): the force `Bᵀ δi` on the vehicle.
    pub b: Mat<f64>,
    /// `E_ka` (`n x n_f`): the flux rate `E δq'` in the circuits; `B` but for a free surge
    /// ([`crate::effects::magnetic::surge_rate_emf`]).
    pub e: Mat<f64>,
    /// `C_ka = v ∂²Ψ_k/∂x∂q_a` (`n x n_f`).
    pub c: Mat<f64>,
    /// `K_ab = Σ_k i0_k ∂²Ψ_k/∂q_a∂q_b + K^mech_ab` (`n_f x n_f`).
    pub k: Mat<f64>,
}

impl CoilTerms {
    /// Zero coefficients for `n` coils and `nf` free dofs.
    pub fn zeros(n: usize, nf: usize) -> CoilTerms {
        CoilTerms {
            b: Mat::zeros(n, nf),
            e: Mat::zeros(n, nf),
            c: Mat::zeros(n, nf),
            k: Mat::zeros(nf, nf),
        }
    }
}

/// The window circuits of a [`LinearModel`] before the mechanics join them.
struct WindowParts {
    j_rear: i64,
    n_per_row: usize,
    n_circuits: usize,
    per_unit: usize,
    x_edge: f64,
    l_inv: Mat<f64>,
    current_jac: Mat<f64>,
    circuits: Circuits,
    modal: ModalCircuits,
    steady: SteadyState,
}

impl WindowParts {
    /// Pitch of the units (m).
    fn circuits_pitch(&self, model: &Maglev) -> f64 {
        match &self.circuits {
            Circuits::Rows(_) => model.guideway.pitch,
            Circuits::Mesh(w) => w.net.pitch(),
        }
    }
}

/// Where the window circuits come from.
#[derive(Clone, Debug)]
enum Circuits {
    /// Coil rows of [`Maglev`] (the fast flux-profile path).
    Rows(Vec<RowTerms>),
    /// The meshes of a coil network's units ([`MeshWindow`]).
    Mesh(Box<MeshWindow>),
}

/// One coil row's part of the linearisation: its coupling tables and steady pulse.
#[derive(Clone, Debug)]
struct RowTerms {
    /// The model of this row and each bogie's magnets ([`Maglev::part`]; with one bogie the
    /// single-row model [`Maglev::row`]).
    parts: Vec<Maglev>,
    /// Steady current pulse of the row's coils.
    pulse: PulseGrid,
    /// Samples per coil period of the pulse and the table.
    s_per: usize,
    /// The coupling coefficients of the flux jets on the pulse grid (`pitch / s_per`), a few
    /// points beyond the influence edge so that the interpolation stencil never reaches the
    /// cut: one table per bogie, over its own coordinates (the flux is the sum of the bogies'
    /// parts, each a function of its bogie's pose alone).
    couplings: Vec<CouplingTable>,
}

/// [`Coupling::of`] of every jet of a row's table, packed per offset as
/// `[b_a (n_f) | c_a (n_f) | h_ab (n_f x n_f, row a = Coupling::h[a])]` over the free dofs, so that the
/// interpolation in [`LinearModel::coil_terms`] is a weighted sum of contiguous entries
/// (the coupling is linear in the jet). Offsets beyond the table are zero.
#[derive(Clone, Debug)]
struct CouplingTable {
    nf: usize,
    /// Entries per offset, `2 n_f + n_f²`.
    stride: usize,
    /// Largest `|m|` held.
    m_edge: i64,
    /// Offsets `-m_edge ..= m_edge`, then one zero offset (index `2 m_edge + 1`).
    data: Vec<f64>,
}

impl CouplingTable {
    fn new(table: &FluxProfile, speed: f64, free: &[Dof]) -> CouplingTable {
        let nf = free.len();
        let stride = 2 * nf + nf * nf;
        let m_edge = table.m_edge as i64;
        let mut data = Vec::with_capacity((2 * table.m_edge + 2) * stride);
        for m in -m_edge..=m_edge {
            let c = Coupling::of(table.at(m), speed, free);
            data.extend_from_slice(&c.b[..nf]);
            data.extend_from_slice(&c.c[..nf]);
            for row in &c.h[..nf] {
                data.extend_from_slice(&row[..nf]);
            }
        }
        data.extend(std::iter::repeat_n(0.0, stride));
        CouplingTable {
            nf,
            stride,
            m_edge,
            data,
        }
    }

    /// The packed coefficients at offset `m`.
    #[inline]
    fn at(&self, m: i64) -> &[f64] {
        let i = if m.abs() <= self.m_edge {
            m + self.m_edge
        } else {
            2 * self.m_edge + 1
        } as usize;
        &self.data[i * self.stride..(i + 1) * self.stride]
    }

    /// `Σ_a w_a` of the packed coefficients at `m0 + a` (the same additions, in the same
    /// order, as [`Coupling::add_jet`] of the jets: `b` and `h` to the bit, `c` to round-off
    /// as the speed multiplies the jet before the weight).
    /// The stride is made a constant for one free dof (heave) and five (the two-row vehicle),
    /// so that the sums unroll and vectorise; the same additions either way.
    #[inline]
    fn interpolate(&self, m0: i64, w: &[f64; JET_INTERP_POINTS]) -> [f64; PACKED_MAX] {
        match self.stride {
            3 => self.interpolate_with::<3>(m0, w),
            35 => self.interpolate_with::<35>(m0, w),
            _ => {
                let mut acc = [0.0; PACKED_MAX];
                for (a, wa) in w.iter().enumerate() {
                    for (o, x) in acc.iter_mut().zip(self.at(m0 + a as i64)) {
                        *o += wa * x;
                    }
                }
                acc
            }
        }
    }

    /// [`CouplingTable::interpolate`] for a stride of `S` entries.
    #[inline]
    fn interpolate_with<const S: usize>(
        &self,
        m0: i64,
        w: &[f64; JET_INTERP_POINTS],
    ) -> [f64; PACKED_MAX] {
        let mut acc = [0.0; S];
        for (a, wa) in w.iter().enumerate() {
            let x = &self.at(m0 + a as i64)[..S];
            for (o, x) in acc.iter_mut().zip(x) {
                *o += wa * x;
            }
        }
        let mut out = [0.0; PACKED_MAX];
        out[..S].copy_from_slice(&acc);
        out
    }
}

/// Largest packed coupling (`2 n_f + n_f²` for [`MAX_FREE`] dofs).
const PACKED_MAX: usize = 2 * MAX_FREE + MAX_FREE * MAX_FREE;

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
    /// The state layout: window coil currents (all rows), free dofs, their rates.
    pub layout: StateLayout,
    /// World index of the rear window coil at t = 0 (the front one is `j_rear + n_per_row - 1`).
    pub j_rear: i64,
    /// Window circuits per row (coils; units times meshes on a network).
    pub n_per_row: usize,
    /// Circuits per guideway unit: the window shifts by this many each period (1 for coils).
    pub per_unit: usize,
    x_edge: f64,
    /// Inverse of one row's window inductance matrix (every row's block of `L_w^{-1}`).
    l_inv: Mat<f64>,
    /// `-R L^{-1}` of one row's window ([`crate::effects::circuit::current_jacobian`]).
    current_jac: Mat<f64>,
    circuits: Circuits,
    /// Modal circuit coordinates: for coil rows the eigen-decomposition `L_w = V diag(ℓ) Vᵀ`
    /// (`V` block diagonal by row, orthogonal); on a network the congruence of
    /// [`super::mesh_window`].
    modal: ModalCircuits,
    /// Mean magnetic generalised forces `mean Q_a` of the steady motion over all rows, in
    /// [`Dof`] order (N, N m), for the translations and the free rotations (zero otherwise).
    pub mean_forces: [f64; 6],
    /// The steady state about which the system is linearised (all rows summed).
    pub steady: SteadyState,
    /// Inertia and mechanical effects of the free dofs (gravity, added damping, trim).
    pub mechanics: Mechanics,
    /// `K^mech = ∂Q/∂q` of the mechanical effects at the reference motion (gravity of an offset
    /// centre of mass), added to the magnetic `K`.
    pub mechanical_stiffness: Mat<f64>,
    /// `D^mech = ∂Q/∂q̇` of the mechanical effects (the added damping).
    pub mechanical_damping: Mat<f64>,
    /// `H = ∂Q/∂s` (`n_f x n_c`) and `G = ∂ṡ/∂q̇` (`n_c x n_f`) of the controller states
    /// ([`crate::effects::propulsion`]).
    pub controller: (Mat<f64>, Mat<f64>),
}

impl RowTerms {
    /// Row `row_model`'s jet table (Hessians in `dofs`, on the pulse grid `step`, to a margin
    /// beyond the influence edge `x_edge`) and its steady state; adds the row's mean magnetic
    /// generalised forces `mean Q_a = (1/S) Σ_m g(τ_m) ∂Ψ/∂q_a(ξ_m)` to `mean_forces` (summed
    /// over the bogies). With several bogies `parts` are the row's bogie parts, each with its
    /// own coupling table; empty with one bogie (the row's table serves).
    fn new(
        (row_model, parts): (Maglev, Vec<Maglev>),
        speed: f64,
        gap: f64,
        (step, x_edge): (f64, f64),
        dofs: &[Dof],
        mean_forces: &mut [f64; 6],
        s_per: usize,
    ) -> (RowTerms, SteadyState) {
        let margin = (JET_INTERP_POINTS + 2) as f64 * step;
        let m_cut = (x_edge / step).floor() as usize;
        let m_cut = if m_cut as f64 * step > x_edge {
            m_cut - 1
        } else {
            m_cut
        };
        let table = FluxProfile::with_edge(
            &row_model,
            gap,
            step,
            x_edge + margin,
            dofs,
            JetOrder::Hessian,
        );
        // The same table, cut at the edge, serves the steady state.
        let cut_jets = (-(m_cut as i64)..=m_cut as i64)
            .map(|m| *table.at(m))
            .collect();
        let cut = FluxProfile::from_jets(gap, step, x_edge, m_cut, cut_jets);
        let (steady, pulse) = steady_from_profile(&row_model, speed, &cut, s_per);
        let ns = pulse.g.len() as i64;
        for m in -(m_cut as i64)..=m_cut as i64 {
            let k = m + pulse.k0 as i64;
            if (0..ns).contains(&k) {
                let jet = cut.at(m);
                for d in dofs {
                    mean_forces[d.index()] +=
                        pulse.g[k as usize] * jet.grad[d.index()] / s_per as f64;
                }
            }
        }
        let free = &row_model.vehicle.free_dofs;
        let (parts, couplings) = if parts.is_empty() {
            let couplings = vec![CouplingTable::new(&table, speed, free)];
            (vec![row_model], couplings)
        } else {
            let table_of = |part: &Maglev| {
                let t = FluxProfile::with_edge(
                    part,
                    gap,
                    step,
                    x_edge + margin,
                    dofs,
                    JetOrder::Hessian,
                );
                CouplingTable::new(&t, speed, free)
            };
            let couplings = parts.iter().map(table_of).collect();
            (parts, couplings)
        };
        let terms = RowTerms {
            parts,
            pulse,
            s_per,
            couplings,
        };
        (terms, steady)
    }
}

/// The key of [`WINDOW_MODES`]: the bits of the window matrix's entries, the number of rows
/// and the resistance.
type WindowKey = (Vec<u64>, usize, u64);

thread_local! {
    /// The last [`window_eigen`] on this thread and its key: the window depends on the gap only
    /// through its size (the influence edge), so the points of a curve or map repeat it.
    static WINDOW_MODES: std::cell::RefCell<Option<(WindowKey, ModalCircuits)>> =
        const { std::cell::RefCell::new(None) };
}

/// [`window_eigen_of`], memoised per thread by the content of its arguments ([`WINDOW_MODES`]):
/// a hit is the fresh decomposition to the bit (the same inputs), ~4 % of a heave Floquet
/// point saved.
fn window_eigen(window: Mat<f64>, n_rows: usize, resistance: f64) -> ModalCircuits {
    let n = window.nrows();
    let bits = (0..n * window.ncols())
        .map(|i| window[(i % n, i / n)].to_bits())
        .collect();
    let key = (bits, n_rows, resistance.to_bits());
    let hit = WINDOW_MODES.with_borrow(|m| {
        m.as_ref()
            .and_then(|(k, modes)| (*k == key).then(|| modes.clone()))
    });
    hit.unwrap_or_else(|| {
        let modes = window_eigen_of(window, n_rows, resistance);
        WINDOW_MODES.set(Some((key, modes.clone())));
        modes
    })
}

/// `L_w = V diag(ℓ) Vᵀ` of one row's window matrix, repeated block-diagonally for `n_rows`,
/// and the decay rates `-R / ℓ_m` ([`crate::effects::circuit::modal_decay`]).
fn window_eigen_of(window: Mat<f64>, n_rows: usize, resistance: f64) -> ModalCircuits {
    let n_per_row = window.nrows();
    let n_coils = n_rows * n_per_row;
    let Ok(eig) = window.self_adjoint_eigen(faer::Side::Lower) else {
        return ModalCircuits {
            v_inv: None,
            ..ModalCircuits::nan(n_coils)
        };
    };
    let (vectors, values) = (eig.U(), eig.S().column_vector());
    let mut v = Mat::zeros(n_coils, n_coils);
    let mut ell = Vec::with_capacity(n_coils);
    for r in 0..n_rows {
        let o = r * n_per_row;
        for i in 0..n_per_row {
            for j in 0..n_per_row {
                v[(o + i, o + j)] = vectors[(i, j)];
            }
        }
        ell.extend(values.iter().copied());
    }
    ModalCircuits {
        v,
        v_inv: None,
        decay: crate::effects::circuit::modal_decay(resistance, &ell),
        ell,
    }
}

/// The mechanics of the free dofs at the reference motion (`x = v t` at `gap`, no rotation),
/// trimmed: the gravity moment of an offset centre of mass joins the mean forces (trimmed with
/// them, `-∂V/∂q` at the reference attitude). Returns the mechanics, `K^mech` and `D^mech`.
fn reference_mechanics(
    model: &Maglev,
    speed: f64,
    gap: f64,
    dofs: &[Dof],
    mean_forces: &mut [f64; 6],
) -> (Mechanics, Mat<f64>, Mat<f64>) {
    let free = &model.vehicle.free_dofs;
    let (q_ref, qd_ref) = crate::effects::reference_motion(speed, gap);
    let mut mechanics = Mechanics::new(&model.vehicle, free, [0.0; 6]);
    let mut g = [0.0; 6];
    crate::effects::MechanicalEffect::add_force(&mechanics.gravity, &q_ref, &qd_ref, &mut g);
    for d in [Dof::Roll, Dof::Pitch] {
        if dofs.contains(&d) {
            mean_forces[d.index()] += g[d.index()];
        }
    }
    mechanics.trim.forces = reference_trim(free, mean_forces);
    if free.contains(&Dof::X) {
        // A free surge: the propulsion supplies the mean drag (magnetic and aerodynamic).
        let x = Dof::X.index();
        mechanics.trim.forces[x] = 0.0;
        let base = -mean_forces[x] + mechanics.aero.drag(speed);
        mechanics.set_operating_point(speed, base);
    }
    let (k, d) = mechanics.reference_jacobian(speed, gap);
    (mechanics, k, d)
}

impl<'a> LinearModel<'a> {
    /// Linearise `model` at `speed` (m/s) and `gap` (m): the window, one jet table and steady
    /// pulse per coil row ([`RowTerms::new`]), the window's eigen-decomposition, and the
    /// trimmed mechanics ([`reference_mechanics`]).
    pub fn new(model: &'a Maglev, speed: f64, gap: f64) -> LinearModel<'a> {
        Self::with_samples(model, speed, gap, table_samples(model.guideway.pitch))
    }

    /// As [`LinearModel::new`] with `s_per` samples per coil period in the jet table and the
    /// steady pulse (the reference: [`PULSE_SAMPLES`]).
    pub fn with_samples(model: &'a Maglev, speed: f64, gap: f64, s_per: usize) -> LinearModel<'a> {
        let p = model.guideway.pitch;
        let x_edge = model.influence_half_length(gap);
        let reach = (x_edge / p).ceil() as i64 + 1;
        let j_rear = -(reach + model.guideway.neighbour_mutuals.len() as i64);
        let n_per_row = (reach - j_rear + 1) as usize;
        let n_rows = model.n_rows();
        let window = model.guideway.window_matrix(n_per_row);
        let l_inv =
            crate::effects::inverse(&Mat::from_fn(n_per_row, n_per_row, |i, j| window[(i, j)]));
        let step = p / s_per as f64;
        let mut dofs = vec![Dof::X, Dof::Y, Dof::Z];
        dofs.extend(
            model
                .vehicle
                .free_dofs
                .iter()
                .copied()
                .filter(|d| d.is_rotation()),
        );
        let mut mean_forces = [0.0; 6];
        let bogies = model.vehicle.n_bogies();
        let (rows, states): (Vec<_>, Vec<_>) = (0..n_rows)
            .map(|r| {
                let grid = (step, x_edge);
                let parts = match bogies {
                    1 => Vec::new(),
                    _ => (0..bogies).map(|g| model.part(r, g)).collect(),
                };
                let row = model.row(r);
                RowTerms::new(
                    (row, parts),
                    speed,
                    gap,
                    grid,
                    &dofs,
                    &mut mean_forces,
                    s_per,
                )
            })
            .unzip();
        let parts = WindowParts {
            j_rear,
            n_per_row,
            n_circuits: n_rows * n_per_row,
            per_unit: 1,
            x_edge,
            current_jac: current_jacobian(model.guideway.resistance, &l_inv),
            l_inv,
            circuits: Circuits::Rows(rows),
            modal: window_eigen(window, n_rows, model.guideway.resistance),
            steady: SteadyState::sum_rows(states),
        };
        LinearModel::from_parts(model, speed, gap, &dofs, mean_forces, parts)
    }

    /// Linearise on the coil network `net` at `speed` (m/s) about the reference pose of
    /// height `z` (m), `y = 0`, no rotation ([`super::mesh_window`]): the window of units up to
    /// the network's influence edge ahead and the edge plus the coupled neighbours behind, the
    /// mesh jet table with Hessians in `x` and the free dofs, `L_w` and `R_w` of the window,
    /// their congruent modes, and the trimmed mechanics of `model`'s vehicle ([`reference_mechanics`]).
    /// A free surge is not linearised on a network (its `e_x = -R_w i0 / v` couples meshes):
    /// callers refuse it.
    #[track_caller]
    pub fn network(model: &'a Maglev, net: &NetworkModel, speed: f64, z: f64) -> LinearModel<'a> {
        assert!(
            !model.vehicle.free_dofs.contains(&Dof::X),
            "a free surge is not linearised on a coil network"
        );
        let p = net.pitch();
        let pose = Pose {
            q: [0.0, 0.0, z, 0.0, 0.0, 0.0],
        };
        let x_edge = net.influence_half_length(&pose);
        let reach = (x_edge / p).ceil() as i64 + 1;
        let j_rear = -(reach + net.unit.neighbours() as i64);
        let n_units = (reach - j_rear + 1) as usize;
        let mut dofs = vec![Dof::X];
        dofs.extend(model.vehicle.free_dofs.iter().copied());
        let mut mean_forces = [0.0; 6];
        let window = MeshWindow::new(net, speed, &pose, x_edge, &dofs, &mut mean_forces);
        let (l_w, r_w) = window.matrices(n_units);
        let n = l_w.nrows();
        let l_inv = crate::effects::inverse(&l_w);
        let modal = congruent_modes(&l_w, &r_w).unwrap_or_else(|| ModalCircuits::nan(n));
        let parts = WindowParts {
            j_rear,
            n_per_row: n,
            n_circuits: n,
            per_unit: window.n_mesh,
            x_edge,
            current_jac: mesh_current_jacobian(&r_w, &l_inv),
            l_inv,
            steady: window.steady.state.clone(),
            circuits: Circuits::Mesh(Box::new(window)),
            modal,
        };
        LinearModel::from_parts(model, speed, z, &dofs, mean_forces, parts)
    }

    /// The model from its window circuits and the trimmed mechanics ([`reference_mechanics`]).
    fn from_parts(
        model: &'a Maglev,
        speed: f64,
        gap: f64,
        dofs: &[Dof],
        mut mean_forces: [f64; 6],
        parts: WindowParts,
    ) -> LinearModel<'a> {
        let (mechanics, mechanical_stiffness, mechanical_damping) =
            reference_mechanics(model, speed, gap, dofs, &mut mean_forces);
        LinearModel {
            model,
            speed,
            gap,
            period: parts.circuits_pitch(model) / speed,
            layout: StateLayout::new(
                parts.n_circuits,
                &model.vehicle.free_dofs,
                mechanics.controller_states(),
            )
            .with_body(mechanics.body.as_ref().map_or(&[][..], |b| &b.free[..]))
            .with_bogies(mechanics.bogies),
            controller: mechanics.controller_jacobian(),
            mechanics,
            mechanical_stiffness,
            mechanical_damping,
            j_rear: parts.j_rear,
            n_per_row: parts.n_per_row,
            per_unit: parts.per_unit,
            x_edge: parts.x_edge,
            current_jac: parts.current_jac,
            l_inv: parts.l_inv,
            circuits: parts.circuits,
            modal: parts.modal,
            mean_forces,
            steady: parts.steady,
        }
    }

    /// Free pose coordinates, in state order.
    pub fn free(&self) -> &[Dof] {
        &self.layout.free
    }

    /// Number of window coils of all rows (`n_rows · n_per_row`).
    pub fn n_coils(&self) -> usize {
        self.layout.coils
    }

    /// Number of coil rows (1 on a network).
    pub fn n_rows(&self) -> usize {
        match &self.circuits {
            Circuits::Rows(rows) => rows.len(),
            Circuits::Mesh(_) => 1,
        }
    }

    /// Row (or mesh) and world coil (or unit) index `(r, j)` of window circuit `k`.
    fn coil_of(&self, k: usize) -> (usize, i64) {
        match &self.circuits {
            Circuits::Rows(_) => (
                k / self.n_per_row,
                self.j_rear + (k % self.n_per_row) as i64,
            ),
            Circuits::Mesh(w) => (k % w.n_mesh, self.j_rear + (k / w.n_mesh) as i64),
        }
    }

    /// Eigenvectors `V` (column `i` the `i`-th mode) and eigenvalues `ℓ` (H) of the window
    /// inductance matrix, `L_w = V diag(ℓ) Vᵀ` (on a network: `Vᵀ L_w V = diag(ℓ)`,
    /// [`super::mesh_window`]).
    pub fn window_modes(&self) -> (&Mat<f64>, &[f64]) {
        (&self.modal.v, &self.modal.ell)
    }

    /// `V⁻¹` of [`LinearModel::window_modes`]; `None` when `V` is orthogonal (coil rows).
    pub fn window_modes_inverse(&self) -> Option<&Mat<f64>> {
        self.modal.v_inv.as_ref()
    }

    /// Decay rates of the modal circuit currents (1/s): `-R / ℓ_m` for coil rows
    /// ([`crate::effects::circuit::modal_decay`]), `-ρ_m` on a network.
    pub fn window_decay(&self) -> &[f64] {
        &self.modal.decay
    }

    /// The inductance weighing the circuits' energy `½ L |δi|²` in the mode shares: the coil
    /// self inductance `L0`, on a network the mean diagonal of the unit's `L_mesh⁽⁰⁾` (H).
    pub fn circuit_inductance(&self) -> f64 {
        match &self.circuits {
            Circuits::Rows(_) => self.model.guideway.self_inductance,
            Circuits::Mesh(w) => w.net.unit.mean_mesh_inductance(),
        }
    }

    /// The largest steady circuit current (A): the scale of the perturbation currents.
    pub fn peak_current(&self) -> f64 {
        match &self.circuits {
            Circuits::Rows(_) => self
                .steady
                .pulse
                .iter()
                .fold(0.0_f64, |m, p| m.max(p.1.abs())),
            Circuits::Mesh(w) => w.peak_current(),
        }
    }

    /// Pitch of the guideway units (m).
    fn pitch(&self) -> f64 {
        match &self.circuits {
            Circuits::Rows(_) => self.model.guideway.pitch,
            Circuits::Mesh(w) => w.net.pitch(),
        }
    }

    /// The coefficients of [`LinearModel::fill_matrix`] at time `t` from the jet table by local
    /// Lagrange interpolation (10 points on the [`TABLE_SAMPLES`]-per-period grid, the rule of
    /// the steady pulse; at 256 samples it agrees with the direct jets to ~1e-13 of the peak,
    /// at 128 ~1e-10, ζ to 2.2e-10; on a network the case's samples per period), of the packed
    /// [`Coupling`]s of the table ([`CouplingTable`]). Circuits beyond the influence edge get
    /// zeros, as in the direct evaluation.
    pub fn coil_terms(&self, t: f64, out: &mut CoilTerms) {
        let (s_per, dt) = match &self.circuits {
            Circuits::Rows(rows) => (rows[0].s_per as i64, rows[0].pulse.dt),
            Circuits::Mesh(w) => (w.s_per as i64, w.pulses[0].dt),
        };
        // Grid position u = t / dt; the same fraction for every coil, row and pulse.
        let u = t / dt;
        let half = JET_INTERP_POINTS as i64 / 2 - 1;
        let base = u.floor() as i64 - half;
        let w = lagrange_weights::<JET_INTERP_POINTS>(u, base as f64);
        let p = self.pitch();
        let free = self.free();
        self.start_terms(out);
        for k in 0..self.n_coils() {
            let (r, j) = self.coil_of(k);
            let xi = self.speed * t - j as f64 * p;
            if xi.abs() > self.x_edge {
                self.add_outside(k, t, out);
                continue;
            }
            let m0 = base - j * s_per;
            let coupling = match &self.circuits {
                Circuits::Rows(rows) => {
                    let i0 = pulse_at(&rows[r].pulse, m0, &w);
                    for (g, table) in rows[r].couplings.iter().enumerate() {
                        let acc = table.interpolate(m0, &w);
                        let nf = table.nf;
                        let (b, rest) = acc.split_at(nf);
                        let (c, h) = rest.split_at(nf);
                        self.add_coil_with(k, i0, g * nf, (b, c, |a, bb| h[a * nf + bb]), out);
                    }
                    continue;
                }
                Circuits::Mesh(mw) => interpolated(
                    &mw.pulses[r],
                    |m| &mw.jets_at(m)[r],
                    m0,
                    &w,
                    self.speed,
                    free,
                ),
            };
            self.add_coil(k, coupling.0, 0, &coupling.1, out);
        }
    }

    /// Reset `out` to the coefficients without coils (the mechanical stiffness).
    fn start_terms(&self, out: &mut CoilTerms) {
        out.b.fill(0.0);
        out.e.fill(0.0);
        out.c.fill(0.0);
        out.k.copy_from(&self.mechanical_stiffness);
    }

    /// A coil beyond the influence edge has no flux coupling, but its steady current drives it
    /// when the surge is free ([`crate::effects::magnetic::surge_rate_emf`]).
    fn add_outside(&self, k: usize, t: f64, out: &mut CoilTerms) {
        if let Some(x) = self.layout.position_of(Dof::X) {
            let r = self.model.guideway.resistance;
            out.e[(k, x)] = surge_rate_emf(r, self.steady_current(k, t), self.speed);
        }
    }

    /// Enter window coil `k`'s coupling with the bogie whose coordinates start at column `o`
    /// and its steady current `i0` into `out`. The car body's coordinates (after the bogies')
    /// have no magnetic coupling: their columns stay zero.
    fn add_coil(&self, k: usize, i0: f64, o: usize, coupling: &Coupling, out: &mut CoilTerms) {
        let h = |a: usize, b: usize| coupling.h[a][b];
        self.add_coil_with(k, i0, o, (&coupling.b, &coupling.c, h), out);
    }

    /// [`LinearModel::add_coil`] of the coupling `(b, c, h)` (`h(a, b)` = `Coupling::h[a][b]`).
    #[inline]
    fn add_coil_with(
        &self,
        k: usize,
        i0: f64,
        o: usize,
        (cb, cc, ch): (&[f64], &[f64], impl Fn(usize, usize) -> f64),
        out: &mut CoilTerms,
    ) {
        let nf = self.layout.free.len();
        let r = self.model.guideway.resistance;
        for a in 0..nf {
            out.b[(k, o + a)] = cb[a];
            out.e[(k, o + a)] = if self.layout.free[a] == Dof::X {
                surge_rate_emf(r, i0, self.speed)
            } else {
                cb[a]
            };
            out.c[(k, o + a)] = cc[a];
            for b in 0..nf {
                out.k[(o + a, o + b)] += i0 * ch(a, b);
            }
        }
    }

    /// `A(t)` as [`LinearModel::fill_matrix`], with the flux jets interpolated
    /// ([`LinearModel::coil_terms`]) instead of evaluated.
    pub fn fill_matrix_interpolated(&self, t: f64, a: &mut [f64]) {
        let mut terms = CoilTerms::zeros(self.n_coils(), self.layout.nf());
        self.coil_terms(t, &mut terms);
        self.assemble(&terms, a);
    }

    /// State dimension `n + 2 n_f + n_c`.
    pub fn dim(&self) -> usize {
        self.layout.dim()
    }

    /// The model linearised.
    pub fn model(&self) -> &Maglev {
        self.model
    }

    /// Steady current of window circuit `k` at time `t` (A).
    pub fn steady_current(&self, k: usize, t: f64) -> f64 {
        let (r, j) = self.coil_of(k);
        let pulse = match &self.circuits {
            Circuits::Rows(rows) => &rows[r].pulse,
            Circuits::Mesh(w) => &w.pulses[r],
        };
        pulse.at(t - j as f64 * self.period)
    }

    /// Write `A(t)` (row-major, `dim x dim`) into `a`, the flux jets evaluated directly.
    pub fn fill_matrix(&self, t: f64, a: &mut [f64]) {
        let n = self.n_coils();
        let mut dofs = vec![Dof::X];
        dofs.extend(self.free().iter().copied().filter(|d| *d != Dof::X));
        let mut terms = CoilTerms::zeros(n, self.layout.nf());
        self.start_terms(&mut terms);
        for k in 0..n {
            let (r, j) = self.coil_of(k);
            let xi = self.speed * t - j as f64 * self.pitch();
            if xi.abs() > self.x_edge {
                self.add_outside(k, t, &mut terms);
                continue;
            }
            let i0 = self.steady_current(k, t);
            let jets = match &self.circuits {
                Circuits::Rows(rows) => rows[r]
                    .parts
                    .iter()
                    .map(|part| part.flux_at_offset(xi, self.gap, &dofs, JetOrder::Hessian))
                    .collect(),
                Circuits::Mesh(w) => vec![w.direct_jets(xi, &dofs)[r]],
            };
            for (g, jet) in jets.iter().enumerate() {
                let coupling = Coupling::of(jet, self.speed, self.free());
                self.add_coil(k, i0, g * self.free().len(), &coupling, &mut terms);
            }
        }
        self.assemble(&terms, a);
    }

    /// Write `A` (row-major) from the coefficients `terms`:
    ///
    /// ```text
    /// δi'  = -R L⁻¹ δi - L⁻¹ C δq - L⁻¹ E δq'       (circuit, magnetic flux rate)
    /// δq'' = M⁻¹ (Bᵀ δi + K δq + D δq' + H δs)     (magnetic force, K, D, H of the effects)
    /// δs'  = G δq'                                  (controller states)
    /// ```
    fn assemble(&self, terms: &CoilTerms, a: &mut [f64]) {
        let (n, nf, dim) = (self.n_coils(), self.layout.nf(), self.dim());
        let (b, e, c) = (&terms.b, &terms.e, &terms.c);
        a.iter_mut().for_each(|x| *x = 0.0);
        let np = self.n_per_row;
        for row in 0..n {
            // Block of this coil row in L_w^{-1}.
            let (o, lr) = (row / np * np, row % np);
            for lc in 0..np {
                a[row * dim + o + lc] = self.current_jac[(lr, lc)];
            }
            for ib in 0..nf {
                let (mut sc, mut sb) = (0.0, 0.0);
                for lk in 0..np {
                    sc += self.l_inv[(lr, lk)] * c[(o + lk, ib)];
                    sb += self.l_inv[(lr, lk)] * e[(o + lk, ib)];
                }
                a[row * dim + self.layout.pos(ib)] = -sc;
                a[row * dim + self.layout.vel(ib)] = -sb;
            }
        }
        let minv = &self.mechanics.mass_inv;
        let d = &self.mechanical_damping;
        for ia in 0..nf {
            a[self.layout.pos(ia) * dim + self.layout.vel(ia)] = 1.0;
            let row = self.layout.vel(ia) * dim;
            for k in 0..n {
                a[row + k] = (0..nf).map(|ic| minv[(ia, ic)] * b[(k, ic)]).sum();
            }
            for ib in 0..nf {
                a[row + self.layout.pos(ib)] =
                    (0..nf).map(|ic| minv[(ia, ic)] * terms.k[(ic, ib)]).sum();
                a[row + self.layout.vel(ib)] = (0..nf).map(|ic| minv[(ia, ic)] * d[(ic, ib)]).sum();
            }
            let (h, _) = &self.controller;
            for c in 0..self.layout.controllers {
                a[row + self.layout.ctrl(c)] = (0..nf).map(|ic| minv[(ia, ic)] * h[(ic, c)]).sum();
            }
        }
        let (_, g) = &self.controller;
        for c in 0..self.layout.controllers {
            for ib in 0..nf {
                a[self.layout.ctrl(c) * dim + self.layout.vel(ib)] = g[(c, ib)];
            }
        }
    }

    /// The map applied after each period: in every coil row the window shifts by one unit (the
    /// rear coil, or the rear unit's meshes, leave; circuits with zero perturbation current
    /// enter in front); mechanical states unchanged.
    pub fn shift_map(&self) -> Mat<f64> {
        let (n, dim, np, s) = (self.n_coils(), self.dim(), self.n_per_row, self.per_unit);
        Mat::from_fn(dim, dim, |row, col| {
            if row < n {
                if col == row + s && row % np + s < np {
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

/// The steady current `Σ_a w_a g(m0 + a)` by the interpolation weights `w` on the pulse
/// samples from `m0`.
#[inline]
fn pulse_at(pulse: &PulseGrid, m0: i64, w: &[f64; JET_INTERP_POINTS]) -> f64 {
    let ns = pulse.g.len() as i64;
    let mut i0 = 0.0;
    for (a, wa) in w.iter().enumerate() {
        i0 += wa * pulse.g[(m0 + a as i64 + pulse.k0 as i64).rem_euclid(ns) as usize];
    }
    i0
}

/// The steady current `Σ_a w_a g(m0 + a)` and the coupling `Σ_a w_a Coupling(jet(m0 + a))` of
/// one window circuit by the interpolation weights `w` on the table offsets from `m0`.
#[inline]
fn interpolated<'j>(
    pulse: &PulseGrid,
    jet: impl Fn(i64) -> &'j MutualJet,
    m0: i64,
    w: &[f64; JET_INTERP_POINTS],
    speed: f64,
    free: &[Dof],
) -> (f64, Coupling) {
    let ns = pulse.g.len() as i64;
    let mut coupling = Coupling::default();
    let mut i0 = 0.0;
    for (a, wa) in w.iter().enumerate() {
        let m = m0 + a as i64;
        i0 += wa * pulse.g[(m + pulse.k0 as i64).rem_euclid(ns) as usize];
        coupling.add_jet(*wa, jet(m), speed, free);
    }
    (i0, coupling)
}

/// The trim forces that hold the reference attitude: `-mean Q_a` for the free dofs other
/// than heave (module docs), zero otherwise.
pub fn reference_trim(free: &[Dof], mean_forces: &[f64; 6]) -> [f64; 6] {
    let mut trim = [0.0; 6];
    for d in free {
        if *d != Dof::Z {
            trim[d.index()] = -mean_forces[d.index()];
        }
    }
    trim
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::stability::floquet::{floquet_modes, MONODROMY_TOL};
    use crate::steady::{equilibrium_gap, Equilibrium};

    /// ζ of every mode with [`TABLE_SAMPLES`] against the 256-sample reference, default case at
    /// 2.5 m/s (the largest change measured, 2.2e-10), 3.5, 10 and 40 m/s, and the low-speed
    /// map's shortest coil (0.3 m, 0.4 m pitch) at 2.5 and 3.5 m/s; longer pitches than
    /// [`TABLE_COARSE_PITCH_M`] keep the reference.
    #[test]
    fn table_samples_keep_zeta() {
        assert_eq!(table_samples(0.6), TABLE_SAMPLES);
        assert_eq!(table_samples(1.5), PULSE_SAMPLES);
        let short = Case::default_case()
            .with_field("guideway.coil_length_m", 0.3)
            .unwrap();
        let cases = [
            (Case::default_case(), vec![2.5, 3.5, 10.0, 40.0]),
            (short, vec![2.5, 3.5]),
        ];
        for (case, speeds) in cases {
            table_samples_keep_zeta_on(&Maglev::from_case(&case), &speeds);
        }
    }

    /// A memoised window decomposition is the fresh one to the bit; another window (size or
    /// resistance) is not served from the memo.
    #[test]
    fn window_memo_is_the_fresh_decomposition() {
        let model = Maglev::from_case(&Case::default_case());
        let r = model.guideway.resistance;
        let bits = |m: &ModalCircuits| {
            let v = (0..m.v.nrows() * m.v.ncols()).map(|i| m.v[(i % m.v.nrows(), i / m.v.nrows())]);
            v.chain(m.ell.iter().copied())
                .chain(m.decay.iter().copied())
                .map(f64::to_bits)
                .collect::<Vec<_>>()
        };
        for (n, rows, res) in [
            (40, 1, r),
            (40, 1, r),
            (41, 1, r),
            (41, 2, r),
            (41, 2, 2.0 * r),
        ] {
            let window = || model.guideway.window_matrix(n);
            let memo = window_eigen(window(), rows, res);
            let fresh = window_eigen_of(window(), rows, res);
            assert_eq!(memo.v.nrows(), n * rows);
            assert_eq!(
                bits(&memo),
                bits(&fresh),
                "{n} coils, {rows} rows, R = {res}"
            );
        }
    }

    fn table_samples_keep_zeta_on(model: &Maglev, speeds: &[f64]) {
        let model = model.clone();
        for &speed in speeds {
            let Equilibrium::Found { gap, stiffness } = equilibrium_gap(&model, speed, 0.05, 0.5)
            else {
                panic!("no equilibrium at {speed} m/s");
            };
            let omega_ref = (stiffness / model.vehicle.mass).sqrt();
            let zeta = |s_per| {
                let lin = LinearModel::with_samples(&model, speed, gap, s_per);
                floquet_modes(&lin, omega_ref, MONODROMY_TOL).unwrap().modes
            };
            let (coarse, fine) = (zeta(TABLE_SAMPLES), zeta(PULSE_SAMPLES));
            assert_eq!(coarse.len(), fine.len());
            for (c, f) in coarse.iter().zip(&fine) {
                let d = (c.zeta - f.zeta).abs();
                assert!(
                    d < TABLE_ZETA_TOL,
                    "{} at {speed} m/s: ζ {} ({TABLE_SAMPLES}) vs {} ({PULSE_SAMPLES}), {d:e}",
                    c.dof,
                    c.zeta,
                    f.zeta
                );
            }
        }
    }
}
