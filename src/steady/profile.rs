//! The flux profile of coil 0 on a uniform grid of vehicle offsets, shared by the spectral
//! steady state, the equilibrium search, the Hill route and the Floquet route.
//!
//! The flux jet `Ψ_0(ξ, gap)` (value, pose gradient and Hessian) depends on the offset `ξ`
//! (vehicle centre minus coil centre) and on the gap, not on the speed: with `S` samples per coil
//! period the ring grid of the spectral route has the offsets `ξ_m = m p / S` at every speed.
//! [`FluxProfile`] holds the jets at `ξ_m`, `|ξ_m| <= x_edge` (the influence half-length of
//! [`Maglev::influence_half_length`]; zero beyond, as everywhere in the crate).
//!
//! Cost: the jets are sums over the magnets of one loop-pair jet each. Magnets that are the
//! same loop (size, `y`, `z`) shifted along x form a group; when each is shifted by a whole
//! number of grid steps, the loop-pair jet of the group's loop centred over the origin is
//! computed once per grid offset and reused by every magnet of the group, and only for `ξ >= 0`:
//! the pair is symmetric under `x -> -x`, so `M(-ξ)` is `M(ξ)` with the sign `(-1)^(number of
//! x, pitch and yaw derivatives)`. For two magnets at 0.6 m coil pitch this is 3.7 times fewer
//! loop-pair jets than summing per magnet over the whole range; the values agree to round-off.
//! Magnets off the grid (`x_s = n step + c`, e.g. pole pitches that are not a multiple of the
//! grid step) share one table per distinct fractional offset `|c|` over both signs of `u`, a
//! magnet at `-c` reading the `+c` table reflected (two magnets at `±x_s`: one table, ~2x fewer
//! jets than the per-magnet sum). Several magnet rows (the two-row vehicle) are several groups.
//! Rotational dofs: the tables hold the closed-form six-dof jets at the reference attitude
//! (`inductance::attitude`), moved to each magnet's lever arm about the body origin
//! ([`shared_jets`]); before, every magnet and offset went through the dual-number kernel.
//! Other cases (a coil row not centred at `x = 0`, a magnet in the coil plane with rotational
//! dofs) evaluate [`Maglev::flux_at_offset`] per offset.
//!
//! Far field: in the shared tables, offsets 1.5 m or more from the loop pair's singularities
//! (beyond the loops' corners, or beside them for another row) are interpolated (10-point Lagrange) from exact jets on a node grid at most 0.04 m apart
//! (`table_jets`; measured error ≤ 2e-13 of each entry's peak, tested to 1e-12).

use crate::geometry::{Dof, RectLoop};
use crate::inductance::{attitude_jet, translation_jet, JetOrder, MutualJet, TranslationJet};
use crate::model::Maglev;
use crate::quadrature::lagrange_weights;

/// Flux jets of coil 0 at the offsets `ξ_m = m step`, `|ξ_m| <= x_edge`, at one gap.
#[derive(Clone, Debug)]
pub struct FluxProfile {
    /// Gap (m).
    pub gap: f64,
    /// Grid step (m).
    pub step: f64,
    /// Influence half-length at this gap (m); jets beyond it are zero.
    pub x_edge: f64,
    /// Largest `|m|` kept: `m_edge step <= x_edge`.
    pub m_edge: usize,
    /// Jets for `m = -m_edge ..= m_edge` (index `m + m_edge`).
    jets: Vec<MutualJet>,
}

/// The zero jet (offsets beyond the influence edge).
const ZERO: MutualJet = MutualJet {
    value: 0.0,
    grad: [0.0; 6],
    hess: [[0.0; 6]; 6],
};

impl FluxProfile {
    /// Jets at `gap` on the grid `step` (m), derivatives with respect to `dofs` up to `order`.
    pub fn new(model: &Maglev, gap: f64, step: f64, dofs: &[Dof], order: JetOrder) -> FluxProfile {
        Self::with_edge(
            model,
            gap,
            step,
            model.influence_half_length(gap),
            dofs,
            order,
        )
    }

    /// As [`FluxProfile::new`] with a given influence half-length `x_edge` (m).
    pub fn with_edge(
        model: &Maglev,
        gap: f64,
        step: f64,
        x_edge: f64,
        dofs: &[Dof],
        order: JetOrder,
    ) -> FluxProfile {
        let m_edge = (x_edge / step).floor().max(0.0) as usize;
        let m_edge = if (m_edge as f64 * step).abs() > x_edge {
            m_edge.saturating_sub(1)
        } else {
            m_edge
        };
        let shared = shared_magnets(model, step, gap, dofs).and_then(|groups| {
            let mut total = vec![ZERO; 2 * m_edge + 1];
            for g in &groups {
                shared_jets(model, gap, step, m_edge, g, dofs, order, &mut total)?;
            }
            Some(total)
        });
        let jets = shared.unwrap_or_else(|| {
            (-(m_edge as i64)..=m_edge as i64)
                .map(|m| model.flux_at_offset(m as f64 * step, gap, dofs, order))
                .collect()
        });
        FluxProfile {
            gap,
            step,
            x_edge,
            m_edge,
            jets,
        }
    }

    /// A profile from given jets for `m = -m_edge ..= m_edge`.
    #[track_caller]
    pub fn from_jets(
        gap: f64,
        step: f64,
        x_edge: f64,
        m_edge: usize,
        jets: Vec<MutualJet>,
    ) -> FluxProfile {
        assert_eq!(
            jets.len(),
            2 * m_edge + 1,
            "FluxProfile::from_jets: need 2 m_edge + 1 jets"
        );
        FluxProfile {
            gap,
            step,
            x_edge,
            m_edge,
            jets,
        }
    }

    /// The jet at offset `m step` (zero beyond the influence edge).
    pub fn at(&self, m: i64) -> &MutualJet {
        let i = m + self.m_edge as i64;
        if i < 0 || i as usize >= self.jets.len() {
            &ZERO
        } else {
            &self.jets[i as usize]
        }
    }

    /// Jets for `m = -m_edge ..= m_edge`.
    pub fn jets(&self) -> &[MutualJet] {
        &self.jets
    }

    /// The profile of the mirror image under `y -> -y` ([`mirror_images`]): with `P` the
    /// reflection of the pose coordinates ([`Y_PARITY`]) the image's flux is `Ψ(P q)`, so its
    /// jets are these with `∂_a` signed `σ_a` and `∂_a ∂_b` signed `σ_a σ_b` (exact: only
    /// signs change). The two-row vehicle's right row is the left one's image: one profile
    /// computed instead of two.
    pub fn mirrored(&self) -> FluxProfile {
        let sign = |a: usize| if Y_PARITY[a] { -1.0 } else { 1.0 };
        let jets = self
            .jets
            .iter()
            .map(|j| MutualJet {
                value: j.value,
                grad: std::array::from_fn(|a| sign(a) * j.grad[a]),
                hess: std::array::from_fn(|a| {
                    std::array::from_fn(|b| sign(a) * sign(b) * j.hess[a][b])
                }),
            })
            .collect();
        FluxProfile { jets, ..*self }
    }
}

/// Parity under the reflection `y -> -y` of each pose coordinate: `y`, roll and yaw change
/// sign (`P R(θx, θy, θz) P = R(-θx, θy, -θz)` for `P = diag(1, -1, 1)`).
const Y_PARITY: [bool; 6] = [false, true, false, true, false, true];

/// `b`'s coil 0 and magnets are `a`'s reflected in `y -> -y` (every magnet matched to one of
/// the same size and magnetomotive force at the mirrored centre, exactly): `b`'s flux profile
/// is then `a`'s [`FluxProfile::mirrored`] (the rows of a vehicle symmetric about `y = 0`).
pub fn mirror_images(a: &Maglev, b: &Maglev) -> bool {
    let image = |l: &RectLoop| {
        let mut m = *l;
        m.center.y = -m.center.y;
        m
    };
    let (ma, mb) = (&a.vehicle.magnets, &b.vehicle.magnets);
    if image(&a.guideway.coil) != b.guideway.coil || ma.len() != mb.len() {
        return false;
    }
    let mut used = vec![false; mb.len()];
    ma.iter().all(|m| {
        let want = image(&m.body_loop);
        let hit =
            (0..mb.len()).find(|&i| !used[i] && mb[i].body_loop == want && mb[i].mmf == m.mmf);
        hit.map(|i| used[i] = true).is_some()
    })
}

/// One magnet of the shared evaluation: `x_s = n step + c`, `|c| <= step / 2`.
#[derive(Clone, Copy, Debug)]
struct Placed {
    mmf: f64,
    n: i64,
    c: f64,
    /// Centre `x_s` (body frame, m): the lever arm of rotations about the body origin.
    x: f64,
}

/// Magnets that are one loop shifted along x: the loop centred at `x = 0` (body frame) and
/// the placed copies.
struct Group {
    centred: RectLoop,
    placed: Vec<Placed>,
}

/// The magnets in groups of one loop (same size, `y` and `z`) placed on the grid, when the
/// shared evaluation applies (see module docs): coil 0 centred at `x = 0`, and for rotational
/// dofs no magnet in the coil plane (the closed-form attitude jets need a height `h != 0`).
fn shared_magnets(model: &Maglev, step: f64, gap: f64, dofs: &[Dof]) -> Option<Vec<Group>> {
    let magnets = &model.vehicle.magnets;
    let coil = &model.guideway.coil;
    if magnets.is_empty() || coil.center.x != 0.0 {
        return None;
    }
    let rotations = dofs.iter().any(|d| d.is_rotation());
    let mut groups: Vec<Group> = Vec::new();
    for m in magnets {
        let a = &m.body_loop;
        if rotations && a.center.z + gap == coil.center.z {
            return None;
        }
        let n = (a.center.x / step).round();
        let mut c = a.center.x - n * step;
        if c.abs() <= 1e-12 * step.max(a.center.x.abs()) {
            c = 0.0;
        }
        let placed = Placed {
            mmf: m.mmf,
            n: n as i64,
            c,
            x: a.center.x,
        };
        let centred = a.shifted_x(-a.center.x);
        match groups.iter_mut().find(|g| g.centred == centred) {
            Some(g) => g.placed.push(placed),
            None => groups.push(Group {
                centred,
                placed: vec![placed],
            }),
        }
    }
    Some(groups)
}

/// A loop-pair jet that the tables hold and interpolate.
trait TableJet: Copy + Default {
    /// `self += w other`.
    fn axpy(&mut self, w: f64, other: &Self);
}

impl TableJet for TranslationJet {
    fn axpy(&mut self, w: f64, o: &Self) {
        self.value += w * o.value;
        for a in 0..3 {
            self.grad[a] += w * o.grad[a];
            for b in 0..3 {
                self.hess[a][b] += w * o.hess[a][b];
            }
        }
    }
}

/// A six-dof jet (the closed-form attitude jets); `Default` is the zero jet.
#[derive(Clone, Copy, Debug)]
struct FullJet(MutualJet);

impl Default for FullJet {
    fn default() -> Self {
        FullJet(ZERO)
    }
}

impl TableJet for FullJet {
    fn axpy(&mut self, w: f64, o: &Self) {
        self.0.value += w * o.0.value;
        for a in 0..6 {
            self.0.grad[a] += w * o.0.grad[a];
            for b in 0..6 {
                self.0.hess[a][b] += w * o.0.hess[a][b];
            }
        }
    }
}

/// A table of loop-pair jets of a centred magnet at `u step + c`, `u = lo ..= lo + len - 1`
/// (for `c = 0` only `u >= 0`, the rest by reflection).
struct OffsetTable<J> {
    c: f64,
    lo: i64,
    jets: Vec<J>,
}

impl<J> OffsetTable<J> {
    fn at(&self, u: i64) -> &J {
        &self.jets[(u - self.lo) as usize]
    }
}

/// Parity under the reflection `x -> -x` of each pose coordinate: `x`, pitch and yaw change
/// sign (the rotation `P R(θx, θy, θz) P` is `R(θx, -θy, -θz)` for `P = diag(-1, 1, 1)`).
const X_PARITY: [bool; 6] = [true, false, false, false, true, true];

/// Shared evaluation for one group of magnets: loop-pair jets of the centred magnet on the grid
/// shifted by each distinct fractional offset `|c|` (a magnet at `-c` uses the `+c` table
/// reflected, `M(-ξ) = ±M(ξ)`), summed over the group's magnets into `out`. Magnets on the
/// grid (`c = 0`) need only `u >= 0`. Each table holds only the offsets its magnets read.
///
/// Rotational dofs: the tables hold the closed-form six-dof jets of the centred loop
/// (`inductance::attitude`); a magnet at `x_s` is the centred loop moved by
/// `τ = t + x_s R(θ) e_x`, so its jet is `Tᵀ H T + g_t · ∂²τ` with `T = ∂(τ, θ)/∂(t, θ)`:
/// `∂/∂θy += -x_s ∂/∂z`, `∂/∂θz += x_s ∂/∂y` (both as row and column operations on the
/// Hessian), and `∂²τ/∂θy² = ∂²τ/∂θz² = -x_s e_x` (the other second derivatives of
/// `R e_x` vanish at 0). `None` if a closed-form jet is unavailable.
#[allow(clippy::too_many_arguments)] // one group: geometry, grid, range and output
fn shared_jets(
    model: &Maglev,
    gap: f64,
    step: f64,
    m_edge: usize,
    group: &Group,
    dofs: &[Dof],
    order: JetOrder,
    out: &mut [MutualJet],
) -> Option<()> {
    let derivs = order != JetOrder::Value && !dofs.is_empty();
    let hessian = derivs && order == JetOrder::Hessian;
    let rotations = derivs && dofs.iter().any(|d| d.is_rotation());
    let m_edge = m_edge as i64;
    let (keys, uses) = table_keys(&group.placed, step);
    let ranges = table_ranges(&keys, &group.placed, &uses, m_edge);
    let mut idx: Vec<usize> = dofs.iter().map(|d| d.index()).collect();
    idx.sort_unstable();
    idx.dedup();
    let scatter = Scatter {
        idx,
        derivs,
        hessian,
    };
    let plan = TablePlan {
        model,
        gap,
        step,
        m_edge,
        group,
        keys: &keys,
        uses: &uses,
        ranges: &ranges,
        scatter: &scatter,
    };
    if rotations {
        plan.attitude_sums(out)
    } else {
        plan.translation_sums(out);
        Some(())
    }
}

/// Distinct `|c|` of the group's magnets (equal to 1e-12 step), one table each, and which
/// table each magnet reads and whether reflected (`c < 0`: `u step - |c|` is
/// `-(-u step + |c|)`).
fn table_keys(placed: &[Placed], step: f64) -> (Vec<f64>, Vec<(usize, bool)>) {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * step;
    let mut keys: Vec<f64> = Vec::new();
    for p in placed {
        if !keys.iter().any(|&k| same(k, p.c.abs())) {
            keys.push(p.c.abs());
        }
    }
    let uses = placed
        .iter()
        .map(|p| {
            let t = keys.iter().position(|&k| same(k, p.c.abs())).unwrap_or(0);
            (t, p.c < 0.0 && keys[t] != 0.0)
        })
        .collect();
    (keys, uses)
}

/// The table index range `u` each table is read over for `m = -m_edge ..= m_edge`.
fn table_ranges(
    keys: &[f64],
    placed: &[Placed],
    uses: &[(usize, bool)],
    m_edge: i64,
) -> Vec<(i64, i64)> {
    keys.iter()
        .enumerate()
        .map(|(t, &key)| {
            let (mut lo, mut hi) = (i64::MAX, i64::MIN);
            for (p, &(pt, negative)) in placed.iter().zip(uses) {
                if pt != t {
                    continue;
                }
                let (a, b) = (p.n - m_edge, p.n + m_edge);
                let (a, b) = if key == 0.0 {
                    // |u| over [a, b].
                    let near = if a <= 0 && b >= 0 {
                        0
                    } else {
                        a.abs().min(b.abs())
                    };
                    (near, a.abs().max(b.abs()))
                } else if negative {
                    (-b, -a)
                } else {
                    (a, b)
                };
                lo = lo.min(a);
                hi = hi.max(b);
            }
            (lo, hi)
        })
        .collect()
}

/// How a table jet enters a magnet's sum: the pose coordinates kept (`idx`), and whether
/// gradients and Hessians are wanted.
struct Scatter {
    idx: Vec<usize>,
    derivs: bool,
    hessian: bool,
}

impl Scatter {
    /// Add the jet `j` of magnet `p`, reflected if `flip`, to `total`.
    fn add(&self, total: &mut MutualJet, j: &MutualJet, p: &Placed, flip: bool) {
        let mmf = p.mmf;
        let sign = |a: usize| if flip && X_PARITY[a] { -1.0 } else { 1.0 };
        total.value += mmf * j.value;
        if !self.derivs {
            return;
        }
        for &a in &self.idx {
            let sa = sign(a) * mmf;
            total.grad[a] += sa * j.grad[a];
            if self.hessian {
                for &b in &self.idx {
                    total.hess[a][b] += sign(b) * sa * j.hess[a][b];
                }
            }
        }
    }
}

/// One group's tables: the grid, the keys, which table each magnet reads and the ranges.
struct TablePlan<'a> {
    model: &'a Maglev,
    gap: f64,
    step: f64,
    m_edge: i64,
    group: &'a Group,
    keys: &'a [f64],
    uses: &'a [(usize, bool)],
    ranges: &'a [(i64, i64)],
    scatter: &'a Scatter,
}

impl TablePlan<'_> {
    /// Translations only: the fast-path translation jets of the centred loop.
    fn translation_sums(&self, out: &mut [MutualJet]) {
        let (centred, coil) = (&self.group.centred, &self.model.guideway.coil);
        let far = FarGeometry::new(centred, coil);
        let (step, gap, derivs) = (self.step, self.gap, self.scatter.derivs);
        let tables: Vec<OffsetTable<TranslationJet>> = self
            .keys
            .iter()
            .zip(self.ranges)
            .map(|(&key, &(lo, hi))| {
                let exact = |u: i64| {
                    translation_jet(centred, coil, [u as f64 * step + key, 0.0, gap], derivs)
                };
                let jets = table_jets(exact, &far, step, key, lo, hi);
                OffsetTable { c: key, lo, jets }
            })
            .collect();
        for (total, m) in out.iter_mut().zip(-self.m_edge..=self.m_edge) {
            for (p, &(t, negative)) in self.group.placed.iter().zip(self.uses) {
                let (tj, flip) = read(&tables[t], m + p.n, negative);
                let j = MutualJet {
                    value: tj.value,
                    grad: [tj.grad[0], tj.grad[1], tj.grad[2], 0.0, 0.0, 0.0],
                    hess: std::array::from_fn(|a| {
                        std::array::from_fn(|b| if a < 3 && b < 3 { tj.hess[a][b] } else { 0.0 })
                    }),
                };
                self.scatter.add(total, &j, p, flip);
            }
        }
    }

    /// Rotations: the closed-form six-dof jets of the centred loop, reflected and moved to
    /// each magnet's lever arm. `None` if a closed-form jet is unavailable.
    fn attitude_sums(&self, out: &mut [MutualJet]) -> Option<()> {
        let (centred, coil) = (&self.group.centred, &self.model.guideway.coil);
        let far = FarGeometry::new(centred, coil);
        let (step, gap, hessian) = (self.step, self.gap, self.scatter.hessian);
        let mut tables: Vec<OffsetTable<FullJet>> = Vec::with_capacity(self.keys.len());
        for (&key, &(lo, hi)) in self.keys.iter().zip(self.ranges) {
            let exact = |u: i64| {
                attitude_jet(centred, coil, [u as f64 * step + key, 0.0, gap], hessian)
                    .map(FullJet)
                    .unwrap_or_else(|| {
                        FullJet(MutualJet {
                            value: f64::NAN,
                            ..ZERO
                        })
                    })
            };
            let jets = table_jets(exact, &far, step, key, lo, hi);
            if jets.iter().any(|j| j.0.value.is_nan()) {
                return None;
            }
            tables.push(OffsetTable { c: key, lo, jets });
        }
        for (total, m) in out.iter_mut().zip(-self.m_edge..=self.m_edge) {
            for (p, &(t, negative)) in self.group.placed.iter().zip(self.uses) {
                let (fj, flip) = read(&tables[t], m + p.n, negative);
                let mut j = fj.0;
                if flip {
                    reflect(&mut j);
                }
                lever(&mut j, p.x);
                self.scatter.add(total, &j, p, false);
            }
        }
        Some(())
    }
}

/// The jet of the centred loop at the mirrored offset, reflected (`x -> -x`, [`X_PARITY`]).
#[allow(clippy::needless_range_loop)] // index arithmetic over matrix blocks
fn reflect(j: &mut MutualJet) {
    for a in 0..6 {
        if X_PARITY[a] {
            j.grad[a] = -j.grad[a];
        }
        for b in 0..6 {
            if X_PARITY[a] != X_PARITY[b] {
                j.hess[a][b] = -j.hess[a][b];
            }
        }
    }
}

/// The table entry for the jet at `u step + c` of a magnet, and whether it is reflected: from
/// the table at `u` (c >= 0), or reflected from the table at `-u` (c < 0); for c = 0 the table
/// holds `u >= 0` and negative `u` are reflected.
fn read<J>(table: &OffsetTable<J>, u: i64, negative: bool) -> (&J, bool) {
    if table.c == 0.0 {
        (table.at(u.abs()), u < 0)
    } else if negative {
        (table.at(-u), true)
    } else {
        (table.at(u), false)
    }
}

/// The jet of the centred loop at `τ` turned into that of the magnet at `x_s` (see
/// [`shared_jets`]): rotations about the body origin, `x_s` ahead of the loop's centre.
#[allow(clippy::needless_range_loop)] // index arithmetic over matrix blocks
fn lever(j: &mut MutualJet, xs: f64) {
    if xs == 0.0 {
        return;
    }
    let (y, z, pitch, yaw) = (1, 2, 4, 5);
    let g = j.grad;
    j.grad[pitch] -= xs * g[z];
    j.grad[yaw] += xs * g[y];
    // H T (columns), then Tᵀ (H T) (rows).
    for i in 0..6 {
        let (hz, hy) = (j.hess[i][z], j.hess[i][y]);
        j.hess[i][pitch] -= xs * hz;
        j.hess[i][yaw] += xs * hy;
    }
    let (rz, ry) = (j.hess[z], j.hess[y]);
    for b in 0..6 {
        j.hess[pitch][b] -= xs * rz[b];
        j.hess[yaw][b] += xs * ry[b];
    }
    j.hess[pitch][pitch] -= xs * g[0];
    j.hess[yaw][yaw] -= xs * g[0];
}

/// Interpolation nodes per far-field point (Lagrange, equispaced).
const FAR_NODES: usize = 10;
/// Largest node spacing of the far-field interpolation (m).
const FAR_SPACING: f64 = 0.04;
/// Smallest distance (m) from every node of a far-field stencil to the singularities of the
/// loop-pair jet in the complex offset plane (see [`table_jets`]).
const FAR_CLEARANCE: f64 = 1.5;
/// Coarser node grids of the far field: level `l <= FAR_LEVELS` spaces its nodes `2^l q` grid
/// steps apart and serves the stencils that keep `2^l` [`FAR_CLEARANCE`] from the
/// singularities, so that every stencil has at most level 0's ratio of node spacing to
/// clearance, the ratio of the error estimate (see [`table_jets`]). Before, every stencil had
/// level 0's spacing: at 32 samples per period and a 13 m influence edge (the two-row vehicle)
/// a row's own table held 447 exact jets of 742 and the other row's 380; now 282 and 208.
const FAR_LEVELS: u32 = 4;

/// Where the loop-pair jet of a centred magnet and a coil is singular in the complex offset
/// plane: at real parts within `corner` of 0 (the corner offsets `±(l_m ± l_c)/2`) and
/// imaginary parts at least `lateral` (the lateral clearance between the loops' y ranges; the
/// gap is ignored, as a margin).
struct FarGeometry {
    corner: f64,
    lateral: f64,
}

impl FarGeometry {
    fn new(body: &RectLoop, coil: &RectLoop) -> FarGeometry {
        let dy = (body.center.y - coil.center.y).abs() - 0.5 * (body.width_y + coil.width_y);
        FarGeometry {
            corner: 0.5 * (body.length_x + coil.length_x),
            lateral: dy.max(0.0),
        }
    }

    /// Smallest distance from the real offsets `[a, b]` to the singularities.
    fn distance(&self, a: f64, b: f64) -> f64 {
        let dx = (a - self.corner).max(-self.corner - b).max(0.0);
        dx.hypot(self.lateral)
    }
}

/// Loop-pair jets `exact(u)` of a centred magnet at `ξ_u = u step + c`, `u = lo ..= hi`, with
/// the far field interpolated.
///
/// Far from the loops the jet is a smooth function of `ξ`: its singularities (the branch points
/// of Grover's terms, where the complex distance of two conductor points vanishes) lie at
/// `Re ξ` within the corner offsets `±(l_m ± l_c)/2` and `|Im ξ| >= sqrt(dy² + gap²)`, `dy` the
/// lateral clearance of the loops (0 for a magnet over its coil row, ~1.5 m for the other row).
/// Where a whole stencil of [`FAR_NODES`] nodes on the coarser grid `q step` (`q = ⌊FAR_SPACING /
/// step⌋ >= 2`; nodes at the multiples of `q`) keeps [`FAR_CLEARANCE`] from every singularity,
/// the jet is interpolated from the nodes; elsewhere, and at the nodes, it is exact. Farther
/// out the nodes are `2^l q` apart where the stencil keeps `2^l` times that clearance
/// ([`FAR_LEVELS`]): the same ratio `H / ρ` below. The
/// equispaced Lagrange error is about `max |f| ∏|t - t_i| / ρ^n`, `max |f|` over a complex
/// neighbourhood of radius `ρ` (the clearance) about the stencil: `872 (H / ρ)^10 ≈ 1.6e-13`
/// times that maximum with `H = q step <= 0.04 m` and `ρ >= 1.5 m` (a guide, not a bound: the
/// neighbourhood reaches near the branch points, where Hessian entries grow). Measured: at most
/// 2e-13 of each entry's peak; tested to 1e-12 against the exact table
/// (`tests::far_field_interpolation_equals_exact_jets`, with the rotational entries and the
/// other row in `tests::rotational_far_field_equals_exact_jets`). The two-row vehicle's Hill
/// tables (32 samples per period, 13 m influence edge) compute 38 % of a row's own jets and
/// 28 % of the other row's ([`FAR_LEVELS`]).
fn table_jets<J: TableJet>(
    exact: impl Fn(i64) -> J,
    far: &FarGeometry,
    step: f64,
    c: f64,
    lo: i64,
    hi: i64,
) -> Vec<J> {
    let q = (FAR_SPACING / step).floor() as i64;
    if q < 2 || lo > hi {
        return (lo..=hi).map(exact).collect();
    }
    // Stencil of a point in (base, base + 1) on level l's grid Q = 2^l q: nodes
    // (base + i - below) Q, i < FAR_NODES.
    let below = (FAR_NODES / 2 - 1) as i64;
    let above = FAR_NODES as i64 - 1 - below;
    // Lagrange weights at t = r / Q between the nodes t_i = i - below (equal for every base).
    let weights: Vec<Vec<[f64; FAR_NODES]>> = (0..=FAR_LEVELS)
        .map(|l| {
            let big_q = q << l;
            (1..big_q)
                .map(|r| lagrange_weights(r as f64 / big_q as f64, -(below as f64)))
                .collect()
        })
        .collect();
    // Node jets, computed on demand: node index k holds u = (k_lo + k) q (every level's nodes
    // are level 0's).
    let reach = q << FAR_LEVELS;
    let k_lo = (lo - below * reach).div_euclid(q);
    let k_hi = (hi + above * reach).div_euclid(q);
    let mut nodes: Vec<Option<J>> = vec![None; (k_hi - k_lo + 1) as usize];
    let mut node = |u: i64| -> J {
        let slot = &mut nodes[(u / q - k_lo) as usize];
        *slot.get_or_insert_with(|| exact(u))
    };
    (lo..=hi)
        .map(|u| {
            // The coarsest level whose stencil keeps 2^l FAR_CLEARANCE from the singularities
            // (level 0's nodes are exact wherever it does not).
            let level = (0..=FAR_LEVELS).rev().find_map(|l| {
                let big_q = q << l;
                let base = u.div_euclid(big_q);
                let (first, last) = ((base - below) * big_q, (base + above) * big_q);
                let (a, b) = (first as f64 * step + c, last as f64 * step + c);
                (far.distance(a, b) >= FAR_CLEARANCE * (1 << l) as f64).then_some((l, big_q, base))
            });
            let Some((l, big_q, base)) = level else {
                return if u.rem_euclid(q) == 0 {
                    node(u)
                } else {
                    exact(u)
                };
            };
            if u.rem_euclid(big_q) == 0 {
                return node(u);
            }
            let w = &weights[l as usize][(u.rem_euclid(big_q) - 1) as usize];
            let mut out = J::default();
            for (i, wi) in w.iter().enumerate() {
                out.axpy(*wi, &node((base - below + i as i64) * big_q));
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    /// The shared evaluation equals the per-offset sum over the magnets ([`Maglev::flux_at_offset`])
    /// to round-off (1e-12 of the largest entry of each kind) for magnets on the grid (pole
    /// pitch 1.8 m), off the grid (1.75 m, 1.913 m) and an odd count (3 magnets: one at c = 0).
    #[test]
    fn shared_jets_equal_the_per_magnet_sum() {
        for (pitch, count) in [(1.8, 2), (1.75, 2), (1.913, 2), (1.75, 3)] {
            let mut case = Case::default_case();
            case.magnets.pole_pitch_m = pitch;
            case.magnets.count = count;
            let model = Maglev::from_case(&case);
            let dofs = [Dof::X, Dof::Y, Dof::Z];
            let step = model.guideway.pitch / 64.0;
            let gap = 0.15;
            let x_edge = 3.0;
            assert!(shared_magnets(&model, step, 0.15, &dofs).is_some());
            let profile =
                FluxProfile::with_edge(&model, gap, step, x_edge, &dofs, JetOrder::Hessian);
            let direct: Vec<MutualJet> = (-(profile.m_edge as i64)..=profile.m_edge as i64)
                .map(|m| model.flux_at_offset(m as f64 * step, gap, &dofs, JetOrder::Hessian))
                .collect();
            let max = |f: &dyn Fn(&MutualJet) -> f64| {
                direct.iter().map(f).fold(0.0_f64, |a, b| a.max(b.abs()))
            };
            let (vmax, gmax, hmax) = (
                max(&|j| j.value),
                max(&|j| j.grad.iter().fold(0.0, |a: f64, b| a.max(b.abs()))),
                max(&|j| {
                    j.hess
                        .iter()
                        .flatten()
                        .fold(0.0, |a: f64, b| a.max(b.abs()))
                }),
            );
            for (s, d) in profile.jets().iter().zip(&direct) {
                assert!((s.value - d.value).abs() <= 1e-12 * vmax, "{pitch} {count}");
                for a in 0..3 {
                    assert!(
                        (s.grad[a] - d.grad[a]).abs() <= 1e-12 * gmax,
                        "{pitch} {count}"
                    );
                    for b in 0..3 {
                        assert!(
                            (s.hess[a][b] - d.hess[a][b]).abs() <= 1e-12 * hmax,
                            "{pitch} {count}"
                        );
                    }
                }
            }
        }
    }

    /// The far-field interpolation of a loop-pair table equals the exact jets to 1e-12 of the
    /// largest entry of each kind (value, gradient, Hessian) over the whole influence range,
    /// at gaps from 0.05 to 0.5 m, grids of 32 to 256 samples per period and fractional
    /// offsets on and off the grid, for the 0.5 m and the 0.4 m coils; and it is used (some
    /// entries differ from the exact ones).
    #[test]
    fn far_field_interpolation_equals_exact_jets() {
        // The report's 0.5 m coils, and its 0.4 m coils (0.5 m pitch) under the same magnets.
        let coil_04 = Case::from_toml_str(crate::case::COIL_04_CASE_TOML, "c04").expect("case");
        for model in [
            Maglev::from_case(&Case::default_case()),
            Maglev::from_case(&coil_04),
        ] {
            far_field_matches(&model);
        }
    }

    fn far_field_matches(model: &Maglev) {
        let body = model.vehicle.magnets[0].body_loop;
        let body = body.shifted_x(-body.center.x);
        let coil = &model.guideway.coil;
        for s_per in [32, 64, 256] {
            let step = model.guideway.pitch / s_per as f64;
            for gap in [0.05, 0.15, 0.3, 0.5] {
                let reach = (model.influence_half_length(gap) / step).ceil() as i64 + 200;
                for c in [0.0, 0.3 * step, -0.45 * step] {
                    let exact = |u: i64| {
                        translation_jet(&body, coil, [u as f64 * step + c, 0.0, gap], true)
                    };
                    let far = FarGeometry::new(&body, coil);
                    let table = table_jets(exact, &far, step, c, -reach, reach);
                    let exact: Vec<TranslationJet> = (-reach..=reach)
                        .map(|u| {
                            translation_jet(&body, coil, [u as f64 * step + c, 0.0, gap], true)
                        })
                        .collect();
                    let max = |f: &dyn Fn(&TranslationJet) -> f64| {
                        exact.iter().map(f).fold(0.0_f64, |a, b| a.max(b.abs()))
                    };
                    let vmax = max(&|j| j.value);
                    let gmax = max(&|j| j.grad.iter().fold(0.0, |a: f64, b| a.max(b.abs())));
                    let hmax = max(&|j| {
                        j.hess
                            .iter()
                            .flatten()
                            .fold(0.0, |a: f64, b| a.max(b.abs()))
                    });
                    let mut interpolated = 0;
                    for (k, (t, e)) in table.iter().zip(&exact).enumerate() {
                        let at = format!("S {s_per}, gap {gap}, c {c:e}, u {}", k as i64 - reach);
                        interpolated += usize::from(t.value != e.value);
                        assert!((t.value - e.value).abs() <= 1e-12 * vmax, "{at}: value");
                        for a in 0..3 {
                            assert!((t.grad[a] - e.grad[a]).abs() <= 1e-12 * gmax, "{at}: grad");
                            for b in 0..3 {
                                assert!(
                                    (t.hess[a][b] - e.hess[a][b]).abs() <= 1e-12 * hmax,
                                    "{at}: hess"
                                );
                            }
                        }
                    }
                    assert!(
                        interpolated > table.len() / 4,
                        "S {s_per}, gap {gap}: {interpolated}"
                    );
                }
            }
        }
    }

    /// Largest magnitude of each of the 43 entries (value, gradient, Hessian) over `jets`.
    fn entry_peaks(jets: &[MutualJet]) -> Vec<f64> {
        let mut peak = vec![0.0_f64; 43];
        for j in jets {
            let e = std::iter::once(j.value)
                .chain(j.grad)
                .chain(j.hess.into_iter().flatten());
            for (p, v) in peak.iter_mut().zip(e) {
                *p = p.max(v.abs());
            }
        }
        peak
    }

    /// Entries of `a` and `b` agree to `tol` of each entry's scale: its peak in `peaks`, at
    /// least `floor` of the largest peak of its kind (entries that vanish by symmetry are
    /// round-off in both).
    fn assert_close(a: &MutualJet, b: &MutualJet, peaks: &[f64], tol: f64, floor: f64, at: &str) {
        let kind = |k: usize| match k {
            0 => 0..1,
            1..=6 => 1..7,
            _ => 7..43,
        };
        let ea: Vec<f64> = std::iter::once(a.value)
            .chain(a.grad)
            .chain(a.hess.into_iter().flatten())
            .collect();
        let eb: Vec<f64> = std::iter::once(b.value)
            .chain(b.grad)
            .chain(b.hess.into_iter().flatten())
            .collect();
        for k in 0..43 {
            let kind_peak = peaks[kind(k)].iter().fold(0.0_f64, |m, v| m.max(*v));
            let scale = peaks[k].max(floor * kind_peak);
            let err = (ea[k] - eb[k]).abs();
            assert!(
                err <= tol * scale,
                "{at}: entry {k}: {} vs {} ({:e} of {scale:e})",
                ea[k],
                eb[k],
                err / scale
            );
        }
    }

    /// Rotational dofs: the shared tables (closed-form attitude jets of the centred loop,
    /// reflected and moved to each magnet's lever arm, far field interpolated) equal the
    /// per-magnet sum of [`Maglev::flux_at_offset`] (the same closed form, no sharing) to
    /// 1e-12 of each entry's scale over the whole range, and the per-magnet sum of the
    /// dual-number kernel (module `inductance::jet`) at every 40th offset to 1e-12: the
    /// report case (one row, magnets of both polarities), the two-row vehicle (both row
    /// models: magnets over the row and in the other row), off-grid pole pitch, three magnets.
    #[test]
    fn rotational_shared_jets_equal_the_per_magnet_sums() {
        use crate::inductance::dual_jet_for_tests;
        let two_row = Case::from_toml_str(
            &std::fs::read_to_string("cases/two-row-vehicle.toml").expect("case file"),
            "two-row",
        )
        .expect("case");
        let mut cases = vec![
            (Case::default_case(), "report"),
            (two_row.clone(), "two-row"),
        ];
        let mut off = Case::default_case();
        off.magnets.pole_pitch_m = 1.75;
        off.magnets.count = 3;
        cases.push((off, "1.75 m x 3"));
        for (case, name) in cases {
            let model = Maglev::from_case(&case);
            let step = model.guideway.pitch / 256.0;
            for row in model.rows() {
                for gap in [0.1, 0.19] {
                    let x_edge = 4.0;
                    let dofs = Dof::ALL;
                    let groups = shared_magnets(&row, step, gap, &dofs).expect("shared");
                    assert!(!groups.is_empty());
                    // The closed form applies at every offset (no silent per-magnet fallback).
                    let m_edge = (x_edge / step) as usize;
                    let mut sink = vec![ZERO; 2 * m_edge + 1];
                    for g in &groups {
                        let got = shared_jets(
                            &row,
                            gap,
                            step,
                            m_edge,
                            g,
                            &dofs,
                            JetOrder::Hessian,
                            &mut sink,
                        );
                        assert!(got.is_some(), "{name}: shared tables refused");
                    }
                    let profile =
                        FluxProfile::with_edge(&row, gap, step, x_edge, &dofs, JetOrder::Hessian);
                    let ms: Vec<i64> = (-(profile.m_edge as i64)..=profile.m_edge as i64).collect();
                    let direct: Vec<MutualJet> = ms
                        .iter()
                        .map(|&m| {
                            row.flux_at_offset(m as f64 * step, gap, &dofs, JetOrder::Hessian)
                        })
                        .collect();
                    let peaks = entry_peaks(&direct);
                    for ((s, d), m) in profile.jets().iter().zip(&direct).zip(&ms) {
                        let at = format!(
                            "{name}, row y {}, gap {gap}, m {m}",
                            row.guideway.coil.center.y
                        );
                        assert_close(s, d, &peaks, 1e-12, 1e-3, &at);
                        if m % 40 == 0 {
                            let pose = crate::geometry::Pose::at(*m as f64 * step, gap);
                            let mut dual = ZERO;
                            for mag in &row.vehicle.magnets {
                                let j =
                                    dual_jet_for_tests(&mag.body_loop, &row.guideway.coil, &pose);
                                dual.value += mag.mmf * j.value;
                                for a in 0..6 {
                                    dual.grad[a] += mag.mmf * j.grad[a];
                                    for b in 0..6 {
                                        dual.hess[a][b] += mag.mmf * j.hess[a][b];
                                    }
                                }
                            }
                            assert_close(s, &dual, &peaks, 1e-12, 1e-3, &format!("{at} (dual)"));
                        }
                    }
                }
            }
        }
    }

    /// The two-row vehicle's rows are mirror images: the right row's profile computed directly
    /// equals the left row's mirrored to 1e-12 of each entry's scale (round-off of the two
    /// computations), and the image test refuses a right row moved to `y = 1.2 m`.
    #[test]
    fn mirrored_profile_equals_the_image_rows_profile() {
        let mut case = Case::from_toml_str(
            &std::fs::read_to_string("cases/two-row-vehicle.toml").expect("case file"),
            "two-row",
        )
        .expect("case");
        let model = Maglev::from_case(&case);
        let rows = model.rows();
        assert!(mirror_images(&rows[0], &rows[1]));
        assert!(!mirror_images(&rows[0], &rows[0]));
        let step = model.guideway.pitch / 32.0;
        for gap in [0.1, 0.19] {
            let x_edge = model.influence_half_length(gap);
            let profile = |row: &Maglev| {
                FluxProfile::with_edge(row, gap, step, x_edge, &Dof::ALL, JetOrder::Hessian)
            };
            let (left, right) = (profile(&rows[0]), profile(&rows[1]));
            let image = left.mirrored();
            let peaks = entry_peaks(right.jets());
            for (k, (a, b)) in image.jets().iter().zip(right.jets()).enumerate() {
                assert_close(a, b, &peaks, 1e-12, 1e-3, &format!("gap {gap}, k {k}"));
            }
        }
        case.guideway.rows_y_m = vec![-1.0, 1.2];
        case.magnets.rows_y_m = vec![-1.0, 1.2];
        let moved = Maglev::from_case(&case).rows();
        assert!(!mirror_images(&moved[0], &moved[1]));
    }

    /// The far-field interpolation of six-dof tables equals the exact closed-form jets to
    /// 1e-12 of each entry's peak, for the magnet over its own coil row and over the other row
    /// (lateral clearance 1.5 m: interpolated everywhere between the nodes). The other row's
    /// jets enter a coil's flux only beside the row's own, ~100x larger: its errors are measured
    /// against the peaks of the own row's table (its closed-form jets carry round-off of ~6e-13
    /// of their own peak, which the interpolation, if anything, smooths).
    #[test]
    fn rotational_far_field_equals_exact_jets() {
        let body = RectLoop::new(nalgebra::Point3::new(0.0, -1.0, 0.0), 1.5, 0.5);
        let mut own_peaks: Vec<Vec<f64>> = Vec::new();
        for coil_y in [-1.0, 1.0] {
            let coil = RectLoop::new(nalgebra::Point3::new(0.0, coil_y, 0.0), 0.5, 0.5);
            let step = 0.6 / 256.0;
            for gap in [0.1, 0.3] {
                let reach = (10.0 / step) as i64;
                for c in [0.0, 0.3 * step] {
                    let exact = |u: i64| {
                        FullJet(
                            attitude_jet(&body, &coil, [u as f64 * step + c, 0.0, gap], true)
                                .unwrap(),
                        )
                    };
                    let far = FarGeometry::new(&body, &coil);
                    let table = table_jets(exact, &far, step, c, -reach, reach);
                    let want: Vec<MutualJet> = (-reach..=reach).map(|u| exact(u).0).collect();
                    if coil_y == -1.0 {
                        own_peaks.push(entry_peaks(&want));
                    }
                    let slot = (gap == 0.3) as usize * 2 + (c != 0.0) as usize;
                    let peaks = own_peaks[slot].clone();
                    let mut interpolated = 0;
                    for (k, (t, e)) in table.iter().zip(&want).enumerate() {
                        interpolated += usize::from(t.0.value != e.value);
                        let at = format!(
                            "coil y {coil_y}, gap {gap}, c {c:e}, u {}",
                            k as i64 - reach
                        );
                        assert_close(&t.0, e, &peaks, 1e-12, 1e-3, &at);
                    }
                    assert!(interpolated > table.len() / 4, "{interpolated}");
                }
            }
        }
    }
}
