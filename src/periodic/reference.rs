//! Reference periodic systems with known Floquet data, shared by tests and benchmarks.
//!
//! All second-order equations are written as first-order systems in $(y, y')$.
//! - [`Mathieu`]: $y'' + (a - 2q\cos 2t)\,y = 0$, $T = \pi$. At $q = 1$ the characteristic
//!   values [`MATHIEU_Q1`] bound the stability regions: there $\mathrm{tr}\,M/2 = \pm 1$.
//!   Source: Abramowitz & Stegun, Table 20.1 ($q = 1$), and scipy 1.17 `mathieu_a`/`mathieu_b`
//!   as quoted in `DESIGN.md` Section 5. At $(a, q) = (1, 0.2)$ (inside the first instability
//!   tongue): [`MATHIEU_UNSTABLE`], from DOP853 at `rtol = 1e-12` (`DESIGN.md`).
//! - [`DampedMathieu`]: $y'' + 2\zeta y' + (a - 2q\cos 2t)y = 0$. With $y = e^{-\zeta t}u$,
//!   $u'' + (a - \zeta^2 - 2q\cos 2t)u = 0$, so its multipliers are $e^{-\zeta\pi}$ times those
//!   of `Mathieu { a: a - zeta^2, q }`, and $\det M = e^{-2\zeta\pi}$ (Liouville).
//! - [`Meissner`]: $y'' + (a + b\,\mathrm{sgn}\cos t)y = 0$, $T = 2\pi$, with the closed-form
//!   trace [`meissner_half_trace`] from the constant-coefficient transfer matrices.
//! - [`Constant`]: constant $A$; the exponents are the eigenvalues of $A$ (mod $i\Omega$).
//! - [`CyclicChain`]: a ring of coupled Mathieu oscillators, oscillator $j$ pumped with phase
//!   lag $2\pi j/N$, so that a shift by $T/N$ maps the system onto itself with indices raised
//!   by one: $(R\,\Phi(T/N))^N = \Phi(T)$ for the cyclic shift $R$ of [`CyclicChain::shift_map`]
//!   (the situation of the maglev coil shift).
use std::f64::consts::PI;

use faer::{c64, Mat};

use super::{FourierSeries, PeriodicSystem};

/// A characteristic value of the Mathieu equation and the half-trace it implies.
#[derive(Clone, Copy, Debug)]
pub struct CharacteristicValue {
    /// Name in the usual notation (`a0`, `b1`, ...).
    pub name: &'static str,
    /// Value of $a$ at $q = 1$.
    pub a: f64,
    /// $\mathrm{tr}\,M/2$ there: $+1$ for period-$\pi$ solutions, $-1$ for period $2\pi$.
    pub half_trace: f64,
}

/// Characteristic values at $q = 1$ to 9 decimals (A&S Table 20.1; scipy 1.17).
pub const MATHIEU_Q1: [CharacteristicValue; 5] = [
    CharacteristicValue {
        name: "a0",
        a: -0.455138604,
        half_trace: 1.0,
    },
    CharacteristicValue {
        name: "b1",
        a: -0.110248817,
        half_trace: -1.0,
    },
    CharacteristicValue {
        name: "a1",
        a: 1.859108073,
        half_trace: -1.0,
    },
    CharacteristicValue {
        name: "b2",
        a: 3.917024773,
        half_trace: 1.0,
    },
    CharacteristicValue {
        name: "a2",
        a: 4.371300983,
        half_trace: 1.0,
    },
];

/// Unstable Mathieu case `(a, q, tr M / 2, Re lambda)` = (1, 0.2, -1.0492912627, 0.0995364373).
pub const MATHIEU_UNSTABLE: (f64, f64, f64, f64) = (1.0, 0.2, -1.0492912627, 0.0995364373);

/// Mathieu equation $y'' + (a - 2q\cos 2t)y = 0$, period $\pi$.
#[derive(Clone, Copy, Debug)]
pub struct Mathieu {
    /// Parameter $a$.
    pub a: f64,
    /// Parameter $q$.
    pub q: f64,
}

impl PeriodicSystem for Mathieu {
    fn dim(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        PI
    }
    fn matrix(&mut self, t: f64, a: &mut [f64]) {
        a.copy_from_slice(&[0.0, 1.0, -(self.a - 2.0 * self.q * (2.0 * t).cos()), 0.0]);
    }
}

impl Mathieu {
    /// Exact Fourier series ($\Omega = 2$): $A_0$ has rows $(0, 1)$ and $(-a, 0)$,
    /// $A_{\pm1}$ has rows $(0, 0)$ and $(q, 0)$.
    pub fn series(&self) -> FourierSeries {
        let m = |v: [f64; 4]| Mat::from_fn(2, 2, |i, j| c64::new(v[2 * i + j], 0.0));
        let side = m([0.0, 0.0, self.q, 0.0]);
        FourierSeries::new(PI, vec![side.clone(), m([0.0, 1.0, -self.a, 0.0]), side])
    }
}

/// Damped Mathieu equation $y'' + 2\zeta y' + (a - 2q\cos 2t)y = 0$, period $\pi$.
#[derive(Clone, Copy, Debug)]
pub struct DampedMathieu {
    /// Parameter $a$.
    pub a: f64,
    /// Parameter $q$.
    pub q: f64,
    /// Damping ratio $\zeta$.
    pub zeta: f64,
}

impl PeriodicSystem for DampedMathieu {
    fn dim(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        PI
    }
    fn matrix(&mut self, t: f64, a: &mut [f64]) {
        let k = self.a - 2.0 * self.q * (2.0 * t).cos();
        a.copy_from_slice(&[0.0, 1.0, -k, -2.0 * self.zeta]);
    }
}

/// Breakpoints of $\mathrm{sgn}\cos t$ in $(0, 2\pi)$.
const MEISSNER_BREAKS: [f64; 2] = [0.5 * PI, 1.5 * PI];

/// Meissner equation $y'' + (a + b\,\mathrm{sgn}\cos t)y = 0$, period $2\pi$.
#[derive(Clone, Copy, Debug)]
pub struct Meissner {
    /// Mean stiffness $a$.
    pub a: f64,
    /// Stiffness jump amplitude $b$.
    pub b: f64,
}

impl PeriodicSystem for Meissner {
    fn dim(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        2.0 * PI
    }
    fn matrix(&mut self, t: f64, a: &mut [f64]) {
        // Value on the open intervals; at a breakpoint the integrator never samples both sides.
        let sgn = if (t - MEISSNER_BREAKS[0]) * (t - MEISSNER_BREAKS[1]) < 0.0 {
            -1.0
        } else {
            1.0
        };
        a.copy_from_slice(&[0.0, 1.0, -(self.a + self.b * sgn), 0.0]);
    }
    fn breakpoints(&self) -> &[f64] {
        &MEISSNER_BREAKS
    }
}

/// $(C, S)$ of the transfer matrix, rows $(C, S)$ and $(-cS, C)$, of $y'' + c\,y = 0$ over
/// time `tau`:
/// $C = \cos\omega\tau$, $S = \sin(\omega\tau)/\omega$ for $c = \omega^2 > 0$; hyperbolic for
/// $c < 0$; $(1, \tau)$ for $c = 0$.
pub fn transfer_cs(c: f64, tau: f64) -> (f64, f64) {
    if c > 0.0 {
        let w = c.sqrt();
        ((w * tau).cos(), (w * tau).sin() / w)
    } else if c < 0.0 {
        let w = (-c).sqrt();
        ((w * tau).cosh(), (w * tau).sinh() / w)
    } else {
        (1.0, tau)
    }
}

/// Closed-form $\mathrm{tr}\,M/2$ of the Meissner equation: the trace is invariant under
/// cyclic shifts, so it is that of the product of the transfer matrices for stiffness
/// $c_- = a - b$ over $\pi$ and $c_+ = a + b$ over $\pi$:
/// $\mathrm{tr}\,M/2 = C_+C_- - \tfrac12(c_+ + c_-)S_+S_-$.
pub fn meissner_half_trace(a: f64, b: f64) -> f64 {
    let (cp, cm) = (a + b, a - b);
    let (c1, s1) = transfer_cs(cp, PI);
    let (c2, s2) = transfer_cs(cm, PI);
    c1 * c2 - 0.5 * (cp + cm) * s1 * s2
}

/// A constant-coefficient system presented as periodic with an arbitrary period.
#[derive(Clone, Debug)]
pub struct Constant {
    /// Dimension $n$.
    pub n: usize,
    /// $A$, row-major.
    pub a: Vec<f64>,
    /// Period $T$ used for the monodromy.
    pub period: f64,
}

impl PeriodicSystem for Constant {
    fn dim(&self) -> usize {
        self.n
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn matrix(&mut self, _t: f64, a: &mut [f64]) {
        a.copy_from_slice(&self.a);
    }
}

/// Ring of $N$ Mathieu oscillators with nearest-neighbour springs:
/// $x_j'' + (a - 2q\cos(\Omega t - 2\pi j/N))x_j + c(2x_j - x_{j-1} - x_{j+1}) = 0$,
/// $\Omega = 2\pi/T_{ring}$, state $(x_0..x_{N-1}, x_0'..x_{N-1}')$. The monodromy runs
/// over `interval` ($T_{ring}$, or $T_{ring}/N$ with the post-map [`Self::shift_map`]).
#[derive(Clone, Copy, Debug)]
pub struct CyclicChain {
    /// Number of oscillators $N$ (state dimension $2N$).
    pub oscillators: usize,
    /// Mean stiffness $a$.
    pub a: f64,
    /// Pumping amplitude $q$.
    pub q: f64,
    /// Coupling stiffness $c$.
    pub coupling: f64,
    /// Period $T_{ring}$ of the coefficients.
    pub ring_period: f64,
    /// Integration interval reported as [`PeriodicSystem::period`].
    pub interval: f64,
}

impl CyclicChain {
    /// The shift $R$ with $(Rx)_j = x_{j+1 \bmod N}$ on positions and velocities alike.
    pub fn shift_map(&self) -> Mat<f64> {
        let n = self.oscillators;
        Mat::from_fn(2 * n, 2 * n, |i, j| {
            let (bi, bj) = (i / n, j / n);
            f64::from(u8::from(bi == bj && j % n == (i % n + 1) % n))
        })
    }
}

impl PeriodicSystem for CyclicChain {
    fn dim(&self) -> usize {
        2 * self.oscillators
    }
    fn period(&self) -> f64 {
        self.interval
    }
    fn matrix(&mut self, t: f64, a: &mut [f64]) {
        let n = self.oscillators;
        let dim = 2 * n;
        let omega = 2.0 * PI / self.ring_period;
        a.fill(0.0);
        for j in 0..n {
            a[j * dim + n + j] = 1.0;
            let phase = omega * t - 2.0 * PI * j as f64 / n as f64;
            let row = (n + j) * dim;
            a[row + j] = -(self.a - 2.0 * self.q * phase.cos()) - 2.0 * self.coupling;
            a[row + (j + 1) % n] += self.coupling;
            a[row + (j + n - 1) % n] += self.coupling;
        }
    }
}
