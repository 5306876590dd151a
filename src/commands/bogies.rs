//! The routes a vehicle of several bogies (`suspension.bogies = "per_row"`) does not have
//! yet, refused by name (exit 2) before any computation: the Hill route and the time domain.

use super::AppError;
use maglev_damping::case::Case;

/// True when the case puts each magnet row on its own bogie.
pub fn per_row(case: &Case) -> bool {
    case.suspension
        .as_ref()
        .is_some_and(|s| s.bogies == "per_row")
}

/// Refuse `what` (the Hill route `hill`, the time domain `time_domain`) of `command` on a
/// case with one bogie per row; nothing to refuse otherwise.
pub fn check_routes(
    case: &Case,
    command: &str,
    hill: bool,
    time_domain: bool,
) -> Result<(), AppError> {
    if !per_row(case) {
        return Ok(());
    }
    let what = match (hill, time_domain) {
        (true, _) => "--method hill/both (the Hill route)",
        (_, true) => "the time domain",
        _ => return Ok(()),
    };
    Err(AppError::Input(format!(
        "case {} has suspension.bogies = \"per_row\": {what} is not yet supported on a vehicle of several bogies ({command} on it: the Floquet route)",
        case.name
    )))
}
