//! The routes a vehicle of several bogies (`suspension.bogies = "per_row"`) does not have
//! yet, refused by name (exit 2) before any computation: the Hill route, the time-domain
//! overlay of `stability`, and `simulate` with the bogies' y or rotations other than pitch
//! free.

use super::AppError;
use maglev_damping::case::Case;

/// True when the case puts each magnet row on its own bogie.
pub fn per_row(case: &Case) -> bool {
    case.suspension
        .as_ref()
        .is_some_and(|s| s.bogies == "per_row")
}

fn refuse(case: &Case, command: &str, what: &str) -> AppError {
    AppError::Input(format!(
        "case {} has suspension.bogies = \"per_row\": {what} is not yet supported on a vehicle of several bogies ({command} on it: the Floquet route; simulate with the bogies' z and pitch)",
        case.name
    ))
}

/// Refuse the Hill route (`hill`) or the one-mode time-domain overlay (`overlay`) of
/// `command` on a case with one bogie per row; nothing to refuse otherwise.
pub fn check_routes(case: &Case, command: &str, hill: bool, overlay: bool) -> Result<(), AppError> {
    if !per_row(case) {
        return Ok(());
    }
    match (hill, overlay) {
        (true, _) => Err(refuse(case, command, "--method hill/both (the Hill route)")),
        (_, true) => Err(refuse(case, command, "--check-time-domain")),
        _ => Ok(()),
    }
}

/// `simulate` on several bogies: their free dofs among z and pitch (the mirror-image bogies'
/// mean forces agree in those, so they share the trim; see `timedomain::simulate`).
pub fn check_simulate(case: &Case) -> Result<(), AppError> {
    let sideways = |d: &&String| !matches!(d.as_str(), "z" | "pitch");
    match case.vehicle.free_dofs.iter().find(sideways) {
        Some(d) if per_row(case) => Err(refuse(
            case,
            "simulate",
            &format!("the time domain with vehicle.free_dofs containing {d:?}"),
        )),
        _ => Ok(()),
    }
}
