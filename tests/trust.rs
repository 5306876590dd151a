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
