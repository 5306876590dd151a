//! The mesh flux jets tabulated in height: a sweep over speed at `y = 0` asks for the same
//! speed-independent profiles (module [`super::profile`]) at many heights, so they are
//! interpolated from a table built once per model and height range.
//!
//! # Equations
//! At an unrotated pose `(ξ, y, z)` every entry `f(z)` of a mesh flux jet at a fixed offset
//! `ξ_m` (value, gradient and Hessian in `x, y, z`) and every loop flux `Ψ_k(z)` at the
//! influence walk's offsets is analytic in `z` on the range: its singularities lie where a
//! magnet's filament meets a loop's, a complex height off the real axis by the lateral gap
//! (sidewalls) or a real one outside the range (flat coils under the magnets). On a panel
//! `[a, b]` with `t = (2z − a − b)/(b − a)`, the interpolant at the `n + 1` Chebyshev points of
//! the second kind `t_j = cos(πj/n)` is
//! $$ f(z) \approx \sum_{k=0}^{n} c_k T_k(t),\qquad
//!    c_k = \frac{2}{n} \sum_{j=0}^{n}{}'' f(z_j) \cos\frac{\pi j k}{n} $$
//! (`Σ''`: first and last terms halved; `c_0` and `c_n` halved too), converging like `ρ⁻ⁿ`,
//! `ρ` the Bernstein ellipse through the nearest singularity (about 4 on the shipped sidewall
//! cases: the 0.15 m gap against the 0.075 m half-range). A panel is accepted when its last
//! two coefficients are below [`TABLE_TOL`] of the largest magnitude of that entry over the
//! table; else it is halved, up to [`MAX_PANELS`] panels (beyond, or when a panel would exceed
//! [`MAX_PANEL_BYTES`], there is no table and every profile is evaluated directly).
//!
//! The table holds the mesh jets on the model's grid `p / S` to a half-width covering every
//! influence edge its walk can serve (the largest walk over the nodes plus two walk steps,
//! plus the Floquet window's interpolation margin), and the loop fluxes at the walk's offsets
//! (module [`super::model`]). A profile on a coarser grid `d p / S` (the equilibrium's coarse
//! stage, the Hill route's 32 samples) takes every `d`-th offset. The walk on interpolated
//! fluxes finds the edge of the direct walk except where a flux lies within the interpolation
//! error (~1e-14 of the peak flux) of the walk's threshold.
//!
//! Built by [`NetworkModel::with_height_table`]: a sweep of at least [`TABLE_MIN_SPEEDS`]
//! speeds on one model (`stability`, `map`, `report`) uses it, a single point does not (the
//! build costs about as much as 15 points' profiles). A tabulated point differs from the
//! direct one by the interpolation error, below 1e-12 of each entry's scale (test).

use super::model::WALK_CHUNK;
use super::{MeshProfile, NetworkModel};
use crate::geometry::{Dof, Pose};
use crate::inductance::{JetOrder, MutualJet};
use crate::network::magnets::jets::ZERO_JET;
use crate::network::magnets::{loop_flux_grid, GridEval, OffsetGrid};
use rayon::prelude::*;
use std::sync::Arc;

/// Chebyshev points per panel, `n + 1` (`n = 32`): `ρ⁻ⁿ ≈ 1e-20` on the shipped sidewall cases.
pub const TABLE_POINTS: usize = 33;
/// A panel's last two coefficients against the entry's scale (module docs). The jets'
/// round-off sets the floor: ~1e-15 for the derivatives, ~4e-14 for the values (the closed
/// forms' cancellation; measured on `scmaglev-like`, the coefficients' tail as the panel
/// shrinks from 0.15 m to 1 mm); the interpolation's own truncation there is ~1e-20.
pub const TABLE_TOL: f64 = 1e-13;
/// Most panels of a table; a range that needs more is evaluated directly.
pub const MAX_PANELS: usize = 8;
/// Largest panel, in bytes of coefficients before the cut (~31 MB on `scmaglev-like`): a model
/// whose influence edge makes it larger is evaluated directly.
pub const MAX_PANEL_BYTES: usize = 1 << 28;
/// Fewest speeds of a sweep on one model for which the table is built (its cost is about
/// that of 15 points' profiles on `scmaglev-like`: benches/README.md).
pub const TABLE_MIN_SPEEDS: usize = 16;
use super::profile::WINDOW_MARGIN_STEPS as WINDOW_MARGIN;

/// Entries of a mesh jet kept: the value, the gradient in x, y, z and the Hessian's upper
/// triangle in x, y, z.
const ENTRIES: usize = 10;
/// `(a, b)` of the Hessian entries 4..10.
const HESS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// Mesh flux jets and walk fluxes tabulated in height at `y` (module docs).
#[derive(Clone)]
pub struct HeightTable {
    /// [`model_key`] of the model it was built for.
    key: u64,
    y: f64,
    /// Grid step of the mesh jets (m): the model's `p / S`.
    step: f64,
    /// Half-width of the mesh jets in steps: offsets `|m| ≤ m_table`.
    m_table: usize,
    n_mesh: usize,
    n_loops: usize,
    walk: WalkGrid,
    panels: Vec<Panel>,
}

impl std::fmt::Debug for HeightTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeightTable")
            .field("y", &self.y)
            .field("step", &self.step)
            .field("m_table", &self.m_table)
            .field(
                "panels",
                &self
                    .panels
                    .iter()
                    .map(|p| (p.lo, p.hi, p.width))
                    .collect::<Vec<_>>(),
            )
            .finish()
    }
}

/// The influence walk's offsets ([`NetworkModel::influence_half_length`]): the peak grid
/// `i step_w`, `|i| ≤ k_peak`, and `±(start + j step_w)`, `j = 1..=j_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct WalkGrid {
    start: f64,
    step_w: f64,
    k_peak: i64,
    j_max: usize,
}

impl WalkGrid {
    fn count(&self) -> usize {
        (2 * self.k_peak + 1) as usize + 2 * self.j_max
    }
}

/// One panel's Chebyshev coefficients: `jets[((m + m_table) n_mesh + q) ENTRIES + e][k]` and
/// `walk[(i n_loops + k)][c]` (offsets of the peak grid, then ahead, then behind), each row
/// `width` long: the coefficients from the first one that every later one of every row is
/// below [`TABLE_TOL`] of its scale on are dropped (about 22 of the 33 kept on the shipped
/// sidewall cases).
#[derive(Clone)]
struct Panel {
    lo: f64,
    hi: f64,
    width: usize,
    jets: Vec<f64>,
    walk: Vec<f64>,
}

impl Panel {
    /// The panel with its rows cut to `width`.
    fn truncated(self, width: usize) -> Panel {
        let cut = |rows: &[f64]| -> Vec<f64> {
            rows.chunks_exact(self.width)
                .flat_map(|row| row[..width].iter().copied())
                .collect()
        };
        Panel {
            lo: self.lo,
            hi: self.hi,
            width,
            jets: cut(&self.jets),
            walk: cut(&self.walk),
        }
    }
}

/// What a node of a panel contributes: its mesh jets' entries and its walk fluxes, laid out as
/// the panel's rows.
struct NodeValues {
    jets: Vec<f64>,
    walk: Vec<f64>,
}

impl NetworkModel {
    /// The model for a sweep of `n_speeds` speeds over the height range `range`: with the
    /// height table ([`NetworkModel::with_height_table`]) from [`TABLE_MIN_SPEEDS`] speeds on,
    /// else unchanged (a table it already has for another model is dropped by its use check).
    pub fn for_sweep(self, range: (f64, f64), n_speeds: usize) -> NetworkModel {
        let fits = self.height_table.as_ref().is_some_and(|t| t.fits(&self));
        if n_speeds >= TABLE_MIN_SPEEDS && !fits {
            self.with_height_table(range)
        } else {
            self
        }
    }

    /// This model with the mesh flux jets tabulated in height over `range` at `y = 0`
    /// ([`HeightTable`]), or unchanged when the range needs more than [`MAX_PANELS`] panels,
    /// a panel would exceed [`MAX_PANEL_BYTES`], or the range is empty.
    pub fn with_height_table(mut self, range: (f64, f64)) -> NetworkModel {
        self.height_table = None;
        self.height_table = HeightTable::build(&self, 0.0, range).map(Arc::new);
        self
    }
}

impl HeightTable {
    /// The table of `model` (its own table ignored) at `y` over `(z_lo, z_hi)`.
    pub fn build(model: &NetworkModel, y: f64, (z_lo, z_hi): (f64, f64)) -> Option<HeightTable> {
        if !(z_lo.is_finite() && z_hi.is_finite() && z_lo < z_hi) {
            return None;
        }
        let mut direct = model.clone();
        direct.height_table = None;
        let pose = |z: f64| Pose {
            q: [0.0, y, z, 0.0, 0.0, 0.0],
        };
        let step = model.pitch() / model.samples_per_period as f64;
        let step_w = 0.25 * model.pitch();
        let start = direct.walk_start();
        // The walk's extent over a first panel's nodes sizes the table.
        let probe: Vec<f64> = chebyshev_nodes(z_lo, z_hi)
            .par_iter()
            .map(|&z| direct.influence_half_length(&pose(z)))
            .collect();
        let x_walk = probe.iter().fold(0.0_f64, |m, &x| m.max(x)) + 2.0 * step_w;
        let steps = ((x_walk - start) / step_w).ceil().max(1.0) as usize;
        let walk = WalkGrid {
            start,
            step_w,
            k_peak: (start / step_w).ceil() as i64,
            j_max: steps.div_ceil(WALK_CHUNK) * WALK_CHUNK,
        };
        let mut table = HeightTable {
            key: model_key(model),
            y,
            step,
            m_table: (x_walk / step).ceil() as usize + WINDOW_MARGIN,
            n_mesh: model.unit.n_meshes(),
            n_loops: model.unit.spec.loops.len(),
            walk,
            panels: Vec::new(),
        };
        let rows = (2 * table.m_table + 1) * table.n_mesh * ENTRIES + walk.count() * table.n_loops;
        if rows.saturating_mul(TABLE_POINTS * std::mem::size_of::<f64>()) > MAX_PANEL_BYTES {
            return None;
        }
        let mut todo = vec![(z_lo, z_hi)];
        let mut panels = Vec::new();
        while let Some((lo, hi)) = todo.pop() {
            let nodes: Vec<NodeValues> = chebyshev_nodes(lo, hi)
                .par_iter()
                .map(|&z| table.node_values(&direct, &pose(z)))
                .collect();
            let panel = Panel {
                lo,
                hi,
                width: TABLE_POINTS,
                jets: coefficients(nodes.iter().map(|n| n.jets.as_slice())),
                walk: coefficients(nodes.iter().map(|n| n.walk.as_slice())),
            };
            if let Some(width) = table.converged(&panel) {
                panels.push(panel.truncated(width));
            } else if panels.len() + todo.len() + 2 <= MAX_PANELS {
                let mid = 0.5 * (lo + hi);
                todo.push((mid, hi));
                todo.push((lo, mid));
            } else {
                return None;
            }
        }
        panels.sort_by(|a, b| a.lo.total_cmp(&b.lo));
        table.panels = panels;
        Some(table)
    }

    /// The mesh jets and walk fluxes of `model` (no table) at `pose`, as the panel's rows.
    fn node_values(&self, model: &NetworkModel, pose: &Pose) -> NodeValues {
        let dofs = [Dof::X, Dof::Y, Dof::Z];
        let x_edge = (self.m_table as f64 + 0.5) * self.step;
        let profile = MeshProfile::new(model, pose, self.step, x_edge, &dofs, JetOrder::Hessian);
        debug_assert_eq!(profile.m_edge, self.m_table);
        let mut jets = Vec::with_capacity(profile.jets.len() * self.n_mesh * ENTRIES);
        for row in &profile.jets {
            for jet in row {
                jets.extend(entries(jet));
            }
        }
        let w = &self.walk;
        let grids = [
            (0.0, -w.k_peak, (2 * w.k_peak + 1) as usize),
            (w.start, 1, w.j_max),
            (-w.start, -(w.j_max as i64), w.j_max),
        ];
        let mut walk = Vec::with_capacity(w.count() * self.n_loops);
        for (origin, first, count) in grids {
            let grid = OffsetGrid {
                origin,
                first,
                step: w.step_w,
                count,
            };
            let values = loop_flux_grid(
                &model.unit,
                &model.magnets,
                pose,
                &grid,
                &[],
                JetOrder::Value,
                GridEval::SERIAL_DIRECT,
            );
            walk.extend(values.iter().flatten().map(|j| j.value));
        }
        NodeValues { jets, walk }
    }

    /// When every row's last two coefficients are below [`TABLE_TOL`] of its entry's scale
    /// (the largest sum of coefficient magnitudes, a bound of the values, of that entry kind
    /// over the panel): the width that keeps every coefficient above that.
    fn converged(&self, panel: &Panel) -> Option<usize> {
        let n = TABLE_POINTS;
        // Each row's values are bounded by the sum of its coefficients' magnitudes.
        let size = |row: &[f64]| row.iter().map(|c| c.abs()).sum::<f64>();
        let kind = |r: usize, walk: bool| if walk { ENTRIES } else { r % ENTRIES };
        let rows = || {
            let jets = panel
                .jets
                .chunks_exact(n)
                .enumerate()
                .map(|(r, c)| (kind(r, false), c));
            jets.chain(panel.walk.chunks_exact(n).map(|c| (ENTRIES, c)))
        };
        let mut scale = [0.0_f64; ENTRIES + 1];
        for (e, row) in rows() {
            scale[e] = scale[e].max(size(row));
        }
        let mut width = 2;
        for (e, row) in rows() {
            let floor = TABLE_TOL * scale[e];
            if row[n - 2].abs().max(row[n - 1].abs()) > floor {
                return None;
            }
            let last = row.iter().rposition(|c| c.abs() > floor).unwrap_or(0);
            width = width.max(last + 1);
        }
        Some(width)
    }

    /// Whether the table was built for `model`'s unit, magnets and numerics (a model made from
    /// another by struct update keeps the other's table: it is then not used).
    pub fn fits(&self, model: &NetworkModel) -> bool {
        self.key == model_key(model)
    }

    /// The panel holding `pose` and its Chebyshev values `T_k(t)`, when the pose is one the
    /// table serves (unrotated, at the table's `y`, height in range).
    fn basis(&self, pose: &Pose) -> Option<(&Panel, [f64; TABLE_POINTS])> {
        let z = pose.q[2];
        if !pose.is_unrotated() || pose.q[1].to_bits() != self.y.to_bits() {
            return None;
        }
        let panel = self.panels.iter().find(|p| p.lo <= z && z <= p.hi)?;
        let t = ((2.0 * z - panel.lo - panel.hi) / (panel.hi - panel.lo)).clamp(-1.0, 1.0);
        let mut tk = [0.0; TABLE_POINTS];
        tk[0] = 1.0;
        tk[1] = t;
        for k in 2..TABLE_POINTS {
            tk[k] = 2.0 * t * tk[k - 1] - tk[k - 2];
        }
        Some((panel, tk))
    }

    /// The mesh profile at `pose` on the grid `step` to `x_edge` with derivatives in `dofs` to
    /// `order` (as [`MeshProfile::new`]), or `None` when the table does not serve it: a pose
    /// off the table, a rotation among `dofs`, a step that is not a whole multiple of the
    /// table's, or an edge beyond its half-width.
    pub fn profile(
        &self,
        pose: &Pose,
        step: f64,
        x_edge: f64,
        dofs: &[Dof],
        order: JetOrder,
    ) -> Option<MeshProfile> {
        if dofs.iter().any(|d| d.is_rotation()) {
            return None;
        }
        let d = super::profile::whole_ratio(step, self.step)?;
        let m_edge = super::profile::edge_steps(x_edge, step);
        if m_edge * d > self.m_table {
            return None;
        }
        let (panel, tk) = self.basis(pose)?;
        let wanted = |a: usize| dofs.iter().any(|f| f.index() == a);
        let e = m_edge as i64;
        let jets = (-e..=e)
            .map(|m| {
                let row = (m * d as i64 + self.m_table as i64) as usize;
                (0..self.n_mesh)
                    .map(|q| {
                        let base = (row * self.n_mesh + q) * ENTRIES;
                        let w = panel.width;
                        let at = |entry: usize| {
                            let r = (base + entry) * w;
                            dot(&panel.jets[r..r + w], &tk[..w])
                        };
                        let mut jet = ZERO_JET;
                        jet.value = at(0);
                        if order == JetOrder::Value {
                            return jet;
                        }
                        for a in (0..3).filter(|&a| wanted(a)) {
                            jet.grad[a] = at(1 + a);
                        }
                        if order == JetOrder::Hessian {
                            for (i, &(a, b)) in HESS.iter().enumerate() {
                                if wanted(a) && wanted(b) {
                                    let h = at(4 + i);
                                    jet.hess[a][b] = h;
                                    jet.hess[b][a] = h;
                                }
                            }
                        }
                        jet
                    })
                    .collect()
            })
            .collect();
        Some(MeshProfile::assembled(
            pose,
            (step, x_edge),
            jets,
            dofs,
            order,
        ))
    }

    /// `max_k Ψ_k²` at the walk offsets `origin + (first + i) step_w`, `i = 0..count`, at
    /// `pose`, or `None` when they are not among the table's (module docs).
    pub(super) fn walk_values(
        &self,
        pose: &Pose,
        (origin, first, count): (f64, i64, usize),
    ) -> Option<Vec<f64>> {
        let w = &self.walk;
        let peak_rows = (2 * w.k_peak + 1) as usize;
        let last = first + count as i64 - 1;
        let offset = if origin == 0.0 && first >= -w.k_peak && last <= w.k_peak {
            (first + w.k_peak) as usize
        } else if origin.to_bits() == w.start.to_bits() && first >= 1 && last <= w.j_max as i64 {
            peak_rows + (first - 1) as usize
        } else if origin.to_bits() == (-w.start).to_bits()
            && first >= -(w.j_max as i64)
            && last <= -1
        {
            peak_rows + w.j_max + (first + w.j_max as i64) as usize
        } else {
            return None;
        };
        let (panel, tk) = self.basis(pose)?;
        Some(
            (0..count)
                .map(|i| {
                    (0..self.n_loops)
                        .map(|k| {
                            let w = panel.width;
                            let r = ((offset + i) * self.n_loops + k) * w;
                            let psi = dot(&panel.walk[r..r + w], &tk[..w]);
                            psi * psi
                        })
                        .fold(0.0, f64::max)
                })
                .collect(),
        )
    }
}

/// A hash of everything the tabulated jets and walk fluxes depend on: the unit's spec (loops,
/// branches, pitch) and the magnets. (The grid step and the walk's extent are the table's
/// own: a request on another grid, or a walk that goes farther under another tolerance, is
/// evaluated directly.)
pub(super) fn model_key(model: &NetworkModel) -> u64 {
    use std::hash::{Hash, Hasher};
    let text = format!("{:?}", (&model.unit.spec, &model.magnets));
    let mut h = std::collections::hash_map::DefaultHasher::new();
    text.hash(&mut h);
    h.finish()
}

/// The kept entries of a mesh jet (value, gradient and Hessian in x, y, z).
fn entries(jet: &MutualJet) -> [f64; ENTRIES] {
    let mut out = [0.0; ENTRIES];
    out[0] = jet.value;
    out[1..4].copy_from_slice(&jet.grad[..3]);
    for (i, &(a, b)) in HESS.iter().enumerate() {
        out[4 + i] = jet.hess[a][b];
    }
    out
}

/// The heights `z_j = (a + b)/2 + (b − a)/2 cos(πj/n)`, `j = 0..=n`, of a panel `[a, b]`.
fn chebyshev_nodes(lo: f64, hi: f64) -> Vec<f64> {
    let n = (TABLE_POINTS - 1) as f64;
    (0..TABLE_POINTS)
        .map(|j| 0.5 * (lo + hi) + 0.5 * (hi - lo) * (std::f64::consts::PI * j as f64 / n).cos())
        .collect()
}

/// The Chebyshev coefficients (module docs) of every row of the nodes' values, laid out as
/// `[row][k]`.
fn coefficients<'a>(nodes: impl Iterator<Item = &'a [f64]>) -> Vec<f64> {
    let nodes: Vec<&[f64]> = nodes.collect();
    let n = TABLE_POINTS - 1;
    let rows = nodes.first().map_or(0, |v| v.len());
    // cos(π j k / n) by the index j k mod 2n.
    let cosines: Vec<f64> = (0..2 * n)
        .map(|i| (std::f64::consts::PI * i as f64 / n as f64).cos())
        .collect();
    let mut out = vec![0.0; rows * TABLE_POINTS];
    out.par_chunks_mut(TABLE_POINTS)
        .enumerate()
        .for_each(|(r, c)| {
            for (k, ck) in c.iter_mut().enumerate() {
                let mut s = 0.0;
                for (j, v) in nodes.iter().enumerate() {
                    let w = if j == 0 || j == n { 0.5 } else { 1.0 };
                    s += w * v[r] * cosines[(j * k) % (2 * n)];
                }
                let half = if k == 0 || k == n { 0.5 } else { 1.0 };
                *ck = half * 2.0 / n as f64 * s;
            }
        });
    out
}

/// `Σ a_i b_i` (equal lengths) in four independent sums (the table's inner loop).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let whole = a.len() - a.len() % 4;
    for (ca, cb) in a[..whole].chunks_exact(4).zip(b[..whole].chunks_exact(4)) {
        for i in 0..4 {
            acc[i] += ca[i] * cb[i];
        }
    }
    let rest: f64 = a[whole..].iter().zip(&b[whole..]).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest
}

#[cfg(test)]
mod tests;
