//! The report: a re-run gives the same bytes in every file (tables, pages, figures), and the
//! critical speed read from the stability map agrees with the `stability` command's root.
//!
//! The re-run test uses `report --quick` (the same pipeline and files on coarser grids, ~10 s
//! on 2 cores) twice, once with one thread and once with two, and compares every file byte for
//! byte; nothing in the pages or figures may depend on the time, the output path or the
//! scheduling.

use maglev_damping::case::Case;
use maglev_damping::figures::map::zeta_grid;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{critical_speeds, stability_curve, Method};
use maglev_damping::sweep::{
    build_models, critical_speeds_of_map, grid_zero_crossings, run_points, Axis, GridSpec,
};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// Every file under `dir` by its relative path.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn quick_report(dir: &Path, threads: usize) {
    let out = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args(["report", "--quick", "--out"])
        .arg(dir)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "report --quick: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_rerun_of_the_report_gives_the_same_bytes_in_every_file() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    quick_report(a.path(), 1);
    quick_report(b.path(), 2);
    let (fa, fb) = (files(a.path()), files(b.path()));
    assert_eq!(
        fa.keys().collect::<Vec<_>>(),
        fb.keys().collect::<Vec<_>>(),
        "the two runs wrote different file sets"
    );
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{name} differs between the two runs");
    }
    // What the page must hold: every figure it shows exists (PNG and SVG), the new map and
    // optimisation figures and their table rows are there, and the quick banner says what it is.
    let html = String::from_utf8(fa["index.html"].clone()).unwrap();
    for stem in [
        "damping",
        "stability_map",
        "optimize_landscape",
        "optimize_waveforms",
        "pole_pitch",
        "fig07_motion_10ms",
        "low_speed_map",
    ] {
        assert!(
            html.contains(&format!("src=\"figures/{stem}.png\"")),
            "{stem} missing"
        );
    }
    for (name, _) in fa.iter().filter(|(n, _)| n.ends_with(".png")) {
        let svg = name.replace(".png", ".svg");
        assert!(fa.contains_key(&svg), "{svg} missing beside {name}");
        let stem = name.trim_start_matches("figures/").trim_end_matches(".png");
        assert!(
            html.contains(&format!("figures/{stem}.png")),
            "{name} not on the page"
        );
    }
    assert!(html.contains("QUICK REPORT"));
    assert!(html.contains("read from the map"));
    assert!(html.contains("least-ripple design"));
    let md = String::from_utf8(fa["README.md"].clone()).unwrap();
    assert!(md.contains("index-screenshot.png") && md.contains("read from the map"));
    // The report's values are listed with where they stand; the numbers beside them are
    // computed (lift/drag at the reference's 80 m/s is not on the quick force grid: it is
    // evaluated there, not typed).
    assert!(md.contains("## The report's values") && md.contains("| about 18 m/s | Section 4.2"));
    assert!(md.contains("35.6 (28.5 at 80 m/s)"), "lift/drag row");
    // The quick page states its own grids, not the full study's.
    assert!(md.contains("--speeds 5:60:5 --method both --check-time-domain 10,25"));
    // The numbers the report prints beside its map and optimisation figures, as the quick run
    // computes them (same code; 2 starts instead of 6, a 9 x 9 landscape).
    let csv = |name: &str| -> Vec<Vec<String>> {
        String::from_utf8(fa[name].clone())
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let num = |s: &str| s.parse::<f64>().unwrap();
    // Critical speeds at the ends of the pole-pitch axis (12.90 and 17.53 m/s in the report's
    // Floquet map): the quick map uses Hill, whose ζ agrees with Floquet to < 1e-7
    // (tests/hill.rs); over a slope |dζ/dv| > 1e-3 per m/s that is < 1e-4 m/s, so 1e-3 m/s.
    let crit = csv("stability_map_critical.csv");
    let at = |pitch: f64| {
        crit.iter()
            .find(|r| num(&r[0]) == pitch && r[1] == "0")
            .map(|r| num(&r[2]))
            .unwrap()
    };
    assert!((at(1.6) - 12.895).abs() < 1e-3, "{}", at(1.6));
    assert!((at(2.4) - 17.529).abs() < 1e-3, "{}", at(2.4));
    // Optimisation (tests/optimize.rs: SCP optimum 0.066739 within 0.3 % of an 81 x 81 grid):
    // the report design's objective and ripple (28.0 % lift, 95.9 % drag peak-to-peak, issue 7)
    // and the optimum's, pinned to 1e-4 relative (the SCP stops at a 1e-3 trust radius).
    let opt = csv("optimization.csv");
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert_eq!(opt[0][0], "report design");
    assert!(rel(num(&opt[0][3]), 0.420305) < 1e-4, "{:?}", opt[0]);
    assert!(rel(num(&opt[0][4]), 0.279909) < 1e-4 && rel(num(&opt[0][5]), 0.958579) < 1e-4);
    assert_eq!(opt[1][0], "SCP optimum");
    assert!(rel(num(&opt[1][3]), 0.066739) < 1e-4, "{:?}", opt[1]);
    assert!((num(&opt[1][1]) - 1.760).abs() < 1e-3 && (num(&opt[1][2]) - 0.548).abs() < 1e-3);
    assert!(rel(num(&opt[1][4]), 0.0386) < 1e-2 && rel(num(&opt[1][5]), 0.1617) < 1e-2);
    // The low-speed map (issue 15): the counts the page prints are those of its table.
    let low = String::from_utf8(fa["low_speed_map.csv"].clone()).unwrap();
    let mut reader = csv::Reader::from_reader(low.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let with_modes = rows.iter().filter(|r| !r[col("zeta")].is_empty()).count();
    let differ = rows
        .iter()
        .filter(|r| &r[col("routes_differ")] == "yes")
        .count();
    let unstable = rows
        .iter()
        .filter(|r| &r[col("outcome")] == "parametric_instability")
        .count();
    assert!(with_modes > 0 && rows.len() == 30, "{} rows", rows.len());
    let printed = format!("{differ} of {with_modes} points differ");
    assert!(md.contains(&printed), "`{printed}` not on the page");
    assert!(md.contains(&format!("{unstable} parametric instability points")));
    for r in rows.iter().filter(|r| &r[col("routes_differ")] == "yes") {
        assert!(
            !r[col("note")].is_empty(),
            "a flagged point without its reason: {r:?}"
        );
    }
    for table in [
        "low_speed_map.csv",
        "stability.csv",
        "stability_map.csv",
        "stability_map_critical.csv",
        "optimization.csv",
    ] {
        let text = String::from_utf8(fa[table].clone()).unwrap();
        assert!(text.lines().count() > 2, "{table} has no rows");
    }
}

#[test]
fn an_out_path_that_is_a_file_exits_2_naming_the_argument() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args(["report", "--quick", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(
        msg.contains("--out") && msg.contains("not a directory"),
        "{msg}"
    );
    assert_eq!(std::fs::read(&file).unwrap(), b"x", "the file was touched");
}

/// The grid of the report's stability map along speed (5-80 m/s, 1 m/s), as `report` builds it.
fn report_map_speeds() -> Vec<f64> {
    (5..=80).map(f64::from).collect()
}

#[test]
fn the_critical_speed_read_from_the_map_agrees_with_the_stability_root() {
    faer::set_global_parallelism(faer::Par::Seq);
    let case = Case::default_case();
    let model = Maglev::from_case(&case);
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    // The `stability` command: Floquet curve over 5:60:1, roots by Brent (13.96 m/s).
    let speeds: Vec<f64> = (5..=60).map(f64::from).collect();
    let curve = stability_curve(&model, &speeds, range, Method::Floquet);
    let root = critical_speeds(&model, &curve, range, Method::Floquet);
    assert_eq!(root.len(), 1, "one crossing over 5-60 m/s: {root:?}");
    assert!((root[0] - 13.96).abs() < 0.005, "{root:?}");

    // The report's map at its report pole pitch row (1.8 m) and two neighbours, by the same
    // route and code as `report` (GridSpec, run_points, grid_zero_crossings).
    let spec = GridSpec::new(
        case.clone(),
        Method::Floquet,
        report_map_speeds(),
        vec![Axis {
            field: "magnets.pole_pitch_m".into(),
            values: vec![1.75, 1.8, 1.85],
        }],
    )
    .unwrap();
    let cases = spec.cases().unwrap();
    let all: Vec<usize> = (0..spec.n_points()).collect();
    let models = build_models(&spec, &cases, &all);
    let rows = run_points(&spec, &cases, &models, &all, |_| Ok::<(), ()>(())).unwrap();
    let zeta = &zeta_grid(&spec, &rows, &[])[1];
    let from_map = grid_zero_crossings(&spec.speeds_m_s, zeta);
    assert_eq!(from_map.len(), 1, "{from_map:?}");

    // Tolerance from the interpolation: the cubic through 4 grid points with step h has the
    // error |ζ⁗| / 4! · max|Π(v − v_i)| ≤ |ζ⁗| (9/16) h⁴ / 24 between the middle nodes; ζ⁗ is
    // estimated from the map's own fourth differences near the crossing (Δ⁴ζ / h⁴), and the
    // speed error is that over the slope |ζ'| there. Doubled for the estimate of ζ⁗.
    let h = 1.0;
    let k = spec
        .speeds_m_s
        .iter()
        .position(|&v| v > from_map[0])
        .unwrap();
    let d4 = (k - 3..=k - 1)
        .map(|i| {
            (zeta[i - 2] - 4.0 * zeta[i - 1] + 6.0 * zeta[i] - 4.0 * zeta[i + 1] + zeta[i + 2])
                .abs()
        })
        .fold(0.0, f64::max);
    let slope = ((zeta[k] - zeta[k - 1]) / h).abs();
    let tolerance = 2.0 * d4 * (9.0 / 16.0) / 24.0 / slope;
    let diff = (from_map[0] - root[0]).abs();
    eprintln!(
        "critical speed: map {:.6} m/s, stability root {:.6} m/s, difference {diff:.2e} m/s, tolerance {tolerance:.2e} m/s",
        from_map[0], root[0]
    );
    // The bound is ~6e-3 m/s for the 1 m/s step (the error observed is ~1.4e-4 m/s); a bound
    // above 1e-2 m/s would mean ζ is not smooth on the grid and the comparison is void.
    assert!(
        tolerance < 1e-2,
        "the interpolation bound {tolerance} m/s is not small: is ζ smooth?"
    );
    assert!(
        diff <= tolerance,
        "map {} vs root {}: {diff} > {tolerance}",
        from_map[0],
        root[0]
    );

    // The map's own root-found critical speed at 1.8 m (critical.csv, the green curve) is the
    // stability root: the same route, brackets and Brent tolerance (1e-6 m/s).
    let critical = critical_speeds_of_map(&spec, &cases, &rows);
    let at = critical
        .iter()
        .find(|c| c.values[0] == 1.8)
        .expect("a critical speed at 1.8 m");
    assert!(
        (at.speed_m_s - root[0]).abs() < 2e-6,
        "{} vs {}",
        at.speed_m_s,
        root[0]
    );
    // The critical speed rises with the pole pitch (ARCHITECTURE: 12.4 → 17.5 m/s over
    // 1.5-2.4 m), so the neighbours bracket it.
    let row = |i: usize| grid_zero_crossings(&spec.speeds_m_s, &zeta_grid(&spec, &rows, &[])[i]);
    assert!(row(0)[0] < from_map[0] && from_map[0] < row(2)[0]);
}

/// Issue 21 item 6: the report is one all-or-nothing batch. A folder named like one of its
/// last files (`figures/stability_map.png`) makes the final rename fail: the command exits 1,
/// and no file of the report appears under its final name (only the obstacle is left).
#[test]
fn a_late_write_failure_leaves_no_partial_report() {
    let dir = tempfile::tempdir().unwrap();
    let obstacle = dir.path().join("figures").join("stability_map.png");
    std::fs::create_dir_all(obstacle.join("in-the-way")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args(["report", "--quick", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let left = files(dir.path());
    let names: Vec<&String> = left.keys().collect();
    assert!(
        names
            .iter()
            .all(|n| n.contains("in-the-way") || n.ends_with(".lock")),
        "partial report left: {names:?}"
    );
}
