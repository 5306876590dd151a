//! Fourier coefficients of a periodic coefficient matrix,
//! $A(t) = \sum_{k=-K}^{K} A_k e^{ik\Omega t}$, $\Omega = 2\pi/T$.
//!
//! [`fourier_coefficients`] samples $A$ at $t_j = jT/N$, $j = 0..N-1$, and applies the
//! trapezoidal rule (a DFT): $A_k \approx \frac1N \sum_j A(t_j) e^{-ik\Omega t_j}$. For
//! smooth (analytic) $A$ the error decays exponentially in $N$; it is exact for a
//! trigonometric polynomial of degree $< N - K$ (aliasing). For a discontinuous $A$ (e.g. the
//! Meissner equation) the coefficients converge only like $1/N$: use the Floquet route there.
use std::f64::consts::PI;

use faer::{c64, Mat};

use super::PeriodicSystem;

/// Matrix Fourier coefficients $A_k$, $k = -K..=K$, of a $T$-periodic matrix.
#[derive(Clone, Debug)]
pub struct FourierSeries {
    period: f64,
    dim: usize,
    max_harmonic: usize,
    /// `coeffs[k + K]` is $A_k$.
    coeffs: Vec<Mat<c64>>,
}

impl FourierSeries {
    /// Builds a series from `coeffs[k + K]` = $A_k$ for $k = -K..=K$ (odd length $2K+1$,
    /// all square of one size).
    ///
    /// # Panics
    /// On an even number of coefficients or mismatched shapes.
    #[track_caller]
    pub fn new(period: f64, coeffs: Vec<Mat<c64>>) -> Self {
        assert!(
            coeffs.len() % 2 == 1,
            "FourierSeries: need 2K+1 coefficients"
        );
        let dim = coeffs[0].nrows();
        assert!(
            coeffs.iter().all(|c| c.nrows() == dim && c.ncols() == dim),
            "FourierSeries: all coefficients must be {dim} x {dim}"
        );
        FourierSeries {
            period,
            dim,
            max_harmonic: coeffs.len() / 2,
            coeffs,
        }
    }

    /// Period $T$ (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Fundamental angular frequency $\Omega = 2\pi/T$ (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * PI / self.period
    }

    /// Matrix dimension $n$.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Highest harmonic $K$ held.
    pub fn max_harmonic(&self) -> usize {
        self.max_harmonic
    }

    /// $A_k$, or `None` for $|k| > K$ (treated as zero).
    pub fn coeff(&self, k: i64) -> Option<&Mat<c64>> {
        let idx = k + self.max_harmonic as i64;
        usize::try_from(idx).ok().and_then(|i| self.coeffs.get(i))
    }

    /// Evaluates the truncated series at `t`.
    pub fn eval(&self, t: f64) -> Mat<c64> {
        let kk = self.max_harmonic as i64;
        let mut out = Mat::<c64>::zeros(self.dim, self.dim);
        for (idx, c) in self.coeffs.iter().enumerate() {
            let phase = c64::cis((idx as i64 - kk) as f64 * self.omega() * t);
            out += c * faer::Scale(phase);
        }
        out
    }
}

/// Fourier coefficients up to harmonic `max_harmonic` of [`PeriodicSystem::matrix`] from
/// `samples` equally spaced samples over one period (trapezoidal rule, see the module docs).
///
/// # Panics
/// Unless `samples > 2 * max_harmonic`.
#[track_caller]
pub fn fourier_coefficients<P: PeriodicSystem>(
    sys: &mut P,
    samples: usize,
    max_harmonic: usize,
) -> FourierSeries {
    assert!(
        samples > 2 * max_harmonic,
        "fourier_coefficients: need more than 2K samples"
    );
    let (n, period) = (sys.dim(), sys.period());
    let kk = max_harmonic as i64;
    let mut coeffs = vec![Mat::<c64>::zeros(n, n); 2 * max_harmonic + 1];
    let mut a = vec![0.0; n * n];
    for j in 0..samples {
        let t = period * j as f64 / samples as f64;
        sys.matrix(t, &mut a);
        for (idx, c) in coeffs.iter_mut().enumerate() {
            let k = (idx as i64 - kk) as f64;
            // e^{-i k Omega t_j} with Omega t_j = 2 pi j / N, reduced exactly in integers.
            let turns = ((k as i64 * j as i64).rem_euclid(samples as i64)) as f64;
            let w = c64::cis(-2.0 * PI * turns / samples as f64) / samples as f64;
            for r in 0..n {
                for s in 0..n {
                    c[(r, s)] += w * a[r * n + s];
                }
            }
        }
    }
    FourierSeries::new(period, coeffs)
}
