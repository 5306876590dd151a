//! `maglev-damping check CASE [--json]`: validate a case and print the quantities derived from
//! it that a user checks first: coil pitch, R, L0, time constant, magnet layout, total MMF,
//! mass, weight and the gap range; for a `[network]` case the unit (loops, branches, meshes,
//! time constants) and the magnets where the network puts them (sidewall rows at `±y`) in
//! place of the flat coil row. Writes no file. The fields themselves are described in
//! `cases/REFERENCE.md`.

use super::args::load_case;
use super::AppError;
use maglev_damping::guideway::Guideway;
use maglev_damping::network::loops::{Plane, Wall};
use maglev_damping::vehicle::Vehicle;
use std::path::PathBuf;

/// Arguments of `check`.
#[derive(clap::Args)]
pub struct CheckArgs {
    /// Case file (TOML) or embedded case name.
    case: PathBuf,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    json: bool,
}

/// One magnet of the layout (body frame).
#[derive(serde::Serialize)]
struct MagnetRow {
    x_m: f64,
    y_m: f64,
    mmf_a: f64,
}

/// The flat coil row of `[guideway]` (absent for a `[network]` case, whose unit replaces it).
#[derive(serde::Serialize)]
struct FlatGuideway {
    coil_pitch_m: f64,
    coil_length_m: f64,
    coil_width_m: f64,
    conductor_side_m: f64,
    coil_rows_y_m: Vec<f64>,
    resistance_ohm: f64,
    self_inductance_h: f64,
    time_constant_s: f64,
    slowest_time_constant_s: f64,
    coupled_neighbours: usize,
}

/// The guideway unit of a `[network]` case.
#[derive(serde::Serialize)]
struct NetworkCheck {
    unit_pitch_m: f64,
    loops: usize,
    /// The loops' planes (`horizontal`, `left`, `right`), in order.
    loop_planes: Vec<&'static str>,
    branches: usize,
    nodes: usize,
    meshes: usize,
    /// Free-decay time constants of one unit, ascending (s).
    time_constants_s: Vec<f64>,
    /// The slowest decay of the endless row of units (s).
    slowest_time_constant_s: f64,
    coupled_neighbours: usize,
    /// Where the magnets are: `vehicle` (under it) or `sidewalls`.
    magnets_plane: String,
}

#[derive(serde::Serialize)]
struct CheckReport {
    case: String,
    description: String,
    #[serde(flatten)]
    flat: Option<FlatGuideway>,
    #[serde(skip_serializing_if = "Option::is_none")]
    network: Option<NetworkCheck>,
    magnets_per_row: usize,
    magnet_rows_y_m: Vec<f64>,
    pole_pitch_m: f64,
    pole_pitch_in_coil_pitches: f64,
    magnet_train_length_m: f64,
    magnets: Vec<MagnetRow>,
    total_mmf_a: f64,
    mass_kg: f64,
    gravity_m_s2: f64,
    weight_n: f64,
    free_dofs: Vec<String>,
    gap_min_m: f64,
    gap_max_m: f64,
    /// The car body of `[suspension]`, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    suspension: Option<SuspensionReport>,
}

/// The car body on its secondary suspension.
#[derive(serde::Serialize)]
struct SuspensionReport {
    body_mass_kg: f64,
    body_weight_n: f64,
    total_weight_n: f64,
    body_free_dofs: Vec<String>,
    elements: usize,
    /// Static deflection of the springs under the body's weight (m).
    static_deflection_m: f64,
    /// Body bounce on the springs with the bogie held (Hz) and its damping ratio.
    body_bounce_hz: Option<f64>,
    body_bounce_zeta: Option<f64>,
    /// Number of bogies when each magnet row has its own (`suspension.bogies = "per_row"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    bogies_per_row: Option<usize>,
}

fn suspension_report(v: &Vehicle) -> Option<SuspensionReport> {
    let b = v.body.as_ref()?;
    let q = [0.0; 6];
    let bounce = b.bounce();
    Some(SuspensionReport {
        body_mass_kg: b.mass,
        body_weight_n: b.weight(),
        total_weight_n: v.total_weight(),
        body_free_dofs: b.free.iter().map(|d| d.name().to_string()).collect(),
        elements: b.elements.len(),
        static_deflection_m: -b.static_pose(&q)[2],
        body_bounce_hz: bounce.map(|x| x.0),
        body_bounce_zeta: bounce.map(|x| x.1),
        bogies_per_row: (v.n_bogies() > 1).then_some(v.n_bogies()),
    })
}

/// Every input of `check`, checked: the case.
pub(super) fn plan(a: &CheckArgs) -> Result<maglev_damping::case::Case, AppError> {
    load_case(&Some(a.case.clone()))
}

/// Run `check`.
pub fn run(a: CheckArgs) -> Result<(), AppError> {
    let case = plan(&a)?;
    let report = check_report(&case)?;
    if a.json {
        return super::print_json(&report);
    }
    print_report(&report);
    Ok(())
}

/// The unit of a `[network]` case and its magnets (`None` without one).
fn network_check(
    case: &maglev_damping::case::Case,
) -> Result<Option<(NetworkCheck, Vec<MagnetRow>)>, AppError> {
    let (Some(spec), Some(model)) = (&case.network, super::network::model(case)) else {
        return Ok(None);
    };
    let model = model?;
    let u = &model.unit;
    let check = NetworkCheck {
        unit_pitch_m: u.spec.pitch,
        loops: u.spec.loops.len(),
        loop_planes: u
            .spec
            .loops
            .iter()
            .map(|l| plane_name(l.shape.plane))
            .collect(),
        branches: u.spec.branches.len(),
        nodes: u.spec.nodes,
        meshes: u.n_meshes(),
        time_constants_s: u.time_constants(),
        slowest_time_constant_s: model.slowest_time_constant(),
        coupled_neighbours: u.mesh_inductance.len() - 1,
        magnets_plane: spec.magnets_plane.clone(),
    };
    let magnets = model
        .magnets
        .iter()
        .map(|m| MagnetRow {
            x_m: m.shape.center.x,
            y_m: m.shape.center.y,
            mmf_a: m.mmf,
        })
        .collect();
    Ok(Some((check, magnets)))
}

fn plane_name(p: Plane) -> &'static str {
    match p {
        Plane::Horizontal => "horizontal",
        Plane::Sidewall(Wall::Left) => "left",
        Plane::Sidewall(Wall::Right) => "right",
    }
}

/// The flat coil row of `[guideway]`.
fn flat_guideway(case: &maglev_damping::case::Case) -> FlatGuideway {
    let g = Guideway::from_spec(&case.guideway, case.numerics.coupling_tolerance);
    FlatGuideway {
        coil_pitch_m: g.pitch,
        coil_length_m: case.guideway.coil_length_m,
        coil_width_m: case.guideway.coil_width_m,
        conductor_side_m: case.guideway.conductor_area_m2.sqrt(),
        coil_rows_y_m: g.rows_y.clone(),
        resistance_ohm: g.resistance,
        self_inductance_h: g.self_inductance,
        time_constant_s: g.time_constant(),
        slowest_time_constant_s: g.slowest_time_constant(),
        coupled_neighbours: g.neighbour_mutuals.len(),
    }
}

/// What follows from the case.
fn check_report(case: &maglev_damping::case::Case) -> Result<CheckReport, AppError> {
    let v = Vehicle::from_case(case);
    let m = &case.magnets;
    let network = network_check(case)?;
    let flat = network.is_none().then(|| flat_guideway(case));
    let pitch = flat.as_ref().map_or_else(
        || network.as_ref().map_or(0.0, |n| n.0.unit_pitch_m),
        |f| f.coil_pitch_m,
    );
    let (network, magnets) = match network {
        Some((n, magnets)) => (Some(n), magnets),
        None => (
            None,
            v.magnets
                .iter()
                .map(|mg| MagnetRow {
                    x_m: mg.body_loop.center.x,
                    y_m: mg.body_loop.center.y,
                    mmf_a: mg.mmf,
                })
                .collect(),
        ),
    };
    let mut rows_y: Vec<f64> = Vec::new();
    for mg in &magnets {
        if !rows_y.contains(&mg.y_m) {
            rows_y.push(mg.y_m);
        }
    }
    Ok(CheckReport {
        case: case.name.clone(),
        description: case.description.clone(),
        flat,
        network,
        magnets_per_row: m.count,
        magnet_rows_y_m: rows_y,
        pole_pitch_m: m.pole_pitch_m,
        pole_pitch_in_coil_pitches: m.pole_pitch_m / pitch,
        magnet_train_length_m: (m.count - 1) as f64 * m.pole_pitch_m + m.length_m,
        total_mmf_a: magnets.iter().map(|mg| mg.mmf_a.abs()).sum(),
        magnets,
        mass_kg: v.mass,
        gravity_m_s2: v.gravity,
        weight_n: v.weight(),
        free_dofs: case.vehicle.free_dofs.clone(),
        gap_min_m: case.operating.gap_min_m,
        gap_max_m: case.operating.gap_max_m,
        suspension: suspension_report(&v),
    })
}

/// The report as text on stdout.
fn print_report(r: &CheckReport) {
    let list = |ys: &[f64]| {
        ys.iter()
            .map(|y| format!("{y}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("case {}: valid", r.case);
    if let Some(g) = &r.flat {
        print_flat(g, &list);
    }
    if let Some(n) = &r.network {
        print_network(n);
    }
    println!("magnets");
    println!(
        "  layout                {} per row x {} row(s) at y = {} m",
        r.magnets_per_row,
        r.magnet_rows_y_m.len(),
        list(&r.magnet_rows_y_m)
    );
    println!(
        "  pole pitch            {} m = {:.4} coil pitches; train {:.4} m long",
        r.pole_pitch_m, r.pole_pitch_in_coil_pitches, r.magnet_train_length_m
    );
    let row0: Vec<String> = r
        .magnets
        .iter()
        .take(r.magnets_per_row)
        .map(|mg| {
            format!(
                "{:+.4} ({})",
                mg.x_m,
                if mg.mmf_a > 0.0 { "+" } else { "-" }
            )
        })
        .collect();
    println!("  magnet x (polarity)   {} m", row0.join(", "));
    println!("  total MMF             {:.6e} A-turns", r.total_mmf_a);
    println!("vehicle");
    println!("  mass                  {} kg", r.mass_kg);
    println!(
        "  weight                {:.6e} N  (g = {} m/s²)",
        r.weight_n, r.gravity_m_s2
    );
    println!("  free dofs             {}", r.free_dofs.join(", "));
    if let Some(s) = &r.suspension {
        print_suspension(s);
    }
    println!(
        "operating gap range     {} to {} m",
        r.gap_min_m, r.gap_max_m
    );
}

/// The flat coil row of the text report.
fn print_flat(g: &FlatGuideway, list: &dyn Fn(&[f64]) -> String) {
    println!("guideway");
    println!(
        "  coil                  {} m x {} m, conductor side {:.4} m",
        g.coil_length_m, g.coil_width_m, g.conductor_side_m
    );
    println!("  coil pitch p          {:.4} m", g.coil_pitch_m);
    println!("  coil rows at y        {} m", list(&g.coil_rows_y_m));
    println!("  resistance R          {:.6e} ohm", g.resistance_ohm);
    println!("  self inductance L0    {:.6e} H", g.self_inductance_h);
    println!("  time constant L0/R    {:.5} s", g.time_constant_s);
    println!(
        "  slowest row decay     {:.5} s  ({} coupled neighbours)",
        g.slowest_time_constant_s, g.coupled_neighbours
    );
}

/// The coil network's unit in the text report (`coil` lists its loops, R and L).
fn print_network(n: &NetworkCheck) {
    println!("guideway (coil network; `coil` lists the loops, R and L)");
    println!("  unit pitch p          {:.4} m", n.unit_pitch_m);
    println!(
        "  unit                  {} loops ({}), {} branches, {} nodes, {} meshes",
        n.loops,
        n.loop_planes.join(", "),
        n.branches,
        n.nodes,
        n.meshes
    );
    let tau: Vec<String> = n
        .time_constants_s
        .iter()
        .map(|t| format!("{t:.5}"))
        .collect();
    println!("  unit time constants   {} s", tau.join(", "));
    println!(
        "  slowest row decay     {:.5} s  ({} coupled neighbours)",
        n.slowest_time_constant_s, n.coupled_neighbours
    );
    println!("  magnets placed        {}", n.magnets_plane);
}

/// The `[suspension]` block of the text report.
fn print_suspension(s: &SuspensionReport) {
    println!("car body (suspension)");
    if let Some(n) = s.bogies_per_row {
        println!("  bogies                {n}, one per magnet row (each: the vehicle above)");
    }
    println!("  mass                  {} kg", s.body_mass_kg);
    println!(
        "  weight                {:.6e} N; total {:.6e} N (the lift carries it)",
        s.body_weight_n, s.total_weight_n
    );
    println!("  free dofs             {}", s.body_free_dofs.join(", "));
    println!("  elements              {}", s.elements);
    println!("  static deflection     {:.6} m", s.static_deflection_m);
    if let (Some(f), Some(z)) = (s.body_bounce_hz, s.body_bounce_zeta) {
        let held = if s.bogies_per_row.is_some() {
            "bogies"
        } else {
            "bogie"
        };
        println!("  body bounce           {f:.4} Hz, zeta {z:.4} ({held} held)");
    }
}
