//! The mirror split: for a vehicle symmetric about `y = 0` the Hill matrix does not couple the
//! dofs that are even under the reflection `y → -y` (`x`, `z`, `pitch`) with the odd ones
//! (`y`, `roll`, `yaw`), so `det T(s)` is the product of the two groups' determinants and each
//! dof's root is searched on its own group's matrix ([`Groups`]).
//!
//! Why the split is legitimate with the coils. The coil currents are not unknowns of `T(s)`:
//! [`super::spectra`] eliminates them exactly, for every `s`, into `G(s)` per dof pair,
//! `G_ab = Σ_rows Σ_j conj(PA_a) Y_b / D` (each row's coils are their own circuits, so `G` is a
//! sum over the rows). The coils respond to both groups' motions, but under the reflection a
//! mirror-symmetric vehicle maps each coil row onto its mirror row with the flux derivatives
//! `Ψ_a` of an even dof equal and those of an odd dof opposite. A cross-group term `G_ab` (`a`
//! even, `b` odd) of a row is then cancelled by the mirror row's, and likewise the steady
//! currents' `K_{ab,k}`; the mechanical blocks (masses, a centred centre of mass, no inertia
//! products) do not couple the groups either. What is split is the reduced matrix, not the
//! coils: the currents an even motion induces are mirror-symmetric and exert no generalised
//! force on an odd dof. The Schur complement onto the central harmonic
//! ([`HillSystem::characteristic`]) is then block diagonal too, and its determinant factors.
//!
//! Decided from the assembled matrix, not from the case's geometry (which would have to list
//! every way of breaking the symmetry): at one generic `s` the largest cross-group entry of
//! `T(s)` (`K = min(1, K_max)`, so that the harmonic blocks `k ≠ k'` are included) and of the
//! stiffness coefficients `K_{ab,k}` (every `k`) must be below [`MIRROR_TOL`] of the largest
//! entry; otherwise (a centre of mass off `y = 0`, a row on one side only, ...) the full matrix
//! is used. The group's system is [`HillSystem::restricted`]: its matrix is the principal
//! submatrix of the full one, so only the entry pairs within the group are formed (4 + 9 of
//! the 25 pairs per harmonic pair for five dofs) and each LU is of the group's size. Within a
//! group the mirror rows' terms are equal (their spectra are `±` each other's, the sign the
//! same for every dof of the group, and it squares away), so the group sums one row counted
//! twice ([`super::spectra::ROW_MIRROR_TOL`]): half the dot products again.

use super::HillSystem;
use crate::geometry::Dof;
use faer::c64;
use std::borrow::Cow;

/// Largest cross-group entry, relative to the largest entry, for which the groups are split.
/// The two-row vehicle gives 1.4e-20 (round-off of the sums over rows and bins; K = 2, 30 m/s,
/// `tests/hill.rs`); an asymmetry gives ~1e-3 or more. A coupling `ε` moves the roots at
/// second order (`det T` changes by `ε²` terms), so 1e-12 leaves them to round-off.
pub const MIRROR_TOL: f64 = 1e-12;

/// Which matrix the roots are searched on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GroupSplit {
    /// Each dof's group when the vehicle is mirror-symmetric ([`mirror_groups`]), else the
    /// full matrix.
    MirrorGroups,
    /// The full matrix always.
    FullMatrix,
}

/// Even under `y → -y`.
fn is_even(d: Dof) -> bool {
    matches!(d, Dof::X | Dof::Z | Dof::Pitch)
}

/// The even and the odd unknowns of `sys` (indices into `[free | body]`) when both are present
/// and the matrix does not couple them (module docs); `None` otherwise.
pub fn mirror_groups(sys: &HillSystem) -> Option<[Vec<usize>; 2]> {
    let dofs: Vec<Dof> = sys.free.iter().chain(&sys.body).copied().collect();
    let (even, odd): (Vec<usize>, Vec<usize>) = (0..dofs.len()).partition(|&a| is_even(dofs[a]));
    if even.is_empty() || odd.is_empty() {
        return None;
    }
    (cross_coupling(sys, &dofs) <= MIRROR_TOL).then_some([even, odd])
}

/// Largest cross-group `|T_ij(s)|` over the largest entry at a generic `s` (module docs), the
/// same for `K_{ab,k}`, the larger of the two; infinite when anything is not finite.
fn cross_coupling(sys: &HillSystem, dofs: &[Dof]) -> f64 {
    let nf = dofs.len();
    let k = sys.k_max.min(1);
    let s = c64::new(-0.1, 0.37) * sys.omega;
    let t = sys.matrix(s, k);
    let dim = nf * (2 * k + 1);
    let pairs = (0..dim * dim).map(|i| {
        let (a, b) = ((i / dim) % nf, (i % dim) % nf);
        (is_even(dofs[a]) != is_even(dofs[b]), t[i].norm())
    });
    let nb = sys.free.len();
    let kk = 2 * sys.k_max as i64;
    let coefficients = (0..nb * nb).flat_map(|ab| {
        let (a, b) = (ab / nb, ab % nb);
        let cross = is_even(sys.free[a]) != is_even(sys.free[b]);
        (-kk..=kk).map(move |k| (cross, sys.stiffness(a, b, k).norm()))
    });
    ratio(pairs).max(ratio(coefficients))
}

/// Largest magnitude marked cross over the largest of all (infinite when one is not finite).
fn ratio(entries: impl Iterator<Item = (bool, f64)>) -> f64 {
    let (mut cross, mut all) = (0.0_f64, 0.0_f64);
    for (is_cross, x) in entries {
        if !x.is_finite() {
            return f64::INFINITY;
        }
        all = all.max(x);
        if is_cross {
            cross = cross.max(x);
        }
    }
    if all > 0.0 {
        cross / all
    } else {
        0.0
    }
}

/// The systems the roots are searched on: the mirror groups' or the full one, and where each
/// unknown of the full system lies in them.
pub(super) struct Groups<'a> {
    /// The full system (names, a car body, a free surge).
    pub(super) full: &'a HillSystem,
    parts: Vec<Cow<'a, HillSystem>>,
    /// Unknown `a` of the full system: its part and its index there.
    at: Vec<(usize, usize)>,
}

impl<'a> Groups<'a> {
    /// The mirror groups of `full` when `split` asks for them and they do not couple, else
    /// `full` alone.
    pub(super) fn of(full: &'a HillSystem, split: GroupSplit) -> Groups<'a> {
        let nf = full.n_free();
        let groups = match split {
            GroupSplit::MirrorGroups => mirror_groups(full),
            GroupSplit::FullMatrix => None,
        };
        let Some(groups) = groups else {
            return Groups {
                full,
                parts: vec![Cow::Borrowed(full)],
                at: (0..nf).map(|a| (0, a)).collect(),
            };
        };
        let mut at = vec![(0, 0); nf];
        for (p, group) in groups.iter().enumerate() {
            for (i, &a) in group.iter().enumerate() {
                at[a] = (p, i);
            }
        }
        Groups {
            full,
            parts: groups
                .iter()
                .map(|g| Cow::Owned(full.restricted(g)))
                .collect(),
            at,
        }
    }

    /// Number of unknowns per harmonic of the full system.
    pub(super) fn n_free(&self) -> usize {
        self.at.len()
    }

    /// The system unknown `a`'s root is searched on, and `a`'s index in it.
    pub(super) fn of_unknown(&self, a: usize) -> (&HillSystem, usize) {
        let (p, i) = self.at[a];
        (&self.parts[p], i)
    }

    /// [`super::initial_guesses`] of each part, in the full system's order (the same starts:
    /// they read the diagonal of `T(0)` at `K = 0` and the heave's start).
    pub(super) fn initial_guesses(&self, start: Option<c64>, omega_ref: f64) -> Vec<c64> {
        let parts: Vec<Vec<c64>> = self
            .parts
            .iter()
            .map(|sys| super::initial_guesses(sys, start, omega_ref))
            .collect();
        self.at.iter().map(|&(p, i)| parts[p][i]).collect()
    }
}
