//! The periodic steady state at constant speed and pose on the endless guideway.
//!
//! Shifting the vehicle by one coil pitch `p` in the period `T = p / v` maps the system onto
//! itself with every coil index raised by one, so steady coil currents are `i_j(t) = g(t - jT)`
//! for one pulse `g`, and all forces are `T`-periodic. Time origin: at `t = 0` the vehicle centre
//! is over the centre of coil 0, and the vehicle is at `x = v t`.
//!
//! Two independent routes compute the same state:
//! - [`spectral`]: the pulse equation `R g(t) + Σ_m L_m g'(t - mT) = -dΨ_0/dt` solved by FFT on a
//!   ring of `N` coils long enough that the ring's wrap-around is below the tolerance;
//! - [`window`]: a moving window of coils integrated exactly (modal exponentials) over one period,
//!   whose periodic orbit is the fixed point of the period map followed by the coil shift.
//!
//! Forces: lift `Q_z`, drag `-Q_x`, lateral `Q_y`, with `Q_a = Σ_j i_j ∂Ψ_j/∂q_a`.
//! Energy: the mean drag power `F_d v` equals the mean resistive power `Σ_j R i_j^2` (the stored
//! magnetic energy is periodic); [`SteadyState::energy_residual`] measures it.

pub mod curve;
pub mod equilibrium;
pub(crate) mod memo;
pub mod profile;
pub mod spectral;
pub mod window;

pub use curve::{force_curve, ForceRow};
pub use equilibrium::{equilibrium_gap, Equilibrium};
pub use spectral::{steady_spectral, steady_spectral_grid, PulseGrid};
pub use window::steady_window;

use num_complex::Complex64;

/// Harmonic content of a periodic waveform sampled over one period.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Ripple {
    /// Mean value.
    pub mean: f64,
    /// (max - min) / |mean| over the samples.
    pub peak_to_peak_over_mean: f64,
    /// Amplitude of harmonic h = 1, 2, ... of the coil-passing frequency, divided by |mean|.
    pub harmonics: Vec<f64>,
}

/// Bin `h` of the discrete Fourier transform of `samples` (equal spacing over one period),
/// `Σ_k s_k e^{-2πi h k / n}`: `n/2` times the complex amplitude of harmonic `h`. The one
/// partial DFT of the force ripple, for [`Ripple`] and the optimiser's objective.
pub fn dft_bin(samples: &[f64], h: usize) -> Complex64 {
    let n = samples.len() as f64;
    samples
        .iter()
        .enumerate()
        .map(|(k, &s)| {
            s * Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * (h * k) as f64 / n)
        })
        .sum()
}

impl Ripple {
    /// Analyse `samples` taken at equal spacing over exactly one period; keep `n_harmonics`.
    pub fn of(samples: &[f64], n_harmonics: usize) -> Ripple {
        let n = samples.len();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let (lo, hi) = samples
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &s| (lo.min(s), hi.max(s)));
        let scale = mean.abs().max(f64::MIN_POSITIVE);
        let harmonics = (1..=n_harmonics.min(n / 2 - 1))
            .map(|h| 2.0 * dft_bin(samples, h).norm() / n as f64 / scale)
            .collect();
        Ripple {
            mean,
            peak_to_peak_over_mean: (hi - lo) / scale,
            harmonics,
        }
    }
}

/// Number of force harmonics reported.
pub const REPORTED_HARMONICS: usize = 8;

/// The periodic steady state at one speed and gap.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SteadyState {
    /// Speed (m/s).
    pub speed: f64,
    /// Gap (m).
    pub gap: f64,
    /// Coil period T = p / v (s).
    pub period: f64,
    /// Sample times over one period, `t_s = s T / S` (s).
    pub times: Vec<f64>,
    /// Lift Q_z at the sample times (N).
    pub lift: Vec<f64>,
    /// Drag -Q_x at the sample times (N).
    pub drag: Vec<f64>,
    /// Lateral force Q_y at the sample times (N).
    pub lateral: Vec<f64>,
    /// Current of one coil against time relative to its passage (t = 0: vehicle centre over the
    /// coil centre): (time s, current A), over the span where it is not negligible.
    pub pulse: Vec<(f64, f64)>,
    /// Mean resistive power of all coils (W).
    pub resistive_power: f64,
    /// Harmonic content of the lift.
    pub lift_ripple: Ripple,
    /// Harmonic content of the drag.
    pub drag_ripple: Ripple,
}

impl SteadyState {
    /// The speed ripple a free surge of mass `mass` (kg) would have on this steady motion
    /// under constant thrust: `Σ_h |F_h| / (m h Ω)` from the drag harmonics `F_h` (an upper
    /// bound of the ripple's amplitude; the linearisation neglects it, report section "free
    /// surge").
    pub fn speed_ripple(&self, mass: f64) -> f64 {
        let omega = std::f64::consts::TAU / self.period;
        let mean = self.drag_ripple.mean.abs();
        self.drag_ripple
            .harmonics
            .iter()
            .enumerate()
            .map(|(h, a)| a * mean / (mass * (h + 1) as f64 * omega))
            .sum()
    }

    /// Assemble from force samples over one period (each argument is one named quantity of the
    /// state; a parameter struct would only rename them).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_samples(
        speed: f64,
        gap: f64,
        period: f64,
        lift: Vec<f64>,
        drag: Vec<f64>,
        lateral: Vec<f64>,
        pulse: Vec<(f64, f64)>,
        resistive_power: f64,
    ) -> SteadyState {
        let s = lift.len();
        let times = (0..s).map(|k| k as f64 * period / s as f64).collect();
        let lift_ripple = Ripple::of(&lift, REPORTED_HARMONICS);
        let drag_ripple = Ripple::of(&drag, REPORTED_HARMONICS);
        SteadyState {
            speed,
            gap,
            period,
            times,
            lift,
            drag,
            lateral,
            pulse,
            resistive_power,
            lift_ripple,
            drag_ripple,
        }
    }

    /// The steady state of a multi-row guideway from those of its rows (same speed, gap and
    /// samples; rows are electrically independent, so forces and powers add). The pulse shown
    /// is the first row's.
    #[track_caller]
    pub(crate) fn sum_rows(parts: Vec<SteadyState>) -> SteadyState {
        let mut it = parts.into_iter();
        let first = it.next().expect("sum_rows: at least one row");
        let (mut lift, mut drag, mut lateral) = (first.lift, first.drag, first.lateral);
        let mut resistive = first.resistive_power;
        for p in it {
            assert_eq!(p.lift.len(), lift.len(), "sum_rows: sample counts differ");
            lift.iter_mut().zip(&p.lift).for_each(|(a, b)| *a += b);
            drag.iter_mut().zip(&p.drag).for_each(|(a, b)| *a += b);
            lateral
                .iter_mut()
                .zip(&p.lateral)
                .for_each(|(a, b)| *a += b);
            resistive += p.resistive_power;
        }
        SteadyState::from_samples(
            first.speed,
            first.gap,
            first.period,
            lift,
            drag,
            lateral,
            first.pulse,
            resistive,
        )
    }

    /// Mean lift (N).
    pub fn mean_lift(&self) -> f64 {
        self.lift_ripple.mean
    }

    /// Mean drag (N).
    pub fn mean_drag(&self) -> f64 {
        self.drag_ripple.mean
    }

    /// Mean lateral force (N).
    pub fn mean_lateral(&self) -> f64 {
        self.lateral.iter().sum::<f64>() / self.lateral.len() as f64
    }

    /// Lift-to-drag ratio of the means.
    pub fn lift_to_drag(&self) -> f64 {
        self.mean_lift() / self.mean_drag()
    }

    /// Relative energy residual `(F_d v - P_R) / P_R` of the steady state.
    pub fn energy_residual(&self) -> f64 {
        (self.mean_drag() * self.speed - self.resistive_power) / self.resistive_power
    }
}
