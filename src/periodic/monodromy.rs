//! The monodromy matrix $M = S\,\Phi(T)$: the matrix ODE $\Phi' = A(t)\Phi$, $\Phi(0) = I$,
//! integrated over one period with DOP853 and restarted at the breakpoints of $A$.
//!
//! The $n^2$ entries of $\Phi$ form one state vector (column-major), so the step-size control
//! sees all columns at once: every column of $\Phi$ is a solution, integrated with the same
//! steps. `rtol`/`atol` apply to the entries of $\Phi$ (dimensionless when the state is
//! scaled consistently; scale a state with mixed units before calling).
use faer::{Accum, Mat, MatMut, MatRef, Par};

use super::{PeriodicError, PeriodicSystem};
use crate::ode::{integrate, OdeSystem, Options};

/// Up to this dimension plain dot products beat faer's matmul (measured: 2x2 11 us vs 40 us
/// per monodromy, 8x8 83 vs 96 us; 16x16 520 vs 290 us).
const SMALL: usize = 8;

/// Adapter presenting $\Phi' = A(t)\Phi$ as a first-order system of dimension $n^2$.
struct MatrixOde<'a, P> {
    sys: &'a mut P,
    n: usize,
    a: Vec<f64>,
}

impl<P: PeriodicSystem> OdeSystem for MatrixOde<'_, P> {
    fn dim(&self) -> usize {
        self.n * self.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.n;
        self.sys.matrix(t, &mut self.a);
        if n <= SMALL {
            // Entry (i, j) of A X is the dot product of row i of A with column j of X.
            for (xj, dj) in y.chunks_exact(n).zip(dydt.chunks_exact_mut(n)) {
                for (ai, d) in self.a.chunks_exact(n).zip(dj) {
                    *d = ai.iter().zip(xj).map(|(p, q)| p * q).sum();
                }
            }
        } else {
            let a = MatRef::from_row_major_slice(&self.a, n, n);
            let x = MatRef::from_column_major_slice(y, n, n);
            let dx = MatMut::from_column_major_slice_mut(dydt, n, n);
            faer::linalg::matmul::matmul(dx, Accum::Replace, a, x, 1.0, Par::Seq);
        }
    }
}

/// Monodromy matrix $M = S\,\Phi(T)$ of `sys` over one period [`PeriodicSystem::period`],
/// with $S$ = `post_map` (identity when `None`), integrated with the tolerances of `opts`.
///
/// # Panics
/// If `post_map` is not $n \times n$.
#[track_caller]
pub fn monodromy<P: PeriodicSystem>(
    sys: &mut P,
    opts: &Options,
    post_map: Option<&Mat<f64>>,
) -> Result<Mat<f64>, PeriodicError> {
    let n = sys.dim();
    if let Some(s) = post_map {
        assert!(
            s.nrows() == n && s.ncols() == n,
            "monodromy: post-map must be {n} x {n}"
        );
    }
    let period = sys.period();
    let mut knots = vec![0.0];
    knots.extend(
        sys.breakpoints()
            .iter()
            .copied()
            .filter(|&b| b > 0.0 && b < period),
    );
    knots.sort_by(f64::total_cmp);
    knots.push(period);
    let mut phi = vec![0.0; n * n];
    for i in 0..n {
        phi[i * n + i] = 1.0;
    }
    let mut ode = MatrixOde {
        sys,
        n,
        a: vec![0.0; n * n],
    };
    for w in knots.windows(2) {
        integrate(&mut ode, w[0], &mut phi, w[1], opts, &[], |_, _| {})?;
    }
    let phi = Mat::from_fn(n, n, |i, j| phi[j * n + i]);
    Ok(match post_map {
        Some(s) => s * &phi,
        None => phi,
    })
}
