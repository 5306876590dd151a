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
//! than summing per magnet over the whole range; the values agree to round-off. Other cases
//! (rotational dofs, magnets off the grid) evaluate [`Maglev::flux_at_offset`] per offset.

use crate::geometry::{Dof, Pose};
use crate::inductance::{mutual_jet, JetOrder, MutualJet};
use crate::model::Maglev;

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
            Some(shifts) => shared_jets(model, gap, step, m_edge, &shifts, dofs, order),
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

/// `(mmf, shift in grid steps)` per magnet when the shared evaluation applies (see module docs).
fn shared_magnets(model: &Maglev, step: f64, dofs: &[Dof]) -> Option<Vec<(f64, i64)>> {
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
        if (a.center.x - n * step).abs() > 1e-12 * step.max(a.center.x.abs()) {
            return None;
        }
        out.push((m.mmf, n as i64));
    }
    Some(out)
}

/// Shared evaluation: loop-pair jets of a centred magnet at `u step`, `u >= 0`, reflected for
/// `u < 0`, summed over the magnets.
fn shared_jets(
    model: &Maglev,
    gap: f64,
    step: f64,
    m_edge: usize,
    shifts: &[(f64, i64)],
    dofs: &[Dof],
    order: JetOrder,
) -> Vec<MutualJet> {
    let body = model.vehicle.magnets[0].body_loop;
    let centred = body.shifted_x(-body.center.x);
    let coil = &model.guideway.coil;
    let reach = shifts
        .iter()
        .map(|s| s.1.unsigned_abs() as usize)
        .max()
        .unwrap_or(0)
        + m_edge;
    let single: Vec<MutualJet> = (0..=reach)
        .map(|u| mutual_jet(&centred, coil, &Pose::at(u as f64 * step, gap), dofs, order))
        .collect();
    let x = Dof::X.index();
    let mut idx: Vec<usize> = dofs.iter().map(|d| d.index()).collect();
    idx.sort_unstable();
    idx.dedup();
    (-(m_edge as i64)..=m_edge as i64)
        .map(|m| {
            let mut total = ZERO;
            for &(mmf, n) in shifts {
                let u = m + n;
                let j = &single[u.unsigned_abs() as usize];
                // Reflection x -> -x: each x derivative changes sign.
                let flip = if u < 0 { -1.0 } else { 1.0 };
                total.value += mmf * j.value;
                for &a in &idx {
                    let sa = if a == x { flip * mmf } else { mmf };
                    total.grad[a] += sa * j.grad[a];
                    for &b in &idx {
                        let sb = if b == x { flip * sa } else { sa };
                        total.hess[a][b] += sb * j.hess[a][b];
                    }
                }
            }
            total
        })
        .collect()
}
