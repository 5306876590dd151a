//! The integration loop: step-size control, the initial step, and delivery of results either
//! at requested output times or step by step.
use std::ops::ControlFlow;

use super::dense::{interpolate, DenseStep};
use super::stepper::Workspace;
use super::{OdeError, OdeSystem, Options, Stats};

/// Safety factor of the step-size controller (Hairer's `SAFE`).
const SAFE: f64 = 0.9;
/// Largest step reduction factor per step (Hairer's `FAC1`).
const FAC_MIN: f64 = 0.333;
/// Largest step growth factor per step (Hairer's `FAC2`).
const FAC_MAX: f64 = 6.0;
/// Controller exponent, `1/8` for the 8th-order method. Hairer's default `BETA = 0` is used,
/// i.e. no PI (Lund) stabilisation, so the previous error does not enter.
const EXPO: f64 = 1.0 / 8.0;

/// Integrates `sys` from `t0` to `t1`; `y` holds $y(t_0)$ on entry and $y(t_1)$ on return.
///
/// `observer(t, y(t))` is called for every entry of `output_times`, in order, with values
/// from the dense output (exact step end points where they coincide). Output times must lie
/// between `t0` and `t1` and be sorted in the direction of integration; a time equal to `t0`
/// is reported with the initial value. Steps without an output time skip the dense-output
/// stages. No allocation happens inside the step loop.
#[track_caller]
pub fn integrate<S: OdeSystem>(
    sys: &mut S,
    t0: f64,
    y: &mut [f64],
    t1: f64,
    opts: &Options,
    output_times: &[f64],
    observer: impl FnMut(f64, &[f64]),
) -> Result<Stats, OdeError> {
    let dir = if t1 >= t0 { 1.0 } else { -1.0 };
    let sorted = output_times.windows(2).all(|w| (w[1] - w[0]) * dir >= 0.0);
    let inside = output_times
        .iter()
        .all(|&t| (t - t0) * dir >= 0.0 && (t1 - t) * dir >= 0.0);
    assert!(
        sorted && inside,
        "integrate: output times must be sorted and within [t0, t1]"
    );
    let mut sink = Outputs {
        times: output_times,
        next: 0,
        dir,
        buf: vec![0.0; y.len()],
        observer,
    };
    while sink.next < output_times.len() && output_times[sink.next] == t0 {
        (sink.observer)(t0, y);
        sink.next += 1;
    }
    run(sys, t0, y, t1, opts, &mut sink)
}

/// Integrates `sys` from `t0` to `t1` (`y` in: initial value, out: final value), calling
/// `on_step` after every accepted step with its interpolant. Returning
/// [`ControlFlow::Break`] stops the integration; [`Stats::t`] then tells where.
pub fn integrate_steps<S: OdeSystem>(
    sys: &mut S,
    t0: f64,
    y: &mut [f64],
    t1: f64,
    opts: &Options,
    on_step: impl FnMut(&DenseStep<'_>) -> ControlFlow<()>,
) -> Result<Stats, OdeError> {
    run(sys, t0, y, t1, opts, &mut Steps(on_step))
}

/// Receiver of accepted steps.
trait StepSink {
    /// Whether the step from `t_start` to `t_end` needs its dense output.
    fn wants_dense(&self, t_start: f64, t_end: f64) -> bool;
    /// Consumes an accepted step.
    fn accept(&mut self, step: &DenseStep<'_>) -> ControlFlow<()>;
}

/// Delivers the solution at a sorted list of output times.
struct Outputs<'a, F> {
    times: &'a [f64],
    next: usize,
    dir: f64,
    buf: Vec<f64>,
    observer: F,
}

impl<F: FnMut(f64, &[f64])> StepSink for Outputs<'_, F> {
    fn wants_dense(&self, _t_start: f64, t_end: f64) -> bool {
        self.times
            .get(self.next)
            .is_some_and(|&t| (t_end - t) * self.dir > 0.0)
    }

    fn accept(&mut self, step: &DenseStep<'_>) -> ControlFlow<()> {
        while let Some(&t) = self.times.get(self.next) {
            if (step.t_end() - t) * self.dir < 0.0 {
                break;
            }
            if t == step.t_end() {
                (self.observer)(t, step.y_end());
            } else {
                interpolate(step.cont, (t - step.t_start) / step.h, &mut self.buf);
                (self.observer)(t, &self.buf);
            }
            self.next += 1;
        }
        ControlFlow::Continue(())
    }
}

/// Hands every step to a user callback.
struct Steps<F>(F);

impl<F: FnMut(&DenseStep<'_>) -> ControlFlow<()>> StepSink for Steps<F> {
    fn wants_dense(&self, _t_start: f64, _t_end: f64) -> bool {
        true
    }

    fn accept(&mut self, step: &DenseStep<'_>) -> ControlFlow<()> {
        (self.0)(step)
    }
}

/// Checks the tolerances.
fn validate(opts: &Options) -> Result<(), OdeError> {
    let ok = opts.rtol.is_finite()
        && opts.atol.is_finite()
        && opts.rtol > 10.0 * f64::EPSILON
        && opts.atol >= 0.0;
    if ok {
        Ok(())
    } else {
        Err(OdeError::InvalidTolerance {
            rtol: opts.rtol,
            atol: opts.atol,
        })
    }
}

/// The step loop shared by [`integrate`] and [`integrate_steps`].
#[track_caller]
fn run<S: OdeSystem, K: StepSink>(
    sys: &mut S,
    t0: f64,
    y: &mut [f64],
    t1: f64,
    opts: &Options,
    sink: &mut K,
) -> Result<Stats, OdeError> {
    assert_eq!(
        y.len(),
        sys.dim(),
        "ode: state length differs from OdeSystem::dim()"
    );
    validate(opts)?;
    let mut stats = Stats {
        t: t0,
        ..Stats::default()
    };
    if t1 == t0 {
        return Ok(stats);
    }
    let dir = (t1 - t0).signum();
    let h_max = opts.h_max.min((t1 - t0).abs());
    let mut ws = Workspace::new(y.len());
    sys.rhs(t0, y, ws.k0_mut());
    stats.rhs_evals += 1;
    let mut h = if opts.h_init > 0.0 {
        opts.h_init.min(h_max) * dir
    } else {
        initial_step(sys, &ws, t0, y, dir, h_max, opts, &mut stats)
    };
    let (mut t, mut rejected_last) = (t0, false);
    let mut memory = StepMemory::default();
    loop {
        step_guard(&stats, opts, t, h)?;
        let last = (t + 1.01 * h - t1) * dir >= 0.0;
        if last {
            h = t1 - t;
        }
        let err = ws.attempt(sys, t, h, y, opts.rtol, opts.atol);
        stats.rhs_evals += 11;
        let fac11 = if opts.step_memory {
            memory.factor(err, h)
        } else {
            err.powf(EXPO)
        };
        if err <= 1.0 {
            ws.eval_fsal(sys, t, h);
            stats.rhs_evals += 1;
            let t_new = if last { t1 } else { t + h };
            if sink.wants_dense(t, t_new) {
                ws.prepare_dense(sys, t, h, y);
                stats.rhs_evals += 3;
            }
            let step = DenseStep {
                t_start: t,
                h,
                y_end: &ws.y_new,
                cont: &ws.cont,
            };
            let flow = sink.accept(&step);
            y.copy_from_slice(&ws.y_new);
            ws.shift_fsal();
            t = t_new;
            stats.accepted += 1;
            stats.h_last = h;
            stats.t = t;
            if last || flow.is_break() {
                return Ok(stats);
            }
            h = accepted_next_step(fac11, h, h_max, rejected_last) * dir;
            rejected_last = false;
        } else {
            h /= (1.0 / FAC_MIN).min(fac11 / SAFE);
            rejected_last = true;
            stats.rejected += 1;
        }
    }
}

/// The largest error constant `c = err^(1/8) / |h|` met so far ([`Options::step_memory`]).
#[derive(Default)]
struct StepMemory {
    c_max: f64,
}

impl StepMemory {
    /// The error factor `err^(1/8)` the controller uses for the attempt `h` with error `err`:
    /// `c_max |h|` after updating `c_max` (at least the attempt's own); a non-finite error
    /// keeps its own factor (the step is cut by the largest reduction).
    fn factor(&mut self, err: f64, h: f64) -> f64 {
        let fac = err.powf(EXPO);
        if !fac.is_finite() {
            return fac;
        }
        self.c_max = self.c_max.max(fac / h.abs());
        self.c_max * h.abs()
    }
}

/// The step loop's limits: the step budget and the smallest step.
fn step_guard(stats: &Stats, opts: &Options, t: f64, h: f64) -> Result<(), OdeError> {
    let steps = stats.accepted + stats.rejected;
    if steps >= opts.max_steps {
        return Err(OdeError::TooManySteps { t, steps });
    }
    if h.abs() <= opts.h_min.max(10.0 * f64::EPSILON * t.abs()) || !h.is_finite() {
        return Err(OdeError::StepSizeTooSmall { t, h });
    }
    Ok(())
}

/// Size of the step after an accepted step `h` with error factor `fac11 = err^EXPO` (Hairer's
/// controller: growth limited to `FAC_MAX`, none right after a rejection), at most `h_max`.
fn accepted_next_step(fac11: f64, h: f64, h_max: f64, rejected_last: bool) -> f64 {
    let fac = (fac11 / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
    let h_new = (h / fac).abs().min(h_max);
    if rejected_last {
        h_new.min(h.abs())
    } else {
        h_new
    }
}

/// Hairer's `HINIT`: a first guess from $\|y_0\|/\|f_0\|$, refined by an estimate of the
/// second derivative so that $h^8 \max(\|f'\|, \|f\|) \approx 0.01$ (weighted norms).
#[allow(clippy::too_many_arguments)]
fn initial_step<S: OdeSystem>(
    sys: &mut S,
    ws: &Workspace,
    t0: f64,
    y0: &[f64],
    dir: f64,
    h_max: f64,
    opts: &Options,
    stats: &mut Stats,
) -> f64 {
    let f0 = ws.k0();
    let sc = |i: usize| opts.atol + opts.rtol * y0[i].abs();
    let dnf: f64 = (0..y0.len()).map(|i| (f0[i] / sc(i)).powi(2)).sum();
    let dny: f64 = (0..y0.len()).map(|i| (y0[i] / sc(i)).powi(2)).sum();
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max) * dir;
    let y1: Vec<f64> = y0.iter().zip(f0).map(|(y, f)| y + h * f).collect();
    let mut f1 = vec![0.0; y0.len()];
    sys.rhs(t0 + h, &y1, &mut f1);
    stats.rhs_evals += 1;
    let der2: f64 = (0..y0.len())
        .map(|i| ((f1[i] - f0[i]) / sc(i)).powi(2))
        .sum::<f64>()
        .sqrt();
    let der12 = (der2 / h.abs()).max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h.abs() * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(EXPO)
    };
    (100.0 * h.abs()).min(h1).min(h_max) * dir
}
