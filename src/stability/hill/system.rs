//! The discrete Hill matrix `T(s)` on the ring grid of the spectral steady state.
//!
//! Samples `τ_n = (n - k0) dt`, `n = 0..N S` (N coils on the ring, S samples per period, the
//! grid of [`crate::steady::steady_spectral_grid`]); DFT `X_l = Σ_n x_n e^{-2πi l n / (N S)}`, bin frequency
//! `ω_l = 2π l / (N S dt) = l Ω / N`, so multiplying by `e^{ikΩτ}` shifts a spectrum by `kN` bins
//! (times the phase `e^{-2πi k k0 / S}`). With `PA_a`, `VX_a` the DFTs of `Ψ_a` and `v Ψ_xa`
//! and `d = k - k'`:
//!
//! ```text
//! G[(a,k),(b,k')] = -(e^{2πi d k0 / S} / (S N S)) Σ_j conj(PA_a[j]) (VX_b + (s + ik'Ω) PB_b)[j + dN]
//!                                                   / D(s, ω_{j + kN}),
//! K_{ab,k}        = (1/S) Σ_n g_n Ψ_ab,n e^{-ikΩτ_n},
//! T(s)            = diag(m_a (s + ikΩ)² + c_a (s + ikΩ)) - G(s) - [K_{ab,k-k'}].
//! ```
//!
//! The sum over `j` runs over the bins where the flux spectra exceed [`SPECTRUM_CUTOFF`] of
//! their peak, and at most to `N S / 2 - 1 - K_max N` (so that shifted bins stay below the
//! Nyquist bin). The flux derivatives are cut to zero beyond the influence edge (as in
//! [`crate::stability::linear`]); the jump there (~1e-7 of the peak of `Ψ_z`) makes the spectra
//! decay only algebraically, below ~1e-7 of the peak, so with a cutoff of 1e-10 the whole band
//! was kept; at 1e-6 the band is 30-35 % narrower from 25 m/s up and ζ does not move (< 1e-13
//! at 5, 25, 60 m/s against 1e-10). ζ is unchanged from S = 32 to 256 (3e-13).
//!
//! Without a free surge the sums run on a shorter ring that holds only the flux derivatives'
//! window and the coil response's lags across it, with the same `G` to round-off
//! ([`super::spectra`]: ~6x fewer bins at 30 m/s).
//!
//! Cost: per evaluation of `T(s)`, `n_rows n_f² (2K + 1)²` complex dot products over the kept
//! bins (`u_k = conj(PA_a) / D_k` once per `k` and `a`, `VX_b + (s + ik'Ω) PB_b` once per `k'`
//! and `b`; real and imaginary parts stored apart so that the dot products vectorise), plus
//! the kernel (one FFT of each ring on the short ring). The last few matrices are kept: the
//! root, the branch, the participation and the truncation share ask for `T` at one root
//! several times, between the other roots' evaluations.
//!
//! On a coil network ([`HillSystem::network`], [`super::mesh`]) each mesh of unit 0 is sampled
//! as a coil is ([`sample_flux`], its jets the mesh flux jets, its current the steady mesh
//! current), `K_{ab,k}` sums over the meshes, and the rows of the sums are the unit's
//! mesh-circuit modes on the steady state's ring.
//!
//! Index of the unknown `p_{a,k}` in `T`: `(k + K) n_f + a` (harmonic-major).

use super::lu::Lu;
use super::memo::{Continued, Memo};
use super::spectra::{RingGrid, Spectra};
use crate::effects::magnetic::{surge_rate_emf, Coupling};
use crate::effects::Mechanics;
use crate::geometry::Dof;
use crate::inductance::{JetOrder, MutualJet};
use crate::model::Maglev;
use crate::network::steady::NetworkModel;
use crate::steady::profile::{mirror_images, FluxProfile};
use crate::steady::spectral::{pulse_from_profile, Ring};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use std::borrow::Cow;
use std::f64::consts::PI;

pub use super::spectra::{ROW_MIRROR_TOL, SPECTRUM_CUTOFF};

/// Precomputed spectra and stiffness coefficients of the Hill matrix at one speed and gap.
#[derive(Clone, Debug)]
pub struct HillSystem {
    /// Speed (m/s).
    pub speed: f64,
    /// Gap (m).
    pub gap: f64,
    /// Coil period T = p / v (s).
    pub period: f64,
    /// Coil-passing angular frequency Ω = 2π / T (rad/s).
    pub omega: f64,
    /// Free pose coordinates, in unknown order.
    pub free: Vec<Dof>,
    /// Largest harmonic truncation `K` the system was built for.
    pub k_max: usize,
    /// Coils on the ring `N`.
    pub ring_coils: usize,
    /// Samples per period `S`.
    pub samples_per_period: usize,
    /// Spectral half-width: bins `|j| <= cutoff` of the flux spectra are kept.
    pub cutoff: usize,
    /// Free dofs of a car body: mechanical unknowns after the bogie's, with no magnetic terms.
    pub body: Vec<Dof>,
    /// The vehicle has a car body (kept by [`HillSystem::restricted`] also when no body dof is
    /// kept: the bogie's heave still bounces on the secondary springs, [`super::initial_guesses`]).
    pub under_body: bool,
    /// On a coil network's mesh currents ([`HillSystem::network`]; kept by
    /// [`HillSystem::restricted`]): the dofs other than heave start from the coupled
    /// quasi-static modes and two dofs with one root fail the point ([`super`]).
    pub network: bool,
    /// Name of each unknown ([`HillSystem::name`]; kept by [`HillSystem::restricted`]).
    labels: Vec<String>,
    /// Mass, mechanical stiffness and damping of the free dofs, and a free surge.
    mechanics: MechanicalBlocks,
    /// The flux spectra of every coil row (rows are not coupled: `G` sums over them) and the
    /// coil response on their ring.
    spectra: Spectra,
    /// The same spectra on the steady state's ring for the averaged model (`K = 0`) when
    /// `spectra` are on the window ring: its `1 / D` on the kept bins directly, without the
    /// window kernel's two FFTs per evaluation (most of a `K = 0` evaluation; [`super::spectra`]:
    /// the same `G` to round-off and the bins dropped by the cutoff).
    averaged: Option<Spectra>,
    /// `K_{ab,k}` summed over the rows.
    stiffness: Vec<c64>,
    /// The last matrices formed (the root, branch, participation and truncation checks ask for
    /// `T` at one root several times).
    memo: Memo<MEMO_ENTRIES>,
    /// The last null vectors formed ([`super::branch::null_vector`]).
    pub(super) nulls: Memo<NULL_ENTRIES>,
    /// Roots continued from the averaged model ([`super::memo::Continued`]).
    pub(super) continued: Continued,
}

/// The mechanical terms of the Hill matrix at the reference motion.
#[derive(Clone, Debug)]
struct MechanicalBlocks {
    /// Free dofs of a car body.
    body: Vec<Dof>,
    /// Mass matrix `M` of the free dofs (row-major).
    masses: Vec<f64>,
    /// `K^mech`, `D^mech` of the mechanical effects (row-major; [`crate::effects::Mechanics`]).
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    /// Position of a free surge among the free dofs: its unknowns are the rate amplitudes
    /// `(s + ikΩ) p_{x,k}` (the position is neutral, [`crate::effects::magnetic`]), and the
    /// integral gain `k_i` of a speed loop, whose state `δs_k = -p_{x,k}` is eliminated.
    surge: Option<(usize, f64)>,
}

impl MechanicalBlocks {
    /// The mechanical effects at the reference motion, as in the linearisation; the controller
    /// state eliminated: `δs = G δq` (`δs' = G δq'`), a stiffness `H G` on `x`.
    fn of(mech: &Mechanics, speed: f64, gap: f64, free: &[Dof]) -> MechanicalBlocks {
        let (k_mech, d_mech) = mech.reference_jacobian(speed, gap);
        let nf = mech.nf();
        let (h, g) = mech.controller_jacobian();
        let surge = free.iter().position(|d| *d == Dof::X).map(|x| {
            let hg: f64 = (0..h.ncols()).map(|c| h[(x, c)] * g[(c, x)]).sum();
            (x, -hg)
        });
        let flat = |m: &faer::Mat<f64>| (0..nf * nf).map(|i| m[(i / nf, i % nf)]).collect();
        MechanicalBlocks {
            body: mech.body.as_ref().map_or(Vec::new(), |b| b.free.clone()),
            masses: flat(&mech.mass),
            stiffness: flat(&k_mech),
            damping: flat(&d_mech),
            surge,
        }
    }
}

impl MechanicalBlocks {
    /// The blocks of the unknowns `keep` (of `[free | body]`, `n_b` bogie dofs).
    fn restricted(&self, keep: &[usize], nb: usize) -> MechanicalBlocks {
        let nf = nb + self.body.len();
        let sub = |m: &Vec<f64>| -> Vec<f64> {
            keep.iter()
                .flat_map(|&a| keep.iter().map(move |&b| m[a * nf + b]))
                .collect()
        };
        MechanicalBlocks {
            body: keep
                .iter()
                .filter(|&&a| a >= nb)
                .map(|&a| self.body[a - nb])
                .collect(),
            masses: sub(&self.masses),
            stiffness: sub(&self.stiffness),
            damping: sub(&self.damping),
            surge: self
                .surge
                .and_then(|(x, ki)| keep.iter().position(|&a| a == x).map(|i| (i, ki))),
        }
    }
}

/// Matrices kept by the memo: a point asks for `T` at each of its roots from the ladder's
/// convergence check, the mode, its partner search and its participation, several roots
/// apart on one group's system (the two-row vehicle: 5 roots on 2 systems; with one entry
/// 7 of its ~220 evaluations at 30 m/s repeated an earlier one).
const MEMO_ENTRIES: usize = 8;

/// Null vectors kept ([`super::branch::null_vector`]): the roots of a group's dofs and the
/// partner searches' roots (their participation), several per dof.
const NULL_ENTRIES: usize = 16;

impl HillSystem {
    /// Build the spectra for truncations up to `k_max` at `speed` (m/s) and `gap` (m), sampling
    /// `s_per` points per coil period (the steady pulse is recomputed on that grid). One flux
    /// profile per coil row, all cut at the influence edge of the whole model (as the
    /// linearisation, [`crate::stability::linear`]), so that the rows share one ring.
    pub fn new(model: &Maglev, speed: f64, gap: f64, k_max: usize, s_per: usize) -> HillSystem {
        let mut dofs = vec![Dof::X];
        dofs.extend(
            model
                .vehicle
                .free_dofs
                .iter()
                .copied()
                .filter(|d| *d != Dof::X),
        );
        let step = model.guideway.pitch / s_per as f64;
        // The equilibrium's fine stage has walked the edge at this gap (memoised per thread).
        let x_edge = crate::steady::memo::influence_half_length(model, gap);
        // A row that is an earlier row's mirror image (a vehicle symmetric about y = 0) takes
        // that row's profile mirrored: the same jets to round-off, at half the cost.
        let rows = model.rows();
        let mut profiles: Vec<FluxProfile> = Vec::with_capacity(rows.len());
        for (r, row) in rows.iter().enumerate() {
            let profile = match (0..r).find(|&q| mirror_images(&rows[q], row)) {
                Some(q) => profiles[q].mirrored(),
                None => FluxProfile::with_edge(row, gap, step, x_edge, &dofs, JetOrder::Hessian),
            };
            profiles.push(profile);
        }
        Self::from_profiles(model, speed, &profiles, k_max, s_per)
    }

    /// As [`HillSystem::new`] from a flux profile (Hessians in x and the free dofs) of a
    /// one-row model whose grid step is `pitch / s_per` or an integer fraction of it (the
    /// profile is then subsampled).
    #[track_caller]
    pub fn from_profile(
        model: &Maglev,
        speed: f64,
        profile: &FluxProfile,
        k_max: usize,
        s_per: usize,
    ) -> HillSystem {
        Self::from_profiles(model, speed, std::slice::from_ref(profile), k_max, s_per)
    }

    /// As [`HillSystem::from_profile`] with one profile per coil row (row `r` of
    /// [`Maglev::rows`]), all with the same influence edge.
    #[track_caller]
    pub fn from_profiles(
        model: &Maglev,
        speed: f64,
        profiles: &[FluxProfile],
        k_max: usize,
        s_per: usize,
    ) -> HillSystem {
        assert!(
            4 * k_max < s_per,
            "HillSystem: {k_max} harmonics need more than {s_per} samples per period"
        );
        assert_eq!(
            profiles.len(),
            model.n_rows(),
            "HillSystem: one flux profile per coil row"
        );
        // The routes refuse several bogies before (`StabilityError::HillUnsupported`).
        assert_eq!(
            model.vehicle.n_bogies(),
            1,
            "HillSystem: one bogie (suspension.bogies = \"per_row\" is not on the Hill route)"
        );
        let gap = profiles[0].gap;
        let period = model.guideway.pitch / speed;
        let free = model.vehicle.free_dofs.clone();
        let (samples, stiffness, ring) = row_samples(model, speed, profiles, &free, k_max, s_per);
        let whole_ring = free.contains(&Dof::X);
        let spectra = Spectra::of(model, &samples, ring, k_max, whole_ring);
        let averaged = spectra
            .on_window_ring()
            .then(|| Spectra::of(model, &samples, ring, 0, true));
        let sys = Self::assemble(
            model,
            (speed, gap, period),
            spectra,
            stiffness,
            (k_max, s_per),
        );
        HillSystem { averaged, ..sys }
    }

    /// The Hill system on the mesh currents of the coil network `net` at `speed` (m/s) about
    /// height `z` (m), `y = 0`, no rotation ([`super::mesh`]), for truncations up to `k_max`
    /// with `s_per` samples per unit pitch; the mechanics of `model`'s vehicle. A free surge
    /// and several bogies are refused before (`StabilityError::HillUnsupported`).
    #[track_caller]
    pub fn network(
        model: &Maglev,
        net: &NetworkModel,
        speed: f64,
        z: f64,
        (k_max, s_per): (usize, usize),
    ) -> HillSystem {
        assert!(
            4 * k_max < s_per,
            "HillSystem: {k_max} harmonics need more than {s_per} samples per period"
        );
        assert!(
            model.vehicle.n_bogies() == 1 && !model.vehicle.free_dofs.contains(&Dof::X),
            "HillSystem::network: one bogie and no free surge"
        );
        let free = model.vehicle.free_dofs.clone();
        let (samples, stiffness, ring) =
            super::mesh::mesh_samples(net, speed, z, &free, (k_max, s_per));
        let spectra = Spectra::of_meshes(&net.unit, &samples, ring, k_max);
        let period = net.pitch() / speed;
        let sys = Self::assemble(
            model,
            (speed, z, period),
            spectra,
            stiffness,
            (k_max, s_per),
        );
        HillSystem {
            network: true,
            ..sys
        }
    }

    /// The system from its coupling spectra and `K_{ab,k}`, with the mechanics of `model`'s
    /// vehicle at `(speed, gap)` and the coil period.
    fn assemble(
        model: &Maglev,
        (speed, gap, period): (f64, f64, f64),
        spectra: Spectra,
        stiffness: Vec<c64>,
        (k_max, s_per): (usize, usize),
    ) -> HillSystem {
        let free = model.vehicle.free_dofs.clone();
        let mech = Mechanics::new(&model.vehicle, &free, [0.0; 6]);
        let mechanics = MechanicalBlocks::of(&mech, speed, gap, &free);
        HillSystem {
            speed,
            gap,
            period,
            omega: 2.0 * PI / period,
            k_max,
            ring_coils: spectra.coils,
            samples_per_period: s_per,
            cutoff: spectra.cutoff,
            body: mechanics.body.clone(),
            under_body: !mechanics.body.is_empty(),
            network: false,
            labels: (0..free.len() + mechanics.body.len())
                .map(|a| crate::effects::coordinate_name(&free, 1, &mechanics.body, a))
                .collect(),
            free,
            mechanics,
            spectra,
            averaged: None,
            stiffness,
            memo: Memo::default(),
            nulls: Memo::default(),
            continued: Continued::default(),
        }
    }

    /// Coil rows summed in each `G(s)` (mirror rows merged by [`HillSystem::restricted`]).
    pub fn coil_rows(&self) -> usize {
        self.spectra.n_rows()
    }

    /// Number of mechanical unknowns per harmonic `n_f`: the bogie's free dofs, then a car
    /// body's.
    pub fn n_free(&self) -> usize {
        self.free.len() + self.body.len()
    }

    /// Name of unknown `a`, as [`crate::effects::StateLayout::name`].
    pub fn name(&self, a: usize) -> String {
        self.labels[a].clone()
    }

    /// The system of the unknowns `keep` only (increasing indices into `[free | body]`, names
    /// kept): its `T(s)` is the principal submatrix of this one's, every entry formed by the
    /// same operations on the same data (the kept dofs' spectra with the same cutoff and
    /// kernel, [`Spectra::restricted`]), bit for bit, but that two rows whose kept spectra
    /// are `±` each other's are summed as one row counted twice (equal to
    /// [`super::spectra::ROW_MIRROR_TOL`]). For a group of unknowns that does not couple to
    /// the others ([`super::mirror`]).
    pub fn restricted(&self, keep: &[usize]) -> HillSystem {
        let nb = self.free.len();
        let bogie: Vec<usize> = keep.iter().copied().filter(|&a| a < nb).collect();
        let w = 4 * self.k_max + 1;
        let stiffness = bogie
            .iter()
            .flat_map(|&a| bogie.iter().map(move |&b| (a * nb + b) * w))
            .flat_map(|start| self.stiffness[start..start + w].iter().copied())
            .collect();
        let mechanics = self.mechanics.restricted(keep, nb);
        HillSystem {
            speed: self.speed,
            gap: self.gap,
            period: self.period,
            omega: self.omega,
            free: bogie.iter().map(|&a| self.free[a]).collect(),
            k_max: self.k_max,
            ring_coils: self.ring_coils,
            samples_per_period: self.samples_per_period,
            cutoff: self.cutoff,
            body: mechanics.body.clone(),
            under_body: self.under_body,
            network: self.network,
            labels: keep.iter().map(|&a| self.labels[a].clone()).collect(),
            mechanics,
            spectra: self.spectra.restricted(&bogie),
            averaged: self.averaged.as_ref().map(|a| a.restricted(&bogie)),
            stiffness,
            memo: Memo::default(),
            nulls: Memo::default(),
            continued: Continued::default(),
        }
    }

    /// Entry `(a, b)` of the mass matrix of the unknowns (kg, kg m, kg m²).
    pub fn mass_entry(&self, a: usize, b: usize) -> f64 {
        self.mechanics.masses[a * self.n_free() + b]
    }

    /// Generalised mass of free dof `a` (kg or kg m²): the diagonal of the mass matrix.
    pub fn mass(&self, a: usize) -> f64 {
        self.mechanics.masses[a * self.n_free() + a]
    }

    /// `K^mech_ab` of the mechanical effects (N/m).
    pub fn mechanical_stiffness(&self, a: usize, b: usize) -> f64 {
        self.mechanics.stiffness[a * self.n_free() + b]
    }

    /// Steady-current stiffness coefficient `K_{ab,k}` (N/m), `|k| <= 2 k_max`.
    pub fn stiffness(&self, a: usize, b: usize, k: i64) -> c64 {
        let w = 4 * self.k_max + 1;
        self.stiffness[(a * self.free.len() + b) * w + (k + 2 * self.k_max as i64) as usize]
    }

    /// The Hill matrix `T(s)` truncated at `|k| <= harmonics`, row-major, dimension
    /// `n_f (2K + 1)`: the stiffness blocks `-K_{ab,k-k'}`, the coils' `-G(s)`
    /// ([`Spectra::add_coupling`]), the mechanical blocks on the diagonal and a free surge's
    /// columns per unit rate.
    #[track_caller]
    pub fn matrix(&self, s: c64, harmonics: usize) -> Vec<c64> {
        assert!(
            harmonics <= self.k_max,
            "HillSystem::matrix: K = {harmonics} > k_max = {}",
            self.k_max
        );
        if let Some(t) = self.memo.get(s, harmonics) {
            return t;
        }
        let mut t = self.stiffness_blocks(harmonics);
        let nf = self.n_free();
        let geometry = (nf, self.free.len(), harmonics);
        let spectra = match (&self.averaged, harmonics) {
            (Some(averaged), 0) => averaged,
            _ => &self.spectra,
        };
        spectra.add_coupling(&mut t, s, self.omega, geometry);
        self.add_mechanics(&mut t, s, harmonics);
        self.surge_columns(&mut t, s, harmonics);
        self.memo.put(s, harmonics, &t);
        t
    }

    /// `-K_{ab,k-k'}` on the bogie's unknowns, zero elsewhere.
    fn stiffness_blocks(&self, harmonics: usize) -> Vec<c64> {
        let (nf, nb, kk) = (self.n_free(), self.free.len(), harmonics as i64);
        let dim = nf * (2 * harmonics + 1);
        let mut t = vec![c64::new(0.0, 0.0); dim * dim];
        let idx = |k: i64, a: usize| (k + kk) as usize * nf + a;
        for k in -kk..=kk {
            for kp in -kk..=kk {
                for a in 0..nb {
                    for b in 0..nb {
                        t[idx(k, a) * dim + idx(kp, b)] = -self.stiffness(a, b, k - kp);
                    }
                }
            }
        }
        t
    }

    /// Inertia and the mechanical effects: `M s_k² - D s_k - K^mech` on the block `(k, k)`.
    fn add_mechanics(&self, t: &mut [c64], s: c64, harmonics: usize) {
        let (nf, kk) = (self.n_free(), harmonics as i64);
        let dim = nf * (2 * harmonics + 1);
        let m = &self.mechanics;
        for k in -kk..=kk {
            let sk = s + c64::new(0.0, k as f64 * self.omega);
            let base = (k + kk) as usize * nf;
            for a in 0..nf {
                for b in 0..nf {
                    let ab = a * nf + b;
                    t[(base + a) * dim + base + b] +=
                        m.masses[ab] * sk * sk - m.damping[ab] * sk - m.stiffness[ab];
                }
            }
        }
    }

    /// A free surge's unknown is `w = (s + ik'Ω) p_{x,k'}`: every entry of its column carries
    /// that factor (no position terms; the circuits' rate term is `s_k'` times the surge
    /// coefficient); the speed loop's `k_i p_x = k_i w / s_k` on the diagonal.
    fn surge_columns(&self, t: &mut [c64], s: c64, harmonics: usize) {
        let Some((x, ki)) = self.mechanics.surge else {
            return;
        };
        let (nf, kk) = (self.n_free(), harmonics as i64);
        let dim = nf * (2 * harmonics + 1);
        for kp in -kk..=kk {
            let sk = s + c64::new(0.0, kp as f64 * self.omega);
            let col = (kp + kk) as usize * nf + x;
            for row in 0..dim {
                t[row * dim + col] /= sk;
            }
            t[col * dim + col] += ki / sk;
        }
    }

    /// Free-dof index of a free surge, if any.
    pub fn surge_index(&self) -> Option<usize> {
        self.mechanics.surge.map(|(x, _)| x)
    }

    /// The start of the surge root: `T_xx(s) ≈ m s + d + k_i / s` near the axis, `d` from the
    /// averaged model at a small real `s` (module docs of [`super`]); the root of
    /// `m s² + d s + k_i` with `Im s >= 0`, or `-d/m` without a speed loop.
    ///
    /// Without a speed loop the quadratic's other root is `s = 0`, the neutral position that
    /// the rate unknowns remove: there every surge column is `0/0` (`surge_columns`)
    /// and `T` is NaN. The root `(-d + √(d²)) / 2m` is that one whenever `Re d > 0` (the
    /// drag rising with speed, the gap's coupling making the surge unstable below ~7 m/s on
    /// the report's two-SCM case): the secant started at `s = 0` and failed with a NaN
    /// residual (5.1-6.8 m/s), or met a round-off imaginary part ~1e-33 and converged by
    /// luck. The nonzero root `-d/m` is taken then.
    pub fn surge_start(&self) -> Option<c64> {
        let (x, ki) = self.mechanics.surge?;
        let nf = self.n_free();
        let probe = c64::new(-1e-6, 0.0);
        let t = self.matrix(probe, 0);
        let m = self.mass(x);
        let d = t[x * nf + x] - m * probe - ki / probe;
        let disc = (d * d - 4.0 * m * ki).sqrt();
        let (r, other) = ((-d + disc) / (2.0 * m), (-d - disc) / (2.0 * m));
        let r = if ki == 0.0 && r.norm() < other.norm() {
            other
        } else {
            r
        };
        Some(if r.im < 0.0 { r.conj() } else { r })
    }

    /// Characteristic function `det T(s) / det T_rr(s)` (the determinant of the Schur
    /// complement `S = T_cc - T_cr T_rr⁻¹ T_rc` onto the central harmonic `k = 0`, formed
    /// directly: `det T` alone overflows for several dofs, ~`(m |s|²)^{n_f (2K+1)}`) and the
    /// scale `Π_a m_a |s|²` of its terms.
    pub fn characteristic(&self, s: c64, harmonics: usize) -> (c64, f64) {
        let nf = self.n_free();
        let dim = nf * (2 * harmonics + 1);
        let t = self.matrix(s, harmonics);
        let centre: Vec<usize> = (harmonics * nf..(harmonics + 1) * nf).collect();
        let outer: Vec<usize> = (0..dim).filter(|&i| i / nf != harmonics).collect();
        let block = |rows: &[usize], cols: &[usize]| {
            Mat::from_fn(rows.len(), cols.len(), |i, j| t[rows[i] * dim + cols[j]])
        };
        let mut schur = block(&centre, &centre);
        if !outer.is_empty() {
            let x = block(&outer, &outer)
                .partial_piv_lu()
                .solve(block(&outer, &centre));
            schur -= block(&centre, &outer) * x;
        }
        let f = Lu::of(&schur).determinant();
        // A free surge's column is per unit rate: its terms scale as `m |s|`.
        let scale = (0..nf)
            .map(|a| match self.surge_index() {
                Some(x) if x == a => self.mass(a) * s.norm(),
                _ => self.mass(a) * s.norm_sqr(),
            })
            .product::<f64>()
            .max(f64::MIN_POSITIVE);
        (f, scale)
    }
}

/// The stride that subsamples `profile` to the grid `pitch / s_per`, when its step divides
/// that grid step (to 1e-9 relative).
pub fn grid_stride(model: &Maglev, profile: &FluxProfile, s_per: usize) -> Option<usize> {
    let ratio = model.guideway.pitch / s_per as f64 / profile.step;
    let stride = ratio.round();
    (stride >= 1.0 && (ratio - stride).abs() < 1e-9).then_some(stride as usize)
}

/// Every `stride`-th jet of `profile` (same offsets, grid `stride` times coarser).
fn subsample(profile: &FluxProfile, stride: usize) -> Cow<'_, FluxProfile> {
    if stride == 1 {
        return Cow::Borrowed(profile);
    }
    let m_edge = profile.m_edge / stride;
    let jets = (-(m_edge as i64)..=m_edge as i64)
        .map(|m| *profile.at(m * stride as i64))
        .collect();
    Cow::Owned(FluxProfile::from_jets(
        profile.gap,
        profile.step * stride as f64,
        profile.x_edge,
        m_edge,
        jets,
    ))
}

/// Samples of `Ψ_a`, `v Ψ_xa` and the circuits' rate coefficients of every coil row (row `r`
/// of [`Maglev::rows`] from `profiles[r]`) on their shared ring, their stiffness coefficients
/// `K_{ab,k}` summed over the rows, and the ring (asserted equal across rows: same influence
/// edge).
fn row_samples(
    model: &Maglev,
    speed: f64,
    profiles: &[FluxProfile],
    free: &[Dof],
    k_max: usize,
    s_per: usize,
) -> (Vec<FluxSamples>, Vec<c64>, RingGrid) {
    let mut rows: Vec<FluxSamples> = Vec::with_capacity(profiles.len());
    let mut stiffness: Vec<c64> = Vec::new();
    let mut ring: Option<RingGrid> = None;
    let models = model.rows();
    for (r, (profile, row_model)) in profiles.iter().zip(&models).enumerate() {
        // A mirror image of an earlier row with that row's profile mirrored (as
        // `HillSystem::new` builds it): its samples are that row's, signed (the steady pulse
        // is the same, the flux value being even), and so are its K_{ab,k}.
        let image = (0..r).find(|&q| {
            mirror_images(&models[q], row_model) && profiles[q].mirrored().jets() == profile.jets()
        });
        if let Some(q) = image {
            let samples = rows[q].mirrored(free, k_max);
            stiffness
                .iter_mut()
                .zip(&samples.stiffness)
                .for_each(|(a, b)| *a += b);
            rows.push(samples);
            continue;
        }
        let Some(stride) = grid_stride(model, profile, s_per) else {
            panic!(
                "HillSystem: profile step {} does not divide the grid step",
                profile.step
            )
        };
        let sub = subsample(profile, stride);
        let grid = pulse_from_profile(row_model, speed, &sub, s_per);
        let r = row_model.guideway.resistance;
        let jet_at = |m: i64| Some(sub.at(m));
        let currents = (grid.g.as_slice(), grid.k0);
        let mut samples = sample_flux(jet_at, sub.m_edge, speed, free, currents, (s_per, k_max));
        if let Some(x) = free.iter().position(|d| *d == Dof::X) {
            // The surge's circuit coefficient is the steady current's, over the whole ring.
            samples.rate[x] = grid
                .g
                .iter()
                .map(|g| surge_rate_emf(r, *g, speed))
                .collect();
        }
        if stiffness.is_empty() {
            stiffness = samples.stiffness.clone();
        } else {
            stiffness
                .iter_mut()
                .zip(&samples.stiffness)
                .for_each(|(a, b)| *a += b);
        }
        let here = RingGrid {
            ring: Ring {
                dt: grid.dt,
                k0: grid.k0,
                ns: grid.g.len(),
                s_per,
            },
            m_edge: sub.m_edge,
        };
        if let Some(first) = ring {
            assert_eq!(
                (first.ring.ns, first.ring.k0, first.m_edge),
                (here.ring.ns, here.ring.k0, here.m_edge),
                "HillSystem: the rows' profiles must share one ring (same influence edge)"
            );
        } else {
            ring = Some(here);
        }
        rows.push(samples);
    }
    (rows, stiffness, ring.expect("at least one coil row"))
}

/// Samples of `Ψ_a`, `v Ψ_xa` and `g Ψ_ab` on the ring (zero outside the influence region
/// but for a free surge's rate coefficient, which is the steady current's).
pub(super) struct FluxSamples {
    pub(super) psi: Vec<Vec<f64>>,
    pub(super) rate: Vec<Vec<f64>>,
    pub(super) vx: Vec<Vec<f64>>,
    /// `K_{ab,k}`, layout `[(a n_f + b)(4K + 1) + k + 2K]`.
    pub(super) stiffness: Vec<c64>,
}

impl FluxSamples {
    /// The samples of the mirror image under `y -> -y` ([`FluxProfile::mirrored`]): `y`, roll
    /// and yaw's signed, `K_{ab,k}` by both signs (exact).
    fn mirrored(&self, free: &[Dof], k_max: usize) -> FluxSamples {
        let sign = |d: Dof| match d {
            Dof::Y | Dof::Roll | Dof::Yaw => -1.0,
            _ => 1.0,
        };
        let signed = |xs: &Vec<Vec<f64>>| -> Vec<Vec<f64>> {
            xs.iter()
                .zip(free)
                .map(|(x, d)| x.iter().map(|v| sign(*d) * v).collect())
                .collect()
        };
        let (nf, w) = (free.len(), 4 * k_max + 1);
        let stiffness = self
            .stiffness
            .iter()
            .enumerate()
            .map(|(i, k)| sign(free[i / w / nf]) * sign(free[(i / w) % nf]) * k)
            .collect();
        FluxSamples {
            psi: signed(&self.psi),
            rate: signed(&self.rate),
            vx: signed(&self.vx),
            stiffness,
        }
    }
}

/// Flux derivatives of one circuit of unit 0 (a coil row's coil, a network's mesh) along the
/// passage, its jet at offset `m` being `jet_at(m)` for `|m| <= m_edge` (zero beyond), and
/// the stiffness coefficients `K_{ab,k}` of its steady current `g` on the ring (`τ = 0` at
/// sample `k0`).
pub(super) fn sample_flux<'j>(
    jet_at: impl Fn(i64) -> Option<&'j MutualJet>,
    m_edge: usize,
    speed: f64,
    free: &[Dof],
    (g, k0): (&[f64], usize),
    (s_per, k_max): (usize, usize),
) -> FluxSamples {
    let (ns, nf) = (g.len(), free.len());
    let mut psi = vec![vec![0.0; ns]; nf];
    let mut vx = vec![vec![0.0; ns]; nf];
    let mut rate = vec![vec![0.0; ns]; nf];
    let w = 4 * k_max + 1;
    let mut stiffness = vec![c64::new(0.0, 0.0); nf * nf * w];
    let m_edge = m_edge as i64;
    // Phases e^{-2πi k m / S} depend on m mod S only.
    let phases: Vec<c64> = (0..s_per)
        .map(|r| c64::from_polar(1.0, -2.0 * PI * r as f64 / s_per as f64))
        .collect();
    let mut at_tau = vec![c64::new(0.0, 0.0); w];
    for tau_steps in -m_edge..=m_edge {
        let n = tau_steps + k0 as i64;
        if n < 0 || n >= ns as i64 {
            continue;
        }
        let n = n as usize;
        let Some(jet) = jet_at(tau_steps) else {
            continue;
        };
        let coupling = Coupling::of(jet, speed, free);
        // This sample's phases e^{-2πi k τ / T}, k = -2K..=2K (index k + 2K).
        for (h, p) in at_tau.iter_mut().enumerate() {
            let k = h as i64 - 2 * k_max as i64;
            *p = phases[(k * tau_steps).rem_euclid(s_per as i64) as usize];
        }
        for a in 0..nf {
            psi[a][n] = coupling.b[a];
            if free[a] != Dof::X {
                rate[a][n] = coupling.b[a];
            }
            vx[a][n] = coupling.c[a];
            for b in 0..nf {
                let gh = g[n] * coupling.h[a][b] / s_per as f64;
                let coefficients = &mut stiffness[(a * nf + b) * w..(a * nf + b + 1) * w];
                for (kc, p) in coefficients.iter_mut().zip(&at_tau) {
                    *kc += gh * p;
                }
            }
        }
    }
    FluxSamples {
        psi,
        rate,
        vx,
        stiffness,
    }
}
