//! Tests of the DOP853 integrator on problems with known solutions (see `reference`).
use std::f64::consts::PI;
use std::ops::ControlFlow;

use super::reference::*;
use super::*;

/// Integrates from `t0` to `t1` with no output times, returning the final state and stats.
fn solve<S: OdeSystem>(
    sys: &mut S,
    y0: &[f64],
    t0: f64,
    t1: f64,
    opts: &Options,
) -> (Vec<f64>, Stats) {
    let mut y = y0.to_vec();
    let stats = integrate(sys, t0, &mut y, t1, opts, &[], |_, _| {}).expect("integration failed");
    (y, stats)
}

/// Largest componentwise difference of two slices.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn exponential_decay_forward_and_backward() {
    let mut sys = Decay { k: 2.0 };
    let opts = Options::with_tol(1e-12, 1e-14);
    let (y, stats) = solve(&mut sys, &[1.0], 0.0, 5.0, &opts);
    // Global error of DOP853 is of the order of the tolerance; 100 rtol leaves a margin.
    let exact = (-10.0_f64).exp();
    assert!(
        ((y[0] - exact) / exact).abs() < 100.0 * opts.rtol,
        "{} vs {exact}",
        y[0]
    );
    assert_eq!(stats.t, 5.0);
    // Backwards from t = 5 recovers the initial value.
    let (y0, _) = solve(&mut sys, &y, 5.0, 0.0, &opts);
    assert!((y0[0] - 1.0).abs() < 100.0 * opts.rtol, "{}", y0[0]);
}

#[test]
fn oscillator_fixed_step_order_is_eight() {
    // Huge tolerances accept every step; h_init = h_max = T/N makes the step fixed.
    let mut sys = Oscillator { omega: 1.0 };
    let err_for = |sys: &mut Oscillator, n: usize| {
        let h = 2.0 * PI / n as f64;
        let opts = Options {
            rtol: 1e3,
            atol: 1e3,
            h_init: h,
            h_max: h,
            ..Options::default()
        };
        let (y, stats) = solve(sys, &[1.0, 0.0], 0.0, 2.0 * PI, &opts);
        assert_eq!(stats.accepted, n);
        max_diff(&y, &sys.exact(2.0 * PI))
    };
    let (e1, e2) = (err_for(&mut sys, 16), err_for(&mut sys, 32));
    let order = (e1 / e2).log2();
    // Observed order within half an order of the theoretical 8 (errors far above rounding).
    assert!(
        (order - 8.0).abs() < 0.5,
        "observed order {order} ({e1:e}, {e2:e})"
    );
}

#[test]
fn oscillator_error_follows_tolerance() {
    let mut sys = Oscillator { omega: 1.0 };
    let t1 = 20.0 * PI;
    let mut prev = f64::INFINITY;
    for tol in [1e-5, 1e-7, 1e-9, 1e-11] {
        let (y, _) = solve(&mut sys, &[1.0, 0.0], 0.0, t1, &Options::with_tol(tol, tol));
        let err = max_diff(&y, &sys.exact(t1));
        // Ten periods: the global error measured is about 10 tol (tolerance proportionality);
        // bound 100 tol, and it must shrink with tol.
        assert!(err < 1e2 * tol, "tol {tol:e}: err {err:e}");
        assert!(err < prev, "tol {tol:e}: err {err:e} not below {prev:e}");
        prev = err;
    }
}

#[test]
fn lotka_volterra_conserves_invariant() {
    let mut sys = LotkaVolterra {
        alpha: 1.5,
        beta: 1.0,
        delta: 1.0,
        gamma: 3.0,
    };
    let y0 = [1.0, 1.0];
    let lv = sys;
    let v0 = lv.invariant(&y0);
    let mut drift: f64 = 0.0;
    let times: Vec<f64> = (1..=100).map(|i| 0.5 * i as f64).collect();
    let mut y = y0.to_vec();
    let opts = Options::with_tol(1e-12, 1e-12);
    integrate(&mut sys, 0.0, &mut y, 50.0, &opts, &times, |_, yt| {
        drift = drift.max((lv.invariant(yt) - v0).abs());
    })
    .unwrap();
    // About 10 cycles at rtol 1e-12: the invariant drifts by less than 1e-9 (dense output too).
    assert!(drift < 1e-9, "drift {drift:e}");
}

#[test]
fn arenstorf_orbit_closes() {
    let mut sys = Arenstorf;
    let opts = Options::with_tol(1e-12, 1e-12);
    let (y, stats) = solve(&mut sys, &ARENSTORF_Y0, 0.0, ARENSTORF_PERIOD, &opts);
    // The orbit is strongly sensitive (close lunar passages); measured 7e-10 at tol 1e-12,
    // 9e-7 at 1e-10: bound 1e-8.
    assert!(
        max_diff(&y, &ARENSTORF_Y0) < 1e-8,
        "{y:?} after {} steps",
        stats.accepted
    );
}

#[test]
fn dense_output_matches_exact_solution_between_steps() {
    let mut sys = Oscillator { omega: 3.0 };
    let osc = sys;
    let opts = Options::with_tol(1e-10, 1e-10);
    let times: Vec<f64> = (0..=1000).map(|i| 0.01 * i as f64).collect();
    let mut y = vec![1.0, 0.0];
    let (mut err, mut calls) = (0.0_f64, 0);
    let stats = integrate(&mut sys, 0.0, &mut y, 10.0, &opts, &times, |t, yt| {
        err = err.max(max_diff(yt, &osc.exact(t)));
        calls += 1;
    })
    .unwrap();
    assert_eq!(calls, times.len());
    // Far fewer steps than outputs, so most outputs are interpolated.
    assert!(stats.accepted * 5 < times.len(), "{} steps", stats.accepted);
    // Interpolation error is of the order of the local error: 100 tol.
    assert!(err < 1e-8, "dense output error {err:e}");
    assert!(max_diff(&y, &sys.exact(10.0)) < 1e-8);
}

#[test]
fn step_callback_interpolates_and_can_stop() {
    let mut sys = Oscillator { omega: 1.0 };
    let opts = Options::with_tol(1e-10, 1e-10);
    let mut y = vec![1.0, 0.0];
    let mut buf = [0.0; 2];
    let mut worst = 0.0_f64;
    let stats = integrate_steps(&mut sys, 0.0, &mut y, 100.0, &opts, |step| {
        let tm = 0.5 * (step.t_start() + step.t_end());
        step.interpolate(tm, &mut buf);
        worst = worst.max(max_diff(&buf, &Oscillator { omega: 1.0 }.exact(tm)));
        if step.t_end() > 5.0 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert!(stats.t > 5.0 && stats.t < 100.0, "stopped at {}", stats.t);
    assert!(max_diff(&y, &sys.exact(stats.t)) < 1e-8);
    // Midpoints are where the interpolant is least accurate: still 100 tol.
    assert!(worst < 1e-8, "midpoint error {worst:e}");
}

#[test]
fn blow_up_reports_step_size_collapse() {
    let mut y = vec![1.0];
    let res = integrate(
        &mut BlowUp,
        0.0,
        &mut y,
        2.0,
        &Options::default(),
        &[],
        |_, _| {},
    );
    match res {
        // The singularity is at t = 1: the step collapses there (the discrete solution may
        // step a hair past it, since it stays finite; 1e-6 is a loose bound on that).
        Err(OdeError::StepSizeTooSmall { t, h }) => {
            assert!((t - 1.0).abs() < 1e-6, "t = {t}, h = {h:e}");
        }
        other => panic!("expected StepSizeTooSmall, got {other:?}"),
    }
}

#[test]
fn too_many_steps_and_bad_tolerances_are_errors() {
    let mut y = vec![1.0, 0.0];
    let opts = Options {
        max_steps: 10,
        ..Options::with_tol(1e-12, 1e-12)
    };
    let res = integrate(
        &mut Oscillator { omega: 1.0 },
        0.0,
        &mut y,
        100.0,
        &opts,
        &[],
        |_, _| {},
    );
    assert!(
        matches!(res, Err(OdeError::TooManySteps { steps: 10, .. })),
        "{res:?}"
    );
    let bad = Options::with_tol(0.0, 1e-12);
    let res = integrate(
        &mut Oscillator { omega: 1.0 },
        0.0,
        &mut y,
        1.0,
        &bad,
        &[],
        |_, _| {},
    );
    assert!(
        matches!(res, Err(OdeError::InvalidTolerance { .. })),
        "{res:?}"
    );
}

#[test]
fn output_times_at_both_ends_are_exact() {
    let mut sys = Decay { k: 1.0 };
    let mut seen = Vec::new();
    let mut y = vec![1.0];
    let opts = Options::with_tol(1e-10, 1e-12);
    integrate(
        &mut sys,
        0.0,
        &mut y,
        1.0,
        &opts,
        &[0.0, 0.5, 1.0],
        |t, yt| seen.push((t, yt[0])),
    )
    .unwrap();
    assert_eq!(seen.len(), 3);
    assert_eq!(seen[0], (0.0, 1.0));
    assert_eq!(seen[2], (1.0, y[0]));
    assert!((seen[1].1 - (-0.5_f64).exp()).abs() < 1e-9);
}

/// `y' = NaN` from `t = 0.5` on: a right-hand side that stops being finite.
struct NanAfterHalf;
impl OdeSystem for NanAfterHalf {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _y: &[f64], dydt: &mut [f64]) {
        dydt[0] = if t < 0.5 { 1.0 } else { f64::NAN };
    }
}

/// Stiff linear decay `y' = -λ (y - cos t)`, λ = 1e7: the explicit method's stability limit
/// (|h λ| ≲ 6) needs ~1.7e6 steps per unit time.
struct Stiff;
impl OdeSystem for Stiff {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = -1e7 * (y[0] - t.cos());
    }
}

#[test]
fn non_finite_right_hand_side_collapses_the_step_without_looping() {
    let mut y = vec![0.0];
    let res = integrate(
        &mut NanAfterHalf,
        0.0,
        &mut y,
        1.0,
        &Options::default(),
        &[],
        |_, _| {},
    );
    // Every attempt past t = 0.5 is rejected and the step shrinks 6-fold each time: the
    // collapse is reported at t <= 0.5 (the last accepted time), long before max_steps.
    match res {
        Err(OdeError::StepSizeTooSmall { t, h }) => {
            assert!(t <= 0.5 && t > 0.4, "t = {t}, h = {h:e}");
        }
        other => panic!("expected StepSizeTooSmall, got {other:?}"),
    }
}

#[test]
fn stiff_problem_exhausts_the_step_budget_with_an_error() {
    let mut y = vec![1.0];
    let res = integrate(
        &mut Stiff,
        0.0,
        &mut y,
        10.0,
        &Options::default(),
        &[],
        |_, _| {},
    );
    match res {
        // 1e5 attempts reach t ~ 1e5 * 6e-7 = 0.06 (the stability limit), far from t1 = 10.
        Err(OdeError::TooManySteps { t, steps }) => {
            assert_eq!(steps, Options::default().max_steps);
            assert!(t < 1.0, "t = {t}");
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
}

#[test]
fn non_finite_end_times_are_errors_not_hangs() {
    for t1 in [f64::NAN, f64::INFINITY] {
        let mut y = vec![1.0, 0.0];
        let opts = Options {
            max_steps: 1000,
            ..Options::default()
        };
        let res = integrate(
            &mut Oscillator { omega: 1.0 },
            0.0,
            &mut y,
            t1,
            &opts,
            &[],
            |_, _| {},
        );
        assert!(
            matches!(
                res,
                Err(OdeError::StepSizeTooSmall { .. } | OdeError::TooManySteps { .. })
            ),
            "t1 = {t1}: {res:?}"
        );
    }
}

/// A rotation at the periodic rate `ω(t) = 1 + 0.8 sin(5 t)`: `y = R(θ(t)) y0` with
/// `θ = t + 0.16 (1 - cos 5t)`. Its error constant oscillates with the rate, as the
/// monodromy's does with the coil passages.
struct PulsedRotation;

impl OdeSystem for PulsedRotation {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let w = 1.0 + 0.8 * (5.0 * t).sin();
        dydt[0] = -w * y[1];
        dydt[1] = w * y[0];
    }
}

#[test]
fn step_memory_keeps_the_accuracy_with_fewer_rejections() {
    let t1 = 4.0 * PI;
    let theta = t1 + 0.16 * (1.0 - (5.0 * t1).cos());
    let exact = [theta.cos(), theta.sin()];
    let tol = 1e-10;
    let plain = Options::with_tol(tol, tol);
    let memory = Options {
        step_memory: true,
        ..plain
    };
    let (y_plain, s_plain) = solve(&mut PulsedRotation, &[1.0, 0.0], 0.0, t1, &plain);
    let (y_mem, s_mem) = solve(&mut PulsedRotation, &[1.0, 0.0], 0.0, t1, &memory);
    let (e_plain, e_mem) = (max_diff(&y_plain, &exact), max_diff(&y_mem, &exact));
    // The memory only shortens steps: its error is at most the plain controller's bound
    // (100 tol, as in `oscillator_error_follows_tolerance`).
    assert!(
        e_mem < 1e2 * tol,
        "memory: err {e_mem:e} (plain {e_plain:e})"
    );
    assert!(
        s_mem.rejected < s_plain.rejected,
        "rejections: memory {} vs plain {}",
        s_mem.rejected,
        s_plain.rejected
    );
    // Here the rate swings 9x over 0.4 time units, so the memory's steps stay at the worst
    // error constant: measured 153 accepted, 0 rejected (1838 evaluations) against 133 and 20
    // (1818). It pays on one period (the monodromy), not over many; bound +10 %.
    assert!(
        s_mem.rhs_evals * 10 <= s_plain.rhs_evals * 11,
        "{s_mem:?} vs {s_plain:?}"
    );
}
