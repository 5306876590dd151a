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

use super::SteadyState;
use crate::geometry::Dof;
use crate::inductance::JetOrder;
use crate::model::Maglev;
use num_complex::Complex64;
use rustfft::FftPlanner;

/// Largest ring, in samples (guards against absurd inputs such as a speed of 1e-9 m/s).
const MAX_RING_SAMPLES: usize = 1 << 24;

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
        let mut sum = 0.0;
        for a in 0..INTERP_POINTS as i64 {
            let xa = (base + a) as f64;
            let mut w = 1.0;
            for b in 0..INTERP_POINTS as i64 {
                if b != a {
                    w *= (u - (base + b) as f64) / (xa - (base + b) as f64);
                }
            }
            sum += w * self.g[(base + a).rem_euclid(n) as usize];
        }
        sum
    }
}

/// Steady state at `speed` (m/s, > 0) and `gap` (m) by the frequency-domain route.
pub fn steady_spectral(model: &Maglev, speed: f64, gap: f64) -> SteadyState {
    steady_spectral_grid(model, speed, gap, model.samples_per_period).0
}

/// As [`steady_spectral`] with `s_per` samples per coil period, also returning the pulse grid.
pub fn steady_spectral_grid(model: &Maglev, speed: f64, gap: f64, s_per: usize) -> (SteadyState, PulseGrid) {
    let p = model.guideway.pitch;
    let period = p / speed;
    let dt = period / s_per as f64;
    let x_edge = model.influence_half_length(gap);
    let tail = model.guideway.slowest_time_constant() * (1.0 / model.tolerance).ln();
    let n_front = (x_edge / p).ceil() as usize + 1;
    let n_total = 2 * n_front + ((tail * speed) / p).ceil() as usize + 1;
    let ns = (n_total * s_per).min(MAX_RING_SAMPLES);
    let k0 = n_front * s_per;
    let tau = |k: usize| (k as f64 - k0 as f64) * dt;

    // Flux derivatives of coil 0 along the passage; zero outside the influence region.
    let mut psi_x = vec![0.0; ns];
    let mut psi_y = vec![0.0; ns];
    let mut psi_z = vec![0.0; ns];
    for k in 0..ns {
        let xi = speed * tau(k);
        if xi.abs() <= x_edge {
            let jet = model.flux_at_offset(xi, gap, &[Dof::X, Dof::Y, Dof::Z], JetOrder::Gradient);
            psi_x[k] = jet.grad[0];
            psi_y[k] = jet.grad[1];
            psi_z[k] = jet.grad[2];
        }
    }

    let emf: Vec<f64> = psi_x.iter().map(|&d| -speed * d).collect();
    let r = model.guideway.resistance;
    let g = solve_pulse(&emf, dt, r, |omega| model.guideway.symbol(omega, period));

    let mut lift = vec![0.0; s_per];
    let mut drag = vec![0.0; s_per];
    let mut lateral = vec![0.0; s_per];
    for k in 0..ns {
        let s = (k as i64 - k0 as i64).rem_euclid(s_per as i64) as usize;
        lift[s] += g[k] * psi_z[k];
        drag[s] -= g[k] * psi_x[k];
        lateral[s] += g[k] * psi_y[k];
    }
    let resistive_power = r * g.iter().map(|x| x * x).sum::<f64>() / s_per as f64;
    let pulse = pulse_samples(&g, dt, k0);
    let state = SteadyState::from_samples(speed, gap, period, lift, drag, lateral, pulse, resistive_power);
    (state, PulseGrid { dt, k0, g })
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
        let signed = if n <= ns / 2 { n as f64 } else { n as f64 - ns as f64 };
        let omega = 2.0 * std::f64::consts::PI * signed / (ns as f64 * dt);
        *c /= Complex64::new(resistance, omega * symbol(omega));
    }
    planner.plan_fft_inverse(ns).process(&mut buf);
    buf.iter().map(|c| c.re / ns as f64).collect()
}

/// The pulse `(τ, g)` over the span where `|g| > 1e-6 max |g|`, at most ~2000 points.
fn pulse_samples(g: &[f64], dt: f64, k0: usize) -> Vec<(f64, f64)> {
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
