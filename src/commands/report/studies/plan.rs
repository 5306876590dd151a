//! The [`Plan`] of the whole report (the full study, or the reduced one of `--quick`), the
//! report's time-domain runs and how a route is named in captions.

use super::pole_pitch::POLE_PITCHES;
use maglev_damping::stability::curve::Method;
use maglev_damping::stability::hill::{ADAPTIVE_FIRST_HARMONICS, ADAPTIVE_MIDDLE_HARMONICS};
use maglev_damping::sweep::MapMethod;

/// How much the report computes: the full study, or the reduced one of `--quick` (same files,
/// coarser grids and shorter runs; for tests of the pipeline and its determinism).
pub(crate) struct Plan {
    pub(crate) quick: bool,
    /// Speeds of the ζ-against-speed curves (Figure 11).
    pub(crate) stability_speeds: Vec<f64>,
    /// Speeds of the force curve (Figure 6).
    pub(crate) force_speeds: Vec<f64>,
    /// Gap of the force curve (m).
    pub(crate) force_gap: f64,
    /// Speeds of the Hill markers and of the time-domain checks on Figure 11.
    pub(crate) hill_speeds: Vec<f64>,
    pub(crate) td_two: Vec<f64>,
    pub(crate) td_one: Vec<f64>,
    /// Length of each time-domain check (s).
    pub(crate) td_seconds: f64,
    /// Distance factor of the report's runs (1: the report's 58 m and 120 m).
    pub(crate) run_scale: f64,
    /// The stability map: speeds, pole pitches, route.
    pub(crate) map_speeds: Vec<f64>,
    pub(crate) map_pitches: Vec<f64>,
    pub(crate) map_method: Method,
    /// Pole pitches of the sensitivity figure.
    pub(crate) pole_pitches: Vec<f64>,
    /// The low-speed map over speed × coil length (heave against Ω/2 and Ω): speeds, coil
    /// lengths, route(s).
    pub(crate) low_speeds: Vec<f64>,
    pub(crate) low_lengths: Vec<f64>,
    pub(crate) low_method: MapMethod,
    /// The optimisation: starts and landscape points per axis.
    pub(crate) opt_starts: usize,
    pub(crate) opt_landscape: usize,
    /// The bogie's secondary damper: design speeds, the landscape's speeds and points.
    pub(crate) suspension: (Vec<f64>, Vec<f64>, usize),
}

/// Pole pitch of the report geometry (m): the case's own value, on every pole-pitch grid.
pub(crate) const REPORT_POLE_PITCH: f64 = 1.8;

/// Gap of the report's Figure 6 (m).
const FORCE_GAP: f64 = 0.2;

/// A time-domain run of the report: speed, initial gap and distance (at `run_scale` 1).
#[derive(Clone, Copy)]
pub(crate) struct RunSpec {
    pub(crate) speed_m_s: f64,
    pub(crate) initial_gap_m: f64,
    pub(crate) distance_m: f64,
}

/// The report's run at the lower speed (Figures 7-9 and 13-15).
pub(crate) const SLOW_RUN: RunSpec = RunSpec {
    speed_m_s: 10.0,
    initial_gap_m: 0.16,
    distance_m: 58.0,
};

/// The report's run at the higher speed (Figures 10 and 12).
pub(crate) const FAST_RUN: RunSpec = RunSpec {
    speed_m_s: 25.0,
    initial_gap_m: 0.20,
    distance_m: 120.0,
};

/// Offset (m) above the equilibrium gap of the time-domain checks on Figure 11.
pub(crate) const TD_OFFSET_M: f64 = 0.005;

impl Plan {
    pub(crate) fn new(quick: bool) -> Plan {
        let range = |a: i32, b: i32, step: i32, scale: f64| -> Vec<f64> {
            (a..=b)
                .step_by(step as usize)
                .map(|k| k as f64 / scale)
                .collect()
        };
        if quick {
            Plan {
                quick,
                stability_speeds: range(5, 60, 5, 1.0),
                force_speeds: range(4, 100, 8, 1.0),
                force_gap: FORCE_GAP,
                hill_speeds: vec![10.0, 25.0, 40.0],
                td_two: vec![10.0, 25.0],
                td_one: vec![25.0],
                td_seconds: 3.0,
                run_scale: 0.25,
                map_speeds: range(5, 80, 3, 1.0),
                map_pitches: range(160, 240, 20, 100.0),
                map_method: Method::Hill,
                pole_pitches: vec![1.5, 1.8, 2.1, 2.4],
                low_speeds: range(1, 19, 2, 1.0),
                low_lengths: range(30, 140, 55, 100.0),
                low_method: MapMethod::Both,
                opt_starts: 2,
                opt_landscape: 9,
                suspension: (range(10, 60, 10, 1.0), range(10, 60, 10, 1.0), 5),
            }
        } else {
            Plan {
                quick,
                stability_speeds: range(5, 60, 1, 1.0),
                force_speeds: range(2, 100, 2, 1.0),
                force_gap: FORCE_GAP,
                hill_speeds: range(5, 60, 5, 1.0),
                td_two: vec![10.0, 18.0, 25.0, 40.0],
                td_one: vec![10.0, 25.0, 40.0],
                td_seconds: 8.0,
                run_scale: 1.0,
                map_speeds: range(5, 80, 1, 1.0),
                map_pitches: range(160, 240, 5, 100.0),
                map_method: Method::Floquet,
                pole_pitches: POLE_PITCHES.to_vec(),
                low_speeds: range(2, 40, 1, 2.0),
                low_lengths: range(30, 140, 10, 100.0),
                low_method: MapMethod::Both,
                opt_starts: 6,
                opt_landscape: 41,
                suspension: (range(10, 120, 5, 2.0), range(5, 60, 5, 1.0), 11),
            }
        }
    }
}

/// The Hill route's adaptive truncation as the report's figures use it (`K = 2-4`).
pub(crate) fn hill_ladder() -> String {
    format!("K = {ADAPTIVE_FIRST_HARMONICS}-{ADAPTIVE_MIDDLE_HARMONICS}")
}

pub(crate) fn method_name(m: Method) -> String {
    match m {
        Method::Floquet => "Floquet".into(),
        Method::Hill => format!("Hill, {}", hill_ladder()),
    }
}
