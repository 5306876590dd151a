//! Complex LU with partial pivoting for the Hill matrices (dimension `n_f (2K+1)`): faer's
//! `PartialPivLu`, with the determinant from its factors and an explicit zero-pivot rule for
//! the solve (inverse iteration on a singular matrix).

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{c64, Mat};

/// `P A = L U` of a square matrix.
pub struct Lu {
    lu: PartialPivLu<c64>,
    n: usize,
}

impl Lu {
    /// Factor the row-major `n x n` matrix `a`.
    #[track_caller]
    pub fn new(a: Vec<c64>, n: usize) -> Lu {
        assert_eq!(a.len(), n * n, "Lu::new: matrix is not {n} x {n}");
        Lu::of(&Mat::from_fn(n, n, |i, j| a[i * n + j]))
    }

    /// Factor `a`.
    pub fn of(a: &Mat<c64>) -> Lu {
        Lu {
            lu: a.partial_piv_lu(),
            n: a.nrows(),
        }
    }

    /// Determinant (1 for the empty matrix): the sign of the row permutation times the
    /// product of `U`'s diagonal.
    pub fn determinant(&self) -> c64 {
        let (fwd, _) = self.lu.P().arrays();
        let u = self.lu.U();
        let prod = (0..self.n).fold(c64::new(1.0, 0.0), |p, i| p * u[(i, i)]);
        prod * permutation_sign(fwd)
    }

    /// Solve `A x = b`. A zero pivot is replaced by `ε max |U_ii|` (the size of its round-off),
    /// so that at a singular matrix the solution is dominated by the null vector (inverse
    /// iteration) and stays finite; the plain triangular solves of the factors do that, faer's
    /// solve otherwise.
    pub fn solve(&self, b: &[c64]) -> Vec<c64> {
        let n = self.n;
        let u = self.lu.U();
        if (0..n).all(|i| u[(i, i)].norm() != 0.0) {
            let rhs = Mat::from_fn(n, 1, |i, _| b[i]);
            let x = self.lu.solve(&rhs);
            return (0..n).map(|i| x[(i, 0)]).collect();
        }
        let (fwd, _) = self.lu.P().arrays();
        let l = self.lu.L();
        let largest = (0..n).map(|i| u[(i, i)].norm()).fold(0.0, f64::max);
        let tiny = (f64::EPSILON * largest).max(f64::MIN_POSITIVE);
        let mut x: Vec<c64> = fwd.iter().map(|&p| b[p]).collect();
        for r in 0..n {
            for c in 0..r {
                x[r] = x[r] - l[(r, c)] * x[c];
            }
        }
        for r in (0..n).rev() {
            for c in r + 1..n {
                x[r] = x[r] - u[(r, c)] * x[c];
            }
            let d = u[(r, r)];
            x[r] = if d.norm() == 0.0 {
                x[r].unscale(tiny)
            } else {
                x[r] / d
            };
        }
        x
    }
}

/// `±1`: the parity of the permutation `perm` (number of its even-length cycles).
fn permutation_sign(perm: &[usize]) -> f64 {
    let mut seen = vec![false; perm.len()];
    let mut sign = 1.0;
    for start in 0..perm.len() {
        let mut len = 0;
        let mut i = start;
        while !seen[i] {
            seen[i] = true;
            i = perm[i];
            len += 1;
        }
        if len > 0 && len % 2 == 0 {
            sign = -sign;
        }
    }
    sign
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 x 4 complex matrix with a known determinant (product of the diagonal of a
    /// triangular matrix, rows permuted by an odd permutation), and a solve checked by its
    /// residual: round-off only, 1e-13.
    #[test]
    fn determinant_and_solve_of_a_permuted_triangle() {
        let n = 4;
        let tri = |i: usize, j: usize| {
            if j < i {
                c64::new(0.0, 0.0)
            } else {
                c64::new(1.0 + i as f64 + 0.3 * j as f64, 0.5 * (i + j) as f64 - 1.0)
            }
        };
        // Rows 0 <-> 2 swapped: determinant negated.
        let perm = [2, 1, 0, 3];
        let a: Vec<c64> = (0..n * n).map(|k| tri(perm[k / n], k % n)).collect();
        let want = -(0..n).fold(c64::new(1.0, 0.0), |p, i| p * tri(i, i));
        let lu = Lu::new(a.clone(), n);
        assert!((lu.determinant() - want).norm() < 1e-13 * want.norm());
        let b: Vec<c64> = (0..n).map(|i| c64::new(i as f64, 1.0)).collect();
        let x = lu.solve(&b);
        for i in 0..n {
            let r: c64 = (0..n).map(|j| a[i * n + j] * x[j]).sum::<c64>() - b[i];
            assert!(r.norm() < 1e-13, "residual {r}");
        }
    }

    /// A singular matrix: the solve returns a vector along the null space (inverse iteration).
    #[test]
    fn singular_solve_gives_the_null_vector() {
        // Rank one: every row a multiple of (1, 2); null vector (2, -1). The elimination is
        // exact in binary (pivot 2, multiplier 1/2), so the second pivot is exactly zero.
        let a = vec![
            c64::new(1.0, 0.0),
            c64::new(2.0, 0.0),
            c64::new(2.0, 0.0),
            c64::new(4.0, 0.0),
        ];
        let lu = Lu::new(a, 2);
        assert_eq!(lu.determinant().norm(), 0.0);
        let x = lu.solve(&[c64::new(1.0, 0.0), c64::new(0.0, 0.0)]);
        let ratio = x[0] / x[1];
        assert!((ratio + 2.0).norm() < 1e-12, "x = {x:?}");
    }
}
