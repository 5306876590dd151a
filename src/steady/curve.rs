//! Time-averaged forces against speed at a fixed gap (report Figure 6).

use super::{steady_spectral, SteadyState};
use crate::model::Maglev;
use rayon::prelude::*;

/// One speed of a force curve.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ForceRow {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Gap (m).
    pub gap_m: f64,
    /// Mean lift (N).
    pub lift_n: f64,
    /// Mean drag (N).
    pub drag_n: f64,
    /// Mean lateral force (N).
    pub lateral_n: f64,
    /// Lift / drag.
    pub lift_to_drag: f64,
    /// Lift (max - min) / mean over a coil period.
    pub lift_ripple_pp: f64,
    /// Drag (max - min) / mean over a coil period.
    pub drag_ripple_pp: f64,
    /// Lift harmonic amplitudes / mean, h = 1, 2, ...
    pub lift_harmonics: Vec<f64>,
    /// Drag harmonic amplitudes / mean, h = 1, 2, ...
    pub drag_harmonics: Vec<f64>,
    /// Mean resistive power of the coils (W).
    pub resistive_power_w: f64,
    /// (drag v - resistive power) / resistive power.
    pub energy_residual: f64,
}

impl ForceRow {
    /// Summarise a steady state.
    pub fn of(s: &SteadyState) -> ForceRow {
        ForceRow {
            speed_m_s: s.speed,
            gap_m: s.gap,
            lift_n: s.mean_lift(),
            drag_n: s.mean_drag(),
            lateral_n: s.mean_lateral(),
            lift_to_drag: s.lift_to_drag(),
            lift_ripple_pp: s.lift_ripple.peak_to_peak_over_mean,
            drag_ripple_pp: s.drag_ripple.peak_to_peak_over_mean,
            lift_harmonics: s.lift_ripple.harmonics.clone(),
            drag_harmonics: s.drag_ripple.harmonics.clone(),
            resistive_power_w: s.resistive_power,
            energy_residual: s.energy_residual(),
        }
    }
}

/// Steady-state forces at each speed (in parallel; the rows come back in the order of `speeds`
/// and each is computed independently, so the numbers do not depend on the thread count).
pub fn force_curve(model: &Maglev, speeds: &[f64], gap: f64) -> Vec<ForceRow> {
    speeds
        .par_iter()
        .map(|&v| ForceRow::of(&steady_spectral(model, v, gap)))
        .collect()
}
