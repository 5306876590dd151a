//! Evaluating one design: the steady state at every design speed, the harmonic residuals of the
//! objective and the normalised constraints; counters of the model evaluations.
//!
//! A design is a flat guideway's ([`steady_spectral`] at the design gap; ζ by the Hill route)
//! or, for a case with `[network]`, a coil network's ([`network_steady`] at the design height
//! `z` of the magnets' centres, the vehicle otherwise at rest; ζ by the Hill route on the
//! mesh currents, [`network_stability_point_by`], as on the flat guideway): [`DesignModel`]. Both give one
//! [`SteadyState`] of forces over one coil (unit) period, so the objective and constraints are
//! the same expressions.

use super::design::Problem;
use crate::case::Case;
use crate::geometry::Pose;
use crate::model::Maglev;
use crate::network::equilibrium::height_equilibrium;
use crate::network::from_case::network_model;
use crate::network::steady::{network_steady, NetworkModel};
use crate::stability::curve::{network_stability_point_by, stability_point, Method};
use crate::steady::{equilibrium_gap, steady_spectral, SteadyState};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Scale of the damping constraint `(ζ − ζ_min) / max(ζ_min, ZETA_SCALE)`: ζ of the report's
/// cases is of order 0.01-0.1.
const ZETA_SCALE: f64 = 0.01;

/// The model of one design: the flat guideway's, or a coil network's (module docs).
#[derive(Clone, Debug)]
pub enum DesignModel {
    /// Coil rows under the magnets.
    Flat(Maglev),
    /// A `[network]` guideway unit.
    Network {
        /// The vehicle and numerics.
        model: Maglev,
        /// The unit, its magnets and numerics.
        net: Box<NetworkModel>,
    },
}

impl DesignModel {
    /// The model of `case`; `Err` with the network's message when its unit does not build.
    pub fn of(case: &Case) -> Result<DesignModel, String> {
        let model = Maglev::from_case(case);
        match network_model(case) {
            None => Ok(DesignModel::Flat(model)),
            Some(Ok(net)) => Ok(DesignModel::Network {
                model,
                net: Box::new(net),
            }),
            Some(Err(e)) => Err(format!("[network]: {e}")),
        }
    }

    /// The vehicle model.
    pub fn maglev(&self) -> &Maglev {
        match self {
            DesignModel::Flat(m) | DesignModel::Network { model: m, .. } => m,
        }
    }

    /// The steady state at `speed` and the design gap (a network: the height `z`).
    pub fn steady(&self, speed: f64, gap: f64) -> SteadyState {
        match self {
            DesignModel::Flat(m) => steady_spectral(m, speed, gap),
            DesignModel::Network { net, .. } => {
                let pose = Pose {
                    q: [0.0, 0.0, gap, 0.0, 0.0, 0.0],
                };
                network_steady(net, speed, &pose).state
            }
        }
    }

    /// The least-damped ζ at `speed` at the equilibrium in `range` (NaN when there is none or
    /// the route fails): the Hill route, on a flat guideway or a network's mesh currents.
    pub fn least_damped_zeta(&self, speed: f64, range: (f64, f64)) -> f64 {
        let point = match self {
            DesignModel::Flat(m) => stability_point(m, speed, range, Method::Hill),
            DesignModel::Network { model, net } => {
                network_stability_point_by(model, net, speed, range, Method::Hill)
            }
        };
        point.least_damped().map_or(f64::NAN, |m| m.zeta)
    }

    /// The gap (a network: height) in `range` where the mean lift carries the weight at
    /// `speed`; `Err` says why there is none.
    pub fn equilibrium(&self, speed: f64, range: (f64, f64)) -> Result<f64, String> {
        match self {
            DesignModel::Flat(m) => {
                let eq = equilibrium_gap(m, speed, range.0, range.1);
                eq.gap().ok_or_else(|| format!("{eq:?}"))
            }
            DesignModel::Network { model, net } => {
                let weight = model.vehicle.total_weight();
                let eq = height_equilibrium(net, speed, 0.0, weight, range);
                eq.height_and_stiffness(weight)
                    .map(|(z_m, _)| z_m)
                    .map_err(|_| format!("{eq:?}"))
            }
        }
    }
}

/// What one design gives at one speed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SpeedMetrics {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Mean lift at the design gap (N).
    pub mean_lift_n: f64,
    /// Mean drag at the design gap (N).
    pub mean_drag_n: f64,
    /// Mean lift / mean drag.
    pub lift_to_drag: f64,
    /// Lift (max − min) / mean.
    pub lift_ripple_pp: f64,
    /// Drag (max − min) / mean.
    pub drag_ripple_pp: f64,
    /// Root-sum-square of the lift and drag harmonic amplitudes / mean, h = 1..K.
    pub ripple_rss: f64,
    /// Least-damped ζ at the equilibrium gap (Hill route), when the damping floor is asked.
    pub zeta: Option<f64>,
}

/// One evaluated design.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// Normalised design.
    pub u: Vec<f64>,
    /// Physical design (field units).
    pub x: Vec<f64>,
    /// Objective `max_v ‖r_v‖₂`.
    pub objective: f64,
    /// Residuals `r_v` (Re, Im of the lift then the drag coefficients), one vector per speed.
    #[serde(skip)]
    pub residuals: Vec<Vec<f64>>,
    /// Normalised constraints `c_i ≥ 0`, in the order of [`Evaluator::constraint_labels`].
    pub constraints: Vec<f64>,
    /// Per-speed numbers.
    pub metrics: Vec<SpeedMetrics>,
}

impl Evaluation {
    /// Total constraint violation `Σ max(0, −c_i)`.
    pub fn violation(&self) -> f64 {
        self.constraints.iter().map(|c| (-c).max(0.0)).sum()
    }

    /// ℓ1 merit `f + μ · violation`.
    pub fn merit(&self, penalty: f64) -> f64 {
        self.objective + penalty * self.violation()
    }
}

/// Complex Fourier coefficients `(Re, Im)` of harmonics `1..=k` of `samples` (one period, equal
/// spacing), relative to `|mean|`: their moduli are [`crate::steady::Ripple`]'s amplitudes.
pub fn harmonic_coefficients(samples: &[f64], k: usize) -> Vec<(f64, f64)> {
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    let scale = 2.0 / n / mean.abs().max(f64::MIN_POSITIVE);
    (1..=k)
        .map(|h| {
            let c = crate::steady::dft_bin(samples, h);
            (c.re * scale, c.im * scale)
        })
        .collect()
}

/// Evaluates designs of one problem and counts the model evaluations.
pub struct Evaluator<'a> {
    /// The problem.
    pub problem: &'a Problem,
    steady: AtomicUsize,
    stability: AtomicUsize,
}

impl<'a> Evaluator<'a> {
    /// A fresh evaluator (counters at zero).
    pub fn new(problem: &'a Problem) -> Evaluator<'a> {
        Evaluator {
            problem,
            steady: AtomicUsize::new(0),
            stability: AtomicUsize::new(0),
        }
    }

    /// Steady states computed so far.
    pub fn steady_states(&self) -> usize {
        self.steady.load(Ordering::Relaxed)
    }

    /// Stability points (Hill route) computed so far.
    pub fn stability_points(&self) -> usize {
        self.stability.load(Ordering::Relaxed)
    }

    /// Names of the constraints, in the order of [`Evaluation::constraints`].
    pub fn constraint_labels(&self) -> Vec<String> {
        let p = self.problem;
        let mut out = Vec::new();
        for v in &p.speeds {
            out.push(format!("mean lift >= weight at {v} m/s"));
            if let Some(x) = p.lift_drag_min {
                out.push(format!("lift/drag >= {x} at {v} m/s"));
            }
            if let Some(z) = p.zeta_min {
                out.push(format!("zeta >= {z} at {v} m/s"));
            }
        }
        out
    }

    /// The design at normalised `u`; `None` when the case rejects it or a result is not finite.
    pub fn evaluate(&self, u: &[f64]) -> Option<Evaluation> {
        let p = self.problem;
        let x = p.to_physical(u);
        let model = DesignModel::of(&p.case_at(&x).ok()?).ok()?;
        let weight = model.maglev().vehicle.total_weight();
        let per_speed: Vec<(Vec<f64>, Vec<f64>, SpeedMetrics)> = p
            .speeds
            .par_iter()
            .map(|&v| self.at_speed(&model, v, weight))
            .collect();
        let mut eval = Evaluation {
            u: u.to_vec(),
            x,
            objective: 0.0,
            residuals: vec![],
            constraints: vec![],
            metrics: vec![],
        };
        for (r, c, m) in per_speed {
            eval.objective = eval.objective.max(m.ripple_rss);
            eval.residuals.push(r);
            eval.constraints.extend(c);
            eval.metrics.push(m);
        }
        let finite = eval.objective.is_finite() && eval.constraints.iter().all(|c| c.is_finite());
        finite.then_some(eval)
    }

    /// Residual, constraints and metrics at one speed.
    fn at_speed(
        &self,
        model: &DesignModel,
        v: f64,
        weight: f64,
    ) -> (Vec<f64>, Vec<f64>, SpeedMetrics) {
        let p = self.problem;
        let s = model.steady(v, p.gap);
        self.steady.fetch_add(1, Ordering::Relaxed);
        let r = residual(&s, p.harmonics);
        let mut c = vec![s.mean_lift() / weight - 1.0];
        if let Some(floor) = p.lift_drag_min {
            c.push(s.lift_to_drag() / floor - 1.0);
        }
        let zeta = p.zeta_min.map(|floor| {
            let range = (p.base.operating.gap_min_m, p.base.operating.gap_max_m);
            let zeta = model.least_damped_zeta(v, range);
            self.stability.fetch_add(1, Ordering::Relaxed);
            c.push((zeta - floor) / floor.max(ZETA_SCALE));
            zeta
        });
        let m = SpeedMetrics {
            speed_m_s: v,
            mean_lift_n: s.mean_lift(),
            mean_drag_n: s.mean_drag(),
            lift_to_drag: s.lift_to_drag(),
            lift_ripple_pp: s.lift_ripple.peak_to_peak_over_mean,
            drag_ripple_pp: s.drag_ripple.peak_to_peak_over_mean,
            ripple_rss: r.iter().map(|x| x * x).sum::<f64>().sqrt(),
            zeta,
        };
        (r, c, m)
    }
}

/// The objective's residual of one steady state: Re, Im of the lift coefficients, then the drag's.
pub fn residual(s: &SteadyState, harmonics: usize) -> Vec<f64> {
    let lift = harmonic_coefficients(&s.lift, harmonics);
    let drag = harmonic_coefficients(&s.drag, harmonics);
    lift.iter()
        .chain(&drag)
        .flat_map(|&(re, im)| [re, im])
        .collect()
}

/// The steady state at the problem's first speed of the case's design and, when given, of the
/// design `best`, labelled `labels[0]` and `labels[1]` (the waveform figures of `optimize` and
/// `report`; not counted).
pub fn start_and_best_states(
    problem: &Problem,
    best: Option<&[f64]>,
    labels: [&str; 2],
) -> Result<Vec<(String, SteadyState)>, crate::case::CaseError> {
    let mut designs = vec![(labels[0], problem.base_design())];
    designs.extend(best.map(|x| (labels[1], x.to_vec())));
    designs
        .into_iter()
        .map(|(label, x)| {
            let mut states = design_states(problem, &x)?;
            Ok((label.to_string(), states.swap_remove(0)))
        })
        .collect()
}

/// Steady states of the physical design `x` at the problem's speeds and gap (for figures; not
/// counted).
pub fn design_states(
    problem: &Problem,
    x: &[f64],
) -> Result<Vec<SteadyState>, crate::case::CaseError> {
    let case = problem.case_at(x)?;
    let model = DesignModel::of(&case).map_err(|message| crate::case::CaseError::Parse {
        origin: "design".into(),
        message,
    })?;
    Ok(problem
        .speeds
        .par_iter()
        .map(|&v| model.steady(v, problem.gap))
        .collect())
}
