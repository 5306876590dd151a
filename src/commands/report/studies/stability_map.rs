//! The stability map over speed × pole pitch: its points, the critical speeds root-found at
//! every pole pitch and read from the grid, its tables, heat map and rows; [`run_map`], the
//! evaluation of a one-field map that the low-speed map shares.

use super::plan::{method_name, Plan, REPORT_POLE_PITCH};
use crate::commands::report::reference::{reference, Key};
use crate::commands::report::{range_text, span_text, ReportCases, Section};
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::map::{zeta_grid, zeta_map};
use maglev_damping::report::CsvTable;
use maglev_damping::sweep::{
    build_models, critical_speeds_of_map, grid_zero_crossings, run_points, Axis, CriticalSpeed,
    GridSpec, MapMethod, PointRow,
};

/// The stability map of the report case over speed × pole pitch and what is read from it.
pub(crate) struct MapStudy {
    pub(crate) spec: GridSpec,
    pub(crate) rows: Vec<PointRow>,
    pub(crate) critical: Vec<CriticalSpeed>,
    /// Zero crossings of ζ along the speed axis at the report pole pitch, interpolated on the
    /// map's own grid ([`grid_zero_crossings`]).
    pub(crate) from_grid: Vec<f64>,
    pub(crate) seconds: f64,
}

pub(crate) fn stability_map(base: &Case, plan: &Plan) -> Result<MapStudy, AppError> {
    let start = std::time::Instant::now();
    let axis = Axis {
        field: "magnets.pole_pitch_m".into(),
        values: plan.map_pitches.clone(),
    };
    let (spec, cases, rows) = run_map(base, plan.map_method.into(), &plan.map_speeds, axis)?;
    let critical = critical_speeds_of_map(&spec, &cases, &rows);
    let at = plan
        .map_pitches
        .iter()
        .position(|&t| t == REPORT_POLE_PITCH)
        .ok_or_else(|| {
            AppError::Failed(format!(
                "report: the map's pole pitches miss the report's {REPORT_POLE_PITCH} m"
            ))
        })?;
    let zeta = &zeta_grid(&spec, &rows, &[])[at];
    let from_grid = grid_zero_crossings(&spec.speeds_m_s, zeta);
    Ok(MapStudy {
        spec,
        rows,
        critical,
        from_grid,
        seconds: start.elapsed().as_secs_f64(),
    })
}

impl MapStudy {
    /// `stability_map.csv`, `stability_map_critical.csv` and the heat map.
    fn tables_and_map(&self, s: &mut Section, caption: &str, command: &str) {
        let mut table = CsvTable::new(PointRow::header(&["magnets.pole_pitch_m".to_string()]));
        table.rows = self.rows.iter().map(PointRow::csv_values).collect();
        s.tables.push(("stability_map.csv", table));
        let mut crit = CsvTable::new(["pole_pitch_m", "branch", "critical_speed_m_s"]);
        for c in &self.critical {
            crit.push(vec![
                c.values[0].into(),
                c.branch.into(),
                c.speed_m_s.into(),
            ]);
        }
        s.tables.push(("stability_map_critical.csv", crit));
        let mut map = zeta_map(&self.spec, &self.rows, &self.critical, &[]);
        map.title = format!(
            "Damping factor over speed and pole pitch, two SCMs ({})",
            method_name(self.spec.method.primary())
        );
        s.figure("stability_map", map, caption, command);
    }

    /// The root-found critical speeds (lowest branch) at the ends of the pole-pitch axis.
    pub(crate) fn ends(&self) -> (f64, f64, f64, f64) {
        let lowest: Vec<&CriticalSpeed> = self.critical.iter().filter(|c| c.branch == 0).collect();
        match (lowest.first(), lowest.last()) {
            (Some(a), Some(b)) => (a.values[0], a.speed_m_s, b.values[0], b.speed_m_s),
            _ => (f64::NAN, f64::NAN, f64::NAN, f64::NAN),
        }
    }
}

/// Evaluates every point of a one-field map of `base` (no journal: the report's maps are short).
pub(super) fn run_map(
    base: &Case,
    method: MapMethod,
    speeds: &[f64],
    axis: Axis,
) -> Result<(GridSpec, Vec<Case>, Vec<PointRow>), AppError> {
    use crate::commands::map::sweep_error;
    let spec =
        GridSpec::new(base.clone(), method, speeds.to_vec(), vec![axis]).map_err(sweep_error)?;
    let cases = spec.cases().map_err(sweep_error)?;
    let all: Vec<usize> = (0..spec.n_points()).collect();
    let models = build_models(&spec, &cases, &all);
    let rows = run_points(&spec, &cases, &models, &all, |_| {
        Ok::<(), std::convert::Infallible>(())
    })
    .unwrap_or_else(|never| match never {});
    Ok((spec, cases, rows))
}

/// The stability map over speed × pole pitch: its tables, figure and rows (the critical speed
/// read from it against `root`, the stability command's). Returns its points and seconds too.
pub(crate) fn stability_map_section(
    c: &ReportCases,
    plan: &Plan,
    root: f64,
) -> Result<(Section, usize, f64), AppError> {
    let map = stability_map(&c.two, plan)?;
    let mut s = Section::default();
    let (speeds, pitches) = (&plan.map_speeds, &plan.map_pitches);
    let step = speeds[1] - speeds[0];
    let (m, pitch) = (&c.two.magnets, c.two.magnets.pole_pitch_m);
    let caption = format!(
        "Stability map: damping factor ζ of the least-damped mode (heave) over speed {} m/s (step {step} m/s) and pole pitch {} m (step {} m), two SCMs (report Table 1, coupling on), {}, at the equilibrium gap of every point ({} points). Black: the ζ = 0 contour interpolated on the grid; green: the critical speed root-found at every pole pitch. Pole pitch range: the {} m magnets need a pitch above {} m plus a cryostat clearance ({:.1} m at {} m; the report geometry, {pitch} m, leaves {:.1} m).",
        span_text(speeds),
        span_text(pitches),
        pitches[1] - pitches[0],
        method_name(plan.map_method),
        map.rows.len(),
        m.length_m,
        m.length_m,
        pitches[0] - m.length_m,
        pitches[0],
        pitch - m.length_m,
    );
    let command = format!(
        "maglev-damping map {} --speeds {} --vary magnets.pole_pitch_m={} --method {}",
        c.two.name,
        range_text(speeds),
        range_text(pitches),
        format!("{:?}", plan.map_method).to_lowercase()
    );
    map.tables_and_map(&mut s, &caption, &command);
    let vc = reference(Key::CriticalSpeed);
    let from_map = map.from_grid.first().copied().unwrap_or(f64::NAN);
    s.row(
        &format!("critical speed at pole pitch {pitch} m read from the map (cubic interpolation along its {step} m/s speed axis)"),
        vc.stated,
        format!("{from_map:.4} m/s (stability root {root:.4} m/s)"),
        format!("{:+.1e} m/s against the root", from_map - root),
    );
    let (t0, v0, t1, v1) = map.ends();
    s.row(
        &format!("critical speed over pole pitch {t0}-{t1} m (map, root-found per pitch)"),
        vc.stated,
        format!("{v0:.2} m/s at {t0} m to {v1:.2} m/s at {t1} m"),
        String::from("sensitivity"),
    );
    Ok((s, map.rows.len(), map.seconds))
}
