//! One magnet-loop pair's jets over a grid of vehicle offsets ([`OffsetGrid`]), evaluated
//! directly where the magnet passes the loop and interpolated from a few direct evaluations
//! where it is far ([`pair_table`]).
//!
//! # Equations
//! At an unrotated pose with translational dofs the pair jet `J(ξ)` of a magnet (body frame,
//! centred at `x_b`, length `l_b`) moved to `x_b + ξ` and a loop (centred at `x_t`, length
//! `l_t`) in a parallel plane a distance `d > 0` away is a sum of the closed forms of
//! [`crate::inductance::fast`]: `asinh(z/ρ)`, `√(z² + ρ²)` and `ln ρ²` of the side pairs,
//! with `z` (along x) or the across offset of the x-normal sides (for the sides across)
//! affine in `ξ` with unit slope and `ρ ≥ d`. So `J` is analytic in `ξ` but for branch points
//! with real part in the **passing zone** `|ξ − ξ*| ≤ s`, `ξ* = x_t − x_b`,
//! `s = (l_b + l_t)/2` (where the two sides' x-extents meet), and `|Im ξ| ≥ d`.
//!
//! Beyond the zone, at the distance `u = |ξ − ξ*| − s`, the grid points with
//! `u ∈ [u₀ r^k, u₀ r^{k+1})` (`u₀ = d`, `r =` [`RATIO`] `= 1.5`, `k = 0, 1, …`: panels
//! twice as far from the zone as they are wide) are taken from the Chebyshev interpolant of
//! degree `n − 1` through `J` at the `n` ([`NODES`]) Chebyshev points of the second kind of
//! the panel (barycentric formula, exact at the nodes). A panel of width `w = (r − 1) u_in`
//! whose nearest branch point lies `u_in` from its inner end holds the Bernstein ellipses up
//! to `ρ = λ + √(λ² − 1)`, `λ = 1 + 2 u_in / w = 5`, `ρ ≈ 9.9`, free of branch points, so
//! the interpolation error falls as `ρ'^{−n}` times `J`'s size on an ellipse `ρ' < ρ` (which
//! keeps a distance from the branch points, so about `J`'s size near the zone): with
//! `ρ' = 8`, `8^{−16} ≈ 3.5e-15` of it. Measured (tests): functions with these branch points
//! are interpolated to 1.1e-15 of their largest magnitude; the loops' fluxes equal the
//! direct ones to their round-off (5.5e-13 of each entry's largest magnitude at 15 m, where
//! the direct jets' terms cancel; 2.9e-13 between two direct routes). Against 24 nodes on
//! panels twice as wide (`r = 2`), 1-2 % less time a network point.
//!
//! The panels are fixed by the pair and the panel step alone (not by the grid asked for), so
//! a point's jets are the same bits on every grid: the held profile is served decimated to
//! the Hill route's grid (test).
//!
//! A panel holding fewer than [`MIN_PANEL_POINTS`] grid points, the zone itself (and
//! `u < u₀`), pairs in the same plane (`d = 0`: colinear sides) or in crossed planes (the
//! quadrature route), rotated poses and rotational dofs: every point evaluated directly.

use super::jets::{pair_jet, ZERO_JET};
use super::shifts::{indexed, OffsetGrid, Request};
use crate::geometry::{Dof, Pose};
use crate::inductance::{JetOrder, MutualJet};
use crate::network::loops::{Plane, PlaneLoop};

/// Chebyshev nodes per panel (module docs: `8^{−16} ≈ 3.5e-15` of the jet's size).
pub const NODES: usize = 16;
/// Ratio of a panel's outer to inner distance from the zone.
pub const RATIO: f64 = 1.5;
/// Narrowest panel interpolated, in panel steps (narrower ones are evaluated directly): twice
/// the nodes, so that on the case's grid a panel costs at most half its points' direct
/// evaluations (a coarser grid takes the same panels, for the same bits, at a higher share).
pub const MIN_PANEL_POINTS: usize = 2 * NODES;

/// The pair's jets at the offsets `grid.at(i)`, `i = 0..count`, the rest of `pose` held, in
/// `dofs` to `order`: directly near the passing zone, from Chebyshev panels beyond it
/// (module docs). Each direct evaluation and each interpolated point is computed
/// independently of the others (thread-count independent).
pub(super) fn pair_table(
    base: &PlaneLoop,
    target: &PlaneLoop,
    grid: &OffsetGrid,
    count: usize,
    req: &Request<'_>,
) -> Vec<MutualJet> {
    let direct = |x: f64| {
        let mut at = *req.pose;
        at.q[0] = x;
        pair_jet(base, target, &at, req.dofs, req.order)
    };
    let zone = req
        .how
        .panel_step
        .and_then(|h| zone(base, target, req.pose, req.dofs, h));
    let live = live_entries(req.dofs, req.order);
    table_by_panels(
        zone.as_ref(),
        grid,
        count,
        (&live, req.how.parallel),
        direct,
    )
}

/// `direct(grid.at(i))`, `i = 0..count`, the grid points in the panels of `zone` (module
/// docs) interpolated in the entries `live` (the others 0) from `direct` at the panels'
/// Chebyshev points; every point directly without a zone. The panels are fixed by the zone
/// alone, so a point's value depends on its offset only, not on the grid.
fn table_by_panels(
    zone: Option<&Zone>,
    grid: &OffsetGrid,
    count: usize,
    (live, parallel): (&[usize], bool),
    direct: impl Fn(f64) -> MutualJet + Sync + Send,
) -> Vec<MutualJet> {
    let Some(zone) = zone else {
        return indexed(count, parallel, |i| direct(grid.at(i)));
    };
    // The panels holding grid points, and each point's panel (usize::MAX: none).
    let mut plan: Vec<Panel> = Vec::new();
    let mut in_panel = vec![usize::MAX; count];
    for (i, slot) in in_panel.iter_mut().enumerate() {
        if let Some(panel) = zone.panel_at(grid.at(i)) {
            *slot = match plan.iter().position(|p| *p == panel) {
                Some(p) => p,
                None => {
                    plan.push(panel);
                    plan.len() - 1
                }
            };
        }
    }
    if plan.is_empty() {
        return indexed(count, parallel, |i| direct(grid.at(i)));
    }
    // Offsets to evaluate directly: every grid point outside the panels, then the nodes.
    let outside: Vec<usize> = (0..count).filter(|&i| in_panel[i] == usize::MAX).collect();
    let nodes = chebyshev_points();
    let node_x = |p: &Panel, j: usize| p.mid + p.half * nodes[j];
    let evaluated = indexed(outside.len() + plan.len() * NODES, parallel, |t| {
        if t < outside.len() {
            direct(grid.at(outside[t]))
        } else {
            let (p, j) = ((t - outside.len()) / NODES, (t - outside.len()) % NODES);
            direct(node_x(&plan[p], j))
        }
    });
    // Each panel's node values: [node][live entry], rows padded to `width`.
    let width = live.len().next_multiple_of(4);
    let node_values: Vec<Vec<f64>> = (0..plan.len())
        .map(|p| {
            let values = &evaluated[outside.len() + p * NODES..][..NODES];
            let mut rows = vec![0.0; NODES * width];
            for (row, jet) in rows.chunks_exact_mut(width).zip(values) {
                for (r, &e) in row.iter_mut().zip(live) {
                    *r = entry(jet, e);
                }
            }
            rows
        })
        .collect();
    let mut slot = vec![0; count];
    for (s, &i) in outside.iter().enumerate() {
        slot[i] = s;
    }
    indexed(count, parallel, |i| match in_panel[i] {
        usize::MAX => evaluated[slot[i]],
        p => {
            let t = (grid.at(i) - plan[p].mid) / plan[p].half;
            interpolate(&node_values[p], live, &nodes, t)
        }
    })
}

/// Where the pair's branch points lie (module docs): the passing zone `[ξ* − s, ξ* + s]` and
/// the planes' distance `d`.
#[derive(Clone, Copy, Debug)]
struct Zone {
    centre: f64,
    reach: f64,
    distance: f64,
    /// The narrowest panel interpolated (m): [`MIN_PANEL_POINTS`] panel steps.
    min_width: f64,
}

/// The pair's zone, or `None` where every point is evaluated directly (module docs).
fn zone(
    base: &PlaneLoop,
    target: &PlaneLoop,
    pose: &Pose,
    dofs: &[Dof],
    panel_step: f64,
) -> Option<Zone> {
    if !pose.is_unrotated() || dofs.iter().any(|d| d.is_rotation()) {
        return None;
    }
    let distance = match (base.plane, target.plane) {
        (Plane::Horizontal, Plane::Horizontal) => base.center.z + pose.q[2] - target.center.z,
        (Plane::Sidewall(_), Plane::Sidewall(_)) => base.center.y + pose.q[1] - target.center.y,
        _ => return None,
    }
    .abs();
    (distance > 0.0 && distance.is_finite() && panel_step > 0.0).then_some(Zone {
        centre: target.center.x - base.center.x,
        reach: 0.5 * (base.length_x + target.length_x),
        distance,
        min_width: MIN_PANEL_POINTS as f64 * panel_step,
    })
}

/// A panel: its middle and half-width (m).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Panel {
    mid: f64,
    half: f64,
}

impl Zone {
    /// The panel interpolating offset `x` (module docs): `u = |x − ξ*| − s` in
    /// `[u₀ r^k, u₀ r^{k+1})` with `u₀ = d`, when that panel is at least `min_width` wide.
    fn panel_at(&self, x: f64) -> Option<Panel> {
        let rel = x - self.centre;
        let u = rel.abs() - self.reach;
        // A NaN offset (no comparison holds) gets no panel.
        if u.is_nan() || u < self.distance {
            return None;
        }
        let k = ((u / self.distance).ln() / RATIO.ln()).floor();
        let inner = self.distance * RATIO.powf(k);
        let half = 0.5 * (RATIO - 1.0) * inner;
        if 2.0 * half < self.min_width {
            return None;
        }
        let mid = self.reach + inner + half;
        Some(Panel {
            mid: self.centre + mid.copysign(rel),
            half,
        })
    }
}

/// The Chebyshev points of the second kind `cos(jπ/(n−1))`, `j = 0..n`.
fn chebyshev_points() -> [f64; NODES] {
    std::array::from_fn(|j| (std::f64::consts::PI * j as f64 / (NODES - 1) as f64).cos())
}

/// The entries of a jet that `dofs` and `order` can make non-zero, as indices into
/// `[value, grad[0..6], hess[0..6][0..6]]`.
fn live_entries(dofs: &[Dof], order: JetOrder) -> Vec<usize> {
    let mut live = vec![0];
    if order == JetOrder::Value {
        return live;
    }
    let idx: Vec<usize> = dofs.iter().map(|d| d.index()).collect();
    live.extend(idx.iter().map(|a| 1 + a));
    if order == JetOrder::Hessian {
        for &a in &idx {
            live.extend(idx.iter().map(|b| 7 + 6 * a + b));
        }
    }
    live
}

/// Entry `e` of `jet` (indices of [`live_entries`]).
fn entry(jet: &MutualJet, e: usize) -> f64 {
    match e {
        0 => jet.value,
        1..=6 => jet.grad[e - 1],
        _ => jet.hess[(e - 7) / 6][(e - 7) % 6],
    }
}

/// Entry `e` of `jet` to write (indices of [`live_entries`]).
fn entry_mut(jet: &mut MutualJet, e: usize) -> &mut f64 {
    match e {
        0 => &mut jet.value,
        1..=6 => &mut jet.grad[e - 1],
        _ => &mut jet.hess[(e - 7) / 6][(e - 7) % 6],
    }
}

/// The interpolant at `t ∈ [−1, 1]` of the panel's `values` (`[node][live entry]`, rows
/// padded to a multiple of 4) by the barycentric formula of the second kind (weights
/// `(−1)^j`, halved at the ends); a node's values where `t` is a node.
fn interpolate(values: &[f64], live: &[usize], nodes: &[f64; NODES], t: f64) -> MutualJet {
    let width = values.len() / NODES;
    if let Some(j) = nodes.iter().position(|&tj| tj == t) {
        return jet_of(live, &values[j * width..][..live.len()], 1.0);
    }
    let mut acc = [0.0; LIVE_MAX + 1];
    let den = barycentric_sums(nodes, t, values, &mut acc[..width]);
    jet_of(live, &acc[..live.len()], 1.0 / den)
}

/// `out[e] = Σ_j w_j values[j][e]` with `w_j = c_j / (t − t_j)` ([`barycentric_weight`]),
/// returning `Σ_j w_j` (`t` no node).
fn barycentric_sums(nodes: &[f64; NODES], t: f64, values: &[f64], out: &mut [f64]) -> f64 {
    let mut weights = [0.0; NODES];
    let mut den = [0.0];
    weighted_rows(nodes, t, values, out, &mut weights, &mut den);
    den[0]
}

crate::ode::simd::vectorised! {
    /// The kernel of [`barycentric_sums`] (dispatched to the CPU's widest vectors; the same
    /// bits on every path, module `ode::simd`).
    fn weighted_rows / weighted_rows_portable(
        nodes: &[f64; NODES],
        t: f64,
        values: &[f64],
        out: &mut [f64],
        weights: &mut [f64; NODES],
        den: &mut [f64; 1],
    ) {
        for (j, (w, tj)) in weights.iter_mut().zip(nodes).enumerate() {
            *w = barycentric_weight(j) / (t - tj);
        }
        den[0] = weights.iter().sum();
        let width = out.len();
        for (w, row) in weights.iter().zip(values.chunks_exact(width)) {
            for (o, v) in out.iter_mut().zip(row) {
                *o += w * v;
            }
        }
    }
}

/// Most live entries: the value, 6 gradient and 36 Hessian entries.
const LIVE_MAX: usize = 43;

/// The barycentric weight of node `j` of the second kind: `(−1)^j`, halved at the ends.
#[inline(always)]
fn barycentric_weight(j: usize) -> f64 {
    let sign = if j.is_multiple_of(2) { 1.0 } else { -1.0 };
    if j == 0 || j == NODES - 1 {
        0.5 * sign
    } else {
        sign
    }
}

/// The jet with entries `live` equal to `scale · values`, the others 0.
fn jet_of(live: &[usize], values: &[f64], scale: f64) -> MutualJet {
    let mut jet = ZERO_JET;
    for (&e, &v) in live.iter().zip(values) {
        *entry_mut(&mut jet, e) = scale * v;
    }
    jet
}

#[cfg(test)]
mod tests;
