//! The discrete Hill matrix `T(s)` on the ring grid of the spectral steady state.
//!
//! Samples `τ_n = (n - k0) dt`, `n = 0..N S` (N coils on the ring, S samples per period, the
//! grid of [`steady_spectral_grid`]); DFT `X_l = Σ_n x_n e^{-2πi l n / (N S)}`, bin frequency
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
//! decay only algebraically, so in practice the whole band is kept and the cost is set by `S`.
//! The neglected part of `G` is below 1e-12 relative (ζ is unchanged from S = 64 to 256). Index of the unknown `p_{a,k}` in `T`: `(k + K) n_f + a` (harmonic-major).

use super::lu::Lu;
use crate::geometry::Dof;
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::steady::steady_spectral_grid;
use faer::c64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Bins whose flux spectra are all below this fraction of their peak are dropped from the sums
/// (the neglected part of `G` is of this relative size).
pub const SPECTRUM_CUTOFF: f64 = 1e-10;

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
    masses: Vec<f64>,
    damping: Vec<f64>,
    resistance: f64,
    ring_samples: usize,
    k0: usize,
    dt: f64,
    psi_hat: Vec<Vec<c64>>,
    vx_hat: Vec<Vec<c64>>,
    lambda: Vec<f64>,
    stiffness: Vec<c64>,
}

/// Samples of `Ψ_a`, `v Ψ_xa` and `g Ψ_ab` on the ring (zero outside the influence region).
struct FluxSamples {
    psi: Vec<Vec<f64>>,
    vx: Vec<Vec<f64>>,
    /// `K_{ab,k}`, layout `[(a n_f + b)(4K + 1) + k + 2K]`.
    stiffness: Vec<c64>,
}

impl HillSystem {
    /// Build the spectra for truncations up to `k_max` at `speed` (m/s) and `gap` (m), sampling
    /// `s_per` points per coil period (the steady pulse is recomputed on that grid).
    pub fn new(model: &Maglev, speed: f64, gap: f64, k_max: usize, s_per: usize) -> HillSystem {
        assert!(
            4 * k_max < s_per,
            "HillSystem: {k_max} harmonics need more than {s_per} samples per period"
        );
        let (_, grid) = steady_spectral_grid(model, speed, gap, s_per);
        let ns = grid.g.len();
        let period = model.guideway.pitch / speed;
        let free = model.vehicle.free_dofs.clone();
        let samples = sample_flux(model, speed, gap, &free, &grid, s_per, k_max);
        let psi_hat_full: Vec<Vec<c64>> = samples.psi.iter().map(|x| fft(x)).collect();
        let vx_hat_full: Vec<Vec<c64>> = samples.vx.iter().map(|x| fft(x)).collect();
        let ring_coils = ns / s_per;
        let limit = ns / 2 - 1 - k_max * ring_coils;
        let cutoff = psi_hat_full
            .iter()
            .chain(&vx_hat_full)
            .map(|x| spectral_width(x))
            .max()
            .unwrap_or(0)
            .min(limit);
        let window = |x: &Vec<c64>| -> Vec<c64> {
            (-(cutoff as i64)..=cutoff as i64)
                .map(|j| x[j.rem_euclid(ns as i64) as usize])
                .collect()
        };
        let l_max = (cutoff + k_max * ring_coils) as i64;
        let lambda = (-l_max..=l_max)
            .map(|l| {
                model
                    .guideway
                    .symbol(2.0 * PI * l as f64 / (ns as f64 * grid.dt), period)
            })
            .collect();
        let vehicle = &model.vehicle;
        HillSystem {
            speed,
            gap,
            period,
            omega: 2.0 * PI / period,
            k_max,
            ring_coils,
            samples_per_period: s_per,
            cutoff,
            masses: free.iter().map(|d| vehicle.generalised_mass(*d)).collect(),
            damping: free
                .iter()
                .map(|d| {
                    if *d == Dof::Z {
                        vehicle.added_damping
                    } else {
                        0.0
                    }
                })
                .collect(),
            free,
            resistance: model.guideway.resistance,
            ring_samples: ns,
            k0: grid.k0,
            dt: grid.dt,
            psi_hat: psi_hat_full.iter().map(window).collect(),
            vx_hat: vx_hat_full.iter().map(window).collect(),
            lambda,
            stiffness: samples.stiffness,
        }
    }

    /// Number of free dofs `n_f`.
    pub fn n_free(&self) -> usize {
        self.free.len()
    }

    /// Generalised mass of free dof `a` (kg or kg m²).
    pub fn mass(&self, a: usize) -> f64 {
        self.masses[a]
    }

    /// Steady-current stiffness coefficient `K_{ab,k}` (N/m), `|k| <= 2 k_max`.
    pub fn stiffness(&self, a: usize, b: usize, k: i64) -> c64 {
        let w = 4 * self.k_max + 1;
        self.stiffness[(a * self.n_free() + b) * w + (k + 2 * self.k_max as i64) as usize]
    }

    /// The Hill matrix `T(s)` truncated at `|k| <= harmonics`, row-major, dimension
    /// `n_f (2K + 1)`.
    #[track_caller]
    pub fn matrix(&self, s: c64, harmonics: usize) -> Vec<c64> {
        assert!(
            harmonics <= self.k_max,
            "HillSystem::matrix: K = {harmonics} > k_max = {}",
            self.k_max
        );
        let (nf, kk) = (self.n_free(), harmonics as i64);
        let dim = nf * (2 * harmonics + 1);
        let mut t = vec![c64::new(0.0, 0.0); dim * dim];
        let idx = |k: i64, a: usize| (k + kk) as usize * nf + a;
        let (nr, sp) = (self.ring_coils as i64, self.samples_per_period as f64);
        let norm = 1.0 / (sp * self.ring_samples as f64);
        for k in -kk..=kk {
            let inv_d = self.inverse_symbol(s, k);
            for kp in -kk..=kk {
                let d = k - kp;
                let phase = c64::from_polar(norm, 2.0 * PI * (d * self.k0 as i64) as f64 / sp);
                let sk = s + c64::new(0.0, kp as f64 * self.omega);
                for a in 0..nf {
                    for b in 0..nf {
                        // -G = +phase Σ (the sum carries G's minus sign).
                        let sum = self.coupling_sum(a, b, d * nr, sk, &inv_d);
                        t[idx(k, a) * dim + idx(kp, b)] = phase * sum - self.stiffness(a, b, d);
                    }
                }
            }
            let sk = s + c64::new(0.0, k as f64 * self.omega);
            for a in 0..nf {
                t[idx(k, a) * dim + idx(k, a)] += self.masses[a] * sk * sk + self.damping[a] * sk;
            }
        }
        t
    }

    /// Characteristic function `det T(s) / det T_rr(s)` (the determinant of the Schur
    /// complement onto the central harmonic `k = 0`) and the scale `Π_a m_a |s|²` of its terms.
    pub fn characteristic(&self, s: c64, harmonics: usize) -> (c64, f64) {
        let nf = self.n_free();
        let dim = nf * (2 * harmonics + 1);
        let t = self.matrix(s, harmonics);
        let outer: Vec<usize> = (0..dim).filter(|&i| i / nf != harmonics).collect();
        let t_rr: Vec<c64> = outer
            .iter()
            .flat_map(|&i| outer.iter().map(move |&j| (i, j)))
            .map(|(i, j)| t[i * dim + j])
            .collect();
        let f = Lu::new(t, dim).determinant() / Lu::new(t_rr, outer.len()).determinant();
        let scale = self
            .masses
            .iter()
            .map(|m| m * s.norm_sqr())
            .product::<f64>()
            .max(f64::MIN_POSITIVE);
        (f, scale)
    }

    /// `1 / D(s, ω_l)` for `l = j + kN`, `j` over the kept bins.
    fn inverse_symbol(&self, s: c64, k: i64) -> Vec<c64> {
        let (l_max, cut) = ((self.lambda.len() / 2) as i64, self.cutoff as i64);
        let w = 2.0 * PI / (self.ring_samples as f64 * self.dt);
        (-cut..=cut)
            .map(|j| {
                let l = j + k * self.ring_coils as i64;
                let lam = self.lambda[(l + l_max) as usize];
                1.0 / (self.resistance + (s + c64::new(0.0, w * l as f64)) * lam)
            })
            .collect()
    }

    /// `Σ_j conj(PA_a[j]) (VX_b + sk PB_b)[j + shift] inv_d[j]` over the kept bins.
    fn coupling_sum(&self, a: usize, b: usize, shift: i64, sk: c64, inv_d: &[c64]) -> c64 {
        let cut = self.cutoff as i64;
        let (lo, hi) = ((-cut).max(-cut - shift), cut.min(cut - shift));
        let (pa, pb, vb) = (&self.psi_hat[a], &self.psi_hat[b], &self.vx_hat[b]);
        let mut sum = c64::new(0.0, 0.0);
        for j in lo..=hi {
            let (ja, jb) = ((j + cut) as usize, (j + shift + cut) as usize);
            sum += pa[ja].conj() * (vb[jb] + sk * pb[jb]) * inv_d[ja];
        }
        sum
    }
}

/// Flux derivatives of coil 0 along the passage and the stiffness coefficients `K_{ab,k}`.
fn sample_flux(
    model: &Maglev,
    speed: f64,
    gap: f64,
    free: &[Dof],
    grid: &crate::steady::PulseGrid,
    s_per: usize,
    k_max: usize,
) -> FluxSamples {
    let (ns, nf) = (grid.g.len(), free.len());
    let x_edge = model.influence_half_length(gap);
    let mut dofs = vec![Dof::X];
    dofs.extend(free.iter().copied().filter(|d| *d != Dof::X));
    let mut psi = vec![vec![0.0; ns]; nf];
    let mut vx = vec![vec![0.0; ns]; nf];
    let w = 4 * k_max + 1;
    let mut stiffness = vec![c64::new(0.0, 0.0); nf * nf * w];
    let reach = (x_edge / (speed * grid.dt)).ceil() as usize + 1;
    for n in grid.k0.saturating_sub(reach)..(grid.k0 + reach).min(ns) {
        let tau_steps = n as i64 - grid.k0 as i64;
        let xi = speed * tau_steps as f64 * grid.dt;
        if xi.abs() > x_edge {
            continue;
        }
        let jet = model.flux_at_offset(xi, gap, &dofs, JetOrder::Hessian);
        for (a, da) in free.iter().enumerate() {
            psi[a][n] = jet.grad[da.index()];
            vx[a][n] = speed * jet.hess[Dof::X.index()][da.index()];
            for (b, db) in free.iter().enumerate() {
                let gh = grid.g[n] * jet.hess[da.index()][db.index()] / s_per as f64;
                for (h, kc) in stiffness[(a * nf + b) * w..(a * nf + b + 1) * w]
                    .iter_mut()
                    .enumerate()
                {
                    let k = h as i64 - 2 * k_max as i64;
                    *kc += c64::from_polar(gh, -2.0 * PI * (k * tau_steps) as f64 / s_per as f64);
                }
            }
        }
    }
    FluxSamples { psi, vx, stiffness }
}

/// Forward DFT of a real sequence.
fn fft(x: &[f64]) -> Vec<c64> {
    let mut buf: Vec<c64> = x.iter().map(|&v| c64::new(v, 0.0)).collect();
    FftPlanner::<f64>::new()
        .plan_fft_forward(buf.len())
        .process(&mut buf);
    buf
}

/// Largest `|j| < len/2` with `|X_j|` above [`SPECTRUM_CUTOFF`] of the peak (real input, so the
/// spectrum is Hermitian and the positive half suffices).
fn spectral_width(x: &[c64]) -> usize {
    let half = x.len() / 2;
    let peak = x[..half].iter().fold(0.0_f64, |m, c| m.max(c.norm()));
    x[..half]
        .iter()
        .rposition(|c| c.norm() > SPECTRUM_CUTOFF * peak)
        .unwrap_or(0)
}
