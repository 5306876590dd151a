//! The report's coil-network design part: the pole pitch of `cases/scmaglev-like.toml` with
//! the least lift and drag ripple over one unit period at [`OPERATING_SPEED`] and its
//! equilibrium height, by sequential convex programming from several starts against a grid
//! (`optimize::evaluate::DesignModel` on the network unit; the command `optimize
//! cases/scmaglev-like.toml --vary magnets.pole_pitch_m=1.2:1.6 --speeds 139`; checked in
//! `tests/optimize.rs`, `scp_optimises_the_pole_pitch_on_a_coil_network`).

use super::network::OPERATING_SPEED;
use super::studies::Plan;
use super::Section;
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::optimize::{landscape_figure, waveform_figure, Landscape};
use maglev_damping::optimize::evaluate::start_and_best_states;
use maglev_damping::optimize::{grid_search, optimize, DesignField, Problem, Settings};
use maglev_damping::report::{Chart, CsvTable, CsvValue};

/// The design field and its bounds (m): the magnets are 1.07 m long, the unit pitch 0.45 m, so
/// the range holds 2.7-3.6 unit pitches.
const POLE_PITCH: (&str, f64, f64) = ("magnets.pole_pitch_m", 1.2, 1.6);

/// Starts and grid points: the full study, or `--quick`'s.
fn sizes(plan: &Plan) -> (usize, usize) {
    if plan.quick {
        (1, 9)
    } else {
        (3, 41)
    }
}

/// The pole-pitch design of the network case at the height `z`: two figures and
/// `network_design.csv`.
pub(super) fn design_part(
    s: &mut Section,
    case: &Case,
    z: f64,
    plan: &Plan,
) -> Result<(), AppError> {
    let fail = |e: &dyn std::fmt::Display| {
        AppError::Failed(format!("report: scmaglev-like pole-pitch design: {e}"))
    };
    let field = DesignField {
        name: POLE_PITCH.0.into(),
        lo: POLE_PITCH.1,
        hi: POLE_PITCH.2,
    };
    let problem =
        Problem::new(case, vec![field], vec![OPERATING_SPEED], z).map_err(|e| fail(&e))?;
    let (starts, points) = sizes(plan);
    let settings = Settings {
        starts,
        ..Settings::default()
    };
    let result = optimize(&problem, &settings).map_err(|e| fail(&e))?;
    let best = result
        .best
        .clone()
        .ok_or_else(|| fail(&"no start could be evaluated"))?;
    let start = result
        .runs
        .first()
        .and_then(|r| r.start.clone())
        .ok_or_else(|| fail(&"the case's design could not be evaluated"))?;
    let grid = grid_search(&problem, 0, None, points, &best.x);
    let title = format!(
        "SCMaglev-like: ripple objective against pole pitch, {OPERATING_SPEED} m/s, z {:.1} mm",
        z * 1e3
    );
    let chart: Chart = match landscape_figure(&problem, &grid, &result.runs, Some(&best.x), &title)
    {
        Landscape::Map(h) => h.into(),
        Landscape::Line(l) => l.into(),
    };
    let unit_pitch = case.network.as_ref().map_or(f64::NAN, |n| n.pitch_m);
    let command = format!(
        "maglev-damping optimize cases/scmaglev-like.toml --vary {}={}:{} --speeds {OPERATING_SPEED}",
        POLE_PITCH.0, POLE_PITCH.1, POLE_PITCH.2
    );
    let caption = format!(
        "Coil-network design: root-sum-square ripple of lift and drag (harmonics 1-{} of the unit-passing frequency, relative to the means) against the pole pitch, the car held at the {OPERATING_SPEED} m/s equilibrium height. The shipped {:.2} m = {:.2} unit pitches puts the eight magnets' ripples in phase ({:.3}); the least ripple is at {:.4} m = {:.3} unit pitches ({:.4}; {} starts, {} steady states; a {points}-point grid's best: {:.4}).",
        problem.harmonics,
        case.magnets.pole_pitch_m,
        case.magnets.pole_pitch_m / unit_pitch,
        start.objective,
        best.x[0],
        best.x[0] / unit_pitch,
        best.objective,
        starts,
        result.steady_states,
        grid.best.as_ref().map_or(f64::NAN, |g| g.objective),
    );
    s.figure("network_design", chart, &caption, &command);
    let states = start_and_best_states(&problem, Some(&best.x), ["shipped", "least ripple"])?;
    let labelled: Vec<(String, _)> = states.iter().map(|(l, s)| (l.clone(), s)).collect();
    let title = format!(
        "SCMaglev-like: lift and drag over one unit period, {OPERATING_SPEED} m/s, z {:.1} mm",
        z * 1e3
    );
    s.figure(
        "network_design_waveforms",
        waveform_figure(&title, &labelled),
        "Lift and drag over one unit period at the shipped pole pitch and at the least-ripple one (peak-to-peak over the mean in the legend).",
        &command,
    );
    let mut t = CsvTable::new(["pole_pitch_m", "objective", "min_constraint"]);
    for (k, x) in grid.x.iter().enumerate() {
        let row = [*x, grid.objective[0][k], grid.min_constraint[0][k]];
        t.push(row.into_iter().map(CsvValue::from).collect());
    }
    s.tables.push(("network_design.csv", t));
    Ok(())
}
