//! Moving-window route to the steady state (independent of the spectral route).
//!
//! Keep the coils `j = j_rear ..= j_front` around the vehicle during one period `t ∈ [0, T)`
//! (vehicle at `x = v t`, coil `j` at `x = j p`). With the pose fixed, the window currents obey
//! the linear constant-coefficient system `L_w i' + R i = u(t)`, `u_k = -v ∂Ψ/∂x(vt - j_k p)`.
//! With `L_w = Q D Qᵀ` (symmetric positive definite) the modes `y = Qᵀ i` decouple:
//! `y_m' = -(R/d_m) y_m + (Qᵀu)_m / d_m`, integrated exactly (exponential times a Gauss-Legendre
//! quadrature of the forcing on each sample interval). After one period the window moves by one
//! coil: the rear coil leaves and a coil with zero current enters in front (shift `S`). The
//! periodic orbit is the fixed point `i0 = S (Φ i0 + b)`, a linear solve. The window reaches
//! behind the vehicle until free currents have decayed to the tolerance, so that the coil that
//! leaves carries no energy worth counting.

use super::SteadyState;
use crate::geometry::Dof;
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::quadrature::gauss_legendre;
use faer::linalg::solvers::Solve;
use faer::{Col, Mat, Side};

/// Callback receiving the modal state at the start of each sample interval.
type Recorder<'a> = Box<dyn FnMut(usize, &Col<f64>) + 'a>;

/// Gauss-Legendre points per sample interval for the forcing integrals.
const QUAD_POINTS: usize = 8;

/// Steady state at `speed` (m/s) and `gap` (m) by the moving-window fixed point.
pub fn steady_window(model: &Maglev, speed: f64, gap: f64) -> SteadyState {
    let x_edge = model.influence_half_length(gap);
    if model.n_rows() > 1 {
        // One influence edge for all rows (the widest), as the other routes.
        let parts = model
            .rows()
            .iter()
            .map(|row| steady_window_edge(row, speed, gap, x_edge))
            .collect();
        return SteadyState::sum_rows(parts);
    }
    steady_window_edge(model, speed, gap, x_edge)
}

/// [`steady_window`] of a single-row model with the influence half-length `x_edge` (m).
fn steady_window_edge(model: &Maglev, speed: f64, gap: f64, x_edge: f64) -> SteadyState {
    let window = Window::new(model, speed, gap, x_edge);
    let n = window.n;
    let Some((q, d)) = window.modes() else {
        return window.steady_state(&vec![Col::full(n, f64::NAN); window.s_per]);
    };
    let increments = window.modal_increments(&q, &d);
    let step_decay: Vec<f64> = d
        .iter()
        .map(|dm| (-window.r * window.dt / dm).exp())
        .collect();
    let propagate = |y0: &Col<f64>, mut record: Recorder<'_>| {
        let mut y = y0.clone();
        for (s, inc) in increments.iter().enumerate() {
            record(s, &y);
            y = Col::from_fn(n, |m| y[m] * step_decay[m] + inc[m]);
        }
        y
    };

    // Particular solution from zero, then the fixed point of the shifted period map.
    let beta = propagate(&Col::zeros(n), Box::new(|_, _| {}));
    let i0 = window.fixed_point(&q, &d, &q * beta);
    let mut currents = vec![Col::zeros(n); window.s_per];
    propagate(
        &(q.transpose() * &i0),
        Box::new(|s, y| currents[s] = &q * y),
    );
    window.steady_state(&currents)
}

/// The fixed point `i0 = S (Φ i0 + b)` of a window's period map `i ↦ Φ i + b` followed by the
/// shift `S` of `shift` circuits (one coil, or one unit's meshes): `(S x)_a = x_{a + shift}`,
/// zero currents entering in front; one partial-pivot LU solve of `(I − S Φ) i0 = S b`.
pub(crate) fn shifted_fixed_point(phi: &Mat<f64>, b: &Col<f64>, shift: usize) -> Col<f64> {
    let n = phi.nrows();
    let shifted = |a: usize, c: usize| {
        if a + shift < n {
            phi[(a + shift, c)]
        } else {
            0.0
        }
    };
    let lhs = Mat::from_fn(n, n, |a, c| f64::from(u8::from(a == c)) - shifted(a, c));
    let rhs = Col::from_fn(n, |a| if a + shift < n { b[a + shift] } else { 0.0 });
    lhs.partial_piv_lu().solve(&rhs)
}

/// The window of coils `j_rear ..= j_rear + n - 1` kept about the vehicle during one period.
struct Window<'a> {
    model: &'a Maglev,
    speed: f64,
    gap: f64,
    x_edge: f64,
    /// Coil pitch (m), samples per period, the period (s) and the sample interval (s).
    pitch: f64,
    s_per: usize,
    period: f64,
    dt: f64,
    /// Index of the rear coil and the number of coils.
    j_rear: i64,
    n: usize,
    /// Coil resistance (Ω).
    r: f64,
}

impl<'a> Window<'a> {
    fn new(model: &'a Maglev, speed: f64, gap: f64, x_edge: f64) -> Window<'a> {
        let p = model.guideway.pitch;
        let s_per = model.samples_per_period;
        let period = p / speed;
        let reach = (x_edge / p).ceil() as i64 + 1;
        let j_front = reach;
        // Behind the vehicle, keep coils until their free current has decayed to the tolerance
        // (so the resistive power is all accounted for) and beyond the coupling range.
        let decay = model.guideway.slowest_time_constant() * (1.0 / model.tolerance).ln();
        let tail =
            ((decay * speed) / p).ceil() as i64 + model.guideway.neighbour_mutuals.len() as i64;
        let j_rear = -(reach + tail);
        Window {
            model,
            speed,
            gap,
            x_edge,
            pitch: p,
            s_per,
            period,
            dt: period / s_per as f64,
            j_rear,
            n: (j_front - j_rear + 1) as usize,
            r: model.guideway.resistance,
        }
    }

    /// Flux gradients of every window coil at time `t`.
    fn grads(&self, t: f64) -> Vec<[f64; 3]> {
        (0..self.n)
            .map(|k| {
                let xi = self.speed * t - (self.j_rear + k as i64) as f64 * self.pitch;
                if xi.abs() > self.x_edge {
                    return [0.0; 3];
                }
                let jet = self.model.flux_at_offset(
                    xi,
                    self.gap,
                    &[Dof::X, Dof::Y, Dof::Z],
                    JetOrder::Gradient,
                );
                [jet.grad[0], jet.grad[1], jet.grad[2]]
            })
            .collect()
    }

    /// `L_w = Q diag(d) Qᵀ` of the window's coils (`None` if the eigensolver fails).
    fn modes(&self) -> Option<(Mat<f64>, Vec<f64>)> {
        let g = &self.model.guideway;
        let l = Mat::from_fn(self.n, self.n, |j, k| g.coupling(j as i64, k as i64));
        let eig = l.self_adjoint_eigen(Side::Lower).ok()?;
        let d = eig.S().column_vector().iter().copied().collect();
        Some((eig.U().to_owned(), d))
    }

    /// Modal forcing increments over each sample interval: `∫ e^{-R (t_{s+1}-t)/d} (Qᵀu)/d dt`.
    fn modal_increments(&self, q: &Mat<f64>, d: &[f64]) -> Vec<Col<f64>> {
        let (n, r, dt) = (self.n, self.r, self.dt);
        let (gx, gw) = gauss_legendre(QUAD_POINTS);
        (0..self.s_per)
            .map(|s| {
                let mut acc = Col::zeros(n);
                for (x, w) in gx.iter().zip(&gw) {
                    let t = (s as f64 + 0.5 * (1.0 + x)) * dt;
                    let grads = self.grads(t);
                    let u = Col::from_fn(n, |k| -self.speed * grads[k][0]);
                    let f = q.transpose() * u;
                    for m in 0..n {
                        let decay = (-r * (s as f64 + 1.0) * dt / d[m] + r * t / d[m]).exp();
                        acc[m] += 0.5 * dt * w * decay * f[m] / d[m];
                    }
                }
                acc
            })
            .collect()
    }

    /// The periodic currents at the start of the period: the fixed point `i0 = S (Φ i0 + b)` of
    /// the shifted period map, `b` the currents after one period from zero; the shift `S` moves
    /// every coil one place back (`(S x)_a = x_{a+1}`, a zero current enters in front).
    fn fixed_point(&self, q: &Mat<f64>, d: &[f64], b: Col<f64>) -> Col<f64> {
        let n = self.n;
        let period_decay: Vec<f64> = d
            .iter()
            .map(|dm| (-self.r * self.period / dm).exp())
            .collect();
        let scaled = Mat::from_fn(n, n, |i, m| q[(i, m)] * period_decay[m]);
        let phi = &scaled * q.transpose();
        shifted_fixed_point(&phi, &b, 1)
    }

    /// Forces, resistive power and the current pulse from the window currents at each sample.
    fn steady_state(&self, currents: &[Col<f64>]) -> SteadyState {
        let s_per = self.s_per;
        let mut lift = vec![0.0; s_per];
        let mut drag = vec![0.0; s_per];
        let mut lateral = vec![0.0; s_per];
        let mut power = 0.0;
        let mut pulse = Vec::with_capacity(self.n * s_per);
        for (s, i) in currents.iter().enumerate() {
            let t = s as f64 * self.dt;
            for (k, g) in self.grads(t).iter().enumerate() {
                lift[s] += i[k] * g[2];
                drag[s] -= i[k] * g[0];
                lateral[s] += i[k] * g[1];
                pulse.push((t - (self.j_rear + k as i64) as f64 * self.period, i[k]));
            }
            power += self.r * i.squared_norm_l2() / s_per as f64;
        }
        pulse.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (speed, gap, period) = (self.speed, self.gap, self.period);
        SteadyState::from_samples(speed, gap, period, lift, drag, lateral, pulse, power)
    }
}
