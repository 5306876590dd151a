//! Gauss-Legendre quadrature nodes and weights, Lagrange interpolation (equispaced weights and
//! the polynomial through arbitrary nodes), and a Brent-style bracketed root finder.

/// The Lagrange basis polynomial of node `i` of the `n` nodes `x(0), ..., x(n - 1)` at `t`:
/// `Π_{j≠i} (t - x_j) / (x_i - x_j)`, the factors multiplied in the order of `j`.
fn lagrange_basis(i: usize, n: usize, x: impl Fn(usize) -> f64, t: f64) -> f64 {
    (0..n)
        .filter(|&j| j != i)
        .map(|j| (t - x(j)) / (x(i) - x(j)))
        .product()
}

/// Lagrange interpolation weights at `t` for the `N` unit-spaced nodes `first, first + 1, ...,
/// first + N - 1`: `w_i = Π_{j≠i} (t - x_j) / (x_i - x_j)`, so `Σ w_i f(x_i)` is the
/// interpolating polynomial at `t`. (With integral `first` every node and denominator is exact:
/// `x_i - x_j` is the integer `i - j`.)
pub fn lagrange_weights<const N: usize>(t: f64, first: f64) -> [f64; N] {
    std::array::from_fn(|i| lagrange_basis(i, N, |j| first + j as f64, t))
}

/// The polynomial through the points `(xs[i], ys[i])` (distinct `xs`, Lagrange form) at `t`.
pub fn lagrange_interpolate(xs: &[f64], ys: &[f64], t: f64) -> f64 {
    let n = xs.len().min(ys.len());
    (0..n)
        .map(|i| ys[i] * lagrange_basis(i, n, |j| xs[j], t))
        .sum()
}

/// Gauss-Legendre nodes and weights on [-1, 1] for `n` points: the roots of the Legendre
/// polynomial `P_n` by Newton's method on its three-term recurrence from the Tricomi guess
/// `cos(π (i + 3/4) / (n + 1/2))`, converged to round-off (the middle node of an odd rule set
/// to its exact 0), weights `2 / ((1 - x²) P_n'(x)²)`.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        // Chebyshev-like initial guess for the i-th largest root.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre_and_derivative(n, z);
            dp = d;
            let dz = p / d;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre_and_derivative(n, z);
        dp = if d.is_finite() { d } else { dp };
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        w[n - 1 - i] = w[i];
    }
    if n % 2 == 1 {
        x[n / 2] = 0.0;
    }
    (x, w)
}

fn legendre_and_derivative(n: usize, z: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, z);
    for k in 2..=n {
        let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
        p0 = p1;
        p1 = p2;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    (p1, n as f64 * (z * p1 - p0) / (z * z - 1.0))
}

/// Root of `f` in `[a, b]` where `f(a)` and `f(b)` have opposite signs (Brent's method),
/// to absolute tolerance `xtol`. Returns `None` without a sign change.
pub fn brent_root(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, xtol: f64) -> Option<f64> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if !(fa.is_finite() && fb.is_finite()) || fa * fb > 0.0 {
        return None;
    }
    if fa == 0.0 {
        return Some(a);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0)),
                    (q - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The weights reproduce polynomials of degree below N to round-off (1, t, t^9 for N = 10)
    /// and are 1 at their own node and 0 at the others.
    #[test]
    fn lagrange_weights_reproduce_polynomials() {
        for &(t, first) in &[(0.37, 0.0), (4.25, 0.0), (1234.5678, 1230.0), (-3.3, -4.0)] {
            let w = lagrange_weights::<10>(t, first);
            let at = |f: &dyn Fn(f64) -> f64| -> f64 {
                w.iter()
                    .enumerate()
                    .map(|(i, wi)| wi * f(first + i as f64))
                    .sum()
            };
            let scale = (t.abs() + 10.0).powi(9);
            assert!((at(&|_| 1.0) - 1.0).abs() < 1e-12);
            assert!((at(&|x| x) - t).abs() < 1e-12 * (t.abs() + 10.0));
            assert!((at(&|x| x.powi(9)) - t.powi(9)).abs() < 1e-11 * scale);
        }
        let w = lagrange_weights::<4>(2.0, 0.0);
        assert_eq!(w, [0.0, 0.0, 1.0, 0.0]);
    }

    /// The shared basis gives the same bits as the formulas it replaced: the unit-spaced
    /// weights with `i - j` as denominator (integral `first`, as every caller passes), and the
    /// polynomial through arbitrary nodes of `sweep::grid_zero_crossings`.
    #[test]
    fn lagrange_forms_keep_the_bits_of_the_formulas_they_replaced() {
        for first in -12..12 {
            for k in 0..50 {
                let t = first as f64 + 0.173 * k as f64 - 1.3;
                let old: [f64; 10] = std::array::from_fn(|i| {
                    (0..10)
                        .filter(|&j| j != i)
                        .map(|j| (t - (first as f64 + j as f64)) / (i as f64 - j as f64))
                        .product()
                });
                let new = lagrange_weights::<10>(t, first as f64);
                assert!(old
                    .iter()
                    .zip(&new)
                    .all(|(a, b)| a.to_bits() == b.to_bits()));
            }
        }
        let xs = [5.0, 6.0, 7.5, 9.0];
        let ys = [0.031, 0.012, -0.004, -0.0101];
        for k in 0..40 {
            let t = 5.0 + 0.1 * k as f64;
            let old: f64 = xs
                .iter()
                .zip(&ys)
                .enumerate()
                .map(|(i, (&xi, &yi))| {
                    let w: f64 = xs
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != i)
                        .map(|(_, &xj)| (t - xj) / (xi - xj))
                        .product();
                    yi * w
                })
                .sum();
            assert_eq!(old.to_bits(), lagrange_interpolate(&xs, &ys, t).to_bits());
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        // An n-point rule is exact for degree 2n-1: check x^k on [-1, 1] for k < 2n.
        for n in [1, 2, 5, 12, 31] {
            let (x, w) = gauss_legendre(n);
            for k in 0..2 * n {
                let q: f64 = x
                    .iter()
                    .zip(&w)
                    .map(|(xi, wi)| wi * xi.powi(k as i32))
                    .sum();
                let exact = if k % 2 == 1 {
                    0.0
                } else {
                    2.0 / (k as f64 + 1.0)
                };
                assert!((q - exact).abs() < 1e-13, "n={n} k={k}: {q} vs {exact}");
            }
        }
    }

    #[test]
    fn brent_finds_roots_and_rejects_missing_brackets() {
        let r = brent_root(|x| x.cos() - x, 0.0, 1.0, 1e-14).unwrap();
        assert!((r - 0.739_085_133_215_160_6).abs() < 1e-13);
        assert!(brent_root(|x| x * x + 1.0, -1.0, 1.0, 1e-12).is_none());
    }
}
