//! The `[network]` block: a guideway unit of filament loops in branches between nodes
//! (DESIGN §9, module [`crate::network`]), and where the vehicle's magnets stand.
//!
//! ```toml
//! [network]
//! pitch_m = 0.45              # the unit repeats at this pitch along x
//! nodes = 2
//! magnets_plane = "sidewalls" # the [magnets] row on both sides, facing the walls
//! magnets_y_m = 1.4           # |y| of the magnets' planes (body frame)
//! magnets_pairing = "mirror"  # the right magnets' moments along y: as the left's (mirror) or not
//!
//! [[network.loops]]           # loop 0, 1, ... in order
//! center_m = [0.0, -1.5, 0.49]
//! length_m = 0.35             # along x
//! width_m = 0.34              # across: along y (horizontal) or z (left, right walls)
//! plane = "left"              # horizontal, left (y < 0), right (y > 0)
//!
//! [[network.branches]]        # loops in series between two nodes
//! from = 0
//! to = 1
//! loops = [0]
//! signs = [1]                 # +1: the loop's positive circulation along the branch current
//! ```
//!
//! Every loop has the conductor of `[guideway]` (`conductor_area_m2`, `conductivity_s_m`; an
//! `n`-turn coil of section `a` per turn is, for the forces, one turn of section `n a`: the
//! flux linkage, resistance and inductance scale as `n`, `n²`, `n²`, so the current scales
//! as `1/n` and every force is unchanged); `guideway.coupling` and
//! `numerics.coupling_tolerance` set the neighbour blocks. The other `[guideway]` fields are
//! not used by a network. The pose `z` of a network case is the height of the body origin
//! (the magnets' centres) in the frame of the loops' centres.

use super::fields::{invalid, Default, Field, Kind, Range, Val};
use super::{Case, CaseError};
use crate::network::close::centre_line_distance;
use crate::network::loops::{PlaneLoop, Wall};
use crate::network::topology::Topology;
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// The planes a loop may lie in.
pub const LOOP_PLANES: [&str; 3] = ["horizontal", "left", "right"];
/// Where the magnets stand.
pub const MAGNET_PLANES: [&str; 2] = ["horizontal", "sidewalls"];
/// How the right sidewall magnets' moments point (module `network::figure_eight`).
pub const PAIRINGS: [&str; 2] = ["mirror", "opposed"];
/// Most loops or branches in a unit.
pub const MAX_ITEMS: usize = 32;

/// Meaning of the section.
pub const SECTION_MEANING: &str = "Optional: the guideway as a coil network (DESIGN §9): a unit of rectangular filament loops (horizontal, or on the left or right sidewall facing the track centre) in branches between nodes, repeated at pitch_m along x; its meshes are found from the graph. With it the [guideway] rows are replaced by the unit (the loops take guideway.conductor_area_m2, guideway.conductivity_s_m and guideway.coupling); every command computes on it (stability and map by the Floquet and Hill routes on the mesh currents, simulate and stability --check-time-domain on them with y and z free); a free surge is refused. Pose z is the height of the magnets' centres in the frame of the loop centres.";

/// Rule of `network.loops`.
pub const RULE_LOOPS: &str = "loops of the unit and of its neighbours (moved by multiples of pitch_m) must not touch or cross: clear distance between centre lines > the conductor side sqrt(guideway.conductor_area_m2)";
/// Rule of `network.branches`.
pub const RULE_BRANCHES: &str = "from and to < network.nodes; each loop index < the number of [[network.loops]] and in one branch only; one sign (+1 or -1) per loop; and at least one closed path (mesh) through the branches";
/// Rule of `network.magnets_y_m`.
pub const RULE_MAGNETS_Y: &str = "given with magnets_plane = \"sidewalls\" only; the magnets' planes between the walls: less than every sidewall loop's abs(y) minus the conductor side";

/// The `[network]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkSpec {
    /// Unit pitch along x (m).
    pub pitch_m: f64,
    /// Number of nodes.
    pub nodes: usize,
    /// `horizontal` (the [magnets] rows in the body plane z = 0, as today) or `sidewalls`.
    #[serde(default = "default_magnets_plane")]
    pub magnets_plane: String,
    /// `|y|` of the sidewall magnets' planes (body frame, m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnets_y_m: Option<f64>,
    /// `mirror` or `opposed`.
    #[serde(default = "default_pairing")]
    pub magnets_pairing: String,
    /// Mutuals averaged over the conductor sections (module `network::close`).
    #[serde(default)]
    pub close_conductors: bool,
    /// The loops.
    pub loops: Vec<LoopSpec>,
    /// The branches.
    pub branches: Vec<BranchSpec>,
}

/// One `[[network.loops]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopSpec {
    /// Centre (m).
    pub center_m: [f64; 3],
    /// Side along x (m).
    pub length_m: f64,
    /// Side across (m).
    pub width_m: f64,
    /// One of [`LOOP_PLANES`].
    pub plane: String,
}

/// One `[[network.branches]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BranchSpec {
    /// Node the branch current leaves.
    pub from: usize,
    /// Node it enters.
    pub to: usize,
    /// Loop indices in series.
    pub loops: Vec<f64>,
    /// Winding sign of each.
    pub signs: Vec<f64>,
    /// Cable resistance (Ω).
    #[serde(default)]
    pub cable_resistance_ohm: f64,
    /// Cable inductance (H).
    #[serde(default)]
    pub cable_inductance_h: f64,
}

fn default_magnets_plane() -> String {
    "horizontal".into()
}
fn default_pairing() -> String {
    "mirror".into()
}

impl LoopSpec {
    /// The filament loop.
    pub fn shape(&self) -> PlaneLoop {
        let c = Point3::from(self.center_m);
        match self.plane.as_str() {
            "left" => PlaneLoop::sidewall(Wall::Left, c, self.length_m, self.width_m),
            "right" => PlaneLoop::sidewall(Wall::Right, c, self.length_m, self.width_m),
            _ => PlaneLoop::horizontal(c, self.length_m, self.width_m),
        }
    }
}

fn net(c: &Case) -> Option<&NetworkSpec> {
    c.network.as_ref()
}

/// `network.pitch_m`.
pub const FIELD_PITCH: Field = Field {
    path: "network.pitch_m",
    kind: Kind::Float,
    unit: "m",
    default: Default::Required,
    range: Some(Range { lo: 0.05, hi: 10.0 }),
    rule: None,
    meaning: "Pitch of the unit along x: loop k of unit j is loop k moved by j pitch_m.",
    source: "issue 18 (figure-eight coils at 0.45 m)",
    get: |c| net(c).map_or(Val::Absent, |n| Val::Float(n.pitch_m)),
};
/// `network.nodes`.
pub const FIELD_NODES: Field = Field {
    path: "network.nodes",
    kind: Kind::Integer,
    unit: "-",
    default: Default::Required,
    range: Some(Range { lo: 1.0, hi: 64.0 }),
    rule: None,
    meaning: "Number of nodes (0 to nodes - 1) the branches join; a branch closed on itself has from = to.",
    source: "",
    get: |c| net(c).map_or(Val::Absent, |n| Val::Int(n.nodes as u64)),
};
/// `network.magnets_plane`.
pub const FIELD_MAGNETS_PLANE: Field = Field {
    path: "network.magnets_plane",
    kind: Kind::Choice { of: &MAGNET_PLANES },
    unit: "-",
    default: Default::Value("\"horizontal\""),
    range: None,
    rule: None,
    meaning: "Where the [magnets] row stands: horizontal (in the body plane z = 0 at magnets.rows_y_m, as without a network) or sidewalls (one row on each side in the planes y = ±magnets_y_m, magnets.width_m their height; magnets.rows_y_m not used).",
    source: "",
    get: |c| net(c).map_or(Val::Absent, |n| Val::Text(&n.magnets_plane)),
};
/// `network.magnets_y_m`.
pub const FIELD_MAGNETS_Y: Field = Field {
    path: "network.magnets_y_m",
    kind: Kind::Float,
    unit: "m",
    default: Default::Absent("none: needed with magnets_plane = \"sidewalls\""),
    range: Some(Range { lo: 0.05, hi: 50.0 }),
    rule: Some(RULE_MAGNETS_Y),
    meaning: "Distance of the sidewall magnets' planes from the body origin, abs(y).",
    source: "",
    get: |c| match net(c).and_then(|n| n.magnets_y_m) {
        Some(y) => Val::Float(y),
        None => Val::Absent,
    },
};
/// `network.magnets_pairing`.
pub const FIELD_MAGNETS_PAIRING: Field = Field {
    path: "network.magnets_pairing",
    kind: Kind::Choice { of: &PAIRINGS },
    unit: "-",
    default: Default::Value("\"mirror\""),
    range: None,
    rule: None,
    meaning: "Sidewall magnets: the right magnet is the left one's mirror image with its moment along y the same way (mirror: its MMF counted against the right loop's positive circulation) or the opposite way (opposed).",
    source: "",
    get: |c| net(c).map_or(Val::Absent, |n| Val::Text(&n.magnets_pairing)),
};
/// `network.close_conductors`.
pub const FIELD_CLOSE: Field = Field {
    path: "network.close_conductors",
    kind: Kind::Bool,
    unit: "-",
    default: Default::Value("false"),
    range: None,
    rule: None,
    meaning: "Mutual inductances between loops averaged over the square conductor sections (bars model, module network::close) instead of the centre-line filaments; the self inductances are the GMD ones either way.",
    source: "issue 18 (close conductors)",
    get: |c| net(c).map_or(Val::Absent, |n| Val::Bool(n.close_conductors)),
};

const LOOP_COLUMNS: &[Field] = &[
    Field {
        path: "network.loops.center_m",
        kind: Kind::Floats {
            min_len: 3,
            max_len: 3,
        },
        unit: "m",
        default: Default::Required,
        range: Some(Range {
            lo: -50.0,
            hi: 50.0,
        }),
        rule: None,
        meaning: "Centre (x, y, z) of the loop of unit 0 (conductor centre line); a sidewall loop's y is its wall's plane.",
        source: "",
        get: |_| Val::Absent,
    },
    Field {
        path: "network.loops.length_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Required,
        range: Some(Range { lo: 0.05, hi: 10.0 }),
        rule: None,
        meaning: "Side along x.",
        source: "",
        get: |_| Val::Absent,
    },
    Field {
        path: "network.loops.width_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Required,
        range: Some(Range { lo: 0.05, hi: 10.0 }),
        rule: None,
        meaning: "Side across the track in the loop's plane: along y (horizontal) or z (left, right).",
        source: "",
        get: |_| Val::Absent,
    },
    Field {
        path: "network.loops.plane",
        kind: Kind::Choice { of: &LOOP_PLANES },
        unit: "-",
        default: Default::Required,
        range: None,
        rule: None,
        meaning: "horizontal (normal +z), left (the wall at y < 0, normal +y) or right (y > 0, normal -y): the positive circulation is counter-clockwise seen from the track centre (from above for horizontal).",
        source: "",
        get: |_| Val::Absent,
    },
];

const BRANCH_COLUMNS: &[Field] = &[
    Field {
        path: "network.branches.from",
        kind: Kind::Integer,
        unit: "-",
        default: Default::Required,
        range: Some(Range { lo: 0.0, hi: 63.0 }),
        rule: None,
        meaning: "Node the branch current leaves.",
        source: "",
        get: |_| Val::Absent,
    },
    Field {
        path: "network.branches.to",
        kind: Kind::Integer,
        unit: "-",
        default: Default::Required,
        range: Some(Range { lo: 0.0, hi: 63.0 }),
        rule: None,
        meaning: "Node it enters (= from: a branch closed on itself).",
        source: "",
        get: |_| Val::Absent,
    },
    Field {
        path: "network.branches.loops",
        kind: Kind::Floats {
            min_len: 0,
            max_len: MAX_ITEMS,
        },
        unit: "-",
        default: Default::Required,
        range: Some(Range { lo: 0.0, hi: 31.0 }),
        rule: None,
        meaning: "Indices (from 0, in the order of [[network.loops]]) of the loops in series; [] for a cable alone.",
        source: "",
        get: |_| Val::Absent,
    },
    Field {
        path: "network.branches.signs",
        kind: Kind::Floats {
            min_len: 0,
            max_len: MAX_ITEMS,
        },
        unit: "-",
        default: Default::Required,
        range: Some(Range { lo: -1.0, hi: 1.0 }),
        rule: None,
        meaning: "Winding sign of each loop: +1 when its positive circulation runs along the branch current, -1 against (a figure-eight: [1, -1]).",
        source: "",
        get: |_| Val::Absent,
    },
    Field {
        path: "network.branches.cable_resistance_ohm",
        kind: Kind::Float,
        unit: "Ω",
        default: Default::Value("0.0"),
        range: Some(Range { lo: 0.0, hi: 1.0 }),
        rule: None,
        meaning: "Resistance of a cable in series (not coupled magnetically).",
        source: "",
        get: |_| Val::Absent,
    },
    Field {
        path: "network.branches.cable_inductance_h",
        kind: Kind::Float,
        unit: "H",
        default: Default::Value("0.0"),
        range: Some(Range { lo: 0.0, hi: 1e-3 }),
        rule: None,
        meaning: "Inductance of a cable in series (not coupled magnetically).",
        source: "",
        get: |_| Val::Absent,
    },
];

/// `network.loops`.
pub const FIELD_LOOPS: Field = Field {
    path: "network.loops",
    kind: Kind::Records {
        min_len: 1,
        max_len: MAX_ITEMS,
        columns: LOOP_COLUMNS,
    },
    unit: "-",
    default: Default::Required,
    range: None,
    rule: Some(RULE_LOOPS),
    meaning: "The loops of unit 0, numbered from 0 in order.",
    source: "",
    get: |c| net(c).map_or(Val::Absent, |n| Val::Records(n.loops.len())),
};
/// `network.branches`.
pub const FIELD_BRANCHES: Field = Field {
    path: "network.branches",
    kind: Kind::Records {
        min_len: 1,
        max_len: MAX_ITEMS,
        columns: BRANCH_COLUMNS,
    },
    unit: "-",
    default: Default::Required,
    range: None,
    rule: Some(RULE_BRANCHES),
    meaning: "The branches: loops in series (with winding signs) and an optional cable, between two nodes; the meshes are the fundamental cycles of the graph (branches offered to the spanning tree in this order).",
    source: "",
    get: |c| net(c).map_or(Val::Absent, |n| Val::Records(n.branches.len())),
};

impl Case {
    /// The `[network]` rules: every entry of the tables against its column, the branches'
    /// nodes, loops and signs, at least one mesh, no touching loops, the sidewall magnets
    /// between the walls.
    pub(super) fn validate_network(&self) -> Result<(), CaseError> {
        let Some(n) = &self.network else {
            return Ok(());
        };
        for (k, l) in n.loops.iter().enumerate() {
            let at = |key: &str| format!("network.loops[{k}].{key}");
            let vals = [
                Val::Floats(&l.center_m),
                Val::Float(l.length_m),
                Val::Float(l.width_m),
                Val::Text(&l.plane),
            ];
            for (c, v) in LOOP_COLUMNS.iter().zip(vals) {
                c.check_at(&at(c.path.rsplit('.').next().unwrap_or("")), v)?;
            }
        }
        for (b, br) in n.branches.iter().enumerate() {
            let at = |key: &str| format!("network.branches[{b}].{key}");
            let vals = [
                Val::Int(br.from as u64),
                Val::Int(br.to as u64),
                Val::Floats(&br.loops),
                Val::Floats(&br.signs),
                Val::Float(br.cable_resistance_ohm),
                Val::Float(br.cable_inductance_h),
            ];
            for (c, v) in BRANCH_COLUMNS.iter().zip(vals) {
                c.check_at(&at(c.path.rsplit('.').next().unwrap_or("")), v)?;
            }
        }
        self.validate_branches(n)?;
        self.validate_loop_clearance(n)?;
        self.validate_sidewall_magnets(n)
    }

    fn validate_branches(&self, n: &NetworkSpec) -> Result<(), CaseError> {
        let mut owner: Vec<Option<usize>> = vec![None; n.loops.len()];
        for (b, br) in n.branches.iter().enumerate() {
            for (key, node) in [("from", br.from), ("to", br.to)] {
                if node >= n.nodes {
                    return Err(invalid(
                        &format!("network.branches[{b}].{key}"),
                        node,
                        format!("{RULE_BRANCHES}; here {} nodes", n.nodes),
                    ));
                }
            }
            if br.signs.len() != br.loops.len() {
                return Err(invalid(
                    &format!("network.branches[{b}].signs"),
                    format!("a list of {} signs", br.signs.len()),
                    format!("{RULE_BRANCHES}; here {} loops", br.loops.len()),
                ));
            }
            for (i, (&k, &s)) in br.loops.iter().zip(&br.signs).enumerate() {
                let field = format!("network.branches[{b}].loops[{i}]");
                if k.fract() != 0.0 || k as usize >= n.loops.len() {
                    return Err(invalid(
                        &field,
                        k,
                        format!("{RULE_BRANCHES}; here {} loops", n.loops.len()),
                    ));
                }
                if s != 1.0 && s != -1.0 {
                    return Err(invalid(
                        &format!("network.branches[{b}].signs[{i}]"),
                        s,
                        RULE_BRANCHES,
                    ));
                }
                if let Some(first) = owner[k as usize].replace(b) {
                    return Err(invalid(
                        &field,
                        k,
                        format!("{RULE_BRANCHES}; loop {k} is already in branch {first}"),
                    ));
                }
            }
        }
        let graph = Topology {
            nodes: n.nodes,
            branches: n.branches.iter().map(|b| (b.from, b.to)).collect(),
        };
        if graph.n_meshes() == 0 {
            return Err(invalid(
                "network.branches",
                format!("{} branches between {} nodes", n.branches.len(), n.nodes),
                format!("{RULE_BRANCHES}; here no closed path"),
            ));
        }
        Ok(())
    }

    fn validate_loop_clearance(&self, n: &NetworkSpec) -> Result<(), CaseError> {
        let side = self.guideway.conductor_area_m2.sqrt();
        let shapes: Vec<PlaneLoop> = n.loops.iter().map(LoopSpec::shape).collect();
        let longest = n.loops.iter().map(|l| l.length_m).fold(0.0, f64::max);
        let neighbours = (longest / n.pitch_m).ceil() as usize + 1;
        for m in 0..=neighbours {
            for (a, la) in shapes.iter().enumerate() {
                for (b, lb) in shapes.iter().enumerate() {
                    if m == 0 && b <= a {
                        continue;
                    }
                    let gap = centre_line_distance(la, &lb.shifted_x(m as f64 * n.pitch_m));
                    if gap.is_nan() || gap <= side {
                        return Err(invalid(
                            &format!("network.loops[{b}]"),
                            format!(
                                "a loop {gap:.4} m from loop {a}{}",
                                if m == 0 {
                                    String::new()
                                } else {
                                    format!(" of the unit {m} pitches away")
                                }
                            ),
                            format!("{RULE_LOOPS}; here {side:.4} m"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    fn validate_sidewall_magnets(&self, n: &NetworkSpec) -> Result<(), CaseError> {
        let sidewalls = n.magnets_plane == "sidewalls";
        let y = match (sidewalls, n.magnets_y_m) {
            (true, Some(y)) => y,
            (false, None) => return Ok(()),
            (true, None) => {
                return Err(invalid("network.magnets_y_m", "not given", RULE_MAGNETS_Y))
            }
            (false, Some(y)) => return Err(invalid("network.magnets_y_m", y, RULE_MAGNETS_Y)),
        };
        let side = self.guideway.conductor_area_m2.sqrt();
        for l in n.loops.iter().filter(|l| l.plane != "horizontal") {
            let wall = l.center_m[1].abs();
            if y >= wall - side {
                return Err(invalid(
                    "network.magnets_y_m",
                    y,
                    format!("{RULE_MAGNETS_Y}; here < {:.4} m", wall - side),
                ));
            }
        }
        Ok(())
    }
}
