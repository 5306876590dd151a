//! `maglev-damping equilibrium [CASE] --speed V [--json]`: the gap where mean lift = weight.

use super::args::{check_speed, load_case};
use super::AppError;
use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::steady::{equilibrium_gap, steady_spectral, Equilibrium};
use std::path::PathBuf;

/// Arguments of `equilibrium`.
#[derive(clap::Args)]
pub struct EquilibriumArgs {
    /// Case file (TOML) or embedded case name; default: the embedded report Table 1 case.
    case: Option<PathBuf>,
    /// Speed (m/s).
    #[arg(long, allow_negative_numbers = true)]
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
    /// The outcome in words (the gap, or why there is none in the range).
    message: String,
    drag_n: Option<f64>,
    lift_to_drag: Option<f64>,
}

/// Every input of `equilibrium`, checked: the case and the speed.
pub(super) fn plan(a: &EquilibriumArgs) -> Result<(Case, f64), AppError> {
    let case = load_case(&a.case)?;
    let speed = check_speed("--speed", a.speed)?;
    Ok((case, speed))
}

/// Run `equilibrium`.
pub fn run(a: EquilibriumArgs) -> Result<(), AppError> {
    let (case, speed) = plan(&a)?;
    if let Some(net) = super::network::model(&case) {
        return super::network::equilibrium(&case, &net?, speed, a.json);
    }
    let model = Maglev::from_case(&case);
    let (lo, hi) = (case.operating.gap_min_m, case.operating.gap_max_m);
    let result = equilibrium_gap(&model, speed, lo, hi);
    let steady = result.gap().map(|g| steady_spectral(&model, speed, g));
    let report = EquilibriumReport {
        case: case.name.clone(),
        speed_m_s: speed,
        weight_n: model.vehicle.total_weight(),
        gap_search_m: [lo, hi],
        drag_n: steady.as_ref().map(|s| s.mean_drag()),
        lift_to_drag: steady.as_ref().map(|s| s.lift_to_drag()),
        message: result.message(lo, hi),
        result,
    };
    let numbers = [
        Some(("weight_n", report.weight_n)),
        report.drag_n.map(|d| ("drag_n", d)),
        report.lift_to_drag.map(|l| ("lift_to_drag", l)),
        report.result.gap().map(|g| ("gap_m", g)),
    ];
    if let Some((name, v)) = numbers.into_iter().flatten().find(|(_, v)| !v.is_finite()) {
        return Err(AppError::Failed(format!(
            "{} at {speed} m/s: {name} = {v} is not a finite number; the case is outside what the model computes",
            report.case
        )));
    }
    if a.json {
        super::print_json(&report)?;
        return Ok(());
    }
    match &report.result {
        Equilibrium::Found { .. } => println!(
            "{} at {speed} m/s: {} (weight {:.1} N, lift/drag {:.3})",
            report.case,
            report.message,
            report.weight_n,
            report.lift_to_drag.unwrap_or(f64::NAN)
        ),
        _ => println!("{} at {speed} m/s: {}", report.case, report.message),
    }
    Ok(())
}
