//! The flux profile of coil 0 on a uniform grid of vehicle offsets, shared by the spectral
//! steady state, the equilibrium search, the Hill route and the Floquet route.
//!
//! The flux jet `Ψ_0(ξ, gap)` (value, pose gradient and Hessian) depends on the offset `ξ`
//! (vehicle centre minus coil centre) and on the gap, not on the speed: with `S` samples per coil
//! period the ring grid of the spectral route has the offsets `ξ_m = m p / S` at every speed.
//! [`FluxProfile`] holds the jets at `ξ_m`, `|ξ_m| <= x_edge` (the influence half-length of
//! [`Maglev::influence_half_length`]; zero beyond, as everywhere in the crate).
//!
//! Cost: the jets are sums over the magnets of one loop-pair jet each. When every magnet is the
//! same loop shifted along x by a whole number of grid steps and only translations are
//! differentiated (the report's cases), the loop-pair jet of a magnet centred over the origin is
//! computed once per grid offset and reused by every magnet, and only for `ξ >= 0`: the pair is
//! symmetric under `x -> -x`, so `M(-ξ)` is `M(ξ)` with the sign `(-1)^(number of x
//! derivatives)`. For two magnets at 0.6 m coil pitch this is 3.7 times fewer loop-pair jets
//! than summing per magnet over the whole range; the values agree to round-off. Magnets off the
//! grid (`x_s = n step + c`, e.g. pole pitches that are not a multiple of the grid step) share
//! one table per distinct fractional offset `|c|` over both signs of `u`, a magnet at `-c`
//! reading the `+c` table reflected (two magnets at `±x_s`: one table, ~2x fewer jets than the
//! per-magnet sum). Other cases (rotational dofs, magnets at different `y` or `z`, such as two
//! rows) evaluate [`Maglev::flux_at_offset`] per offset.
//!
//! Far field: in the shared tables, offsets 1.5 m or more beyond the loops' corners are
//! interpolated (10-point Lagrange) from exact jets on a node grid at most 0.04 m apart
//! (`table_jets`; measured error ≤ 2e-13 of each entry's peak, tested to 1e-12).

use crate::geometry::{Dof, RectLoop};
use crate::inductance::{translation_jet, JetOrder, MutualJet, TranslationJet};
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
        let jets = match shared_magnets(model, step, dofs) {
            Some(placed) => shared_jets(model, gap, step, m_edge, &placed, dofs, order),
            None => (-(m_edge as i64)..=m_edge as i64)
                .map(|m| model.flux_at_offset(m as f64 * step, gap, dofs, order))
                .collect(),
        };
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
}

/// One magnet of the shared evaluation: `x_s = n step + c`, `|c| <= step / 2`.
#[derive(Clone, Copy, Debug)]
struct Placed {
    mmf: f64,
    n: i64,
    c: f64,
}

/// The magnets placed on the grid when the shared evaluation applies (see module docs): same
/// loop, same `y` and `z`, translations only.
fn shared_magnets(model: &Maglev, step: f64, dofs: &[Dof]) -> Option<Vec<Placed>> {
    let magnets = &model.vehicle.magnets;
    let first = magnets.first()?;
    if dofs.iter().any(|d| d.is_rotation()) || model.guideway.coil.center.x != 0.0 {
        return None;
    }
    let mut out = Vec::with_capacity(magnets.len());
    for m in magnets {
        let (a, b) = (&m.body_loop, &first.body_loop);
        if a.length_x != b.length_x
            || a.width_y != b.width_y
            || a.center.y != b.center.y
            || a.center.z != b.center.z
        {
            return None;
        }
        let n = (a.center.x / step).round();
        let mut c = a.center.x - n * step;
        if c.abs() <= 1e-12 * step.max(a.center.x.abs()) {
            c = 0.0;
        }
        out.push(Placed {
            mmf: m.mmf,
            n: n as i64,
            c,
        });
    }
    Some(out)
}

/// A table of loop-pair jets of a centred magnet at `u step + c`, `u = lo ..= lo + len - 1`
/// (for `c = 0` only `u >= 0`, the rest by reflection).
struct OffsetTable {
    c: f64,
    lo: i64,
    jets: Vec<TranslationJet>,
}

impl OffsetTable {
    fn at(&self, u: i64) -> &TranslationJet {
        &self.jets[(u - self.lo) as usize]
    }
}

/// Shared evaluation: loop-pair jets of a centred magnet on the grid shifted by each distinct
/// fractional offset `|c|` (a magnet at `-c` uses the `+c` table reflected, `M(-ξ) = ±M(ξ)`),
/// summed over the magnets. Magnets on the grid (`c = 0`) need only `u >= 0`. Each table holds
/// only the offsets its magnets read.
fn shared_jets(
    model: &Maglev,
    gap: f64,
    step: f64,
    m_edge: usize,
    placed: &[Placed],
    dofs: &[Dof],
    order: JetOrder,
) -> Vec<MutualJet> {
    let body = model.vehicle.magnets[0].body_loop;
    let centred = body.shifted_x(-body.center.x);
    let coil = &model.guideway.coil;
    let derivs = order != JetOrder::Value && !dofs.is_empty();
    let hessian = derivs && order == JetOrder::Hessian;
    let m_edge = m_edge as i64;
    // Distinct |c| (equal to 1e-12 step), one table each.
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * step;
    let mut keys: Vec<f64> = Vec::new();
    for p in placed {
        if !keys.iter().any(|&k| same(k, p.c.abs())) {
            keys.push(p.c.abs());
        }
    }
    // Which table each magnet reads and whether reflected (c < 0: `u step - |c|` is
    // `-(-u step + |c|)`); the table index range `u` it reads for `m = -m_edge ..= m_edge`.
    let uses: Vec<(usize, bool)> = placed
        .iter()
        .map(|p| {
            let t = keys.iter().position(|&k| same(k, p.c.abs())).unwrap_or(0);
            (t, p.c < 0.0 && keys[t] != 0.0)
        })
        .collect();
    let tables: Vec<OffsetTable> = keys
        .iter()
        .enumerate()
        .map(|(t, &key)| {
            let (mut lo, mut hi) = (i64::MAX, i64::MIN);
            for (p, &(pt, negative)) in placed.iter().zip(&uses) {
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
            let jets = table_jets(&centred, coil, gap, step, key, lo, hi, derivs);
            OffsetTable { c: key, lo, jets }
        })
        .collect();
    let x = Dof::X.index();
    let mut idx: Vec<usize> = dofs.iter().map(|d| d.index()).collect();
    idx.sort_unstable();
    idx.dedup();
    let mut out = vec![ZERO; (2 * m_edge + 1) as usize];
    for (total, m) in out.iter_mut().zip(-m_edge..=m_edge) {
        for (p, &(t, negative)) in placed.iter().zip(&uses) {
            let table = &tables[t];
            let u = m + p.n;
            // The jet at u step + c: from the table at u (c >= 0), or reflected from the table
            // at -u (c < 0); for c = 0 the table holds u >= 0 and negative u are reflected.
            let (j, flip) = if table.c == 0.0 {
                (table.at(u.abs()), u < 0)
            } else if negative {
                (table.at(-u), true)
            } else {
                (table.at(u), false)
            };
            // Reflection x -> -x: each x derivative changes sign.
            let flip = if flip { -1.0 } else { 1.0 };
            let mmf = p.mmf;
            total.value += mmf * j.value;
            if !derivs {
                continue;
            }
            for &a in &idx {
                let sa = if a == x { flip * mmf } else { mmf };
                total.grad[a] += sa * j.grad[a];
                if hessian {
                    for &b in &idx {
                        let sb = if b == x { flip * sa } else { sa };
                        total.hess[a][b] += sb * j.hess[a][b];
                    }
                }
            }
        }
    }
    out
}

/// Interpolation nodes per far-field point (Lagrange, equispaced).
const FAR_NODES: usize = 10;
/// Largest node spacing of the far-field interpolation (m).
const FAR_SPACING: f64 = 0.04;
/// Smallest distance (m) along x from every node of a far-field stencil to the outermost
/// conductor corner offset of the loop pair.
const FAR_CLEARANCE: f64 = 1.5;

/// Loop-pair jets of the centred magnet `body` against `coil` at `ξ_u = u step + c`,
/// `u = lo ..= hi`, at `gap`.
///
/// Far from the loops the jet is a smooth function of `ξ`: its singularities (the branch points
/// of Grover's terms) lie at `Re ξ` = the corner offsets `±(l_m ± l_c)/2`, `|Im ξ| >= gap`. Where
/// a whole stencil of [`FAR_NODES`] nodes on the coarser grid `q step` (`q = ⌊FAR_SPACING /
/// step⌋ >= 2`; nodes at the multiples of `q`) keeps [`FAR_CLEARANCE`] from every corner
/// offset, the jet is interpolated from the nodes; elsewhere, and at the nodes, it is exact. The
/// equispaced Lagrange error is about `max |f| ∏|t - t_i| / ρ^n`, `max |f|` over a complex
/// neighbourhood of radius `ρ` (the clearance) about the stencil: `872 (H / ρ)^10 ≈ 1.6e-13`
/// times that maximum with `H = q step <= 0.04 m` and `ρ >= 1.5 m` (a guide, not a bound: the
/// neighbourhood reaches near the branch points, where Hessian entries grow). Measured: at most
/// 2e-13 of each entry's peak; tested to 1e-12 against the exact table
/// (`tests::far_field_interpolation_equals_exact_jets`). At the case's 64 samples per period and
/// a 10 m influence edge this computes ~45 % of the jets.
#[allow(clippy::too_many_arguments)] // one table: geometry, grid and range
fn table_jets(
    body: &RectLoop,
    coil: &RectLoop,
    gap: f64,
    step: f64,
    c: f64,
    lo: i64,
    hi: i64,
    derivs: bool,
) -> Vec<TranslationJet> {
    let exact = |u: i64| translation_jet(body, coil, [u as f64 * step + c, 0.0, gap], derivs);
    let q = (FAR_SPACING / step).floor() as i64;
    if q < 2 || lo > hi {
        return (lo..=hi).map(exact).collect();
    }
    let corner = 0.5 * (body.length_x + coil.length_x);
    let far = |u: i64| (u as f64 * step + c).abs() >= corner + FAR_CLEARANCE;
    // Stencil of a point in (base, base + q): nodes base + q (i - below), i < FAR_NODES.
    let below = (FAR_NODES / 2 - 1) as i64;
    let above = FAR_NODES as i64 - 1 - below;
    // Lagrange weights at t = r / q between the nodes t_i = i - below (equal for every base).
    let weights: Vec<[f64; FAR_NODES]> = (1..q)
        .map(|r| lagrange_weights(r as f64 / q as f64, -(below as f64)))
        .collect();
    // Node jets, computed on demand: node index k holds u = (k_lo + k) q.
    let k_lo = lo.div_euclid(q) - below;
    let k_hi = hi.div_euclid(q) + above;
    let mut nodes: Vec<Option<TranslationJet>> = vec![None; (k_hi - k_lo + 1) as usize];
    let mut node = |k: i64| -> TranslationJet {
        let slot = &mut nodes[(k - k_lo) as usize];
        *slot.get_or_insert_with(|| exact(k * q))
    };
    (lo..=hi)
        .map(|u| {
            let (base, r) = (u.div_euclid(q), u.rem_euclid(q));
            if r == 0 {
                return node(base);
            }
            let (first, last) = ((base - below) * q, (base + above) * q);
            // The stencil lies on one side of the loops (both ends far, same sign).
            let one_side = (first as f64 * step + c).signum() == (last as f64 * step + c).signum();
            if !(one_side && far(first) && far(last)) {
                return exact(u);
            }
            let w = &weights[(r - 1) as usize];
            let mut out = TranslationJet::default();
            for (i, wi) in w.iter().enumerate() {
                let n = node(base - below + i as i64);
                out.value += wi * n.value;
                if derivs {
                    for a in 0..3 {
                        out.grad[a] += wi * n.grad[a];
                        for b in 0..3 {
                            out.hess[a][b] += wi * n.hess[a][b];
                        }
                    }
                }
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
            assert!(shared_magnets(&model, step, &dofs).is_some());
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
                    let table = table_jets(&body, coil, gap, step, c, -reach, reach, true);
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
}
