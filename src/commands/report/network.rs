//! The report's coil-network section (issue 18): `cases/scmaglev-like.toml`, cross-connected
//! null-flux figure-eight sidewall coils, and the same guideway without the cross-connection
//! (`cases/figure-eight-sidewall.toml`).
//!
//! At every speed, with the car held at the equilibrium height of the operating speed
//! ([`OPERATING_SPEED`], `network::equilibrium`): mean lift and drag and lift/drag
//! (`network::steady`, exact generalised forces); the levitation stiffness `−dF_z/dz` (exact,
//! `network::steady::network_steady_with_slope`) and the guidance stiffness `−dF_y/dy` with and
//! without the cross-connection (central difference over `±`[`GUIDANCE_STEP`]: against twice the
//! step it moves by 1.3e-4 relative, `tests/network.rs`, `cross_connection_guides`).
//! ζ of every rigid mode against speed: the Floquet route on the mesh currents
//! (`stability::curve::network_stability_curve`, each speed at its own equilibrium height;
//! checked in `tests/network_stability.rs`), `network_modes.csv` (the columns of `stability`'s
//! CSV). The pole pitch of least ripple: [`super::network_design`].

use super::studies::Plan;
use super::{range_text, Section};
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::modes::modes_figure;
use maglev_damping::geometry::Pose;
use maglev_damping::model::Maglev;
use maglev_damping::network::equilibrium::height_equilibrium;
use maglev_damping::network::from_case::network_model;
use maglev_damping::network::steady::{network_steady, network_steady_with_slope, NetworkModel};
use maglev_damping::report::{CsvTable, CsvValue, LineChart, Series};
use maglev_damping::stability::curve::{network_stability_curve, Outcome, StabilityPoint};
use maglev_damping::stability::modes::Mode;

/// The case of the section.
const CASE_TOML: &str = include_str!("../../../cases/scmaglev-like.toml");
/// The same guideway without the cross-connection.
const FACING_TOML: &str = include_str!("../../../cases/figure-eight-sidewall.toml");
/// Speed of the equilibrium height (m/s, 500 km/h).
pub(super) const OPERATING_SPEED: f64 = 139.0;
/// Half step of the guidance stiffness difference (m).
const GUIDANCE_STEP: f64 = 0.002;

/// One speed of the section.
struct Point {
    speed: f64,
    lift: f64,
    drag: f64,
    levitation: f64,
    guidance_cross: f64,
    guidance_facing: f64,
    energy: f64,
}

fn model_of(text: &str, name: &str) -> Result<(Case, NetworkModel), AppError> {
    let case = Case::from_toml_str(text, name)?;
    let model = network_model(&case)
        .ok_or_else(|| AppError::Failed(format!("{name}: no [network]")))?
        .map_err(|e| AppError::Failed(format!("{name}: {e}")))?;
    Ok((case, model))
}

fn at(
    model: &NetworkModel,
    v: f64,
    y: f64,
    z: f64,
) -> maglev_damping::network::steady::NetworkSteady {
    network_steady(
        model,
        v,
        &Pose {
            q: [0.0, y, z, 0.0, 0.0, 0.0],
        },
    )
}

fn point(cross: &NetworkModel, facing: &NetworkModel, v: f64, z: f64) -> Point {
    let s = network_steady_with_slope(
        cross,
        v,
        &Pose {
            q: [0.0, 0.0, z, 0.0, 0.0, 0.0],
        },
    );
    let g = GUIDANCE_STEP;
    let lateral =
        |m: &NetworkModel| -(at(m, v, g, z).lateral() - at(m, v, -g, z).lateral()) / (2.0 * g);
    Point {
        speed: v,
        lift: s.lift(),
        drag: s.drag(),
        levitation: -s.lift_slope.unwrap_or(f64::NAN),
        guidance_cross: lateral(cross),
        guidance_facing: lateral(facing),
        energy: s.state.energy_residual(),
    }
}

/// The section: four figures and `network.csv`.
pub(super) fn network_section(plan: &Plan) -> Result<Section, AppError> {
    let (case, cross) = model_of(CASE_TOML, "scmaglev-like")?;
    let (_, facing) = model_of(FACING_TOML, "figure-eight-sidewall")?;
    let weight = case.vehicle.mass_kg * case.vehicle.gravity_m_s2;
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let eq = height_equilibrium(&cross, OPERATING_SPEED, 0.0, weight, range);
    let (z, _) = eq.height_and_stiffness(weight).map_err(|_| {
        AppError::Failed(format!(
            "scmaglev-like: no equilibrium at {OPERATING_SPEED} m/s: {eq:?}"
        ))
    })?;
    let speeds: Vec<f64> = if plan.quick {
        vec![20.0, 60.0, 100.0, 140.0]
    } else {
        (1..=14).map(|k| 10.0 * k as f64).collect()
    };
    let points: Vec<Point> = speeds
        .iter()
        .map(|&v| point(&cross, &facing, v, z))
        .collect();
    if let Some(p) = points
        .iter()
        .find(|p| !(p.lift.is_finite() && p.energy.abs() < 1e-8))
    {
        return Err(AppError::Failed(format!(
            "scmaglev-like at {} m/s: no finite steady state with a closed energy balance",
            p.speed
        )));
    }
    let mut s = section(&points, z, weight, &speeds);
    modes_part(&mut s, &case, &cross, plan)?;
    super::network_design::design_part(&mut s, &case, z, plan)?;
    Ok(s)
}

/// Speeds of the ζ curve of every mode (each point an equilibrium, a linearisation with six-dof
/// mesh jets and a monodromy: ~5 s of one core), fewer with `--quick`.
fn mode_speeds(quick: bool) -> Vec<f64> {
    if quick {
        vec![OPERATING_SPEED]
    } else {
        vec![50.0, 80.0, 110.0, OPERATING_SPEED]
    }
}

/// ζ of every rigid mode against speed on the cross-connected guideway (Floquet on mesh
/// currents, each speed at its own equilibrium height: `stability cases/scmaglev-like.toml`),
/// its figure and `network_modes.csv`.
fn modes_part(
    s: &mut Section,
    case: &Case,
    cross: &NetworkModel,
    plan: &Plan,
) -> Result<(), AppError> {
    let model = Maglev::from_case(case);
    let speeds = mode_speeds(plan.quick);
    let list: Vec<String> = speeds.iter().map(|v| v.to_string()).collect();
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let cross = &cross.clone().for_sweep(range, speeds.len());
    let points = network_stability_curve(&model, cross, &speeds, range);
    if let Some(p) = points
        .iter()
        .find(|p| !matches!(p.outcome, Outcome::Modes { .. }))
    {
        return Err(AppError::Failed(format!(
            "scmaglev-like stability at {} m/s: {:?}",
            p.speed_m_s, p.outcome
        )));
    }
    let dofs = model.vehicle.free_dof_names();
    let chart = modes_figure(
        "SCMaglev-like: damping factor of every rigid mode",
        &points,
        &dofs,
    );
    let static_free = points
        .iter()
        .flat_map(modes_of)
        .all(|m| !m.static_instability);
    let caption = format!(
        "Damping factor ζ of every rigid mode of the SCMaglev-like car on cross-connected figure-eight coils (Floquet route on the mesh currents, each speed at its own equilibrium height, {} m/s){}. Without the cross-connection sway is statically unstable (tests/network_stability.rs).",
        list.join(", "),
        if static_free { "; no mode is statically unstable" } else { "" }
    );
    let command = format!(
        "maglev-damping stability cases/scmaglev-like.toml --speeds {}",
        list.join(",")
    );
    s.figure("network_modes", chart, &caption, &command);
    // The `stability` command's table (propulsion held: a network refuses a free surge).
    let table = crate::commands::stability::table(&points, &[], "held");
    s.tables.push(("network_modes.csv", table));
    Ok(())
}

/// The modes of a point (none without modes).
fn modes_of(p: &StabilityPoint) -> impl Iterator<Item = &Mode> {
    match &p.outcome {
        Outcome::Modes { modes } => modes.iter(),
        _ => [].iter(),
    }
}

fn curve(points: &[Point], f: impl Fn(&Point) -> f64) -> Vec<(f64, f64)> {
    points.iter().map(|p| (p.speed, f(p))).collect()
}

fn section(points: &[Point], z: f64, weight: f64, speeds: &[f64]) -> Section {
    let mut s = Section::default();
    let sag = 1e3 * (0.3 - z);
    let command = format!(
        "maglev-damping forces cases/scmaglev-like.toml --speeds {} --z {z:.6}",
        range_text(speeds)
    );
    let mut lift = LineChart::new(
        format!("SCMaglev-like: lift at the 139 m/s equilibrium height ({sag:.2} mm sag)"),
        "speed v (m/s)",
        "force (kN)",
    )
    .with_series(Series::line("lift", curve(points, |p| 1e-3 * p.lift)).with_color(0))
    .with_series(Series::line("drag", curve(points, |p| 1e-3 * p.drag)).with_color(1));
    lift.hlines = vec![1e-3 * weight];
    s.figure(
        "network_forces",
        lift,
        &format!("Coil network (issue 18), cases/scmaglev-like.toml (representative, not a validated dataset): mean lift and drag of eight 700 kA magnets on cross-connected null-flux figure-eight sidewall coils, the car held {sag:.2} mm below the null line (where lift = weight at 139 m/s; dashed: the weight)."),
        &command,
    );
    s.figure(
        "network_lift_to_drag",
        LineChart::new("SCMaglev-like: lift/drag", "speed v (m/s)", "lift / drag").with_series(
            Series::line("lift/drag", curve(points, |p| p.lift / p.drag)),
        ),
        "Lift-to-drag ratio of the same steady states.",
        &command,
    );
    s.figure(
        "network_stiffness",
        LineChart::new("SCMaglev-like: levitation and guidance stiffness", "speed v (m/s)", "stiffness (MN/m)")
            .with_series(Series::line("levitation -dF_z/dz", curve(points, |p| 1e-6 * p.levitation)).with_color(0))
            .with_series(Series::line("guidance -dF_y/dy, cross-connected", curve(points, |p| 1e-6 * p.guidance_cross)).with_color(1))
            .with_series(Series::line("guidance -dF_y/dy, not connected", curve(points, |p| 1e-6 * p.guidance_facing)).with_color(2)),
        "Levitation stiffness and guidance stiffness (positive: restoring) at the same height, with the figure-eights cross-connected across the track and without (cases/figure-eight-sidewall.toml).",
        "maglev-damping forces cases/scmaglev-like.toml --speeds ... --z ... --y ±0.002",
    );
    s.tables.push(("network.csv", table(points, z)));
    s
}

fn table(points: &[Point], z: f64) -> CsvTable {
    let mut t = CsvTable::new([
        "speed_m_s",
        "z_m",
        "lift_n",
        "drag_n",
        "lift_to_drag",
        "levitation_stiffness_n_m",
        "guidance_stiffness_cross_n_m",
        "guidance_stiffness_facing_n_m",
        "energy_residual",
    ]);
    for p in points {
        t.push(
            [
                p.speed,
                z,
                p.lift,
                p.drag,
                p.lift / p.drag,
                p.levitation,
                p.guidance_cross,
                p.guidance_facing,
                p.energy,
            ]
            .into_iter()
            .map(CsvValue::from)
            .collect(),
        );
    }
    t
}
