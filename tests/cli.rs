//! The command line through case files: every bad case gives its stated message, exit code 2
//! and no output; good cases run and write their files.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The parts of the message a bad case file must produce, from its first line
/// `# expect: PART [... PART]`: every part must appear in the message.
fn expected_message(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let first = text.lines().next().unwrap_or_default();
    first
        .strip_prefix("# expect: ")
        .unwrap_or_else(|| panic!("{} lacks '# expect:'", path.display()))
        .split(" ... ")
        .map(str::to_string)
        .collect()
}

#[test]
fn every_bad_case_gives_one_clear_error_exit_2_and_no_output() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo("tests/cases/bad"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 30, "{} bad case files", files.len());
    for file in files {
        let want = expected_message(&file);
        for sub in [
            vec!["coil"],
            vec!["forces", "--speeds", "10:20:10"],
            vec!["equilibrium", "--speed", "10"],
        ] {
            let out_dir = tempfile::tempdir().unwrap();
            let target = out_dir.path().join("out");
            let mut cmd = bin();
            cmd.args(&sub).arg(&file);
            if sub[0] == "forces" {
                cmd.arg("--out").arg(&target);
            }
            let out = cmd.output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{}: {stderr}", file.display());
            for part in &want {
                assert!(
                    stderr.contains(part.as_str()),
                    "{}: expected `{part}` in `{stderr}`",
                    file.display()
                );
            }
            // One message (a TOML syntax error adds the offending line and a caret below it).
            assert_eq!(
                stderr.matches("error:").count(),
                1,
                "{}: one message, got `{stderr}`",
                file.display()
            );
            assert!(!stderr.contains("panicked"));
            assert!(
                !target.exists(),
                "{}: output written for a bad case",
                file.display()
            );
            assert!(out.stdout.is_empty());
        }
    }
}

#[test]
fn bad_arguments_exit_2_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out");
    for args in [
        vec!["forces", "--speeds", "10:5:1"],
        vec!["forces", "--gap", "-0.1"],
        vec!["forces", "--gap", "NaN"],
        vec!["equilibrium", "--speed", "0"],
        vec!["equilibrium"],
        vec!["coil", "/no/such/case.toml"],
    ] {
        let mut cmd = bin();
        cmd.args(&args);
        if args[0] == "forces" {
            cmd.arg("--out").arg(&target);
        }
        let out = cmd.output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!target.exists());
    }
}

#[test]
fn good_cases_run_and_coil_json_has_the_time_constant() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.push(repo("tests/cases/good/all-fields.toml"));
    for file in files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "toml"))
    {
        let out = bin().arg("coil").arg(file).arg("--json").output().unwrap();
        assert!(out.status.success(), "{}", file.display());
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(v["time_constant_s"].as_f64().unwrap() > 0.05);
    }
}

#[test]
fn forces_writes_csv_svg_png_and_json_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args([
            "forces", "--speeds", "10:30:10", "--gap", "0.2", "--json", "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), 3);
    for f in [
        "forces.csv",
        "forces.svg",
        "forces.png",
        "ripple.svg",
        "ripple.png",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.path().join("forces.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4);
    assert!(csv.starts_with("speed_m_s,gap_m,lift_n,drag_n"));
}

#[test]
fn equilibrium_reports_no_equilibrium_as_an_outcome() {
    let out = bin()
        .args(["equilibrium", "--speed", "0.5", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "lift_below_weight");
    let out = bin()
        .args(["equilibrium", "--speed", "10", "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "found");
    let gap = v["gap"].as_f64().unwrap();
    assert!(gap > 0.1 && gap < 0.2, "{gap}");
}

#[test]
fn check_of_a_network_case_reports_the_unit_and_the_sidewall_magnets() {
    let out = bin()
        .args(["check", "--json"])
        .arg(repo("cases/scmaglev-like.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The cross-connected unit: four loops, four branches between two nodes, three meshes.
    assert_eq!(v["network"]["meshes"], 3);
    assert_eq!(v["network"]["loops"], 4);
    assert!(v["network"]["slowest_time_constant_s"].as_f64().unwrap() > 0.0);
    // The flat coil row of [guideway] does not describe this guideway: not reported.
    assert!(v.get("coil_pitch_m").is_none(), "{v}");
    // Two sidewall rows at ∓ network.magnets_y_m, eight magnets.
    assert_eq!(v["magnet_rows_y_m"], serde_json::json!([-1.35, 1.35]));
    assert_eq!(v["magnets"].as_array().unwrap().len(), 8);
    // A flat case keeps its coil row and has no network block.
    let out = bin()
        .args(["check", "--json", "argonne-two-scm"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["coil_pitch_m"].as_f64().unwrap() > 0.0);
    assert!(v.get("network").is_none());
}

#[test]
fn a_closed_stdout_ends_the_command_without_a_panic() {
    use std::process::Stdio;
    let mut child = bin()
        .args(["check", "argonne-two-scm"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the first line is printed
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}
