//! The ring of the spectral route (module [`super`]) and the mesh currents on it: `N` units
//! of `S` samples per coil period (`N T ≥ 2 x_edge / v + τ_slow ln(1/tol)`), the EMF
//! `e = −v ∂_x φ` of the profile transformed, one `n_mesh × n_mesh` complex system
//! `(R_mesh + iω_n Λ(ω_n T)) G_n = E_n` per bin (faer's partial-pivot LU in place; a scalar
//! division for one mesh), and the inverse transform; [`mesh_responses`] solves several EMFs
//! on one factorisation (the steady currents and their height derivative).

use super::{MeshProfile, NetworkModel};
use crate::inductance::MutualJet;
use crate::steady::spectral::{bin_omega, fft_forward, fft_inverse, smooth_ceil, MAX_RING_SAMPLES};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{c64, Mat};
use num_complex::Complex64;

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

/// Mesh currents `g_q[k]` on the ring driven by `e = −v ∂_x φ` of the profile (module docs).
pub fn mesh_currents(
    model: &NetworkModel,
    speed: f64,
    profile: &MeshProfile,
    ring: &MeshRing,
) -> Vec<Vec<f64>> {
    let mut out = mesh_responses(model, speed, profile, ring, &[|j: &MutualJet| j.grad[0]]);
    out.swap_remove(0)
}

/// The mesh currents `g[c][q][k]` on the ring driven by each EMF `e_c = −v d_c(φ)` of
/// `drives` (`d_c` a derivative of a mesh's flux jet: `∂_x φ` for the steady currents,
/// `∂_x∂_z φ` for their height derivative), one LU of each bin's impedance for all of them.
pub fn mesh_responses(
    model: &NetworkModel,
    speed: f64,
    profile: &MeshProfile,
    ring: &MeshRing,
    drives: &[fn(&MutualJet) -> f64],
) -> Vec<Vec<Vec<f64>>> {
    let u = &model.unit;
    let q = u.n_meshes();
    let (ns, k0) = (ring.ns, ring.k0 as i64);
    // bufs[c * q + mesh]: drive c's EMF on mesh `mesh`, then its current.
    let mut bufs: Vec<Vec<Complex64>> = drives
        .iter()
        .flat_map(|d| (0..q).map(move |mesh| (d, mesh)))
        .map(|(d, mesh)| {
            (0..ns)
                .map(|k| {
                    let e = profile
                        .at(k as i64 - k0)
                        .map_or(0.0, |j| -speed * d(&j[mesh]));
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
    let mut lu = BinLu::new(q, drives.len());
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
            bufs.iter_mut().for_each(|b| b[n] /= z);
            continue;
        }
        lu.solve(&u.mesh_resistance, symbol, omega, &mut bufs, n);
    }
    let inv = 1.0 / ns as f64;
    let mut currents = bufs.into_iter().map(|mut b| {
        fft_inverse(&mut b);
        b.iter().map(|c| c.re * inv).collect::<Vec<f64>>()
    });
    (0..drives.len())
        .map(|_| currents.by_ref().take(q).collect())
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
    /// For `q` meshes and `r` right-hand sides.
    fn new(q: usize, r: usize) -> BinLu {
        let par = faer::get_global_parallelism();
        let req = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, c64>(q, q, par, Default::default()),
            solve::solve_in_place_scratch::<usize, c64>(q, r, par),
        ]);
        BinLu {
            z: Mat::zeros(q, q),
            rhs: Mat::zeros(q, r),
            fwd: vec![0; q],
            bwd: vec![0; q],
            mem: MemBuffer::new(req),
        }
    }

    /// Bin `n` of the mesh spectra `bufs` (`E` in, `G` out; `bufs[c q + a]`: right-hand side
    /// `c`, mesh `a`) at `ω` with the symbol `Λ`; `NaN`s when the impedance is singular.
    fn solve(
        &mut self,
        resistance: &Mat<f64>,
        symbol: &Mat<c64>,
        omega: f64,
        bufs: &mut [Vec<Complex64>],
        n: usize,
    ) {
        let (q, r) = (self.z.nrows(), self.rhs.ncols());
        let par = faer::get_global_parallelism();
        for a in 0..q {
            for b in 0..q {
                self.z[(a, b)] =
                    c64::new(resistance[(a, b)], 0.0) + symbol[(a, b)] * c64::new(0.0, omega);
            }
            for c in 0..r {
                self.rhs[(a, c)] = bufs[c * q + a][n];
            }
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
        let finite = (0..q).all(|a| {
            (0..r).all(|c| self.rhs[(a, c)].re.is_finite() && self.rhs[(a, c)].im.is_finite())
        });
        for (i, b) in bufs.iter_mut().enumerate() {
            b[n] = if finite {
                self.rhs[(i % q, i / q)]
            } else {
                c64::new(f64::NAN, f64::NAN)
            };
        }
    }
}
