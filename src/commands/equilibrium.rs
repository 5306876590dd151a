//! `maglev-damping equilibrium [CASE] --speed V [--json]`: the gap where mean lift = weight.

use super::args::{check_speed, load_case};
use super::AppError;
use maglev_damping::model::Maglev;
use maglev_damping::steady::{equilibrium_gap, steady_spectral, Equilibrium};
use std::path::PathBuf;

/// Arguments of `equilibrium`.
#[derive(clap::Args)]
pub struct EquilibriumArgs {
    /// Case file (TOML) or embedded case name; default: the embedded report Table 1 case.
    case: Option<PathBuf>,
    /// Speed (m/s).
    #[arg(long)]
    speed: f64,
    /// Print JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct EquilibriumReport {
    case: String,
    speed_m_s: f64,
    weight_n: f64,
    gap_search_m: [f64; 2],
    #[serde(flatten)]
    result: Equilibrium,
    drag_n: Option<f64>,
    lift_to_drag: Option<f64>,
}

/// Run `equilibrium`.
pub fn run(a: EquilibriumArgs) -> Result<(), AppError> {
    let case = load_case(&a.case)?;
    let speed = check_speed("--speed", a.speed)?;
    let model = Maglev::from_case(&case);
    let (lo, hi) = (case.operating.gap_min_m, case.operating.gap_max_m);
    let result = equilibrium_gap(&model, speed, lo, hi);
    let steady = result.gap().map(|g| steady_spectral(&model, speed, g));
    let report = EquilibriumReport {
        case: case.name.clone(),
        speed_m_s: speed,
        weight_n: model.vehicle.weight(),
        gap_search_m: [lo, hi],
        drag_n: steady.as_ref().map(|s| s.mean_drag()),
        lift_to_drag: steady.as_ref().map(|s| s.lift_to_drag()),
        result,
    };
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| AppError::Output(e.to_string()))?
        );
        return Ok(());
    }
    match &report.result {
        Equilibrium::Found { gap, stiffness } => println!(
            "{} at {speed} m/s: equilibrium gap {:.6} m (weight {:.1} N, vertical stiffness {:.4e} N/m, lift/drag {:.3})",
            report.case,
            gap,
            report.weight_n,
            stiffness,
            report.lift_to_drag.unwrap_or(f64::NAN)
        ),
        Equilibrium::LiftBelowWeight { lift_at_min_gap, weight } => println!(
            "{} at {speed} m/s: no equilibrium: lift {lift_at_min_gap:.1} N at the smallest gap {lo} m is below the weight {weight:.1} N",
            report.case
        ),
        Equilibrium::LiftAboveWeight { lift_at_max_gap, weight } => println!(
            "{} at {speed} m/s: no equilibrium in range: lift {lift_at_max_gap:.1} N at the largest gap {hi} m exceeds the weight {weight:.1} N",
            report.case
        ),
    }
    Ok(())
}
