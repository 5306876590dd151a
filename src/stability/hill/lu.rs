//! Dense complex LU with partial pivoting for the small Hill matrices (dimension `n_f (2K+1)`).

use faer::c64;

/// `P A = L U`, stored in place (unit lower `L` below the diagonal, `U` on and above).
pub struct Lu {
    a: Vec<c64>,
    n: usize,
    perm: Vec<usize>,
    sign: f64,
}

impl Lu {
    /// Factor the row-major `n x n` matrix `a`.
    #[track_caller]
    pub fn new(mut a: Vec<c64>, n: usize) -> Lu {
        assert_eq!(a.len(), n * n, "Lu::new: matrix is not {n} x {n}");
        let mut perm: Vec<usize> = (0..n).collect();
        let mut sign = 1.0;
        for col in 0..n {
            let pivot = (col..n)
                .max_by(|&i, &j| a[i * n + col].norm().total_cmp(&a[j * n + col].norm()))
                .unwrap_or(col);
            if pivot != col {
                for c in 0..n {
                    a.swap(pivot * n + c, col * n + c);
                }
                perm.swap(pivot, col);
                sign = -sign;
            }
            let d = a[col * n + col];
            if d.norm() == 0.0 {
                continue;
            }
            for r in col + 1..n {
                let f = a[r * n + col] / d;
                a[r * n + col] = f;
                for c in col + 1..n {
                    let u = a[col * n + c];
                    a[r * n + c] -= f * u;
                }
            }
        }
        Lu { a, n, perm, sign }
    }

    /// Determinant (1 for the empty matrix).
    pub fn determinant(&self) -> c64 {
        (0..self.n).fold(c64::new(self.sign, 0.0), |p, i| p * self.a[i * self.n + i])
    }

    /// Solve `A x = b`; a zero pivot is replaced by the smallest normal number, so that near a
    /// singular matrix the solution is dominated by the null vector (inverse iteration).
    pub fn solve(&self, b: &[c64]) -> Vec<c64> {
        let n = self.n;
        let mut x: Vec<c64> = self.perm.iter().map(|&p| b[p]).collect();
        for r in 0..n {
            for c in 0..r {
                let l = self.a[r * n + c];
                x[r] = x[r] - l * x[c];
            }
        }
        for r in (0..n).rev() {
            for c in r + 1..n {
                let u = self.a[r * n + c];
                x[r] = x[r] - u * x[c];
            }
            let d = self.a[r * n + r];
            x[r] /= if d.norm() == 0.0 {
                c64::new(f64::MIN_POSITIVE, 0.0)
            } else {
                d
            };
        }
        x
    }
}
