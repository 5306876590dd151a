//! Reference problems with known solutions, shared by the tests and benchmarks of the
//! integrator.
//!
//! - [`Decay`]: $y' = -k y$, $y(t) = y_0 e^{-kt}$.
//! - [`Oscillator`]: $x'' = -\omega^2 x$ as $(x, v)$, $x = \cos\omega t$ for $x(0)=1, v(0)=0$.
//! - [`LotkaVolterra`]: $x' = \alpha x - \beta x y$, $y' = \delta x y - \gamma y$, which conserves
//!   $V = \delta x - \gamma \ln x + \beta y - \alpha \ln y$.
//! - [`Arenstorf`]: the restricted three-body orbit of Hairer, Nørsett & Wanner (Section II.0,
//!   Eq. 0.1 and Fig. 0.1), periodic with period [`ARENSTORF_PERIOD`] from [`ARENSTORF_Y0`].
//! - [`BlowUp`]: $y' = y^2$, $y(0) = 1$, $y = 1/(1-t)$, singular at $t = 1$.

use super::OdeSystem;

/// $y' = -k y$ (scalar).
#[derive(Clone, Copy, Debug)]
pub struct Decay {
    /// Decay rate $k$ (1/s).
    pub k: f64,
}

impl OdeSystem for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = -self.k * y[0];
    }
}

/// Harmonic oscillator $x'' = -\omega^2 x$ with state $(x, v)$.
#[derive(Clone, Copy, Debug)]
pub struct Oscillator {
    /// Angular frequency $\omega$ (rad/s).
    pub omega: f64,
}

impl Oscillator {
    /// Exact state at time `t` for $x(0) = 1$, $v(0) = 0$.
    pub fn exact(&self, t: f64) -> [f64; 2] {
        let w = self.omega;
        [(w * t).cos(), -w * (w * t).sin()]
    }
}

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[1];
        dydt[1] = -self.omega * self.omega * y[0];
    }
}

/// Lotka–Volterra predator–prey equations.
#[derive(Clone, Copy, Debug)]
pub struct LotkaVolterra {
    /// Prey growth rate $\alpha$.
    pub alpha: f64,
    /// Predation rate $\beta$.
    pub beta: f64,
    /// Predator growth per prey $\delta$.
    pub delta: f64,
    /// Predator death rate $\gamma$.
    pub gamma: f64,
}

impl LotkaVolterra {
    /// The conserved quantity $V(x, y)$.
    pub fn invariant(&self, y: &[f64]) -> f64 {
        self.delta * y[0] - self.gamma * y[0].ln() + self.beta * y[1] - self.alpha * y[1].ln()
    }
}

impl OdeSystem for LotkaVolterra {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = self.alpha * y[0] - self.beta * y[0] * y[1];
        dydt[1] = self.delta * y[0] * y[1] - self.gamma * y[1];
    }
}

/// Mass ratio of the Arenstorf problem (Earth–Moon), Hairer et al. Eq. (0.1).
pub const ARENSTORF_MU: f64 = 0.012277471;
/// Initial state $(y_1, y_2, y_1', y_2')$ of the periodic Arenstorf orbit (Hairer et al.,
/// Eq. 0.2).
pub const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.001_585_106_379_082_5];
/// Period of the Arenstorf orbit (Hairer et al., Eq. 0.2).
pub const ARENSTORF_PERIOD: f64 = 17.065_216_560_157_96;

/// Restricted three-body problem in rotating coordinates, state $(y_1, y_2, y_1', y_2')$.
#[derive(Clone, Copy, Debug, Default)]
pub struct Arenstorf;

impl OdeSystem for Arenstorf {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let mu = ARENSTORF_MU;
        let mu1 = 1.0 - mu;
        let d1 = ((y[0] + mu).powi(2) + y[1] * y[1]).powf(1.5);
        let d2 = ((y[0] - mu1).powi(2) + y[1] * y[1]).powf(1.5);
        dydt[0] = y[2];
        dydt[1] = y[3];
        dydt[2] = y[0] + 2.0 * y[3] - mu1 * (y[0] + mu) / d1 - mu * (y[0] - mu1) / d2;
        dydt[3] = y[1] - 2.0 * y[2] - mu1 * y[1] / d1 - mu * y[1] / d2;
    }
}

/// $y' = y^2$: from $y(0) = 1$ the solution $1/(1-t)$ blows up at $t = 1$.
#[derive(Clone, Copy, Debug, Default)]
pub struct BlowUp;

impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[0] * y[0];
    }
}
