//! Hill's method: Floquet exponents as eigenvalues of the truncated Hill matrix.
//!
//! With $x(t) = e^{\lambda t}\sum_m c_m e^{im\Omega t}$ in $x' = A(t)x$, harmonic balance gives
//! $\lambda c_m = \sum_n H_{mn} c_n$ with blocks $H_{mn} = A_{m-n} - im\Omega\,\delta_{mn}$,
//! $m, n = -K..K$ (block row/column index $m + K$). Every eigenvalue of the infinite matrix
//! recurs shifted by multiples of $i\Omega$; truncation spoils the copies near $|m| = K$ but
//! the central copies converge fast. The central weight of an eigenvector $c$ is
//! $\|c_0\|^2/\|c\|^2$; [`Hill::central_exponents`] picks the $n$ largest, skipping a
//! candidate that is a shifted copy ($\lambda' \approx \lambda + ik\Omega$, $k \ne 0$) of one
//! already picked (this happens for real $A$ with $\mathrm{Im}\,\lambda = \pm\Omega/2$, where
//! two copies tie). Exactly repeated exponents that differ by $ik\Omega$ are thus merged.
use faer::{c64, Mat};

use super::{FourierSeries, PeriodicError};

/// Relative distance below which two eigenvalues count as shifted copies.
const COPY_TOL: f64 = 1e-6;

/// Eigenvalues of a truncated Hill matrix with their central weights.
#[derive(Clone, Debug)]
pub struct Hill {
    /// Fundamental angular frequency $\Omega$ (rad/s).
    pub omega: f64,
    /// Harmonic truncation $K$.
    pub harmonics: usize,
    /// System dimension $n$.
    pub dim: usize,
    /// All $n(2K+1)$ eigenvalues (1/s), in solver order.
    pub eigenvalues: Vec<c64>,
    /// Central weight $\|c_0\|^2/\|c\|^2 \in [0, 1]$ of each eigenvector.
    pub central_weight: Vec<f64>,
}

impl Hill {
    /// The `count` most central exponents (normally `count` = $n$), reduced to
    /// $\mathrm{Im} \in (-\Omega/2, \Omega/2]$ by [`reduce_exponent`], most central first.
    pub fn central_exponents(&self, count: usize) -> Vec<c64> {
        let mut order: Vec<usize> = (0..self.eigenvalues.len()).collect();
        order.sort_by(|&i, &j| self.central_weight[j].total_cmp(&self.central_weight[i]));
        let mut picked: Vec<c64> = Vec::with_capacity(count);
        for &i in &order {
            if picked.len() == count {
                break;
            }
            let lam = self.eigenvalues[i];
            if !picked.iter().any(|&p| self.is_shifted_copy(lam, p)) {
                picked.push(lam);
            }
        }
        picked
            .into_iter()
            .map(|l| reduce_exponent(l, self.omega))
            .collect()
    }

    /// Whether `a` $\approx$ `b` $+ ik\Omega$ for some $k \ne 0$.
    fn is_shifted_copy(&self, a: c64, b: c64) -> bool {
        let d = a - b;
        let k = (d.im / self.omega).round();
        let scale = self.omega.max(a.norm()).max(b.norm());
        k != 0.0 && (d - c64::new(0.0, k * self.omega)).norm() < COPY_TOL * scale
    }
}

/// Shifts $\mathrm{Im}\,\lambda$ by a multiple of $\Omega$ into $(-\Omega/2, \Omega/2]$.
pub fn reduce_exponent(lambda: c64, omega: f64) -> c64 {
    let mut im = lambda.im - omega * (lambda.im / omega).round();
    if im <= -0.5 * omega {
        im += omega;
    }
    c64::new(lambda.re, im)
}

/// The Hill matrix $H$ of size $n(2K+1)$ for `harmonics` = $K$; coefficients beyond the
/// series' own truncation count as zero.
pub fn hill_matrix(series: &FourierSeries, harmonics: usize) -> Mat<c64> {
    let n = series.dim();
    let kk = harmonics as i64;
    let size = n * (2 * harmonics + 1);
    let omega = series.omega();
    let mut h = Mat::<c64>::zeros(size, size);
    for bm in 0..=2 * kk {
        for bn in 0..=2 * kk {
            let Some(a) = series.coeff(bm - bn) else {
                continue;
            };
            let (r0, c0) = (bm as usize * n, bn as usize * n);
            h.as_mut().submatrix_mut(r0, c0, n, n).copy_from(a);
        }
        let shift = c64::new(0.0, -((bm - kk) as f64) * omega);
        for i in 0..n {
            let r = bm as usize * n + i;
            h[(r, r)] += shift;
        }
    }
    h
}

/// Eigenvalues and central weights of the Hill matrix with `harmonics` = $K$.
pub fn hill(series: &FourierSeries, harmonics: usize) -> Result<Hill, PeriodicError> {
    let n = series.dim();
    let h = hill_matrix(series, harmonics);
    let size = h.nrows();
    let evd = h
        .eigen()
        .map_err(|_| PeriodicError::EigenFailed { dim: size })?;
    let u = evd.U();
    let eigenvalues: Vec<c64> = evd.S().column_vector().iter().copied().collect();
    let central_weight = (0..size)
        .map(|j| {
            let col = u.col(j);
            let total: f64 = col.iter().map(|z| z.norm_sqr()).sum();
            let centre: f64 = (harmonics * n..(harmonics + 1) * n)
                .map(|i| col[i].norm_sqr())
                .sum();
            if total > 0.0 {
                centre / total
            } else {
                0.0
            }
        })
        .collect();
    Ok(Hill {
        omega: series.omega(),
        harmonics,
        dim: n,
        eigenvalues,
        central_weight,
    })
}
