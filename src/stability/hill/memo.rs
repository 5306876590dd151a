//! Memos of one Hill system's evaluations (one point's system is used by one thread: the locks
//! are never contended; clones start empty).
//!
//! - [`Memo`]: the last vectors by `(s, K)`, exact keys: the matrices `T(s)` and the null
//!   vectors ([`super::branch::null_vector`]). A point asks for them at one root several times
//!   (the ladder's convergence check, the mode, its partner search and its participation),
//!   several roots apart on one group's system; a hit is the fresh value (the same function
//!   of the same bits).
//! - [`Continued`]: roots continued from the averaged model (`K = 0`) to a truncation `K` by the
//!   secant from the averaged root `r₀`. The ladder continues every dof's root so, and a
//!   partner search on the real axis continues each averaged root it meets
//!   ([`super::branch`]); the odd group of the two-row vehicle meets the other dof's roots
//!   there (`y`'s search the `yaw` roots and conversely), which are then not solved again.
//!   The secant from `r₀` reaches the same root whatever the deflation it runs on (deflated
//!   roots lie far away against the ~1e-5 relative step from `r₀` to the root; the secant
//!   takes two or three steps), so the known root serves for a start within [`KNOWN_ROOT`] of
//!   its `r₀`, to the secant's convergence (~1e-16 relative).

use faer::c64;
use std::sync::Mutex;

/// Keyed vectors `(s, K, v)`, the newest last.
type Entries = Vec<(c64, usize, Vec<c64>)>;

/// The last `N` vectors by `(s, K)` (module docs).
#[derive(Default)]
pub(super) struct Memo<const N: usize>(Mutex<Entries>);

impl<const N: usize> Clone for Memo<N> {
    fn clone(&self) -> Memo<N> {
        Memo::default()
    }
}

impl<const N: usize> std::fmt::Debug for Memo<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Memo")
    }
}

impl<const N: usize> Memo<N> {
    /// The vector kept for exactly `(s, harmonics)`.
    pub(super) fn get(&self, s: c64, harmonics: usize) -> Option<Vec<c64>> {
        let memo = self.0.lock().ok()?;
        memo.iter()
            .find(|(ms, mk, _)| *ms == s && *mk == harmonics)
            .map(|(_, _, t)| t.clone())
    }

    /// Keep `t` for `(s, harmonics)`, dropping the oldest beyond `N`.
    pub(super) fn put(&self, s: c64, harmonics: usize, t: &[c64]) {
        if let Ok(mut memo) = self.0.lock() {
            if memo.len() == N {
                memo.remove(0);
            }
            memo.push((s, harmonics, t.to_vec()));
        }
    }
}

/// Relative distance `|r₀' - r₀| / |r₀|` within which two averaged roots are one root: the
/// secant returns its roots to ~1e-16 relative (the step criterion [`super::ROOT_TOL`] is met
/// one superlinear step earlier), and distinct roots of the report's cases lie > 1e-2 apart.
pub const KNOWN_ROOT: f64 = 1e-9;

/// Roots continued from the averaged model: `(K, r₀, root at K)` (module docs).
#[derive(Default)]
pub(super) struct Continued(Mutex<Vec<(usize, c64, c64)>>);

impl Clone for Continued {
    fn clone(&self) -> Continued {
        Continued::default()
    }
}

impl std::fmt::Debug for Continued {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Continued")
    }
}

impl Continued {
    /// The root at truncation `harmonics` continued from an averaged root within
    /// [`KNOWN_ROOT`] of `r0`.
    pub(super) fn get(&self, harmonics: usize, r0: c64) -> Option<c64> {
        let known = self.0.lock().ok()?;
        known
            .iter()
            .find(|(k, from, _)| *k == harmonics && (from - r0).norm() <= KNOWN_ROOT * r0.norm())
            .map(|e| e.2)
    }

    /// Record that the secant from the averaged root `r0` reached `root` at `harmonics`.
    pub(super) fn put(&self, harmonics: usize, r0: c64, root: c64) {
        if let Ok(mut known) = self.0.lock() {
            if unknown(&known, harmonics, r0) {
                known.push((harmonics, r0, root));
            }
        }
    }
}

/// No entry of `known` at `harmonics` is within [`KNOWN_ROOT`] of `r0`.
fn unknown(known: &[(usize, c64, c64)], harmonics: usize, r0: c64) -> bool {
    !known
        .iter()
        .any(|(k, from, _)| *k == harmonics && (from - r0).norm() <= KNOWN_ROOT * r0.norm())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A continued root serves starts within [`KNOWN_ROOT`] of its averaged root at its own
    /// truncation only; the first record of a root is kept; the vector memo keeps the last `N`.
    #[test]
    fn continued_roots_and_memo_entries() {
        let known = Continued::default();
        let r0 = c64::new(5.237556, 1e-17);
        known.put(2, r0, c64::new(5.237491, 0.0));
        known.put(2, r0 * (1.0 + 1e-12), c64::new(9.0, 0.0));
        assert_eq!(
            known.get(2, r0 * (1.0 + 5e-10)),
            Some(c64::new(5.237491, 0.0))
        );
        assert_eq!(known.get(2, r0 * (1.0 + 2e-9)), None);
        assert_eq!(known.get(4, r0), None);
        let memo: Memo<2> = Memo::default();
        for i in 0..3 {
            memo.put(c64::new(i as f64, 0.0), 2, &[c64::new(i as f64, 1.0)]);
        }
        assert_eq!(memo.get(c64::new(0.0, 0.0), 2), None);
        assert_eq!(
            memo.get(c64::new(2.0, 0.0), 2),
            Some(vec![c64::new(2.0, 1.0)])
        );
        assert_eq!(memo.get(c64::new(2.0, 0.0), 0), None);
    }
}
