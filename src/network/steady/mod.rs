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
//!
//! The lift's height derivative is exact too ([`network_steady_with_slope`]): with the steady
//! currents linear in the EMF, `∂_z g` is the ring response to `−v ∂_x∂_z φ` (the same
//! impedances, [`mesh_responses`]), and
//! `dF_lift/dz = (1/T) ∫ Σ_j (∂_z g ᵀ ∂_z φ + gᵀ ∂_zz φ)(t − jT) dt`.
//!
//! Submodules: [`model`] (the unit, the magnets and the numerics; the influence edge and the
//! slowest free decay), [`profile`] (the mesh flux jets over the offsets), [`ring`] (the ring
//! and the bin-by-bin solve for the mesh currents), [`window`] (the moving-window route, an
//! independent check of this one).

pub mod heights;
pub mod model;
pub mod profile;
pub mod ring;
pub mod window;

pub use heights::HeightTable;
pub use model::NetworkModel;
pub use profile::{HeldProfile, MeshProfile};
pub use ring::{mesh_currents, mesh_responses, MeshRing};
pub use window::network_steady_window;

use crate::geometry::{Dof, Pose};
use crate::inductance::{JetOrder, MutualJet};
use crate::steady::spectral::pulse_samples;
use crate::steady::SteadyState;
use std::sync::Arc;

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
    /// `dF_lift/dz` at the pose (N/m), exact ([`network_steady_with_slope`]; `None` from the
    /// other routes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lift_slope: Option<f64>,
    /// The profile it came from, to the Floquet window's margin, to serve the routes at this
    /// pose again ([`network_steady_with_slope`]; `None` from the other routes).
    #[serde(skip)]
    pub held: Option<Arc<HeldProfile>>,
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
    let mut with_x = vec![Dof::X];
    with_x.extend(dofs.iter().copied().filter(|d| *d != Dof::X));
    let profile = case_grid_profile(model, pose, &with_x, JetOrder::Gradient);
    steady_from_mesh_profile(model, speed, &profile, model.samples_per_period)
}

/// The mesh profile at `pose` on the case's grid `p / S` to the influence edge there, with
/// derivatives in `dofs` to `order`.
fn case_grid_profile(
    model: &NetworkModel,
    pose: &Pose,
    dofs: &[Dof],
    order: JetOrder,
) -> MeshProfile {
    let step = model.pitch() / model.samples_per_period as f64;
    let x_edge = model.influence_half_length(pose);
    MeshProfile::new(model, pose, step, x_edge, dofs, order)
}

/// The steady state at `speed` (m/s, > 0) with the rest of `pose` held and its exact lift
/// slope [`NetworkSteady::lift_slope`] (module docs), the case's samples per period; the
/// profile is computed to the Floquet window's margin and held in
/// [`NetworkSteady::held`] (the steady state takes it to the edge: the same numbers).
pub fn network_steady_with_slope(model: &NetworkModel, speed: f64, pose: &Pose) -> NetworkSteady {
    let s_per = model.samples_per_period;
    let dofs = [Dof::X, Dof::Y, Dof::Z];
    let step = model.pitch() / s_per as f64;
    let held = HeldProfile::new(model, pose, step, &dofs, JetOrder::Hessian);
    // Its rows to its edge are the steady state's profile (what it serves at its own pose).
    let (profile, margin) = held.split_at_edge();
    let ring = MeshRing::new(model, speed, profile.x_edge, s_per);
    let drives: [fn(&MutualJet) -> f64; 2] = [|j| j.grad[0], |j| j.hess[0][2]];
    let mut currents = mesh_responses(model, speed, &profile, &ring, &drives);
    let g_z = currents.pop().unwrap_or_default();
    let g = currents.pop().unwrap_or_default();
    let mut steady = steady_from_currents(model, speed, &profile, &ring, &g);
    // dQ_z/dz = Σ_q (∂_z g_q ∂_z φ_q + g_q ∂_zz φ_q), summed as the mean lift is.
    let slope = ring_sum(&profile, &ring, |mesh, k, jet| {
        g_z[mesh][k] * jet.grad[2] + g[mesh][k] * jet.hess[2][2]
    });
    steady.lift_slope = Some(slope / s_per as f64);
    steady.held = Some(Arc::new(margin.rejoin(profile)));
    steady
}

/// `Σ_m Σ_q term(q, k0 + m, φ_q[m])` over the profile's offsets on the ring.
fn ring_sum(
    profile: &MeshProfile,
    ring: &MeshRing,
    term: impl Fn(usize, usize, &MutualJet) -> f64,
) -> f64 {
    let (ns, k0, e) = (ring.ns as i64, ring.k0 as i64, profile.m_edge as i64);
    (-e..=e)
        .filter(|m| (0..ns).contains(&(m + k0)))
        .map(|m| {
            let jets = profile.at(m).unwrap_or(&[]);
            let k = (m + k0) as usize;
            jets.iter()
                .enumerate()
                .map(|(mesh, jet)| term(mesh, k, jet))
                .sum::<f64>()
        })
        .sum()
}

/// The steady state at `speed` from a mesh profile on the grid `pitch / s_per` (gradients in
/// x, y, z needed).
pub fn steady_from_mesh_profile(
    model: &NetworkModel,
    speed: f64,
    profile: &MeshProfile,
    s_per: usize,
) -> NetworkSteady {
    steady_and_currents(model, speed, profile, s_per).0
}

/// [`steady_from_mesh_profile`] with its ring and the mesh currents `g[q][k]` on it.
pub fn steady_and_currents(
    model: &NetworkModel,
    speed: f64,
    profile: &MeshProfile,
    s_per: usize,
) -> (NetworkSteady, MeshRing, Vec<Vec<f64>>) {
    let ring = MeshRing::new(model, speed, profile.x_edge, s_per);
    let g = mesh_currents(model, speed, profile, &ring);
    let steady = steady_from_currents(model, speed, profile, &ring, &g);
    (steady, ring, g)
}

/// The forces, power and pulse of the mesh currents `g` on `ring` (module docs).
fn steady_from_currents(
    model: &NetworkModel,
    speed: f64,
    profile: &MeshProfile,
    ring: &MeshRing,
    g: &[Vec<f64>],
) -> NetworkSteady {
    let s_per = ring.s_per;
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
        lift_slope: None,
        held: None,
    }
}
