//! The periodic steady state on any guideway unit, with mesh currents, by the spectral route.
//!
//! # Equations
//! The vehicle moves at `x = v t` with the rest of its pose held (`y`, `z`, angles). Units
//! repeat at the pitch `p`, so with `T = p / v` the steady mesh currents of unit `j` are
//! `i_j(t) = g(t − jT)` for one vector pulse `g` (one entry per mesh), and the mesh fluxes
//! are `φ_j(t) = φ(t − jT)` with `φ(τ) = Cᵀ Wᵀ Ψ_loop` of unit 0 with the vehicle at
//! `x = v τ` (module `magnets`). Kirchhoff's voltage law around the meshes of unit 0
//! (module `unit`) is
//! $$ R_{\rm mesh}\, g(t) + \sum_{m} B_m\, g'(t - mT) = e(t) = -v\,\partial_x \varphi(t),\quad
//!    B_m = L_{\rm mesh}^{(m)}\ (m \ge 0),\ L_{\rm mesh}^{(-m)\mathsf T}\ (m < 0). $$
//! On a ring of `N` units (period `N T`, `S` samples per coil period, `ns = N S` samples) the
//! Fourier coefficients solve exactly, bin by bin, the `n_mesh × n_mesh` complex systems
//! $$ \big(R_{\rm mesh} + i\omega_n \Lambda(\omega_n T)\big)\, G_n = E_n,\qquad
//!    \Lambda(\theta) = L^{(0)} + \sum_{m\ge1}\big(L^{(m)} e^{-im\theta} + L^{(m)\mathsf T} e^{im\theta}\big) $$
//! ([`super::unit::Unit::mesh_symbol`]; on `N` whole units `θ_n = 2πn/N` takes `N` values).
//! `Λ(−θ) = conj Λ(θ)`, so `G_{−n} = conj G_n` and `g` is real. The ring is as long as in
//! [`crate::steady::spectral`]: `N T ≥ 2 x_edge / v + τ_slow ln(1/tol)`, `τ_slow` the largest
//! eigenvalue of `R_mesh⁻¹ Λ(θ)` over `θ` (513 samples of `[0, π]`, as
//! [`crate::guideway::Guideway::slowest_time_constant`]), and the influence half-length
//! `x_edge` is where every loop's `Ψ_k²` has fallen below `tol` of its peak (the walk of
//! [`crate::model::Maglev::influence_half_length`], over loops). For one loop in one branch
//! every step is the scalar route's: the flat coil as a one-loop unit reproduces it.
//!
//! Forces are the exact generalised forces at constant currents,
//! `Q_a(t) = Σ_j g(t − jT)ᵀ ∂φ/∂q_a(t − jT)` (mesh flux jets, no differences): lift `Q_z`,
//! drag `−Q_x`, lateral `Q_y`. The mean resistive power is `(1/T) ∫ gᵀ R_mesh g dτ` over the
//! ring; by Parseval on the ring `F_d v = ⟨g, e⟩ = Σ_n G_nᴴ R G_n` (the inductive part
//! `i ω_n G_nᴴ Λ G_n` is imaginary), so the energy balance closes to round-off
//! ([`SteadyState::energy_residual`]).

use super::magnets::{half_extent_x, loop_flux_jets, mesh_flux_jets, MagnetCircuits, NetMagnet};
use super::unit::{inverse_cholesky_factor, Unit, UnitError, UnitOptions, UnitSpec};
use crate::case::Case;
use crate::geometry::{Dof, Pose};
use crate::inductance::{JetOrder, MutualJet};
use crate::steady::spectral::{
    bin_omega, fft_forward, fft_inverse, pulse_samples, smooth_ceil, MAX_RING_SAMPLES,
};
use crate::steady::SteadyState;
use crate::vehicle::Vehicle;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{c64, Mat, Side};
use num_complex::Complex64;
use rayon::prelude::*;

/// A guideway unit, the vehicle's magnets and the numerics of the steady state.
#[derive(Clone, Debug)]
pub struct NetworkModel {
    /// The unit, repeated at its pitch.
    pub unit: Unit,
    /// The magnets (body frame).
    pub magnets: Vec<NetMagnet>,
    /// Relative size of neglected influences (influence edge, ring wrap-around).
    pub tolerance: f64,
    /// Time samples per coil period `S`.
    pub samples_per_period: usize,
}

impl NetworkModel {
    /// Today's flat-coil case as a one-loop unit with the vehicle's magnets (row 0 of the
    /// guideway), with the case's coupling, tolerances and samples.
    pub fn flat(case: &Case) -> Result<NetworkModel, UnitError> {
        let opts = UnitOptions {
            coupling: case.guideway.coupling,
            tolerance: case.numerics.coupling_tolerance,
            close: None,
        };
        Ok(NetworkModel {
            unit: Unit::new(UnitSpec::flat_coil(&case.guideway), &opts)?,
            magnets: super::magnets::from_vehicle(&Vehicle::from_case(case)),
            tolerance: case.numerics.window_tolerance,
            samples_per_period: case.numerics.samples_per_period,
        })
    }

    /// Unit pitch `p` (m).
    pub fn pitch(&self) -> f64 {
        self.unit.spec.pitch
    }

    /// Half-length around the vehicle where a loop's flux matters (module docs) at `pose`
    /// (its x ignored) (m).
    pub fn influence_half_length(&self, pose: &Pose) -> f64 {
        let circuits = MagnetCircuits::new(&self.magnets);
        let psi2 = |xi: f64| {
            let mut at = *pose;
            at.q[0] = xi;
            loop_flux_jets(&self.unit, &circuits, 0, &at, &[], JetOrder::Value)
                .iter()
                .map(|j| j.value * j.value)
                .fold(0.0, f64::max)
        };
        let step = 0.25 * self.pitch();
        let reach = self
            .unit
            .spec
            .loops
            .iter()
            .map(|l| l.shape.center.x.abs() + 0.5 * l.shape.length_x)
            .fold(0.0, f64::max);
        let start = half_extent_x(&self.magnets) + reach;
        crate::model::influence_walk(psi2, start, step, self.tolerance)
    }

    /// The slowest free decay of the endless row of units: the largest eigenvalue of
    /// `R_mesh⁻¹ Λ(θ)` over 513 samples of `θ ∈ [0, π]` (s).
    pub fn slowest_time_constant(&self) -> f64 {
        let u = &self.unit;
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
}

/// Mesh flux jets of unit 0 at the offsets `ξ_m = m step`, `|ξ_m| ≤ x_edge`, the rest of the
/// pose held.
#[derive(Clone, Debug)]
pub struct MeshProfile {
    /// The pose (its x is the offset).
    pub pose: Pose,
    /// Offset step (m).
    pub step: f64,
    /// Influence half-length (m).
    pub x_edge: f64,
    /// Largest `|m|` kept.
    pub m_edge: usize,
    /// `jets[m + m_edge][q]`: mesh `q`'s flux jet at offset `m`.
    pub jets: Vec<Vec<MutualJet>>,
}

impl MeshProfile {
    /// The profile at `pose` with gradients (and Hessians with `JetOrder::Hessian`) in
    /// `dofs`, offsets evaluated in parallel (each independently: thread-count independent).
    pub fn new(
        model: &NetworkModel,
        pose: &Pose,
        step: f64,
        x_edge: f64,
        dofs: &[Dof],
        order: JetOrder,
    ) -> MeshProfile {
        let mut m_edge = (x_edge / step).floor().max(0.0) as usize;
        if m_edge as f64 * step > x_edge {
            m_edge = m_edge.saturating_sub(1);
        }
        let circuits = MagnetCircuits::new(&model.magnets);
        let e = m_edge as i64;
        let jets = (-e..=e)
            .into_par_iter()
            .map(|m| {
                let mut at = *pose;
                at.q[0] = m as f64 * step;
                let loops = loop_flux_jets(&model.unit, &circuits, 0, &at, dofs, order);
                mesh_flux_jets(&model.unit, &loops)
            })
            .collect();
        MeshProfile {
            pose: *pose,
            step,
            x_edge,
            m_edge,
            jets,
        }
    }

    /// The mesh jets at offset `m` (zero beyond the edge).
    pub fn at(&self, m: i64) -> Option<&[MutualJet]> {
        let i = m + self.m_edge as i64;
        (0..self.jets.len() as i64)
            .contains(&i)
            .then(|| self.jets[i as usize].as_slice())
    }
}

/// The ring of the spectral route at one speed (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshRing {
    /// Sample spacing (s).
    pub dt: f64,
    /// Index of `τ = 0`.
    pub k0: usize,
    /// Number of samples.
    pub ns: usize,
    /// Samples per coil period.
    pub s_per: usize,
}

impl MeshRing {
    /// As [`crate::steady::spectral::Ring::new`], with the unit's slowest time constant.
    pub fn new(model: &NetworkModel, speed: f64, x_edge: f64, s_per: usize) -> MeshRing {
        let p = model.pitch();
        let tail = model.slowest_time_constant() * (1.0 / model.tolerance).ln();
        let n_front = (x_edge / p).ceil() as usize + 1;
        let n_total = smooth_ceil(2 * n_front + ((tail * speed) / p).ceil() as usize + 1);
        MeshRing {
            dt: p / speed / s_per as f64,
            k0: n_front * s_per,
            ns: (n_total * s_per).min(MAX_RING_SAMPLES),
            s_per,
        }
    }
}

/// The steady state of a network with its mesh currents.
#[derive(Clone, Debug, serde::Serialize)]
pub struct NetworkSteady {
    /// Forces over one period, resistive power, ripple (its `gap` is the pose's z).
    pub state: SteadyState,
    /// The pose held (x: 0).
    pub pose: [f64; 6],
    /// Largest `|i_q|` of each mesh over the ring (A).
    pub peak_mesh_current: Vec<f64>,
    /// Mean generalised moments `Q_roll`, `Q_pitch`, `Q_yaw` (N m); 0 unless the profile has
    /// the rotations' gradients ([`network_steady_dofs`]).
    pub moments: [f64; 3],
}

impl NetworkSteady {
    /// Mean lift (N).
    pub fn lift(&self) -> f64 {
        self.state.mean_lift()
    }
    /// Mean drag (N).
    pub fn drag(&self) -> f64 {
        self.state.mean_drag()
    }
    /// Mean lateral force (N).
    pub fn lateral(&self) -> f64 {
        self.state.mean_lateral()
    }
}

/// The steady state at `speed` (m/s, > 0) with the rest of `pose` held (its x ignored), the
/// case's samples per period; gradients in x, y, z.
pub fn network_steady(model: &NetworkModel, speed: f64, pose: &Pose) -> NetworkSteady {
    network_steady_dofs(model, speed, pose, &[Dof::X, Dof::Y, Dof::Z])
}

/// As [`network_steady`] with the generalised forces of `dofs` (x is always included: it
/// drives the currents); with rotations the moments `Q_roll`, `Q_pitch`, `Q_yaw` are in
/// [`NetworkSteady::moments`] (the jets then go through the quadrature for every pair).
pub fn network_steady_dofs(
    model: &NetworkModel,
    speed: f64,
    pose: &Pose,
    dofs: &[Dof],
) -> NetworkSteady {
    let s_per = model.samples_per_period;
    let x_edge = model.influence_half_length(pose);
    let mut with_x = vec![Dof::X];
    with_x.extend(dofs.iter().copied().filter(|d| *d != Dof::X));
    let profile = MeshProfile::new(
        model,
        pose,
        model.pitch() / s_per as f64,
        x_edge,
        &with_x,
        JetOrder::Gradient,
    );
    steady_from_mesh_profile(model, speed, &profile, s_per)
}

/// Mesh currents `g_q[k]` on the ring driven by `e = −v ∂_x φ` of the profile (module docs).
pub fn mesh_currents(
    model: &NetworkModel,
    speed: f64,
    profile: &MeshProfile,
    ring: &MeshRing,
) -> Vec<Vec<f64>> {
    let u = &model.unit;
    let q = u.n_meshes();
    let (ns, k0) = (ring.ns, ring.k0 as i64);
    let mut bufs: Vec<Vec<Complex64>> = (0..q)
        .map(|mesh| {
            (0..ns)
                .map(|k| {
                    let e = profile
                        .at(k as i64 - k0)
                        .map_or(0.0, |j| -speed * j[mesh].grad[0]);
                    Complex64::new(e, 0.0)
                })
                .collect()
        })
        .collect();
    bufs.iter_mut().for_each(|b| fft_forward(ns, b));
    let period = ring.dt * ring.s_per as f64;
    let whole = ns.is_multiple_of(ring.s_per).then_some(ns / ring.s_per);
    let symbols: Vec<Mat<c64>> = match whole {
        Some(n) => (0..n)
            .map(|r| u.mesh_symbol(std::f64::consts::TAU * r as f64 / n as f64))
            .collect(),
        None => Vec::new(),
    };
    let mut lu = BinLu::new(q);
    for n in 0..ns {
        let omega = bin_omega(n, ns, ring.dt);
        let computed;
        let symbol = match whole {
            Some(units) => &symbols[n % units],
            None => {
                computed = u.mesh_symbol(omega * period);
                &computed
            }
        };
        if q == 1 {
            let z = Complex64::new(u.mesh_resistance[(0, 0)], omega * symbol[(0, 0)].re);
            bufs[0][n] /= z;
            continue;
        }
        lu.solve(&u.mesh_resistance, symbol, omega, &mut bufs, n);
    }
    let inv = 1.0 / ns as f64;
    bufs.into_iter()
        .map(|mut b| {
            fft_inverse(&mut b);
            b.iter().map(|c| c.re * inv).collect()
        })
        .collect()
}

/// The currents `G = (R_mesh + iω Λ)⁻¹ E` of the ring bins by faer's partial-pivot LU, in
/// place, with the impedance, pivots and scratch kept from bin to bin (the `n_mesh × n_mesh`
/// systems are small: allocating per bin cost a third of a steady state).
struct BinLu {
    /// The impedance, then its LU factors.
    z: Mat<c64>,
    /// `E`, then `G`.
    rhs: Mat<c64>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
    mem: MemBuffer,
}

impl BinLu {
    fn new(q: usize) -> BinLu {
        let par = faer::get_global_parallelism();
        let req = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, c64>(q, q, par, Default::default()),
            solve::solve_in_place_scratch::<usize, c64>(q, 1, par),
        ]);
        BinLu {
            z: Mat::zeros(q, q),
            rhs: Mat::zeros(q, 1),
            fwd: vec![0; q],
            bwd: vec![0; q],
            mem: MemBuffer::new(req),
        }
    }

    /// Bin `n` of the mesh spectra `bufs` (`E` in, `G` out) at `ω` with the symbol `Λ`;
    /// `NaN`s when the impedance is singular.
    fn solve(
        &mut self,
        resistance: &Mat<f64>,
        symbol: &Mat<c64>,
        omega: f64,
        bufs: &mut [Vec<Complex64>],
        n: usize,
    ) {
        let q = bufs.len();
        let par = faer::get_global_parallelism();
        for a in 0..q {
            for b in 0..q {
                self.z[(a, b)] =
                    c64::new(resistance[(a, b)], 0.0) + symbol[(a, b)] * c64::new(0.0, omega);
            }
            self.rhs[(a, 0)] = bufs[a][n];
        }
        let stack = MemStack::new(&mut self.mem);
        let (_, perm) = factor::lu_in_place(
            self.z.as_mut(),
            &mut self.fwd,
            &mut self.bwd,
            par,
            stack,
            Default::default(),
        );
        let lu = self.z.as_ref();
        solve::solve_in_place(lu, lu, perm, self.rhs.as_mut(), par, stack);
        let finite =
            (0..q).all(|a| self.rhs[(a, 0)].re.is_finite() && self.rhs[(a, 0)].im.is_finite());
        for (a, b) in bufs.iter_mut().enumerate() {
            b[n] = if finite {
                self.rhs[(a, 0)]
            } else {
                c64::new(f64::NAN, f64::NAN)
            };
        }
    }
}

/// The steady state at `speed` from a mesh profile on the grid `pitch / s_per` (gradients in
/// x, y, z needed).
pub fn steady_from_mesh_profile(
    model: &NetworkModel,
    speed: f64,
    profile: &MeshProfile,
    s_per: usize,
) -> NetworkSteady {
    let ring = MeshRing::new(model, speed, profile.x_edge, s_per);
    let g = mesh_currents(model, speed, profile, &ring);
    let (ns, k0) = (ring.ns, ring.k0 as i64);
    let mut forces = [vec![0.0; s_per], vec![0.0; s_per], vec![0.0; s_per]];
    let mut moments = [0.0; 3];
    let e = profile.m_edge as i64;
    for m in -e..=e {
        let k = m + k0;
        if !(0..ns as i64).contains(&k) {
            continue;
        }
        let jets = profile.at(m).unwrap_or(&[]);
        let s = m.rem_euclid(s_per as i64) as usize;
        for (mesh, jet) in jets.iter().enumerate() {
            let i = g[mesh][k as usize];
            for (a, f) in forces.iter_mut().enumerate() {
                f[s] += i * jet.grad[a];
            }
            for (a, q) in moments.iter_mut().enumerate() {
                *q += i * jet.grad[3 + a] / s_per as f64;
            }
        }
    }
    let r = &model.unit.mesh_resistance;
    let power: f64 = (0..ns)
        .map(|k| {
            (0..g.len())
                .map(|a| g[a][k] * (0..g.len()).map(|b| r[(a, b)] * g[b][k]).sum::<f64>())
                .sum::<f64>()
        })
        .sum::<f64>()
        / s_per as f64;
    let [qx, qy, qz] = forces;
    let drag = qx.iter().map(|v| -v).collect();
    let pulse = pulse_samples(&g[0], ring.dt, ring.k0);
    let period = model.pitch() / speed;
    let state =
        SteadyState::from_samples(speed, profile.pose.q[2], period, qz, drag, qy, pulse, power);
    let mut pose = profile.pose.q;
    pose[0] = 0.0;
    NetworkSteady {
        state,
        pose,
        peak_mesh_current: g
            .iter()
            .map(|gq| gq.iter().fold(0.0_f64, |m, v| m.max(v.abs())))
            .collect(),
        moments,
    }
}
