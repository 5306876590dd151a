//! `maglev-damping coil [CASE] [--json]`: the guideway coil electrics.

use super::args::load_case;
use super::AppError;
use maglev_damping::guideway::Guideway;
use std::path::PathBuf;

/// Arguments of `coil`.
#[derive(clap::Args)]
pub struct CoilArgs {
    /// Case file (TOML) or embedded case name; default: the embedded report Table 1 case.
    case: Option<PathBuf>,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct CoilReport {
    case: String,
    pitch_m: f64,
    resistance_ohm: f64,
    self_inductance_h: f64,
    time_constant_s: f64,
    slowest_time_constant_s: f64,
    neighbour_mutuals_h: Vec<f64>,
}

/// Every input of `coil`, checked: the case.
pub(super) fn plan(a: &CoilArgs) -> Result<maglev_damping::case::Case, AppError> {
    load_case(&a.case)
}

/// Run `coil`.
pub fn run(a: CoilArgs) -> Result<(), AppError> {
    let case = plan(&a)?;
    if let Some(model) = super::network::model(&case) {
        return super::network::coil(&case, &model?, a.json);
    }
    let g = Guideway::from_spec(&case.guideway, case.numerics.coupling_tolerance);
    let report = CoilReport {
        case: case.name.clone(),
        pitch_m: g.pitch,
        resistance_ohm: g.resistance,
        self_inductance_h: g.self_inductance,
        time_constant_s: g.time_constant(),
        slowest_time_constant_s: g.slowest_time_constant(),
        neighbour_mutuals_h: g.neighbour_mutuals.clone(),
    };
    let named = [
        ("pitch_m", report.pitch_m),
        ("resistance_ohm", report.resistance_ohm),
        ("self_inductance_h", report.self_inductance_h),
        ("time_constant_s", report.time_constant_s),
        ("slowest_time_constant_s", report.slowest_time_constant_s),
    ];
    let mutuals = report
        .neighbour_mutuals_h
        .iter()
        .map(|&m| ("neighbour_mutuals_h", m));
    if let Some((name, v)) = named
        .into_iter()
        .chain(mutuals)
        .find(|(_, v)| !v.is_finite())
    {
        // A NaN printed as JSON `null` (issue 21 item 4) or as text is no result.
        return Err(AppError::Failed(format!(
            "case {}: {name} = {v} is not a finite number; the case is outside what the model computes (check guideway.conductivity_s_m and guideway.conductor_area_m2)",
            report.case
        )));
    }
    if a.json {
        super::print_json(&report)?;
        return Ok(());
    }
    println!("case {}", report.case);
    println!("  coil pitch            {:.4} m", report.pitch_m);
    println!("  resistance R          {:.6e} ohm", report.resistance_ohm);
    println!("  self inductance L0    {:.6e} H", report.self_inductance_h);
    println!("  time constant L0/R    {:.5} s", report.time_constant_s);
    println!(
        "  slowest row decay     {:.5} s  (max over wavenumber of Λ/R)",
        report.slowest_time_constant_s
    );
    for (m, lm) in report.neighbour_mutuals_h.iter().enumerate().take(5) {
        println!(
            "  L_{}                   {:.6e} H  ({:+.3} % of L0)",
            m + 1,
            lm,
            100.0 * lm / g.self_inductance
        );
    }
    if report.neighbour_mutuals_h.len() > 5 {
        println!(
            "  ... {} neighbours kept (|L_m| >= {:e} L0)",
            report.neighbour_mutuals_h.len(),
            case.numerics.coupling_tolerance
        );
    }
    Ok(())
}
