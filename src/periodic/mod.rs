//! Linear systems with periodic coefficients, $x' = A(t)\,x$ with $A(t + T) = A(t)$ real
//! $n \times n$: monodromy matrix, Floquet multipliers and exponents, and Hill's method.
//!
//! This module knows nothing about maglev; the stability layer builds a [`PeriodicSystem`]
//! from the linearised vehicle–guideway equations and passes the coil-index shift as the
//! post-map $S$ of [`monodromy`].
//!
//! # Floquet route
//! The fundamental matrix $\Phi$ solves $\Phi' = A(t)\Phi$, $\Phi(0) = I$; it is integrated
//! over one period with DOP853 (module `ode`), piecewise between the
//! [`PeriodicSystem::breakpoints`] where $A$ jumps. The monodromy is $M = S\,\Phi(T)$ for an
//! optional fixed map $S$ (identity when absent). Its eigenvalues are the Floquet multipliers
//! $\mu$, and every solution is a combination of $e^{\lambda t} p(t)$ with $p$ periodic and
//! $\mu = e^{\lambda T}$ (for $S \ne I$: periodic up to the shift). The exponents are defined
//! modulo $i\Omega$, $\Omega = 2\pi/T$:
//! $$ \lambda = \frac{\ln|\mu| + i(\arg\mu + 2\pi k)}{T}, $$
//! with $k$ chosen by a [`BranchRule`], or from the harmonics of the solution's periodic part
//! ([`branch_from_harmonics`]: the physical copy carries the most energy). See [`floquet`], [`damping_factor`], [`frequency_hz`].
//!
//! # Hill route
//! With $A(t) = \sum_k A_k e^{ik\Omega t}$ and $x = e^{\lambda t}\sum_m c_m e^{im\Omega t}$,
//! $$ \lambda c_m = \sum_n \left(A_{m-n} - i m\Omega\,\delta_{mn}\right) c_n, $$
//! so truncating to $|m|, |n| \le K$ gives a complex eigenproblem of size $n(2K+1)$
//! ([`hill_matrix`], [`hill`]). Each exponent appears with its copies $\lambda + ik\Omega$; the
//! "central" ones are those whose eigenvector is most concentrated in the $m = 0$ block
//! ([`Hill::central_exponents`]). For smooth $A$ the Fourier coefficients from
//! [`fourier_coefficients`] (trapezoidal DFT) and the central exponents converge
//! spectrally in $K$.
//!
//! # Errors
//! Integration failures, eigen-solver failures and zero multipliers are [`PeriodicError`];
//! dimension mismatches are programmer errors and panic.

mod branch;
mod floquet;
mod fourier;
mod hill;
mod monodromy;

pub mod reference;
#[cfg(test)]
mod tests;

pub use branch::{
    branch_from_harmonics, periodic_part_harmonics, Branch, Multiplier, BRANCH_AMBIGUITY,
};
pub use floquet::{damping_factor, floquet, floquet_exponent, frequency_hz, BranchRule, Floquet};
pub use fourier::{fourier_coefficients, FourierSeries};
pub use hill::{hill, hill_matrix, reduce_exponent, Hill};
pub use monodromy::monodromy;

use crate::ode::OdeError;

/// A linear system $x' = A(t) x$ with $T$-periodic real coefficients.
pub trait PeriodicSystem {
    /// Dimension $n$ of the state.
    fn dim(&self) -> usize;
    /// Period $T$ (s): the interval over which [`monodromy`] integrates.
    fn period(&self) -> f64;
    /// Writes $A(t)$ into `a`, row-major (`a[i * n + j]` = $A_{ij}$), `a.len() == n * n`.
    fn matrix(&mut self, t: f64, a: &mut [f64]);
    /// Sorted times in $(0, T)$ where $A$ is discontinuous; the integration restarts there
    /// so that the high-order method keeps its accuracy. Default: none.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }
}

/// Failures of the periodic-system computations.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum PeriodicError {
    /// The integration of the fundamental matrix failed.
    #[error("monodromy integration failed: {0}")]
    Ode(#[from] OdeError),
    /// The dense eigenvalue solver did not converge.
    #[error("eigenvalue solver did not converge for a {dim} x {dim} matrix")]
    EigenFailed {
        /// Matrix dimension.
        dim: usize,
    },
    /// A multiplier is zero or not finite, so it has no exponent.
    #[error("Floquet multiplier {index} has modulus {modulus:e}: no exponent")]
    ZeroMultiplier {
        /// Index of the multiplier.
        index: usize,
        /// Its modulus.
        modulus: f64,
    },
}
