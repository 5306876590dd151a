//! Frequency-domain route to the steady state.
//!
//! Coil 0's current `g(τ)` (τ: time relative to the vehicle centre passing the coil centre)
//! obeys `R g(τ) + Σ_m L_m g'(τ - mT) = e(τ)` with the induced voltage `e = -dΨ_0/dt =
//! -v ∂Ψ_0/∂x`. On a ring of `N` coils (period `N T`) the Fourier coefficients are exact:
//! `G(ω_n) = E(ω_n) / (R + i ω_n Λ(ω_n))`, `ω_n = 2π n / (N T)`, `Λ` the inductance symbol. The
//! ring is long enough that a pulse wrapping around has decayed to the tolerance:
//! `N T ≥ 2 x_edge / v + τ_slow ln(1/tol)`.
//!
//! The force at time `t` is the periodisation `Q_a(t) = Σ_j g(t - jT) ∂Ψ_0/∂q_a(t - jT)`.

use super::profile::FluxProfile;
use super::SteadyState;
use crate::geometry::Dof;
use crate::guideway::Guideway;
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::quadrature::lagrange_weights;
use num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::cell::RefCell;
use std::sync::Arc;

/// Largest ring, in samples (guards against absurd inputs such as a speed of 1e-9 m/s).
pub(crate) const MAX_RING_SAMPLES: usize = 1 << 24;

/// One coil's steady current on the ring grid: `g[k]` at `τ_k = (k - k0) dt`.
#[derive(Clone, Debug)]
pub struct PulseGrid {
    /// Sample spacing (s).
    pub dt: f64,
    /// Index of `τ = 0` (vehicle centre over the coil centre).
    pub k0: usize,
    /// Current samples (A), periodic over the ring.
    pub g: Vec<f64>,
}

/// Points of the local Lagrange interpolation of [`PulseGrid::at`].
const INTERP_POINTS: usize = 10;

impl PulseGrid {
    /// The current at any `τ` by local Lagrange interpolation on [`INTERP_POINTS`] samples
    /// (the pulse is smooth on the scale of the gap / speed; with 256 samples per coil period the
    /// interpolation error is below 1e-12 of the peak, checked in the tests).
    pub fn at(&self, tau: f64) -> f64 {
        let n = self.g.len() as i64;
        let u = tau / self.dt + self.k0 as f64;
        let base = u.floor() as i64 - (INTERP_POINTS as i64 / 2 - 1);
        lagrange_weights::<INTERP_POINTS>(u, base as f64)
            .iter()
            .enumerate()
            .map(|(a, w)| w * self.g[(base + a as i64).rem_euclid(n) as usize])
            .fold(0.0, |sum, x| sum + x)
    }
}

/// Steady state at `speed` (m/s, > 0) and `gap` (m) by the frequency-domain route.
pub fn steady_spectral(model: &Maglev, speed: f64, gap: f64) -> SteadyState {
    steady_spectral_grid(model, speed, gap, model.samples_per_period).0
}

/// As [`steady_spectral`] with `s_per` samples per coil period, also returning the pulse grid
/// (of the first coil row when there are several).
pub fn steady_spectral_grid(
    model: &Maglev,
    speed: f64,
    gap: f64,
    s_per: usize,
) -> (SteadyState, PulseGrid) {
    if model.n_rows() > 1 {
        // Rows are independent circuits: one steady state per row, forces summed; one influence
        // edge for all rows (the widest, as the equilibrium and the linearisation use).
        let x_edge = model.influence_half_length(gap);
        let step = model.guideway.pitch / s_per as f64;
        let mut parts: Vec<(SteadyState, PulseGrid)> = model
            .rows()
            .iter()
            .map(|row| {
                let profile = FluxProfile::with_edge(
                    row,
                    gap,
                    step,
                    x_edge,
                    &[Dof::X, Dof::Y, Dof::Z],
                    JetOrder::Gradient,
                );
                steady_from_profile(row, speed, &profile, s_per)
            })
            .collect();
        let grid = parts[0].1.clone();
        let states = parts.drain(..).map(|p| p.0).collect();
        return (SteadyState::sum_rows(states), grid);
    }
    let profile = FluxProfile::new(
        model,
        gap,
        model.guideway.pitch / s_per as f64,
        &[Dof::X, Dof::Y, Dof::Z],
        JetOrder::Gradient,
    );
    steady_from_profile(model, speed, &profile, s_per)
}

/// The ring of the spectral route at one speed: `ns = N S` samples at spacing `dt`, `τ = 0` at
/// sample `k0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ring {
    /// Sample spacing (s).
    pub dt: f64,
    /// Index of `τ = 0`.
    pub k0: usize,
    /// Number of samples.
    pub ns: usize,
    /// Samples per coil period `S`.
    pub s_per: usize,
}

impl Ring {
    /// The ring for `speed` (m/s) and influence half-length `x_edge` (m), `s_per` samples per
    /// coil period: `N T >= 2 x_edge / v + τ_slow ln(1/tol)` (module docs), `N` rounded up to a
    /// number with prime factors 2, 3 and 5 only (fast FFTs, and lengths shared between speeds
    /// so that the cached FFT plans are reused; a longer ring only shrinks the wrap-around).
    pub fn new(model: &Maglev, speed: f64, x_edge: f64, s_per: usize) -> Ring {
        let p = model.guideway.pitch;
        let period = p / speed;
        let tail = slowest_time_constant(&model.guideway) * (1.0 / model.tolerance).ln();
        let n_front = (x_edge / p).ceil() as usize + 1;
        let n_total = smooth_ceil(2 * n_front + ((tail * speed) / p).ceil() as usize + 1);
        Ring {
            dt: period / s_per as f64,
            k0: n_front * s_per,
            ns: (n_total * s_per).min(MAX_RING_SAMPLES),
            s_per,
        }
    }

    /// Coils on the ring `N` when `ns` is a whole number of periods.
    pub fn coils(&self) -> Option<usize> {
        self.ns
            .is_multiple_of(self.s_per)
            .then_some(self.ns / self.s_per)
    }

    /// Inductance symbol `Λ(ω_n)` of every bin `n = 0..ns` (H). On a ring of `N` whole periods
    /// `ω_n T = 2π n / N`, so `Λ` takes only `N` values: they are computed once.
    pub fn symbols(&self, model: &Maglev) -> Vec<f64> {
        let g = &model.guideway;
        let ns = self.ns;
        match self.coils() {
            Some(n) => {
                let cos: Vec<f64> = (0..n)
                    .map(|r| (2.0 * std::f64::consts::PI * r as f64 / n as f64).cos())
                    .collect();
                let table: Vec<f64> = (0..n)
                    .map(|r| {
                        let mut sum = g.self_inductance;
                        for (k, lm) in g.neighbour_mutuals.iter().enumerate() {
                            sum += 2.0 * lm * cos[((k + 1) * r) % n];
                        }
                        sum
                    })
                    .collect();
                table.iter().copied().cycle().take(ns).collect()
            }
            None => {
                let period = self.dt * self.s_per as f64;
                (0..ns)
                    .map(|b| g.symbol(bin_omega(b, ns, self.dt), period))
                    .collect()
            }
        }
    }
}

/// Distinct FFT lengths a thread keeps planned before its cache is emptied (bounds memory).
const PLAN_CACHE_LENGTHS: usize = 32;

/// Cached FFT plans: `(length, plan)`.
type PlanCache = Vec<(usize, Arc<dyn Fft<f64>>)>;

thread_local! {
    /// Per-thread forward FFT plans by length (the equilibrium search, the Hill route and the
    /// Floquet route reuse the ring lengths of one speed, and rounded ring lengths recur
    /// between speeds). Each plan comes from a fresh planner: a shared `FftPlanner` reuses
    /// inner plans it made for other lengths, and its results then depend in the last bit on
    /// what the thread planned before, i.e. on the thread count.
    static PLANS: RefCell<PlanCache> = const { RefCell::new(Vec::new()) };
    /// Scratch of the in-place transforms ([`fft_forward`]): `Fft::process` allocates and
    /// zeroes one per call (~6 % of a Hill heave point); its contents never reach a result.
    static SCRATCH: RefCell<Vec<Complex64>> = const { RefCell::new(Vec::new()) };
    /// Memo of [`Guideway::slowest_time_constant`] (7700 cosines) for the last guideway seen.
    static SLOWEST: RefCell<Option<(Vec<u64>, f64)>> = const { RefCell::new(None) };
}

/// A cached forward FFT plan of length `len` (inverse transforms: [`fft_inverse`]); the plan
/// depends on `len` only.
pub(crate) fn fft_plan(len: usize) -> Arc<dyn Fft<f64>> {
    PLANS.with(|cell| {
        let mut plans = cell.borrow_mut();
        if let Some((_, plan)) = plans.iter().find(|(l, _)| *l == len) {
            return plan.clone();
        }
        if plans.len() >= PLAN_CACHE_LENGTHS {
            plans.clear();
        }
        let plan = FftPlanner::new().plan_fft_forward(len);
        plans.push((len, plan.clone()));
        plan
    })
}

/// The forward FFTs of length `len` of `buf` (a multiple of `len`) in place by the cached plan
/// ([`fft_plan`]), with the thread's scratch buffer: the same transforms as
/// `fft_plan(len).process(buf)`.
pub(crate) fn fft_forward(len: usize, buf: &mut [Complex64]) {
    let plan = fft_plan(len);
    SCRATCH.with(|cell| {
        let mut scratch = cell.borrow_mut();
        let need = plan.get_inplace_scratch_len();
        if scratch.len() < need {
            scratch.resize(need, Complex64::new(0.0, 0.0));
        }
        plan.process_with_scratch(buf, &mut scratch[..need]);
    })
}

/// [`Guideway::slowest_time_constant`], memoised per thread for the last guideway (keyed by
/// the bits of its resistance and inductances).
fn slowest_time_constant(g: &Guideway) -> f64 {
    let key: Vec<u64> = [g.resistance, g.self_inductance]
        .iter()
        .chain(&g.neighbour_mutuals)
        .map(|x| x.to_bits())
        .collect();
    SLOWEST.with(|cell| {
        let mut memo = cell.borrow_mut();
        if let Some((k, v)) = memo.as_ref() {
            if *k == key {
                return *v;
            }
        }
        let v = g.slowest_time_constant();
        *memo = Some((key, v));
        v
    })
}

/// The smallest `2^a 3^b 5^c >= n` (`n >= 1`).
pub(crate) fn smooth_ceil(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for f in [2, 3, 5] {
            while r.is_multiple_of(f) {
                r /= f;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// Inverse DFT in place (unnormalised) with the cached forward plan: `conj(F(conj x))`.
pub(crate) fn fft_inverse(buf: &mut [Complex64]) {
    buf.iter_mut().for_each(|c| *c = c.conj());
    fft_forward(buf.len(), buf);
    buf.iter_mut().for_each(|c| *c = c.conj());
}

/// Angular frequency of DFT bin `n` of `ns` samples at spacing `dt` (signed, rad/s).
pub(crate) fn bin_omega(n: usize, ns: usize, dt: f64) -> f64 {
    let signed = if n <= ns / 2 {
        n as f64
    } else {
        n as f64 - ns as f64
    };
    2.0 * std::f64::consts::PI * signed / (ns as f64 * dt)
}

/// Currents driven by the (complex-packed) voltages `emf` on `ring`: `G = E / (R + i ω Λ)`.
/// Real and imaginary parts are two independent real problems (the operator is real).
fn solve_packed(emf: &mut [Complex64], ring: &Ring, resistance: f64, symbols: &[f64]) {
    let ns = ring.ns;
    fft_forward(ns, emf);
    for (n, c) in emf.iter_mut().enumerate() {
        *c /= Complex64::new(resistance, bin_omega(n, ns, ring.dt) * symbols[n]);
    }
    fft_inverse(emf);
    let inv = 1.0 / ns as f64;
    emf.iter_mut().for_each(|c| *c *= inv);
}

/// The steady pulse at `speed` from a flux profile on the grid `pitch / s_per` (x gradient
/// needed): `R g + (Λ * g)' = -v Ψ_x` on the ring of [`Ring::new`].
pub fn pulse_from_profile(
    model: &Maglev,
    speed: f64,
    profile: &FluxProfile,
    s_per: usize,
) -> PulseGrid {
    let ring = Ring::new(model, speed, profile.x_edge, s_per);
    let k0 = ring.k0 as i64;
    let mut buf: Vec<Complex64> = (0..ring.ns)
        .map(|k| Complex64::new(-speed * profile.at(k as i64 - k0).grad[0], 0.0))
        .collect();
    solve_packed(
        &mut buf,
        &ring,
        model.guideway.resistance,
        &ring.symbols(model),
    );
    PulseGrid {
        dt: ring.dt,
        k0: ring.k0,
        g: buf.iter().map(|c| c.re).collect(),
    }
}

/// The steady state at `speed` from a flux profile on the grid `pitch / s_per` (gradients in
/// x, y, z needed), with its pulse grid.
pub fn steady_from_profile(
    model: &Maglev,
    speed: f64,
    profile: &FluxProfile,
    s_per: usize,
) -> (SteadyState, PulseGrid) {
    let grid = pulse_from_profile(model, speed, profile, s_per);
    let (ns, k0, dt) = (grid.g.len(), grid.k0, grid.dt);
    let g = &grid.g;
    let period = model.guideway.pitch / speed;
    let r = model.guideway.resistance;
    let mut lift = vec![0.0; s_per];
    let mut drag = vec![0.0; s_per];
    let mut lateral = vec![0.0; s_per];
    let m_edge = profile.m_edge as i64;
    for m in -m_edge..=m_edge {
        let k = m + k0 as i64;
        if k < 0 || k >= ns as i64 {
            continue;
        }
        let (k, j) = (k as usize, profile.at(m));
        let s = m.rem_euclid(s_per as i64) as usize;
        lift[s] += g[k] * j.grad[2];
        drag[s] -= g[k] * j.grad[0];
        lateral[s] += g[k] * j.grad[1];
    }
    let resistive_power = r * g.iter().map(|x| x * x).sum::<f64>() / s_per as f64;
    let pulse = pulse_samples(g, dt, k0);
    let state = SteadyState::from_samples(
        speed,
        profile.gap,
        period,
        lift,
        drag,
        lateral,
        pulse,
        resistive_power,
    );
    (state, grid)
}

/// Mean lift (N) and its exact derivative with respect to the gap (N/m) at `speed`, from a flux
/// profile on the grid `pitch / s_per` with Hessians in (x, z): `F = (1/S) Σ g Ψ_z`,
/// `dF/dz = (1/S) Σ (g_z Ψ_z + g Ψ_zz)`, `g_z` the pulse driven by `-v Ψ_xz` (both pulses from
/// one complex FFT pair). The ring and the influence edge are held (they change in steps).
pub fn mean_lift_and_slope(
    model: &Maglev,
    speed: f64,
    profile: &FluxProfile,
    s_per: usize,
) -> (f64, f64) {
    let ring = Ring::new(model, speed, profile.x_edge, s_per);
    let (ns, k0) = (ring.ns, ring.k0 as i64);
    let (x, z) = (Dof::X.index(), Dof::Z.index());
    let m_edge = profile.m_edge as i64;
    let mut buf = vec![Complex64::new(0.0, 0.0); ns];
    for m in -m_edge..=m_edge {
        let k = m + k0;
        if (0..ns as i64).contains(&k) {
            let j = profile.at(m);
            buf[k as usize] = Complex64::new(-speed * j.grad[x], -speed * j.hess[x][z]);
        }
    }
    solve_packed(
        &mut buf,
        &ring,
        model.guideway.resistance,
        &ring.symbols(model),
    );
    let (mut lift, mut slope) = (0.0, 0.0);
    for m in -m_edge..=m_edge {
        let k = m + k0;
        if (0..ns as i64).contains(&k) {
            let (j, c) = (profile.at(m), buf[k as usize]);
            lift += c.re * j.grad[z];
            slope += c.im * j.grad[z] + c.re * j.hess[z][z];
        }
    }
    (lift / s_per as f64, slope / s_per as f64)
}

/// Periodic current `g` of one circuit driven by the periodic voltage `emf` (samples at spacing
/// `dt` over one full period of the ring): `R g + (Λ * g)' = emf`, solved exactly per Fourier
/// line as `G(ω) = E(ω) / (R + i ω Λ(ω))`, with the inductance symbol `symbol(ω)` (H).
pub fn solve_pulse(emf: &[f64], dt: f64, resistance: f64, symbol: impl Fn(f64) -> f64) -> Vec<f64> {
    let ns = emf.len();
    let mut buf: Vec<Complex64> = emf.iter().map(|&e| Complex64::new(e, 0.0)).collect();
    let mut planner = FftPlanner::<f64>::new();
    planner.plan_fft_forward(ns).process(&mut buf);
    for (n, c) in buf.iter_mut().enumerate() {
        let signed = if n <= ns / 2 {
            n as f64
        } else {
            n as f64 - ns as f64
        };
        let omega = 2.0 * std::f64::consts::PI * signed / (ns as f64 * dt);
        *c /= Complex64::new(resistance, omega * symbol(omega));
    }
    planner.plan_fft_inverse(ns).process(&mut buf);
    buf.iter().map(|c| c.re / ns as f64).collect()
}

/// The pulse `(τ, g)` over the span where `|g| > 1e-6 max |g|`, at most ~2000 points.
pub(crate) fn pulse_samples(g: &[f64], dt: f64, k0: usize) -> Vec<(f64, f64)> {
    let gmax = g.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let keep = |x: &f64| x.abs() > 1e-6 * gmax;
    let first = g.iter().position(keep).unwrap_or(0);
    let last = g.iter().rposition(keep).unwrap_or(0);
    let stride = ((last - first) / 2000).max(1);
    (first..=last)
        .step_by(stride)
        .map(|k| ((k as f64 - k0 as f64) * dt, g[k]))
        .collect()
}
