//! The ring of the spectral route (module [`super`]) and the mesh currents on it: `N` units
//! of `S` samples per coil period (`N T ≥ 2 x_edge / v + τ_slow ln(1/tol)`), the EMF
//! `e = −v ∂_x φ` of the profile transformed, one `n_mesh × n_mesh` complex system
//! `(R_mesh + iω_n Λ(ω_n T)) G_n = E_n` per bin (module [`bins`]: the closed form
//! `adj(Z) E / det Z` for two or three meshes, eight bins at a time in vector lanes; Gaussian
//! elimination with partial pivoting for more; a scalar division for one mesh), and the
//! inverse transform; [`mesh_responses`] solves several EMFs on each bin's impedance (the
//! steady currents and their height derivative), two real EMFs packed in one complex signal,
//! or a lone one on the half spectrum.

mod bins;

use super::{MeshProfile, NetworkModel};
use crate::inductance::MutualJet;
use crate::network::unit::Unit;
use crate::steady::spectral::{bin_omega, fft_forward, fft_inverse, smooth_ceil, MAX_RING_SAMPLES};
use bins::BinLu;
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
/// `∂_x∂_z φ` for their height derivative), one solve of each bin's impedance for all of them.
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
    let real = drives.len() == 1;
    let mut bufs = packed_emfs(q, speed, profile, (ns, k0), drives);
    bufs.iter_mut().for_each(|b| fft_forward(ns, b));
    let solved = if real { ns / 2 + 1 } else { ns };
    solve_bins(u, ring, &mut bufs, solved, Solver::Fastest);
    if real {
        for b in bufs.iter_mut() {
            for n in solved..ns {
                b[n] = b[ns - n].conj();
            }
        }
    }
    unpacked_currents(bufs, q, drives.len())
}

/// How [`solve_bins`] solves the bins of two or three meshes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Solver {
    /// The closed form (module [`bins`]).
    Fastest,
    /// Gaussian elimination with partial pivoting, [`BinLu`] (the reference of the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    Elimination,
}

/// The bins `0..solved` of the EMF spectra `bufs` on `ring` (`bufs[c q + a]`: right-hand side
/// `c`, mesh `a`) replaced by the currents `G_n = (R_mesh + iω_n Λ(ω_n T))⁻¹ E_n`: a scalar
/// division for one mesh, the closed form for two or three (or [`BinLu`] with
/// [`Solver::Elimination`]), [`BinLu`] for more.
fn solve_bins(
    u: &Unit,
    ring: &MeshRing,
    bufs: &mut [Vec<Complex64>],
    solved: usize,
    solver: Solver,
) {
    let q = u.n_meshes();
    let ns = ring.ns;
    let period = ring.dt * ring.s_per as f64;
    let whole = ns.is_multiple_of(ring.s_per).then_some(ns / ring.s_per);
    // Λ(θ_r) for r ≤ N/2; Λ(θ_{N−r}) = Λ(−θ_r) = conj Λ(θ_r) (the L⁽ᵐ⁾ are real).
    let symbols: Vec<Mat<c64>> = match whole {
        Some(n) => (0..=n / 2)
            .map(|r| u.mesh_symbol(std::f64::consts::TAU * r as f64 / n as f64))
            .collect(),
        None => Vec::new(),
    };
    let mut lu = BinLu::new(q, bufs.len() / q);
    let mut by_lu = |n: usize, omega: f64, bufs: &mut [Vec<Complex64>]| {
        // Λ(θ_n) of bin n (its conjugate with the flag): from `symbols` on whole units, read
        // in place (every bin of more than three meshes comes here).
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
        lu.solve(&u.mesh_resistance, (symbol, conjugate), omega, bufs, n);
    };
    let omega = |n: usize| bin_omega(n, ns, ring.dt);
    match q {
        1 => {
            for n in 0..solved {
                let omega = omega(n);
                let symbol = match whole {
                    Some(units) => symbols[(n % units).min(units - n % units)][(0, 0)].re,
                    None => u.mesh_symbol(omega * period)[(0, 0)].re,
                };
                let z = Complex64::new(u.mesh_resistance[(0, 0)], omega * symbol);
                bufs.iter_mut().for_each(|b| b[n] /= z);
            }
        }
        2 if solver == Solver::Fastest => closed_bins::<2>(
            u,
            (&symbols, whole),
            (solved, period, ring),
            bufs,
            bins::closed_range2,
            by_lu,
        ),
        3 if solver == Solver::Fastest => closed_bins::<3>(
            u,
            (&symbols, whole),
            (solved, period, ring),
            bufs,
            bins::closed_range3,
            by_lu,
        ),
        _ => (0..solved).for_each(|n| by_lu(n, omega(n), bufs)),
    }
}

/// The bins `0..solved` of `bufs` for `Q` meshes by the closed form (module [`bins`], `range`
/// its [`bins::closed_range2`] or [`bins::closed_range3`]): `iΛ` from the symbols on whole
/// units (`units` of them, bin `n` at `n mod units`), else from the unit's symbol at `ω_n T`;
/// `by_lu` for each bin out of its range.
fn closed_bins<const Q: usize>(
    u: &Unit,
    (symbols, whole): (&[Mat<c64>], Option<usize>),
    (solved, period, ring): (usize, f64, &MeshRing),
    bufs: &mut [Vec<Complex64>],
    range: ClosedRange<Q>,
    mut by_lu: impl FnMut(usize, f64, &mut [Vec<Complex64>]),
) {
    let res = bins::resistance::<Q>(&u.mesh_resistance);
    let mut failed = Vec::new();
    let (ns, dt) = (ring.ns, ring.dt);
    match whole {
        Some(units) => {
            let table = bins::i_symbols::<Q>(symbols, units);
            for n0 in (0..solved).step_by(units) {
                let len = units.min(solved - n0);
                range(&res, &table[..len], (n0, ns, dt), bufs, &mut failed);
            }
        }
        None => {
            // The symbols of a few hundred bins at a time.
            let block = 64 * bins::LANES;
            for n0 in (0..solved).step_by(block) {
                let syms: Vec<[[c64; Q]; Q]> = (n0..solved.min(n0 + block))
                    .map(|n| {
                        let theta = bin_omega(n, ns, dt) * period;
                        bins::i_symbol::<Q>(&u.mesh_symbol(theta), false)
                    })
                    .collect();
                range(&res, &syms, (n0, ns, dt), bufs, &mut failed);
            }
        }
    }
    for n in failed {
        by_lu(n, bin_omega(n, ns, dt), bufs);
    }
}

/// A closed-form kernel of [`bins`] for `Q` meshes.
type ClosedRange<const Q: usize> = fn(
    &[[f64; Q]; Q],
    &[[[c64; Q]; Q]],
    (usize, usize, f64),
    &mut [Vec<Complex64>],
    &mut Vec<usize>,
);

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
    let zero = Complex64::new(0.0, 0.0);
    let mut bufs = vec![vec![zero; ns]; drives.len().div_ceil(2) * q];
    // Only the profile's offsets `|m| ≤ m_edge` on the ring: zero elsewhere.
    let e = profile.m_edge as i64;
    for m in (-e..=e).filter(|m| (0..ns as i64).contains(&(m + k0))) {
        let k = (m + k0) as usize;
        let jets = profile.at(m).unwrap_or(&[]);
        for (p, pair) in drives.chunks(2).enumerate() {
            for (mesh, jet) in jets.iter().enumerate().take(q) {
                let im = pair.get(1).map_or(0.0, |d| -speed * d(jet));
                bufs[p * q + mesh][k] = Complex64::new(-speed * pair[0](jet), im);
            }
        }
    }
    bufs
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The three ways of one ring solve give the same currents to round-off (1e-12 of the
    /// largest current: FFTs of 7200 samples and 3 x 3 eliminations, measured ~1e-15): a
    /// drive packed with another (`e_1 + i e_2`), alone in a complex signal over every bin
    /// (the third drive of three), and alone on the half spectrum (one drive), on
    /// `scmaglev-like` at 139 m/s, 16 samples per period.
    /// `scmaglev-like`, its mesh profile at height `z` (x and z to the Hessian, 16 samples a
    /// period) and its ring at 139 m/s.
    fn scmaglev_ring_at(z: f64) -> (NetworkModel, MeshProfile, MeshRing) {
        use crate::case::Case;
        use crate::geometry::{Dof, Pose};
        use crate::inductance::JetOrder;
        use crate::network::from_case::network_model;
        let path = format!("{}/cases/scmaglev-like.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(path).expect("shipped case");
        let case = Case::from_toml_str(&text, "scmaglev-like").expect("valid case");
        let net = network_model(&case).expect("network").expect("unit");
        let pose = Pose {
            q: [0.0, 0.0, z, 0.0, 0.0, 0.0],
        };
        let x_edge = net.influence_half_length(&pose);
        let step = net.pitch() / 16.0;
        let dofs = [Dof::X, Dof::Z];
        let profile = MeshProfile::new(&net, &pose, step, x_edge, &dofs, JetOrder::Hessian);
        let ring = MeshRing::new(&net, 139.0, x_edge, 16);
        (net, profile, ring)
    }

    #[test]
    fn packed_full_and_half_spectrum_solves_agree() {
        let (net, profile, ring) = scmaglev_ring_at(0.25);
        let speed = 139.0;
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

    /// The closed form of the bins (module [`bins`]) against the elimination ([`BinLu`]) on
    /// every bin of `scmaglev-like`'s 16-sample ring at 139 m/s (3 meshes; the EMF spectra of
    /// `∂_x φ`, `∂_x∂_z φ` and `∂_x φ` again: two packed signals), on the whole units and, with
    /// the ring cut to `ns − 1` samples, on the per-bin symbols: each bin's currents within
    /// 1e-14 of its `|G_n|` (the two solves' round-off, a few ulps: `Z` is well conditioned,
    /// `‖Z⁻¹‖ ≤ 1/λ_min(R)`; measured 8.6e-16).
    #[test]
    fn closed_form_bins_match_the_elimination() {
        let (net, profile, whole) = scmaglev_ring_at(0.2736);
        let speed = 139.0;
        let cut = MeshRing {
            ns: whole.ns - 1,
            ..whole
        };
        let q = net.unit.n_meshes();
        assert_eq!(q, 3);
        let dx: fn(&MutualJet) -> f64 = |j| j.grad[0];
        let dxz: fn(&MutualJet) -> f64 = |j| j.hess[0][2];
        let mut worst = 0.0_f64;
        for ring in [whole, cut] {
            let (ns, k0) = (ring.ns, ring.k0 as i64);
            let mut spectra = packed_emfs(q, speed, &profile, (ns, k0), &[dx, dxz, dx]);
            spectra.iter_mut().for_each(|b| fft_forward(ns, b));
            let (mut fast, mut reference) = (spectra.clone(), spectra);
            solve_bins(&net.unit, &ring, &mut fast, ns, Solver::Fastest);
            solve_bins(&net.unit, &ring, &mut reference, ns, Solver::Elimination);
            for n in 0..ns {
                for c in 0..2 {
                    let size = (0..q)
                        .map(|a| reference[c * q + a][n].norm_sqr())
                        .sum::<f64>()
                        .sqrt();
                    assert!(size > 0.0 && size.is_finite(), "bin {n}");
                    for a in 0..q {
                        let d = (fast[c * q + a][n] - reference[c * q + a][n]).norm() / size;
                        worst = worst.max(d);
                        assert!(d < 1e-14, "ns {ns} bin {n} drive {c} mesh {a}: {d:e}");
                    }
                }
            }
        }
        eprintln!("closed form vs elimination: largest |ΔG_n| / |G_n| {worst:e}");
    }
}
