//! Adaptive explicit integration of $y' = f(t, y)$: the Dormand–Prince 8(5,3) method
//! (`DOP853`) with error control and 7th-order dense output.
//!
//! # Method
//! Each step of size $h$ takes twelve stages to an 8th-order solution $y_{n+1}$. The local
//! error is measured with Hairer's combined 5th/3rd-order estimate (see the `stepper` module),
//! scaled componentwise by $\mathrm{atol} + \mathrm{rtol}\max(|y_n|, |y_{n+1}|)$; a step is
//! accepted when the scaled RMS error $\mathrm{err} \le 1$. The next step is
//! $h_{new} = h / \mathrm{clamp}(\mathrm{err}^{1/8} / 0.9,\ 1/6,\ 1/0.333)$ (Hairer's
//! controller with $\beta = 0$), not growing right after a rejection, and bounded by
//! [`Options::h_max`]. The initial step follows Hairer's `HINIT` unless
//! [`Options::h_init`] is given. Output at requested times comes from the dense output
//! (module `dense`), costing three extra right-hand-side evaluations in the steps that
//! contain an output time. The method is explicit: it suits the non-stiff problems of this
//! crate (the circuit time constants are long compared with the coil-passing period).
//!
//! Step memory ([`Options::step_memory`]). Writing a step's error as $\mathrm{err} = (c h)^8$,
//! the controller above aims at the last step's $c$; with the memory it aims at the largest
//! $c$ of the integration so far, so it never grows a step into an error constant it has
//! already met. Over one period of a periodic linear system (the monodromy) $c$ oscillates
//! by up to 10x from step to step and the plain controller rejects 25-50 % of its attempts;
//! with the memory the steps settle at the period's worst $c$. Acceptance is unchanged
//! (`err <= 1`). Not for transients, where an early large $c$ would keep every later step small.
//!
//! Integration may run backwards (`t1 < t0`). Stiffness detection of the original code is
//! not implemented.
//!
//! # Failures
//! Returned as [`OdeError`], never a panic: a step size below [`Options::h_min`] or below
//! rounding level at the current time ([`OdeError::StepSizeTooSmall`], e.g. a solution
//! blowing up), more than [`Options::max_steps`] steps ([`OdeError::TooManySteps`]), or
//! invalid tolerances. Shape mismatches (a `y0` whose length is not [`OdeSystem::dim`],
//! unsorted output times) are programmer errors and panic.
//!
//! Reference: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*,
//! 2nd ed., Springer 1993, Sections II.4, II.6, II.10.

mod dense;
mod driver;
pub(crate) mod simd;
mod stepper;
mod tableau;

pub mod reference;
#[cfg(test)]
mod tests;

pub use dense::DenseStep;
pub use driver::{integrate, integrate_steps};

/// A first-order system $y' = f(t, y)$ of fixed dimension.
pub trait OdeSystem {
    /// Dimension of the state vector.
    fn dim(&self) -> usize;
    /// Writes $f(t, y)$ into `dydt` (both slices have length [`Self::dim`]).
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);
}

/// Integrator settings: tolerances and step-size limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance (must exceed `10 * f64::EPSILON`).
    pub rtol: f64,
    /// Absolute tolerance (must be non-negative; `rtol` and `atol` apply to every component).
    pub atol: f64,
    /// Maximum number of step attempts (accepted plus rejected) before giving up.
    pub max_steps: usize,
    /// Initial step size; `0.0` selects it automatically (Hairer's `HINIT`).
    pub h_init: f64,
    /// Largest step size allowed (`f64::INFINITY`: the whole interval).
    pub h_max: f64,
    /// Smallest step size allowed before [`OdeError::StepSizeTooSmall`] is reported.
    /// Independently of it, a step below `10 eps |t|` is always reported.
    pub h_min: f64,
    /// Propose steps from the largest error constant met so far instead of the last step's
    /// (module docs, "Step memory"). Default `false`.
    pub step_memory: bool,
}

impl Default for Options {
    /// `rtol = 1e-8`, `atol = 1e-10`, 100 000 steps, automatic initial step, no step limits.
    fn default() -> Self {
        Options {
            rtol: 1e-8,
            atol: 1e-10,
            max_steps: 100_000,
            h_init: 0.0,
            h_max: f64::INFINITY,
            h_min: 0.0,
            step_memory: false,
        }
    }
}

impl Options {
    /// Default options with the given relative and absolute tolerances.
    pub fn with_tol(rtol: f64, atol: f64) -> Self {
        Options {
            rtol,
            atol,
            ..Options::default()
        }
    }
}

/// Work counts and final state of a successful integration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Time reached: `t1`, unless a step callback stopped the integration earlier.
    pub t: f64,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected step attempts.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Size of the last accepted step (signed).
    pub h_last: f64,
}

/// Numerical failures of the integrator.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum OdeError {
    /// The step size fell below `h_min` or rounding level at time `t`: the solution is
    /// probably singular there (or the problem is stiff, or the right-hand side non-finite).
    #[error("step size {h:e} too small at t = {t}")]
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// Step size that was about to be tried.
        h: f64,
    },
    /// More than `max_steps` step attempts were needed.
    #[error("more than {steps} steps needed; stopped at t = {t}")]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// Step attempts made.
        steps: usize,
    },
    /// Tolerances outside the allowed range (`rtol > 10 eps`, `atol >= 0`, both finite).
    #[error("invalid tolerances rtol = {rtol:e}, atol = {atol:e}")]
    InvalidTolerance {
        /// Relative tolerance given.
        rtol: f64,
        /// Absolute tolerance given.
        atol: f64,
    },
}
