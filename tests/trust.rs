//! Issue 21 ("Results you can trust, second pass"): the reproducers of the command-line items
//! as tests: a critical speed reported once whatever the order of the speeds, speeds too small
//! to compute refused, negative gaps refused by the program's own check, and the output folder
//! checked before the work.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn run(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args(args)
        .arg("--out")
        .arg(out)
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .unwrap()
}

/// Item 8: `stability --speeds 20,15,10,12,25` reported the same critical speed twice (the
/// unordered list has two sign changes around it). The speeds are sorted first.
#[test]
fn an_unordered_speed_list_gives_each_critical_speed_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(
        &[
            "stability",
            "--speeds",
            "20,15,10,12,25,15",
            "--method",
            "hill",
            "--json",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let critical: Vec<f64> = v["critical_speeds_m_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_f64().unwrap())
        .collect();
    assert_eq!(critical.len(), 1, "{critical:?}");
    assert!((critical[0] - 13.96).abs() < 0.05, "{critical:?}");
    let speeds: Vec<f64> = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["speed_m_s"].as_f64().unwrap())
        .collect();
    assert_eq!(speeds, vec![10.0, 12.0, 15.0, 20.0, 25.0]);
}

/// Item 4 (argument half): `forces --speeds 1e-320 --gap 0.2` wrote NaN and -inf into
/// forces.csv; minor items: `--gap -0.2` was refused by the argument parser with a confusing
/// message. Both are refused by the program's checks (exit 2, the range named, nothing written).
#[test]
fn speeds_too_small_to_compute_and_negative_gaps_are_refused_by_name() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("out");
    let cases: [(&[&str], &str); 3] = [
        (
            &["forces", "--speeds", "1e-320", "--gap", "0.2"],
            "[0.001, 2000] m/s",
        ),
        (&["equilibrium", "--speed", "1e-320"], "[0.001, 2000] m/s"),
        (
            &["forces", "--speeds", "10", "--gap", "-0.2"],
            "--gap = -0.2 m is not allowed",
        ),
    ];
    for (args, want) in cases {
        let start = Instant::now();
        let out = if args[0] == "equilibrium" {
            Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
                .args(args)
                .output()
                .unwrap()
        } else {
            run(args, &dir)
        };
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(start.elapsed() < Duration::from_secs(2), "{args:?}");
        assert!(!dir.exists(), "{args:?} wrote output");
    }
}

/// Minor item: `stability` checked `--out` only after computing every speed. A file in place
/// of the folder is now found before the work (the default 56 speeds take tens of seconds).
#[test]
fn stability_checks_its_output_folder_before_computing() {
    let root = tempfile::tempdir().unwrap();
    let file = root.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let start = Instant::now();
    let out = run(&["stability"], &file);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("is not a directory"), "{err}");
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
}

/// Item 7: valid-looking inputs that exhausted memory or time (coils of 5e-5 m: 6 GB in
/// `equilibrium`; 5e-10 m: no end; 64 long magnets: 86 s and 7.9 GB in `forces`; a coil row
/// far from the magnets; 60 `--vary` flags of 1e7 values) are refused with exit 2 in under 2 s,
/// naming the limit and the fields to change, before anything is computed or written.
#[test]
fn runaway_inputs_exit_2_at_once_naming_the_fields_to_change() {
    use maglev_damping::case::Case;
    let root = tempfile::tempdir().unwrap();
    // The files are written without validation (the case's plausibility ranges now refuse
    // some of these before the work-size estimate: exit 2 either way, naming the field).
    let case_file = |name: &str, pairs: &[(&str, f64)]| {
        let text = toml::to_string(&Case::default_case()).unwrap();
        let mut table: toml::Table = text.parse().unwrap();
        for (field, v) in pairs {
            let (path, index) = match field.split_once('[') {
                Some((p, i)) => (p, i.trim_end_matches(']').parse::<usize>().ok()),
                None => (*field, None),
            };
            let (section, key) = path.split_once('.').unwrap();
            let entry = table[section].as_table_mut().unwrap();
            let value = if key == "count" {
                toml::Value::Integer(*v as i64)
            } else {
                toml::Value::Float(*v)
            };
            match index {
                Some(i) => entry[key].as_array_mut().unwrap()[i] = value,
                None => {
                    entry.insert(key.to_string(), value);
                }
            }
        }
        let path = root.path().join(format!("{name}.toml"));
        std::fs::write(&path, toml::to_string(&table).unwrap()).unwrap();
        path.display().to_string()
    };
    let tiny = |side: f64| {
        vec![
            ("guideway.conductor_area_m2", (0.2 * side) * (0.2 * side)),
            ("guideway.coil_length_m", side),
            ("guideway.coil_width_m", side),
            ("guideway.coil_spacing_m", side),
        ]
    };
    let c5 = case_file("coils-5e-5", &tiny(5e-5));
    let c10 = case_file("coils-5e-10", &tiny(5e-10));
    let long = case_file(
        "long-train",
        &[
            ("magnets.pole_pitch_m", 50.0),
            ("magnets.length_m", 20.0),
            ("magnets.count", 64.0),
        ],
    );
    let far = case_file("far-row", &[("guideway.rows_y_m[0]", 100.0)]);
    let out_dir = root.path().join("out");
    let out = out_dir.display().to_string();
    let vary = |fields: &[&str]| -> Vec<String> {
        fields
            .iter()
            .flat_map(|f| ["--vary".to_string(), format!("{f}=1.6:11.6:1e-6")])
            .collect()
    };
    let map = |v: Vec<String>| -> Vec<String> {
        ["map", "--out", &out_dir.display().to_string()]
            .iter()
            .map(|s| s.to_string())
            .chain(v)
            .collect()
    };
    let runs: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["equilibrium".into(), c5, "--speed".into(), "10".into()],
            "guideway.coil_length_m",
        ),
        (
            vec!["equilibrium".into(), c10, "--speed".into(), "10".into()],
            "guideway.coil_length_m",
        ),
        (
            vec![
                "forces".into(),
                long,
                "--speeds".into(),
                "10".into(),
                "--out".into(),
                out.clone(),
            ],
            "magnets.count",
        ),
        (
            vec!["equilibrium".into(), far, "--speed".into(), "10".into()],
            "guideway.rows_y_m",
        ),
        (map(vary(&["magnets.pole_pitch_m"; 60])), "given twice"),
        (
            map(vary(&["magnets.pole_pitch_m", "vehicle.mass_kg"])),
            "field combinations",
        ),
    ];
    for (args, want) in runs {
        let start = Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let took = start.elapsed();
        assert_eq!(o.status.code(), Some(2), "{:?}: {err}", &args[..2]);
        assert!(err.contains(want), "{err}");
        assert!(
            err.contains("limit")
                || err.contains("given twice")
                || err.contains("at most")
                || err.contains("is not allowed: must be"),
            "{err}"
        );
        assert!(took < Duration::from_secs(2), "{:?}: {took:?}", &args[..2]);
        assert!(!out_dir.exists(), "{:?} wrote output", &args[..2]);
    }
}

/// Item 4 (output half): `coil --json` printed `"resistance_ohm": null` for a conductivity of
/// 1e-310 S/m, exit 0. A non-finite result is never printed as a number or `null`: the run
/// fails with a message naming the quantity (exit 1 here, or exit 2 once validation refuses
/// the value), and negative speeds reach the program's own check (exit 2, range named).
#[test]
fn non_finite_results_are_never_printed_and_negative_speeds_are_checked() {
    use maglev_damping::case::Case;
    let root = tempfile::tempdir().unwrap();
    let path = root.path().join("subnormal.toml");
    let case = Case::default_case().with_field("guideway.conductivity_s_m", 1e-310);
    if let Ok(case) = case {
        std::fs::write(&path, toml::to_string(&case).unwrap()).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .arg("coil")
            .arg(&path)
            .arg("--json")
            .output()
            .unwrap();
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        assert!(matches!(o.status.code(), Some(1) | Some(2)), "{out}{err}");
        assert!(!out.contains("null") && !out.contains("NaN"), "{out}");
        assert!(
            err.contains("resistance_ohm") || err.contains("conductivity_s_m"),
            "{err}"
        );
    }
    for args in [
        &["equilibrium", "--speed", "-10"][..],
        &[
            "simulate",
            "--speed",
            "-10",
            "--initial-gap",
            "0.2",
            "--duration",
            "1",
        ],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("--speed = -10.0 m/s is not allowed"),
            "{args:?}: {err}"
        );
    }
}
