//! The time domain on the mesh currents of a coil network (issue 18): the energy balance, the
//! flat guideway as a one-loop unit against today's time domain, the heave of the SCMaglev-like
//! case against its Floquet ζ, and `simulate` on a network case (files, refusals).
//!
//! Runs print their numbers (`cargo test --release --test network_timedomain -- --nocapture`).
//! Short runs and heave alone (the sidewall jets stay on the closed forms and the mirror map at
//! `y = 0` without rotations) keep the file to about a minute of CPU.

use maglev_damping::case::Case;
use maglev_damping::geometry::Dof;
use maglev_damping::model::Maglev;
use maglev_damping::network::equilibrium::{height_equilibrium, HeightEquilibrium};
use maglev_damping::network::from_case::network_model;
use maglev_damping::network::steady::NetworkModel;
use maglev_damping::stability::curve::{network_stability_point, Outcome, StabilityPoint};
use maglev_damping::stability::linear::PULSE_SAMPLES;
use maglev_damping::timedomain::{
    damping_estimate, damping_estimate_of, simulate, simulate_network, DampingEstimate, Run,
    SimError, SimSpec,
};
use std::path::Path;
use std::process::Command;

fn case_text(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(name),
    )
    .unwrap()
}

/// Influence tolerance of the test cases (`numerics.window_tolerance`, shipped 1e-9): 1e-6
/// halves the window of scmaglev-like (77 to 43 units) and its cost; both routes of a
/// comparison use the same case, so the same window.
const TEST_WINDOW_TOLERANCE: f64 = 1e-6;

/// The text of the shipped case `name` with its `free_dofs` line replaced by `free_dofs` and
/// the window tolerance [`TEST_WINDOW_TOLERANCE`].
fn case_text_with_dofs(name: &str, free_dofs: &str) -> String {
    let text = case_text(name);
    let line = text
        .lines()
        .find(|l| l.starts_with("free_dofs"))
        .expect("a free_dofs line");
    assert!(!text.contains("[numerics]"));
    text.replace(line, &format!("free_dofs = {free_dofs}"))
        + &format!("\n[numerics]\nwindow_tolerance = {TEST_WINDOW_TOLERANCE:e}\n")
}

fn case_with_dofs(name: &str, free_dofs: &str) -> Case {
    Case::from_toml_str(&case_text_with_dofs(name, free_dofs), name).unwrap()
}

fn net_of(case: &Case) -> NetworkModel {
    network_model(case).unwrap().unwrap()
}

/// The height where lift = weight at `speed` in the case's range.
fn equilibrium_height(case: &Case, net: &NetworkModel, model: &Maglev, speed: f64) -> f64 {
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    match height_equilibrium(net, speed, 0.0, model.vehicle.total_weight(), range) {
        HeightEquilibrium::Found { z_m, .. } => z_m,
        other => panic!("no equilibrium at {speed} m/s: {other:?}"),
    }
}

fn report(name: &str, r: &Run, cpu: std::time::Duration) {
    eprintln!(
        "  {name}: {} periods, {} circuits ({} per unit), {} steps, {:.2} s, energy residual {:.3e}, carried out {:.1e}",
        r.spec.periods,
        r.window.n,
        r.window.per_unit,
        r.stats.steps,
        cpu.as_secs_f64(),
        r.energy.relative_residual(),
        r.energy.carried_out_fraction()
    );
}

fn run_network(model: &Maglev, net: &NetworkModel, spec: &SimSpec, name: &str) -> Run {
    let clock = std::time::Instant::now();
    let r = simulate_network(model, net, spec, &mut |_, _| {}).unwrap();
    report(name, &r, clock.elapsed());
    r
}

fn estimate(model: &Maglev, r: &Run) -> DampingEstimate {
    let e = damping_estimate(model, r).expect("an oscillation to fit");
    eprintln!(
        "  zeta {:.6} ({:.6} / {:.6} by halves, spread {:.1e}), {:.4} Hz, offset {:.6} m, rms/amplitude {:.1e}, resolution {:?}",
        e.zeta,
        e.zeta_first_half,
        e.zeta_second_half,
        e.half_spread,
        e.frequency_hz,
        e.equilibrium_gap,
        e.relative_rms,
        e.resolution
    );
    e
}

/// The energy balance of the flat route's check (`tests/timedomain.rs`, `tests/bogies.rs`):
/// `|W_p − (ΔE_mag + E_out + W_R + ΔE_mech)| < 1e-8` of the dissipated energy at the default
/// rtol 1e-10.
const ENERGY_TOL: f64 = 1e-8;

/// Length of the energy-balance runs (s): 15 coil periods at 139 m/s.
const ENERGY_RUN_S: f64 = 0.05;

/// Energy balance on mesh currents: the cross-connected SCMaglev-like case (three meshes per
/// unit, the guidance mesh through both walls) released 5 mm above its 139 m/s equilibrium
/// height, heave alone, and with sway free too, released 5 mm off centre (the mirror map off,
/// so every loop's jet is evaluated and the guidance mesh carries current).
#[test]
fn energy_balance_closes_on_mesh_currents() {
    for (dofs, y0) in [("[\"z\"]", 0.0), ("[\"y\", \"z\"]", 5e-3)] {
        let case = case_with_dofs("scmaglev-like.toml", dofs);
        let model = Maglev::from_case(&case);
        let net = net_of(&case);
        let z_eq = equilibrium_height(&case, &net, &model, 139.0);
        let mut spec = SimSpec::on_network(&model, &net, 139.0, z_eq + 5e-3, ENERGY_RUN_S);
        spec.initial_offset[Dof::Y.index()] = y0;
        let r = run_network(&model, &net, &spec, dofs);
        let e = r.energy;
        assert!(
            e.relative_residual().abs() < ENERGY_TOL,
            "{dofs}: residual {:e} ({e:?})",
            e.relative_residual()
        );
        // Signs: propulsion work and losses positive; the rear units leave with some of
        // their stored energy (booked: the mesh time constants, ~50 ms, are long against the
        // 0.14 s the window behind the vehicle takes to pass).
        assert!(e.propulsion_work > 0.0 && e.resistive_loss > 0.0 && e.carried_out > 0.0);
        // The vehicle moved: the release is not the equilibrium.
        let dz = r
            .samples
            .iter()
            .map(|s| (s.q[2] - z_eq - 5e-3).abs())
            .fold(0.0, f64::max);
        assert!(dz > 1e-4, "{dofs}: moved {dz} m");
        if y0 != 0.0 {
            let dy = r
                .samples
                .iter()
                .map(|s| (s.q[1] - y0).abs())
                .fold(0.0, f64::max);
            assert!(dy > 1e-6, "sway moved {dy} m");
        }
    }
}

/// The flat guideway through the network route against today's time domain: the same
/// equations on the same window (one mesh per unit, `C = [1]`), the jets by
/// `network::magnets` (the same closed forms), the steady start from the mesh ring instead of
/// `steady::spectral` (both sampled on `PULSE_SAMPLES` per period). What differs is round-off
/// in the jets, the start and the dense against banded window matrix, which the integrator
/// (rtol 1e-10) carries: `FLAT_GAP_TOL` of the fitted amplitude for every gap sample (measured
/// 9e-10 over 83 periods at 25 m/s), `FLAT_ZETA_TOL` in ζ of the same fit (measured 6e-11).
const FLAT_GAP_TOL: f64 = 1e-8;
/// See [`FLAT_GAP_TOL`].
const FLAT_ZETA_TOL: f64 = 1e-8;

#[test]
fn flat_one_loop_unit_gives_the_flat_trajectory() {
    let case = Case::default_case();
    let model = Maglev::from_case(&case);
    let mut net = NetworkModel::flat(&case).unwrap();
    net.samples_per_period = PULSE_SAMPLES;
    let (v, gap) = (25.0, 0.17);
    let spec = SimSpec::new(&model, v, gap, 2.0);
    let clock = std::time::Instant::now();
    let flat = simulate(&model, &spec, &mut |_, _| {}).unwrap();
    report("flat route", &flat, clock.elapsed());
    let mesh = run_network(&model, &net, &spec, "one-loop unit");
    assert_eq!(flat.window.n, mesh.window.n, "window size");
    assert_eq!(flat.window.j_rear, mesh.window.j_rear);
    assert_eq!(flat.samples.len(), mesh.samples.len());
    let gap_err = flat
        .samples
        .iter()
        .zip(&mesh.samples)
        .map(|(a, b)| (a.q[2] - b.q[2]).abs())
        .fold(0.0, f64::max);
    let (ef, em) = (estimate(&model, &flat), estimate(&model, &mesh));
    let amplitude = ef.gap_fit.amplitude;
    eprintln!(
        "  gap samples differ by {gap_err:.2e} m ({:.2e} of the {amplitude:.4} m amplitude), ζ by {:.2e}",
        gap_err / amplitude,
        (ef.zeta - em.zeta).abs()
    );
    assert!(gap_err < FLAT_GAP_TOL * amplitude, "gap {gap_err}");
    assert!(
        (ef.zeta - em.zeta).abs() < FLAT_ZETA_TOL,
        "{} {}",
        ef.zeta,
        em.zeta
    );
    assert!(mesh.energy.relative_residual().abs() < ENERGY_TOL);
}

fn floquet_mode(p: &StabilityPoint, dof: &str) -> (f64, f64) {
    match &p.outcome {
        Outcome::Modes { modes, .. } => {
            let m = modes.iter().find(|m| m.dof == dof).expect("the mode");
            (m.zeta, m.frequency_hz)
        }
        other => panic!("no modes: {other:?}"),
    }
}

/// ζ of a nonlinear oscillation moves in proportion to its amplitude: with a 2.5 mm release
/// it stays within 1e-4 of the linear value (the flat route's bound, tests/surge.rs,
/// tests/bogies.rs).
const AMPLITUDE_EFFECT: f64 = 1e-4;

/// Heave of the SCMaglev-like case (z alone) at `HEAVE_SPEED`: the full nonlinear equations on
/// the mesh currents, released 2.5 mm above the equilibrium height, against the network's
/// Floquet ζ at that height: within the fit's own spread between the two halves of the record
/// plus `AMPLITUDE_EFFECT`, as the flat route's checks state it; the frequency to 1e-3.
/// Integrator rtol 1e-8 (as tests/sixdof.rs; the energy balance then closes to ~1e-9).
/// Measured (CLI, the same run): ζ −0.010366 (spread 5.9e-5) against Floquet −0.010400 at
/// 60 m/s; −0.005406 (3.5e-5) against −0.005434 at 100 m/s.
#[test]
fn heave_matches_the_network_floquet_zeta() {
    let case = case_with_dofs("scmaglev-like.toml", "[\"z\"]");
    let model = Maglev::from_case(&case);
    let net = net_of(&case);
    let v = HEAVE_SPEED;
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let point = network_stability_point(&model, &net, v, range);
    let (zeta, hz) = floquet_mode(&point, "z");
    let z_eq = point.gap_m.unwrap();
    let mut spec = SimSpec::on_network(&model, &net, v, z_eq + 2.5e-3, HEAVE_RUN_S);
    spec.rtol = 1e-8;
    let r = run_network(&model, &net, &spec, "scmaglev-like heave");
    let e = estimate(&model, &r);
    eprintln!(
        "  Floquet ζ {zeta:.6} {hz:.4} Hz at z {z_eq:.5} m; time domain {:.6} {:.4} Hz: {:.1e} (spread {:.1e})",
        e.zeta,
        e.frequency_hz,
        (e.zeta - zeta).abs(),
        e.half_spread
    );
    assert!(e.resolution.is_ok(), "{:?}", e.resolution);
    assert!(e.half_spread < 5e-3, "spread {}", e.half_spread);
    assert!(
        (e.zeta - zeta).abs() <= e.half_spread + AMPLITUDE_EFFECT,
        "time domain {} vs Floquet {zeta}",
        e.zeta
    );
    assert!((e.frequency_hz / hz - 1.0).abs() < 1e-3);
    assert!(r.energy.relative_residual().abs() < ENERGY_TOL);
}

/// Length of the heave run (s): three heave periods (3 Hz) after the fit start (4 slowest
/// time constants of the network's circuits, 0.24 s).
const HEAVE_RUN_S: f64 = 1.2;
/// Speed of the heave comparison (m/s): the shortest coil periods cost the most steps per
/// second of motion (~2.4x at 139 m/s), so a lower speed of the case's range.
const HEAVE_SPEED: f64 = 60.0;

/// Sway of the cross-connected case (y alone, the height held at the 60 m/s equilibrium),
/// released 2.5 mm off centre: the guidance mesh through both walls carries the restoring
/// current, and every loop's jet is evaluated (no mirror map off `y = 0`). Time domain against
/// the network Floquet ζ, stated as the heave's.
#[test]
fn sway_matches_the_network_floquet_zeta() {
    let case = case_with_dofs("figure-eight-cross-connected.toml", "[\"y\"]");
    let model = Maglev::from_case(&case);
    let net = net_of(&case);
    let v = HEAVE_SPEED;
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let point = network_stability_point(&model, &net, v, range);
    let (zeta, hz) = floquet_mode(&point, "y");
    let z_eq = point.gap_m.unwrap();
    let mut spec = SimSpec::on_network(&model, &net, v, z_eq, SWAY_RUN_S);
    spec.initial_offset[Dof::Y.index()] = 2.5e-3;
    spec.rtol = 1e-8;
    let r = run_network(&model, &net, &spec, "cross-connected sway");
    let e = damping_estimate_of(&model, &r, Dof::Y).expect("a sway oscillation");
    eprintln!(
        "  Floquet ζ {zeta:.6} {hz:.4} Hz; time domain {:.6} {:.4} Hz ({:.6} / {:.6} by halves): {:.1e} (spread {:.1e})",
        e.zeta,
        e.frequency_hz,
        e.zeta_first_half,
        e.zeta_second_half,
        (e.zeta - zeta).abs(),
        e.half_spread
    );
    assert!(e.resolution.is_ok(), "{:?}", e.resolution);
    assert!(e.half_spread < 5e-3, "spread {}", e.half_spread);
    assert!(
        (e.zeta - zeta).abs() <= e.half_spread + AMPLITUDE_EFFECT,
        "time domain {} vs Floquet {zeta}",
        e.zeta
    );
    assert!((e.frequency_hz / hz - 1.0).abs() < 1e-3);
    assert!(r.energy.relative_residual().abs() < ENERGY_TOL);
}

/// Length of the sway run (s): four sway periods (2.27 Hz) after the fit start.
const SWAY_RUN_S: f64 = 2.0;

/// The `[suspension]` block of `cases/argonne-two-scm-bogie.toml` (a car body on the bogie).
const SUSPENSION: &str = "\n[suspension]\nbody_mass_kg = 4000.0\nbody_free_dofs = [\"z\"]\nbetween = [\"bogie\", \"body\"]\nelements_x_m = [-1.8, 1.8]\nbogie_point_z_m = 0.3\nbody_point_z_m = -1.0\nspring_n_m = [1.0e5, 1.0e5, 78957.0]\ndamper_n_s_m = [1.0e4, 1.0e4, 6283.0]\n";

/// What the network time domain does not handle is an input error, not a wrong answer.
#[test]
fn network_simulate_refuses_a_free_surge_and_a_car_body() {
    let mut surge = case_with_dofs("scmaglev-like.toml", "[\"z\"]");
    surge.propulsion.model = "constant_thrust".into();
    surge.validate().unwrap();
    let text = case_text_with_dofs("scmaglev-like.toml", "[\"z\"]") + SUSPENSION;
    let body = Case::from_toml_str(&text, "with a car body").unwrap();
    for (case, what) in [(surge, "free surge"), (body, "car body")] {
        let model = Maglev::from_case(&case);
        let net = net_of(&case);
        let spec = SimSpec::on_network(&model, &net, 139.0, 0.27, 0.01);
        match simulate_network(&model, &net, &spec, &mut |_, _| {}) {
            Err(SimError::Input(msg)) => assert!(msg.contains(what), "{msg}"),
            other => panic!("{what}: {:?}", other.map(|r| r.energy)),
        }
    }
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
}

/// `simulate` on a network case: the flat run's files, the summary's ζ and energy residual;
/// bad input exits 2 naming the field and writes nothing.
#[test]
fn simulate_command_on_a_network_case() {
    let dir = tempfile::tempdir().unwrap();
    let heave = dir.path().join("heave.toml");
    let text = case_text_with_dofs("scmaglev-like.toml", "[\"z\"]");
    std::fs::write(&heave, &text).unwrap();
    let out = dir.path().join("sim");
    let o = bin()
        .arg("simulate")
        .arg(&heave)
        .args([
            "--speed",
            "139",
            "--initial-gap",
            "0.276",
            "--duration",
            "0.05",
        ])
        .args(["--json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "timeseries.csv",
        "summary.json",
        "motion.svg",
        "forces.png",
        "power.svg",
        "waveforms.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    eprintln!("{summary:#}");
    assert!(summary["energy_residual"].as_f64().unwrap().abs() < ENERGY_TOL);
    let z_eq = summary["steady_equilibrium_gap_m"].as_f64().unwrap();
    assert!((0.26..0.29).contains(&z_eq), "{z_eq}");
    let periods = summary["coil_periods"].as_u64().unwrap();
    assert_eq!(periods, (0.05 * 139.0 / 0.45_f64).round() as u64);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count() as u64, 1 + 32 * periods + 1);

    let surge = dir.path().join("surge.toml");
    std::fs::write(
        &surge,
        text.replace(
            "[operating]",
            "[propulsion]\nmodel = \"constant_thrust\"\n\n[operating]",
        ),
    )
    .unwrap();
    let body = dir.path().join("body.toml");
    std::fs::write(&body, text.clone() + SUSPENSION).unwrap();
    for (case, gap, field) in [
        (&heave, "0.1", "--initial-gap"),
        (&heave, "0.31", "operating.gap_max_m"),
        (&surge, "0.27", "propulsion.model"),
        (&body, "0.27", "[suspension]"),
    ] {
        let bad = dir.path().join("bad");
        let o = bin()
            .arg("simulate")
            .arg(case)
            .args(["--speed", "139", "--initial-gap", gap, "--duration", "0.1"])
            .arg("--out")
            .arg(&bad)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{field}: {err}");
        assert!(err.contains(field) && !err.contains("panicked"), "{err}");
        assert!(!bad.exists());
    }
}
