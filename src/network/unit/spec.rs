//! The description of a guideway unit (module [`super`]): loops and their square conductors
//! (resistance `perimeter / (σ A)`, self inductance with the conductor's GMD), branches of
//! loops in series with winding signs `±1` and an optional cable `R_c`, `L_c` between two
//! nodes, the nodes, the pitch and optionally the cycle basis; how the mutuals are formed
//! ([`UnitOptions`]); and the faults of a description ([`UnitError`]).

use crate::case::GuidewaySpec;
use crate::inductance::{gmd_square, rect_self_inductance};
use crate::network::close::CloseConductors;
use crate::network::loops::PlaneLoop;
use crate::network::topology::TopologyError;
use faer::Mat;
use nalgebra::Point3;

/// A conductor of square cross-section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    /// Cross-section (m²), a square of side `√area`.
    pub area: f64,
    /// Conductivity (S/m).
    pub conductivity: f64,
}

/// One loop of a unit and its conductor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitLoop {
    /// The filament (conductor centre line).
    pub shape: PlaneLoop,
    /// The conductor.
    pub conductor: Conductor,
}

impl UnitLoop {
    /// Resistance `perimeter / (σ A)` (Ω).
    pub fn resistance(&self) -> f64 {
        self.shape.perimeter() / (self.conductor.conductivity * self.conductor.area)
    }

    /// Self inductance with the conductor's GMD (H).
    pub fn self_inductance(&self) -> f64 {
        let gmd = gmd_square(self.conductor.area.sqrt());
        rect_self_inductance(self.shape.length_x, self.shape.width, gmd)
    }
}

/// Loops in series between two nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// Node the branch current leaves.
    pub from: usize,
    /// Node it enters (`from` for a branch closed on itself).
    pub to: usize,
    /// `(loop index, winding sign ±1)` in series.
    pub loops: Vec<(usize, f64)>,
    /// Cable resistance in series (Ω).
    pub cable_resistance: f64,
    /// Cable inductance in series (H), uncoupled.
    pub cable_inductance: f64,
}

impl Branch {
    /// Branch of `loops` from `from` to `to`, no cable.
    pub fn new(from: usize, to: usize, loops: Vec<(usize, f64)>) -> Branch {
        Branch {
            from,
            to,
            loops,
            cable_resistance: 0.0,
            cable_inductance: 0.0,
        }
    }

    /// A cable (no loop) from `from` to `to`.
    pub fn cable(from: usize, to: usize, resistance: f64, inductance: f64) -> Branch {
        Branch {
            from,
            to,
            loops: Vec::new(),
            cable_resistance: resistance,
            cable_inductance: inductance,
        }
    }
}

/// The description of a unit: loops, branches, nodes, pitch, optionally its meshes.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitSpec {
    /// The loops of unit 0.
    pub loops: Vec<UnitLoop>,
    /// The branches.
    pub branches: Vec<Branch>,
    /// Number of nodes.
    pub nodes: usize,
    /// Unit pitch along x (m).
    pub pitch: f64,
    /// Cycle basis (branches × meshes); `None`: the fundamental basis of the spanning forest
    /// (module `topology`).
    pub meshes: Option<Mat<f64>>,
}

/// How the unit's mutual inductances are formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitOptions {
    /// Couple neighbouring units (`false`: only the unit's own loops couple).
    pub coupling: bool,
    /// Neighbours kept while `max |M⁽ᵐ⁾| ≥ tol · max L_k` (the guideway's 1e-5).
    pub tolerance: f64,
    /// Average mutuals over the conductor sections (module `close`); `None`: filaments.
    pub close: Option<CloseConductors>,
}

impl Default for UnitOptions {
    /// Coupled, tolerance 1e-5, filament mutuals: today's guideway.
    fn default() -> UnitOptions {
        UnitOptions {
            coupling: true,
            tolerance: 1e-5,
            close: None,
        }
    }
}

/// A unit that cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// Graph or basis error.
    #[error(transparent)]
    Topology(#[from] TopologyError),
    /// A branch names a loop that does not exist.
    #[error("branch {branch} names loop {loop_index}, but there are only {loops} loops")]
    MissingLoop {
        /// Branch.
        branch: usize,
        /// Loop named.
        loop_index: usize,
        /// Number of loops.
        loops: usize,
    },
    /// A loop in two branches (or twice in one).
    #[error("loop {loop_index} appears in more than one place (branches {first} and {second})")]
    LoopReused {
        /// The loop.
        loop_index: usize,
        /// First branch naming it.
        first: usize,
        /// Second branch naming it.
        second: usize,
    },
    /// A winding sign other than ±1.
    #[error("branch {branch}: winding sign {sign} of loop {loop_index} is not +1 or -1")]
    BadSign {
        /// Branch.
        branch: usize,
        /// Loop.
        loop_index: usize,
        /// The sign given.
        sign: f64,
    },
    /// Two loops (in the unit or a neighbour) touch or cross: infinite mutual inductance.
    #[error("loop {a} and loop {b} of neighbour {neighbour} touch or intersect")]
    LoopsTouch {
        /// Loop of unit 0.
        a: usize,
        /// Loop of unit `neighbour`.
        b: usize,
        /// Neighbour index (0: the same unit).
        neighbour: usize,
    },
}

impl UnitSpec {
    /// Today's flat coil of a guideway row as a one-loop, one-branch unit (the loop of
    /// [`crate::guideway::Guideway::coil`], row 0).
    pub fn flat_coil(spec: &GuidewaySpec) -> UnitSpec {
        let y = spec.rows_y_m.first().copied().unwrap_or(0.0);
        UnitSpec {
            loops: vec![UnitLoop {
                shape: PlaneLoop::horizontal(
                    Point3::new(0.0, y, 0.0),
                    spec.coil_length_m,
                    spec.coil_width_m,
                ),
                conductor: Conductor {
                    area: spec.conductor_area_m2,
                    conductivity: spec.conductivity_s_m,
                },
            }],
            branches: vec![Branch::new(0, 0, vec![(0, 1.0)])],
            nodes: 1,
            pitch: spec.coil_length_m + spec.coil_spacing_m,
            meshes: None,
        }
    }
}
