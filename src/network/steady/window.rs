//! The moving-window route to a network's steady state, independent of the spectral route of
//! module [`super`] (no ring, no Fourier transform, no mesh profile: the jets at every time
//! evaluated directly), as [`crate::steady::window`] is for the coil rows.
//!
//! # Equations
//! Keep the units `j = j_rear ..= j_front` around the vehicle for one period `t ∈ [0, T)`
//! (vehicle at `x = v t`, unit `j` at `x = j p`), `n_u` units of `n_mesh` meshes. With the pose
//! held the window's mesh currents obey `L_w i' + R_w i = u(t)`, `u = −v ∂_x φ` of each unit's
//! mesh fluxes at the offset `v t − j p` ([`crate::network::magnets::mesh_flux_jets`]),
//! `L_w` the block-Toeplitz window inductance and `R_w = diag(R_mesh, …)`. The congruence
//! `Vᵀ L_w V = ℓ₀ I`, `Vᵀ R_w V = ℓ₀ diag(ρ)`
//! ([`crate::network::unit::congruence::congruent_modes`]) decouples the modal currents
//! `z = V⁻¹ i`: `z_m' = −ρ_m z_m + (Vᵀ u)_m / ℓ₀`, integrated exactly over each sample
//! interval (the exponential times a Gauss-Legendre quadrature of the forcing,
//! [`QUAD_POINTS`] points). After one period the window moves by one unit: the rear unit's
//! `n_mesh` currents leave and a unit with zero currents enters in front (the shift `S`,
//! `(S x)_a = x_{a + n_mesh}`). The periodic orbit is the fixed point `i0 = S (Φ i0 + b)`,
//! `Φ = V e^{−ρT} V⁻¹`, `b` the currents after a period from zero: one linear solve. The
//! window reaches `τ_slow ln(1/tol) v` behind the influence edge (and the coupling's reach),
//! so the unit that leaves carries no current worth counting.
//!
//! Forces at the samples are `Σ_k i_k ∂φ_k/∂q_a`, the resistive power `(1/S) Σ_s iᵀ R_w i`,
//! and the pulse mesh 0's current of every unit at `t − jT`: the same outputs as the spectral
//! route, which they match to the window tolerance (`tests/network.rs`).

use super::{NetworkModel, NetworkSteady};
use crate::geometry::{Dof, Pose};
use crate::inductance::JetOrder;
use crate::network::magnets::{loop_flux_jets, mesh_flux_jets, MagnetCircuits};
use crate::network::unit::congruence::congruent_modes;
use crate::quadrature::gauss_legendre;
use crate::steady::window::shifted_fixed_point;
use crate::steady::SteadyState;
use faer::{Col, Mat};

/// Gauss-Legendre points per sample interval for the forcing integrals (as the coil rows'
/// window route).
pub const QUAD_POINTS: usize = 8;

/// The steady state at `speed` (m/s, > 0) with the rest of `pose` held (its x ignored), by the
/// moving window (module docs), the case's samples per period; `NaN`s when the window's
/// matrices cannot be decomposed.
pub fn network_steady_window(model: &NetworkModel, speed: f64, pose: &Pose) -> NetworkSteady {
    let w = MeshWindowRun::new(model, speed, pose);
    let n = w.n_units * w.q;
    let (l_w, r_w) = (w.model.unit.mesh_window_matrix(w.n_units), w.resistance());
    let Some(modes) = congruent_modes(&l_w, &r_w) else {
        return w.steady_state(&vec![Col::full(n, f64::NAN); w.s_per]);
    };
    let v_inv = modes
        .v_inv
        .clone()
        .unwrap_or_else(|| modes.v.transpose().to_owned());
    let rho: Vec<f64> = modes.decay.iter().map(|d| -d).collect();
    let increments = w.modal_increments(&modes.v, modes.ell[0], &rho);
    let step_decay: Vec<f64> = rho.iter().map(|r| (-r * w.dt).exp()).collect();
    let propagate = |z0: Col<f64>, record: &mut dyn FnMut(usize, &Col<f64>)| {
        let mut z = z0;
        for (s, inc) in increments.iter().enumerate() {
            record(s, &z);
            z = Col::from_fn(n, |m| z[m] * step_decay[m] + inc[m]);
        }
        z
    };
    let beta = propagate(Col::zeros(n), &mut |_, _| {});
    let period_decay: Vec<f64> = rho.iter().map(|r| (-r * w.period).exp()).collect();
    let scaled = Mat::from_fn(n, n, |i, m| modes.v[(i, m)] * period_decay[m]);
    let phi = &scaled * &v_inv;
    let i0 = shifted_fixed_point(&phi, &(&modes.v * beta), w.q);
    let mut currents = vec![Col::zeros(n); w.s_per];
    propagate(&v_inv * &i0, &mut |s, z| currents[s] = &modes.v * z);
    w.steady_state(&currents)
}

/// The window of units `j_rear ..`, `n_units` of them, kept about the vehicle for one period.
struct MeshWindowRun<'a> {
    model: &'a NetworkModel,
    circuits: MagnetCircuits,
    speed: f64,
    pose: Pose,
    x_edge: f64,
    s_per: usize,
    period: f64,
    dt: f64,
    j_rear: i64,
    n_units: usize,
    /// Meshes per unit.
    q: usize,
}

impl<'a> MeshWindowRun<'a> {
    fn new(model: &'a NetworkModel, speed: f64, pose: &Pose) -> MeshWindowRun<'a> {
        let p = model.pitch();
        let x_edge = model.influence_half_length(pose);
        let reach = (x_edge / p).ceil() as i64 + 1;
        let decay = model.slowest_time_constant() * (1.0 / model.tolerance).ln();
        let tail = ((decay * speed) / p).ceil() as i64 + model.unit.neighbours() as i64;
        let j_rear = -(reach + tail);
        let period = p / speed;
        MeshWindowRun {
            model,
            circuits: MagnetCircuits::new(&model.magnets),
            speed,
            pose: *pose,
            x_edge,
            s_per: model.samples_per_period,
            period,
            dt: period / model.samples_per_period as f64,
            j_rear,
            n_units: (reach - j_rear + 1) as usize,
            q: model.unit.n_meshes(),
        }
    }

    /// `R_w = diag(R_mesh, …)`.
    fn resistance(&self) -> Mat<f64> {
        let q = self.q;
        let mut r = Mat::zeros(self.n_units * q, self.n_units * q);
        for j in 0..self.n_units {
            r.submatrix_mut(j * q, j * q, q, q)
                .copy_from(&self.model.unit.mesh_resistance);
        }
        r
    }

    /// The mesh flux gradients `∂φ_k/∂(x, y, z)` of every window mesh at time `t` (zero beyond
    /// the influence edge).
    fn grads(&self, t: f64) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.n_units * self.q];
        for u in 0..self.n_units {
            let xi = self.speed * t - (self.j_rear + u as i64) as f64 * self.model.pitch();
            if xi.abs() > self.x_edge {
                continue;
            }
            let mut at = self.pose;
            at.q[0] = xi;
            let dofs = [Dof::X, Dof::Y, Dof::Z];
            let loops = loop_flux_jets(
                &self.model.unit,
                &self.circuits,
                0,
                &at,
                &dofs,
                JetOrder::Gradient,
            );
            for (mesh, jet) in mesh_flux_jets(&self.model.unit, &loops).iter().enumerate() {
                out[u * self.q + mesh] = [jet.grad[0], jet.grad[1], jet.grad[2]];
            }
        }
        out
    }

    /// Modal forcing increments over each sample interval,
    /// `∫ e^{−ρ (t_{s+1} − t)} (Vᵀ u)(t) / ℓ₀ dt`.
    fn modal_increments(&self, v: &Mat<f64>, ell0: f64, rho: &[f64]) -> Vec<Col<f64>> {
        let n = self.n_units * self.q;
        let (gx, gw) = gauss_legendre(QUAD_POINTS);
        (0..self.s_per)
            .map(|s| {
                let mut acc = Col::zeros(n);
                for (x, w) in gx.iter().zip(&gw) {
                    let t = (s as f64 + 0.5 * (1.0 + x)) * self.dt;
                    let grads = self.grads(t);
                    let u = Col::from_fn(n, |k| -self.speed * grads[k][0]);
                    let f = v.transpose() * u;
                    let lag = (s as f64 + 1.0) * self.dt - t;
                    for m in 0..n {
                        acc[m] += 0.5 * self.dt * w * (-rho[m] * lag).exp() * f[m] / ell0;
                    }
                }
                acc
            })
            .collect()
    }

    /// Forces, resistive power and mesh 0's pulse from the window currents at each sample.
    fn steady_state(&self, currents: &[Col<f64>]) -> NetworkSteady {
        let s_per = self.s_per;
        let (mut lift, mut drag, mut lateral) =
            (vec![0.0; s_per], vec![0.0; s_per], vec![0.0; s_per]);
        let mut power = 0.0;
        let mut pulse = Vec::with_capacity(self.n_units * s_per);
        let mut peak = vec![0.0_f64; self.q];
        let r = &self.model.unit.mesh_resistance;
        for (s, i) in currents.iter().enumerate() {
            let t = s as f64 * self.dt;
            for (k, g) in self.grads(t).iter().enumerate() {
                lift[s] += i[k] * g[2];
                drag[s] -= i[k] * g[0];
                lateral[s] += i[k] * g[1];
                peak[k % self.q] = peak[k % self.q].max(i[k].abs());
            }
            for u in 0..self.n_units {
                let o = u * self.q;
                for a in 0..self.q {
                    for b in 0..self.q {
                        power += i[o + a] * r[(a, b)] * i[o + b] / s_per as f64;
                    }
                }
                pulse.push((t - (self.j_rear + u as i64) as f64 * self.period, i[o]));
            }
        }
        pulse.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (speed, gap, period) = (self.speed, self.pose.q[2], self.period);
        let mut pose = self.pose.q;
        pose[0] = 0.0;
        NetworkSteady {
            state: SteadyState::from_samples(speed, gap, period, lift, drag, lateral, pulse, power),
            pose,
            peak_mesh_current: peak,
            moments: [0.0; 3],
            lift_slope: None,
            held: None,
        }
    }
}
