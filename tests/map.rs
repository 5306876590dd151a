//! The `map` and `merge` commands end to end: shards merged equal one run, the thread count
//! does not change a bit, a killed run resumes to the same table, points without a damping
//! factor stay in the table, and bad grids exit 2 without output.
//!
//! Grid of the tests: 3 speeds x 3 pole pitches by the Hill route (tens of ms a point; the kill
//! test uses 19 speeds so that the run is still busy when it is killed). The speed 0.5 m/s has no equilibrium gap (the lift at the smallest gap is far below the
//! weight), and ζ changes sign between 12 and 20 m/s, so there are critical speeds to find.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const GRID: [&str; 6] = [
    "--speeds",
    "0.5,12,20",
    "--vary",
    "magnets.pole_pitch_m=1.7:1.9:0.1",
    "--method",
    "hill",
];
/// Files that must be identical, byte for byte, between runs of the same grid.
const FINAL_FILES: [&str; 4] = ["map.csv", "critical.csv", "map.json", "zeta-map.svg"];
const N_POINTS: usize = 9;

fn bin(threads: usize) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_maglev-damping"));
    c.arg("map")
        .args(GRID)
        .env("RAYON_NUM_THREADS", threads.to_string());
    c
}

fn run_ok(cmd: &mut Command) -> Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{:?}: {}",
        cmd,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn finals(dir: &Path) -> Vec<(String, Vec<u8>)> {
    FINAL_FILES
        .iter()
        .map(|f| {
            (
                f.to_string(),
                std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}")),
            )
        })
        .collect()
}

/// The final files of one uninterrupted single-thread run.
fn reference() -> &'static Vec<(String, Vec<u8>)> {
    static REF: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    REF.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        run_ok(bin(1).arg("--out").arg(dir.path()));
        finals(dir.path())
    })
}

fn assert_same_as_reference(dir: &Path, what: &str) {
    for ((name, want), (_, got)) in reference().iter().zip(finals(dir)) {
        assert!(
            want == &got,
            "{what}: {name} differs from the single uninterrupted run"
        );
    }
}

fn journal_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("points.partial.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(1))
}

#[test]
fn one_and_two_threads_give_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    run_ok(bin(2).arg("--out").arg(dir.path()));
    assert_same_as_reference(dir.path(), "2 threads");
    assert!(dir.path().join("zeta-map.png").exists() && dir.path().join("zeta-cut.svg").exists());
}

#[test]
fn three_shards_merged_equal_one_run_and_merge_checks_its_input() {
    let root = tempfile::tempdir().unwrap();
    let shards: Vec<PathBuf> = (1..=3)
        .map(|i| root.path().join(format!("shard-{i}")))
        .collect();
    for (i, dir) in shards.iter().enumerate() {
        run_ok(
            bin(2)
                .args(["--shard", &format!("{}/3", i + 1), "--out"])
                .arg(dir),
        );
        assert_eq!(
            journal_rows(dir),
            3,
            "shard {} has every third point",
            i + 1
        );
        assert!(
            !dir.join("map.csv").exists(),
            "a shard writes no final table"
        );
    }
    let merged = root.path().join("merged");
    let merge = |dirs: &[PathBuf], out: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_maglev-damping"));
        c.arg("merge")
            .args(dirs)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    let out = merge(
        &[shards[2].clone(), shards[0].clone(), shards[1].clone()],
        &merged,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_same_as_reference(&merged, "3 shards merged");

    let bad = root.path().join("bad");
    let cases: [(&[PathBuf], &str); 2] = [
        (&shards[..2], "shard 3/3 is missing"),
        (
            &[shards[0].clone(), shards[0].clone(), shards[1].clone()],
            "is also in",
        ),
    ];
    for (dirs, want) in cases {
        let out = merge(dirs, &bad);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "expected `{want}` in `{err}`");
        assert!(!bad.exists());
    }
    // A shard of another grid is refused by name.
    let other = root.path().join("other");
    let mut c = Command::new(env!("CARGO_BIN_EXE_maglev-damping"));
    c.args([
        "map",
        "--speeds",
        "0.5,12",
        "--vary",
        "magnets.pole_pitch_m=1.7:1.9:0.1",
        "--method",
        "hill",
        "--shard",
        "3/3",
        "--out",
    ])
    .arg(&other);
    run_ok(&mut c);
    let out = merge(&[shards[0].clone(), shards[1].clone(), other.clone()], &bad);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("grid differs"));
}

/// The grid of the kill test: 19 speeds x 3 pitches (57 points), so that a run is still busy
/// when its first points are on disk, however fast a point becomes.
const KILL_GRID: [&str; 6] = [
    "--speeds",
    "8:26:1",
    "--vary",
    "magnets.pole_pitch_m=1.7:1.9:0.1",
    "--method",
    "hill",
];
const KILL_POINTS: usize = 57;

fn kill_bin(threads: usize) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_maglev-damping"));
    c.arg("map")
        .args(KILL_GRID)
        .env("RAYON_NUM_THREADS", threads.to_string());
    c
}

#[test]
fn a_killed_run_resumes_to_the_same_files() {
    let whole = tempfile::tempdir().unwrap();
    run_ok(kill_bin(2).arg("--out").arg(whole.path()));
    let same = |dir: &Path, what: &str| {
        for ((name, want), (_, got)) in finals(whole.path()).iter().zip(finals(dir)) {
            assert!(
                want == &got,
                "{what}: {name} differs from the uninterrupted run"
            );
        }
    };
    let dir = tempfile::tempdir().unwrap();
    let mut child = kill_bin(1)
        .arg("--out")
        .arg(dir.path())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while journal_rows(dir.path()) < 3 && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(2));
    }
    let finished_first = child.try_wait().unwrap().is_some();
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = journal_rows(dir.path());
    assert!(
        !finished_first && kept < KILL_POINTS,
        "the run finished before it could be killed ({kept} points)"
    );
    assert!(
        !dir.path().join("map.csv").exists(),
        "no final table from a killed run"
    );
    // A line cut short by the kill is dropped on resume.
    let journal = dir.path().join("points.partial.csv");
    let mut text = std::fs::read_to_string(&journal).unwrap();
    text.push_str("56,26,1.9,0.1");
    std::fs::write(&journal, text).unwrap();

    let again = kill_bin(2).arg("--out").arg(dir.path()).output().unwrap();
    assert_eq!(
        again.status.code(),
        Some(2),
        "a journal with points needs --resume"
    );
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let other = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args([
            "map",
            "--speeds",
            "8:26:2",
            "--vary",
            "magnets.pole_pitch_m=1.7:1.9:0.1",
            "--method",
            "hill",
            "--resume",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&other.stderr);
    assert_eq!(other.status.code(), Some(2), "{err}");
    assert!(
        err.contains("another grid") && err.contains("speeds"),
        "{err}"
    );

    let resumed = run_ok(kill_bin(2).arg("--resume").arg("--out").arg(dir.path()));
    let err = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        err.contains(&format!(
            "{kept} already done, {} to compute",
            KILL_POINTS - kept
        )),
        "{err}"
    );
    same(dir.path(), "killed and resumed");
    assert_eq!(journal_rows(dir.path()), KILL_POINTS);
    // Resuming a finished map computes nothing and rewrites the same files.
    let err = String::from_utf8_lossy(
        &run_ok(kill_bin(1).arg("--resume").arg("--out").arg(dir.path())).stderr,
    )
    .to_string();
    assert!(
        err.contains(&format!("{KILL_POINTS} already done, 0 to compute")),
        "{err}"
    );
    same(dir.path(), "resumed twice");
}

#[test]
fn points_without_a_damping_factor_stay_in_the_table() {
    let text = String::from_utf8(reference()[0].1.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), N_POINTS + 1);
    assert!(
        lines[0].starts_with("index,speed_m_s,magnets.pole_pitch_m,gap_m,"),
        "{}",
        lines[0]
    );
    let slow: Vec<&str> = lines[1..]
        .iter()
        .copied()
        .filter(|l| l.split(',').nth(1) == Some("0.5"))
        .collect();
    assert_eq!(slow.len(), 3);
    for l in &slow {
        assert!(l.contains(",no_equilibrium,lift "), "{l}");
        assert_eq!(l.split(',').nth(6), Some(""), "no ζ: {l}");
    }
    assert_eq!(
        lines[1..].iter().filter(|l| l.contains(",modes,")).count(),
        6
    );
    let json = String::from_utf8(reference()[2].1.clone()).unwrap();
    assert!(json.contains("\"outcome\": \"no_equilibrium\"") && json.contains("\"zeta\": null"));
    let svg = String::from_utf8(reference()[3].1.clone()).unwrap();
    assert!(
        svg.contains("no result"),
        "the heat map marks the missing cells"
    );
    let critical = String::from_utf8(reference()[1].1.clone()).unwrap();
    assert_eq!(
        critical.lines().count(),
        4,
        "one critical speed per pole pitch:\n{critical}"
    );
}

#[test]
fn bad_grids_exit_2_naming_the_field_and_value_without_output() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("out");
    let cases: [(&[&str], &str); 8] = [
        (&["--vary", "magnets.nothing=1:2:1"], "magnets.nothing"),
        (
            &["--vary", "magnets.pole_pitch_m=1.0:1.8:0.4"],
            "field `magnets.pole_pitch_m` = 1 is not allowed",
        ),
        (&["--vary", "magnets.count=1.5:2.5:1"], "magnets.count"),
        (
            &["--vary", "vehicle.mass_kg=-5,6000"],
            "vehicle.mass_kg` = -5",
        ),
        (
            &["--vary", "magnets.pole_pitch_m"],
            "expected FIELD=A:B:STEP",
        ),
        (
            &["--vary", "magnets.pole_pitch_m=2:1:1"],
            "--vary magnets.pole_pitch_m `2:1:1`",
        ),
        (
            &["--vary", "magnets.pole_pitch_m=1.7:1.9:0.1", "--cut", "5"],
            "--cut 5",
        ),
        (
            &[
                "--vary",
                "magnets.pole_pitch_m=1.7:1.9:0.1",
                "--shard",
                "4/3",
            ],
            "--shard `4/3`",
        ),
    ];
    for (args, want) in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .args(["map", "--speeds", "10:20:10", "--method", "hill"])
            .args(args)
            .arg("--out")
            .arg(&target)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: expected `{want}` in `{err}`");
        assert!(!err.contains("panicked"));
        assert!(!target.exists(), "{args:?}: output written for a bad grid");
    }
}
