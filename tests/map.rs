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

/// Rows of the journal (after its two header lines; the test grids' rows have no line breaks).
fn journal_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("points.partial.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(2))
}

/// A finished map of the test grid in `dir` (the reference run's files copied there, so no
/// point is computed: journal, grid and manifest of a run that completed).
fn finished_map(dir: &Path) {
    run_ok(bin(2).arg("--out").arg(dir));
}

/// Issue 21 item 1: one digit of ζ changed in the journal of a finished map still parsed, and
/// `--resume` reported "9 already done, 0 to compute" and wrote a different map.csv. The row
/// now fails its checksum: the resume names the line, computes that point again, and the map
/// equals the uninterrupted run.
#[test]
fn a_damaged_journal_row_is_found_and_computed_again() {
    let dir = tempfile::tempdir().unwrap();
    finished_map(dir.path());
    let journal = dir.path().join("points.partial.csv");
    let text = std::fs::read_to_string(&journal).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // The ζ field of the first row with modes: change its last digit.
    let (k, zeta_at) = lines
        .iter()
        .enumerate()
        .skip(2)
        .find_map(|(k, l)| {
            l.contains(",modes,").then(|| {
                (
                    k,
                    l.split(',').take(7).map(|f| f.len() + 1).sum::<usize>() - 2,
                )
            })
        })
        .unwrap();
    let mut chars: Vec<char> = lines[k].chars().collect();
    chars[zeta_at] = if chars[zeta_at] == '1' { '2' } else { '1' };
    lines[k] = chars.into_iter().collect();
    std::fs::write(&journal, lines.join("\n") + "\n").unwrap();
    let out = run_ok(bin(1).arg("--resume").arg("--out").arg(dir.path()));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("line {}: checksum does not match", k + 1))
            && err.contains(&format!("{} already done, 1 to compute", N_POINTS - 1)),
        "{err}"
    );
    assert_same_as_reference(dir.path(), "damaged journal resumed");
    // The journal was rewritten: verified rows only, the recomputed one appended.
    assert_eq!(journal_rows(dir.path()), N_POINTS);
}

/// Issue 21 item 2: two runs into one --out both went ahead. A second writer is refused at
/// once, naming the folder and the holder, and touches nothing.
#[test]
fn a_second_writer_of_an_output_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let held = maglev_damping::report::lock_output_dir(dir.path(), "map").unwrap();
    for args in [
        &["map"][..],
        &["merge", "somewhere"],
        &["forces", "--speeds", "10"],
    ] {
        let mut c = Command::new(env!("CARGO_BIN_EXE_maglev-damping"));
        if args[0] == "map" {
            c.arg("map").args(GRID);
        } else if args[0] == "merge" {
            // merge reads its shards first: give it a real (finished) shard set of one.
            let shard = tempfile::tempdir().unwrap();
            run_ok(bin(2).args(["--shard", "1/1", "--out"]).arg(shard.path()));
            c.arg("merge").arg(shard.path());
            std::mem::forget(shard);
        } else {
            c.args(args);
        }
        let out = c.arg("--out").arg(dir.path()).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(&dir.path().display().to_string())
                && err.contains("in use by `maglev-damping map`")
                && err.contains(&format!("process {}", std::process::id())),
            "{args:?}: {err}"
        );
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            names,
            vec![std::ffi::OsString::from(".maglev-damping.lock")],
            "{args:?} wrote"
        );
    }
    drop(held);
}

/// Issue 21 items 5 and 6: `merge --json` read map.json before the new one was in place, and
/// `map` left a partial set under final names when a late write failed. Now merge prints what
/// it wrote, even into a fresh folder, and a map whose last figure cannot be written leaves no
/// final file; stale temporary files of killed runs are removed by the next run.
#[test]
fn merge_json_prints_what_it_wrote_and_a_failed_map_writes_no_final_file() {
    let root = tempfile::tempdir().unwrap();
    let shards: Vec<PathBuf> = (1..=2)
        .map(|i| root.path().join(format!("shard-{i}")))
        .collect();
    for (i, shard) in shards.iter().enumerate() {
        let out = run_ok(
            bin(2)
                .args(["--shard", &format!("{}/2", i + 1), "--json", "--out"])
                .arg(shard),
        );
        let status: serde_json::Value =
            serde_json::from_slice(&out.stdout).expect("map --shard --json prints JSON");
        assert_eq!(status["shard"], format!("{}/2", i + 1));
        assert_eq!(status["points"], if i == 0 { 5 } else { 4 });
    }
    let fresh = root.path().join("fresh");
    let out = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .arg("merge")
        .args(&shards)
        .args(["--json", "--out"])
        .arg(&fresh)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(out.stdout, std::fs::read(fresh.join("map.json")).unwrap());
    assert_eq!(
        out.stdout,
        reference()[2].1,
        "merge --json prints the merged map"
    );

    let blocked = root.path().join("blocked");
    std::fs::create_dir_all(blocked.join("zeta-cut.png")).unwrap();
    std::fs::write(blocked.join("zeta-cut.png").join("x"), b"x").unwrap();
    std::fs::write(blocked.join(".map.json.tmp-4242-0"), b"stale").unwrap();
    let out = bin(2).arg("--out").arg(&blocked).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("zeta-cut.png"), "{err}");
    let mut names: Vec<String> = std::fs::read_dir(&blocked)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "grid.toml",
            "points.partial.csv",
            "shard.toml",
            "zeta-cut.png"
        ],
        "final files of a failed map, or temporaries, left"
    );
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
        // Outcome, then the empty route-check columns and note, then the message.
        assert!(l.contains(",no_equilibrium,,,,,lift "), "{l}");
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

/// `map --method both` (issue 15): every point by Floquet and Hill, the Hill ζ, their
/// difference and `routes_differ` per point, the reason in `note`, the outcome tag of the
/// least-damped mode, and the same files from two shards merged and from a resumed run.
///
/// Grid: 2.5 and 3 m/s on 0.5 m and 1.2 m coils. Measured (examples/route_agreement.rs): on
/// 0.5 m coils both routes report the parametric resonance at 2.5 m/s (ζ 0.129264, Floquet
/// and Hill within 1.1e-7, both flagged ambiguous) and agree to 2e-9 at 3 m/s; on 1.2 m coils
/// 2.5 m/s differs (both modes ambiguous); at 3 m/s both routes report the less damped
/// member of the split pair at 3.4615 Hz = 3Ω/2 (Re λ = -3.546; `SPLIT_MEMBER_RATIO`).
#[test]
fn a_map_by_both_routes_marks_where_they_differ_and_merges_like_one_run() {
    let grid = [
        "--speeds",
        "2.5,3",
        "--vary",
        "guideway.coil_length_m=0.5,1.2",
        "--method",
        "both",
    ];
    let root = tempfile::tempdir().unwrap();
    let one = root.path().join("one");
    let map = |extra: &[&str], out: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_maglev-damping"));
        c.arg("map").args(grid).args(extra).arg("--out").arg(out);
        run_ok(&mut c)
    };
    let out = map(&[], &one);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("differ by more than 1e-6 (or one has no modes) at 1 of 4 points"),
        "{err}"
    );
    assert!(
        err.contains("routes differ at 2.5 m/s, guideway.coil_length_m = 1.2"),
        "{err}"
    );
    let text = std::fs::read_to_string(one.join("map.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    let num = |r: &csv::StringRecord, c: &str| r[col(c)].parse::<f64>().unwrap();
    for r in &rows {
        // The difference column is the two ζ columns' difference, and the flag follows it.
        let d = (num(r, "zeta") - num(r, "zeta_hill")).abs();
        assert_eq!(num(r, "route_difference"), d, "{r:?}");
        let differ = &r[col("routes_differ")];
        assert_eq!(differ == "yes", d > 1e-6, "{r:?}");
        if differ == "yes" {
            assert!(
                r[col("note")].contains("routes differ: |ζ_Floquet - ζ_Hill|"),
                "{r:?}"
            );
        }
        // A flagged mode carries its reason.
        if &r[col("ambiguous")] == "yes" {
            assert!(!r[col("note")].is_empty(), "{r:?}");
        }
    }
    // 2.5 m/s, 0.5 m coils: the parametric resonance at Ω = 4.1667 Hz on both routes.
    assert_eq!(&rows[0][col("outcome")], "parametric_resonance");
    assert!(
        (num(&rows[0], "zeta") - 0.129264).abs() < 1e-5,
        "{:?}",
        rows[0]
    );
    assert!((num(&rows[0], "frequency_hz") - 2.5 / 0.6).abs() < 1e-9);
    assert_eq!(&rows[0][col("routes_differ")], "no");
    assert_eq!(&rows[1][col("routes_differ")], "no");
    // 2.5 m/s, 1.2 m coils: the routes differ where the mode is ambiguous, and say why;
    // 3 m/s: the split pair's less damped member on both routes.
    assert_eq!(&rows[2][col("routes_differ")], "yes");
    assert!(rows[2][col("note")].contains("ambiguous"), "{:?}", rows[2]);
    assert_eq!(&rows[3][col("routes_differ")], "no", "{:?}", rows[3]);
    assert!(
        (num(&rows[3], "exponent_re") + 3.546).abs() < 1e-3,
        "{:?}",
        rows[3]
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(one.join("map.json")).unwrap()).unwrap();
    assert_eq!(json["method"], "both");
    assert_eq!(json["route_agreement"], 1e-6);
    assert_eq!(json["routes_differ"], serde_json::json!([2]));
    assert_eq!(json["points"][2]["routes_differ"], true);

    // Two shards merged, and a resumed run after a journal cut to its first row, give the
    // same files (the new columns go through the journal and back bit for bit).
    let files = |dir: &Path| -> Vec<Vec<u8>> {
        ["map.csv", "map.json", "critical.csv"]
            .iter()
            .map(|f| std::fs::read(dir.join(f)).unwrap())
            .collect()
    };
    let shards: Vec<PathBuf> = (1..=2).map(|i| root.path().join(format!("s{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        map(&["--shard", &format!("{}/2", i + 1)], dir);
    }
    let merged = root.path().join("merged");
    let out = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        files(&merged) == files(&one),
        "merged shards differ from one run"
    );
    let resumed = root.path().join("resumed");
    map(&[], &resumed);
    let journal = resumed.join("points.partial.csv");
    let text = std::fs::read_to_string(&journal).unwrap();
    let kept: Vec<&str> = text.lines().take(3).collect();
    std::fs::write(&journal, kept.join("\n") + "\n").unwrap();
    for f in ["map.csv", "map.json"] {
        std::fs::remove_file(resumed.join(f)).unwrap();
    }
    let out = map(&["--resume"], &resumed);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("1 already done, 3 to compute"), "{err}");
    assert!(
        files(&resumed) == files(&one),
        "the resumed run differs from one run"
    );
}

/// The Hill route handles several coil rows (and a centre-of-mass offset): a map of the
/// two-row vehicle with its five free dofs by both routes runs, and the routes agree there
/// (10 m/s: every mode within 1e-6; measured 3.5e-11, `tests/sixdof.rs`).
#[test]
fn a_map_of_a_two_row_case_by_both_routes_agrees() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args([
            "map",
            "cases/two-row-vehicle.toml",
            "--speeds",
            "10",
            "--vary",
        ])
        .arg("vehicle.mass_kg=12000")
        .args(["--method", "both", "--out"])
        .arg(&out_dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let text = std::fs::read_to_string(out_dir.join("map.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 1);
    assert_eq!(&rows[0][col("routes_differ")], "no", "{:?}", rows[0]);
    let d: f64 = rows[0][col("route_difference")].parse().unwrap();
    assert!(d < 1e-6, "{d}");
}
