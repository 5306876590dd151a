//! The height where the mean lift of a network carries the weight (for null-flux coils: the
//! sag of the magnets below the null line).
//!
//! `f(z) = F_lift(v, y, z) − W` on `[z_lo, z_hi]` (the lift falls as the magnets rise) is
//! solved in two stages (each evaluation a steady state of module `steady`), both by Newton
//! steps with the exact lift slope ([`super::steady::network_steady_with_slope`]). First on a
//! coarse grid (a quarter of the case's samples per period, at least [`COARSE_MIN_SAMPLES`],
//! as the flat search of `steady::equilibrium`) from the top of the range `z_hi` until a
//! step is below [`COARSE_TOLERANCE`], its steps longer than [`ROUGH_HANDOVER`] on a rough
//! grid (an eighth, at least [`ROUGH_MIN_SAMPLES`]): null-flux lift is about linear in the
//! sag up to the null line, so the first step lands near the root (`f(z_hi) > 0` is "lift
//! above the weight"). If a step leaves the range or Newton does not settle in [`MAX_NEWTON_STEPS`],
//! the bracket: `f(z_lo) > 0 > f(z_hi)` checked ("lift below the weight" otherwise), Newton
//! from its regula-falsi point, and regula falsi with the Illinois step to a bracket of
//! [`COARSE_TOLERANCE`] if that fails too. Then on the case's grid from the coarse root
//! until a step is below [`HEIGHT_TOLERANCE`] (the evaluated height is returned; if a step
//! leaves the range or does not settle, regula falsi on the case's grid over the whole
//! bracket). Measured on `scmaglev-like` at 139 m/s (the evaluations counted by hand, not by
//! a test): 2 rough steady states with the slope, 1 coarse and 1 fine one (3 coarse and 1
//! fine before the rough grid; the coarse root moved by 4e-15 m, test); from the bracket they were
//! 2 coarse without and 4 with the slope and 1 fine (regula falsi: 6 coarse, and the secant
//! and the stiffness's central difference 3 fine ones). The equilibrium moved by 2e-13 m.
//! The
//! vertical stiffness `k = −dF_lift/dz` is that exact slope at the returned height; it
//! replaced a central difference over `±1e-4 m`, from which it differs by the
//! difference's truncation `k''' h²/6`, below 1e-6 relative (`tests/network.rs`).

use super::steady::{network_steady, network_steady_with_slope, NetworkModel, NetworkSteady};
use crate::geometry::Pose;
use crate::steady::Equilibrium;

/// Newton step (and, in the fallback, bracket length) at which the search stops (m).
pub const HEIGHT_TOLERANCE: f64 = 1e-7;
/// Most regula-falsi steps.
const MAX_STEPS: usize = 100;

/// The outcome of the search.
#[derive(Clone, Debug, serde::Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum HeightEquilibrium {
    /// Lift = weight at `z`.
    Found {
        /// Height of the body origin (m).
        z_m: f64,
        /// `−dF_lift/dz` (N/m).
        stiffness_n_m: f64,
        /// The steady state there (not serialised).
        #[serde(skip)]
        steady: Box<NetworkSteady>,
    },
    /// The lift at the lowest height is below the weight.
    LiftBelowWeight {
        /// Lift at `z_lo` (N).
        lift_at_lowest_n: f64,
    },
    /// The lift at the highest height is above the weight.
    LiftAboveWeight {
        /// Lift at `z_hi` (N).
        lift_at_highest_n: f64,
    },
}

impl HeightEquilibrium {
    /// The height and the vertical stiffness `(z_m, stiffness_n_m)`, or why there is none
    /// with the vehicle's `weight` (N): "lift … N at the lowest height is below the weight …
    /// N", or "… at the highest height exceeds …".
    pub fn height_and_stiffness(&self, weight: f64) -> Result<(f64, f64), String> {
        match self {
            HeightEquilibrium::Found {
                z_m, stiffness_n_m, ..
            } => Ok((*z_m, *stiffness_n_m)),
            HeightEquilibrium::LiftBelowWeight { lift_at_lowest_n } => Err(format!(
                "lift {lift_at_lowest_n:.1} N at the lowest height is below the weight {weight:.1} N"
            )),
            HeightEquilibrium::LiftAboveWeight { lift_at_highest_n } => Err(format!(
                "lift {lift_at_highest_n:.1} N at the highest height exceeds the weight {weight:.1} N"
            )),
        }
    }

    /// The outcome as the flat route's [`Equilibrium`] (its gap the height, the lifts at the
    /// ends of the height range), for the outputs both routes share.
    pub fn as_equilibrium(&self, weight: f64) -> Equilibrium {
        match *self {
            HeightEquilibrium::Found {
                z_m, stiffness_n_m, ..
            } => Equilibrium::Found {
                gap: z_m,
                stiffness: stiffness_n_m,
            },
            HeightEquilibrium::LiftBelowWeight { lift_at_lowest_n } => {
                Equilibrium::LiftBelowWeight {
                    lift_at_min_gap: lift_at_lowest_n,
                    weight,
                }
            }
            HeightEquilibrium::LiftAboveWeight { lift_at_highest_n } => {
                Equilibrium::LiftAboveWeight {
                    lift_at_max_gap: lift_at_highest_n,
                    weight,
                }
            }
        }
    }
}

/// Newton step (or bracket length) at which the coarse search hands over to the case's grid (m).
pub const COARSE_TOLERANCE: f64 = 1e-5;
/// Fewest samples per period of the coarse grid.
pub const COARSE_MIN_SAMPLES: usize = 16;
/// Most Newton steps of each stage (the rough grid, the coarse grid, the case's grid).
pub const MAX_NEWTON_STEPS: usize = 8;
/// Fewest samples per period of the rough grid (an eighth of the case's, at most the coarse
/// grid's): on `scmaglev-like` at 139 m/s its Newton iterates are 3.2e-9 m from the coarse
/// grid's, far inside the quadratic range of the coarse steps that follow.
pub const ROUGH_MIN_SAMPLES: usize = 8;
/// Newton step (m) below which the search leaves the rough grid for the coarse one: Newton
/// doubles the correct digits each step (`e_{k+1} ≈ c e_k²`, `c ≈ 2 /m` measured on
/// `scmaglev-like`), so the first coarse step is ~2e-6 m, below [`COARSE_TOLERANCE`]: one
/// coarse evaluation.
pub const ROUGH_HANDOVER: f64 = 1e-3;

/// Search `z ∈ [z_lo, z_hi]` at `speed` and lateral offset `y` for lift = `weight` (module docs).
pub fn height_equilibrium(
    model: &NetworkModel,
    speed: f64,
    y: f64,
    weight: f64,
    (z_lo, z_hi): (f64, f64),
) -> HeightEquilibrium {
    let pose = |z: f64| Pose {
        q: [0.0, y, z, 0.0, 0.0, 0.0],
    };
    let at = |z: f64| network_steady_with_slope(model, speed, &pose(z));
    let [rough, coarse] = stage_models(model);
    let at_coarse = |z: f64| network_steady_with_slope(&coarse, speed, &pose(z));
    let at_rough = |z: f64| network_steady_with_slope(&rough, speed, &pose(z));
    let f_coarse = |z: f64| network_steady(&coarse, speed, &pose(z)).lift() - weight;
    let lift_above = || HeightEquilibrium::LiftAboveWeight {
        lift_at_highest_n: network_steady(model, speed, &pose(z_hi)).lift(),
    };
    // Newton from the top of the range first: where the lift is about linear in the sag
    // (null-flux coils, up to the null line) its first step lands near the root.
    let from_top = newton_from_top((&at_rough, &at_coarse), weight, (z_lo, z_hi));
    let start = match from_top {
        FromTop::AboveWeight => return lift_above(),
        FromTop::Root(z) => z,
        FromTop::Bracket => {
            let (fa, fb) = (f_coarse(z_lo), f_coarse(z_hi));
            if fa < 0.0 {
                return HeightEquilibrium::LiftBelowWeight {
                    lift_at_lowest_n: network_steady(model, speed, &pose(z_lo)).lift(),
                };
            }
            if fb > 0.0 {
                return lift_above();
            }
            // The regula-falsi point of the bracket (its middle when both ends are roots: 0/0).
            let start = ((z_lo * fb - z_hi * fa) / (fb - fa)).clamp(z_lo, z_hi);
            let start = if start.is_finite() {
                start
            } else {
                0.5 * (z_lo + z_hi)
            };
            match newton(&at_coarse, weight, start, (z_lo, z_hi), COARSE_TOLERANCE) {
                Some((z, s)) => last_step(z, &s, weight, (z_lo, z_hi)),
                None => {
                    let (a, b, _, _) = illinois(f_coarse, (z_lo, fa), (z_hi, fb), COARSE_TOLERANCE);
                    0.5 * (a + b)
                }
            }
        }
    };
    let (z, steady) = match newton(&at, weight, start, (z_lo, z_hi), HEIGHT_TOLERANCE) {
        Some(found) => found,
        None => {
            let f = |z: f64| at(z).lift() - weight;
            let (a, b, fa, fb) = illinois(f, (z_lo, f(z_lo)), (z_hi, f(z_hi)), HEIGHT_TOLERANCE);
            let z = if fa.abs() < fb.abs() { a } else { b };
            (z, at(z))
        }
    };
    HeightEquilibrium::Found {
        z_m: z,
        stiffness_n_m: -steady.lift_slope.unwrap_or(f64::NAN),
        steady: Box::new(steady),
    }
}

/// The model on the rough and on the coarse grid (module docs).
fn stage_models(model: &NetworkModel) -> [NetworkModel; 2] {
    let coarse_samples = (model.samples_per_period / 4).max(COARSE_MIN_SAMPLES);
    let rough_samples = (model.samples_per_period / 8)
        .max(ROUGH_MIN_SAMPLES)
        .min(coarse_samples);
    [rough_samples, coarse_samples].map(|samples| {
        let mut m = model.clone();
        m.samples_per_period = samples;
        m
    })
}

/// Newton steps with the exact lift slope on `at` from `z` until a step is below `tol`: the
/// last evaluated height and its steady state; `None` when a step leaves `range`, a slope is
/// not negative and finite, or [`MAX_NEWTON_STEPS`] pass.
fn newton(
    at: &impl Fn(f64) -> NetworkSteady,
    weight: f64,
    mut z: f64,
    range: (f64, f64),
    tol: f64,
) -> Option<(f64, NetworkSteady)> {
    for _ in 0..MAX_NEWTON_STEPS {
        let s = at(z);
        let f = s.lift() - weight;
        let slope = s.lift_slope.unwrap_or(f64::NAN);
        if !(slope.is_finite() && slope < 0.0) {
            return None;
        }
        let step = -f / slope;
        if step.abs() <= tol || f == 0.0 {
            return Some((z, s));
        }
        z += step;
        if !(range.0..=range.1).contains(&z) {
            return None;
        }
    }
    None
}

/// The coarse stage's outcome from the top of the range ([`newton_from_top`]).
enum FromTop {
    /// The lift at the top already exceeds the weight.
    AboveWeight,
    /// Newton settled inside the range: the height after its last step.
    Root(f64),
    /// Newton left the range or did not settle: search the bracket.
    Bracket,
}

/// Newton steps with the exact lift slope from `z_hi`: on the rough grid (`at_rough`) while
/// the steps are longer than [`ROUGH_HANDOVER`], then on the coarse one (`at`) until a step
/// is below [`COARSE_TOLERANCE`]. The root it returns is the coarse grid's: the rough steps
/// only bring the coarse ones into Newton's quadratic range.
fn newton_from_top(
    (at_rough, at): (
        &impl Fn(f64) -> NetworkSteady,
        &impl Fn(f64) -> NetworkSteady,
    ),
    weight: f64,
    (z_lo, z_hi): (f64, f64),
) -> FromTop {
    let top = at_rough(z_hi);
    if top.lift() - weight > 0.0 {
        return FromTop::AboveWeight;
    }
    let mut z = z_hi;
    let mut s = top;
    for _ in 0..MAX_NEWTON_STEPS {
        let slope = s.lift_slope.unwrap_or(f64::NAN);
        if !(slope.is_finite() && slope < 0.0) {
            return FromTop::Bracket;
        }
        let step = -(s.lift() - weight) / slope;
        z += step;
        if !(z_lo..=z_hi).contains(&z) {
            return FromTop::Bracket;
        }
        if step.abs() <= ROUGH_HANDOVER {
            return match newton(at, weight, z, (z_lo, z_hi), COARSE_TOLERANCE) {
                Some((z, s)) => FromTop::Root(last_step(z, &s, weight, (z_lo, z_hi))),
                None => FromTop::Bracket,
            };
        }
        s = at_rough(z);
    }
    FromTop::Bracket
}

/// The height after the last Newton step from `z` (below the stage's tolerance), kept inside
/// the range.
fn last_step(z: f64, s: &NetworkSteady, weight: f64, (z_lo, z_hi): (f64, f64)) -> f64 {
    (z - (s.lift() - weight) / s.lift_slope.unwrap_or(f64::NAN)).clamp(z_lo, z_hi)
}

/// Regula falsi with the Illinois step on `f` from the bracket `(a, f(a))`, `(b, f(b))`
/// (`f(a) > 0 > f(b)`) until it is shorter than `tol`: the final bracket and its values.
fn illinois(
    f: impl Fn(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    tol: f64,
) -> (f64, f64, f64, f64) {
    let mut side = 0;
    for _ in 0..MAX_STEPS {
        if b - a <= tol {
            break;
        }
        let c = ((a * fb - b * fa) / (fb - fa)).clamp(a, b);
        let fc = f(c);
        if fc == 0.0 {
            return (c, c, fc, fc);
        }
        if fc > 0.0 {
            (a, fa) = (c, fc);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            (b, fb) = (c, fc);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    (a, b, fa, fb)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The outcomes without a height: the reason names the lift at the failing end and the
    /// weight (one decimal, the texts of the stability points), and the flat route's
    /// outcome carries the same numbers.
    #[test]
    fn outcomes_without_a_height_name_the_lift_and_the_weight() {
        let below = HeightEquilibrium::LiftBelowWeight {
            lift_at_lowest_n: 1234.56,
        };
        assert_eq!(
            below.height_and_stiffness(2000.0),
            Err("lift 1234.6 N at the lowest height is below the weight 2000.0 N".into())
        );
        assert_eq!(
            below.as_equilibrium(2000.0),
            Equilibrium::LiftBelowWeight {
                lift_at_min_gap: 1234.56,
                weight: 2000.0
            }
        );
        let above = HeightEquilibrium::LiftAboveWeight {
            lift_at_highest_n: 3000.04,
        };
        assert_eq!(
            above.height_and_stiffness(2000.0),
            Err("lift 3000.0 N at the highest height exceeds the weight 2000.0 N".into())
        );
        assert_eq!(
            above.as_equilibrium(2000.0),
            Equilibrium::LiftAboveWeight {
                lift_at_max_gap: 3000.04,
                weight: 2000.0
            }
        );
    }

    /// Both paths of the coarse stage end at lift = weight: Newton from the top on the
    /// null-flux case (the top's lift is below the weight and the first step stays in the
    /// range), the bracket on the flat report case as a one-loop unit (its lift falls
    /// exponentially with the gap, so the step from the top of 0.05-0.5 m leaves the range).
    /// At the returned height the lift's mismatch is within the last Newton step's size:
    /// `|F − W| ≤ |dF/dz| · HEIGHT_TOLERANCE`.
    #[test]
    fn both_coarse_paths_find_lift_equal_to_weight() {
        use crate::case::Case;
        use crate::network::from_case::network_model;
        use crate::vehicle::Vehicle;
        let path = format!("{}/cases/scmaglev-like.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(path).expect("shipped case");
        let sidewall = Case::from_toml_str(&text, "scmaglev-like").expect("valid");
        let flat = Case::default_case();
        let cases = [
            (
                sidewall.clone(),
                network_model(&sidewall).unwrap().unwrap(),
                139.0,
                true,
            ),
            (
                flat.clone(),
                NetworkModel::flat(&flat).unwrap(),
                25.0,
                false,
            ),
        ];
        for (case, model, speed, from_top) in &cases {
            let weight = Vehicle::from_case(case).total_weight();
            let range = if *from_top {
                (case.operating.gap_min_m, case.operating.gap_max_m)
            } else {
                (0.05, 0.5)
            };
            let [rough, coarse] = stage_models(model);
            let on = |grid: &NetworkModel, z: f64| {
                let pose = Pose {
                    q: [0.0, 0.0, z, 0.0, 0.0, 0.0],
                };
                network_steady_with_slope(grid, *speed, &pose)
            };
            let (at_rough, at) = (|z| on(&rough, z), |z| on(&coarse, z));
            let path = newton_from_top((&at_rough, &at), weight, range);
            assert_eq!(matches!(path, FromTop::Root(_)), *from_top, "{}", case.name);
            // The rough grid's steps leave the coarse root where it was: each root is the
            // coarse grid's after a last step below COARSE_TOLERANCE, off it by c·tol² ≤ 2e-10 m
            // (c ≈ 2 /m, ROUGH_HANDOVER's docs); measured 4e-15 m.
            if let (FromTop::Root(z), FromTop::Root(z_coarse)) =
                (path, newton_from_top((&at, &at), weight, range))
            {
                eprintln!(
                    "{}: rough-grid start moved the coarse root by {:.1e} m",
                    case.name,
                    (z - z_coarse).abs()
                );
                assert!(
                    (z - z_coarse).abs() <= 4e-10,
                    "{}: {z} vs {z_coarse}",
                    case.name
                );
            }
            match height_equilibrium(model, *speed, 0.0, weight, range) {
                HeightEquilibrium::Found {
                    z_m,
                    stiffness_n_m,
                    steady,
                } => {
                    let mismatch = (steady.lift() - weight).abs();
                    assert!(
                        mismatch <= stiffness_n_m * HEIGHT_TOLERANCE,
                        "{}: z {z_m}, |F - W| {mismatch:e} N",
                        case.name
                    );
                    assert!(range.0 < z_m && z_m < range.1);
                }
                other => panic!("{}: {other:?}", case.name),
            }
        }
    }
}
