//! Design of the secondary damping with several variables: the damper rates `c_g` (N s/m per
//! element) of element groups `g`, each a set of `[suspension]` elements along one axis, that
//! minimise the total rate `Σ_g n_g c_g` (`n_g` elements in the group) subject to `ζ ≥ ζ_target`
//! for every mode at every speed of a grid (Floquet route at each speed's equilibrium gap).
//!
//! **Start**: every group at the one rate of the 1-D design ([`super::suspension`]'s search,
//! [`super::damping::smallest_root`]), which is feasible. If that fails (target out of reach,
//! met without damping, no speed checked) the 1-D outcome is the answer.
//!
//! **Sequential linear programming** in the normalised rates `u_g = c_g / c_0` (`c_0` the 1-D
//! rate): at a feasible iterate the constraints `ζ_i(u) - ζ_target` (one per speed and mode,
//! the mode named by its coordinate, `bogie.z`, `body.pitch`) and their gradients by forward
//! differences (step [`FD_STEP`] of each `u_g`; one extra curve per group) give the LP
//! ```text
//! min_{d,s}  Σ_g n_g d_g + μ Σ_i s_i
//!   ζ_i - ζ_target - β + ∇ζ_i·d + s_i ≥ 0,  s_i ≥ 0,  max(-Δ, -u_g) ≤ d_g ≤ Δ
//! ```
//! solved by Clarabel ([`super::subproblem::solve_linear_step`]). The trial `u + d` is accepted
//! when it meets the target (a curve at the trial rates) and lowers the total; then `Δ` doubles
//! (at most [`MAX_RADIUS`]) and the buffer `β` halves. A trial that misses the target (the
//! constraints curve between the linearisation and the trial) halves `Δ` and raises `β` to the
//! miss, so the next step aims inside; a trial that meets the target without lowering the total
//! halves `Δ`. The iteration stops when `Δ` falls below `rel_tol`, when the LP predicts a gain
//! below `rel_tol` of the total, or after [`MAX_ITERATIONS`]. Every accepted iterate meets the
//! target, so the reported rates do; their total is never above the uniform start's.

use super::damping::DampingStatus;
use super::subproblem::solve_linear_step;
use super::suspension::{
    elements_along, smallest_secondary_damper, SecondaryDamper, SuspensionDesignError,
};
use crate::geometry::Dof;
use crate::model::Maglev;
use crate::stability::curve::{stability_curve, Method, Outcome};

/// Forward-difference step of the normalised rates (relative to the 1-D rate): ζ changes by
/// ~1e-5 over it against the Floquet route's ~1e-9 round-off, and the constraints' curvature
/// over it is below the trust region's test.
pub const FD_STEP: f64 = 1e-3;
/// Largest trust-region radius (normalised rates).
pub const MAX_RADIUS: f64 = 0.5;
/// Most LP steps.
pub const MAX_ITERATIONS: usize = 30;
/// Penalty weight of the elastic slacks (the objective's gradient is of order one per group).
const PENALTY: f64 = 1e3;
/// Smallest normalising rate `c_0` (N s/m): the 1-D rate is positive when it was found.
const RATE_FLOOR: f64 = 1.0;
/// Constraints more than this above the target are left out of the LP (they cannot bind
/// within one trust region: ζ moves by ~0.05 over the whole rate).
const NEAR_ACTIVE: f64 = 0.25;

/// A design variable: the damper rate along `axis` of the elements `elements`.
#[derive(Clone, Debug, PartialEq)]
pub struct DamperGroup {
    /// The axis (`x`, `y`, `z`).
    pub axis: Dof,
    /// The elements (indices into `[suspension] elements_x_m`).
    pub elements: Vec<usize>,
}

/// One group per element along `axis` (after checking the axis as the 1-D design does).
pub fn per_element_groups(
    model: &Maglev,
    axis: Dof,
) -> Result<Vec<DamperGroup>, SuspensionDesignError> {
    let (n, _, _) = elements_along(model, axis)?;
    Ok((0..n)
        .map(|e| DamperGroup {
            axis,
            elements: vec![e],
        })
        .collect())
}

/// `model` with group `g`'s dampers at `rates[g]` (N s/m); the other rates as in the case.
pub fn with_group_rates(model: &Maglev, groups: &[DamperGroup], rates: &[f64]) -> Maglev {
    let mut m = model.clone();
    if let Some(body) = m.vehicle.body.as_mut() {
        for (g, &c) in groups.iter().zip(rates) {
            for &e in &g.elements {
                body.elements[e].damper[g.axis.index()] = c;
            }
        }
    }
    m
}

/// ζ of every (speed, mode) at `rates`, or `None` when a checked speed failed or lost a mode
/// (counts as missing the target).
fn mode_zetas(
    model: &Maglev,
    speeds: &[f64],
    gap_range: (f64, f64),
    groups: &[DamperGroup],
    rates: &[f64],
) -> Option<Vec<(f64, String, f64)>> {
    let m = with_group_rates(model, groups, rates);
    let mut out = Vec::new();
    for p in stability_curve(&m, speeds, gap_range, Method::Floquet) {
        match &p.outcome {
            Outcome::Modes { modes } => out.extend(
                modes
                    .iter()
                    .map(|md| (p.speed_m_s, md.dof.clone(), md.zeta)),
            ),
            Outcome::NoEquilibrium { .. } => {}
            Outcome::Failed { .. } => return None,
        }
    }
    Some(out)
}

/// `min ζ - target` of a set of mode ζ (`-∞` for a failed set).
fn margin_of(z: &Option<Vec<(f64, String, f64)>>, target: f64) -> f64 {
    z.as_ref().map_or(f64::NEG_INFINITY, |z| {
        z.iter().map(|m| m.2).fold(f64::INFINITY, f64::min) - target
    })
}

/// One group of the result.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct GroupRate {
    /// The axis (`x`, `y`, `z`).
    pub axis: &'static str,
    /// The elements.
    pub elements: Vec<usize>,
    /// The rate per element (N s/m).
    pub damper_n_s_m: f64,
}

/// ζ of one mode at one speed at the designed rates.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ModeZeta {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// The mode's coordinate (`bogie.z`, `body.pitch`).
    pub mode: String,
    /// Its ζ.
    pub zeta: f64,
}

/// The design of several damper groups.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct GroupsDesign {
    /// The target ζ.
    pub target_zeta: f64,
    /// The groups and their rates.
    pub groups: Vec<GroupRate>,
    /// `Σ_g n_g c_g` (N s/m).
    pub total_n_s_m: f64,
    /// The same total with every group at the 1-D design's rate (the start).
    pub uniform_total_n_s_m: f64,
    /// The 1-D design's rate (N s/m per element).
    pub uniform_damper_n_s_m: f64,
    /// `min ζ - target` at the result (≥ 0 when `status` is `found`).
    pub margin: f64,
    /// The speed and mode with the least ζ at the result.
    pub binding_speed_m_s: Option<f64>,
    /// The mode that binds there.
    pub binding_mode: Option<String>,
    /// LP steps taken, accepted ones.
    pub iterations: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Floquet curves computed (1-D search included).
    pub checks: usize,
    /// Outcome of the start (the 1-D search).
    pub status: DampingStatus,
    /// Every mode's ζ at every checked speed at the designed rates.
    pub modes: Vec<ModeZeta>,
    /// The 1-D design (the start).
    pub uniform: SecondaryDamper,
}

/// The iterate of the sequential LP.
struct Iterate {
    u: Vec<f64>,
    zetas: Vec<(f64, String, f64)>,
}

/// Smallest total damper rate of `groups` for `ζ ≥ target` at every speed (module docs). The
/// groups share one axis (the first group's: the 1-D start sets every element along it).
pub fn smallest_group_dampers(
    model: &Maglev,
    speeds: &[f64],
    gap_range: (f64, f64),
    groups: &[DamperGroup],
    target: f64,
    rel_tol: f64,
) -> Result<GroupsDesign, SuspensionDesignError> {
    let axis = groups.first().map_or(Dof::Z, |g| g.axis);
    let uniform = smallest_secondary_damper(model, speeds, gap_range, axis, target, rel_tol)?;
    let c0 = uniform.damper_n_s_m.max(RATE_FLOOR);
    let weights: Vec<f64> = groups.iter().map(|g| g.elements.len() as f64).collect();
    let mut checks = uniform.checks;
    let mut design = GroupsDesign {
        target_zeta: target,
        groups: Vec::new(),
        total_n_s_m: 0.0,
        uniform_total_n_s_m: uniform.damper_n_s_m * weights.iter().sum::<f64>(),
        uniform_damper_n_s_m: uniform.damper_n_s_m,
        margin: f64::NAN,
        binding_speed_m_s: None,
        binding_mode: None,
        iterations: 0,
        accepted: 0,
        checks,
        status: uniform.status,
        modes: Vec::new(),
        uniform: uniform.clone(),
    };
    let u0 = vec![uniform.damper_n_s_m / c0; groups.len()];
    let start = mode_zetas(model, speeds, gap_range, groups, &scaled(&u0, c0));
    checks += 1;
    let mut it = match (uniform.status, start) {
        (DampingStatus::Found, Some(zetas)) => Iterate { u: u0, zetas },
        (_, start) => {
            let it = Iterate {
                u: u0,
                zetas: start.unwrap_or_default(),
            };
            return Ok(finish(design, groups, &weights, c0, &it, checks));
        }
    };
    let problem = Problem {
        model,
        speeds,
        gap_range,
        groups,
        target,
        rel_tol,
        c0,
        weights: &weights,
    };
    problem.descend(&mut it, &mut design, &mut checks);
    Ok(finish(design, groups, &weights, c0, &it, checks))
}

/// The design problem (module docs) in normalised rates `u = c / c_0`.
struct Problem<'a> {
    model: &'a Maglev,
    speeds: &'a [f64],
    gap_range: (f64, f64),
    groups: &'a [DamperGroup],
    target: f64,
    rel_tol: f64,
    c0: f64,
    weights: &'a [f64],
}

impl Problem<'_> {
    /// The sequential LP from the feasible `it` (module docs); every accepted iterate
    /// meets the target.
    fn descend(&self, it: &mut Iterate, design: &mut GroupsDesign, checks: &mut usize) {
        let (mut radius, mut buffer) = (0.25_f64, 0.0_f64);
        let mut cached = None;
        while design.iterations < MAX_ITERATIONS && radius >= self.rel_tol {
            design.iterations += 1;
            let grads = cached.get_or_insert_with(|| {
                *checks += self.groups.len();
                gradients(
                    self.model,
                    self.speeds,
                    self.gap_range,
                    self.groups,
                    self.c0,
                    it,
                )
            });
            let rows: Vec<(f64, Vec<f64>)> = it
                .zetas
                .iter()
                .zip(grads.iter())
                .filter(|(z, _)| z.2 - self.target < NEAR_ACTIVE)
                .filter_map(|(z, g)| g.clone().map(|g| (z.2 - self.target - buffer, g)))
                .collect();
            let step = solve_linear_step(self.weights, &rows, &it.u, radius, PENALTY);
            let gain: f64 = -self
                .weights
                .iter()
                .zip(&step.d)
                .map(|(w, d)| w * d)
                .sum::<f64>();
            let total: f64 = self.weights.iter().zip(&it.u).map(|(w, u)| w * u).sum();
            if !step.solved || gain < self.rel_tol * total {
                break;
            }
            let u: Vec<f64> =
                it.u.iter()
                    .zip(&step.d)
                    .map(|(u, d)| (u + d).max(0.0))
                    .collect();
            let z = mode_zetas(
                self.model,
                self.speeds,
                self.gap_range,
                self.groups,
                &scaled(&u, self.c0),
            );
            *checks += 1;
            let m = margin_of(&z, self.target);
            if m >= 0.0 {
                *it = Iterate {
                    u,
                    zetas: z.unwrap_or_default(),
                };
                design.accepted += 1;
                cached = None;
                radius = (2.0 * radius).min(MAX_RADIUS);
                buffer *= 0.5;
            } else {
                radius *= 0.5;
                if m.is_finite() {
                    buffer = buffer.max(-m);
                }
            }
        }
    }
}

/// Rates in N s/m of normalised rates `u`.
fn scaled(u: &[f64], c0: f64) -> Vec<f64> {
    u.iter().map(|u| u * c0).collect()
}

/// `∂ζ_i/∂u_g` by forward differences (`None` for a constraint missing at a perturbed point).
fn gradients(
    model: &Maglev,
    speeds: &[f64],
    gap_range: (f64, f64),
    groups: &[DamperGroup],
    c0: f64,
    it: &Iterate,
) -> Vec<Option<Vec<f64>>> {
    let shifted: Vec<Option<Vec<(f64, String, f64)>>> = (0..groups.len())
        .map(|g| {
            let mut u = it.u.clone();
            u[g] += FD_STEP;
            mode_zetas(model, speeds, gap_range, groups, &scaled(&u, c0))
        })
        .collect();
    it.zetas
        .iter()
        .map(|(v, mode, z)| {
            shifted
                .iter()
                .map(|s| {
                    let s = s.as_ref()?;
                    let hit = s.iter().find(|(w, m, _)| w == v && m == mode)?;
                    Some((hit.2 - z) / FD_STEP)
                })
                .collect()
        })
        .collect()
}

/// The result at the iterate `it`.
fn finish(
    mut design: GroupsDesign,
    groups: &[DamperGroup],
    weights: &[f64],
    c0: f64,
    it: &Iterate,
    checks: usize,
) -> GroupsDesign {
    let rates = scaled(&it.u, c0);
    design.groups = groups
        .iter()
        .zip(&rates)
        .map(|(g, &c)| GroupRate {
            axis: g.axis.name(),
            elements: g.elements.clone(),
            damper_n_s_m: c,
        })
        .collect();
    design.total_n_s_m = weights.iter().zip(&rates).map(|(w, c)| w * c).sum();
    let least = it.zetas.iter().min_by(|a, b| a.2.total_cmp(&b.2));
    design.margin = least.map_or(f64::NAN, |l| l.2 - design.target_zeta);
    design.binding_speed_m_s = least.map(|l| l.0);
    design.binding_mode = least.map(|l| l.1.clone());
    design.checks = checks;
    design.modes = it
        .zetas
        .iter()
        .map(|(v, mode, zeta)| ModeZeta {
            speed_m_s: *v,
            mode: mode.clone(),
            zeta: *zeta,
        })
        .collect();
    design
}
