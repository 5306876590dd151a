//! Dense output: the solution anywhere inside an accepted step.
//!
//! DOP853's continuous extension (Hairer, Nørsett & Wanner, Section II.6 and the `CONTD8`
//! routine of `DOP853`) is a polynomial of degree 7 in $\theta = (t - t_n)/h$:
//!
//! $$ u(\theta) = r_0 + \theta\big(r_1 + \bar\theta\big(r_2 + \theta\big(r_3 + \bar\theta\big(r_4 +
//!    \theta\big(r_5 + \bar\theta\big(r_6 + \theta r_7\big)\big)\big)\big)\big)\big),
//!    \quad \bar\theta = 1 - \theta, $$
//!
//! with $r_0 = y_n$, $r_1 = y_{n+1} - y_n$ and $r_2, r_3$ matching the end slopes, so it
//! interpolates both end points and both end derivatives. Its error is $O(h^8)$ per step,
//! i.e. of the same size as the local error of the step itself.

/// An accepted step, as passed to step callbacks: its end points and its interpolant.
pub struct DenseStep<'a> {
    pub(crate) t_start: f64,
    pub(crate) h: f64,
    pub(crate) y_end: &'a [f64],
    pub(crate) cont: &'a [f64],
}

impl DenseStep<'_> {
    /// Time at the start of the step.
    pub fn t_start(&self) -> f64 {
        self.t_start
    }

    /// Time at the end of the step.
    pub fn t_end(&self) -> f64 {
        self.t_start + self.h
    }

    /// Signed step size (negative when integrating backwards).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Solution at the end of the step (the accepted 8th-order value).
    pub fn y_end(&self) -> &[f64] {
        self.y_end
    }

    /// Writes the interpolated solution at `t` into `out`. `t` should lie in the step; values
    /// outside it are extrapolated by the same polynomial (accuracy then degrades quickly).
    #[track_caller]
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.y_end.len(),
            "dense output: wrong buffer length"
        );
        interpolate(self.cont, (t - self.t_start) / self.h, out);
    }
}

/// Evaluates the interpolant with coefficients `cont` (`8 n` values) at `theta` into `out`.
pub(crate) fn interpolate(cont: &[f64], theta: f64, out: &mut [f64]) {
    let n = out.len();
    let s = theta;
    let s1 = 1.0 - s;
    for (i, o) in out.iter_mut().enumerate() {
        let r = |m: usize| cont[m * n + i];
        *o = r(0)
            + s * (r(1)
                + s1 * (r(2) + s * (r(3) + s1 * (r(4) + s * (r(5) + s1 * (r(6) + s * r(7)))))));
    }
}
