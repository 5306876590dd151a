//! The low-speed map over speed × coil length (issue 15): where the heave frequency meets
//! `Ω/2` and `Ω`, by both routes; its counts, table, heat map with the resonance lines and row.

use super::plan::Plan;
use super::stability_map::run_map;
use crate::commands::report::reference::{reference, Key};
use crate::commands::report::{ReportCases, Section};
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::map::{resonance_map, PointMark, RESONANCE_ZETA_CLIP};
use maglev_damping::report::CsvTable;
use maglev_damping::stability::curve::ROUTE_AGREEMENT;
use maglev_damping::sweep::{Axis, GridSpec, OutcomeTag, PointRow};

/// The map of ζ over speed × coil length at low speed (issue 15): where the heave frequency
/// meets `Ω/2` and `Ω` (`Ω = 2π v / p`, coil pitch `p` = coil length + the case's 0.1 m
/// spacing, as [`Case::with_field`] sets it), computed by both routes.
pub(crate) struct LowSpeedMap {
    pub(crate) spec: GridSpec,
    pub(crate) rows: Vec<PointRow>,
    /// Coil pitch (m) of each coil length.
    pub(crate) pitches: Vec<f64>,
}

pub(crate) fn low_speed_map(base: &Case, plan: &Plan) -> Result<LowSpeedMap, AppError> {
    let axis = Axis {
        field: "guideway.coil_length_m".into(),
        values: plan.low_lengths.clone(),
    };
    let (spec, cases, rows) = run_map(base, plan.low_method, &plan.low_speeds, axis)?;
    Ok(LowSpeedMap {
        spec,
        rows,
        pitches: cases.iter().map(Case::coil_pitch_m).collect(),
    })
}

impl LowSpeedMap {
    /// `low_speed_map.csv` and the heat map with the resonance lines.
    fn table_and_map(&self, s: &mut Section, caption: &str, command: &str) {
        let mut table = CsvTable::new(PointRow::header(&["guideway.coil_length_m".to_string()]));
        table.rows = self.rows.iter().map(PointRow::csv_values).collect();
        s.tables.push(("low_speed_map.csv", table));
        let title = format!(
            "Damping factor at low speed over speed and coil length, two SCMs ({})",
            self.spec.method.label()
        );
        let map = resonance_map(&self.spec, &self.rows, &self.pitches, &title);
        s.figure("low_speed_map", map, caption, command);
    }

    /// Points with modes, and among them: flagged (ambiguous or routes differing), parametric
    /// resonance (not flagged), routes differing; the largest route difference where the
    /// routes are not flagged as differing.
    pub(crate) fn counts(&self) -> LowSpeedCounts {
        let with_modes: Vec<&PointRow> = self.rows.iter().filter(|r| r.zeta.is_some()).collect();
        let count = |m: PointMark| {
            with_modes
                .iter()
                .filter(|r| PointMark::of(r) == Some(m))
                .count()
        };
        LowSpeedCounts {
            points: self.rows.len(),
            with_modes: with_modes.len(),
            flagged: count(PointMark::Flagged),
            parametric: count(PointMark::Parametric),
            unstable: self
                .rows
                .iter()
                .filter(|r| r.outcome == OutcomeTag::ParametricInstability)
                .count(),
            differ: self
                .rows
                .iter()
                .filter(|r| r.routes_differ == Some(true))
                .count(),
            max_agreeing: self
                .rows
                .iter()
                .filter(|r| r.routes_differ == Some(false))
                .filter_map(|r| r.route_difference)
                .fold(0.0, f64::max),
        }
    }
}

/// What [`LowSpeedMap::counts`] counts.
pub(crate) struct LowSpeedCounts {
    pub(crate) points: usize,
    pub(crate) with_modes: usize,
    pub(crate) flagged: usize,
    pub(crate) parametric: usize,
    /// Parametric instabilities (flagged or not).
    pub(crate) unstable: usize,
    pub(crate) differ: usize,
    pub(crate) max_agreeing: f64,
}

/// An axis as `a`, `b` and its step rounded to 1e-6 (`0.1`, not `0.09999999999999998`).
fn rounded_axis(v: &[f64]) -> (f64, f64, String) {
    let step = ((v[1] - v[0]) * 1e6).round() / 1e6;
    (
        v[0],
        v[v.len() - 1],
        maglev_damping::report::csv::format_f64(step),
    )
}

/// The low-speed map over speed × coil length: its table, figure and row.
pub(crate) fn low_speed_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let low = low_speed_map(&c.two, plan)?;
    let mut s = Section::default();
    let n = low.counts();
    let ((v0, v1, dv), (l0, l1, dl)) = (
        rounded_axis(&plan.low_speeds),
        rounded_axis(&plan.low_lengths),
    );
    let (gap, agree) = (c.two.guideway.coil_spacing_m, ROUTE_AGREEMENT);
    let caption = format!(
        "Low speeds, parametric resonance: damping factor ζ of the heave mode over speed {v0}-{v1} m/s (step {dv} m/s) and coil length {l0}-{l1} m (step {dl} m), two SCMs, at the equilibrium gap of every point ({points} points), {method}. The coil spacing is held at the case's {gap} m, so the coil pitch is p = coil length + {gap} m and the coil-passing frequency Ω = 2π v / p. The passing coils make the linearised motion periodic, so a mode's frequency is defined only modulo Ω: the program takes the copy whose harmonic carries the most energy in the mode's eigenfunction. Where the heave frequency meets Ω/2 (blue line, the Floquet heave frequency against Ω/2 interpolated linearly along speed) the heave pair splits into two real negative multipliers: a period-doubling tongue, where the mode oscillates at exactly Ω/2 and the less damped member is reported (yellow markers: parametric resonance; it would be a parametric instability if it grew). Where it meets Ω (sky-blue line) a second tongue has real positive multipliers. Black markers: points flagged, either ambiguous (two harmonics or two eigenvalues hold comparable heave energy) or with Floquet and Hill differing by more than {agree:e} in ζ; low_speed_map.csv gives each one's reason (note). Colours stop at ζ = {clip} (overdamped points, ζ = 1, are drawn at {clip}; the table keeps ζ). Grey hatched: no equilibrium in the gap range (at the lowest speeds the lift stays below the weight). Of {with_modes} points with modes, {parametric} are parametric resonances not flagged ({unstable} of all the parametric points grow: parametric instability, ζ < 0 at Ω/2) and {flagged} are flagged; Floquet and Hill differ at {differ} points, each with its reason in the note (an ambiguous mode, a split pair whose members the routes pick differently, or only the difference itself, a few {agree:e} on long coils), and elsewhere agree to {max_ok:.1e} in ζ.",
        points = n.points,
        method = low.spec.method.label(),
        clip = RESONANCE_ZETA_CLIP,
        with_modes = n.with_modes,
        parametric = n.parametric,
        unstable = n.unstable,
        flagged = n.flagged,
        differ = n.differ,
        max_ok = n.max_agreeing,
    );
    let command = format!(
        "maglev-damping map {} --speeds {v0}:{v1}:{dv} --vary guideway.coil_length_m={l0}:{l1}:{dl} --method {}",
        c.two.name,
        low.spec.method.name()
    );
    low.table_and_map(&mut s, &caption, &command);
    s.row(
        &format!("low speeds {v0}-{v1} m/s × coil length {l0}-{l1} m: Floquet against Hill (ζ to {agree:e})"),
        &format!("- (the report {})", reference(Key::LowestSpeed).stated),
        format!(
            "{} of {} points differ ({} flagged: ambiguous or differing; {} parametric resonances, {} parametric instability points); elsewhere within {:.1e}",
            n.differ, n.with_modes, n.flagged, n.parametric, n.unstable, n.max_agreeing
        ),
        String::from("-"),
    );
    Ok(s)
}
