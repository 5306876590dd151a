//! The ring of the spectral route (module [`super`]) and the mesh currents on it: `N` units
//! of `S` samples per coil period (`N T ≥ 2 x_edge / v + τ_slow ln(1/tol)`), the EMF
//! `e = −v ∂_x φ` of the profile transformed, one `n_mesh × n_mesh` complex system
//! `(R_mesh + iω_n Λ(ω_n T)) G_n = E_n` per bin (Gaussian elimination with partial pivoting
//! in place, `BinLu`; a scalar division for one mesh), and the inverse transform;
//! [`mesh_responses`] solves several EMFs on one factorisation (the steady currents and their
//! height derivative), two real EMFs packed in one complex signal, or a lone one on the half
//! spectrum.

use super::{MeshProfile, NetworkModel};
use crate::inductance::MutualJet;
use crate::steady::spectral::{bin_omega, fft_forward, fft_inverse, smooth_ceil, MAX_RING_SAMPLES};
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
///
/// The operator is real, so two real EMFs ride in one complex signal, `e_c + i e_{c+1}`, whose
/// currents come back as `g_c + i g_{c+1}` (the flat route's packing, `solve_packed`); a drive
/// left alone is a real signal, whose spectrum is conjugate-symmetric, `G_{ns−n} = conj G_n`:
/// only the bins `n ≤ ns/2` are solved then. Either halves the bins' systems.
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
    let packs = drives.len().div_ceil(2);
    let real = drives.len() == 1;
    let mut bufs = packed_emfs(q, speed, profile, (ns, k0), drives);
    bufs.iter_mut().for_each(|b| fft_forward(ns, b));
    let period = ring.dt * ring.s_per as f64;
    let whole = ns.is_multiple_of(ring.s_per).then_some(ns / ring.s_per);
    // Λ(θ_r) for r ≤ N/2; Λ(θ_{N−r}) = Λ(−θ_r) = conj Λ(θ_r) (the L⁽ᵐ⁾ are real).
    let symbols: Vec<Mat<c64>> = match whole {
        Some(n) => (0..=n / 2)
            .map(|r| u.mesh_symbol(std::f64::consts::TAU * r as f64 / n as f64))
            .collect(),
        None => Vec::new(),
    };
    let mut lu = BinLu::new(q, packs);
    let solved = if real { ns / 2 + 1 } else { ns };
    for n in 0..solved {
        let omega = bin_omega(n, ns, ring.dt);
        let computed;
        let (symbol, conjugate) = match whole {
            Some(units) => {
                let r = n % units;
                if r <= units / 2 {
                    (&symbols[r], false)
                } else {
                    (&symbols[units - r], true)
                }
            }
            None => {
                computed = u.mesh_symbol(omega * period);
                (&computed, false)
            }
        };
        if q == 1 {
            let z = Complex64::new(u.mesh_resistance[(0, 0)], omega * symbol[(0, 0)].re);
            bufs.iter_mut().for_each(|b| b[n] /= z);
            continue;
        }
        lu.solve(&u.mesh_resistance, (symbol, conjugate), omega, &mut bufs, n);
    }
    if real {
        for b in bufs.iter_mut() {
            for n in solved..ns {
                b[n] = b[ns - n].conj();
            }
        }
    }
    unpacked_currents(bufs, q, drives.len())
}

/// The EMFs `e_c = −v d_c(φ)` of `drives` on the ring `(ns, k0)`, packed two to a signal:
/// `bufs[p q + mesh]` holds drive `2p` on mesh `mesh` in its real part and drive `2p + 1`
/// (if any) in its imaginary part.
fn packed_emfs(
    q: usize,
    speed: f64,
    profile: &MeshProfile,
    (ns, k0): (usize, i64),
    drives: &[fn(&MutualJet) -> f64],
) -> Vec<Vec<Complex64>> {
    (0..drives.len().div_ceil(2))
        .flat_map(|p| (0..q).map(move |mesh| (p, mesh)))
        .map(|(p, mesh)| {
            let (d_re, d_im) = (drives[2 * p], drives.get(2 * p + 1));
            (0..ns)
                .map(|k| {
                    profile
                        .at(k as i64 - k0)
                        .map_or(Complex64::new(0.0, 0.0), |j| {
                            let im = d_im.map_or(0.0, |d| -speed * d(&j[mesh]));
                            Complex64::new(-speed * d_re(&j[mesh]), im)
                        })
                })
                .collect()
        })
        .collect()
}

/// The currents `g[c][q][k]` of the `n_drives` drives from the packed current spectra `bufs`
/// (inverse transform; real parts the even drives, imaginary parts the odd ones).
fn unpacked_currents(bufs: Vec<Vec<Complex64>>, q: usize, n_drives: usize) -> Vec<Vec<Vec<f64>>> {
    let ns = bufs.first().map_or(1, Vec::len);
    let inv = 1.0 / ns as f64;
    let mut out: Vec<Vec<Vec<f64>>> = vec![Vec::with_capacity(q); n_drives];
    for (i, mut b) in bufs.into_iter().enumerate() {
        fft_inverse(&mut b);
        let p = i / q;
        out[2 * p].push(b.iter().map(|c| c.re * inv).collect());
        if 2 * p + 1 < n_drives {
            out[2 * p + 1].push(b.iter().map(|c| c.im * inv).collect());
        }
    }
    out
}

/// The currents `G = (R_mesh + iω Λ)⁻¹ E` of the ring bins by Gaussian elimination with
/// partial pivoting, in place, with the impedance and right-hand sides kept from bin to bin.
/// The systems are `n_mesh × n_mesh` (two or three meshes on the shipped cases): a general LU
/// with its scratch stack (faer's, used before) spent more in its setup than in the
/// arithmetic, a fifth of a network heave point.
struct BinLu {
    q: usize,
    r: usize,
    /// The impedance, row-major `q × q`, then its elimination.
    z: Vec<c64>,
    /// `E`, row-major `q × r`, then `G`.
    rhs: Vec<c64>,
}

impl BinLu {
    /// For `q` meshes and `r` right-hand sides.
    fn new(q: usize, r: usize) -> BinLu {
        BinLu {
            q,
            r,
            z: vec![c64::new(0.0, 0.0); q * q],
            rhs: vec![c64::new(0.0, 0.0); q * r],
        }
    }

    /// Bin `n` of the mesh spectra `bufs` (`E` in, `G` out; `bufs[c q + a]`: right-hand side
    /// `c`, mesh `a`) at `ω` with the symbol `Λ` (its conjugate with `conjugate`); `NaN`s when
    /// the impedance is singular.
    fn solve(
        &mut self,
        resistance: &Mat<f64>,
        (symbol, conjugate): (&Mat<c64>, bool),
        omega: f64,
        bufs: &mut [Vec<Complex64>],
        n: usize,
    ) {
        let (q, r) = (self.q, self.r);
        for a in 0..q {
            for b in 0..q {
                let s = symbol[(a, b)];
                let s = if conjugate { s.conj() } else { s };
                self.z[a * q + b] = c64::new(resistance[(a, b)], 0.0) + s * c64::new(0.0, omega);
            }
            for c in 0..r {
                self.rhs[a * r + c] = bufs[c * q + a][n];
            }
        }
        self.eliminate();
        let finite = self
            .rhs
            .iter()
            .all(|v| v.re.is_finite() && v.im.is_finite());
        for (i, b) in bufs.iter_mut().enumerate() {
            b[n] = if finite {
                self.rhs[(i % q) * r + i / q]
            } else {
                c64::new(f64::NAN, f64::NAN)
            };
        }
    }

    /// `rhs ← z⁻¹ rhs`: forward elimination with the row of the largest pivot (compared by
    /// `|z|²`, the same choice without a square root), then back substitution (a zero pivot gives non-finite values, reported by [`BinLu::solve`]).
    fn eliminate(&mut self) {
        let (q, r) = (self.q, self.r);
        let (z, rhs) = (&mut self.z, &mut self.rhs);
        for k in 0..q {
            let p = (k..q)
                .max_by(|&a, &b| z[a * q + k].norm_sqr().total_cmp(&z[b * q + k].norm_sqr()))
                .unwrap_or(k);
            if p != k {
                for j in 0..q {
                    z.swap(k * q + j, p * q + j);
                }
                for c in 0..r {
                    rhs.swap(k * r + c, p * r + c);
                }
            }
            let inv = c64::new(1.0, 0.0) / z[k * q + k];
            for i in k + 1..q {
                let f = z[i * q + k] * inv;
                for j in k + 1..q {
                    let v = z[k * q + j];
                    z[i * q + j] -= f * v;
                }
                for c in 0..r {
                    let v = rhs[k * r + c];
                    rhs[i * r + c] -= f * v;
                }
            }
        }
        for k in (0..q).rev() {
            let inv = c64::new(1.0, 0.0) / z[k * q + k];
            for c in 0..r {
                let mut v = rhs[k * r + c];
                for j in k + 1..q {
                    v -= z[k * q + j] * rhs[j * r + c];
                }
                rhs[k * r + c] = v * inv;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The three ways of one ring solve give the same currents to round-off (1e-12 of the
    /// largest current: FFTs of 7200 samples and 3 x 3 eliminations, measured ~1e-15): a
    /// drive packed with another (`e_1 + i e_2`), alone in a complex signal over every bin
    /// (the third drive of three), and alone on the half spectrum (one drive), on
    /// `scmaglev-like` at 139 m/s, 16 samples per period.
    #[test]
    fn packed_full_and_half_spectrum_solves_agree() {
        use crate::case::Case;
        use crate::geometry::{Dof, Pose};
        use crate::inductance::JetOrder;
        use crate::network::from_case::network_model;
        let path = format!("{}/cases/scmaglev-like.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(path).expect("shipped case");
        let case = Case::from_toml_str(&text, "scmaglev-like").expect("valid case");
        let net = network_model(&case).expect("network").expect("unit");
        let pose = Pose {
            q: [0.0, 0.0, 0.25, 0.0, 0.0, 0.0],
        };
        let (s_per, speed) = (16, 139.0);
        let x_edge = net.influence_half_length(&pose);
        let step = net.pitch() / s_per as f64;
        let dofs = [Dof::X, Dof::Z];
        let profile = MeshProfile::new(&net, &pose, step, x_edge, &dofs, JetOrder::Hessian);
        let ring = MeshRing::new(&net, speed, x_edge, s_per);
        let dx: fn(&MutualJet) -> f64 = |j| j.grad[0];
        let dxz: fn(&MutualJet) -> f64 = |j| j.hess[0][2];
        let three = mesh_responses(&net, speed, &profile, &ring, &[dx, dxz, dx]);
        let half = mesh_responses(&net, speed, &profile, &ring, &[dx]);
        let peak = half[0]
            .iter()
            .flatten()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(peak > 0.0);
        let largest = |a: &[Vec<f64>], b: &[Vec<f64>]| {
            a.iter()
                .flatten()
                .zip(b.iter().flatten())
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        };
        assert!(
            largest(&three[0], &half[0]) < 1e-12 * peak,
            "packed vs half"
        );
        assert!(largest(&three[2], &half[0]) < 1e-12 * peak, "full vs half");
    }

    /// The elimination solves `Z G = E` for two right-hand sides to round-off (residual below
    /// 1e-13 of `|Z| |G|`), with a zero leading entry that needs the row exchange, and reports a
    /// singular impedance as `NaN`s.
    #[test]
    fn bin_elimination_solves_and_pivots() {
        let r = Mat::from_fn(3, 3, |a, b| if a == b { 0.0 } else { 0.1 * (a + b) as f64 });
        // Z[0][0] = 0: the first column's pivot is in another row.
        let symbol = Mat::from_fn(3, 3, |a, b| match (a, b) {
            (0, 0) => c64::new(0.0, 0.0),
            _ => c64::new(1.0 + (a * 3 + b) as f64, 0.5 * a as f64),
        });
        let omega = 0.7;
        let e: Vec<Vec<Complex64>> = (0..6)
            .map(|i| vec![c64::new(i as f64 - 2.0, 1.0)])
            .collect();
        let mut bufs = e.clone();
        let mut lu = BinLu::new(3, 2);
        lu.solve(&r, (&symbol, false), omega, &mut bufs, 0);
        let z =
            |a: usize, b: usize| c64::new(r[(a, b)], 0.0) + symbol[(a, b)] * c64::new(0.0, omega);
        let z_max = (0..9).map(|i| z(i / 3, i % 3).norm()).fold(0.0, f64::max);
        let g_max = bufs.iter().map(|b| b[0].norm()).fold(0.0, f64::max);
        for c in 0..2 {
            for a in 0..3 {
                let lhs: c64 = (0..3).map(|b| z(a, b) * bufs[c * 3 + b][0]).sum();
                assert!(
                    (lhs - e[c * 3 + a][0]).norm() < 1e-13 * z_max * g_max,
                    "{lhs} {}",
                    e[c * 3 + a][0]
                );
            }
        }
        let singular = Mat::from_fn(3, 3, |_, _| 1.0);
        let zero = Mat::from_fn(3, 3, |_, _| c64::new(0.0, 0.0));
        let mut bufs = e.clone();
        lu.solve(&singular, (&zero, false), 0.0, &mut bufs, 0);
        assert!(bufs.iter().all(|b| b[0].re.is_nan()));
    }
}
