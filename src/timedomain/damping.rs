//! The damping factor of a run: period-averaged gap → damped-sinusoid fit → `ζ`, with a
//! confidence measure.
//!
//! The fit starts [`SKIP_TIME_CONSTANTS`] slowest coil time constants after release, so that
//! the electrical transients of the start (free current modes, rate `≥ 1/τ_slow`) have decayed
//! below 2 % of their initial size and only the heave mode is left. Confidence: the fit RMS
//! residual relative to the amplitude, the spread of `ζ` between separate fits of the first and
//! second half of the data, and `ζ` fitted to the period-averaged vertical speed instead of the
//! gap (the same exponent `λ` governs both).

use super::dealias::{resolve_frequency, Unresolved};
use super::fit::{fit_damped_sinusoid, fit_from, SinusoidFit};
use super::{simulate, simulate_network, SimError, SimSpec};
use crate::geometry::Dof;
use crate::model::Maglev;
use crate::network::equilibrium::height_equilibrium;
use crate::network::steady::NetworkModel;
use crate::steady::equilibrium_gap;

/// Fit start after release, in slowest coil time constants (`e^{-4}` ≈ 2 %).
pub const SKIP_TIME_CONSTANTS: f64 = 4.0;
/// Equilibrium search range of [`time_domain_zeta`] (m): the case files' default gap range.
pub const GAP_SEARCH: (f64, f64) = (0.05, 0.5);

/// `ζ`, frequency and equilibrium gap of the heave oscillation of a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DampingEstimate {
    /// Damping factor `ζ = -σ / |λ|` from the gap fit.
    pub zeta: f64,
    /// Oscillation frequency `ω / 2π` (Hz).
    pub frequency_hz: f64,
    /// Equilibrium gap: the fitted offset of the period-averaged gap (m).
    pub equilibrium_gap: f64,
    /// The fit of the period-averaged gap.
    pub gap_fit: SinusoidFit,
    /// Fit RMS residual / fitted amplitude at the fit start.
    pub relative_rms: f64,
    /// `ζ` of a separate fit to the first half of the points.
    pub zeta_first_half: f64,
    /// `ζ` of a separate fit to the second half of the points.
    pub zeta_second_half: f64,
    /// `|ζ_first - ζ_second|`.
    pub half_spread: f64,
    /// `ζ` of the fit to the period-averaged vertical speed.
    pub zeta_vertical_speed: f64,
    /// Number of period means fitted.
    pub points: usize,
    /// Relative energy residual of the run ([`super::EnergyBudget::relative_residual`]).
    pub energy_residual: f64,
    /// The frequency resolved against the samples within the periods
    /// ([`super::dealias`]): `Ok(j)`, the alias copy `|ω_a + jΩ|` taken (0: the period means'
    /// own frequency), or why it could not be resolved, in which case `zeta` and
    /// `frequency_hz` are those of the period means and must not be used.
    pub resolution: Result<i64, Unresolved>,
}

impl DampingEstimate {
    /// Why the estimate cannot be used, when it cannot.
    pub fn refusal(&self) -> Option<String> {
        self.resolution.err().map(|e| e.to_string())
    }
}

/// Fit the heave oscillation of `run` (with `z` free); `None` if there is no oscillation to fit
/// (z locked, a run too short, or no crossings of the mean).
pub fn damping_estimate(model: &Maglev, run: &super::Run) -> Option<DampingEstimate> {
    damping_estimate_of(model, run, Dof::Z)
}

/// As [`damping_estimate`] for the oscillation of any free coordinate `dof` (its period means
/// and mean rates are fitted; `equilibrium_gap` then holds the fitted offset of `dof`).
pub fn damping_estimate_of(model: &Maglev, run: &super::Run, dof: Dof) -> Option<DampingEstimate> {
    if !model.vehicle.free_dofs.contains(&dof) {
        return None;
    }
    let start = run.release_time() + SKIP_TIME_CONSTANTS * run.slowest_time_constant;
    let kept: Vec<_> = run.means.iter().filter(|m| m.t_mid >= start).collect();
    let t: Vec<f64> = kept.iter().map(|m| m.t_mid).collect();
    let z: Vec<f64> = kept.iter().map(|m| m.q[dof.index()]).collect();
    let vz: Vec<f64> = kept.iter().map(|m| m.qd[dof.index()]).collect();
    let fit = fit_damped_sinusoid(&t, &z)?;
    let half = t.len() / 2;
    let (raw_t, raw_z): (Vec<f64>, Vec<f64>) = run
        .samples
        .iter()
        .filter(|s| s.t >= start)
        .map(|s| (s.t, s.q[dof.index()]))
        .unzip();
    let resolution = resolve_frequency(&raw_t, &raw_z, fit.sigma, fit.omega, run.period);
    // ζ of a growth rate at the resolved frequency.
    let omega = resolution.map_or(fit.omega, |r| r.omega);
    let zeta_at =
        |sigma: f64| crate::periodic::damping_factor(num_complex::Complex64::new(sigma, omega));
    let zeta_of = |ts: &[f64], ys: &[f64]| {
        fit_from(ts, ys, fit.sigma, fit.omega).map_or(f64::NAN, |f| zeta_at(f.sigma))
    };
    let (z1, z2) = (
        zeta_of(&t[..half], &z[..half]),
        zeta_of(&t[half..], &z[half..]),
    );
    Some(DampingEstimate {
        zeta: zeta_at(fit.sigma),
        frequency_hz: omega / std::f64::consts::TAU,
        equilibrium_gap: fit.offset,
        gap_fit: fit,
        relative_rms: fit.rms_residual / fit.amplitude,
        zeta_first_half: z1,
        zeta_second_half: z2,
        half_spread: (z1 - z2).abs(),
        zeta_vertical_speed: zeta_of(&t, &vz),
        points: t.len(),
        energy_residual: run.energy.relative_residual(),
        resolution: resolution.map(|r| r.copy),
    })
}

/// The trim forces that hold the reference attitude (`y = 0`, no rotation) at `gap` (m):
/// minus the mean magnetic generalised force of every free dof other than `z` (zero when `z`
/// is the only free dof, without computing anything). The stability routes linearise about
/// the same trimmed motion ([`crate::stability::linear`]).
pub fn reference_trim(model: &Maglev, speed: f64, gap: f64) -> [f64; 6] {
    reference_operating_point(model, speed, gap).0
}

/// The trim forces of [`reference_trim`] and, with a free surge, the steady thrust `F_0` of
/// the stability routes' reference motion (mean magnetic drag at `gap` plus the aerodynamic
/// drag, [`crate::effects::propulsion`]) for [`SimSpec::thrust`].
pub fn reference_operating_point(model: &Maglev, speed: f64, gap: f64) -> ([f64; 6], Option<f64>) {
    if model.vehicle.free_dofs.iter().all(|d| *d == Dof::Z) {
        return ([0.0; 6], None);
    }
    let lin = crate::stability::linear::LinearModel::new(model, speed, gap);
    let surge = model.vehicle.free_dofs.contains(&Dof::X);
    (
        lin.mechanics.trim.forces,
        surge.then_some(lin.mechanics.propulsion.base),
    )
}

/// Time-domain `ζ` for the stability engine's overlay with the equilibrium searched in
/// [`GAP_SEARCH`] (the case files' default range); see [`time_domain_zeta_in`].
pub fn time_domain_zeta(
    model: &Maglev,
    speed: f64,
    gap_offset: f64,
    duration: f64,
) -> Result<Option<DampingEstimate>, SimError> {
    time_domain_zeta_in(model, speed, GAP_SEARCH, gap_offset, duration)
}

/// Time-domain `ζ` for the stability engine's overlay: equilibrium gap at `speed` in
/// `gap_range` (the case's `[operating]` range), a run of `duration` seconds from the gap
/// `z_eq + gap_offset` at rest with the steady start, and its [`damping_estimate`].
/// `Ok(None)` only with `z` locked; [`SimError::FrequencyUnresolved`]: the heave frequency
/// cannot be told from its aliases ([`super::dealias`]), or no oscillation is left to fit
/// ([`Unresolved::NoOscillation`], a strongly damped mode at low speed: ζ 0.20 at 2.8 m/s).
/// With a car body the gap carries two modes, which one damped sinusoid does not describe:
/// [`SimError::Input`] (use [`super::mode_estimates`] on a run, as `simulate` does).
pub fn time_domain_zeta_in(
    model: &Maglev,
    speed: f64,
    gap_range: (f64, f64),
    gap_offset: f64,
    duration: f64,
) -> Result<Option<DampingEstimate>, SimError> {
    if model.vehicle.body.is_some() {
        return Err(SimError::Input(
            "the one-mode time-domain estimate does not apply with a car body (two modes in the gap): use `simulate`, which fits both".into(),
        ));
    }
    let (lo, hi) = gap_range;
    let z_eq = equilibrium_gap(model, speed, lo, hi)
        .gap()
        .ok_or(SimError::NoEquilibrium { speed, lo, hi })?;
    let mut spec = SimSpec::new(model, speed, z_eq + gap_offset, duration);
    (spec.trim, spec.thrust) = reference_operating_point(model, speed, z_eq);
    let run = simulate(model, &spec, &mut |_, _| {})?;
    overlay_estimate(model, &run, speed)
}

/// [`time_domain_zeta_in`] on the coil network `net`: the height `z_eq` where lift = weight
/// (`y = 0`) in `range` ([`height_equilibrium`]), a run on the mesh currents
/// ([`simulate_network`]) from `z_eq + gap_offset` long enough for [`SKIP_TIME_CONSTANTS`]
/// of the network's slowest time constant and then `heave_periods` periods of the
/// quasi-static heave `√(k/m)` at that height, and its [`damping_estimate`]. The network's
/// limits are [`simulate_network`]'s (no free surge, no car body); the run holds no trim, so
/// the free dofs are translations (`stability` refuses a free rotation, as `simulate`). An
/// equilibrium without a restoring vertical stiffness (`k ≤ 0` or not finite) has no heave to
/// fit: [`SimError::Input`], before any run.
pub fn network_time_domain_zeta_in(
    model: &Maglev,
    net: &NetworkModel,
    speed: f64,
    range: (f64, f64),
    gap_offset: f64,
    heave_periods: f64,
) -> Result<Option<DampingEstimate>, SimError> {
    let weight = model.vehicle.total_weight();
    let (lo, hi) = range;
    let (z_eq, stiffness) = height_equilibrium(net, speed, 0.0, weight, range)
        .height_and_stiffness(weight)
        .map_err(|_| SimError::NoEquilibrium { speed, lo, hi })?;
    if !(stiffness.is_finite() && stiffness > 0.0) {
        return Err(SimError::Input(format!(
            "the equilibrium at {speed} m/s has no restoring vertical stiffness ({stiffness} N/m): no heave oscillation to fit"
        )));
    }
    let heave_hz = (stiffness / model.vehicle.mass).sqrt() / std::f64::consts::TAU;
    let duration = SKIP_TIME_CONSTANTS * net.slowest_time_constant() + heave_periods / heave_hz;
    let spec = SimSpec::on_network(model, net, speed, z_eq + gap_offset, duration);
    let run = simulate_network(model, net, &spec, &mut |_, _| {})?;
    overlay_estimate(model, &run, speed)
}

/// The overlay's estimate of a run at `speed`: [`damping_estimate`], an unresolved frequency
/// or no oscillation left with `z` free as [`SimError::FrequencyUnresolved`].
fn overlay_estimate(
    model: &Maglev,
    run: &super::Run,
    speed: f64,
) -> Result<Option<DampingEstimate>, SimError> {
    match damping_estimate(model, run) {
        Some(DampingEstimate {
            resolution: Err(reason),
            ..
        }) => Err(SimError::FrequencyUnresolved { speed, reason }),
        None if model.vehicle.free_dofs.contains(&Dof::Z) => Err(SimError::FrequencyUnresolved {
            speed,
            reason: no_oscillation(run),
        }),
        other => Ok(other),
    }
}

/// Why a run with `z` free has no heave oscillation to fit: its period means after the fit
/// start and their crossings of their mean (as [`super::fit`] counts them).
fn no_oscillation(run: &super::Run) -> Unresolved {
    let skip = SKIP_TIME_CONSTANTS * run.slowest_time_constant;
    let start = run.release_time() + skip;
    let z: Vec<f64> = run
        .means
        .iter()
        .filter(|m| m.t_mid >= start)
        .map(|m| m.q[Dof::Z.index()])
        .collect();
    let mean = z.iter().sum::<f64>() / z.len().max(1) as f64;
    let crossings = z
        .windows(2)
        .filter(|w| w[0] == mean || (w[0] - mean).signum() != (w[1] - mean).signum())
        .count();
    Unresolved::NoOscillation {
        means: z.len(),
        crossings,
        fit_start_s: skip,
    }
}
