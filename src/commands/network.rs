//! The commands on a case with a `[network]` block (module `maglev_damping::network`): `coil`
//! (loops, branches, meshes, R, L, time constants), `forces` (lift, drag and lateral force
//! against speed at a pose), `equilibrium` (the height where lift = weight), and the refusal
//! of the options no route computes on a network yet (a free surge: [`check_routes`];
//! `stability`, `map`, `optimize` and `simulate` compute on a network in their own modules,
//! by the Floquet or the Hill route).

use super::AppError;
use maglev_damping::case::Case;
use maglev_damping::geometry::Pose;
use maglev_damping::network::equilibrium::{height_equilibrium, HeightEquilibrium};
use maglev_damping::network::from_case::network_model;
use maglev_damping::network::loops::Plane;
use maglev_damping::network::steady::{network_steady, NetworkModel};
use maglev_damping::steady::ForceRow;
use rayon::prelude::*;

/// Exit 2 naming `what` (an option or a case field) that `command` does not compute on a
/// coil network yet, with what it does compute there.
pub fn refuse_option(case: &Case, command: &str, what: &str) -> AppError {
    AppError::Input(format!(
        "case {} has a [network] section: {what} is not yet supported for a coil network ({command} on a network: the Floquet and Hill routes, propulsion.model = \"held\")",
        case.name
    ))
}

/// The limit every route on a coil network shares today, refused by name (exit 2): a free
/// surge (the mesh currents' surge coefficient is not linearised). The Floquet and the Hill
/// routes both compute on the mesh currents. Nothing to refuse without `[network]`.
pub fn check_routes(case: &Case, command: &str) -> Result<(), AppError> {
    if case.network.is_none() {
        return Ok(());
    }
    if case.propulsion.model != "held" {
        let what = format!(
            "propulsion.model = \"{}\" (a free surge)",
            case.propulsion.model
        );
        return Err(refuse_option(case, command, &what));
    }
    Ok(())
}

/// A lateral offset `--y` that keeps the sidewall magnets between the walls (the clearance of
/// `network.magnets_y_m`'s rule: the conductor side), exit 2 otherwise.
pub fn check_lateral(case: &Case, y: f64) -> Result<(), AppError> {
    let Some(n) = &case.network else {
        return Ok(());
    };
    let Some(my) = n.magnets_y_m.filter(|_| n.magnets_plane == "sidewalls") else {
        return Ok(());
    };
    let side = case.guideway.conductor_area_m2.sqrt();
    let wall = n
        .loops
        .iter()
        .filter(|l| l.plane != "horizontal")
        .map(|l| l.center_m[1].abs())
        .fold(f64::INFINITY, f64::min);
    let room = wall - side - my;
    if y.abs() >= room {
        return Err(AppError::Input(format!(
            "--y = {y} m is not allowed: must be inside (-{room:.4}, {room:.4}) m (the sidewall magnets at ±{my} m must stay a conductor side {side:.4} m clear of the walls at ±{wall} m)"
        )));
    }
    Ok(())
}

/// The network model of a case with `[network]` (`None` without one).
pub fn model(case: &Case) -> Option<Result<NetworkModel, AppError>> {
    network_model(case)
        .map(|r| r.map_err(|e| AppError::Input(format!("case {}: [network]: {e}", case.name))))
}

/// The height of the null line: the mean height of the loops' centres (m) — for a unit of
/// figure-eights, the line between their upper and lower loops.
pub fn null_line_z(model: &NetworkModel) -> f64 {
    let l = &model.unit.spec.loops;
    l.iter().map(|l| l.shape.center.z).sum::<f64>() / l.len() as f64
}

#[derive(serde::Serialize)]
struct LoopRow {
    center_m: [f64; 3],
    length_m: f64,
    width_m: f64,
    plane: &'static str,
    resistance_ohm: f64,
    self_inductance_h: f64,
}

#[derive(serde::Serialize)]
struct BranchRow {
    from: usize,
    to: usize,
    loops: Vec<(usize, f64)>,
    resistance_ohm: f64,
}

#[derive(serde::Serialize)]
struct NetworkCoilReport {
    case: String,
    pitch_m: f64,
    loops: Vec<LoopRow>,
    branches: Vec<BranchRow>,
    nodes: usize,
    /// Cycle basis, one column per mesh: `meshes[m][b]`.
    meshes: Vec<Vec<f64>>,
    mesh_resistance_ohm: Vec<Vec<f64>>,
    mesh_inductance_h: Vec<Vec<f64>>,
    neighbours: usize,
    /// Free-decay time constants of one unit, ascending (s).
    time_constants_s: Vec<f64>,
    /// The slowest of them (s).
    time_constant_s: f64,
    /// The slowest decay of the endless row of units (s).
    slowest_time_constant_s: f64,
}

fn rows(m: faer::MatRef<'_, f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

fn plane_name(p: Plane) -> &'static str {
    match p {
        Plane::Horizontal => "horizontal",
        Plane::Sidewall(maglev_damping::network::loops::Wall::Left) => "left",
        Plane::Sidewall(maglev_damping::network::loops::Wall::Right) => "right",
    }
}

/// `coil` on a network case.
pub fn coil(case: &Case, model: &NetworkModel, json: bool) -> Result<(), AppError> {
    let report = coil_report(case, model);
    let finite = report.time_constants_s.iter().all(|t| t.is_finite())
        && report.slowest_time_constant_s.is_finite()
        && report
            .mesh_inductance_h
            .iter()
            .flatten()
            .all(|v| v.is_finite());
    if !finite {
        return Err(AppError::Failed(format!(
            "case {}: a time constant or inductance of the network is not a finite number",
            report.case
        )));
    }
    if json {
        return super::print_json(&report);
    }
    print_coil(&report);
    Ok(())
}

/// The unit's loops, branches, meshes and matrices.
fn coil_report(case: &Case, model: &NetworkModel) -> NetworkCoilReport {
    let u = &model.unit;
    let tau = u.time_constants();
    NetworkCoilReport {
        case: case.name.clone(),
        pitch_m: u.spec.pitch,
        loops: u
            .spec
            .loops
            .iter()
            .zip(&u.loop_resistance)
            .enumerate()
            .map(|(k, (l, r))| LoopRow {
                center_m: l.shape.center.coords.into(),
                length_m: l.shape.length_x,
                width_m: l.shape.width,
                plane: plane_name(l.shape.plane),
                resistance_ohm: *r,
                self_inductance_h: u.loop_inductance[0][(k, k)],
            })
            .collect(),
        branches: u
            .spec
            .branches
            .iter()
            .enumerate()
            .map(|(b, br)| BranchRow {
                from: br.from,
                to: br.to,
                loops: br.loops.clone(),
                resistance_ohm: u.branch_resistance[(b, b)],
            })
            .collect(),
        nodes: u.spec.nodes,
        meshes: rows(u.basis.transpose()),
        mesh_resistance_ohm: rows(u.mesh_resistance.as_ref()),
        mesh_inductance_h: rows(u.mesh_inductance[0].as_ref()),
        neighbours: u.neighbours(),
        time_constant_s: tau.iter().copied().fold(f64::NAN, f64::max),
        time_constants_s: tau,
        slowest_time_constant_s: model.slowest_time_constant(),
    }
}

/// The text of `coil` on a network case.
fn print_coil(report: &NetworkCoilReport) {
    println!("case {} (coil network)", report.case);
    println!("  unit pitch            {:.4} m", report.pitch_m);
    for (k, l) in report.loops.iter().enumerate() {
        println!(
            "  loop {k}: {} at ({:.4}, {:.4}, {:.4}) m, {:.4} x {:.4} m, R {:.6e} ohm, L {:.6e} H",
            l.plane,
            l.center_m[0],
            l.center_m[1],
            l.center_m[2],
            l.length_m,
            l.width_m,
            l.resistance_ohm,
            l.self_inductance_h
        );
    }
    for (b, br) in report.branches.iter().enumerate() {
        let loops: Vec<String> = br
            .loops
            .iter()
            .map(|(k, s)| format!("{s:+} loop {k}"))
            .collect();
        println!(
            "  branch {b}: node {} -> {}, [{}], R {:.6e} ohm",
            br.from,
            br.to,
            loops.join(", "),
            br.resistance_ohm
        );
    }
    println!(
        "  {} meshes (cycle basis columns over the branches):",
        report.meshes.len()
    );
    let sci = |row: &[f64]| {
        row.iter()
            .map(|v| format!("{v:.6e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for (m, c) in report.meshes.iter().enumerate() {
        println!(
            "    mesh {m}: {c:?}; R_mesh row [{}] ohm; L_mesh row [{}] H",
            sci(&report.mesh_resistance_ohm[m]),
            sci(&report.mesh_inductance_h[m])
        );
    }
    println!("  neighbours coupled    {}", report.neighbours);
    println!(
        "  time constants        {:.5?} s (one unit)",
        report.time_constants_s
    );
    println!(
        "  slowest row decay     {:.5} s  (max over wavenumber of R_mesh^-1 Λ)",
        report.slowest_time_constant_s
    );
}

/// One row of `forces` on a network: the steady forces at one speed.
pub fn force_rows(model: &NetworkModel, speeds: &[f64], y: f64, z: f64) -> Vec<ForceRow> {
    let pose = Pose {
        q: [0.0, y, z, 0.0, 0.0, 0.0],
    };
    speeds
        .par_iter()
        .map(|&v| ForceRow::of(&network_steady(model, v, &pose).state))
        .collect()
}

#[derive(serde::Serialize)]
struct NetworkEquilibriumReport {
    case: String,
    speed_m_s: f64,
    lateral_offset_m: f64,
    weight_n: f64,
    z_search_m: [f64; 2],
    null_line_z_m: f64,
    #[serde(flatten)]
    result: HeightEquilibrium,
    sag_below_null_line_m: Option<f64>,
    drag_n: Option<f64>,
    lift_to_drag: Option<f64>,
    message: String,
}

/// `equilibrium` on a network case: the height `z` in `[operating.gap_min_m, gap_max_m]`
/// where the mean lift carries the weight.
pub fn equilibrium(
    case: &Case,
    model: &NetworkModel,
    speed: f64,
    json: bool,
) -> Result<(), AppError> {
    let weight = case.vehicle.mass_kg * case.vehicle.gravity_m_s2
        + case
            .suspension
            .as_ref()
            .map_or(0.0, |s| s.body_mass_kg * case.vehicle.gravity_m_s2);
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let result = height_equilibrium(model, speed, 0.0, weight, range);
    let null = null_line_z(model);
    let (sag, drag, ld, message) = match &result {
        HeightEquilibrium::Found {
            z_m,
            stiffness_n_m,
            steady,
        } => (
            Some(null - z_m),
            Some(steady.drag()),
            Some(steady.lift() / steady.drag()),
            format!(
                "lift = weight at z {z_m:.6} m, {:.2} mm below the null line (vertical stiffness {stiffness_n_m:.4e} N/m, drag {:.1} N, lift/drag {:.3})",
                1e3 * (null - z_m),
                steady.drag(),
                steady.lift() / steady.drag()
            ),
        ),
        _ => {
            let reason = result.height_and_stiffness(weight).err().unwrap_or_default();
            let (lo, hi) = range;
            let text = format!("no equilibrium for z in [{lo}, {hi}] m: {reason}");
            (None, None, None, text)
        }
    };
    if [sag, drag, ld].iter().flatten().any(|v| !v.is_finite()) {
        return Err(AppError::Failed(format!(
            "{} at {speed} m/s: the equilibrium is not a finite number",
            case.name
        )));
    }
    let report = NetworkEquilibriumReport {
        case: case.name.clone(),
        speed_m_s: speed,
        lateral_offset_m: 0.0,
        weight_n: weight,
        z_search_m: [range.0, range.1],
        null_line_z_m: null,
        result,
        sag_below_null_line_m: sag,
        drag_n: drag,
        lift_to_drag: ld,
        message,
    };
    if json {
        return super::print_json(&report);
    }
    println!("{} at {speed} m/s: {}", report.case, report.message);
    Ok(())
}
