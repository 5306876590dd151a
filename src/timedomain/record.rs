//! What a run records: a [`Sample`] at every output time, a [`PeriodMean`] per coil period
//! (exact period integrals), the work counts and the [`Run`] that holds them, and how the
//! integrator's scaled states become them.

use super::energy::EnergyBudget;
use super::layout::Layout;
use super::rhs::{Coupled, Instant};
use super::window::Window;
use super::SimSpec;
use crate::geometry::Dof;

/// The state at one output time (SI; the pose `x` is the vehicle position: `v t` with the
/// speed held).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Pose `(x, y, z, θx, θy, θz)`; `z` is the gap.
    pub q: [f64; 6],
    /// Pose rates; `qd[2]` is the vertical speed.
    pub qd: [f64; 6],
    /// Lift `Q_z` (N).
    pub lift: f64,
    /// Drag `-Q_x` (N).
    pub drag: f64,
    /// Lateral force `Q_y` (N).
    pub lateral: f64,
    /// Propulsion power `F_p ẋ` (W): drag · v with the speed held.
    pub propulsion_power: f64,
    /// Thrust `F_p` (N): the drag with the speed held.
    pub thrust: f64,
    /// Vertical power `Q_z ż` (W).
    pub vertical_power: f64,
    /// Resistive power `Σ R i²` of the window coils (W).
    pub resistive_power: f64,
    /// Stored magnetic energy `½ iᵀ L_w i` (J).
    pub stored_energy: f64,
    /// Mechanical energy `½ Σ M q̇² + m g z` (J), with a car body's kinetic energy, springs
    /// and weight.
    pub mechanical_energy: f64,
    /// Car body pose (its centre of mass, [`crate::effects::suspension::CarBody`]); zero
    /// without a car body.
    pub body_q: [f64; 6],
    /// Car body pose rates.
    pub body_qd: [f64; 6],
}

/// Averages over one coil period `[m T, (m+1) T]` (exact integrals, no ripple).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PeriodMean {
    /// Mid-period time (s).
    pub t_mid: f64,
    /// Mean pose (locked coordinates: their value; `x`: the mid-period position).
    pub q: [f64; 6],
    /// Mean pose rates, `(q(t+T) - q(t)) / T`.
    pub qd: [f64; 6],
    /// Mean car body pose (locked coordinates: their static values; zero without a car
    /// body, `x` then too).
    pub body_q: [f64; 6],
    /// Mean car body pose rates.
    pub body_qd: [f64; 6],
}

/// A coordinate of a run: a dof of the bogie (the vehicle of `[vehicle]`) or of its car body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coordinate {
    /// A dof of the magnet-carrying vehicle.
    Bogie(Dof),
    /// A dof of the car body ([`crate::effects::suspension::CarBody`]).
    Body(Dof),
}

impl PeriodMean {
    /// The period mean of coordinate `c` and its mean rate.
    pub fn coordinate(&self, c: Coordinate) -> (f64, f64) {
        match c {
            Coordinate::Bogie(d) => (self.q[d.index()], self.qd[d.index()]),
            Coordinate::Body(d) => (self.body_q[d.index()], self.body_qd[d.index()]),
        }
    }
}

/// Work counts of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RunStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
}

/// The result of [`super::simulate`].
#[derive(Clone, Debug)]
pub struct Run {
    /// What was simulated.
    pub spec: SimSpec,
    /// Coil period `T` (s).
    pub period: f64,
    /// The moving window.
    pub window: Window,
    /// Output samples in time order.
    pub samples: Vec<Sample>,
    /// One mean per coil period.
    pub means: Vec<PeriodMean>,
    /// The energy balance.
    pub energy: EnergyBudget,
    /// Work counts.
    pub stats: RunStats,
    /// Window currents at the end (A); coil `k` is world coil `window.j_rear + periods + k`.
    pub final_currents: Vec<f64>,
    /// Weight the lift carries (N): the vehicle's `m g`, with a car body's
    /// ([`crate::vehicle::Vehicle::total_weight`]).
    pub weight: f64,
    /// The car body's free dofs (its coordinates in [`Sample::body_q`],
    /// [`PeriodMean::body_q`]); empty without a car body.
    pub body_free: Vec<Dof>,
    /// Slowest free decay of the circuits (s): the row of coils'
    /// ([`crate::guideway::Guideway::slowest_time_constant`]) or the network's
    /// ([`crate::network::steady::NetworkModel::slowest_time_constant`]); the fits start
    /// [`super::damping::SKIP_TIME_CONSTANTS`] of them after release.
    pub slowest_time_constant: f64,
}

impl Run {
    /// Time at which the pose was released (s).
    pub fn release_time(&self) -> f64 {
        self.spec.hold_periods as f64 * self.period
    }

    /// Largest `|ż|` over the output samples (m/s).
    pub fn max_vertical_speed(&self) -> f64 {
        self.samples
            .iter()
            .map(|s| s.qd[Dof::Z.index()].abs())
            .fold(0.0, f64::max)
    }
}

/// The window currents (A) of the scaled state `y`.
pub(super) fn currents(y: &[f64], layout: &Layout) -> Vec<f64> {
    y[..layout.n()].iter().map(|c| c * layout.i_scale).collect()
}

/// The period mean of the period from the scaled state `start` to `end` (which holds the
/// period integrals `∫ q dτ`), starting at `t0`.
pub(super) fn period_mean(
    layout: &Layout,
    start: &[f64],
    end: &[f64],
    t0: f64,
    spec: &SimSpec,
    body_base: &[f64; 6],
) -> PeriodMean {
    let t_mid = t0 + 0.5 * layout.period;
    // Free coordinates but the surge are replaced by their means; x and ẋ are the steady
    // motion's plus the mean departure.
    let mut q = [0.0, 0.0, spec.initial_gap, 0.0, 0.0, 0.0];
    let mut qd = [spec.speed, 0.0, 0.0, 0.0, 0.0, 0.0];
    for d in layout.free().iter().filter(|d| **d != Dof::X) {
        q[d.index()] = 0.0;
        qd[d.index()] = 0.0;
    }
    q[0] = spec.speed * t_mid;
    for (a, d) in layout.free().iter().enumerate() {
        // A free surge: the departure's mean added to the steady motion's.
        q[d.index()] += end[layout.qint(a)] * layout.pose_scale();
        qd[d.index()] +=
            (end[layout.pos(a)] - start[layout.pos(a)]) * layout.pose_scale() / layout.period;
    }
    // The car body: its locked coordinates at their static values, `x` with the motion.
    let (mut body_q, mut body_qd) = ([0.0; 6], [0.0; 6]);
    if !layout.state.body.is_empty() {
        body_q = *body_base;
        (body_q[0], body_qd[0]) = (spec.speed * t_mid, spec.speed);
    }
    let nb = layout.state.n_bogie_coordinates();
    for (a, d) in layout.state.body.iter().enumerate() {
        let c = nb + a;
        body_q[d.index()] = end[layout.qint(c)] * layout.pose_scale();
        body_qd[d.index()] =
            (end[layout.pos(c)] - start[layout.pos(c)]) * layout.pose_scale() / layout.period;
    }
    PeriodMean {
        t_mid,
        q,
        qd,
        body_q,
        body_qd,
    }
}

/// Turns raw states into [`Sample`]s.
pub(super) struct Collector {
    pub(super) samples: Vec<Sample>,
    dpsi: Vec<f64>,
}

impl Collector {
    pub(super) fn new(capacity: usize) -> Collector {
        Collector {
            samples: Vec::with_capacity(capacity),
            dpsi: Vec::new(),
        }
    }

    pub(super) fn push(&mut self, sys: &Coupled<'_>, t0: f64, tau: f64, y: &[f64]) {
        self.dpsi.resize(sys.layout.n(), 0.0);
        let now: Instant = sys.evaluate(tau, y, &mut self.dpsi);
        let mut q = now.q;
        q[0] += sys.speed * t0;
        let mut body_pose = now.p;
        if sys.mechanics.body.is_some() {
            body_pose[0] += sys.speed * t0;
        }
        let ctrl = sys.layout.controllers(y);
        self.samples.push(Sample {
            t: t0 + tau,
            q,
            qd: now.qd,
            lift: now.gen[Dof::Z.index()],
            drag: -now.gen[Dof::X.index()],
            lateral: now.gen[Dof::Y.index()],
            propulsion_power: sys.propulsion_power(&now, &ctrl),
            thrust: if sys.layout.free().contains(&Dof::X) {
                sys.mechanics.propulsion.thrust(now.qd[0], &ctrl)
            } else {
                -now.gen[Dof::X.index()]
            },
            vertical_power: now.gen[Dof::Z.index()] * now.qd[Dof::Z.index()],
            resistive_power: now.resistive,
            stored_energy: sys.window.stored_energy_rows(&currents(y, &sys.layout)),
            mechanical_energy: sys.mechanical_energy(&now),
            body_q: body_pose,
            body_qd: now.pd,
        });
    }
}
