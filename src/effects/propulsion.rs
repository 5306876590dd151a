//! Propulsion of a free surge (report Eq. 14): the thrust `F_p` on the longitudinal
//! coordinate `x`, and the state of its speed controller.
//!
//! ```text
//! held:            x = v_0 t (not a degree of freedom; the propulsion supplies the drag)
//! constant thrust: F_p = F_0
//! speed control:   F_p = sat(F_0 + k_p (v_0 - ẋ) + k_i s),   ṡ = v_0 - ẋ   (PI loop)
//! ```
//!
//! `F_0` is the thrust of the steady motion (mean magnetic drag plus aerodynamic drag at the
//! operating speed `v_0`), `s` the integral of the speed error (m), `sat` the clamp to
//! `|F_p| <= F_max` when a limit is given; while the thrust is at the limit and the error
//! drives it further, `ṡ = 0` (conditional integration, no wind-up).
//!
//! Linearised about the steady motion (`ẋ = v_0`, `s = 0`, not at the limit):
//! `δF_p = -k_p δẋ + k_i δs`, `δṡ = -δẋ`: the `D_xx` term `-k_p` of the Jacobian, the force
//! from the controller state `H = ∂F_p/∂s = k_i` and the controller's rate `G = ∂ṡ/∂ẋ = -1`.
//! Power on the vehicle: `F_p ẋ` (the propulsion work of the energy balance).
//!
//! Bandwidth and damping ratio: without the magnetic forces the loop is
//! `m δẍ + k_p δẋ + k_i δx = 0` (`δs = -δx` up to a constant), a second-order system of natural
//! frequency `ω_c = √(k_i/m)` and damping ratio `k_p / (2 √(k_i m))`; so `k_i = m ω_c²`,
//! `k_p = 2 ζ_c m ω_c` with `ω_c = 2π f_c`.

use crate::case::PropulsionSpec;
use crate::geometry::Dof;
use std::f64::consts::PI;

/// Damping ratio of the speed loop when only its bandwidth is given: `1/√2`, the usual
/// design value (a critically damped loop, 1, has a double root, which the Hill route's root
/// search separates badly once the magnetic forces split it).
pub const DEFAULT_LOOP_DAMPING: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// How the thrust is set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ThrustLaw {
    /// The speed is held (`x` not free): ideal propulsion of infinite stiffness.
    Held,
    /// Constant thrust `F_0`.
    Constant,
    /// PI loop on the speed error.
    SpeedControl {
        /// Proportional gain `k_p` (N s/m).
        kp: f64,
        /// Integral gain `k_i` (N/m).
        ki: f64,
        /// Largest thrust magnitude (N), if limited.
        limit: Option<f64>,
    },
}

impl ThrustLaw {
    /// The law of a validated case section, for a vehicle of mass `mass` (kg).
    pub fn from_spec(spec: &PropulsionSpec, mass: f64) -> ThrustLaw {
        match spec.model.as_str() {
            "constant_thrust" => ThrustLaw::Constant,
            "speed_control" => {
                let (kp, ki) = match spec.bandwidth_hz {
                    Some(f) => {
                        let w = 2.0 * PI * f;
                        let zeta = spec.damping_ratio.unwrap_or(DEFAULT_LOOP_DAMPING);
                        (2.0 * zeta * mass * w, mass * w * w)
                    }
                    None => (
                        spec.proportional_gain_n_s_m.unwrap_or(0.0),
                        spec.integral_gain_n_m.unwrap_or(0.0),
                    ),
                };
                ThrustLaw::SpeedControl {
                    kp,
                    ki,
                    limit: spec.thrust_limit_n,
                }
            }
            _ => ThrustLaw::Held,
        }
    }

    /// The surge is a degree of freedom.
    pub fn frees_surge(&self) -> bool {
        !matches!(self, ThrustLaw::Held)
    }

    /// Number of controller states (the integral of the speed error for a PI loop).
    pub fn controller_states(&self) -> usize {
        match self {
            ThrustLaw::SpeedControl { .. } => 1,
            _ => 0,
        }
    }

    /// Name as the case file writes it.
    pub fn name(&self) -> &'static str {
        match self {
            ThrustLaw::Held => "held",
            ThrustLaw::Constant => "constant_thrust",
            ThrustLaw::SpeedControl { .. } => "speed_control",
        }
    }
}

/// The propulsion of the free surge at one operating point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Propulsion {
    /// The law.
    pub law: ThrustLaw,
    /// Thrust of the steady motion `F_0` (N).
    pub base: f64,
    /// Operating speed `v_0` (m/s).
    pub speed: f64,
}

/// The linearisation of the thrust about the steady motion: `δF_p = dv δẋ + ds δs`,
/// `δṡ = rate_dv δẋ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustJacobian {
    /// `∂F_p/∂ẋ` (N s/m).
    pub dv: f64,
    /// `∂F_p/∂s` (N/m); zero without a controller state.
    pub ds: f64,
    /// `∂ṡ/∂ẋ`; zero without a controller state.
    pub rate_dv: f64,
}

impl Propulsion {
    /// The unsaturated thrust and its clamped value at surge rate `v` and controller state `s`.
    fn raw_and_clamped(&self, v: f64, s: &[f64]) -> (f64, f64) {
        match self.law {
            ThrustLaw::Held | ThrustLaw::Constant => (self.base, self.base),
            ThrustLaw::SpeedControl { kp, ki, limit } => {
                let f = self.base + kp * (self.speed - v) + ki * s.first().copied().unwrap_or(0.0);
                (f, limit.map_or(f, |l| f.clamp(-l, l)))
            }
        }
    }

    /// Thrust `F_p` (N) at surge rate `v` (m/s) and controller state `s`.
    pub fn thrust(&self, v: f64, s: &[f64]) -> f64 {
        self.raw_and_clamped(v, s).1
    }

    /// Add `F_p` to the generalised forces `out` (on `x`).
    pub fn add_force(&self, qd: &[f64; 6], s: &[f64], out: &mut [f64; 6]) {
        if self.law.frees_surge() {
            out[Dof::X.index()] += self.thrust(qd[Dof::X.index()], s);
        }
    }

    /// Rates of the controller states `ṡ` into `out` (length [`ThrustLaw::controller_states`]).
    pub fn controller_rate(&self, v: f64, s: &[f64], out: &mut [f64]) {
        if let ThrustLaw::SpeedControl { .. } = self.law {
            let error = self.speed - v;
            let (raw, clamped) = self.raw_and_clamped(v, s);
            // At the limit, integrate only the error that brings the thrust back inside.
            let winding_up = raw != clamped && (raw - clamped).signum() == error.signum();
            out[0] = if winding_up { 0.0 } else { error };
        }
    }

    /// The linearisation about the steady motion (module docs).
    pub fn jacobian(&self) -> ThrustJacobian {
        match self.law {
            ThrustLaw::SpeedControl { kp, ki, .. } => ThrustJacobian {
                dv: -kp,
                ds: ki,
                rate_dv: -1.0,
            },
            _ => ThrustJacobian {
                dv: 0.0,
                ds: 0.0,
                rate_dv: 0.0,
            },
        }
    }

    /// Power of the thrust on the vehicle `F_p ẋ` (W).
    pub fn power(&self, v: f64, s: &[f64]) -> f64 {
        if self.law.frees_surge() {
            self.thrust(v, s) * v
        } else {
            0.0
        }
    }
}
