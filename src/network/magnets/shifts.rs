//! The loops' flux jets over a grid of vehicle offsets ([`OffsetGrid`],
//! `ξ_i = origin + (first + i) step`: a steady profile's samples, `ξ_m = m · step`, or the
//! time domain's window units at the pitch) from a few base magnets: the magnets of a row are
//! translates of one another along x, so on a grid that their spacing is a whole number of
//! steps of, each magnet's jets are its base magnet's at shifted offsets (written below for
//! the profile's grid).
//!
//! # Equations
//! At an unrotated pose `q = (ξ, y, z, 0, 0, 0)` the pair jet of magnet `s` (body frame,
//! centred at `x_s`) with loop `k`, taken in the translations `(x, y, z)` only, depends on the
//! translation through `x_s + ξ` alone (module [`super`]: `M(T_q magnet_s, loop_k)` is a
//! function of the relative position). Magnets of one **class** (equal plane, centre `y` and
//! `z`, sides) differ by their `x`; when `x_s = x_b + n_s step` for the class's rearmost
//! magnet `b` and whole `n_s ≥ 0`,
//! $$ \Psi_k(\xi_m) = \sum_{c} \sum_{s \in c} I_s\, J_{c,k}[m + n_s],\qquad
//!    J_{c,k}[m'] = M(T_{(\xi_{m'}, y, z)}\, \text{magnet}_b,\ \text{loop}_k) $$
//! with its derivatives in the translations. The table `J_{c,k}` spans `2 m_e + 1 + max n_s`
//! offsets instead of `(2 m_e + 1)` per magnet: on the shipped sidewall cases (four magnets a
//! row, `τ_p = 3 p`) 2.8x fewer pair jets. The sums run class by class, each class's magnets
//! in their order (the magnets' order when the classes are the rows, as on every shipped case,
//! as [`super::loop_flux_jets`] does); the jets differ by their argument `x_b + (m + n_s) step`
//! against `x_s + m step`, equal to round-off ([`SHIFT_TOL`] admits no more).
//!
//! In the steady profiles ([`GridEval::panel_step`]) each table's entries beyond the pair's
//! passing zone come from Chebyshev panels (module [`super::far_field`]): about 7x fewer pair
//! jets on the shipped sidewall cases' 13 m influence half-length at 64 samples per pitch.
//!
//! Rotations (a rotated pose, or rotational dofs) move each magnet about the body origin, so
//! the jets then depend on `x_s` itself: [`loop_flux_grid`] evaluates every offset directly
//! there, and when a magnet's spacing is not whole steps (or the grid's step is not positive).

use super::far_field::pair_table;
use super::jets::{
    add_scaled_live, loop_flux_jets, mesh_flux_jets_in, Live, MagnetCircuits, ZERO_JET,
};
use super::mirror::{loop_partners, mirror_sign, mirrored_jet};
use super::NetMagnet;
use crate::geometry::{Dof, Pose};
use crate::inductance::{JetOrder, MutualJet};
use crate::network::loops::PlaneLoop;
use crate::network::unit::Unit;
use rayon::prelude::*;

/// A magnet's spacing from its class's base is taken as `n` steps when it differs from
/// `n · step` by at most this fraction of a step: round-off of the positions (~1e-14 of a
/// step on the shipped cases), and a displacement whose flux change (`~ SHIFT_TOL · step /
/// gap`, ~1e-13 relative) stays at round-off. Anything farther is evaluated directly.
pub const SHIFT_TOL: f64 = 1e-12;

/// Magnets that are x-translates of one base magnet by whole steps (module docs).
#[derive(Clone, Debug)]
struct ShiftClass {
    /// The rearmost magnet of the class.
    base: PlaneLoop,
    /// `(n_s, I_s)` of each member, in the magnets' order.
    members: Vec<(usize, f64)>,
}

/// The classes of `magnets` on the grid `step` (first-appearance order), or `None` when some
/// magnet is not its class's base shifted by whole steps (to [`SHIFT_TOL`]).
fn shift_classes(magnets: &[NetMagnet], step: f64) -> Option<Vec<ShiftClass>> {
    let same_class = |a: &PlaneLoop, b: &PlaneLoop| {
        a.plane == b.plane
            && a.center.y == b.center.y
            && a.center.z == b.center.z
            && a.length_x == b.length_x
            && a.width == b.width
    };
    let mut classes: Vec<(PlaneLoop, Vec<(f64, f64)>)> = Vec::new();
    for m in magnets {
        match classes.iter_mut().find(|(b, _)| same_class(b, &m.shape)) {
            Some((base, members)) => {
                if m.shape.center.x < base.center.x {
                    *base = m.shape;
                }
                members.push((m.shape.center.x, m.mmf));
            }
            None => classes.push((m.shape, vec![(m.shape.center.x, m.mmf)])),
        }
    }
    classes
        .into_iter()
        .map(|(base, members)| {
            let members = members
                .into_iter()
                .map(|(x, mmf)| {
                    let n = ((x - base.center.x) / step).round();
                    // n >= 0 with step > 0 (the base is the rearmost); a step that is not
                    // positive gives no classes.
                    let whole = step > 0.0
                        && n >= 0.0
                        && (x - base.center.x - n * step).abs() <= SHIFT_TOL * step;
                    whole.then_some((n as usize, mmf))
                })
                .collect::<Option<Vec<_>>>()?;
            Some(ShiftClass { base, members })
        })
        .collect()
}

/// Vehicle offsets `ξ_i = origin + (first + i) step`, `i = 0..count` (`step > 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OffsetGrid {
    /// Offset of grid index 0 before the first point (m).
    pub origin: f64,
    /// Index of the first point.
    pub first: i64,
    /// Spacing (m).
    pub step: f64,
    /// Number of points.
    pub count: usize,
}

impl OffsetGrid {
    /// `ξ_m = m step`, `|m| ≤ m_edge` (a steady-state profile).
    pub fn centred(step: f64, m_edge: usize) -> OffsetGrid {
        OffsetGrid {
            origin: 0.0,
            first: -(m_edge as i64),
            step,
            count: 2 * m_edge + 1,
        }
    }

    /// The offset of point `i` (m); `i` may run past `count` (the tables' span).
    pub(super) fn at(&self, i: usize) -> f64 {
        self.origin + (self.first + i as i64) as f64 * self.step
    }
}

/// How a grid's jets are evaluated: offsets in parallel or not, and whether the far pairs'
/// jets come from Chebyshev panels (module [`super::far_field`]) sized for the grid step
/// `panel_step` (the case's grid `p / S` for every steady-state profile, so that any grid's
/// point at a given offset gets the same bits), or are all evaluated directly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridEval {
    /// Offsets in parallel, each independently (thread-count independent).
    pub parallel: bool,
    /// The step the panels are sized for (m); `None`: every jet directly.
    pub panel_step: Option<f64>,
}

impl GridEval {
    /// One offset after another, every jet directly (the influence walk, the time domain's
    /// window).
    pub const SERIAL_DIRECT: GridEval = GridEval {
        parallel: false,
        panel_step: None,
    };
}

/// Flux jets of every loop of unit 0 at the offsets `ξ_m = m step`, `|m| ≤ m_edge` (`offsets`), the rest of
/// `pose` held (`[m + m_edge][k]`), with derivatives in `dofs` to `order` (`derivatives`):
/// [`loop_flux_grid`] on [`OffsetGrid::centred`], offsets in parallel, the far pairs from
/// panels sized for `panel_step` ([`GridEval`]).
pub fn loop_flux_profile(
    unit: &Unit,
    magnets: &[NetMagnet],
    pose: &Pose,
    offsets: (f64, usize),
    derivatives: (&[Dof], JetOrder),
    panel_step: Option<f64>,
) -> Vec<Vec<MutualJet>> {
    let request = (pose, derivatives, panel_step);
    centred_profile(unit, magnets, offsets, request, &|loops| loops)
}

/// The mesh flux jets `Cᵀ Wᵀ Ψ_loop` of [`loop_flux_profile`]'s loop jets (`[m + m_edge][q]`,
/// [`mesh_flux_jets_in`]), each offset's loop jets mapped as they are made (no profile of
/// the loops is kept).
pub fn mesh_flux_profile(
    unit: &Unit,
    magnets: &[NetMagnet],
    pose: &Pose,
    offsets: (f64, usize),
    derivatives: (&[Dof], JetOrder),
    panel_step: Option<f64>,
) -> Vec<Vec<MutualJet>> {
    let to_meshes = |loops: Vec<MutualJet>| mesh_flux_jets_in(unit, &loops, derivatives.0);
    let request = (pose, derivatives, panel_step);
    centred_profile(unit, magnets, offsets, request, &to_meshes)
}

/// Each offset's loop jets of [`loop_flux_profile`] mapped by `finish`.
fn centred_profile<T: Send>(
    unit: &Unit,
    magnets: &[NetMagnet],
    (step, m_edge): (f64, usize),
    (pose, (dofs, order), panel_step): (&Pose, (&[Dof], JetOrder), Option<f64>),
    finish: &(dyn Fn(Vec<MutualJet>) -> T + Sync),
) -> Vec<T> {
    let grid = OffsetGrid::centred(step, m_edge);
    let how = GridEval {
        parallel: true,
        panel_step,
    };
    let request = Request {
        pose,
        dofs,
        order,
        how,
    };
    grid_mapped(unit, magnets, &grid, &request, finish)
}

/// Flux jets of every loop of unit 0 at the offsets of `grid` (`[i][k]`), the rest of `pose`
/// held: from the shift classes' tables at an unrotated pose with translational `dofs` (module
/// docs), else each offset by [`loop_flux_jets`], evaluated as `how` says.
pub fn loop_flux_grid(
    unit: &Unit,
    magnets: &[NetMagnet],
    pose: &Pose,
    grid: &OffsetGrid,
    dofs: &[Dof],
    order: JetOrder,
    how: GridEval,
) -> Vec<Vec<MutualJet>> {
    let request = Request {
        pose,
        dofs,
        order,
        how,
    };
    grid_mapped(unit, magnets, grid, &request, &|loops| loops)
}

/// [`loop_flux_grid`] with each offset's loop jets mapped by `finish`.
fn grid_mapped<T: Send>(
    unit: &Unit,
    magnets: &[NetMagnet],
    grid: &OffsetGrid,
    req: &Request<'_>,
    finish: &(dyn Fn(Vec<MutualJet>) -> T + Sync),
) -> Vec<T> {
    let translations = req.pose.is_unrotated() && req.dofs.iter().all(|d| !d.is_rotation());
    match shift_classes(magnets, grid.step).filter(|_| translations) {
        Some(classes) => shifted_grid(unit, magnets, &classes, grid, req, finish),
        None => direct_grid(unit, magnets, grid, req, finish),
    }
}

/// `f(i)` for `i = 0..n`, in parallel or not.
pub(super) fn indexed<T: Send>(
    n: usize,
    parallel: bool,
    f: impl Fn(usize) -> T + Sync + Send,
) -> Vec<T> {
    if parallel {
        (0..n).into_par_iter().map(f).collect()
    } else {
        (0..n).map(f).collect()
    }
}

/// [`loop_flux_grid`] offset by offset, every magnet at every offset ([`loop_flux_jets`]).
fn direct_grid<T: Send>(
    unit: &Unit,
    magnets: &[NetMagnet],
    grid: &OffsetGrid,
    req: &Request<'_>,
    finish: &(dyn Fn(Vec<MutualJet>) -> T + Sync),
) -> Vec<T> {
    let circuits = MagnetCircuits::new(magnets);
    indexed(grid.count, req.how.parallel, |i| {
        let mut at = *req.pose;
        at.q[0] = grid.at(i);
        finish(loop_flux_jets(unit, &circuits, 0, &at, req.dofs, req.order))
    })
}

/// What the jets are asked for: the pose held, the dofs, the order, whether in parallel, and
/// the panels' step ([`GridEval`]).
pub(super) struct Request<'a> {
    pub(super) pose: &'a Pose,
    pub(super) dofs: &'a [Dof],
    pub(super) order: JetOrder,
    pub(super) how: GridEval,
}

/// [`loop_flux_grid`] from the tables `J_{c,k}` (module docs); the loops whose mirror
/// partner comes first take its jets by the mirror map, as in [`loop_flux_jets`].
fn shifted_grid<T: Send>(
    unit: &Unit,
    magnets: &[NetMagnet],
    classes: &[ShiftClass],
    grid: &OffsetGrid,
    req: &Request<'_>,
    finish: &(dyn Fn(Vec<MutualJet>) -> T + Sync),
) -> Vec<T> {
    let n_loops = unit.spec.loops.len();
    let mirror = mirror_sign(magnets)
        .filter(|_| req.pose.q[1] == 0.0)
        .and_then(|sigma| loop_partners(unit).map(|p| (p, sigma)));
    let direct: Vec<usize> = (0..n_loops)
        .filter(|&k| !matches!(&mirror, Some((partner, _)) if partner[k] < k))
        .collect();
    // tables[t][c][i]: loop direct[t], class c, grid point i (past the end by the span).
    let tables: Vec<Vec<Vec<MutualJet>>> = direct
        .iter()
        .map(|&k| {
            let target = unit.loop_at(0, k);
            classes
                .iter()
                .map(|c| {
                    let span = c.members.iter().map(|m| m.0).max().unwrap_or(0);
                    pair_table(&c.base, &target, grid, grid.count + span, req)
                })
                .collect()
        })
        .collect();
    // Translational dofs only here (`loop_flux_grid`): the sums skip the rotations' zeros.
    let live = Live::of(req.dofs);
    indexed(grid.count, req.how.parallel, |i| {
        let mut jets = vec![ZERO_JET; n_loops];
        for (t, &k) in direct.iter().enumerate() {
            for (c, class) in classes.iter().enumerate() {
                for &(n, mmf) in &class.members {
                    add_scaled_live(&mut jets[k], mmf, &tables[t][c][i + n], live);
                }
            }
        }
        if let Some((partner, sigma)) = &mirror {
            for k in 0..n_loops {
                if partner[k] < k {
                    jets[k] = mirrored_jet(*sigma, &jets[partner[k]]);
                }
            }
        }
        finish(jets)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::network::from_case::network_model;

    /// Largest difference of the two profiles' entries (value, gradient, Hessian), each
    /// relative to that entry's largest magnitude over the profile.
    fn largest_relative_difference(a: &[Vec<MutualJet>], b: &[Vec<MutualJet>]) -> f64 {
        let entries = |j: &MutualJet| {
            let mut v = vec![j.value];
            v.extend(j.grad);
            v.extend(j.hess.iter().flatten());
            v
        };
        let n = entries(&ZERO_JET).len();
        let mut scale = vec![0.0_f64; n];
        for j in a.iter().flatten() {
            for (s, e) in scale.iter_mut().zip(entries(j)) {
                *s = s.max(e.abs());
            }
        }
        let mut worst = 0.0_f64;
        for (ja, jb) in a.iter().flatten().zip(b.iter().flatten()) {
            for ((ea, eb), s) in entries(ja).into_iter().zip(entries(jb)).zip(&scale) {
                if *s > 0.0 {
                    worst = worst.max((ea - eb).abs() / s);
                }
            }
        }
        worst
    }

    /// The shifted tables give every offset's jets as the direct evaluation does, to
    /// round-off (1e-12 of each entry's largest magnitude: [`SHIFT_TOL`] and the sums' order;
    /// measured 2.1e-14), on the shipped sidewall cases (four magnets a row at `τ_p = 3 p`,
    /// the mirror map) at the null line and off it, laterally offset (no mirror map), with the
    /// Hessian; and the classes are refused when the pole pitch is no whole number of steps.
    #[test]
    fn shifted_tables_equal_the_direct_jets() {
        for name in ["scmaglev-like", "figure-eight-cross-connected"] {
            let path = format!("{}/cases/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(path).expect("shipped case");
            let case = Case::from_toml_str(&text, name).expect("valid case");
            let net = network_model(&case).expect("network").expect("unit");
            let step = net.pitch() / net.samples_per_period as f64;
            let dofs = [Dof::X, Dof::Y, Dof::Z];
            for q in [
                [0.0, 0.0, 0.27, 0.0, 0.0, 0.0],
                [0.0, 0.004, 0.25, 0.0, 0.0, 0.0],
            ] {
                let pose = Pose { q };
                let order = JetOrder::Hessian;
                let (u, m) = (&net.unit, &net.magnets);
                let shifted = loop_flux_profile(u, m, &pose, (step, 300), (&dofs, order), None);
                let grid = OffsetGrid::centred(step, 300);
                let req = Request {
                    pose: &pose,
                    dofs: &dofs,
                    order,
                    how: GridEval {
                        parallel: true,
                        panel_step: None,
                    },
                };
                let direct = direct_grid(u, m, &grid, &req, &|loops| loops);
                let d = largest_relative_difference(&shifted, &direct);
                assert!(d < 1e-12, "{name} at {q:?}: {d:e}");
            }
            assert!(shift_classes(&net.magnets, step).is_some());
            assert!(shift_classes(&net.magnets, step * (1.0 + 1e-9)).is_none());
        }
    }
}
