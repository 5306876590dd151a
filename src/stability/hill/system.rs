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
//! Cost: per evaluation of `T(s)`, `2 n_f² (2K + 1)²` complex dot products over the kept bins
//! (`u_k = conj(PA_a) / D_k` is formed once per `k` and `a`; real and imaginary parts are
//! stored apart so that the dot products vectorise).
//!
//! Index of the unknown `p_{a,k}` in `T`: `(k + K) n_f + a` (harmonic-major).

use super::lu::Lu;
use crate::effects::magnetic::{surge_rate_emf, Coupling};
use crate::effects::Mechanics;
use crate::geometry::Dof;
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::steady::profile::FluxProfile;
use crate::steady::spectral::{fft_plan, pulse_from_profile, Ring};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use std::borrow::Cow;
use std::f64::consts::PI;

/// Bins whose flux spectra are all below this fraction of their peak are dropped from the sums
/// (the products in the sums that are dropped are smaller still; see the module docs).
pub const SPECTRUM_CUTOFF: f64 = 1e-6;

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
    /// Mass matrix `M` of the free dofs (row-major).
    masses: Vec<f64>,
    /// `K^mech`, `D^mech` of the mechanical effects (row-major; [`crate::effects::Mechanics`]).
    mech_stiffness: Vec<f64>,
    mech_damping: Vec<f64>,
    resistance: f64,
    ring_samples: usize,
    k0: usize,
    dt: f64,
    /// Position of a free surge among the free dofs: its unknowns are the rate amplitudes
    /// `(s + ikΩ) p_{x,k}` (the position is neutral, [`crate::effects::magnetic`]), and the
    /// integral gain `k_i` of a speed loop, whose state `δs_k = -p_{x,k}` is eliminated.
    surge: Option<(usize, f64)>,
    /// The flux spectra of every coil row (rows are not coupled: `G` sums over them).
    rows: Vec<RowSpectra>,
    lambda: Vec<f64>,
    /// `K_{ab,k}` summed over the rows.
    stiffness: Vec<c64>,
}

/// Kept bins `j = -cutoff..=cutoff` of one row's spectra of `Ψ_a` and `v Ψ_xa`, real and
/// imaginary parts apart (index `j + cutoff`).
#[derive(Clone, Debug)]
struct RowSpectra {
    psi_re: Vec<Vec<f64>>,
    psi_im: Vec<Vec<f64>>,
    /// The rate coefficients of the circuits, `Ψ_a` but for a free surge
    /// ([`crate::effects::magnetic::surge_rate_emf`]).
    rate_re: Vec<Vec<f64>>,
    rate_im: Vec<Vec<f64>>,
    vx_re: Vec<Vec<f64>>,
    vx_im: Vec<Vec<f64>>,
}

/// Samples of `Ψ_a`, `v Ψ_xa` and `g Ψ_ab` on the ring (zero outside the influence region).
struct FluxSamples {
    psi: Vec<Vec<f64>>,
    rate: Vec<Vec<f64>>,
    vx: Vec<Vec<f64>>,
    /// `K_{ab,k}`, layout `[(a n_f + b)(4K + 1) + k + 2K]`.
    stiffness: Vec<c64>,
}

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
        let x_edge = model.influence_half_length(gap);
        let profiles: Vec<FluxProfile> = model
            .rows()
            .iter()
            .map(|row| FluxProfile::with_edge(row, gap, step, x_edge, &dofs, JetOrder::Hessian))
            .collect();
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
        let gap = profiles[0].gap;
        let period = model.guideway.pitch / speed;
        let free = model.vehicle.free_dofs.clone();
        let (rows_hat, stiffness, (ns, k0, dt)) =
            row_spectra(model, speed, profiles, &free, k_max, s_per);
        let ring_coils = ns / s_per;
        let limit = ns / 2 - 1 - k_max * ring_coils;
        let cutoff = rows_hat
            .iter()
            .flat_map(|(psi, vx, rate)| psi.iter().chain(vx).chain(rate))
            .map(|x| spectral_width(x))
            .max()
            .unwrap_or(0)
            .min(limit);
        let window = |x: &Vec<c64>| -> Vec<c64> {
            (-(cutoff as i64)..=cutoff as i64)
                .map(|j| x[j.rem_euclid(ns as i64) as usize])
                .collect()
        };
        let parts = |x: &[Vec<c64>]| -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
            x.iter()
                .map(|x| {
                    let w = window(x);
                    (
                        w.iter().map(|c| c.re).collect(),
                        w.iter().map(|c| c.im).collect(),
                    )
                })
                .unzip()
        };
        let rows = rows_hat
            .iter()
            .map(|(psi, vx, rate)| {
                let (psi_re, psi_im) = parts(psi);
                let (vx_re, vx_im) = parts(vx);
                let (rate_re, rate_im) = parts(rate);
                RowSpectra {
                    psi_re,
                    psi_im,
                    rate_re,
                    rate_im,
                    vx_re,
                    vx_im,
                }
            })
            .collect();
        let l_max = (cutoff + k_max * ring_coils) as i64;
        // Λ(ω_l) depends on l mod N only (ω_l T = 2π l / N): N values, computed once.
        let ring = Ring { dt, k0, ns, s_per };
        let symbols = ring.symbols(model);
        let lambda = (-l_max..=l_max)
            .map(|l| symbols[l.rem_euclid(ns as i64) as usize])
            .collect();
        // The mechanical effects at the reference motion, as in the linearisation.
        let mech = Mechanics::new(&model.vehicle, &free, [0.0; 6]);
        let (k_mech, d_mech) = mech.reference_jacobian(speed, gap);
        let nf = mech.nf();
        let body = mech.body.as_ref().map_or(Vec::new(), |b| b.free.clone());
        // The controller state eliminated: δs = G δq (δs' = G δq'), a stiffness H G on x.
        let (h, g) = mech.controller_jacobian();
        let surge = free.iter().position(|d| *d == Dof::X).map(|x| {
            let hg: f64 = (0..h.ncols()).map(|c| h[(x, c)] * g[(c, x)]).sum();
            (x, -hg)
        });
        let flat = |m: &faer::Mat<f64>| (0..nf * nf).map(|i| m[(i / nf, i % nf)]).collect();
        HillSystem {
            speed,
            gap,
            period,
            omega: 2.0 * PI / period,
            k_max,
            ring_coils,
            samples_per_period: s_per,
            cutoff,
            masses: flat(&mech.mass),
            mech_stiffness: flat(&k_mech),
            mech_damping: flat(&d_mech),
            free,
            body,
            surge,
            resistance: model.guideway.resistance,
            ring_samples: ns,
            k0,
            dt,
            rows,
            lambda,
            stiffness,
        }
    }

    /// Number of mechanical unknowns per harmonic `n_f`: the bogie's free dofs, then a car
    /// body's.
    pub fn n_free(&self) -> usize {
        self.free.len() + self.body.len()
    }

    /// Name of unknown `a`, as [`crate::effects::StateLayout::name`].
    pub fn name(&self, a: usize) -> String {
        crate::effects::coordinate_name(&self.free, &self.body, a)
    }

    /// Generalised mass of free dof `a` (kg or kg m²): the diagonal of the mass matrix.
    pub fn mass(&self, a: usize) -> f64 {
        self.masses[a * self.n_free() + a]
    }

    /// `K^mech_ab` of the mechanical effects (N/m).
    pub fn mechanical_stiffness(&self, a: usize, b: usize) -> f64 {
        self.mech_stiffness[a * self.n_free() + b]
    }

    /// Steady-current stiffness coefficient `K_{ab,k}` (N/m), `|k| <= 2 k_max`.
    pub fn stiffness(&self, a: usize, b: usize, k: i64) -> c64 {
        let w = 4 * self.k_max + 1;
        self.stiffness[(a * self.free.len() + b) * w + (k + 2 * self.k_max as i64) as usize]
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
        // The magnetic terms couple the bogie's unknowns only.
        let nb = self.free.len();
        let dim = nf * (2 * harmonics + 1);
        let mut t = vec![c64::new(0.0, 0.0); dim * dim];
        let idx = |k: i64, a: usize| (k + kk) as usize * nf + a;
        let (nr, sp) = (self.ring_coils as i64, self.samples_per_period as f64);
        let norm = 1.0 / (sp * self.ring_samples as f64);
        let cut = self.cutoff as i64;
        let width = (2 * cut + 1) as usize;
        let (mut ur, mut ui) = (vec![0.0; width], vec![0.0; width]);
        for k in -kk..=kk {
            let inv_d = self.inverse_symbol(s, k);
            for kp in -kk..=kk {
                for a in 0..nb {
                    for b in 0..nb {
                        t[idx(k, a) * dim + idx(kp, b)] = -self.stiffness(a, b, k - kp);
                    }
                }
            }
            for row in &self.rows {
                for a in 0..nb {
                    // u = conj(PA_a) / D on the kept bins, split into real and imaginary parts.
                    let (pr, pi) = (&row.psi_re[a], &row.psi_im[a]);
                    for j in 0..width {
                        let u = c64::new(pr[j], -pi[j]) * inv_d[j];
                        (ur[j], ui[j]) = (u.re, u.im);
                    }
                    for kp in -kk..=kk {
                        let d = k - kp;
                        let phase =
                            c64::from_polar(norm, 2.0 * PI * (d * self.k0 as i64) as f64 / sp);
                        let sk = s + c64::new(0.0, kp as f64 * self.omega);
                        let shift = d * nr;
                        // Bins j with j and j + shift both kept.
                        let (lo, hi) = ((-cut).max(-cut - shift), cut.min(cut - shift));
                        if lo > hi {
                            continue;
                        }
                        let (ja, jb, len) = (
                            (lo + cut) as usize,
                            (lo + shift + cut) as usize,
                            (hi - lo + 1) as usize,
                        );
                        for b in 0..nb {
                            let (vx, pb) = dot2(
                                (&ur[ja..ja + len], &ui[ja..ja + len]),
                                (&row.vx_re[b][jb..jb + len], &row.vx_im[b][jb..jb + len]),
                                (&row.rate_re[b][jb..jb + len], &row.rate_im[b][jb..jb + len]),
                            );
                            // -G = +phase Σ (the sum carries G's minus sign).
                            t[idx(k, a) * dim + idx(kp, b)] += phase * (vx + sk * pb);
                        }
                    }
                }
            }
            // Inertia and the mechanical effects: M s_k² - D s_k - K^mech on the block (k, k).
            let sk = s + c64::new(0.0, k as f64 * self.omega);
            for a in 0..nf {
                for b in 0..nf {
                    let ab = a * nf + b;
                    t[idx(k, a) * dim + idx(k, b)] += self.masses[ab] * sk * sk
                        - self.mech_damping[ab] * sk
                        - self.mech_stiffness[ab];
                }
            }
        }
        if let Some((x, ki)) = self.surge {
            // Unknown w = (s + ik'Ω) p_{x,k'}: every entry of its column carries that factor
            // (no position terms; the circuits' rate term is s_k' times the surge coefficient);
            // the speed loop's k_i p_x = k_i w / s_k on the diagonal.
            for kp in -kk..=kk {
                let sk = s + c64::new(0.0, kp as f64 * self.omega);
                let col = idx(kp, x);
                for row in 0..dim {
                    t[row * dim + col] /= sk;
                }
                t[col * dim + col] += ki / sk;
            }
        }
        t
    }

    /// Free-dof index of a free surge, if any.
    pub fn surge_index(&self) -> Option<usize> {
        self.surge.map(|(x, _)| x)
    }

    /// The start of the surge root: `T_xx(s) ≈ m s + d + k_i / s` near the axis, `d` from the
    /// averaged model at a small real `s` (module docs of [`super`]); the root of
    /// `m s² + d s + k_i` with `Im s >= 0`, or `-d/m` without a speed loop.
    pub fn surge_start(&self) -> Option<c64> {
        let (x, ki) = self.surge?;
        let nf = self.n_free();
        let probe = c64::new(-1e-6, 0.0);
        let t = self.matrix(probe, 0);
        let m = self.mass(x);
        let d = t[x * nf + x] - m * probe - ki / probe;
        let disc = (d * d - 4.0 * m * ki).sqrt();
        let r = (-d + disc) / (2.0 * m);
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
}

/// Full spectra of `Ψ_a` and `v Ψ_xa` of every coil row (row `r` of [`Maglev::rows`] from
/// `profiles[r]`), their stiffness coefficients `K_{ab,k}` summed over the rows, and the ring
/// they share `(N S, k0, dt)` (asserted equal across rows: same influence edge).
#[allow(clippy::type_complexity)]
fn row_spectra(
    model: &Maglev,
    speed: f64,
    profiles: &[FluxProfile],
    free: &[Dof],
    k_max: usize,
    s_per: usize,
) -> (Vec<RowHat>, Vec<c64>, (usize, usize, f64)) {
    let mut rows_hat = Vec::with_capacity(profiles.len());
    let mut stiffness: Vec<c64> = Vec::new();
    let mut ring: Option<(usize, usize, f64)> = None;
    for (profile, row_model) in profiles.iter().zip(&model.rows()) {
        let Some(stride) = grid_stride(model, profile, s_per) else {
            panic!(
                "HillSystem: profile step {} does not divide the grid step",
                profile.step
            )
        };
        let sub = subsample(profile, stride);
        let grid = pulse_from_profile(row_model, speed, &sub, s_per);
        let r = row_model.guideway.resistance;
        let samples = sample_flux(&sub, (speed, r), free, &grid, s_per, k_max);
        if stiffness.is_empty() {
            stiffness = samples.stiffness;
        } else {
            stiffness
                .iter_mut()
                .zip(&samples.stiffness)
                .for_each(|(a, b)| *a += b);
        }
        let psi: Vec<Vec<c64>> = samples.psi.iter().map(|x| fft(x)).collect();
        let vx: Vec<Vec<c64>> = samples.vx.iter().map(|x| fft(x)).collect();
        let rate: Vec<Vec<c64>> = samples.rate.iter().map(|x| fft(x)).collect();
        if let Some((ns, k0, _)) = ring {
            assert_eq!(
                (ns, k0),
                (grid.g.len(), grid.k0),
                "HillSystem: the rows' profiles must share one ring (same influence edge)"
            );
        } else {
            ring = Some((grid.g.len(), grid.k0, grid.dt));
        }
        rows_hat.push((psi, vx, rate));
    }
    (rows_hat, stiffness, ring.expect("at least one coil row"))
}

/// One row's spectra of `Ψ_a`, `v Ψ_xa` and the circuits' rate coefficients.
type RowHat = (Vec<Vec<c64>>, Vec<Vec<c64>>, Vec<Vec<c64>>);

/// `(Σ u x, Σ u y)` for complex vectors given as (real, imaginary) slices of equal length;
/// four independent accumulators per sum so that the loop vectorises.
fn dot2(u: (&[f64], &[f64]), x: (&[f64], &[f64]), y: (&[f64], &[f64])) -> (c64, c64) {
    const W: usize = 4;
    let (mut xr, mut xi, mut yr, mut yi) = ([0.0; W], [0.0; W], [0.0; W], [0.0; W]);
    let n = u.0.len();
    let m = n - n % W;
    for c in (0..m).step_by(W) {
        for l in 0..W {
            let (a, b) = (u.0[c + l], u.1[c + l]);
            xr[l] += a * x.0[c + l] - b * x.1[c + l];
            xi[l] += a * x.1[c + l] + b * x.0[c + l];
            yr[l] += a * y.0[c + l] - b * y.1[c + l];
            yi[l] += a * y.1[c + l] + b * y.0[c + l];
        }
    }
    for c in m..n {
        let (a, b) = (u.0[c], u.1[c]);
        xr[0] += a * x.0[c] - b * x.1[c];
        xi[0] += a * x.1[c] + b * x.0[c];
        yr[0] += a * y.0[c] - b * y.1[c];
        yi[0] += a * y.1[c] + b * y.0[c];
    }
    let s = |v: [f64; W]| v.iter().sum::<f64>();
    (c64::new(s(xr), s(xi)), c64::new(s(yr), s(yi)))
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

/// Flux derivatives of coil 0 along the passage and the stiffness coefficients `K_{ab,k}`.
fn sample_flux(
    profile: &FluxProfile,
    (speed, resistance): (f64, f64),
    free: &[Dof],
    grid: &crate::steady::PulseGrid,
    s_per: usize,
    k_max: usize,
) -> FluxSamples {
    let (ns, nf) = (grid.g.len(), free.len());
    let mut psi = vec![vec![0.0; ns]; nf];
    let mut vx = vec![vec![0.0; ns]; nf];
    let mut rate = vec![vec![0.0; ns]; nf];
    if let Some(x) = free.iter().position(|d| *d == Dof::X) {
        // The surge's circuit coefficient is the steady current's, over the whole ring.
        for (r, g) in rate[x].iter_mut().zip(&grid.g) {
            *r = surge_rate_emf(resistance, *g, speed);
        }
    }
    let w = 4 * k_max + 1;
    let mut stiffness = vec![c64::new(0.0, 0.0); nf * nf * w];
    let m_edge = profile.m_edge as i64;
    // Phases e^{-2πi k m / S} depend on m mod S only.
    let phases: Vec<c64> = (0..s_per)
        .map(|r| c64::from_polar(1.0, -2.0 * PI * r as f64 / s_per as f64))
        .collect();
    for tau_steps in -m_edge..=m_edge {
        let n = tau_steps + grid.k0 as i64;
        if n < 0 || n >= ns as i64 {
            continue;
        }
        let n = n as usize;
        let coupling = Coupling::of(profile.at(tau_steps), speed, free);
        for a in 0..nf {
            psi[a][n] = coupling.b[a];
            if free[a] != Dof::X {
                rate[a][n] = coupling.b[a];
            }
            vx[a][n] = coupling.c[a];
            for b in 0..nf {
                let gh = grid.g[n] * coupling.h[a][b] / s_per as f64;
                for (h, kc) in stiffness[(a * nf + b) * w..(a * nf + b + 1) * w]
                    .iter_mut()
                    .enumerate()
                {
                    let k = h as i64 - 2 * k_max as i64;
                    *kc += gh * phases[(k * tau_steps).rem_euclid(s_per as i64) as usize];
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

/// Forward DFT of a real sequence.
fn fft(x: &[f64]) -> Vec<c64> {
    let mut buf: Vec<c64> = x.iter().map(|&v| c64::new(v, 0.0)).collect();
    fft_plan(buf.len()).process(&mut buf);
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
