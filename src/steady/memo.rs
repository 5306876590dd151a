//! Per-thread memo of the equilibrium search's speed-independent start: the influence edge and
//! the coarse flux profile at the middle of the gap range.
//!
//! The flux jets `Ψ_0(ξ, z)` and the influence half-length `x_edge(z)` depend on the geometry
//! (coil, pitch, rows, magnets and their magnetomotive forces) and the tolerance, not on the
//! speed. The search starts every speed at the middle of the range, so on a curve or the speed
//! axis of a map the walk and the coarse profile there are the same at every speed: they are
//! kept per thread, keyed by the **content** of the model ([`flux_key`]: the bits of every field
//! the jets and the walk read), never by its address (a map may rebuild a model at one address).
//! A hit returns the very values a fresh evaluation gives (the same function of the same bits).

use super::profile::{mirror_images, FluxProfile};
use crate::inductance::JetOrder;
use crate::model::Maglev;
use std::cell::RefCell;

/// Entries kept per thread and kind: the rows of a multi-row model (one profile each) and a
/// few models of a map. The oldest entry goes first.
const ENTRIES: usize = 8;

/// A memo of values by content key, the newest last.
type Memo<T> = Vec<(Vec<u64>, T)>;

thread_local! {
    /// Influence half-lengths by (model, gap).
    static EDGES: RefCell<Memo<f64>> = const { RefCell::new(Vec::new()) };
    /// Coarse flux profiles by (model, gap, step, edge).
    static PROFILES: RefCell<Memo<FluxProfile>> = const { RefCell::new(Vec::new()) };
}

/// The bits of every model field that the flux jets ([`Maglev::flux_at_offset`]) and the
/// influence walk ([`Maglev::influence_half_length`]) read: the coil loop, the pitch, the rows,
/// the tolerance, and each magnet's loop and magnetomotive force (counts first, so that lists of
/// different lengths cannot give the same key).
pub(crate) fn flux_key(model: &Maglev) -> Vec<u64> {
    let g = &model.guideway;
    let c = &g.coil;
    let mut k = vec![
        c.center.x,
        c.center.y,
        c.center.z,
        c.length_x,
        c.width_y,
        g.pitch,
        model.tolerance,
        g.rows_y.len() as f64,
        model.vehicle.magnets.len() as f64,
    ];
    k.extend(&g.rows_y);
    for m in &model.vehicle.magnets {
        let b = &m.body_loop;
        k.extend([
            b.center.x, b.center.y, b.center.z, b.length_x, b.width_y, m.mmf,
        ]);
    }
    k.into_iter().map(f64::to_bits).collect()
}

/// Influence half-lengths kept per thread: each point of a sweep walks several gaps (the
/// coarse iterate, the fine stage's gaps, per coil row), and the middle of the range's, asked
/// at every speed, must outlive them (a value is 8 bytes).
const EDGE_ENTRIES: usize = 64;

/// Insert `(key, value)` as the newest entry, dropping the oldest beyond [`ENTRIES`].
fn insert<T>(memo: &mut Memo<T>, key: Vec<u64>, value: T) {
    insert_within(memo, key, value, ENTRIES);
}

/// Insert `(key, value)` as the newest entry, dropping the oldest beyond `capacity`.
fn insert_within<T>(memo: &mut Memo<T>, key: Vec<u64>, value: T, capacity: usize) {
    if memo.len() >= capacity {
        memo.remove(0);
    }
    memo.push((key, value));
}

/// [`Maglev::influence_half_length`] at `gap`, memoised per thread (each coil row's: the
/// equilibrium's fine stage walks the edge at its gap, [`walked_influence_half_length`], and the
/// Hill system at that gap asks for the same one). Of several rows the widest, as there, but
/// that a row which is an earlier row's mirror image ([`mirror_images`]: its flux values are the
/// earlier row's, to round-off) is not walked again.
pub(crate) fn influence_half_length(model: &Maglev, gap: f64) -> f64 {
    widest_row(model, gap, true)
}

/// As [`influence_half_length`], walked afresh (a gap of one speed: a memo hit would only come
/// from an earlier search at the same speed) and kept for the calls that follow at that gap.
pub(crate) fn walked_influence_half_length(model: &Maglev, gap: f64) -> f64 {
    widest_row(model, gap, false)
}

/// The widest row's edge at `gap` (mirror images skipped), each row's from the memo when `hit`
/// allows, walked otherwise, and kept.
fn widest_row(model: &Maglev, gap: f64, hit: bool) -> f64 {
    if model.n_rows() > 1 {
        let rows = model.rows();
        return (0..rows.len())
            .filter(|&r| !(0..r).any(|q| mirror_images(&rows[q], &rows[r])))
            .map(|r| widest_row(&rows[r], gap, hit))
            .fold(0.0, f64::max);
    }
    let mut key = flux_key(model);
    key.push(gap.to_bits());
    let kept = || EDGES.with(|m| m.borrow().iter().find(|(k, _)| *k == key).map(|e| e.1));
    if let Some(edge) = hit.then(kept).flatten() {
        return edge;
    }
    let edge = model.influence_half_length(gap);
    EDGES.with(|m| {
        let mut memo = m.borrow_mut();
        memo.retain(|(k, _)| *k != key);
        insert_within(&mut memo, key, edge, EDGE_ENTRIES);
    });
    edge
}

/// `f` of the flux profile [`FluxProfile::with_edge`]`(model, gap, step, x_edge, dofs,
/// Hessian)` (one coil row), memoised per thread.
pub(crate) fn with_profile<R>(
    model: &Maglev,
    (gap, step, x_edge): (f64, f64, f64),
    dofs: &[crate::geometry::Dof],
    f: impl FnOnce(&FluxProfile) -> R,
) -> R {
    let mut key = flux_key(model);
    key.extend([gap, step, x_edge].map(f64::to_bits));
    key.extend(dofs.iter().map(|d| d.index() as u64));
    PROFILES.with(|m| {
        let mut memo = m.borrow_mut();
        if let Some((_, p)) = memo.iter().find(|(k, _)| *k == key) {
            return f(p);
        }
        let p = FluxProfile::with_edge(model, gap, step, x_edge, dofs, JetOrder::Hessian);
        let out = f(&p);
        insert(&mut memo, key, p);
        out
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::steady::equilibrium::PROFILE_DOFS;

    /// A memo hit is the fresh evaluation to the bit, and models that differ in one field the
    /// jets read (the magnetomotive force, the tolerance) do not share entries.
    #[test]
    fn hits_equal_fresh_evaluations_and_keys_tell_models_apart() {
        let model = Maglev::from_case(&Case::default_case());
        let step = model.guideway.pitch / 16.0;
        let fresh_edge = model.influence_half_length(0.2);
        assert_eq!(influence_half_length(&model, 0.2), fresh_edge);
        assert_eq!(influence_half_length(&model, 0.2), fresh_edge);
        let fresh =
            FluxProfile::with_edge(&model, 0.2, step, 3.0, &PROFILE_DOFS, JetOrder::Hessian);
        for _ in 0..2 {
            let same = with_profile(&model, (0.2, step, 3.0), &PROFILE_DOFS, |p| {
                p.jets()
                    .iter()
                    .zip(fresh.jets())
                    .all(|(a, b)| a.value == b.value && a.grad == b.grad && a.hess == b.hess)
            });
            assert!(same);
        }
        let mut stronger = model.clone();
        stronger.vehicle.magnets[0].mmf *= 2.0;
        let mut looser = model.clone();
        looser.tolerance *= 10.0;
        for other in [&stronger, &looser] {
            assert_ne!(flux_key(other), flux_key(&model));
        }
        // Two mirror-image rows: the widest row's edge, walked on the left row only.
        let text = std::fs::read_to_string("cases/two-row-vehicle.toml").expect("case file");
        let two = Maglev::from_case(&Case::from_toml_str(&text, "two-row").expect("case"));
        for gap in [0.1, 0.19, 0.3] {
            assert_eq!(
                influence_half_length(&two, gap),
                two.influence_half_length(gap)
            );
        }
        let v0 = with_profile(&stronger, (0.2, step, 3.0), &PROFILE_DOFS, |p| {
            p.at(0).value
        });
        assert_ne!(v0, fresh.at(0).value);
        assert_ne!(
            influence_half_length(&looser, 0.2),
            fresh_edge,
            "a looser tolerance shortens the edge"
        );
    }
}
