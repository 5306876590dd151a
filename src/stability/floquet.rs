//! Floquet route: monodromy of the linearised window system over one coil period, followed by
//! the coil shift, and its eigenvalues.
//!
//! `M = S Φ(T)` with `Φ' = A(t) Φ`, `Φ(0) = I` ([`crate::periodic::monodromy`]); the multipliers
//! `μ` of `M` give the exponents `λ = ln μ / T` (branch of `Im λ` nearest the quasi-static mode
//! frequency). The state is scaled before integration so that the error control treats all
//! entries alike: currents by the current induced per millimetre of gap change, displacements
//! by 1 mm, velocities by 1 mm times the reference frequency. Scaling is a similarity
//! transform: the multipliers do not change.

use super::linear::LinearModel;
use super::modes::{identify_modes, Mode};
use super::StabilityError;
use crate::ode::Options;
use crate::periodic::{monodromy, PeriodicSystem};
use faer::Mat;

/// Relative and absolute tolerance of the monodromy integration (scaled state).
pub const MONODROMY_TOL: f64 = 1e-11;

/// The linear model in scaled variables `x = D^{-1} y`, as a [`PeriodicSystem`].
struct Scaled<'a, 'b> {
    lin: &'b LinearModel<'a>,
    scale: Vec<f64>,
    buf: Vec<f64>,
}

impl PeriodicSystem for Scaled<'_, '_> {
    fn dim(&self) -> usize {
        self.lin.dim()
    }
    fn period(&self) -> f64 {
        self.lin.period
    }
    fn matrix(&mut self, t: f64, a: &mut [f64]) {
        let n = self.lin.dim();
        self.lin.fill_matrix(t, &mut self.buf);
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = self.buf[i * n + j] * self.scale[j] / self.scale[i];
            }
        }
    }
}

/// Scale of each state component (A, m, m/s), see the module docs.
pub fn state_scale(lin: &LinearModel, omega_ref: f64) -> Vec<f64> {
    let dq = 1e-3;
    let peak = lin.steady.pulse.iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
    let di = (peak * dq / lin.gap).max(f64::MIN_POSITIVE);
    let nf = lin.free.len();
    let mut s = vec![di; lin.n_coils];
    s.extend(std::iter::repeat_n(dq, nf));
    s.extend(std::iter::repeat_n(dq * omega_ref.max(1.0), nf));
    s
}

/// Result of the Floquet route at one speed.
#[derive(Clone, Debug)]
pub struct FloquetModes {
    /// One mode per free degree of freedom.
    pub modes: Vec<Mode>,
    /// Dimension of the monodromy matrix.
    pub dim: usize,
    /// Determinant check: `ln|det Φ(T)|` against `∫ tr A dt` (Liouville), their difference.
    pub liouville_residual: f64,
}

/// Monodromy (physical variables) of `lin`, including the coil shift.
pub fn monodromy_matrix(lin: &LinearModel, omega_ref: f64, tol: f64) -> Result<(Mat<f64>, Mat<f64>), StabilityError> {
    let n = lin.dim();
    let scale = state_scale(lin, omega_ref);
    let mut sys = Scaled { lin, scale: scale.clone(), buf: vec![0.0; n * n] };
    let opts = Options { rtol: tol, atol: tol, ..Options::default() };
    let phi_scaled = monodromy(&mut sys, &opts, None)?;
    // Back to physical variables: Φ = D Φ_s D^{-1}; then apply the shift.
    let phi = Mat::from_fn(n, n, |i, j| phi_scaled[(i, j)] * scale[i] / scale[j]);
    let s = lin.shift_map();
    let m = Mat::from_fn(n, n, |i, j| (0..n).map(|k| s[(i, k)] * phi[(k, j)]).sum());
    Ok((m, phi))
}

/// Floquet modes of the linear model; `omega_ref` (rad/s) is the quasi-static heave frequency
/// used for the branch of `Im λ` and for the mode-energy weights.
pub fn floquet_modes(lin: &LinearModel, omega_ref: f64, tol: f64) -> Result<FloquetModes, StabilityError> {
    let (m, phi) = monodromy_matrix(lin, omega_ref, tol)?;
    let n = lin.dim();
    let liouville_residual = liouville(lin, &phi);
    let evd = m.eigen().map_err(|_| StabilityError::Eigen { dim: n })?;
    let mu: Vec<_> = (0..n).map(|k| evd.S().column_vector()[k]).collect();
    let modes = identify_modes(lin, &mu, evd.U(), omega_ref)?;
    Ok(FloquetModes { modes, dim: n, liouville_residual })
}

/// `ln|det Φ(T)| - ∫_0^T tr A(t) dt`, the latter by Gauss-Legendre on 8 panels of 8 points.
fn liouville(lin: &LinearModel, phi: &Mat<f64>) -> f64 {
    let n = lin.dim();
    let det_ln = phi.determinant().abs().ln();
    let (x, w) = crate::quadrature::gauss_legendre(8);
    let panels = 8;
    let h = lin.period / panels as f64;
    let mut a = vec![0.0; n * n];
    let mut integral = 0.0;
    for p in 0..panels {
        for (xi, wi) in x.iter().zip(&w) {
            lin.fill_matrix((p as f64 + 0.5 * (1.0 + xi)) * h, &mut a);
            integral += 0.5 * h * wi * (0..n).map(|k| a[k * n + k]).sum::<f64>();
        }
    }
    det_ln - integral
}
