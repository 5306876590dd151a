//! The state layout of the coupled coil-vehicle system, shared by every route:
//!
//! ```text
//! [ coil currents (n, row after row) | free pose coordinates q (n_f) | their rates q̇ (n_f)
//!   | controller states s (n_c: the integral of the speed error of a PI speed loop) ]
//! ```
//! With a car body the coordinates are the bogie's free dofs, then the car body's; with one
//! bogie per magnet row (`suspension.bogies = "per_row"`) every bogie's free dofs in turn (the
//! same dofs each), then the car body's.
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
    /// Number of controller states ([`crate::effects::propulsion`]).
    pub controllers: usize,
    /// Free dofs of a car body ([`crate::effects::suspension::CarBody`]), after `free` in the
    /// coordinates and rates; empty without one.
    pub body: Vec<Dof>,
    /// Number of bogies, each with the coordinates `free` (1 unless one bogie per row).
    pub bogies: usize,
}

impl StateLayout {
    /// The layout of `coils` currents, the free dofs `free` and `controllers` controller
    /// states.
    pub fn new(coils: usize, free: &[Dof], controllers: usize) -> StateLayout {
        StateLayout {
            coils,
            free: free.to_vec(),
            controllers,
            body: Vec::new(),
            bogies: 1,
        }
    }

    /// The layout with `bogies` bogies, each with the coordinates `free`.
    pub fn with_bogies(mut self, bogies: usize) -> StateLayout {
        self.bogies = bogies;
        self
    }

    /// The layout with a car body's free dofs `body` after the bogie's.
    pub fn with_body(mut self, body: &[Dof]) -> StateLayout {
        self.body = body.to_vec();
        self
    }

    /// Number of coordinates `n_f` (every bogie's free dofs and the car body's).
    pub fn nf(&self) -> usize {
        self.bogies * self.free.len() + self.body.len()
    }

    /// Number of magnet-carrying coordinates (every bogie's free dofs).
    pub fn n_bogie_coordinates(&self) -> usize {
        self.bogies * self.free.len()
    }

    /// Name of coordinate `a`: the dof's name (`z`) without a car body, else `bogie.z`,
    /// `body.pitch`.
    pub fn name(&self, a: usize) -> String {
        coordinate_name(&self.free, self.bogies, &self.body, a)
    }

    /// Name of mode coordinate `a`, the basis in which the routes identify modes: the
    /// coordinate's name ([`StateLayout::name`]) but with several bogies, whose coordinates
    /// become their mirror pairs' combinations ([`StateLayout::to_mode_coordinates`]):
    /// `bogie1+2.z` (bogies 1 and 2 move alike) at bogie 1's index, `bogie1-2.z` (against each
    /// other) at bogie 2's; bogie `g` pairs with `n + 1 - g` (the rows are mirror images), a
    /// middle bogie of an odd count keeps its name.
    pub fn mode_name(&self, a: usize) -> String {
        let nb = self.free.len();
        if self.bogies == 1 || a >= self.n_bogie_coordinates() {
            return self.name(a);
        }
        let (g, d) = (a / nb, self.free[a % nb].name());
        let mate = self.bogies - 1 - g;
        match g.cmp(&mate) {
            std::cmp::Ordering::Less => format!("bogie{}+{}.{d}", g + 1, mate + 1),
            std::cmp::Ordering::Greater => format!("bogie{}-{}.{d}", mate + 1, g + 1),
            std::cmp::Ordering::Equal => self.name(a),
        }
    }

    /// The mode coordinates of [`StateLayout::mode_name`] from the coordinates `x` (`n_f`
    /// values, in place): for each mirror pair `(g, g')`, `g < g'`, and each dof,
    /// `(x_g + x_g') / √2` at `g`'s index and `(x_g - x_g') / √2` at `g'`'s. Orthogonal, so
    /// with equal bogie masses the energies `½ m |x|²` keep their sum. Unchanged with one bogie.
    pub fn to_mode_coordinates<T>(&self, x: &mut [T])
    where
        T: Copy
            + std::ops::Add<Output = T>
            + std::ops::Sub<Output = T>
            + std::ops::Mul<f64, Output = T>,
    {
        let nb = self.free.len();
        for g in 0..self.bogies / 2 {
            let mate = self.bogies - 1 - g;
            for a in 0..nb {
                let (i, j) = (g * nb + a, mate * nb + a);
                let (u, v) = (x[i], x[j]);
                x[i] = (u + v) * std::f64::consts::FRAC_1_SQRT_2;
                x[j] = (u - v) * std::f64::consts::FRAC_1_SQRT_2;
            }
        }
    }

    /// The bogie's dof of coordinate `a` (`None` for a car-body coordinate).
    pub fn bogie_dof(&self, a: usize) -> Option<Dof> {
        (a < self.n_bogie_coordinates()).then(|| self.free[a % self.free.len()])
    }

    /// State dimension `n + 2 n_f + n_c`.
    pub fn dim(&self) -> usize {
        self.coils + 2 * self.nf() + self.controllers
    }

    /// Index of controller state `c`.
    pub fn ctrl(&self, c: usize) -> usize {
        self.coils + 2 * self.nf() + c
    }

    /// The controller states' block.
    pub fn controller_block(&self) -> Range<usize> {
        self.coils + 2 * self.nf()..self.dim()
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
        self.coils + self.nf()..self.coils + 2 * self.nf()
    }

    /// State position of dof `d`, if it is free.
    pub fn position_of(&self, d: Dof) -> Option<usize> {
        self.free.iter().position(|f| *f == d)
    }
}

/// Name of coordinate `a` of `[free of each of the bogies | body]`: the dof's name (`z`)
/// without a car body, else `bogie.z`, `body.pitch`; with several bogies `bogie1.z`,
/// `bogie2.z`, ... in row order (shared by the state layout and the Hill unknowns).
pub fn coordinate_name(free: &[Dof], bogies: usize, body: &[Dof], a: usize) -> String {
    let nb = bogies * free.len();
    match (body.is_empty(), a < nb) {
        (true, _) => free[a].name().to_string(),
        (false, true) if bogies == 1 => format!("bogie.{}", free[a].name()),
        (false, true) => format!(
            "bogie{}.{}",
            a / free.len() + 1,
            free[a % free.len()].name()
        ),
        (false, false) => format!("body.{}", body[a - nb].name()),
    }
}
