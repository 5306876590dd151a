//! The time-domain simulator (report Section 4.2): energy balance, the closed-form fixed-gap
//! case against the spectral steady state, the report's four runs, convergence in the window
//! tolerance, independence of the start, and the `simulate` command line.
//!
//! Runs print their numbers (`cargo test --release --test timedomain -- --nocapture`).

use maglev_damping::case::{Case, COIL_04_CASE_TOML, ONE_SCM_CASE_TOML};
use maglev_damping::model::Maglev;
use maglev_damping::steady::{equilibrium_gap, steady_spectral, Equilibrium};
use maglev_damping::timedomain::{
    damping_estimate, simulate, time_domain_zeta, DampingEstimate, Run, SimSpec, Start,
};
use std::path::Path;
use std::process::Command;

fn case(text: &str) -> Maglev {
    Maglev::from_case(&Case::from_toml_str(text, "test case").unwrap())
}

fn two_scm() -> Maglev {
    Maglev::from_case(&Case::default_case())
}

/// A run of `distance` metres, printing wall time and work.
fn run(
    model: &Maglev,
    speed: f64,
    gap: f64,
    distance: f64,
    edit: impl FnOnce(&mut SimSpec),
) -> Run {
    let mut spec = SimSpec::new(model, speed, gap, distance / speed);
    edit(&mut spec);
    let clock = std::time::Instant::now();
    let r = simulate(model, &spec, &mut |_, _| {}).unwrap();
    println!(
        "  run {speed} m/s from {gap} m, {distance} m, {:?}, hold {}, rtol {:e}: {:.2} s wall, {} coils, {} steps, energy residual {:.3e}, carried out {:.1e}",
        spec.start,
        spec.hold_periods,
        spec.rtol,
        clock.elapsed().as_secs_f64(),
        r.window.n,
        r.stats.steps,
        r.energy.relative_residual(),
        r.energy.carried_out_fraction()
    );
    r
}

fn estimate(model: &Maglev, r: &Run) -> DampingEstimate {
    let e = damping_estimate(model, r).expect("an oscillation to fit");
    println!(
        "  zeta {:.5} ({:.5} / {:.5} by halves, {:.5} from v_z), {:.4} Hz, z_eq {:.5} m, amplitude {:.4} m, rms/amplitude {:.1e}, max |v_z| {:.4} m/s",
        e.zeta,
        e.zeta_first_half,
        e.zeta_second_half,
        e.zeta_vertical_speed,
        e.frequency_hz,
        e.equilibrium_gap,
        e.gap_fit.amplitude,
        e.relative_rms,
        r.max_vertical_speed()
    );
    e
}

#[test]
fn energy_balance_closes_over_report_runs_and_improves_with_tolerance() {
    // Brief: |residual| < 1e-6 of the dissipated energy over the report's runs. Measured at the
    // default rtol 1e-10: ~2e-11 (10 m/s) and ~1.5e-11 (25 m/s); at rtol 1e-7 ~1e-8.
    const ENERGY_TOL: f64 = 1e-6;
    let model = two_scm();
    let tight = run(&model, 10.0, 0.16, 58.0, |_| {});
    let loose = run(&model, 10.0, 0.16, 58.0, |s| s.rtol = 1e-7);
    let fast = run(&model, 25.0, 0.20, 120.0, |_| {});
    for r in [&tight, &loose, &fast] {
        assert!(
            r.energy.relative_residual().abs() < ENERGY_TOL,
            "{:?}",
            r.energy
        );
        // Sign checks of the conventions: propulsion work and losses positive.
        assert!(r.energy.propulsion_work > 0.0 && r.energy.resistive_loss > 0.0);
        // The window keeps coils until the energy they carry out is negligible.
        assert!(r.energy.carried_out_fraction() < 1e-9);
    }
    // Integration error dominates the residual: a 1000x tighter tolerance reduces it by > 10x
    // (measured ~500x).
    assert!(tight.energy.relative_residual().abs() * 10.0 < loose.energy.relative_residual().abs());
}

#[test]
fn fixed_gap_reproduces_the_spectral_steady_state() {
    // z locked, constant speed: the periodic state must be `steady_spectral`'s. The two routes
    // share only the flux kernel and the window tolerance 1e-9 (relative force size); measured
    // agreement ~2e-10 (lift) and ~1.5e-9 (drag), the brief asks 1e-8.
    const STEADY_TOL: f64 = 1e-8;
    let mut model = two_scm();
    model.vehicle.free_dofs.clear();
    let s_per = model.samples_per_period;
    // Steady start (5 periods), and the literal zero-current start at 25 m/s after its transient
    // has decayed (2.5 s = 25 slowest time constants: e^-25 ~ 1e-11).
    for (speed, start, distance) in [
        (10.0, Start::Steady, 3.0),
        (25.0, Start::ZeroCurrents, 62.5),
    ] {
        let r = run(&model, speed, 0.15, distance, |s| {
            s.start = start;
            s.samples_per_period = s_per;
        });
        let steady = steady_spectral(&model, speed, 0.15);
        let last = &r.samples[r.samples.len() - 1 - s_per..r.samples.len() - 1];
        assert!(
            (last[0].t / r.period - r.spec.periods as f64 + 1.0).abs() < 1e-9,
            "last period starts at a multiple of T"
        );
        let err = |f: fn(&maglev_damping::timedomain::Sample) -> f64, want: &[f64], scale: f64| {
            last.iter()
                .zip(want)
                .map(|(s, w)| (f(s) - w).abs())
                .fold(0.0, f64::max)
                / scale
        };
        let lift_err = err(|s| s.lift, &steady.lift, steady.mean_lift());
        let drag_err = err(|s| s.drag, &steady.drag, steady.mean_drag());
        let mean = |f: fn(&maglev_damping::timedomain::Sample) -> f64| {
            last.iter().map(f).sum::<f64>() / s_per as f64
        };
        let mean_lift_err = (mean(|s| s.lift) / steady.mean_lift() - 1.0).abs();
        let mean_drag_err = (mean(|s| s.drag) / steady.mean_drag() - 1.0).abs();
        println!("  {speed} m/s {start:?}: waveform error lift {lift_err:.2e}, drag {drag_err:.2e}; means {mean_lift_err:.2e}, {mean_drag_err:.2e}");
        for e in [lift_err, drag_err, mean_lift_err, mean_drag_err] {
            assert!(e < STEADY_TOL, "{e}");
        }
        // Mean drag power = mean resistive power of the steady state (closes the sign of drag).
        let p_r = mean(|s| s.resistive_power);
        assert!(
            (p_r / steady.resistive_power - 1.0).abs() < 1e-6,
            "{p_r} {}",
            steady.resistive_power
        );
    }
    // The steady start is a fixed point of period map + shift: the currents of the coils that
    // carry force (|ξ| <= x_edge) come back, to CURRENT_TOL of the peak current. Not 1e-8: a coil
    // enters ahead with zero current instead of its steady |i| ~ 3e-6 peak (|Ψ| < 3e-5 max Ψ
    // there), which changes the currents near the front edge by ~3e-8 of the peak (measured);
    // their force is below 1e-10 (above). Coils far behind drift by ~1e-5 of the peak: the
    // window truncation removes their rear neighbours; they exert no force.
    const CURRENT_TOL: f64 = 1e-7;
    let r = run(&model, 10.0, 0.15, 3.0, |_| {});
    let start = run(&model, 10.0, 0.15, 0.6, |_| {});
    let peak = r.final_currents.iter().fold(0.0_f64, |m, i| m.max(i.abs()));
    let w = &r.window;
    let mut worst = 0.0_f64;
    for k in 0..w.n {
        let xi = (w.j_rear + k as i64) as f64 * model.guideway.pitch;
        let (a, b) = (r.final_currents[k], start.final_currents[k]);
        if xi.abs() <= w.x_edge {
            worst = worst.max((a - b).abs() / peak);
            assert!((a - b).abs() < CURRENT_TOL * peak, "coil {k}: {a} {b}");
        }
    }
    println!(
        "  currents after 5 vs 1 periods, |xi| <= x_edge: max difference {worst:.2e} of the peak"
    );
}

/// Equilibrium gap and quasi-static heave frequency sqrt(k/m)/2π at `speed`.
fn quasi_static(model: &Maglev, speed: f64) -> (f64, f64) {
    match equilibrium_gap(model, speed, 0.05, 0.5) {
        Equilibrium::Found { gap, stiffness } => (
            gap,
            (stiffness / model.vehicle.mass).sqrt() / (2.0 * std::f64::consts::PI),
        ),
        other => panic!("no equilibrium: {other:?}"),
    }
}

#[test]
fn the_reports_runs_show_its_qualitative_facts() {
    // Named tolerances: the period-averaged gap oscillates about the static equilibrium up to
    // the asymmetry of the nonlinear lift (amplitudes 0.7-3.5 cm here: measured offsets 0.05-1.8
    // mm), so GAP_TOL = 3 mm; the heave frequency sits below sqrt(k/m) by the dynamic stiffness
    // loss (measured 0.1-2.1 %), FREQ_TOL = 5 %. Fit residual RMS below 5 % of the amplitude.
    const GAP_TOL: f64 = 3e-3;
    const FREQ_TOL: f64 = 0.05;
    const RMS_TOL: f64 = 0.05;
    let runs: [(&str, Maglev, f64, f64, f64); 4] = [
        (
            "two SCMs, 10 m/s (report: 0.15 m, 1.72 Hz, zeta 0.043)",
            two_scm(),
            10.0,
            0.16,
            58.0,
        ),
        (
            "two SCMs, 25 m/s (report: growing, zeta -0.0015)",
            two_scm(),
            25.0,
            0.20,
            120.0,
        ),
        (
            "one SCM, 25 m/s (report: decays)",
            case(ONE_SCM_CASE_TOML),
            25.0,
            0.20,
            120.0,
        ),
        (
            "0.4 m coils, 10 m/s (report: zeta 0.036)",
            case(COIL_04_CASE_TOML),
            10.0,
            0.16,
            58.0,
        ),
    ];
    let mut zetas = Vec::new();
    for (name, model, speed, gap, distance) in &runs {
        println!("{name}");
        let r = run(model, *speed, *gap, *distance, |_| {});
        let e = estimate(model, &r);
        let (z_eq, f_qs) = quasi_static(model, *speed);
        println!("  static equilibrium {z_eq:.5} m, sqrt(k/m)/2pi {f_qs:.4} Hz");
        assert!(
            (e.equilibrium_gap - z_eq).abs() < GAP_TOL,
            "{name}: {} vs {z_eq}",
            e.equilibrium_gap
        );
        assert!(
            (e.frequency_hz / f_qs - 1.0).abs() < FREQ_TOL,
            "{name}: {} vs {f_qs}",
            e.frequency_hz
        );
        assert!(e.relative_rms < RMS_TOL, "{name}: {}", e.relative_rms);
        // The gap and vertical-speed fits see the same exponent (within 10 % of zeta here).
        assert!(
            (e.zeta_vertical_speed - e.zeta).abs() < 0.1 * e.zeta.abs(),
            "{name}"
        );
        zetas.push(e.zeta);
        if *speed == 10.0 && name.starts_with("two") {
            assert!(
                r.max_vertical_speed() < 0.1,
                "report: max vertical speed below 0.1 m/s"
            );
            let last = r.means.last().unwrap().q[2];
            assert!(
                (last - 0.15).abs() < 5e-3,
                "report: approaches 0.15 m, got {last}"
            );
        }
    }
    assert!(zetas[0] > 0.0 && zetas[0] < 0.1, "10 m/s decays");
    assert!(zetas[1] < 0.0 && zetas[1] > -0.05, "25 m/s grows slowly");
    assert!(zetas[2] > 0.0, "one SCM decays at 25 m/s");
    assert!(
        zetas[3] > 0.0 && zetas[3] < 0.1,
        "0.4 m coils decay at 10 m/s"
    );
}

#[test]
fn zeta_converges_in_the_window_tolerance() {
    // The window edge moves from x_edge(1e-7) to x_edge(1e-11) (40 to 82 coils); zeta changes
    // by < 1e-6 (measured < 1e-7), far below the fit's own spread between halves (~4e-4).
    const WINDOW_ZETA_TOL: f64 = 1e-6;
    let mut zetas = Vec::new();
    for tol in [1e-7, 1e-9, 1e-11] {
        let mut model = two_scm();
        model.tolerance = tol;
        println!("window tolerance {tol:e}");
        let r = run(&model, 10.0, 0.16, 58.0, |_| {});
        zetas.push(estimate(&model, &r).zeta);
    }
    assert!((zetas[0] - zetas[2]).abs() < WINDOW_ZETA_TOL, "{zetas:?}");
    assert!((zetas[1] - zetas[2]).abs() < WINDOW_ZETA_TOL, "{zetas:?}");
}

#[test]
fn zeta_does_not_depend_on_the_start() {
    let model = two_scm();
    println!("steady start");
    let steady = estimate(&model, &run(&model, 10.0, 0.16, 58.0, |_| {}));
    // Zero currents with the gap held for 14 periods (0.84 s = 8 slowest time constants): the
    // currents reach the steady state to e^-8 before release; same zeta to 2e-3 relative
    // (measured 7e-4).
    println!("zero-current start, gap held 0.84 s");
    let held = run(&model, 10.0, 0.16, 58.0, |s| {
        s.start = Start::ZeroCurrents;
        s.hold_periods = 14;
    });
    let held = estimate(&model, &held);
    assert!(
        (held.zeta / steady.zeta - 1.0).abs() < 2e-3,
        "{} {}",
        held.zeta,
        steady.zeta
    );
    // The report's literal start: zero lift at t = 0, the vehicle falls to ~0.11 m and then
    // oscillates with ~4 cm amplitude instead of ~0.7 cm. zeta differs only through this
    // amplitude (the oscillation is mildly nonlinear): steady starts with ~4 cm amplitude
    // (from 0.11 m and 0.195 m) bracket it. Measured: 0.0308 vs 0.0290 / 0.0307, and 0.0295 at
    // small amplitude (5 % apart at most).
    println!("zero-current start (report's literal start)");
    let literal = estimate(
        &model,
        &run(&model, 10.0, 0.16, 58.0, |s| s.start = Start::ZeroCurrents),
    );
    println!("steady starts with the literal start's amplitude, from below and above");
    let below = estimate(&model, &run(&model, 10.0, 0.11, 58.0, |_| {}));
    let above = estimate(&model, &run(&model, 10.0, 0.195, 58.0, |_| {}));
    let (lo, hi) = (below.zeta.min(above.zeta), below.zeta.max(above.zeta));
    assert!(
        literal.zeta > lo - 0.01 * lo && literal.zeta < hi + 0.01 * hi,
        "{} not in [{lo}, {hi}]",
        literal.zeta
    );
    assert!((literal.zeta / steady.zeta - 1.0).abs() < 0.05);
}

#[test]
fn time_domain_zeta_for_the_stability_overlay() {
    // 5 mm above the equilibrium, 3 s: small amplitude, close to the 0.7 cm-amplitude value
    // 0.0295 of the report run (and to the linearised value, ~0.0293).
    let model = two_scm();
    let e = time_domain_zeta(&model, 10.0, 0.005, 3.0).unwrap().unwrap();
    println!(
        "time_domain_zeta(10 m/s, +5 mm, 3 s): zeta {:.5}, {:.4} Hz",
        e.zeta, e.frequency_hz
    );
    assert!((e.zeta - 0.0295).abs() < 0.002, "{}", e.zeta);
    // Below the lift-off speed there is no equilibrium: an error naming it, not a panic.
    assert!(time_domain_zeta(&model, 0.5, 0.005, 1.0).is_err());
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
}

#[test]
fn simulate_command_writes_its_files_and_rejects_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let o = bin()
        .args([
            "simulate",
            "--speed",
            "10",
            "--initial-gap",
            "0.16",
            "--duration",
            "1.2",
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "timeseries.csv",
        "summary.json",
        "motion.svg",
        "motion.png",
        "forces.svg",
        "forces.png",
        "power.svg",
        "power.png",
        "waveforms.svg",
        "waveforms.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(summary["zeta"].as_f64().unwrap() > 0.0);
    assert!(summary["energy_residual"].as_f64().unwrap().abs() < 1e-6);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(csv.starts_with("time_s,x_m,gap_m,vertical_speed_m_s,lift_n,drag_n"));
    assert_eq!(
        csv.lines().count(),
        1 + 20 * 32 + 1,
        "header + 32 samples x 20 periods + final"
    );

    let bad: [(&[&str], &str); 7] = [
        (
            &["--speed", "0", "--initial-gap", "0.16", "--duration", "1"],
            "--speed",
        ),
        (
            &["--speed", "10", "--initial-gap", "0.01", "--duration", "1"],
            "--initial-gap",
        ),
        (
            &[
                "--speed",
                "10",
                "--initial-gap",
                "0.16",
                "--duration",
                "NaN",
            ],
            "--duration",
        ),
        (
            &["--speed", "10", "--initial-gap", "0.16", "--distance", "0"],
            "--distance",
        ),
        (
            &[
                "--speed",
                "10",
                "--initial-gap",
                "0.16",
                "--duration",
                "1",
                "--hold",
                "2",
            ],
            "--hold",
        ),
        (
            &[
                "--speed",
                "10",
                "--initial-gap",
                "0.16",
                "--duration",
                "1",
                "--start",
                "cold",
            ],
            "--start",
        ),
        (&["--speed", "10", "--initial-gap", "0.16"], "--duration"),
    ];
    for (args, name) in bad {
        let target = dir.path().join("bad");
        let o = bin()
            .arg("simulate")
            .args(args)
            .arg("--out")
            .arg(&target)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(name),
            "{args:?}: `{stderr}` should name {name}"
        );
        assert!(!Path::new(&target).exists(), "{args:?}: output written");
    }
}
