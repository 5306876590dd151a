//! Equilibrium gap at a speed: the gap where the mean lift equals the weight.
//!
//! The mean lift of an EDS suspension falls with the gap, so the equilibrium is the root of
//! `F_lift(z) - m g` on the case's gap range `[gap_min, gap_max]` (safeguarded Newton's method on
//! the spectral mean lift with its exact gap derivative, to [`GAP_TOLERANCE`]; see
//! [`equilibrium_gap`]). Without a sign change there is no equilibrium in the
//! range: too slow or too heavy (lift below the weight even at `gap_min`), or lift above the
//! weight even at `gap_max`. Both are outcomes, not errors.

use super::memo;
use super::profile::{mirror_images, FluxProfile};
use super::spectral::mean_lift_and_slope;
use crate::geometry::Dof;
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::quadrature::brent_root;

/// Absolute tolerance of the equilibrium gap (m).
pub const GAP_TOLERANCE: f64 = 1e-10;

/// A fine Newton step below this (m) is taken as the last one (its own error is ~1e-15 m).
const FINAL_STEP: f64 = 1e-8;

/// Outcome of the equilibrium search at one speed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Equilibrium {
    /// Mean lift equals the weight at `gap`.
    Found {
        /// Equilibrium gap (m).
        gap: f64,
        /// Vertical stiffness `-dF_lift/dz` there (N/m): the exact derivative of the spectral
        /// mean lift (Hessian flux jets), see [`mean_lift_and_slope`].
        stiffness: f64,
    },
    /// Even at the smallest gap of the range the lift is below the weight.
    LiftBelowWeight {
        /// Mean lift at `gap_min` (N).
        lift_at_min_gap: f64,
        /// Weight (N).
        weight: f64,
    },
    /// Even at the largest gap of the range the lift exceeds the weight.
    LiftAboveWeight {
        /// Mean lift at `gap_max` (N).
        lift_at_max_gap: f64,
        /// Weight (N).
        weight: f64,
    },
}

impl Equilibrium {
    /// One sentence for the outputs: the gap, or why there is none in `[gap_min, gap_max]`.
    pub fn message(&self, gap_min: f64, gap_max: f64) -> String {
        match self {
            Equilibrium::Found { gap, stiffness } => format!(
                "equilibrium gap {gap:.6} m (vertical stiffness {stiffness:.4e} N/m)"
            ),
            Equilibrium::LiftBelowWeight {
                lift_at_min_gap,
                weight,
            } => format!(
                "no equilibrium in the gap range [{gap_min}, {gap_max}] m: lift {lift_at_min_gap:.1} N at the smallest gap is below the weight {weight:.1} N (too slow or too heavy)"
            ),
            Equilibrium::LiftAboveWeight {
                lift_at_max_gap,
                weight,
            } => format!(
                "no equilibrium in the gap range [{gap_min}, {gap_max}] m: lift {lift_at_max_gap:.1} N at the largest gap exceeds the weight {weight:.1} N (raise operating.gap_max_m)"
            ),
        }
    }

    /// The gap when found.
    pub fn gap(&self) -> Option<f64> {
        match self {
            Equilibrium::Found { gap, .. } => Some(*gap),
            _ => None,
        }
    }
}

/// Mean lift (N) and its gap derivative (N/m) at one gap on `s_per` samples per period with
/// influence half-length `x_edge` (m), and the flux profile they came from (one coil row; `None`
/// for several rows, whose lifts add, and for a memoised profile, `memo`: the speed-independent
/// start of the search, module [`super::memo`]).
fn lift_at(
    model: &Maglev,
    speed: f64,
    (gap, s_per, x_edge): (f64, usize, f64),
    memo: bool,
) -> (f64, f64, Option<FluxProfile>) {
    if model.n_rows() > 1 {
        // Independent coil rows: lifts and slopes add. A row that is an earlier row's mirror
        // image (a vehicle symmetric about y = 0) has that row's lift and slope: its profile
        // is the earlier one's mirrored ([`FluxProfile::mirrored`]), whose x and z entries,
        // all that the lift reads, are the earlier row's bits, on the same ring.
        let rows = model.rows();
        let mut parts: Vec<(f64, f64)> = Vec::with_capacity(rows.len());
        for (r, row) in rows.iter().enumerate() {
            let part = match (0..r).find(|&q| mirror_images(&rows[q], row)) {
                Some(q) => parts[q],
                None => {
                    let (f, s, _) = lift_at(row, speed, (gap, s_per, x_edge), memo);
                    (f, s)
                }
            };
            parts.push(part);
        }
        let (f, s) = parts
            .iter()
            .fold((0.0, 0.0), |acc, (f, s)| (acc.0 + f, acc.1 + s));
        return (f, s, None);
    }
    let step = model.guideway.pitch / s_per as f64;
    if memo {
        let (f, s) = memo::with_profile(model, (gap, step, x_edge), &PROFILE_DOFS, |p| {
            mean_lift_and_slope(model, speed, p, s_per)
        });
        return (f, s, None);
    }
    let profile =
        FluxProfile::with_edge(model, gap, step, x_edge, &PROFILE_DOFS, JetOrder::Hessian);
    let (f, s) = mean_lift_and_slope(model, speed, &profile, s_per);
    (f, s, Some(profile))
}

/// The pose coordinates of the equilibrium's flux profiles (Hessian jets).
pub const PROFILE_DOFS: [Dof; 3] = [Dof::X, Dof::Y, Dof::Z];

/// Lift and slope on the case's grid (the definition of the equilibrium), with the profile.
fn fine_lift(model: &Maglev, speed: f64, gap: f64) -> (f64, f64, Option<FluxProfile>) {
    let grid = (
        gap,
        model.samples_per_period,
        memo::walked_influence_half_length(model, gap),
    );
    lift_at(model, speed, grid, false)
}

/// The Newton iterate on `ln(F / W)` from `z` (`NaN` unless `F > 0` and `dF/dz < 0`).
fn newton_iterate(z: f64, lift: f64, slope: f64, weight: f64) -> f64 {
    if lift > 0.0 && slope < 0.0 {
        z - (lift / weight).ln() * lift / slope
    } else {
        f64::NAN
    }
}

/// A bracket `[a, b]` of the root of `F - W` (`F` falls with the gap), with flags telling
/// whether the sign of `F - W` has been evaluated at each end.
struct Bracket {
    a: f64,
    b: f64,
    a_known: bool,
    b_known: bool,
}

impl Bracket {
    fn update(&mut self, z: f64, lift: f64, weight: f64) {
        if lift > weight {
            (self.a, self.a_known) = (z, true);
        } else {
            (self.b, self.b_known) = (z, true);
        }
    }

    /// Next iterate from a `candidate` (a Newton or Hermite step, `NaN` when there is none): the
    /// candidate when it stays inside the bracket; an unevaluated end of the range when it goes
    /// beyond it; else the midpoint.
    fn next(&self, candidate: f64) -> f64 {
        if !candidate.is_finite() {
            0.5 * (self.a + self.b)
        } else if candidate <= self.a {
            if self.a_known {
                0.5 * (self.a + self.b)
            } else {
                self.a
            }
        } else if candidate >= self.b {
            if self.b_known {
                0.5 * (self.a + self.b)
            } else {
                self.b
            }
        } else {
            candidate
        }
    }
}

/// One coarse evaluation of `f = ln(F / W)`: the gap `z` (m), `f` and `f' = F' / F` (1/m).
#[derive(Clone, Copy, Debug)]
struct LogLift {
    z: f64,
    f: f64,
    d: f64,
}

impl LogLift {
    /// `None` unless `F > 0` and `F' < 0`.
    fn of(z: f64, lift: f64, slope: f64, weight: f64) -> Option<LogLift> {
        (lift > 0.0 && slope < 0.0).then(|| LogLift {
            z,
            f: (lift / weight).ln(),
            d: slope / lift,
        })
    }
}

/// Newton steps on the Hermite cubic at most; they start within ~1e-2 m of its root and
/// converge quadratically (3-5 steps).
const HERMITE_ITERATIONS: usize = 12;

/// A Newton step on the Hermite cubic below this (m) ends its iteration (the cubic's root is
/// then known to round-off, ~1e-17 m).
const HERMITE_SETTLED: f64 = 1e-14;

/// The root near `b.z` of the cubic Hermite interpolant of `f` through `a` and `b` (values and
/// derivatives at both gaps), by Newton's method on the cubic from `b`'s Newton iterate; `None`
/// when the cubic does not fall there or the iteration does not settle. Its error against the
/// root `r` of `f` is `f⁗ / (24 f') (r - z_a)² (r - z_b)²` (the interpolation remainder), at
/// most [`HERMITE_ERROR_K`]` (r - z_a)² (r - z_b)²`.
fn hermite_root(a: &LogLift, b: &LogLift) -> Option<f64> {
    let h = b.z - a.z;
    if h == 0.0 || !h.is_finite() {
        return None;
    }
    let mut z = b.z - b.f / b.d;
    for _ in 0..HERMITE_ITERATIONS {
        let t = (z - a.z) / h;
        let (t2, t3) = (t * t, t * t * t);
        let value = (2.0 * t3 - 3.0 * t2 + 1.0) * a.f
            + (t3 - 2.0 * t2 + t) * h * a.d
            + (3.0 * t2 - 2.0 * t3) * b.f
            + (t3 - t2) * h * b.d;
        let slope = (6.0 * t2 - 6.0 * t) * (a.f - b.f) / h
            + (3.0 * t2 - 4.0 * t + 1.0) * a.d
            + (3.0 * t2 - 2.0 * t) * b.d;
        if slope.is_nan() || slope >= 0.0 {
            return None;
        }
        let dz = value / slope;
        z -= dz;
        if !z.is_finite() {
            return None;
        }
        if dz.abs() <= HERMITE_SETTLED {
            return Some(z);
        }
    }
    None
}

/// Bound of `|f⁗ / (24 f')|` (1/m³) of `f = ln F` in the error of a Hermite step
/// ([`hermite_root`]): measured 10-50 at gaps above 0.13 m and up to 710 at the smallest
/// (one SCM at 5 m/s, steps between 0.045 and 0.09 m) on the shipped flat cases
/// (`hermite_tests::hermite_error_constant`). It only decides when the coarse stage stops
/// ([`COARSE_FINAL`]); the returned gap's accuracy rests on the fine stage's own Newton step.
pub const HERMITE_ERROR_K: f64 = 1e3;

/// The coarse stage ends after a Hermite step whose error bound
/// [`HERMITE_ERROR_K`]` (r - z_a)² (r - z_b)²` is below this (m): a tenth of
/// [`GAP_TOLERANCE`], so that the fine Newton step stays below the tolerance (the coarse grid's
/// sampling error adds ~1e-12..8e-11 m at 5-60 m/s) and the fine profile is returned.
const COARSE_FINAL: f64 = 1e-11;

/// Search the equilibrium gap at `speed` within `[gap_min, gap_max]`.
///
/// Method: the mean lift and its exact gap derivative come from one spectral solve
/// ([`mean_lift_and_slope`]); the root of `f = ln(F / W)` (nearly linear in the gap) is found
/// by Newton's and Hermite steps kept inside a bracket (bisection otherwise; an end of the range
/// is evaluated only when a step goes beyond it, and classifies the outcome there), first on a
/// coarse grid (`S / 4` samples per period: a quarter of the flux jets, lift within ~1e-10
/// relative of the case's grid at gaps above 0.1 m) from the middle of the range, then on the
/// case's grid until the Newton step is below 1e-8 m, which is then taken as the last
/// correction (error ~1e-15 m, well inside [`GAP_TOLERANCE`]). The coarse stage's first step is
/// Newton's; every later one is the root of the cubic through the last two evaluations' `f`
/// and `f'` ([`hermite_root`], error `~ K e_a² e_b²` in the two errors, fourth order against
/// Newton's second). The stage holds the influence edge of the middle of the range until its
/// step is below [`EDGE_UPDATE_STEP`], then takes the edge (and with it the ring) of its
/// iterate, so that its root is that of the fine lift but for the sampling. The middle's edge
/// and coarse profile do not depend on the speed and are memoised per thread (module
/// [`super::memo`]). Usually two coarse evaluations besides the memoised one (three at 5 m/s)
/// and one fine one, whose Newton step is ~1e-12 m, instead of the ~19 fine ones of Brent's
/// method (and four or five coarse Newton evaluations before the Hermite steps). The stiffness
/// is the exact `-dF/dz` there. Outcomes decided on the coarse grid are confirmed on the fine
/// one; a failed iteration falls back to Brent's method on the fine lift. Assumes, like the
/// bracket test it replaces, that the lift falls with the gap.
pub fn equilibrium_gap(model: &Maglev, speed: f64, gap_min: f64, gap_max: f64) -> Equilibrium {
    equilibrium_with_profile(model, speed, gap_min, gap_max).0
}

/// A coarse step below this (m) switches the coarse stage to the influence edge of its iterate,
/// then within ~1e-4 m of the root after a Newton step and ~1e-5 m after a Hermite one (the edge
/// moves in steps of a quarter coil pitch, about every 1e-2 m of gap, so it is then the edge at
/// the root; the walk that finds it costs about half a coarse evaluation). With the Hermite
/// steps this saves a coarse evaluation against 1e-4 m (two instead of three on the default
/// case at 20-60 m/s).
pub const EDGE_UPDATE_STEP: f64 = 1e-2;

/// As [`equilibrium_gap`], with the fine flux profile at the gap (Hessian jets in
/// [`PROFILE_DOFS`] on the case's grid) when the search ended on it: the last fine Newton step
/// was below [`GAP_TOLERANCE`], so the evaluated gap itself is returned (the root to within the
/// tolerance, the stiffness exact there). `None` otherwise (several rows, a larger last step,
/// the Brent fallback): callers then compute the profile they need at the gap.
pub fn equilibrium_with_profile(
    model: &Maglev,
    speed: f64,
    gap_min: f64,
    gap_max: f64,
) -> (Equilibrium, Option<FluxProfile>) {
    let search = Search {
        model,
        speed,
        gap_min,
        gap_max,
        weight: model.vehicle.total_weight(),
    };
    let z = match search.coarse_stage() {
        Ok(z) => z,
        Err(outcome) => return (outcome, None),
    };
    if let Some(found) = search.fine_stage(z) {
        return found;
    }
    (search.brent_fallback(), None)
}

/// One equilibrium search: the model, the speed, the gap range and the weight to carry.
struct Search<'a> {
    model: &'a Maglev,
    speed: f64,
    gap_min: f64,
    gap_max: f64,
    weight: f64,
}

impl Search<'_> {
    /// A bracket of the whole range, neither end evaluated.
    fn whole_range(&self) -> Bracket {
        Bracket {
            a: self.gap_min,
            b: self.gap_max,
            a_known: false,
            b_known: false,
        }
    }

    /// The outcome when an evaluated end of the range has no root beyond it (`lift` there).
    fn outcome_at_end(&self, z: f64, lift: f64) -> Option<Equilibrium> {
        let weight = self.weight;
        if z == self.gap_min && lift < weight {
            Some(Equilibrium::LiftBelowWeight {
                lift_at_min_gap: lift,
                weight,
            })
        } else if z == self.gap_max && lift > weight {
            Some(Equilibrium::LiftAboveWeight {
                lift_at_max_gap: lift,
                weight,
            })
        } else {
            None
        }
    }

    /// Coarse stage (`S / 4` samples per period) from the middle of the range, whose edge and
    /// coarse profile are the same at every speed (memoised, module [`super::memo`]); Newton's
    /// step from the first evaluation, then Hermite steps through the last two
    /// ([`hermite_root`]), the influence edge of the middle held until a step is below
    /// [`EDGE_UPDATE_STEP`]. Ends when a Newton step is below 1e-7 m or a Hermite step's error
    /// bound below [`COARSE_FINAL`]: the gap to start the fine stage from, or the outcome when an
    /// end of the range has no root beyond it on the fine grid too.
    fn coarse_stage(&self) -> Result<f64, Equilibrium> {
        let (model, speed, weight) = (self.model, self.speed, self.weight);
        let fine = model.samples_per_period;
        let coarse = if fine.is_multiple_of(4) && fine >= 32 {
            fine / 4
        } else {
            fine
        };
        let mut z = 0.5 * (self.gap_min + self.gap_max);
        let mut bracket = self.whole_range();
        let mut x_edge = memo::influence_half_length(model, z);
        let mut edge_of_iterate = false;
        let mut last: Option<LogLift> = None;
        for i in 0..60 {
            let (lift, slope, _) = lift_at(model, speed, (z, coarse, x_edge), i == 0);
            bracket.update(z, lift, weight);
            if self.outcome_at_end(z, lift).is_some() {
                // Confirmed on the fine grid.
                let (fine_lift_at_end, ..) = fine_lift(model, speed, z);
                if let Some(outcome) = self.outcome_at_end(z, fine_lift_at_end) {
                    return Err(outcome);
                }
            }
            let here = LogLift::of(z, lift, slope, weight);
            let hermite = last.zip(here).and_then(|(a, b)| hermite_root(&a, &b));
            let next = bracket.next(hermite.unwrap_or(newton_iterate(z, lift, slope, weight)));
            // The Hermite step's error bound, when the step taken is a Hermite step.
            let bound = match (hermite, last) {
                (Some(r), Some(a)) if r == next => HERMITE_ERROR_K * ((r - a.z) * (r - z)).powi(2),
                _ => f64::INFINITY,
            };
            let step = (next - z).abs();
            (z, last) = (next, here);
            if coarse == fine {
                break;
            }
            if step < EDGE_UPDATE_STEP && !edge_of_iterate {
                // Once: the edge at the iterate; if it moved, at least one more coarse step on it.
                edge_of_iterate = true;
                let at_iterate = memo::walked_influence_half_length(model, z);
                if at_iterate != x_edge {
                    x_edge = at_iterate;
                    continue;
                }
            }
            if step < 1e-7 || bound < COARSE_FINAL {
                break;
            }
        }
        Ok(z)
    }

    /// Fine stage from `z` on the case's grid; the coarse bracket may miss the fine root by the
    /// coarse error, so the fine iteration has its own bracket over the whole range. `None`
    /// when it does not converge in 30 steps.
    fn fine_stage(&self, mut z: f64) -> Option<(Equilibrium, Option<FluxProfile>)> {
        let (model, speed, weight) = (self.model, self.speed, self.weight);
        let mut bracket = self.whole_range();
        for _ in 0..30 {
            let (lift, slope, profile) = fine_lift(model, speed, z);
            bracket.update(z, lift, weight);
            if let Some(outcome) = self.outcome_at_end(z, lift) {
                return Some((outcome, None));
            }
            // Convergence is judged on the Newton step itself, not on the bracketed iterate (a
            // zero step onto the end of the bracket would otherwise be replaced by the midpoint).
            let newton = newton_iterate(z, lift, slope, weight);
            let newton_ok = newton.is_finite();
            if (newton - z).abs() < GAP_TOLERANCE && newton_ok {
                // The evaluated gap is the root to within the tolerance: return it with its own
                // (exact) stiffness and profile.
                let outcome = Equilibrium::Found {
                    gap: z,
                    stiffness: -slope,
                };
                return Some((outcome, profile));
            }
            let in_range = (self.gap_min..=self.gap_max).contains(&newton);
            if (newton - z).abs() < FINAL_STEP && newton_ok && in_range {
                // The Newton step itself is the last correction: its error is ~ f''/(2f') Δ²
                // with f = ln F nearly linear (< 1e-14 m for Δ < 1e-8 m). The slope moves to
                // first order as for an exponential lift, F'' = F'² / F (error ~ Δ |f''| / |f'|
                // relative).
                let gap = newton;
                let slope_at_gap = slope + (gap - z) * slope * slope / lift;
                let outcome = Equilibrium::Found {
                    gap,
                    stiffness: -slope_at_gap,
                };
                return Some((outcome, None));
            }
            // (A last step beyond an end of the range goes on with the bracketed iterate, which
            // evaluates that end and classifies the outcome there.)
            z = bracket.next(newton);
        }
        None
    }

    /// Not converged (a lift that does not fall with the gap?): the bracket test and Brent's
    /// method on the fine lift.
    fn brent_fallback(&self) -> Equilibrium {
        let (model, speed, weight) = (self.model, self.speed, self.weight);
        let excess = |z: f64| fine_lift(model, speed, z).0 - weight;
        let at_min = excess(self.gap_min);
        if at_min < 0.0 {
            return Equilibrium::LiftBelowWeight {
                lift_at_min_gap: at_min + weight,
                weight,
            };
        }
        let at_max = excess(self.gap_max);
        if at_max > 0.0 {
            return Equilibrium::LiftAboveWeight {
                lift_at_max_gap: at_max + weight,
                weight,
            };
        }
        match brent_root(excess, self.gap_min, self.gap_max, GAP_TOLERANCE) {
            Some(gap) => Equilibrium::Found {
                gap,
                stiffness: -fine_lift(model, speed, gap).1,
            },
            None => Equilibrium::LiftBelowWeight {
                lift_at_min_gap: at_min + weight,
                weight,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    /// The returned gap is the root of the fine lift to [`GAP_TOLERANCE`] (against Brent's
    /// method at 1e-14 m) and the stiffness its exact `-dF/dz` there to 3e-8 relative (the first
    /// order slope correction after a last Newton step `Δ < 1e-8` m, error `Δ |f''/f'|` with
    /// `|f''/f'| < 3 /m` for `f = ln F` on these cases), over 5-80 m/s, magnets on and off the
    /// profile grid; the profile, when returned, is at the gap. Most points end on the
    /// evaluated gap (profile returned): the coarse stage's root is that of the fine lift to the
    /// coarse sampling error (at 10 and 25 m/s here; at 5 m/s, gap 0.107 m, and 80 m/s the
    /// coarse grid's lift is off by ~1e-9 and the last step is a Newton correction instead).
    #[test]
    fn gap_is_the_fine_root_and_stiffness_its_slope() {
        let mut reused = 0;
        let mut points = 0;
        let mut cases: Vec<(Case, Vec<f64>)> = [1.8, 1.75]
            .into_iter()
            .map(|pitch| {
                let mut case = Case::default_case();
                case.magnets.pole_pitch_m = pitch;
                (case, vec![5.0, 10.0, 25.0, 45.0, 80.0])
            })
            .collect();
        // One SCM at 42 m/s: where a zero last step onto the bracket end once returned the
        // bracket's midpoint, 5e-9 m off the root.
        let one = Case::from_toml_str(crate::case::ONE_SCM_CASE_TOML, "one").expect("case");
        cases.push((one, vec![42.0]));
        for (case, speeds) in &cases {
            let pitch = case.magnets.pole_pitch_m;
            let model = Maglev::from_case(case);
            let (lo, hi) = (case.operating.gap_min_m, case.operating.gap_max_m);
            for &speed in speeds {
                let (eq, profile) = equilibrium_with_profile(&model, speed, lo, hi);
                let Equilibrium::Found { gap, stiffness } = eq else {
                    panic!("{pitch} {speed}: {eq:?}")
                };
                let weight = model.vehicle.total_weight();
                let root = brent_root(|z| fine_lift(&model, speed, z).0 - weight, lo, hi, 1e-14)
                    .expect("bracketed");
                assert!(
                    (gap - root).abs() <= GAP_TOLERANCE,
                    "{pitch} {speed}: {gap} vs {root}"
                );
                let exact = -fine_lift(&model, speed, gap).1;
                let rel = (stiffness - exact).abs() / exact;
                assert!(
                    rel <= 3e-8,
                    "{pitch} {speed}: stiffness {stiffness} vs {exact} ({rel:e})"
                );
                points += 1;
                if let Some(p) = profile {
                    assert_eq!(p.gap, gap);
                    assert_eq!(rel, 0.0, "{pitch} {speed}: the slope at the evaluated gap");
                    reused += 1;
                }
            }
        }
        assert!(reused >= 4, "{reused} of {points}");
    }

    /// The two-row vehicle's rows are mirror images: the summed lift and slope take the left
    /// row's twice, and equal the sum of both rows computed apart to 1e-13 relative (the
    /// rows' profiles agree to round-off, `profile::tests`), on the coarse and the fine grid;
    /// a right row moved to `y = 1.2 m` is computed on its own.
    #[test]
    fn mirror_rows_share_the_lift_and_slope() {
        let text = std::fs::read_to_string("cases/two-row-vehicle.toml").expect("case file");
        let mut case = Case::from_toml_str(&text, "two-row").expect("case");
        let model = Maglev::from_case(&case);
        let apart = |model: &Maglev, grid: (f64, usize, f64)| {
            model.rows().iter().fold((0.0, 0.0), |acc, row| {
                let (f, s, _) = lift_at(row, 30.0, grid, false);
                (acc.0 + f, acc.1 + s)
            })
        };
        let fine = model.samples_per_period;
        for (gap, s_per) in [(0.12, fine / 4), (0.19, fine)] {
            let grid = (gap, s_per, model.influence_half_length(gap));
            let (f, s, _) = lift_at(&model, 30.0, grid, false);
            let (left, ..) = lift_at(&model.row(0), 30.0, grid, false);
            assert_eq!(f, 0.0 + left + left, "gap {gap}: the left row's lift twice");
            let (fa, sa) = apart(&model, grid);
            assert!((f - fa).abs() <= 1e-13 * fa.abs(), "gap {gap}: {f} vs {fa}");
            assert!((s - sa).abs() <= 1e-13 * sa.abs(), "gap {gap}: {s} vs {sa}");
        }
        case.guideway.rows_y_m = vec![-1.0, 1.2];
        case.magnets.rows_y_m = vec![-1.0, 1.2];
        let moved = Maglev::from_case(&case);
        let grid = (0.19, fine, moved.influence_half_length(0.19));
        assert_eq!(lift_at(&moved, 30.0, grid, false).0, apart(&moved, grid).0);
    }
}

#[cfg(test)]
mod hermite_tests {
    use super::*;
    use crate::case::Case;

    /// The Hermite step's error constant `|r_H - r| / ((r - z_a)² (r - z_b)²)` (`r` the root of
    /// the coarse lift at a fixed edge, by Brent's method to 1e-15 m) along the coarse stage's
    /// first two Hermite steps (from the middle of the range and its Newton iterate), on every
    /// shipped flat case at 5-60 m/s, is at most [`HERMITE_ERROR_K`] (measured: 10-50 /m³ at
    /// gaps above 0.13 m, 710 at the smallest, 0.045-0.09 m). Errors below 1e-13 m are the
    /// root's round-off and not measured.
    #[test]
    fn hermite_error_constant() {
        let mut worst: f64 = 0.0;
        for file in [
            "argonne-two-scm",
            "argonne-one-scm",
            "argonne-two-scm-bogie",
            "argonne-two-scm-coil-0.4m",
            "two-row-vehicle",
        ] {
            let path = format!("cases/{file}.toml");
            let text = std::fs::read_to_string(&path).expect("case file");
            let case = Case::from_toml_str(&text, &path).expect("case");
            let model = Maglev::from_case(&case);
            let (lo, hi) = (case.operating.gap_min_m, case.operating.gap_max_m);
            let weight = model.vehicle.total_weight();
            let coarse = model.samples_per_period / 4;
            let mid = 0.5 * (lo + hi);
            let edge = model.influence_half_length(mid);
            for speed in [5.0, 10.0, 25.0, 60.0] {
                let eval = |z: f64| {
                    let (f, s, _) = lift_at(&model, speed, (z, coarse, edge), false);
                    LogLift::of(z, f, s, weight).expect("falling lift")
                };
                let excess = |z: f64| lift_at(&model, speed, (z, coarse, edge), false).0 - weight;
                if excess(lo) < 0.0 {
                    continue;
                }
                let r = brent_root(excess, lo, hi, 1e-15).expect("bracketed");
                let a = eval(mid);
                let b = eval(a.z - a.f / a.d);
                let mut pair = (a, b);
                for _ in 0..2 {
                    let Some(h) = hermite_root(&pair.0, &pair.1) else {
                        panic!("{file} {speed}: no Hermite root")
                    };
                    let err = (h - r).abs();
                    if err > 1e-13 {
                        let k = err / ((r - pair.0.z) * (r - pair.1.z)).powi(2);
                        worst = worst.max(k);
                    }
                    pair = (pair.1, eval(h));
                }
            }
        }
        assert!(worst <= HERMITE_ERROR_K, "{worst}");
    }
}
