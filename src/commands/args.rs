//! Shared argument handling: case loading, speed ranges, output folders.

use super::AppError;
use maglev_damping::case::{Case, COIL_04_CASE_TOML, DEFAULT_CASE_TOML, ONE_SCM_CASE_TOML};
use std::path::{Path, PathBuf};

/// Cases embedded in the binary, usable by name instead of a path.
const EMBEDDED: [(&str, &str); 3] = [
    ("argonne-two-scm", DEFAULT_CASE_TOML),
    ("argonne-one-scm", ONE_SCM_CASE_TOML),
    ("argonne-two-scm-coil-0.4m", COIL_04_CASE_TOML),
];

/// Load the case at `arg` (a path, or the name of an embedded case); none: the default case.
pub fn load_case(arg: &Option<PathBuf>) -> Result<Case, AppError> {
    let Some(path) = arg else {
        return Ok(Case::from_toml_str(
            DEFAULT_CASE_TOML,
            "embedded default case",
        )?);
    };
    if !path.exists() {
        if let Some((name, text)) = EMBEDDED
            .iter()
            .find(|(n, _)| Path::new(n) == path.as_path())
        {
            return Ok(Case::from_toml_str(text, &format!("embedded case {name}"))?);
        }
    }
    Ok(Case::from_toml_str(
        &read_case_text(path)?,
        &path.display().to_string(),
    )?)
}

/// Largest case file read (bytes): a case is a few kB; this stops `/dev/zero` or a huge file
/// given by mistake from exhausting memory before the parser sees it.
pub const MAX_CASE_BYTES: u64 = 1 << 20;

/// The text of the case file at `path`, at most [`MAX_CASE_BYTES`] long (pipes work too).
fn read_case_text(path: &Path) -> Result<String, AppError> {
    use std::io::Read;
    let cannot =
        |why: String| AppError::Input(format!("cannot read case file {}: {why}", path.display()));
    let file = std::fs::File::open(path).map_err(|e| cannot(e.to_string()))?;
    let mut bytes = Vec::new();
    file.take(MAX_CASE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| cannot(e.to_string()))?;
    if bytes.len() as u64 > MAX_CASE_BYTES {
        return Err(cannot(format!(
            "larger than {MAX_CASE_BYTES} bytes, not a case file"
        )));
    }
    String::from_utf8(bytes).map_err(|e| cannot(format!("not UTF-8 text ({e})")))
}

/// Most values a speed list may have: a guard against a mistyped step (`5:80:1e-300`), which
/// would otherwise hang or exhaust memory before anything is computed. 1e5 speeds is a
/// 0.01 m/s step over 1000 m/s.
pub const MAX_SPEEDS: usize = 100_000;

/// Parse `--speeds`: `A:B:STEP` (inclusive of B within half a step) or a comma list, each value
/// in (0, 2000] m/s, at most [`MAX_SPEEDS`] values.
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, AppError> {
    parse_speed_list("--speeds", text)
}

/// As [`parse_speeds`] for the argument `name` (e.g. `--check-time-domain`).
pub fn parse_speed_list(name: &str, text: &str) -> Result<Vec<f64>, AppError> {
    let bad = |why: &str| {
        AppError::Input(format!("{name} `{text}`: {why}; expected A:B:STEP with 0 < A <= B <= 2000 m/s and STEP > 0, or a comma list, at most {MAX_SPEEDS} speeds"))
    };
    let values: Vec<f64> = if text.contains(':') {
        let parts: Vec<f64> = text
            .split(':')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad("not a number"))?;
        let [a, b, step] = parts[..] else {
            return Err(bad("needs three fields"));
        };
        if !(a.is_finite() && b.is_finite() && step.is_finite() && step > 0.0 && a <= b) {
            return Err(bad("bad range"));
        }
        // Counted in f64: a tiny step gives a count beyond usize (no overflow, no hang).
        let n = ((b - a) / step + 0.5).floor() + 1.0;
        if n > MAX_SPEEDS as f64 {
            return Err(bad(&format!("{n:.3e} speeds")));
        }
        (0..n as usize).map(|k| a + k as f64 * step).collect()
    } else {
        let values: Vec<f64> = text
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad("not a number"))?;
        if values.len() > MAX_SPEEDS {
            return Err(bad(&format!("{} speeds", values.len())));
        }
        values
    };
    if values.is_empty()
        || values
            .iter()
            .any(|v| !(v.is_finite() && *v > 0.0 && *v <= 2000.0))
    {
        return Err(bad("every speed must be in (0, 2000] m/s"));
    }
    Ok(values)
}

/// A positive finite length argument (m) within the case's physical limits.
pub fn check_gap(name: &str, gap: f64, case: &Case) -> Result<f64, AppError> {
    let half_side = 0.5 * case.guideway.conductor_area_m2.sqrt();
    if gap.is_finite() && gap > half_side && gap <= 10.0 {
        Ok(gap)
    } else {
        Err(AppError::Input(format!(
            "{name} = {gap:?} m is not allowed: must be in ({half_side:.4}, 10] m (the magnets must stay outside the coil conductor)"
        )))
    }
}

/// A positive finite speed argument (m/s).
pub fn check_speed(name: &str, v: f64) -> Result<f64, AppError> {
    if v.is_finite() && v > 0.0 && v <= 2000.0 {
        Ok(v)
    } else {
        Err(AppError::Input(format!(
            "{name} = {v:?} m/s is not allowed: must be in (0, 2000] m/s"
        )))
    }
}

/// The output folder: `--out` or `reports/<command>/<case name>`.
pub fn out_dir(arg: &Option<PathBuf>, command: &str, case: &Case) -> PathBuf {
    arg.clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(command).join(&case.name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_ranges_parse_inclusively_and_reject_nonsense() {
        assert_eq!(parse_speeds("5:10:2.5").unwrap(), vec![5.0, 7.5, 10.0]);
        assert_eq!(parse_speeds("10,25").unwrap(), vec![10.0, 25.0]);
        for bad in ["", "5:1:1", "1:5:0", "1:5", "a:b:c", "-1:5:1", "nan", "0"] {
            assert!(parse_speeds(bad).is_err(), "{bad}");
        }
        // A tiny step is refused by its count, naming the argument and the limit.
        let Err(AppError::Input(msg)) = parse_speed_list("--check-time-domain", "5:80:1e-300")
        else {
            panic!("5:80:1e-300 accepted")
        };
        assert!(
            msg.contains("--check-time-domain `5:80:1e-300`") && msg.contains("7.500e301 speeds"),
            "{msg}"
        );
        assert!(parse_speeds("1:1000.5:0.01").is_ok()); // 99 951 speeds: within the limit
        assert!(parse_speeds("1:1001:0.01").is_err()); // 100 001 speeds
    }
}
