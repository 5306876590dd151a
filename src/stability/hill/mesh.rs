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
//! ([`super::spectra`]) become, with `d = k - k'`,
//!
//! ```text
//! -G[(a,k),(b,k')] = (e^{2πi d k0 / S} / (S L)) Σ_j Σ_r u_{a,r,k}[j] Y_{r,b,k'}[j + dC],
//!     u_{a,r,k}[j] = Σ_p conj(PA_{p,a}[j]) W_pr(s, ω_{j + kC}),
//!     K_{ab,k}     = (1/S) Σ_n Σ_q g_q,n Ψ_{q,ab,n} e^{-ikΩτ_n},
//! ```
//!
//! `g_q` the steady mesh currents ([`crate::network::steady::mesh_currents`]). For one mesh
//! `W = 1 / D` and the sums are the coil row's. The sums run on the steady state's ring (`N`
//! units, `ω_l T = 2πl/N`): `W` is formed per evaluation of `T(s)` at the `2 l_max + 1` bins
//! the shifted sums read, one `n_mesh × n_mesh` complex inverse each (Gauss-Jordan with
//! partial pivoting: the matrices are 1-4 wide, where faer's LU costs more than the
//! arithmetic, `../shared/CRATES.md`).

use super::spectra::{dot, rate_columns, Parts, Spectra};
use super::system::{sample_flux, FluxSamples};
use crate::geometry::{Dof, Pose};
use crate::inductance::JetOrder;
use crate::network::steady::{mesh_currents, MeshProfile, MeshRing, NetworkModel};
use crate::network::unit::Unit;
use crate::steady::spectral::Ring;
use faer::c64;

/// The meshes' response on the steady state's ring.
#[derive(Clone, Debug)]
pub(super) struct MeshKernel {
    /// Meshes per unit.
    q: usize,
    /// `R_mesh` (row-major).
    resistance: Vec<f64>,
    /// `Λ_mesh(ω_l T)` for `l = -l_max..=l_max` (row-major, index `(l + l_max) q²`).
    symbols: Vec<c64>,
    /// Bin spacing `ω_l = l w` (rad/s).
    w: f64,
    l_max: usize,
}

impl MeshKernel {
    /// The kernel of `unit` on a ring of `coils` units with bin spacing `w` (rad/s), for the
    /// bins `|l| <= l_max`.
    pub(super) fn new(unit: &Unit, coils: usize, w: f64, l_max: usize) -> MeshKernel {
        let q = unit.n_meshes();
        let r = &unit.mesh_resistance;
        let n = coils.max(1) as i64;
        let l = l_max as i64;
        let per_unit: Vec<Vec<c64>> = (0..n)
            .map(|m| {
                let lam = unit.mesh_symbol(std::f64::consts::TAU * m as f64 / n as f64);
                (0..q * q).map(|i| lam[(i / q, i % q)]).collect()
            })
            .collect();
        MeshKernel {
            q,
            resistance: (0..q * q).map(|i| r[(i / q, i % q)]).collect(),
            symbols: (-l..=l)
                .flat_map(|l| per_unit[l.rem_euclid(n) as usize].iter().copied())
                .collect(),
            w,
            l_max,
        }
    }

    /// `W(s, ω_l)` for `l = -l_max..=l_max` (row-major, index `(l + l_max) q²`; `NaN`s where
    /// the impedance is singular).
    fn response(&self, s: c64) -> Vec<c64> {
        let (q, l_max) = (self.q, self.l_max as i64);
        let mut out = vec![c64::new(0.0, 0.0); self.symbols.len()];
        let mut z = vec![c64::new(0.0, 0.0); q * q];
        for l in -l_max..=l_max {
            let base = (l + l_max) as usize * q * q;
            let sl = s + c64::new(0.0, self.w * l as f64);
            for (i, zi) in z.iter_mut().enumerate() {
                *zi = self.resistance[i] + sl * self.symbols[base + i];
            }
            invert(&mut z, q, &mut out[base..base + q * q]);
        }
        out
    }

    /// Add `-G(s)` of the meshes (module docs) to the row-major Hill matrix `t` of `n_f`
    /// unknowns per harmonic (the first `n_b` magnetic), `|k| <= K`; `spectra.rows[q]` is
    /// mesh `q`'s.
    pub(super) fn add_coupling(
        &self,
        spectra: &Spectra,
        t: &mut [c64],
        s: c64,
        omega: f64,
        (nf, nb, harmonics): (usize, usize, usize),
    ) {
        let (q, kk) = (self.q, harmonics as i64);
        let dim = nf * (2 * harmonics + 1);
        let idx = |k: i64, a: usize| (k + kk) as usize * nf + a;
        let w = self.response(s);
        let cut = spectra.cutoff as i64;
        let width = (2 * cut + 1) as usize;
        let ys: Vec<Vec<Parts>> = spectra
            .rows
            .iter()
            .map(|row| rate_columns(row, s, omega, nb, harmonics))
            .collect();
        let mut u = vec![c64::new(0.0, 0.0); q * width];
        let mut parts: Vec<Parts> = (0..q)
            .map(|_| Parts {
                re: vec![0.0; width],
                im: vec![0.0; width],
            })
            .collect();
        for k in -kk..=kk {
            let start = (k * spectra.coils as i64 + self.l_max as i64 - cut) as usize;
            let w_k = &w[start * q * q..(start + width) * q * q];
            for a in 0..nb {
                self.weighted_fluxes(spectra, a, w_k, &mut u);
                for (r, p) in parts.iter_mut().enumerate() {
                    for (j, v) in u[r * width..(r + 1) * width].iter().enumerate() {
                        (p.re[j], p.im[j]) = (v.re, v.im);
                    }
                }
                for kp in -kk..=kk {
                    let Some((ja, jb, len, phase)) = spectra.pair_bins(k - kp) else {
                        continue;
                    };
                    for b in 0..nb {
                        let sum: c64 = (0..q)
                            .map(|r| {
                                let (ur, yb) = (&parts[r], &ys[r][(kp + kk) as usize * nb + b]);
                                dot(
                                    (&ur.re[ja..ja + len], &ur.im[ja..ja + len]),
                                    (&yb.re[jb..jb + len], &yb.im[jb..jb + len]),
                                )
                            })
                            .sum();
                        // -G = +phase Σ (the sum carries G's minus sign).
                        t[idx(k, a) * dim + idx(kp, b)] += phase * sum;
                    }
                }
            }
        }
    }

    /// `u_{a,r}[j] = Σ_p conj(PA_{p,a}[j]) W_pr[j]` on the kept bins (`w_k`: the response at
    /// the bins `j + kC`, `q²` each), into `u[r width + j]`.
    fn weighted_fluxes(&self, spectra: &Spectra, a: usize, w_k: &[c64], u: &mut [c64]) {
        let q = self.q;
        let width = u.len() / q;
        u.iter_mut().for_each(|x| *x = c64::new(0.0, 0.0));
        for (p, row) in spectra.rows.iter().enumerate() {
            let pa = &row.psi[a];
            for j in 0..width {
                let conj_pa = c64::new(pa.re[j], -pa.im[j]);
                let wj = &w_k[j * q * q + p * q..j * q * q + (p + 1) * q];
                for (r, w) in wj.iter().enumerate() {
                    u[r * width + j] += conj_pa * w;
                }
            }
        }
    }
}

/// `out = z⁻¹` of the row-major `q × q` matrix `z` (overwritten) by Gauss-Jordan elimination
/// with partial pivoting; `NaN`s when a pivot is zero.
fn invert(z: &mut [c64], q: usize, out: &mut [c64]) {
    if q == 1 {
        out[0] = 1.0 / z[0];
        return;
    }
    out.iter_mut()
        .enumerate()
        .for_each(|(i, o)| *o = c64::new(if i / q == i % q { 1.0 } else { 0.0 }, 0.0));
    for c in 0..q {
        let pivot = (c..q)
            .max_by(|&a, &b| z[a * q + c].norm().total_cmp(&z[b * q + c].norm()))
            .unwrap_or(c);
        if z[pivot * q + c].norm() == 0.0 {
            out.iter_mut()
                .for_each(|o| *o = c64::new(f64::NAN, f64::NAN));
            return;
        }
        for j in 0..q {
            z.swap(c * q + j, pivot * q + j);
            out.swap(c * q + j, pivot * q + j);
        }
        let inv = 1.0 / z[c * q + c];
        for j in 0..q {
            z[c * q + j] *= inv;
            out[c * q + j] *= inv;
        }
        for r in (0..q).filter(|&r| r != c) {
            let f = z[r * q + c];
            if f.norm() == 0.0 {
                continue;
            }
            for j in 0..q {
                let (zc, oc) = (z[c * q + j], out[c * q + j]);
                z[r * q + j] -= f * zc;
                out[r * q + j] -= f * oc;
            }
        }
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
