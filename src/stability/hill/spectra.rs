//! The coils' part `G(s)` of the Hill matrix: the flux spectra of every row and the coil
//! response `1 / D(s, ω)` on a ring, and their sums ([`Spectra::add_coupling`]).
//!
//! With `d = k - k'`, the bins `j` of a ring of `L` samples (`C` coils, `L = C S`; bin
//! frequency `ω_j = j Ω / C`) and `k0` the sample of `τ = 0` on it,
//!
//! ```text
//! -G[(a,k),(b,k')] = (e^{2πi d k0 / S} / (S L)) Σ_j conj(PA_a[j]) Y_{b,k'}[j + dC] W_s[j + kC],
//!     Y_{b,k'} = VX_b + (s + ik'Ω) PB_b      (formed once per evaluation),
//! ```
//!
//! and `W_s` the coil response on that ring. Two rings:
//! - **the steady state's ring** (`N` coils, `L = N S`, long enough for the slowest current to
//!   decay: [`crate::steady::spectral::Ring`]), `W_s[l] = 1 / D(s, ω_l)`;
//! - **the window ring**, when no surge is free: the flux derivatives `Ψ_a`, `v Ψ_xa` vanish
//!   beyond the influence edge (`|τ| <= m_e dt`), so the sum equals the time-domain one
//!   `Σ_n Ψ_a[n] e^{-ikΩτ_n} (w_s ⊛ e^{ik'Ωτ} Y)[n]` (Parseval), which reads the impulse
//!   response `w_s = IDFT(1 / D(s, ω_l))` of the steady state's ring at lags `|t| <= 2 m_e`
//!   only. On a ring of `L = C S >= 4 m_e + 1` samples holding those lags (zero elsewhere, no
//!   wrap-around) the circular sums equal the linear ones exactly, so
//!   `W_s = DFT_L(w_s on |t| <= 2 m_e)` and the spectra on `L` samples give the same `G` to
//!   round-off and to the bins dropped by [`SPECTRUM_CUTOFF`] (as on the long ring). `C` is
//!   `4 x_edge / p + 1` coils instead of `N = 2 x_edge / p + v τ ln(1/tol) / p`: 6x fewer bins
//!   at 30 m/s, at the cost of one FFT of each ring per evaluation. A free surge's rate
//!   coefficient is the steady current's over the whole ring (not windowed): the steady
//!   state's ring then.
//!
//! On a coil network ([`super::mesh`]) the rows are the unit's mesh-circuit modes on the steady
//! state's ring, each with its own kernel `1 / (1 + (s + iω_l) λ_m(ω_l T))`.

use super::dots::dots;
use super::mesh::MeshKernel;
use super::system::FluxSamples;
use crate::model::Maglev;
use crate::steady::spectral::{fft_forward, fft_inverse, smooth_ceil, Ring};
use faer::c64;
use std::f64::consts::PI;

/// Bins whose flux spectra are all below this fraction of their peak are dropped from the sums
/// (the products in the sums that are dropped are smaller still; see the module docs of
/// [`super::system`]).
pub const SPECTRUM_CUTOFF: f64 = 1e-6;

/// Two rows are one row counted twice ([`Spectra::restricted`]) when every kept spectrum of
/// the one is `±` the other's (one sign for all) to this fraction of the larger one's peak.
/// Mirror rows of the two-row vehicle agree to round-off (their profiles are computed apart);
/// the merged row's `G` then differs from the two rows' sum by at most this relative to its
/// terms, a first-order change of the roots of that size (`tests/hill.rs`: ζ to 1e-9).
pub const ROW_MIRROR_TOL: f64 = 1e-12;

/// The steady state's ring of the Hill system's samples and the influence half-width `m_e`
/// (samples) of the flux derivatives on it.
#[derive(Clone, Copy, Debug)]
pub(super) struct RingGrid {
    pub(super) ring: Ring,
    pub(super) m_edge: usize,
}

/// Kept bins `j = -cutoff..=cutoff` of one row's spectra of `Ψ_a` (`psi`), the circuits'
/// rate coefficients (`rate`: `Ψ_a` but for a free surge,
/// [`crate::effects::magnetic::surge_rate_emf`]) and `v Ψ_xa` (`vx`), real and imaginary
/// parts apart (index `j + cutoff`).
#[derive(Clone, Debug)]
pub(super) struct RowSpectra {
    pub(super) psi: Vec<Parts>,
    pub(super) rate: Vec<Parts>,
    pub(super) vx: Vec<Parts>,
}

/// A complex vector as real and imaginary parts (the dot products vectorise).
#[derive(Clone, Debug, Default)]
pub(super) struct Parts {
    pub(super) re: Vec<f64>,
    pub(super) im: Vec<f64>,
}

/// The coil response `W_s` on the spectra's ring.
#[derive(Clone, Debug)]
enum Kernel {
    /// `1 / D(s, ω_l)` on the steady state's ring: `Λ(ω_l)` for `l = -l_max..=l_max`, and
    /// `ω_l = l w`.
    Ring { lambda: Vec<f64>, w: f64 },
    /// The window ring: its length, the lags `2 m_e`, and the steady state's ring's bins
    /// (`ω_n` aliased to the signed bin, `Λ(ω_n)`, `n = 0..N S`).
    Window {
        len: usize,
        lags: usize,
        omega: Vec<f64>,
        lambda: Vec<f64>,
    },
    /// A network's mesh-circuit modes on the steady state's ring: mode `m`'s response
    /// `1 / (1 + (s + iω_l) λ_m(ω_l T))`, one per row ([`super::mesh`]).
    Mesh(Box<MeshKernel>),
}

/// The ring the spectra are taken on (module docs): the steady state's, or the window ring.
struct SpectralRing {
    grid: RingGrid,
    window: bool,
    /// Samples `L`, coils `C` (or `N`), sample of `τ = 0`.
    len: usize,
    coils: usize,
    k0: usize,
}

impl SpectralRing {
    /// The window ring unless `whole_ring` (a free surge) or it is not shorter than the steady
    /// state's.
    fn choose(grid: RingGrid, whole_ring: bool) -> SpectralRing {
        let (ns, s_per) = (grid.ring.ns, grid.ring.s_per);
        let window_coils = smooth_ceil((4 * grid.m_edge + 1).div_ceil(s_per));
        let window = !whole_ring && window_coils * s_per < ns && ns.is_multiple_of(s_per);
        let (len, coils, k0) = if window {
            (window_coils * s_per, window_coils, 0)
        } else {
            (ns, ns / s_per, grid.ring.k0)
        };
        SpectralRing {
            grid,
            window,
            len,
            coils,
            k0,
        }
    }

    /// DFT on this ring of samples `x` on the steady state's ring (on the window ring: the
    /// samples `|τ| <= m_e dt` at `τ mod L`).
    fn dft(&self, x: &[f64]) -> Vec<c64> {
        let mut buf = vec![c64::new(0.0, 0.0); self.len];
        if self.window {
            let (m, k0) = (self.grid.m_edge as i64, self.grid.ring.k0 as i64);
            for tau in -m..=m {
                buf[tau.rem_euclid(self.len as i64) as usize] =
                    c64::new(x[(tau + k0) as usize], 0.0);
            }
        } else {
            buf.iter_mut()
                .zip(x)
                .for_each(|(b, v)| *b = c64::new(*v, 0.0));
        }
        fft_forward(self.len, &mut buf);
        buf
    }
}

impl Kernel {
    /// The kernel's data on `on` for `l = -l_max..=l_max`. `Λ(ω_l)` depends on `l mod N` only
    /// (`ω_l T = 2π l / N`): `N` values, computed once ([`Ring::symbols`]).
    fn of(model: &Maglev, on: &SpectralRing, l_max: usize) -> Kernel {
        let ring = on.grid.ring;
        let ns = ring.ns;
        let symbols = ring.symbols(model);
        if on.window {
            Kernel::Window {
                len: on.len,
                lags: 2 * on.grid.m_edge,
                omega: (0..ns).map(|n| bin_omega(n, ns, ring.dt)).collect(),
                lambda: symbols,
            }
        } else {
            let l = l_max as i64;
            Kernel::Ring {
                lambda: (-l..=l)
                    .map(|l| symbols[l.rem_euclid(ns as i64) as usize])
                    .collect(),
                w: 2.0 * PI / (ns as f64 * ring.dt),
            }
        }
    }
}

/// The flux spectra of every coil row on one ring and the coil response on it.
#[derive(Clone, Debug)]
pub(super) struct Spectra {
    /// Coils on the spectra's ring (`N` or `C`, module docs).
    pub(super) coils: usize,
    /// Spectral half-width: bins `|j| <= cutoff` of the flux spectra are kept.
    pub(super) cutoff: usize,
    /// Samples on the ring `L` and the sample of `τ = 0`.
    len: usize,
    k0: usize,
    s_per: usize,
    /// `l_max = cutoff + k_max coils`: the kernel is needed on `l = -l_max..=l_max`.
    l_max: usize,
    resistance: f64,
    /// One row per coil row, or per mesh-circuit mode of a network's unit ([`Kernel::Mesh`]).
    rows: Vec<RowSpectra>,
    /// How many times each row counts in the sums over rows (two mirror rows merged: 2).
    weights: Vec<f64>,
    kernel: Kernel,
}

impl Spectra {
    /// The spectra of `rows`' samples for truncations up to `k_max`, on the window ring unless
    /// `whole_ring` (a free surge) or the window ring is not shorter.
    pub(super) fn of(
        model: &Maglev,
        rows: &[FluxSamples],
        grid: RingGrid,
        k_max: usize,
        whole_ring: bool,
    ) -> Spectra {
        let on = SpectralRing::choose(grid, whole_ring);
        let kernel = |l_max: usize| Kernel::of(model, &on, l_max);
        Spectra::with_kernel(rows, &on, k_max, kernel, model.guideway.resistance)
    }

    /// The spectra of a network's meshes (`rows[q]`: mesh `q`'s samples) on the steady state's
    /// ring, projected onto the mesh-circuit modes, one row per mode with its own kernel
    /// ([`super::mesh`]).
    pub(super) fn of_meshes(
        unit: &crate::network::unit::Unit,
        rows: &[FluxSamples],
        grid: RingGrid,
        k_max: usize,
    ) -> Spectra {
        let on = SpectralRing::choose(grid, true);
        let w = 2.0 * PI / (grid.ring.ns as f64 * grid.ring.dt);
        let kernel =
            |l_max: usize| Kernel::Mesh(Box::new(MeshKernel::new(unit, on.coils, w, l_max)));
        let mut spectra = Spectra::with_kernel(rows, &on, k_max, kernel, f64::NAN);
        if let Kernel::Mesh(modes) = &spectra.kernel {
            spectra.rows = modes.modal_rows(&spectra.rows, spectra.cutoff);
        }
        spectra
    }

    /// The kept bins of `rows`' spectra on `on` and the kernel `kernel(l_max)`.
    fn with_kernel(
        rows: &[FluxSamples],
        on: &SpectralRing,
        k_max: usize,
        kernel: impl FnOnce(usize) -> Kernel,
        resistance: f64,
    ) -> Spectra {
        // A sample vector that is exactly `±` one of an earlier row (a mirror image's) reuses
        // that row's spectrum, signed: the same bits as its own DFT.
        let mut full: Vec<[Vec<Vec<c64>>; 3]> = Vec::with_capacity(rows.len());
        let mut widths: Vec<usize> = Vec::new();
        // Within a row the rate coefficients are `Ψ_a` itself but for a free surge: the same
        // samples, the same spectrum.
        for (r, row) in rows.iter().enumerate() {
            let here = [&row.psi, &row.rate, &row.vx];
            let mut spectra: [Vec<Vec<c64>>; 3] = Default::default();
            for kind in 0..3 {
                for (a, x) in here[kind].iter().enumerate() {
                    let copy = (0..r).find_map(|q| {
                        let y = &[&rows[q].psi, &rows[q].rate, &rows[q].vx][kind][a];
                        signed_copy(x, y).map(|sign| (q, sign))
                    });
                    let spectrum = match copy {
                        Some((q, sign)) => full[q][kind][a].iter().map(|c| c * sign).collect(),
                        None if kind == 1 && *x == row.psi[a] => spectra[0][a].clone(),
                        None => {
                            let spectrum = on.dft(x);
                            widths.push(spectral_width(&spectrum));
                            spectrum
                        }
                    };
                    spectra[kind].push(spectrum);
                }
            }
            full.push(spectra);
        }
        let limit = on.len / 2 - 1 - k_max * on.coils;
        // A signed copy's width is its original's.
        let cutoff = widths.into_iter().max().unwrap_or(0).min(limit);
        let parts = |xs: &Vec<Vec<c64>>| -> Vec<Parts> {
            xs.iter().map(|x| kept_bins(x, cutoff)).collect()
        };
        let rows: Vec<RowSpectra> = full
            .iter()
            .map(|[psi, rate, vx]| RowSpectra {
                psi: parts(psi),
                rate: parts(rate),
                vx: parts(vx),
            })
            .collect();
        let l_max = cutoff + k_max * on.coils;
        Spectra {
            weights: vec![1.0; rows.len()],
            coils: on.coils,
            cutoff,
            len: on.len,
            k0: on.k0,
            s_per: on.grid.ring.s_per,
            l_max,
            resistance,
            rows,
            kernel: kernel(l_max),
        }
    }

    /// The spectra of the bogie dofs `keep` only (indices into the free dofs), with the same
    /// cutoff and kernel: [`Spectra::add_coupling`] then forms the kept entries of `-G` by the
    /// same operations as with every dof. Two rows whose kept spectra are `±` each other's
    /// ([`ROW_MIRROR_TOL`]; mirror rows on a group of dofs of one parity under `y → -y`) give
    /// equal terms `conj(PA_a) Y_b / D` (the sign squares away) and are merged into one row
    /// counted twice: the entries are then those of the full sum to that tolerance.
    pub(super) fn restricted(&self, keep: &[usize]) -> Spectra {
        let pick = |xs: &Vec<Parts>| keep.iter().map(|&a| xs[a].clone()).collect();
        let mut rows: Vec<RowSpectra> = Vec::new();
        let mut weights: Vec<f64> = Vec::new();
        for (r, w) in self.rows.iter().zip(&self.weights) {
            let row = RowSpectra {
                psi: pick(&r.psi),
                rate: pick(&r.rate),
                vx: pick(&r.vx),
            };
            // A network's meshes are coupled by the kernel: never merged.
            let merge = !matches!(self.kernel, Kernel::Mesh(_));
            match rows.iter().position(|q| merge && is_signed_copy(q, &row)) {
                Some(i) => weights[i] += w,
                None => {
                    rows.push(row);
                    weights.push(*w);
                }
            }
        }
        Spectra {
            rows,
            weights,
            kernel: self.kernel.clone(),
            ..*self
        }
    }

    /// On the window ring (its kernel costs two FFTs per evaluation).
    pub(super) fn on_window_ring(&self) -> bool {
        matches!(self.kernel, Kernel::Window { .. })
    }

    /// Rows in the sums over rows ([`Spectra::add_coupling`]'s cost is proportional).
    pub(super) fn n_rows(&self) -> usize {
        self.rows.len()
    }

    /// `W_s[l]` for `l = -l_max..=l_max` (index `l + l_max`; module docs): one kernel shared
    /// by every row, or one per row (a network's modes).
    fn kernels(&self, s: c64) -> Vec<Vec<c64>> {
        match &self.kernel {
            Kernel::Mesh(modes) => modes.responses(s),
            _ => vec![self.kernel(s)],
        }
    }

    /// The coil rows' shared `W_s[l]` (module docs).
    fn kernel(&self, s: c64) -> Vec<c64> {
        let l_max = self.l_max as i64;
        let r = self.resistance;
        match &self.kernel {
            Kernel::Ring { lambda, w } => (-l_max..=l_max)
                .map(|l| response(r, s, w * l as f64, lambda[(l + l_max) as usize]))
                .collect(),
            Kernel::Window {
                len,
                lags,
                omega,
                lambda,
            } => {
                let ns = omega.len();
                let mut w: Vec<c64> = omega
                    .iter()
                    .zip(lambda)
                    .map(|(om, lam)| response(r, s, *om, *lam))
                    .collect();
                fft_inverse(&mut w);
                let mut wl = vec![c64::new(0.0, 0.0); *len];
                let lags = *lags as i64;
                for t in -lags..=lags {
                    wl[t.rem_euclid(*len as i64) as usize] =
                        w[t.rem_euclid(ns as i64) as usize] / ns as f64;
                }
                fft_forward(*len, &mut wl);
                (-l_max..=l_max)
                    .map(|l| wl[l.rem_euclid(*len as i64) as usize])
                    .collect()
            }
            // One kernel per mode ([`Spectra::kernels`]).
            Kernel::Mesh(_) => Vec::new(),
        }
    }

    /// Add `-G(s)` to the row-major Hill matrix `t` of `n_f` unknowns per harmonic (the first
    /// `n_b`, the bogie's, magnetic), `|k| <= K`: `(n_f, n_b, K) = geometry`. The dot products
    /// of one `u_{a,k}` with the `Y_{b,k'}` of every `b` run in one pass ([`dots`]: `u` loaded
    /// once for up to three `b`), each with the operations of one column's dot product (the same bits,
    /// [`super::dots`]).
    pub(super) fn add_coupling(
        &self,
        t: &mut [c64],
        s: c64,
        omega: f64,
        (nf, nb, harmonics): (usize, usize, usize),
    ) {
        let kk = harmonics as i64;
        let dim = nf * (2 * harmonics + 1);
        let idx = |k: i64, a: usize| (k + kk) as usize * nf + a;
        // Each kernel's real and imaginary parts apart, so that `u` vectorises.
        let kernels: Vec<Parts> = self
            .kernels(s)
            .iter()
            .map(|k| Parts {
                re: k.iter().map(|w| w.re).collect(),
                im: k.iter().map(|w| w.im).collect(),
            })
            .collect();
        let nr = self.coils as i64;
        let cut = self.cutoff as i64;
        let width = (2 * cut + 1) as usize;
        let (mut ur, mut ui) = (vec![0.0; width], vec![0.0; width]);
        let mut y = RateColumns::new(width, (2 * harmonics + 1) * nb);
        let mut sums = vec![[0.0; 2]; nb];
        for (r, (row, weight)) in self.rows.iter().zip(&self.weights).enumerate() {
            y.fill(row, s, omega, nb, harmonics);
            let kernel = &kernels[r.min(kernels.len() - 1)];
            for k in -kk..=kk {
                let start = (k * nr + self.l_max as i64 - cut) as usize;
                let inv_d = (
                    &kernel.re[start..start + width],
                    &kernel.im[start..start + width],
                );
                for a in 0..nb {
                    // u = conj(PA_a) W on the kept bins, split into real and imaginary parts.
                    let pa = &row.psi[a];
                    conj_times(&pa.re, &pa.im, inv_d, &mut ur, &mut ui);
                    for kp in -kk..=kk {
                        let Some((ja, jb, len, phase)) = self.pair_bins(k - kp) else {
                            continue;
                        };
                        let u = (&ur[ja..ja + len], &ui[ja..ja + len]);
                        let first = (kp + kk) as usize * nb;
                        dots(u, |b| y.slice(first + b, jb, len), &mut sums);
                        // The weight is 1 or 2: the product is exact.
                        let phase = phase * weight;
                        for (b, sum) in sums.iter().enumerate() {
                            // -G = +phase Σ (the sum carries G's minus sign).
                            t[idx(k, a) * dim + idx(kp, b)] += phase * c64::new(sum[0], sum[1]);
                        }
                    }
                }
            }
        }
    }
}

/// The coil response `1 / D = 1 / (R + (s + iω) Λ)` at one bin, by one division
/// (`conj(D) / |D|²`; the complex quotient `1.0 / D` divides twice: the two divisions per bin
/// were a fifth of a `K = 2` evaluation's kernel).
#[inline]
fn response(r: f64, s: c64, omega: f64, lambda: f64) -> c64 {
    let (dr, di) = (r + s.re * lambda, (s.im + omega) * lambda);
    let inv = 1.0 / (dr * dr + di * di);
    c64::new(dr * inv, -di * inv)
}

/// `u = conj(p) w` on the kept bins, real and imaginary parts apart (the operations of
/// `c64::new(p_re, -p_im) * w`).
fn conj_times(pr: &[f64], pi: &[f64], (wr, wi): (&[f64], &[f64]), ur: &mut [f64], ui: &mut [f64]) {
    let n = wr.len();
    let (pr, pi, wi, ur, ui) = (&pr[..n], &pi[..n], &wi[..n], &mut ur[..n], &mut ui[..n]);
    for j in 0..n {
        let (a, b) = (pr[j], -pi[j]);
        let (c, d) = (wr[j], wi[j]);
        ur[j] = a * c - b * d;
        ui[j] = a * d + b * c;
    }
}

/// `Y_{b,k'} = VX_b + (s + ik'Ω) PB_b` on the kept bins of one row, column `(k' + K) n_b + b`
/// of `width` bins, real and imaginary parts apart, in one buffer reused across rows.
struct RateColumns {
    width: usize,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl RateColumns {
    fn new(width: usize, columns: usize) -> RateColumns {
        RateColumns {
            width,
            re: vec![0.0; width * columns],
            im: vec![0.0; width * columns],
        }
    }

    /// The columns of `row` at `s` (the operations of `VX + s_k' PB` in complex arithmetic).
    fn fill(&mut self, row: &RowSpectra, s: c64, omega: f64, nb: usize, harmonics: usize) {
        let (kk, w) = (harmonics as i64, self.width);
        for kp in -kk..=kk {
            let sk = s + c64::new(0.0, kp as f64 * omega);
            for b in 0..nb {
                let col = ((kp + kk) as usize * nb + b) * w;
                let (vx, pb) = (&row.vx[b], &row.rate[b]);
                let (vr, vi, pr, pi) = (&vx.re[..w], &vx.im[..w], &pb.re[..w], &pb.im[..w]);
                let (yr, yi) = (&mut self.re[col..col + w], &mut self.im[col..col + w]);
                for j in 0..w {
                    yr[j] = vr[j] + sk.re * pr[j] - sk.im * pi[j];
                    yi[j] = vi[j] + sk.re * pi[j] + sk.im * pr[j];
                }
            }
        }
    }

    /// Bins `from .. from + len` of column `col`.
    fn slice(&self, col: usize, from: usize, len: usize) -> (&[f64], &[f64]) {
        let at = col * self.width + from;
        (&self.re[at..at + len], &self.im[at..at + len])
    }
}

impl Spectra {
    /// For the harmonic difference `d = k - k'`: the bins `j` with `j` and `j + dC` both kept,
    /// as the start of `j` and of `j + dC` among the kept bins and their count, and the factor
    /// `e^{2πi d k0 / S} / (S L)` of the sums (module docs); `None` when no bin pairs.
    fn pair_bins(&self, d: i64) -> Option<(usize, usize, usize, c64)> {
        let (cut, shift) = (self.cutoff as i64, d * self.coils as i64);
        let (lo, hi) = ((-cut).max(-cut - shift), cut.min(cut - shift));
        if lo > hi {
            return None;
        }
        let sp = self.s_per as f64;
        let angle = 2.0 * PI * (d * self.k0 as i64) as f64 / sp;
        let phase = c64::from_polar(1.0 / (sp * self.len as f64), angle);
        let bins = ((lo + cut) as usize, (lo + shift + cut) as usize);
        Some((bins.0, bins.1, (hi - lo + 1) as usize, phase))
    }
}

/// `x = σ y` exactly for one `σ = ±1` (the first that holds).
fn signed_copy(x: &[f64], y: &[f64]) -> Option<f64> {
    [1.0, -1.0]
        .into_iter()
        .find(|&sign| x.len() == y.len() && x.iter().zip(y).all(|(a, b)| *a == sign * b))
}

/// Every spectrum of `row` is `σ` times `of`'s, one sign `σ = ±1` for all, to
/// [`ROW_MIRROR_TOL`] of the larger peak of each pair.
fn is_signed_copy(of: &RowSpectra, row: &RowSpectra) -> bool {
    let pairs = || {
        [
            (&of.psi, &row.psi),
            (&of.rate, &row.rate),
            (&of.vx, &row.vx),
        ]
        .into_iter()
        .flat_map(|(a, b)| a.iter().zip(b))
    };
    [1.0, -1.0].into_iter().any(|sign| {
        pairs().all(|(a, b)| {
            let peak = |x: &Parts| {
                x.re.iter()
                    .chain(&x.im)
                    .fold(0.0_f64, |m, v| m.max(v.abs()))
            };
            let tol = ROW_MIRROR_TOL * peak(a).max(peak(b));
            let diff =
                |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(p, q)| (q - sign * p).abs() <= tol);
            diff(&a.re, &b.re) && diff(&a.im, &b.im)
        })
    })
}

/// Bins `j = -cutoff..=cutoff` of the full spectrum `x` (index `j + cutoff`).
fn kept_bins(x: &[c64], cutoff: usize) -> Parts {
    let n = x.len() as i64;
    let (re, im) = if cutoff < x.len() {
        // The negative bins, then `0..=cutoff`, without the index arithmetic.
        let negative = &x[x.len() - cutoff..];
        negative
            .iter()
            .chain(&x[..=cutoff])
            .map(|c| (c.re, c.im))
            .unzip()
    } else {
        (-(cutoff as i64)..=cutoff as i64)
            .map(|j| {
                let c = x[j.rem_euclid(n) as usize];
                (c.re, c.im)
            })
            .unzip()
    };
    Parts { re, im }
}

/// Largest `|j| < len/2` with `|X_j|` above [`SPECTRUM_CUTOFF`] of the peak (real input, so the
/// spectrum is Hermitian and the positive half suffices). The moduli `|X_j|` (`hypot`, ~10x a
/// squared modulus) are formed only where the squared moduli cannot decide: for the peak's
/// candidates within [`SQUARE_MARGIN`] of the largest square, and for the bins within it of
/// the squared threshold; the result is that of comparing every `|X_j|` (the same bits).
fn spectral_width(x: &[c64]) -> usize {
    let half = x.len() / 2;
    let x = &x[..half];
    let top = x.iter().fold(0.0_f64, |m, c| m.max(c.norm_sqr()));
    // Squares that neither overflow nor lose precision to underflow: else every modulus.
    let safe = |q: f64| (1e-280..=1e280).contains(&q);
    if !safe(top) {
        return exact_width(x);
    }
    let floor = top * (1.0 - SQUARE_MARGIN);
    let peak = x
        .iter()
        .filter(|c| c.norm_sqr() >= floor)
        .fold(0.0_f64, |m, c| m.max(c.norm()));
    let limit = SPECTRUM_CUTOFF * peak;
    let square = limit * limit;
    if !safe(square) {
        return exact_width(x);
    }
    let (below, above) = (
        square * (1.0 - SQUARE_MARGIN),
        square * (1.0 + SQUARE_MARGIN),
    );
    x.iter()
        .rposition(|c| {
            let q = c.norm_sqr();
            q > above || (q >= below && c.norm() > limit)
        })
        .unwrap_or(0)
}

/// Relative margin within which a squared modulus does not decide a comparison of moduli in
/// [`spectral_width`]: the square and `hypot` are each within a few units of the last place
/// (~1e-15 relative) of the exact values, so a margin of 1e-10 leaves every doubtful case to
/// the moduli themselves.
const SQUARE_MARGIN: f64 = 1e-10;

/// [`spectral_width`] by the moduli of every bin of the positive half `x`.
fn exact_width(x: &[c64]) -> usize {
    let peak = x.iter().fold(0.0_f64, |m, c| m.max(c.norm()));
    x.iter()
        .rposition(|c| c.norm() > SPECTRUM_CUTOFF * peak)
        .unwrap_or(0)
}

/// Angular frequency of DFT bin `n` of `ns` samples at spacing `dt` (signed, rad/s), as the
/// steady state's ring ([`crate::steady::spectral`]).
fn bin_omega(n: usize, ns: usize, dt: f64) -> f64 {
    let signed = if n <= ns / 2 {
        n as f64
    } else {
        n as f64 - ns as f64
    };
    2.0 * PI * signed / (ns as f64 * dt)
}
