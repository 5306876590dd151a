//! Free surge (issue 16, report Eq. 14): constant thrust and a PI speed loop against the held
//! speed, Floquet against Hill, the surge exponent against the mean drag curve, the time
//! domain against Floquet, and the energy balance with each propulsion model.
//!
//! The vehicle is the report's two-SCM case (Table 1, 6000 kg); only `[propulsion]` changes.

use maglev_damping::case::Case;
use maglev_damping::geometry::Dof;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{stability_point, Method, Outcome, StabilityPoint};
use maglev_damping::stability::floquet::{floquet_modes, MONODROMY_TOL};
use maglev_damping::stability::linear::LinearModel;
use maglev_damping::stability::modes::Mode;
use maglev_damping::steady::{equilibrium_gap, steady_spectral};
use maglev_damping::timedomain::{reference_operating_point, simulate, time_domain_zeta, SimSpec};

const GAPS: (f64, f64) = (0.05, 0.5);
/// ζ moved by the amplitude of a 2.5 mm release in a time-domain fit (see
/// `time_domain_matches_floquet`).
const AMPLITUDE_EFFECT: f64 = 1e-4;

fn case_with(model: &str, bandwidth_hz: Option<f64>) -> Case {
    let mut case = Case::default_case();
    case.propulsion.model = model.into();
    case.propulsion.bandwidth_hz = bandwidth_hz;
    case.validate().unwrap();
    case
}

fn modes(p: &StabilityPoint) -> &[Mode] {
    match &p.outcome {
        Outcome::Modes { modes } => modes,
        other => panic!("no modes at {} m/s: {other:?}", p.speed_m_s),
    }
}

fn mode<'a>(p: &'a StabilityPoint, dof: &str) -> &'a Mode {
    modes(p).iter().find(|m| m.dof == dof).unwrap()
}

/// Floquet and Hill agree to `1e-6` in ζ and `1e-6` in the exponents with the surge free, for
/// both propulsion models (measured: ~1e-11).
#[test]
fn floquet_and_hill_agree_with_the_surge_free() {
    for case in [
        case_with("constant_thrust", None),
        case_with("speed_control", Some(0.5)),
    ] {
        let model = Maglev::from_case(&case);
        for v in [10.0, 18.0, 25.0] {
            let f = stability_point(&model, v, GAPS, Method::Floquet);
            let h = stability_point(&model, v, GAPS, Method::Hill);
            for dof in ["x", "z"] {
                let (a, b) = (mode(&f, dof), mode(&h, dof));
                assert!(
                    (a.zeta - b.zeta).abs() < 1e-6
                        && (a.exponent_re - b.exponent_re).abs() < 1e-6
                        && (a.exponent_im - b.exponent_im).abs() < 1e-6,
                    "{} {v} m/s {dof}: Floquet {a:?} Hill {b:?}",
                    case.propulsion.model
                );
            }
        }
    }
}

/// Regression (session 8): with constant thrust below ~7 m/s the averaged surge diagonal's
/// `d` is positive and the surge start was the quadratic's root `s = 0`, where the surge's
/// rate columns are `0/0`: "Hill root not converged (relative residual NaN)" at 5.1-6.8 m/s.
/// The start is now `-d/m` there, and the routes agree to the route tolerance `1e-6` (as
/// [`floquet_and_hill_agree_with_the_surge_free`]) at the speeds that failed.
#[test]
fn hill_with_constant_thrust_converges_below_the_drag_peak() {
    let model = Maglev::from_case(&case_with("constant_thrust", None));
    for v in [5.1, 5.5, 6.0, 6.4, 6.8] {
        let f = stability_point(&model, v, GAPS, Method::Floquet);
        let h = stability_point(&model, v, GAPS, Method::Hill);
        for dof in ["x", "z"] {
            let (a, b) = (mode(&f, dof), mode(&h, dof));
            assert!(
                b.zeta.is_finite()
                    && (a.zeta - b.zeta).abs() < 1e-6
                    && (a.exponent_re - b.exponent_re).abs() < 1e-6
                    && (a.exponent_im - b.exponent_im).abs() < 1e-6,
                "constant thrust {v} m/s {dof}: Floquet {a:?} Hill {b:?}"
            );
        }
        // The surge is statically unstable here (the heave's coupling): a real positive root.
        assert!(
            mode(&h, "x").exponent_re > 0.0,
            "{v} m/s: {:?}",
            mode(&h, "x")
        );
    }
    // Lower down the heave's secant reaches the surge's root: a reported failure naming both
    // unknowns, never a NaN and never one root reported as two modes.
    let h = stability_point(&model, 3.0, GAPS, Method::Hill);
    match &h.outcome {
        Outcome::Failed { message } => assert!(
            message.contains("one root") && !message.contains("NaN"),
            "{message}"
        ),
        Outcome::Modes { .. } => {
            let f = stability_point(&model, 3.0, GAPS, Method::Floquet);
            let (a, b) = (mode(&f, "z"), mode(&h, "z"));
            assert!(
                (a.zeta - b.zeta).abs() < 1e-6,
                "3 m/s: Floquet {a:?} Hill {b:?}"
            );
        }
        other => panic!("3 m/s: {other:?}"),
    }
}

/// With constant thrust the surge is a real exponent `-(dF_d/dv)/m` (quasi-static: the coil
/// currents follow within `τ = L/R = 88 ms`, the exponent is ~0.2 s⁻¹, so the lag moves it by
/// `~λτ ≈ 2 %`, the tolerance): with the gap held, `dF_d/dv` at the fixed gap (central
/// differences of the mean drag, ±0.05 m/s); with heave free, along the equilibrium gap
/// (the heave follows: 1.7 Hz against the surge's 0.03 Hz). Above the drag peak
/// (`dF_d/dv < 0`) the surge is unstable: reported as the static instability of `x` beside
/// the heave mode.
#[test]
fn the_constant_thrust_surge_exponent_is_minus_the_drag_slope_over_the_mass() {
    let case = case_with("constant_thrust", None);
    let mut model = Maglev::from_case(&case);
    let m = model.vehicle.mass;
    let (v, dv) = (10.0, 0.05);
    let gap = equilibrium_gap(&model, v, GAPS.0, GAPS.1).gap().unwrap();
    let drag = |v: f64, gap: f64| steady_spectral(&model, v, gap).drag_ripple.mean;
    let fixed = (drag(v + dv, gap) - drag(v - dv, gap)) / (2.0 * dv);
    let eq = |v: f64| equilibrium_gap(&model, v, GAPS.0, GAPS.1).gap().unwrap();
    let along = (drag(v + dv, eq(v + dv)) - drag(v - dv, eq(v - dv))) / (2.0 * dv);
    assert!(fixed < 0.0 && along < fixed, "drag slopes {fixed}, {along}");
    // Heave free (the case): along the equilibrium.
    let p = stability_point(&model, v, GAPS, Method::Floquet);
    let x = mode(&p, "x");
    let expect = -along / m;
    assert!(
        (x.exponent_re - expect).abs() < 0.02 * expect.abs() && x.exponent_im == 0.0,
        "surge {} against -(dF_d/dv)/m = {expect}",
        x.exponent_re
    );
    assert!(x.static_instability && x.tag() == "static_instability");
    assert!(mode(&p, "z").zeta > 0.0);
    // Gap held: the surge alone, at the fixed gap.
    model.vehicle.free_dofs = vec![Dof::X];
    let lin = LinearModel::new(&model, v, gap);
    let fm = floquet_modes(&lin, 10.0, MONODROMY_TOL).unwrap();
    let expect = -fixed / m;
    let got = fm.modes[0].exponent_re;
    assert!(
        (got - expect).abs() < 0.02 * expect.abs(),
        "surge alone {got} against {expect}"
    );
}

/// A fast speed loop holds the speed: the heave ζ tends to the held-speed one (to 1e-6 at a
/// 200 Hz loop, the difference falls like 1/f_c); a slow one tends to constant thrust (to 1e-4
/// at 1 mHz, where the loop's own frequency is 0.006 s⁻¹).
#[test]
fn speed_control_spans_held_speed_and_constant_thrust() {
    let v = 18.0;
    let zeta = |case: Case| {
        let model = Maglev::from_case(&case);
        mode(&stability_point(&model, v, GAPS, Method::Hill), "z").zeta
    };
    let held = zeta(Case::default_case());
    let thrust = zeta(case_with("constant_thrust", None));
    let fast = zeta(case_with("speed_control", Some(200.0)));
    let slow = zeta(case_with("speed_control", Some(1e-3)));
    assert!((held - thrust).abs() > 1e-4, "held {held}, thrust {thrust}");
    assert!(
        (fast - held).abs() < 1e-6,
        "200 Hz loop {fast}, held {held}"
    );
    assert!(
        (slow - thrust).abs() < 1e-4,
        "1 mHz loop {slow}, thrust {thrust}"
    );
}

/// The energy balance closes with the surge free (thrust work, aerodynamic loss and the
/// kinetic energy of the surge included) to 1e-8 of the dissipated energy, for each model.
#[test]
fn the_energy_balance_closes_with_every_propulsion_model() {
    for (name, bw) in [
        ("held", None),
        ("constant_thrust", None),
        ("speed_control", Some(0.5)),
    ] {
        let mut case = case_with(name, bw);
        if name != "held" {
            case.propulsion.aero_drag_n_s2_m2 = 1.8;
        }
        let model = Maglev::from_case(&case);
        let v = 18.0;
        let gap = equilibrium_gap(&model, v, GAPS.0, GAPS.1).gap().unwrap();
        let mut spec = SimSpec::new(&model, v, gap + 5e-3, 1.0);
        (spec.trim, spec.thrust) = reference_operating_point(&model, v, gap);
        let run = simulate(&model, &spec, &mut |_, _| {}).unwrap();
        let r = run.energy.relative_residual();
        assert!(r.abs() < 1e-8, "{name}: residual {r}");
        if name != "held" {
            // The surge moved and the thrust is the model's.
            let dv = run
                .samples
                .iter()
                .map(|s| (s.qd[0] - v).abs())
                .fold(0.0, f64::max);
            // (the 5 mm release drives it through the drag's change with the gap, ~5e4 N/m)
            assert!(dv > 1e-9 && dv < 0.1, "{name}: speed departure {dv}");
        }
    }
}

/// The time domain (the full nonlinear equations with the surge free, Eq. 14) against
/// Floquet for the heave: within the fit's own uncertainty, the spread of `ζ` between separate
/// fits of the two halves of the record (the surge mode rides on the gap: the speed loop's
/// decays at ~2 s⁻¹, the constant-thrust one grows at 0.04-0.2 s⁻¹, so one damped sinusoid
/// fits the gap less well than with the speed held, where the routes agree to 1e-5,
/// `tests/stability.rs`), plus the fit's amplitude effect of a 2.5 mm release
/// (`AMPLITUDE_EFFECT`: ζ of a nonlinear oscillation moves in proportion to the amplitude; with
/// the speed held a 1.25 mm release stays within 5e-5, `tests/stability.rs`, so 1e-4 at 2.5 mm).
/// Measured: at 10 m/s the speed loop 6.7e-5 off with a spread of 1.5e-4, constant thrust
/// 2.6e-4 off with a spread of 1.8e-3; at 18 m/s 1.7e-5 and 1.1e-5 with spreads ~1e-5. The
/// spread itself must stay below 5e-3 for the check to mean anything.
fn time_domain_matches_floquet(case: Case) {
    let model = Maglev::from_case(&case);
    for v in [10.0, 18.0, 25.0] {
        let floquet = mode(&stability_point(&model, v, GAPS, Method::Floquet), "z").zeta;
        let e = time_domain_zeta(&model, v, 0.0025, 8.0).unwrap().unwrap();
        let name = &case.propulsion.model;
        assert!(
            e.half_spread < 5e-3 && (e.zeta - floquet).abs() <= e.half_spread + AMPLITUDE_EFFECT,
            "{name} {v} m/s: time domain {} (spread {}) vs Floquet {floquet}",
            e.zeta,
            e.half_spread
        );
    }
}

#[test]
fn time_domain_matches_floquet_with_speed_control() {
    time_domain_matches_floquet(case_with("speed_control", Some(0.5)));
}

#[test]
fn time_domain_matches_floquet_with_constant_thrust() {
    time_domain_matches_floquet(case_with("constant_thrust", None));
}

/// A thrust limit below the drag at the operating point is bad input: exit 2 naming
/// `propulsion.thrust_limit_n`, nothing written; above it the run goes through and the JSON
/// and every CSV row name the propulsion model.
#[test]
fn a_thrust_limit_below_the_drag_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let write = |limit: f64| {
        let mut text = maglev_damping::case::DEFAULT_CASE_TOML.to_string();
        text.push_str(&format!(
            "\n[propulsion]\nmodel = \"speed_control\"\nbandwidth_hz = 0.5\nthrust_limit_n = {limit:?}\n"
        ));
        let path = dir.path().join(format!("limit-{limit}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let run = |case: &std::path::Path, out: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .args(["stability", "--speeds", "10,25", "--json", "--out"])
            .arg(out)
            .arg(case)
            .output()
            .unwrap()
    };
    // The drag at 10 m/s is 14.3 kN (two SCMs, equilibrium gap 0.152 m).
    let out_low = dir.path().join("low");
    let low = run(&write(1.0e4), &out_low);
    let stderr = String::from_utf8_lossy(&low.stderr);
    assert_eq!(low.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("propulsion.thrust_limit_n") && stderr.contains("10 m/s"));
    assert!(!out_low.exists());
    let out_high = dir.path().join("high");
    let ok = run(&write(5.0e4), &out_high);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(json["propulsion"], "speed_control");
    // The CSV names it on every row too (its last column).
    let csv = std::fs::read_to_string(out_high.join("stability.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().ends_with(",propulsion"));
    let rows: Vec<&str> = lines.collect();
    assert!(
        !rows.is_empty() && rows.iter().all(|r| r.ends_with(",speed_control")),
        "{csv}"
    );
}

/// A map over a propulsion field (`--vary propulsion.bandwidth_hz`) runs like any other: one
/// row per point, the heave the least damped with a speed loop, and its ζ that of the
/// stability route at the same point.
#[test]
fn a_map_varies_the_speed_loop_bandwidth() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("loop.toml");
    let mut text = maglev_damping::case::DEFAULT_CASE_TOML.to_string();
    text.push_str("\n[propulsion]\nmodel = \"speed_control\"\nbandwidth_hz = 0.5\n");
    std::fs::write(&case, text).unwrap();
    let out = dir.path().join("map");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
        .args([
            "map",
            "--speeds",
            "10,25",
            "--vary",
            "propulsion.bandwidth_hz=0.5:2:1.5",
            "--out",
        ])
        .arg(&out)
        .arg(&case)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let (v, bw, dof, zeta): (f64, f64, &str, f64) = (
            r[1].parse().unwrap(),
            r[2].parse().unwrap(),
            r[5],
            r[6].parse().unwrap(),
        );
        assert_eq!(dof, "z", "{r:?}");
        let c = case_with("speed_control", Some(bw));
        let p = stability_point(&Maglev::from_case(&c), v, GAPS, Method::Floquet);
        assert!((mode(&p, "z").zeta - zeta).abs() < 1e-12, "{r:?}");
    }
}

/// The speed ripple of the steady motion with constant thrust, which the linearisation
/// neglects (the report bounds what it can move with `SteadyState::speed_ripple`): the
/// time domain released at the equilibrium shows it, half the peak-to-peak speed within a
/// coil period, between 0.5 and 1 times the sum `Σ_h |F_h| / (m h Ω)` of the drag harmonics
/// (the sum bounds the amplitude; the harmonics' phases decide how close it comes).
#[test]
fn the_speed_ripple_of_the_time_domain_is_the_drag_ripple_over_m_omega() {
    let model = Maglev::from_case(&case_with("constant_thrust", None));
    let v = 25.0;
    let gap = equilibrium_gap(&model, v, GAPS.0, GAPS.1).gap().unwrap();
    let bound = steady_spectral(&model, v, gap).speed_ripple(model.vehicle.mass);
    let mut spec = SimSpec::new(&model, v, gap, 0.3);
    (spec.trim, spec.thrust) = reference_operating_point(&model, v, gap);
    let run = simulate(&model, &spec, &mut |_, _| {}).unwrap();
    let per = spec.samples_per_period;
    // The last five periods: half the peak-to-peak speed in each.
    let n = run.samples.len();
    let amps: Vec<f64> = (1..=5)
        .map(|k| {
            let w = &run.samples[n - 1 - k * per..n - 1 - (k - 1) * per];
            let (lo, hi) = w.iter().fold((f64::MAX, f64::MIN), |(lo, hi), s| {
                (lo.min(s.qd[0]), hi.max(s.qd[0]))
            });
            0.5 * (hi - lo)
        })
        .collect();
    for a in amps {
        assert!(
            a <= bound && a >= 0.5 * bound,
            "speed ripple {a} m/s against the bound {bound} m/s"
        );
    }
}

/// `map --mode z` on a constant-thrust case: without it every point's least-damped mode is the
/// surge (its static instability, ζ = -1); with it the heave's ζ, that of the stability route
/// at the same point (to 1e-12: the same computation), and the choice is kept in the grid spec
/// (`--resume` of the folder with another `--mode` is refused as another grid). A coordinate
/// the case does not have exits 2 naming it, nothing written.
#[test]
fn a_map_of_the_heave_under_constant_thrust() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("thrust.toml");
    let mut text = maglev_damping::case::DEFAULT_CASE_TOML.to_string();
    text.push_str("\n[propulsion]\nmodel = \"constant_thrust\"\n");
    std::fs::write(&case, text).unwrap();
    let map = |out: &std::path::Path, extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
            .args([
                "map",
                "--speeds",
                "10,25",
                "--vary",
                "magnets.pole_pitch_m=1.8:1.8:1",
            ])
            .args(extra)
            .arg("--out")
            .arg(out)
            .arg(&case)
            .output()
            .unwrap()
    };
    let rows_of = |out: &std::path::Path| -> Vec<Vec<String>> {
        let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
        csv.lines()
            .skip(1)
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let all = dir.path().join("all");
    let run = map(&all, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for r in rows_of(&all) {
        assert_eq!(
            (r[5].as_str(), r[6].parse::<f64>().unwrap()),
            ("x", -1.0),
            "{r:?}"
        );
    }
    let heave = dir.path().join("heave");
    let run = map(&heave, &["--mode", "z"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let model = Maglev::from_case(&case_with("constant_thrust", None));
    for r in rows_of(&heave) {
        assert_eq!(r[5], "z", "{r:?}");
        let v: f64 = r[1].parse().unwrap();
        let zeta: f64 = r[6].parse().unwrap();
        let p = stability_point(&model, v, GAPS, Method::Floquet);
        assert!((mode(&p, "z").zeta - zeta).abs() < 1e-12, "{r:?}");
    }
    let again = map(&heave, &["--mode", "pitch", "--resume"]);
    assert_eq!(
        again.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let bad_out = dir.path().join("bad");
    let bad = map(&bad_out, &["--mode", "body.z"]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--mode body.z") && stderr.contains("x, z"),
        "{stderr}"
    );
    assert!(!bad_out.exists());
}
