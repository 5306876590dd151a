//! The state layout of the coupled coil-vehicle system, shared by every route:
//!
//! ```text
//! [ coil currents (n, row after row) | free pose coordinates q (n_f) | their rates q̇ (n_f) ]
//! ```
//!
//! The linearisation, the Floquet monodromy and its modal system index perturbations with
//! it; the time domain appends its integral blocks after it ([`crate::timedomain`]).

use crate::geometry::Dof;
use std::ops::Range;

/// Offsets of the state blocks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateLayout {
    /// Number of coil currents.
    pub coils: usize,
    /// Free pose coordinates, in state order.
    pub free: Vec<Dof>,
}

impl StateLayout {
    /// The layout of `coils` currents and the free dofs `free`.
    pub fn new(coils: usize, free: &[Dof]) -> StateLayout {
        StateLayout {
            coils,
            free: free.to_vec(),
        }
    }

    /// Number of free dofs `n_f`.
    pub fn nf(&self) -> usize {
        self.free.len()
    }

    /// State dimension `n + 2 n_f`.
    pub fn dim(&self) -> usize {
        self.coils + 2 * self.nf()
    }

    /// Index of free coordinate `a`.
    pub fn pos(&self, a: usize) -> usize {
        self.coils + a
    }

    /// Index of the rate of free coordinate `a`.
    pub fn vel(&self, a: usize) -> usize {
        self.coils + self.nf() + a
    }

    /// The coil currents' block.
    pub fn currents(&self) -> Range<usize> {
        0..self.coils
    }

    /// The free coordinates' block.
    pub fn positions(&self) -> Range<usize> {
        self.coils..self.coils + self.nf()
    }

    /// The rates' block.
    pub fn velocities(&self) -> Range<usize> {
        self.coils + self.nf()..self.dim()
    }

    /// State position of dof `d`, if it is free.
    pub fn position_of(&self, d: Dof) -> Option<usize> {
        self.free.iter().position(|f| *f == d)
    }
}
