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

/// Load the case at `arg` (a path, or the name of an embedded case; none: the default case)
/// and check its work size ([`maglev_damping::resources`]) before anything is computed.
pub fn load_case(arg: &Option<PathBuf>) -> Result<Case, AppError> {
    let case = load_case_unchecked(arg)?;
    maglev_damping::resources::check_case(&case).map_err(AppError::Input)?;
    Ok(case)
}

fn load_case_unchecked(arg: &Option<PathBuf>) -> Result<Case, AppError> {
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

/// Longest wait for a pipe given as the case file to deliver its text (a named pipe nobody
/// writes would otherwise block forever, issue 21).
pub const PIPE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(1);

/// The text of the case file at `path`, at most [`MAX_CASE_BYTES`] long (pipes work too, read
/// for at most [`PIPE_TIMEOUT`]).
fn read_case_text(path: &Path) -> Result<String, AppError> {
    use std::io::Read;
    let cannot =
        |why: String| AppError::Input(format!("cannot read case file {}: {why}", path.display()));
    let mut bytes = Vec::new();
    if is_fifo(path) {
        read_pipe(path, &mut bytes).map_err(cannot)?;
    } else {
        let file = std::fs::File::open(path).map_err(|e| cannot(e.to_string()))?;
        file.take(MAX_CASE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| cannot(e.to_string()))?;
    }
    if bytes.len() as u64 > MAX_CASE_BYTES {
        return Err(cannot(format!(
            "larger than {MAX_CASE_BYTES} bytes, not a case file"
        )));
    }
    String::from_utf8(bytes).map_err(|e| cannot(format!("not UTF-8 text ({e})")))
}

#[cfg(unix)]
fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path).is_ok_and(|m| m.file_type().is_fifo())
}
#[cfg(not(unix))]
fn is_fifo(_: &Path) -> bool {
    false
}

/// Reads a named or anonymous pipe without blocking: opened non-blocking (an open for reading
/// of a pipe nobody writes would wait forever), then polled until end of file, at most
/// [`MAX_CASE_BYTES`] + 1 bytes and [`PIPE_TIMEOUT`].
#[cfg(unix)]
fn read_pipe(path: &Path, bytes: &mut Vec<u8>) -> Result<(), String> {
    use std::io::{ErrorKind, Read};
    use std::os::unix::fs::OpenOptionsExt;
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| e.to_string())?;
    let start = std::time::Instant::now();
    let mut chunk = [0u8; 8192];
    // A pipe with no writer yet reads as end of file at once: wait for a writer to deliver
    // something until the time limit, then take end of file as the end.
    loop {
        match file.read(&mut chunk) {
            Ok(0) if !bytes.is_empty() => return Ok(()),
            Ok(0) => {}
            Ok(n) => {
                bytes.extend_from_slice(&chunk[..n]);
                if bytes.len() as u64 > MAX_CASE_BYTES {
                    return Ok(());
                }
                continue;
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock || e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e.to_string()),
        }
        if start.elapsed() >= PIPE_TIMEOUT {
            return Err(format!(
                "a pipe that delivered {} bytes and no end of file within {} s",
                bytes.len(),
                PIPE_TIMEOUT.as_secs()
            ));
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}
#[cfg(not(unix))]
fn read_pipe(_: &Path, _: &mut Vec<u8>) -> Result<(), String> {
    Err("pipes are not supported here".into())
}

/// Most values a speed list may have: a guard against a mistyped step (`5:80:1e-300`), which
/// would otherwise hang or exhaust memory before anything is computed. 1e5 speeds is a
/// 0.01 m/s step over 1000 m/s.
pub const MAX_SPEEDS: usize = 100_000;

/// Least speed of any speed argument (m/s). The mean lift falls as v² at low speed (0.0018 N at
/// 1 mm/s on the default case, 1.8e-9 N at 1e-6 m/s) and round-off takes over below ~1e-8 m/s
/// (at 1e-10 m/s the lift came out 1e6 times too large; at 1e-320 m/s the coil period p/v is
/// infinite and the results NaN, issue 21 item 4). 1 mm/s keeps every result accurate.
pub const MIN_SPEED_M_S: f64 = 1e-3;
/// Largest speed of any speed argument (m/s), far beyond any maglev (the report stops at 100).
pub const MAX_SPEED_M_S: f64 = 2000.0;

/// Parse `--speeds`: `A:B:STEP` (inclusive of B within half a step) or a comma list, each value
/// in [[`MIN_SPEED_M_S`], [`MAX_SPEED_M_S`]], at most [`MAX_SPEEDS`] values.
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, AppError> {
    parse_speed_list("--speeds", text)
}

/// As [`parse_speeds`] for the argument `name` (e.g. `--check-time-domain`).
pub fn parse_speed_list(name: &str, text: &str) -> Result<Vec<f64>, AppError> {
    let bad = |why: &str| {
        AppError::Input(format!("{name} `{text}`: {why}; expected A:B:STEP with {MIN_SPEED_M_S} <= A <= B <= {MAX_SPEED_M_S} m/s and STEP > 0, or a comma list, at most {MAX_SPEEDS} speeds"))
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
            .any(|v| !(v.is_finite() && (MIN_SPEED_M_S..=MAX_SPEED_M_S).contains(v)))
    {
        return Err(bad(&format!(
            "every speed must be in [{MIN_SPEED_M_S}, {MAX_SPEED_M_S}] m/s"
        )));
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

/// A speed argument (m/s) in [[`MIN_SPEED_M_S`], [`MAX_SPEED_M_S`]].
pub fn check_speed(name: &str, v: f64) -> Result<f64, AppError> {
    if v.is_finite() && (MIN_SPEED_M_S..=MAX_SPEED_M_S).contains(&v) {
        Ok(v)
    } else {
        Err(AppError::Input(format!(
            "{name} = {v:?} m/s is not allowed: must be in [{MIN_SPEED_M_S}, {MAX_SPEED_M_S}] m/s"
        )))
    }
}

/// `speeds` ascending with repeats removed: a curve against speed, whose sign changes between
/// neighbours give the critical speeds, needs them in order (`stability --speeds
/// 20,15,10,12,25` found the same critical speed twice, issue 21 item 8).
pub fn ascending(mut speeds: Vec<f64>) -> Vec<f64> {
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    speeds
}

/// The output folder: `--out` or `reports/<command>/<case name>`.
pub fn out_dir(arg: &Option<PathBuf>, command: &str, case: &Case) -> PathBuf {
    arg.clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(command).join(&case.name))
}

/// A speed loop's thrust limit must exceed the thrust of the steady motion (mean magnetic drag
/// at the equilibrium gap plus the aerodynamic drag) at every speed of the run; else the
/// propulsion cannot hold the operating point. Checked before any output (exit 2).
pub fn check_thrust_limit(
    case: &Case,
    model: &maglev_damping::model::Maglev,
    speeds: &[f64],
) -> Result<(), AppError> {
    use maglev_damping::effects::propulsion::ThrustLaw;
    let ThrustLaw::SpeedControl {
        limit: Some(limit), ..
    } = model.vehicle.thrust_law
    else {
        return Ok(());
    };
    let (lo, hi) = (case.operating.gap_min_m, case.operating.gap_max_m);
    for &v in speeds {
        let Some(gap) = maglev_damping::steady::equilibrium_gap(model, v, lo, hi).gap() else {
            continue; // no equilibrium: reported as the point's outcome
        };
        let magnetic = maglev_damping::steady::steady_spectral(model, v, gap)
            .drag_ripple
            .mean;
        let thrust = magnetic + model.vehicle.aero_drag * v * v;
        if thrust > limit {
            return Err(AppError::Input(format!(
                "field `propulsion.thrust_limit_n` = {limit} is not allowed: must be above the drag at the operating point, {thrust:.1} N at {v} m/s (gap {gap:.4} m)"
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 21 (minor): a FIFO as the case file blocked forever. Nobody writes it: refused
    /// within the pipe timeout, naming the file.
    #[cfg(unix)]
    #[test]
    fn a_fifo_nobody_writes_is_refused_without_hanging() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("case.toml");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let start = std::time::Instant::now();
        let Err(AppError::Input(msg)) = load_case(&Some(fifo.clone())) else {
            panic!("a FIFO without a writer gave a case")
        };
        assert!(start.elapsed() < PIPE_TIMEOUT + std::time::Duration::from_secs(1));
        assert!(
            msg.contains(&fifo.display().to_string()) && msg.contains("pipe"),
            "{msg}"
        );
        // A pipe that is written is read (and parsed).
        let writer = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::write(fifo, DEFAULT_CASE_TOML).unwrap())
        };
        let case = load_case(&Some(fifo)).unwrap();
        writer.join().unwrap();
        assert_eq!(case.name, Case::default_case().name);
    }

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
                                                        // Issue 21 item 4: 1e-320 m/s gave NaN and -inf in forces.csv; refused naming the range.
        for tiny in ["1e-320", "1e-4", "1e-320:1:0.5"] {
            let Err(AppError::Input(msg)) = parse_speeds(tiny) else {
                panic!("{tiny} accepted")
            };
            assert!(msg.contains("[0.001, 2000] m/s"), "{msg}");
        }
        assert!(check_speed("--speed", 1e-320).is_err());
        assert_eq!(parse_speeds("0.001").unwrap(), vec![1e-3]);
        assert_eq!(
            ascending(parse_speeds("20,15,10,12,25,10").unwrap()),
            vec![10.0, 12.0, 15.0, 20.0, 25.0]
        );
        assert!(parse_speeds("1:1001:0.01").is_err()); // 100 001 speeds
    }
}
