//! Design optimisation (DESIGN §6) and the added damping for a ζ target.
//!
//! Reference numbers are this model's own (spectral steady state, Hill route), recorded when the
//! tests were written; the physical claims they check are the report's (Section 5: "a proper
//! selection of the ratio of pole pitch to coil pitch seems to be very important in reducing
//! force oscillations"; Figures 8 and 13: 0.4 m coils reduce the harmonics substantially).

use maglev_damping::case::{Case, COIL_04_CASE_TOML};
use maglev_damping::figures::optimize::{landscape_figure, waveform_figure, Landscape};
use maglev_damping::model::Maglev;
use maglev_damping::optimize::evaluate::harmonic_coefficients;
use maglev_damping::optimize::subproblem::{solve_step, Linearisation};
use maglev_damping::optimize::{
    grid_search, optimize, smallest_added_damping, DampingStatus, DesignField, Problem, Settings,
};
use maglev_damping::stability::curve::{stability_curve, Method};
use maglev_damping::steady::{equilibrium_gap, steady_spectral, Ripple};
use std::process::Command;

/// Relative agreement asked of the optimiser against the dense grid (the brief: 1 %).
const OBJECTIVE_AGREEMENT: f64 = 0.01;

fn sequential() {
    faer::set_global_parallelism(faer::Par::Seq);
}

fn field(name: &str, lo: f64, hi: f64) -> DesignField {
    DesignField {
        name: name.into(),
        lo,
        hi,
    }
}

/// The report's case at 10 m/s over pole pitch and coil length, at the case's equilibrium gap.
fn report_problem() -> Problem {
    let case = Case::default_case();
    let eq = equilibrium_gap(&Maglev::from_case(&case), 10.0, 0.05, 0.5);
    let fields = vec![
        field("magnets.pole_pitch_m", 1.5, 2.4),
        field("guideway.coil_length_m", 0.3, 0.6),
    ];
    Problem::new(
        &case,
        fields,
        vec![10.0],
        eq.gap().expect("equilibrium at 10 m/s"),
    )
    .unwrap()
}

#[test]
fn harmonic_coefficients_have_the_ripple_amplitudes() {
    // Identity: |c_h| is the amplitude Ripple reports (both are the DFT of the same samples).
    let s: Vec<f64> = (0..64)
        .map(|k| {
            let t = k as f64 / 64.0 * std::f64::consts::TAU;
            5.0 + 0.7 * (t + 0.3).cos() + 0.2 * (3.0 * t).sin()
        })
        .collect();
    let r = Ripple::of(&s, 4);
    for (c, a) in harmonic_coefficients(&s, 4).iter().zip(&r.harmonics) {
        assert!((c.0.hypot(c.1) - a).abs() < 1e-14, "{c:?} vs {a}");
    }
    assert!(
        (r.harmonics[0] - 0.7 / 5.0).abs() < 1e-14 && (r.harmonics[2] - 0.2 / 5.0).abs() < 1e-14
    );
}

#[test]
fn socp_step_solves_a_known_model() {
    // max ‖r + d‖ with r = (0.3, -0.4): within radius 1 the step -r reaches zero; within radius
    // 0.1 the ∞-ball corner (-0.1, 0.1) is best. One constraint c = -0.05 + d₀ ≥ 0 is met by
    // d₀ = 0.05 when the penalty is large, and d₁ = 0.4 then minimises ‖(0.35, d₁ - 0.4)‖.
    // Tolerance: Clarabel's default gap 1e-8 fixes the optimal value to 1e-8, so a minimiser
    // where the cone is smooth (d₁ here) only to ~sqrt(1e-8 · 0.35) ≈ 6e-5; the corner
    // solutions (held by active linear rows) to 1e-6.
    let lin = Linearisation {
        residuals: vec![vec![0.3, -0.4]],
        jacobians: vec![vec![vec![1.0, 0.0], vec![0.0, 1.0]]],
        constraints: vec![],
        gradients: vec![],
    };
    let u = [0.5, 0.5];
    let s = solve_step(&lin, &[], &u, 1.0, 10.0);
    assert_eq!(s.status, "Solved");
    assert!(lin.model_merit(&s.d, 10.0) < 1e-7, "{:?}", s.d);
    let s = solve_step(&lin, &[], &u, 0.1, 10.0);
    assert!(
        (s.d[0] + 0.1).abs() < 1e-6 && (s.d[1] - 0.1).abs() < 1e-6,
        "{:?}",
        s.d
    );
    let lin = Linearisation {
        constraints: vec![-0.05],
        gradients: vec![vec![1.0, 0.0]],
        ..lin
    };
    let s = solve_step(&lin, &[], &u, 1.0, 10.0);
    assert!(
        (s.d[0] - 0.05).abs() < 1e-6 && (s.d[1] - 0.4).abs() < 1e-4,
        "{:?}",
        s.d
    );
}

#[test]
fn scp_finds_the_dense_grid_optimum_with_ten_times_fewer_evaluations() {
    sequential();
    let p = report_problem();
    let settings = Settings::default();
    let r = optimize(&p, &settings).unwrap();
    let best = r.best.clone().expect("a result");
    // 81 x 81 designs (spacing 1.25 % of each range). The basins are narrow: the best point of a
    // 51 x 51 grid lies in a neighbouring basin whose minimum is 1.8 % above the optimum, a
    // 71 x 71 grid comes within 0.9 %, 81 x 81 within 0.3 %, 101 x 101 within 0.1 %.
    let n = 81;
    let grid = grid_search(&p, 0, Some((1, n)), n, &p.base_design());
    let g = grid.best.clone().expect("a feasible grid point");
    eprintln!(
        "SCP: {:?} f = {:.6} ({} steady states, {} subproblems); grid: {:?} f = {:.6} ({} steady states)",
        best.x, best.objective, r.steady_states, r.subproblems, g.x, g.objective, grid.steady_states
    );
    assert!(r.feasible && best.violation() <= settings.feasibility_tolerance);
    assert!(r.all_subproblems_solved, "a subproblem was not solved");
    assert!(r
        .runs
        .iter()
        .flat_map(|run| &run.history)
        .all(|i| i.step.status == "Solved"));
    assert!(
        best.objective <= g.objective * (1.0 + OBJECTIVE_AGREEMENT),
        "SCP {} vs grid {}",
        best.objective,
        g.objective
    );
    // No grid point is better than the optimum found (the grid cannot beat a local minimum
    // of its own basin), up to the SCP's stopping tolerance.
    assert!(best.objective <= g.objective * (1.0 + 1e-6));
    assert!((best.objective - g.objective).abs() <= OBJECTIVE_AGREEMENT * g.objective);
    assert!(
        grid.steady_states >= 10 * r.steady_states,
        "{} vs {}",
        grid.steady_states,
        r.steady_states
    );

    let dir = tempfile::tempdir().unwrap();
    let fig = landscape_figure(&p, &grid, &r.runs, Some(&best.x), "ripple landscape");
    assert!(matches!(fig, Landscape::Map(_)));
    for f in fig.write(&dir.path().join("landscape")).unwrap() {
        assert!(std::fs::metadata(&f).unwrap().len() > 1000, "{f:?}");
    }
}

#[test]
fn coils_of_0_4_m_halve_the_ripple_of_0_5_m_coils_at_10_m_s() {
    sequential();
    // Report Figures 8 vs 13 at 10 m/s, each at its own equilibrium gap, pole pitch 1.8 m:
    // this model gives lift ripple peak-to-peak 28.0 % (0.5 m coils, pitch 0.6 m) and 14.5 %
    // (0.4 m coils, pitch 0.5 m). Tolerance: 0.5 % points, far above the steady state's 1e-8.
    let coil_05 = Case::default_case();
    let coil_04 = Case::from_toml_str(COIL_04_CASE_TOML, "coil 0.4").unwrap();
    let state = |case: &Case| {
        let model = Maglev::from_case(case);
        let gap = equilibrium_gap(&model, 10.0, 0.05, 0.5).gap().unwrap();
        steady_spectral(&model, 10.0, gap)
    };
    let (a, b) = (state(&coil_05), state(&coil_04));
    let (pa, pb) = (
        a.lift_ripple.peak_to_peak_over_mean,
        b.lift_ripple.peak_to_peak_over_mean,
    );
    eprintln!("lift p-p: 0.5 m coils {pa:.4}, 0.4 m coils {pb:.4}; drag p-p {:.4} -> {:.4}; h1 lift {:.4} -> {:.4}",
        a.drag_ripple.peak_to_peak_over_mean, b.drag_ripple.peak_to_peak_over_mean, a.lift_ripple.harmonics[0], b.lift_ripple.harmonics[0]);
    assert!(
        (pa - 0.280).abs() < 0.005 && (pb - 0.145).abs() < 0.005,
        "{pa} {pb}"
    );
    assert!(b.drag_ripple.peak_to_peak_over_mean < 0.5 * a.drag_ripple.peak_to_peak_over_mean);
    assert!(b.lift_ripple.harmonics[0] < 0.5 * a.lift_ripple.harmonics[0]);

    // The same along the one-field landscape (coil length, spacing 0.1 m, design gap 0.15 m).
    let p = Problem::new(
        &coil_05,
        vec![field("guideway.coil_length_m", 0.3, 0.6)],
        vec![10.0],
        0.15,
    )
    .unwrap();
    let grid = grid_search(&p, 0, None, 31, &p.base_design());
    let at = |l: f64| grid.objective[0][grid.x.iter().position(|x| (x - l).abs() < 1e-9).unwrap()];
    eprintln!(
        "objective (RSS h1-4 of lift and drag) at 0.15 m: 0.5 m coils {:.4}, 0.4 m coils {:.4}",
        at(0.5),
        at(0.4)
    );
    assert!(at(0.4) < 0.5 * at(0.5));

    let dir = tempfile::tempdir().unwrap();
    let fig = waveform_figure(
        "10 m/s",
        &[("0.5 m coils".into(), &a), ("0.4 m coils".into(), &b)],
    );
    let line = landscape_figure(&p, &grid, &[], None, "ripple against coil length");
    let mut files = fig.write(&dir.path().join("waveforms")).unwrap();
    files.extend(line.write(&dir.path().join("landscape")).unwrap());
    for f in files {
        assert!(std::fs::metadata(&f).unwrap().len() > 1000, "{f:?}");
    }
}

#[test]
fn added_damping_meets_the_target_and_five_percent_less_does_not() {
    sequential();
    let case = Case::default_case();
    let model = Maglev::from_case(&case);
    let speeds: Vec<f64> = (1..=12).map(|k| 5.0 * k as f64).collect();
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let target = 0.02;
    let d = smallest_added_damping(&model, &speeds, range, target, 1e-3);
    eprintln!("added damping for zeta >= {target} over 5-60 m/s: {:.1} N s/m, binding at {:?} m/s, {} checks", d.damping_n_s_m, d.binding_speed_m_s, d.checks);
    assert_eq!(d.status, DampingStatus::Found);
    // Independent check through the case field and the stability curve (Hill route).
    let min_zeta = |c: f64| {
        let m = Maglev::from_case(&case.with_field("vehicle.added_damping_n_s_m", c).unwrap());
        stability_curve(&m, &speeds, range, Method::Hill)
            .iter()
            .map(|p| p.least_damped().expect("modes").zeta)
            .fold(f64::INFINITY, f64::min)
    };
    let (with, less) = (min_zeta(d.damping_n_s_m), min_zeta(0.95 * d.damping_n_s_m));
    eprintln!("least-damped zeta with it {with:.5}, with 5 % less {less:.5}");
    assert!(with >= target, "{with}");
    assert!(less < target, "{less}");
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
}

#[test]
fn optimize_command_writes_results_and_rejects_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args([
            "optimize",
            "--vary",
            "magnets.pole_pitch_m=1.6:2.2",
            "--speeds",
            "10",
            "--gap",
            "0.15",
            "--starts",
            "2",
            "--landscape",
            "5",
        ])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "optimize.json",
        "history.csv",
        "landscape.svg",
        "landscape.png",
        "waveforms.svg",
        "waveforms.png",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("optimize.json")).unwrap())
            .unwrap();
    assert_eq!(
        json["result"]["all_subproblems_solved"],
        serde_json::Value::Bool(true)
    );
    for (args, message) in [
        (vec!["--vary", "magnets.pole_pitch_m=2:1"], "bounds"),
        (vec!["--vary", "magnets.colour=1:2"], "not a field"),
        (vec!["--vary", "magnets.count=1:3"], "floating-point"),
        (vec!["--vary", "magnets.pole_pitch_m"], "FIELD=LO:HI"),
    ] {
        let out = bin()
            .arg("optimize")
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("bad"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(!dir.path().join("bad").exists(), "bad input wrote output");
    }
}

#[test]
fn stability_command_reports_the_added_damping() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args([
            "stability",
            "--speeds",
            "10,30",
            "--method",
            "hill",
            "--target-zeta",
            "0.05",
        ])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("added damping for ζ >= 0.05"), "{err}");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("added_damping.json")).unwrap(),
    )
    .unwrap();
    assert!(json["damping_n_s_m"].as_f64().unwrap() > 0.0);
    let out = bin()
        .args(["stability", "--target-zeta", "1.5"])
        .arg("--out")
        .arg(dir.path().join("bad"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// The scmaglev-like coil network (cross-connected figure-eights) as a design problem: the pole
/// pitch over 1.2-1.6 m at 139 m/s and a height of 0.27 m (the equilibrium is 0.2736 m). The
/// evaluation is the network's own steady state (bit for bit), and SCP reaches the optimum of
/// a dense grid (within [`OBJECTIVE_AGREEMENT`], as on the flat guideway). At the shipped pole
/// pitch of 1.35 m = 3 unit pitches the eight magnets' unit-passing ripples add in phase, so
/// the optimum is away from it and its ripple is less than a tenth of it (measured: 1.4656 m,
/// RSS ripple 0.054 against 1.225 at 1.35 m; the 41-point grid's best 0.071 at 1.47 m).
#[test]
fn scp_optimises_the_pole_pitch_on_a_coil_network() {
    use maglev_damping::geometry::Pose;
    use maglev_damping::network::from_case::network_model;
    use maglev_damping::network::steady::network_steady;
    use maglev_damping::optimize::evaluate::{residual, Evaluator};
    use maglev_damping::stability::curve::{network_stability_point_by, Method};
    sequential();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/scmaglev-like.toml");
    let case = Case::from_toml_str(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let (speed, z) = (139.0, 0.27);
    let fields = vec![field("magnets.pole_pitch_m", 1.2, 1.6)];
    let p = Problem::new(&case, fields, vec![speed], z).unwrap();

    let start = Evaluator::new(&p)
        .evaluate(&p.to_unit(&p.base_design()))
        .unwrap();
    let net = network_model(&case).unwrap().unwrap();
    let pose = Pose {
        q: [0.0, 0.0, z, 0.0, 0.0, 0.0],
    };
    let s = network_steady(&net, speed, &pose).state;
    assert_eq!(start.residuals[0], residual(&s, p.harmonics));
    assert_eq!(start.metrics[0].mean_lift_n, s.mean_lift());
    // The damping floor's ζ is the network's Hill point at its equilibrium height.
    let with_floor = p.clone().with_zeta_min(Some(0.01)).unwrap();
    let floored = Evaluator::new(&with_floor)
        .evaluate(&p.to_unit(&p.base_design()))
        .unwrap();
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let model = Maglev::from_case(&case);
    let point = network_stability_point_by(&model, &net, speed, range, Method::Hill);
    let zeta = point.least_damped().unwrap().zeta;
    assert_eq!(floored.metrics[0].zeta, Some(zeta));
    assert_eq!(floored.constraints[1], (zeta - 0.01) / 0.01);

    let settings = Settings {
        starts: 3,
        ..Settings::default()
    };
    let r = optimize(&p, &settings).unwrap();
    let best = r.best.clone().expect("a result");
    let grid = grid_search(&p, 0, None, 41, &p.base_design());
    let g = grid.best.clone().expect("a feasible grid point");
    eprintln!(
        "network SCP: {:?} f = {:.6} ({} steady states); grid: {:?} f = {:.6}; start f = {:.6}",
        best.x, best.objective, r.steady_states, g.x, g.objective, start.objective
    );
    assert!(r.feasible && r.all_subproblems_solved);
    // The path of the landscape figure: from the start's objective to the end's, each design
    // once (a rejected step repeats the design its subproblem was built at).
    let run = &r.runs[0];
    let steps = run.path_objectives();
    let first = run.start.as_ref().unwrap();
    assert_eq!(steps[0], (first.x.clone(), first.objective));
    let end = run.end.as_ref().unwrap();
    assert_eq!(steps.last(), Some(&(end.x.clone(), end.objective)));
    assert!(steps.windows(2).all(|w| w[0].0 != w[1].0), "{steps:?}");
    assert!(
        best.objective <= g.objective * (1.0 + OBJECTIVE_AGREEMENT),
        "SCP {} vs grid {}",
        best.objective,
        g.objective
    );
    assert!(best.objective < 0.1 * start.objective);
    assert!((best.x[0] - 1.35).abs() > 0.02, "{:?}", best.x);

    // The command on the network case: its equilibrium height as the default design height,
    // the same files as on a flat guideway.
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["optimize", path, "--vary", "magnets.pole_pitch_m=1.2:1.6"])
        .args([
            "--speeds",
            "139",
            "--starts",
            "1",
            "--landscape",
            "0",
            "--json",
        ])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let gap = json["result"]["problem"]["gap"].as_f64().unwrap();
    assert!((gap - 0.2736).abs() < 1e-3, "design height {gap}");
    for f in [
        "optimize.json",
        "history.csv",
        "waveforms.svg",
        "waveforms.png",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    // A damping floor on a network with a free surge (no Floquet route there yet): exit 2
    // naming the field, nothing written.
    let surge = dir.path().join("surge.toml");
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(
        &surge,
        text + "\n[propulsion]\nmodel = \"constant_thrust\"\n",
    )
    .unwrap();
    let bad = dir.path().join("bad");
    let out = bin()
        .arg("optimize")
        .arg(&surge)
        .args(["--vary", "magnets.pole_pitch_m=1.3:1.4", "--speeds", "139"])
        .args(["--zeta-min", "0.01", "--out"])
        .arg(&bad)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("propulsion.model") && err.contains("[network]"),
        "{err}"
    );
    assert!(!err.contains("panicked") && !bad.exists());
}
