//! The Hill matrix on a coil network's mesh currents (DESIGN §9, "Coil circuits").
//!
//! Unit `j` of the endless row carries the `n_mesh` mesh currents; with the shift symmetry
//! their perturbation is `δi_j(t) = μ^j h(t - jT)`, `h(τ) = e^{sτ} η(τ)` as for the coil rows
//! ([`super`]), `η` now a vector over the meshes of unit 0. Kirchhoff's voltage law around the
//! meshes (the steady state's, [`crate::network::steady`], with `iω → s + iω`) gives per bin
//!
//! ```text
//! η̂(ω) = W(s, ω) φ̂(ω),   W(s, ω) = (R_mesh + (s + iω) Λ_mesh(ωT))⁻¹,
//!     φ_q(τ) = -Σ_b Σ_k' p_{b,k'} e^{ik'Ωτ} [v Ψ_{q,xb}(τ) + (s + ik'Ω) Ψ_{q,b}(τ)],
//! ```
//!
//! `Λ_mesh` the unit's symbol ([`crate::network::unit::Unit::mesh_symbol`]) and `Ψ_{q,a}` the
//! flux derivatives of mesh `q` along the steady motion (the mesh flux jets of
//! [`crate::network::steady::MeshProfile`], coefficients `b, c, h` of
//! [`crate::effects::magnetic::Coupling`]). The generalised force sums over the meshes,
//! `F_{a,k} = (1/T) ∫ Σ_p η_p Ψ_{p,a} e^{-ikΩτ} dτ`, so the coil rows' sums
//! (`hill/spectra.rs`) become, with `d = k - k'`,
//!
//! ```text
//! -G[(a,k),(b,k')] = (e^{2πi d k0 / S} / (S L)) Σ_j Σ_r u_{a,r,k}[j] Y_{r,b,k'}[j + dC],
//!     u_{a,r,k}[j] = Σ_p conj(PA_{p,a}[j]) W_pr(s, ω_{j + kC}),
//!     K_{ab,k}     = (1/S) Σ_n Σ_q g_q,n Ψ_{q,ab,n} e^{-ikΩτ_n},
//! ```
//!
//! `g_q` the steady mesh currents ([`crate::network::steady::mesh_currents`]). For one mesh
//! `W = 1 / D` and the sums are the coil row's.
//!
//! Modal form. `R_mesh` is symmetric positive definite and `Λ_mesh(θ)` Hermitian, so one
//! congruence diagonalises both: `R = G Gᵀ` (Cholesky), `G⁻¹ Λ(θ) G⁻ᵀ = U diag(λ) Uᴴ`,
//! `V = G⁻ᵀ U`, `Vᴴ R V = I`, `Vᴴ Λ V = diag(λ)`, hence
//! `W(s, ω) = V (I + (s + iω) diag(λ))⁻¹ Vᴴ`: mesh-circuit modes `m` with the scalar response
//! `1 / (1 + (s + iω) λ_m)`. The sums run on the steady state's ring (`N` units,
//! `ω_l T = 2πl/N`), where the bins `j`, `j + kN` and `j + dN` of one term share
//! `θ = 2πj/N` and so one `V`: projected once, `X̃_m[j] = Σ_p conj(V_pm(θ_j)) X_p[j]` for the
//! spectra of `Ψ_{p,a}`, `v Ψ_{p,xa}` (and so of `Y`), the modes are rows of the coil rows'
//! sums (`Spectra::add_coupling`, `hill/spectra.rs`), each with its own scalar kernel
//! `1 / (1 + (s + iω_l) λ_m(θ_l))`: `n_mesh` rows, no matrix inverse per evaluation. The
//! `N` congruences (faer's Cholesky and self-adjoint eigensolver) are formed once per system.

use super::spectra::{Parts, RowSpectra};
use super::system::{sample_flux, FluxSamples};
use crate::geometry::{Dof, Pose};
use crate::inductance::JetOrder;
use crate::network::steady::{mesh_currents, MeshProfile, MeshRing, NetworkModel};
use crate::network::unit::{inverse_cholesky_factor, Unit};
use crate::steady::spectral::Ring;
use faer::{c64, Mat, Side};

/// The meshes' modes on the steady state's ring (module docs).
#[derive(Clone, Debug)]
pub(super) struct MeshKernel {
    /// Meshes per unit.
    q: usize,
    /// Units on the ring `N`.
    n: usize,
    /// `λ_m(2πr/N)` (s), index `r q + m` (`NaN`s when `R_mesh` is not positive definite or
    /// an eigensolver fails).
    lambda: Vec<f64>,
    /// `V(2πr/N)`, index `r q² + p q + m` (column `m` the mode).
    modes: Vec<c64>,
    /// Bin spacing `ω_l = l w` (rad/s).
    w: f64,
    l_max: usize,
}

impl MeshKernel {
    /// The modes of `unit` on a ring of `coils` units with bin spacing `w` (rad/s), for the
    /// kernels on the bins `|l| <= l_max`.
    pub(super) fn new(unit: &Unit, coils: usize, w: f64, l_max: usize) -> MeshKernel {
        let (q, n) = (unit.n_meshes(), coils.max(1));
        let mut lambda = vec![f64::NAN; n * q];
        let mut modes = vec![c64::new(f64::NAN, f64::NAN); n * q * q];
        if let Some(g_inv) = inverse_cholesky_factor(&unit.mesh_resistance) {
            let g_inv = Mat::from_fn(q, q, |i, j| c64::new(g_inv[(i, j)], 0.0));
            for r in 0..n {
                let theta = std::f64::consts::TAU * r as f64 / n as f64;
                let m = &g_inv * unit.mesh_symbol(theta) * g_inv.transpose();
                let m = Mat::from_fn(q, q, |i, j| 0.5 * (m[(i, j)] + m[(j, i)].conj()));
                let Ok(eig) = m.self_adjoint_eigen(Side::Lower) else {
                    continue;
                };
                let v = g_inv.transpose() * eig.U();
                let s = eig.S().column_vector();
                for a in 0..q {
                    lambda[r * q + a] = s[a].re;
                    for b in 0..q {
                        modes[r * q * q + a * q + b] = v[(a, b)];
                    }
                }
            }
        }
        MeshKernel {
            q,
            n,
            lambda,
            modes,
            w,
            l_max,
        }
    }

    /// Mode `m`'s kernel `1 / (1 + (s + iω_l) λ_m(θ_l))` for `l = -l_max..=l_max` (index
    /// `l + l_max`), one per mode.
    pub(super) fn responses(&self, s: c64) -> Vec<Vec<c64>> {
        let (q, n, l_max) = (self.q, self.n as i64, self.l_max as i64);
        (0..q)
            .map(|m| {
                (-l_max..=l_max)
                    .map(|l| {
                        let lam = self.lambda[l.rem_euclid(n) as usize * q + m];
                        1.0 / (1.0 + (s + c64::new(0.0, self.w * l as f64)) * lam)
                    })
                    .collect()
            })
            .collect()
    }

    /// The modal rows `X̃_m[j] = Σ_p conj(V_pm(θ_j)) X_p[j]` of the meshes' rows (`rows[p]`:
    /// mesh `p`'s kept bins `j = -cutoff..=cutoff`).
    pub(super) fn modal_rows(&self, rows: &[RowSpectra], cutoff: usize) -> Vec<RowSpectra> {
        let (q, n) = (self.q, self.n as i64);
        let cut = cutoff as i64;
        let project = |m: usize, pick: &dyn Fn(&RowSpectra) -> &Vec<Parts>| -> Vec<Parts> {
            (0..pick(&rows[0]).len())
                .map(|a| {
                    let (re, im) = (-cut..=cut)
                        .map(|j| {
                            let (i, r) = ((j + cut) as usize, j.rem_euclid(n) as usize);
                            let x: c64 = (0..q)
                                .map(|p| {
                                    let xp = &pick(&rows[p])[a];
                                    self.modes[r * q * q + p * q + m].conj()
                                        * c64::new(xp.re[i], xp.im[i])
                                })
                                .sum();
                            (x.re, x.im)
                        })
                        .unzip();
                    Parts { re, im }
                })
                .collect()
        };
        (0..q)
            .map(|m| RowSpectra {
                psi: project(m, &|r: &RowSpectra| &r.psi),
                rate: project(m, &|r: &RowSpectra| &r.rate),
                vx: project(m, &|r: &RowSpectra| &r.vx),
            })
            .collect()
    }
}

/// The samples of every mesh's `Ψ_{q,a}`, `v Ψ_{q,xa}` at height `z` (m), `y = 0`, no
/// rotation, on the steady state's ring at `speed` (`s_per` samples per period; the mesh jets
/// with Hessians in x and the free dofs, cut at the influence edge as in the linearisation),
/// the stiffness coefficients `K_{ab,k}` summed over the meshes, and the ring.
pub(super) fn mesh_samples(
    net: &NetworkModel,
    speed: f64,
    z: f64,
    free: &[Dof],
    (k_max, s_per): (usize, usize),
) -> (Vec<FluxSamples>, Vec<c64>, super::spectra::RingGrid) {
    let pose = Pose {
        q: [0.0, 0.0, z, 0.0, 0.0, 0.0],
    };
    let x_edge = net.influence_half_length(&pose);
    let step = net.pitch() / s_per as f64;
    let mut dofs = vec![Dof::X];
    dofs.extend(free.iter().copied().filter(|d| *d != Dof::X));
    let profile = MeshProfile::new(net, &pose, step, x_edge, &dofs, JetOrder::Hessian);
    let ring = MeshRing::new(net, speed, profile.x_edge, s_per);
    let g = mesh_currents(net, speed, &profile, &ring);
    let mut stiffness: Vec<c64> = Vec::new();
    let mut meshes = Vec::with_capacity(g.len());
    for (q, gq) in g.iter().enumerate() {
        let jet_at = |m: i64| profile.at(m).map(|jets| &jets[q]);
        let currents = (gq.as_slice(), ring.k0);
        let mut samples = sample_flux(
            jet_at,
            profile.m_edge,
            speed,
            free,
            currents,
            (s_per, k_max),
        );
        if stiffness.is_empty() {
            stiffness = std::mem::take(&mut samples.stiffness);
        } else {
            let add = samples.stiffness.iter();
            stiffness.iter_mut().zip(add).for_each(|(a, b)| *a += b);
        }
        meshes.push(samples);
    }
    let grid = super::spectra::RingGrid {
        ring: Ring {
            dt: ring.dt,
            k0: ring.k0,
            ns: ring.ns,
            s_per,
        },
        m_edge: profile.m_edge,
    };
    (meshes, stiffness, grid)
}
