//! Hardening (issue 9): numerical failures provoked and reported as outcomes with messages,
//! output safety (unwritable, full, half-overwritten directories), and physical sanity checks
//! that catch sign errors (drag never negative, energy residual with every time-domain result).

use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::ode::OdeError;
use maglev_damping::optimize::{optimize, DesignField, Problem, Settings, StopReason};
use maglev_damping::stability::curve::{stability_point, Method, Outcome};
use maglev_damping::stability::hill::hill_modes;
use maglev_damping::stability::modes::AMBIGUITY_RATIO;
use maglev_damping::stability::StabilityError;
use maglev_damping::steady::{equilibrium_gap, steady_spectral, Equilibrium};
use maglev_damping::timedomain::{simulate, SimError, SimSpec, Start};
use num_complex::Complex64;
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_maglev-damping"))
}

fn sequential() {
    faer::set_global_parallelism(faer::Par::Seq);
}

fn model() -> Maglev {
    Maglev::from_case(&Case::default_case())
}

// ---------------------------------------------------------------- numerical failures

/// A case that cannot hold itself up: 1e9 kg under 1000 m/s² (both within the validated
/// ranges) falls onto the coils in `sqrt(2 z0 / g)` before any current builds up.
fn falling_case() -> Case {
    Case::default_case()
        .with_field("vehicle.mass_kg", 1e9)
        .and_then(|c| c.with_field("vehicle.gravity_m_s2", 1000.0))
        .unwrap()
}

/// Integrator step-size collapse: with zero coil currents at t = 0 the falling case reaches
/// gap 0, where the filament mutual inductances are singular; DOP853 stops with
/// `StepSizeTooSmall` at that time, returned as `SimError::Ode` (no panic, no endless loop).
#[test]
fn magnets_hitting_the_coils_collapse_the_step_and_are_reported() {
    sequential();
    let m = Maglev::from_case(&falling_case());
    let mut spec = SimSpec::new(&m, 1.0, 0.046, 1.0);
    spec.start = Start::ZeroCurrents;
    let t_fall = (2.0 * 0.046 / 1000.0f64).sqrt();
    match simulate(&m, &spec, &mut |_, _| {}) {
        Err(
            e @ SimError::Ode {
                period: 0,
                source: OdeError::StepSizeTooSmall { t, .. },
            },
        ) => {
            // Free fall: the magnetic force on 1e9 kg moves the time by < 1e-9 s; 1e-6 s
            // allows for the last step short of the singularity.
            assert!(
                (t - t_fall).abs() < 1e-6,
                "collapse at {t} s, fall time {t_fall} s"
            );
            let msg = e.to_string();
            assert!(
                msg.contains("integration failed in coil period 0: step size"),
                "{msg}"
            );
        }
        other => panic!(
            "expected a step-size collapse, got {:?}",
            other.map(|r| r.energy)
        ),
    }
}

/// The same failure through `simulate`: exit code 2, the integrator's message with a hint,
/// and no output files.
#[test]
fn simulate_command_reports_the_step_size_collapse() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("falling.toml");
    std::fs::write(&case, toml::to_string(&falling_case()).unwrap()).unwrap();
    let out_dir = dir.path().join("out");
    let out = bin()
        .arg("simulate")
        .arg(&case)
        .args([
            "--speed",
            "1",
            "--initial-gap",
            "0.046",
            "--start",
            "zero-currents",
        ])
        .args(["--duration", "0.1", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("integration failed in coil period 0: step size"),
        "{err}"
    );
    assert!(err.contains("did the magnets reach the coils?"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        list(&out_dir).is_empty(),
        "files written: {:?}",
        list(&out_dir)
    );
}

/// Equilibrium without a bracket, both ways: too slow (lift below the weight at the smallest
/// gap) and a range that stops short of the root (lift above the weight at its largest gap).
#[test]
fn equilibrium_without_a_bracket_is_an_outcome_with_a_message() {
    sequential();
    let m = model();
    let slow = equilibrium_gap(&m, 0.5, 0.05, 0.5);
    let Equilibrium::LiftBelowWeight {
        lift_at_min_gap,
        weight,
    } = slow
    else {
        panic!("{slow:?}")
    };
    assert!(lift_at_min_gap < weight && (weight - 6000.0 * 9.81).abs() < 1e-6);
    let msg = slow.message(0.05, 0.5);
    assert!(
        msg.starts_with("no equilibrium in the gap range [0.05, 0.5] m")
            && msg.contains("below the weight"),
        "{msg}"
    );
    // At 10 m/s the equilibrium is at 0.152 m: a range [0.05, 0.1] lies below it.
    let short = equilibrium_gap(&m, 10.0, 0.05, 0.1);
    let Equilibrium::LiftAboveWeight {
        lift_at_max_gap,
        weight,
    } = short
    else {
        panic!("{short:?}")
    };
    assert!(lift_at_max_gap > weight);
    assert!(short
        .message(0.05, 0.1)
        .contains("at the largest gap exceeds the weight"));
    // The stability route carries it as the point's outcome.
    let p = stability_point(&m, 10.0, (0.05, 0.1), Method::Hill);
    assert!(
        matches!(&p.outcome, Outcome::NoEquilibrium { reason } if reason.contains("exceeds the weight")),
        "{:?}",
        p.outcome
    );
    assert_eq!(p.gap_m, None);
}

/// The equilibrium command prints the outcome and its message in JSON.
#[test]
fn equilibrium_command_gives_the_outcome_and_message() {
    let out = bin()
        .args(["equilibrium", "--speed", "0.5", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "lift_below_weight");
    let msg = v["message"].as_str().unwrap();
    assert!(msg.contains("no equilibrium in the gap range"), "{msg}");
}

/// Hill root not converged: a start the secant iteration cannot use (non-finite) ends in
/// `StabilityError::HillNotConverged` after the iteration budget, whose message says so; the
/// stability routes turn every such error into a `failed` outcome with this message.
#[test]
fn hill_root_not_converged_is_an_error_with_a_message() {
    sequential();
    let m = model();
    let gap = equilibrium_gap(&m, 10.0, 0.05, 0.5).gap().unwrap();
    let res = hill_modes(&m, 10.0, gap, 2, Some(Complex64::new(f64::NAN, 0.0)), 10.0);
    match res {
        Err(e @ StabilityError::HillNotConverged { .. }) => {
            assert!(
                e.to_string()
                    .starts_with("Hill root not converged after 60 iterations"),
                "{e}"
            );
            let failed = Outcome::Failed {
                message: e.to_string(),
            };
            let json = serde_json::to_value(&failed).unwrap();
            assert_eq!(json["outcome"], "failed");
            assert!(json["message"].as_str().unwrap().contains("not converged"));
        }
        other => panic!("expected HillNotConverged, got {other:?}"),
    }
    // The same route from its usual start converges (the failure is the start's).
    assert!(hill_modes(&m, 10.0, gap, 2, None, 10.0).is_ok());
}

/// Ambiguous mode identification, provoked physically, and its opposite.
/// - Just past critical damping of the heave (added damping 1.5e5 N s/m ≈ 2 sqrt(k m) at
///   10 m/s) the two real heave exponents lie close and both eigenvectors are heave: an
///   overdamped split pair, one motion. The least-damped member is reported (ζ = 1, real,
///   Re λ > the partner's) and is not ambiguous (issue 15: the partner is no rival).
/// - At 2.3 m/s on the default case a real mode (frequency Ω in its eigenfunction) and the
///   complex heave pair share the heave energy (runner-up participation 0.68 of the winner's,
///   above `AMBIGUITY_RATIO` = 0.5): the point keeps its modes, flagged with the reason; the
///   stability CSV says `ambiguous = yes`. Well away from it (10 m/s) the flag is off.
#[test]
fn nearly_coalescing_heave_exponents_are_an_ambiguous_identification() {
    sequential();
    let damped = Case::default_case()
        .with_field("vehicle.added_damping_n_s_m", 1.5e5)
        .unwrap();
    let p = stability_point(
        &Maglev::from_case(&damped),
        10.0,
        (0.05, 0.5),
        Method::Floquet,
    );
    let m = p.least_damped().expect("modes");
    assert!(
        !m.ambiguous && m.zeta == 1.0 && m.exponent_im == 0.0,
        "{m:?}"
    );
    assert!(m.runner_up < AMBIGUITY_RATIO * m.participation, "{m:?}");
    let low = stability_point(&model(), 2.3, (0.05, 0.5), Method::Floquet);
    let m = low.least_damped().expect("modes");
    assert!(m.ambiguous, "{m:?}");
    assert!(m.runner_up > AMBIGUITY_RATIO * m.participation);
    assert!(
        m.ambiguity
            .as_deref()
            .unwrap_or("")
            .contains("identification"),
        "{m:?}"
    );
    let plain = stability_point(&model(), 10.0, (0.05, 0.5), Method::Floquet);
    assert!(!plain.least_damped().unwrap().ambiguous);
    let case = Case::default_case();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("default.toml");
    std::fs::write(&file, toml::to_string(&case).unwrap()).unwrap();
    // Through the command: the CSV row carries the flag.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("damped.toml");
    std::fs::write(&file, toml::to_string(&case).unwrap()).unwrap();
    let out = bin()
        .arg("stability")
        .arg(&file)
        .args(["--speeds", "2.3", "--out"])
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("o/stability.csv")).unwrap();
    let row = csv.lines().nth(1).unwrap();
    assert!(row.contains(",yes,"), "{row}");
}

/// A one-field problem small enough for a test: pole pitch at 10 m/s and 0.15 m.
fn small_problem() -> Problem {
    let field = DesignField {
        name: "magnets.pole_pitch_m".into(),
        lo: 1.6,
        hi: 2.2,
    };
    Problem::new(&Case::default_case(), vec![field], vec![10.0], 0.15).unwrap()
}

/// Clarabel subproblem not solved: one interior-point iteration cannot solve the SOCP; the
/// run stops with `subproblem_failed`, the status `MaxIterations` is in its history, and the
/// result says not all subproblems were solved.
#[test]
fn clarabel_iteration_limit_stops_the_run_as_subproblem_failed() {
    sequential();
    let p = small_problem();
    let settings = Settings {
        starts: 1,
        max_iterations: 5,
        clarabel_max_iterations: 1,
        ..Settings::default()
    };
    let r = optimize(&p, &settings).unwrap();
    let run = &r.runs[0];
    assert_eq!(run.stop, StopReason::SubproblemFailed);
    assert_eq!(run.history.len(), 1, "the first subproblem stops the run");
    assert_eq!(run.history[0].step.status, "MaxIterations");
    assert!(!run.history[0].step.solved && !r.all_subproblems_solved);
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["runs"][0]["stop"], "subproblem_failed");
    // With Clarabel's default limit the same start solves its subproblems.
    let ok = optimize(
        &p,
        &Settings {
            starts: 1,
            max_iterations: 2,
            ..Settings::default()
        },
    )
    .unwrap();
    assert!(ok.all_subproblems_solved && ok.runs[0].stop != StopReason::SubproblemFailed);
}

/// The optimiser's outputs carry the stop reason and Clarabel's status.
#[test]
fn optimize_command_reports_an_unsolved_subproblem() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args([
            "optimize",
            "--vary",
            "magnets.pole_pitch_m=1.6:2.2",
            "--gap",
            "0.15",
        ])
        .args([
            "--starts",
            "1",
            "--landscape",
            "0",
            "--clarabel-max-iterations",
            "1",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("run 0: stopped, Clarabel did not solve subproblem 0 (status MaxIterations)"),
        "{err}"
    );
    assert!(err.contains("all solved: false"), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("optimize.json")).unwrap())
            .unwrap();
    assert_eq!(json["result"]["runs"][0]["stop"], "subproblem_failed");
    let csv = std::fs::read_to_string(dir.path().join("history.csv")).unwrap();
    assert!(csv.contains("MaxIterations"), "{csv}");
}

// ---------------------------------------------------------------- output safety

fn list(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn forces_into(out: &Path) -> std::process::Output {
    bin()
        .args(["forces", "--speeds", "10,20", "--out"])
        .arg(out)
        .output()
        .unwrap()
}

/// An output directory that cannot be created (its parent is a regular file; this stops root
/// too, unlike permissions) and one under /dev/full: exit code 1, a message naming the path.
#[test]
fn unwritable_output_directories_give_exit_1_and_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain-file");
    std::fs::write(&file, b"x").unwrap();
    for target in [
        file.join("out"),
        file.clone(),
        PathBuf::from("/dev/full/out"),
        PathBuf::from("/proc/version/out"),
    ] {
        let out = forces_into(&target);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{}: {err}", target.display());
        assert!(err.contains(&target.display().to_string()), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert_eq!(
        std::fs::read(&file).unwrap(),
        b"x",
        "the file in the way was changed"
    );
}

/// A tiny tmpfs (64 kB; mounting needs root and CAP_SYS_ADMIN, else the test is skipped):
/// the figures do not fit. Exit 1 naming the file, the previous files of the directory intact
/// (none of the new set is renamed into place), and no temporary files left.
#[test]
fn full_disk_gives_exit_1_and_keeps_the_previous_files() {
    let dir = tempfile::tempdir().unwrap();
    let mnt = dir.path().join("tiny");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&mnt)
        .output()
        .is_ok_and(|o| o.status.success());
    if !mounted {
        eprintln!("skipped: cannot mount a tmpfs here");
        return;
    }
    struct Unmount<'a>(&'a Path);
    impl Drop for Unmount<'_> {
        fn drop(&mut self) {
            let _ = Command::new("umount").arg(self.0).status();
        }
    }
    let _guard = Unmount(&mnt);
    let old = ["forces.csv", "forces.svg", "ripple.png"];
    for f in old {
        std::fs::write(mnt.join(f), format!("previous {f}")).unwrap();
    }
    let out = forces_into(&mnt);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(&mnt.display().to_string()), "{err}");
    assert_eq!(list(&mnt), old.to_vec(), "new or temporary files left");
    for f in old {
        assert_eq!(
            std::fs::read_to_string(mnt.join(f)).unwrap(),
            format!("previous {f}"),
            "{f} overwritten"
        );
    }
}

/// A second run into a directory replaces the whole set; a failing one (a target that is a
/// directory cannot be replaced) leaves every previous file as it was.
#[test]
fn a_failure_midway_never_half_overwrites_an_existing_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    assert!(forces_into(&out_dir).status.success());
    let before: Vec<(String, Vec<u8>)> = list(&out_dir)
        .into_iter()
        .map(|f| (f.clone(), std::fs::read(out_dir.join(&f)).unwrap()))
        .collect();
    assert_eq!(before.len(), 5, "{before:?}");
    // The last file of the set, ripple.png, cannot be replaced: a non-empty directory of its name.
    std::fs::remove_file(out_dir.join("ripple.png")).unwrap();
    std::fs::create_dir(out_dir.join("ripple.png")).unwrap();
    std::fs::write(out_dir.join("ripple.png").join("keep"), b"k").unwrap();
    let out = bin()
        .args(["forces", "--speeds", "30,40", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("ripple.png"), "{err}");
    for (f, bytes) in &before {
        if f != "ripple.png" {
            assert_eq!(
                &std::fs::read(out_dir.join(f)).unwrap(),
                bytes,
                "{f} changed by the failed run"
            );
        }
    }
    assert_eq!(list(&out_dir), list_names(&before), "temporary files left");
}

fn list_names(files: &[(String, Vec<u8>)]) -> Vec<String> {
    files.iter().map(|f| f.0.clone()).collect()
}

// ---------------------------------------------------------------- physical sanity

proptest! {
    // 24 steady states (~5-20 ms each); seed and failures in
    // tests/hardening.proptest-regressions.
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Drag is dissipation (`F_d v = mean Σ R i² >= 0`): never negative at any steady speed,
    /// gap and geometry; a sign error in the force or the flux derivative would break it.
    #[test]
    fn steady_drag_is_never_negative(
        speed in 0.5f64..150.0,
        gap in 0.06f64..0.4,
        length in 0.3f64..0.8,
        pitch in 1.0f64..2.6,
        count in 1usize..4,
    ) {
        let case = Case::default_case()
            .with_field("guideway.coil_length_m", length)
            .and_then(|c| c.with_field("magnets.pole_pitch_m", pitch.max(1.5)))
            .and_then(|c| c.with_field("magnets.count", count as f64))
            .unwrap();
        let s = steady_spectral(&Maglev::from_case(&case), speed, gap);
        let drag = s.mean_drag();
        // Round-off floor: 1e-9 of the lift (the energy balance closes to 1e-12 relative).
        prop_assert!(drag >= -1e-9 * s.mean_lift().abs(), "drag {drag} N at {speed} m/s, gap {gap} m");
        prop_assert!(drag > 0.0, "drag {drag} N is not positive");
    }
}

/// Every time-domain result reports its energy-balance residual: `simulate`'s summary.json
/// has `energy_residual`, small for a well-resolved run (the residual is the run's check).
#[test]
fn simulate_summary_reports_the_energy_residual() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args([
            "simulate",
            "--speed",
            "20",
            "--initial-gap",
            "0.16",
            "--duration",
            "0.3",
            "--json",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(v, file);
    let r = v["energy_residual"].as_f64().expect("energy_residual");
    // DOP853 at the default rtol closes the balance to ~1e-9 relative; 1e-6 is a loose bound.
    assert!(r.is_finite() && r.abs() < 1e-6, "{r}");
}
