//! The damping factor of every mode in one coordinate's record: with a car body the bogie's
//! gap carries the body's bounce and the bogie's heave at once, so one damped sinusoid
//! ([`super::damping_estimate`]) does not describe it. The period means of the coordinate
//! from [`SKIP_TIME_CONSTANTS`] slowest coil time constants after release (the electrical
//! transients gone, as for one mode) are fitted by a sum of `count` damped sinusoids
//! ([`super::fit_sum`], starting rates peeled from the record itself); `ζ = -σ/|λ|` of each.
//!
//! Confidence, as for one mode: each mode's `ζ` fitted again to the first and to the second
//! half of the points (from the whole record's rates); `half_spread` is their difference.
//! The period means alias frequencies above half the coil-passing frequency `Ω/2`, which
//! this fit does not resolve ([`super::dealias`] does it for one mode): a mode fitted above
//! `Ω/4` makes the estimate `None`.

use super::damping::SKIP_TIME_CONSTANTS;
use super::fit_sum::{fit_damped_sinusoids, peeled_starts, FittedMode};
use super::{Coordinate, Run};
use crate::model::Maglev;

/// `ζ` and frequency of one mode of a coordinate's record.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ModeEstimate {
    /// Damping factor `ζ = -σ / |λ|`.
    pub zeta: f64,
    /// Frequency `ω / 2π` (Hz).
    pub frequency_hz: f64,
    /// The fitted mode (rates and amplitude at the fit start).
    pub fit: FittedMode,
    /// `ζ` of a separate fit to the first half of the points.
    pub zeta_first_half: f64,
    /// `ζ` of a separate fit to the second half of the points.
    pub zeta_second_half: f64,
    /// `|ζ_first - ζ_second|`.
    pub half_spread: f64,
}

/// The `count` modes of coordinate `c` of `run`, in ascending frequency; `None` when the
/// record is too short, a fit fails or a mode lies above `Ω/4` (module docs).
pub fn mode_estimates(
    _model: &Maglev,
    run: &Run,
    c: Coordinate,
    count: usize,
) -> Option<Vec<ModeEstimate>> {
    let start = run.release_time() + SKIP_TIME_CONSTANTS * run.slowest_time_constant;
    let (t, y): (Vec<f64>, Vec<f64>) = run
        .means
        .iter()
        .filter(|m| m.t_mid >= start)
        .map(|m| (m.t_mid, m.coordinate(c).0))
        .unzip();
    let starts = peeled_starts(&t, &y, count)?;
    let fit = fit_damped_sinusoids(&t, &y, &starts)?;
    let quarter = 0.25 * std::f64::consts::TAU / run.period;
    if fit.modes.iter().any(|m| m.omega > quarter) {
        return None;
    }
    let rates: Vec<(f64, f64)> = fit.modes.iter().map(|m| (m.sigma, m.omega)).collect();
    let half = t.len() / 2;
    let zetas = |ts: &[f64], ys: &[f64]| -> Vec<f64> {
        fit_damped_sinusoids(ts, ys, &rates).map_or(vec![f64::NAN; count], |f| {
            f.modes.iter().map(FittedMode::zeta).collect()
        })
    };
    let (first, second) = (zetas(&t[..half], &y[..half]), zetas(&t[half..], &y[half..]));
    let mut out: Vec<ModeEstimate> = fit
        .modes
        .iter()
        .enumerate()
        .map(|(k, m)| ModeEstimate {
            zeta: m.zeta(),
            frequency_hz: m.frequency_hz(),
            fit: *m,
            zeta_first_half: first[k],
            zeta_second_half: second[k],
            half_spread: (first[k] - second[k]).abs(),
        })
        .collect();
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Some(out)
}
