//! Every field of the case format, described once.
//!
//! [`FIELDS`] lists each field the reader accepts: its dotted path, type, unit, default, allowed
//! range, the rule it obeys against other fields, a one-line meaning and the report equation or
//! table it comes from. Three things are produced from this one table, so they cannot disagree:
//! - validation ([`Case::validate`](super::Case::validate)): every value is checked against its
//!   entry by [`Field::check_value`] and the message's "must be ..." is the entry's
//!   [`Field::allowed`] (or its [`Field::rule`] for the checks that involve other fields);
//! - `cases/REFERENCE.md` ([`reference_markdown`]);
//! - the JSON Schema `cases/schema.json` ([`json_schema`]), which editors (taplo / Even Better
//!   TOML) read through the first line `#:schema ./schema.json` of each shipped case.
//!
//! `tests/case_reference.rs` fails when the committed files differ from the generated ones;
//! `MAGLEV_REGENERATE=1 cargo test --release --test case_reference` rewrites them.
//!
//! The ranges are physical plausibility limits: wide enough for every shipped case and test,
//! narrow enough that no value inside them gives a subnormal, infinite or NaN intermediate or
//! a runaway computation through its own size (issue 21: `conductivity_s_m = 1e-310`,
//! `conductor_area_m2 = 5e-324` gave NaN with exit 0; 5e-5 m coils exhausted memory). Where a
//! bound is not obvious its reason is in the meaning. Subnormal numbers are refused in every
//! field, including those whose range contains 0.

use super::{Case, CaseError};
use serde_json::{json, Map, Value};

/// The alphabet of `name`, which names output folders (`reports/<command>/<name>/`): ASCII
/// letters, digits, `-`, `_` and `.`, starting with a letter or digit (so never `.`, `..`, a
/// hidden file or an option), at most [`NAME_MAX_LEN`] characters.
pub const NAME_ALPHABET: &str = "A-Z a-z 0-9 - _ ., the first a letter or digit";
/// Longest `name` (characters): a file-name component well inside every file system's 255.
pub const NAME_MAX_LEN: usize = 64;
/// The regular expression of [`NAME_ALPHABET`], for the schema (checked against
/// [`is_safe_name`] in the tests).
pub const NAME_PATTERN: &str = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$";
/// Most coil or magnet rows in a case.
pub const MAX_ROWS: usize = 8;
/// The degrees of freedom that may be free (`x` never is: the speed is held).
pub const FREE_DOF_NAMES: [&str; 5] = ["y", "z", "roll", "pitch", "yaw"];

/// `name` is a safe file-name component: see [`NAME_ALPHABET`].
pub fn is_safe_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphanumeric())
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        && name.len() <= NAME_MAX_LEN
}

/// The type of a field's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A non-negative TOML integer.
    Integer,
    /// A number (TOML float or integer).
    Float,
    /// `true` or `false`.
    Bool,
    /// Free text.
    Text,
    /// Text from the safe file-name alphabet ([`NAME_ALPHABET`]).
    FileName,
    /// An array of numbers, each in the field's range.
    Floats {
        /// Fewest entries.
        min_len: usize,
        /// Most entries.
        max_len: usize,
    },
    /// One name from a list.
    Choice {
        /// The names allowed.
        of: &'static [&'static str],
    },
    /// An array of tables (`[[path]]`), each with the keys of `columns` (their paths are
    /// `path.key`; messages name an entry `path[k].key`).
    Records {
        /// Fewest entries.
        min_len: usize,
        /// Most entries.
        max_len: usize,
        /// The keys of each table.
        columns: &'static [Field],
    },
    /// An array of distinct names from a list.
    Names {
        /// The names allowed.
        of: &'static [&'static str],
        /// Fewest entries.
        min_len: usize,
    },
}

/// The default of a field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Default {
    /// The field must be written.
    Required,
    /// The value (TOML text) taken when the field is not written.
    Value(&'static str),
    /// No value when not written; the text says when it is needed.
    Absent(&'static str),
}

/// A closed interval `[lo, hi]` of allowed values. Every bound is included: a positive
/// quantity has a positive lower bound of its own (open bounds at 0 let subnormal and
/// absurdly small values in).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Range {
    const fn closed(lo: f64, hi: f64) -> Option<Range> {
        Some(Range { lo, hi })
    }

    /// `x` is inside (finite and not subnormal are checked by the caller).
    pub fn contains(&self, x: f64) -> bool {
        x >= self.lo && x <= self.hi
    }

    /// `[0.05, 10]`, `[1e5, 1e10]`, or `1` when the interval is one point.
    pub fn text(&self) -> String {
        if self.lo == self.hi {
            return num(self.lo);
        }
        format!("[{}, {}]", num(self.lo), num(self.hi))
    }
}

/// A bound as written in messages and documentation: `0.05`, `100`, `1e10`, `1e-15`.
pub fn num(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A value as messages show it: as Rust prints it, in exponent form when very small or very
/// large (`5e-324`, not 324 digits).
pub fn shown(x: f64) -> String {
    if x.is_finite() && x != 0.0 && (x.abs() < 1e-4 || x.abs() >= 1e16) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A field's value in a parsed case, as [`Field::get`] reads it.
#[derive(Clone, Copy, Debug)]
pub enum Val<'a> {
    /// An integer field.
    Int(u64),
    /// A number field.
    Float(f64),
    /// A boolean field.
    Bool(bool),
    /// A text field.
    Text(&'a str),
    /// An array of numbers.
    Floats(&'a [f64]),
    /// An array of names.
    Names(&'a [String]),
    /// An array of tables: its length (the entries are checked by their section's rules).
    Records(usize),
    /// An optional field that is not given.
    Absent,
}

/// One case-file field.
#[derive(Clone, Copy)]
pub struct Field {
    /// Dotted path (`guideway.coil_length_m`); array entries are `path[k]` in messages.
    pub path: &'static str,
    /// Type of the value.
    pub kind: Kind,
    /// SI unit (`-` for none).
    pub unit: &'static str,
    /// Default when not written.
    pub default: Default,
    /// Allowed values of a number (of each entry of an array of numbers).
    pub range: Option<Range>,
    /// What the value must satisfy against other fields (checked after every field's own
    /// range; the message quotes this text).
    pub rule: Option<&'static str>,
    /// One-line meaning.
    pub meaning: &'static str,
    /// The report equation or table it comes from, empty when none.
    pub source: &'static str,
    /// Reads the value from a case.
    pub get: fn(&Case) -> Val<'_>,
}

impl PartialEq for Field {
    /// Fields are named by their paths.
    fn eq(&self, other: &Field) -> bool {
        self.path == other.path
    }
}

impl std::fmt::Debug for Field {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Field").field("path", &self.path).finish()
    }
}

/// A table of the case file.
#[derive(Clone, Copy, Debug)]
pub struct Section {
    /// Table name (`guideway`), empty for the top level.
    pub name: &'static str,
    /// Whether the table must be written.
    pub required: bool,
    /// One-line meaning.
    pub meaning: &'static str,
}

/// The tables of the case file, in file order.
pub const SECTIONS: [Section; 9] = [
    Section {
        name: "",
        required: true,
        meaning: "The format version, the name and a description, before the first table.",
    },
    Section {
        name: "guideway",
        required: true,
        meaning: "An endless row (or rows side by side) of identical rectangular loop coils in the plane z = 0; coil j is centred at x = j p, p = coil_length_m + coil_spacing_m.",
    },
    Section {
        name: "magnets",
        required: true,
        meaning: "A row of identical rectangular superconducting magnets (SCMs) centred on the body origin, repeated at each magnets.rows_y_m; magnet s sits at x_s = (s - (count-1)/2) pole_pitch_m.",
    },
    Section {
        name: "vehicle",
        required: true,
        meaning: "Rigid-body data of the vehicle; the pose is that of the body origin (in the magnet plane).",
    },
    Section {
        name: "propulsion",
        required: false,
        meaning: "Optional: the longitudinal motion (report Eq. 14): held speed (the default), constant thrust or a PI speed loop, and the aerodynamic drag; with any model but held the surge x is free.",
    },
    Section {
        name: "suspension",
        required: false,
        meaning: "Optional: a car body above the magnet-carrying vehicle (the bogie), joined to it by identical secondary suspension elements at elements_x_m (a spring and a damper per axis each); the magnetic forces act on the bogie, gravity on both, and the bogie's lift carries the total weight.",
    },
    Section {
        name: "operating",
        required: false,
        meaning: "Optional: the gap range searched for the equilibrium (lift = weight).",
    },
    Section {
        name: "numerics",
        required: false,
        meaning: "Optional: numerical tolerances and resolutions; the defaults are the tested values.",
    },
    Section {
        name: "network",
        required: false,
        meaning: NETWORK_MEANING,
    },
];

/// Rule of `guideway.coil_spacing_m`.
pub const RULE_COIL_SPACING: &str =
    ">= the conductor side sqrt(guideway.conductor_area_m2) (else neighbouring coils overlap)";
/// Rule of `guideway.conductor_area_m2`.
pub const RULE_CONDUCTOR_AREA: &str =
    "a square conductor narrower than the coil's shorter side: sqrt(conductor_area_m2) < min(coil_length_m, coil_width_m)";
/// Rule of `guideway.rows_y_m`.
pub const RULE_COIL_ROWS: &str = "increasing, coil rows must not overlap: each row at least coil_width_m + sqrt(conductor_area_m2) beyond the previous";
/// Rule of `magnets.rows_y_m`.
pub const RULE_MAGNET_ROWS: &str =
    "increasing, magnet rows must not overlap: each row at least magnets.width_m beyond the previous";
/// Rule of `magnets.pole_pitch_m`.
pub const RULE_POLE_PITCH: &str =
    ">= magnets.length_m when count > 1 (else neighbouring magnets overlap)";
/// Rule of `vehicle.free_dofs`.
pub const RULE_FREE_DOFS: &str = "a translation (y, z) unless vehicle.inertia_kg_m2 is given";
/// Rule of the speed-loop fields of `propulsion`.
pub const RULE_CONTROLLER: &str = "given only with model = \"speed_control\", which needs bandwidth_hz (and optionally damping_ratio) or both gains, not both ways";
/// Rule of `propulsion.thrust_limit_n`.
pub const RULE_THRUST_LIMIT: &str =
    "only with model = \"speed_control\", and above the drag at the operating point";
/// Rule of `suspension.body_free_dofs`.
pub const RULE_BODY_DOFS: &str = "roll and pitch only with suspension.body_inertia_kg_m2";
/// Rule of `suspension.between`.
pub const RULE_BETWEEN: &str = "two different bodies: an element cannot join a body to itself";
/// Rule of `suspension.spring_n_m`.
pub const RULE_BODY_SPRING: &str =
    "spring_n_m[2] > 0 when the body's z is free (the springs carry its weight)";
/// Rule of `suspension.bogies`.
pub const RULE_BOGIES: &str = "\"one\", or \"per_row\" with two or more magnet rows placed symmetrically about y = 0 (y_r = -y_(n-1-r)) over coil rows at the same y, the speed held (propulsion.model = \"held\"), the centre of mass at the bogie origin and the flat coil guideway (no [network])";
/// Rule of `operating.gap_min_m`.
pub const RULE_GAP_MIN: &str = "> half the conductor side, 0.5 sqrt(guideway.conductor_area_m2) (else the magnets would overlap the coils)";
/// Rule of `operating.gap_max_m`.
pub const RULE_GAP_MAX: &str = "> operating.gap_min_m";

/// Every field the reader accepts, in file order (top level, then each [`SECTIONS`] table).
pub const FIELDS: &[Field] = &[
    Field {
        path: "version",
        kind: Kind::Integer,
        unit: "-",
        default: Default::Required,
        range: Range::closed(1.0, 1.0),
        rule: None,
        meaning: "Case-file format version; this program reads version 1.",
        source: "",
        get: |c| Val::Int(c.version.into()),
    },
    Field {
        path: "name",
        kind: Kind::FileName,
        unit: "-",
        default: Default::Required,
        range: None,
        rule: None,
        meaning: "Short identifier: names the output folder reports/<command>/<name>/ and titles the figures.",
        source: "",
        get: |c| Val::Text(&c.name),
    },
    Field {
        path: "description",
        kind: Kind::Text,
        unit: "-",
        default: Default::Value("\"\""),
        range: None,
        rule: None,
        meaning: "Free text shown in reports.",
        source: "",
        get: |c| Val::Text(&c.description),
    },
    Field {
        path: "guideway.coil_length_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Required,
        range: Range::closed(0.05, 10.0),
        rule: None,
        meaning: "Coil side along the track, at the conductor centre line. At least 5 cm: the coils under a magnet grow as 1/length (5e-5 m coils exhausted memory).",
        source: "report Table 1 (0.5 m; 0.4 m for Figures 13-15)",
        get: |c| Val::Float(c.guideway.coil_length_m),
    },
    Field {
        path: "guideway.coil_width_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Required,
        range: Range::closed(0.05, 10.0),
        rule: None,
        meaning: "Coil side across the track, at the conductor centre line.",
        source: "report Table 1 (0.5 m)",
        get: |c| Val::Float(c.guideway.coil_width_m),
    },
    Field {
        path: "guideway.coil_spacing_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Required,
        range: Range::closed(0.0, 10.0),
        rule: Some(RULE_COIL_SPACING),
        meaning: "Clear space between neighbouring coils along the track (centre lines); coil pitch p = coil_length_m + coil_spacing_m.",
        source: "report Table 1 (pitch 0.6 m)",
        get: |c| Val::Float(c.guideway.coil_spacing_m),
    },
    Field {
        path: "guideway.conductor_area_m2",
        kind: Kind::Float,
        unit: "m²",
        default: Default::Required,
        range: Range::closed(1e-6, 0.25),
        rule: Some(RULE_CONDUCTOR_AREA),
        meaning: "Conductor cross-section, taken as a square (GMD 0.44705 x side) for the self inductance; R = 2(l + w)/(σ A). From 1 mm² to a 0.5 m square.",
        source: "report Table 1 (80 cm²)",
        get: |c| Val::Float(c.guideway.conductor_area_m2),
    },
    Field {
        path: "guideway.conductivity_s_m",
        kind: Kind::Float,
        unit: "S/m",
        default: Default::Required,
        range: Range::closed(1e5, 1e10),
        rule: None,
        meaning: "Conductor conductivity σ; R = 2(l + w)/(σ A). From below any metal (stainless steel 1.4e6) to above pure aluminium at 20 K.",
        source: "report Table 1 (3.0e7)",
        get: |c| Val::Float(c.guideway.conductivity_s_m),
    },
    Field {
        path: "guideway.coupling",
        kind: Kind::Bool,
        unit: "-",
        default: Default::Value("true"),
        range: None,
        rule: None,
        meaning: "Include the mutual inductances L_m between coils of a row (kept while abs(L_m) >= numerics.coupling_tolerance L0).",
        source: "report Eqs. 13-19 (coil circuits)",
        get: |c| Val::Bool(c.guideway.coupling),
    },
    Field {
        path: "guideway.close_conductors",
        kind: Kind::Bool,
        unit: "-",
        default: Default::Value("false"),
        range: None,
        rule: None,
        meaning: "Neighbour mutual inductances L_m averaged over the square conductor sections (bars, module network::close) instead of taken between the centre-line filaments: the nearest neighbours of the report's coils are 1.06 cm apart for 8.9 cm conductors (L_1 -60.25 nH at the centre lines, -61.76 nH averaged). The coil-magnet fluxes stay filament ones.",
        source: "issue 18 (close conductors); default false keeps the report model's filament mutuals",
        get: |c| Val::Bool(c.guideway.close_conductors),
    },
    Field {
        path: "guideway.rows_y_m",
        kind: Kind::Floats {
            min_len: 1,
            max_len: MAX_ROWS,
        },
        unit: "m",
        default: Default::Value("[0.0]"),
        range: Range::closed(-100.0, 100.0),
        rule: Some(RULE_COIL_ROWS),
        meaning: "Lateral positions y of identical coil rows, not coupled to each other magnetically. Up to ±100 m: far-apart rows are how the tests decouple them.",
        source: "",
        get: |c| Val::Floats(&c.guideway.rows_y_m),
    },
    Field {
        path: "magnets.count",
        kind: Kind::Integer,
        unit: "-",
        default: Default::Required,
        range: Range::closed(1.0, 64.0),
        rule: None,
        meaning: "Number of magnets in each row.",
        source: "report Table 1 (2; Figure 12: 1)",
        get: |c| Val::Int(c.magnets.count as u64),
    },
    Field {
        path: "magnets.length_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Required,
        range: Range::closed(0.05, 20.0),
        rule: None,
        meaning: "Magnet side along the track (filament centre line).",
        source: "report Table 1 (1.5 m)",
        get: |c| Val::Float(c.magnets.length_m),
    },
    Field {
        path: "magnets.width_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Required,
        range: Range::closed(0.05, 10.0),
        rule: None,
        meaning: "Magnet side across the track (filament centre line).",
        source: "report Table 1 (0.5 m)",
        get: |c| Val::Float(c.magnets.width_m),
    },
    Field {
        path: "magnets.mmf_a",
        kind: Kind::Float,
        unit: "A",
        default: Default::Required,
        range: Range::closed(1e3, 1e8),
        rule: None,
        meaning: "Magnetomotive force of each magnet (ampere-turns).",
        source: "report Table 1 (200 kA-turn)",
        get: |c| Val::Float(c.magnets.mmf_a),
    },
    Field {
        path: "magnets.pole_pitch_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Required,
        range: Range::closed(0.05, 50.0),
        rule: Some(RULE_POLE_PITCH),
        meaning: "Centre-to-centre distance of consecutive magnets.",
        source: "not in the report: 1.8 m, see ARCHITECTURE.md (unstated parameters)",
        get: |c| Val::Float(c.magnets.pole_pitch_m),
    },
    Field {
        path: "magnets.alternating",
        kind: Kind::Bool,
        unit: "-",
        default: Default::Value("true"),
        range: None,
        rule: None,
        meaning: "Consecutive magnets of opposite polarity, (-1)^s mmf_a.",
        source: "report Eq. 12",
        get: |c| Val::Bool(c.magnets.alternating),
    },
    Field {
        path: "magnets.rows_y_m",
        kind: Kind::Floats {
            min_len: 1,
            max_len: MAX_ROWS,
        },
        unit: "m",
        default: Default::Value("[0.0]"),
        range: Range::closed(-100.0, 100.0),
        rule: Some(RULE_MAGNET_ROWS),
        meaning: "Lateral positions y (body frame) at which the row of count magnets is repeated.",
        source: "",
        get: |c| Val::Floats(&c.magnets.rows_y_m),
    },
    Field {
        path: "vehicle.mass_kg",
        kind: Kind::Float,
        unit: "kg",
        default: Default::Required,
        range: Range::closed(1.0, 1e9),
        rule: None,
        meaning: "Total mass; weight = mass_kg gravity_m_s2. Up to 1e9 kg (and g up to 1000 m/s²) on purpose: tests/hardening.rs drops such a vehicle onto the coils.",
        source: "report Table 1 (6000 kg)",
        get: |c| Val::Float(c.vehicle.mass_kg),
    },
    Field {
        path: "vehicle.center_of_mass_m",
        kind: Kind::Floats {
            min_len: 3,
            max_len: 3,
        },
        unit: "m",
        default: Default::Value("[0.0, 0.0, 0.0]"),
        range: Range::closed(-10.0, 10.0),
        rule: None,
        meaning: "Centre of mass (x, y, z) in the body frame (origin in the magnet plane); z > 0 lowers the roll and pitch stiffness by m g z.",
        source: "",
        get: |c| Val::Floats(&c.vehicle.center_of_mass_m),
    },
    Field {
        path: "vehicle.inertia_kg_m2",
        kind: Kind::Floats {
            min_len: 3,
            max_len: 3,
        },
        unit: "kg m²",
        default: Default::Absent("none: needed when a rotation is free"),
        range: Range::closed(1.0, 1e12),
        rule: None,
        meaning: "Principal moments of inertia (Jx, Jy, Jz) about the centre of mass.",
        source: "",
        get: |c| match &c.vehicle.inertia_kg_m2 {
            Some(j) => Val::Floats(j),
            None => Val::Absent,
        },
    },
    Field {
        path: "vehicle.free_dofs",
        kind: Kind::Names {
            of: &FREE_DOF_NAMES,
            min_len: 1,
        },
        unit: "-",
        default: Default::Value("[\"z\"]"),
        range: None,
        rule: Some(RULE_FREE_DOFS),
        meaning: "Degrees of freedom that move, each named once; x is not listed here: it is free when propulsion.model is not held.",
        source: "report: z only",
        get: |c| Val::Names(&c.vehicle.free_dofs),
    },
    Field {
        path: "vehicle.added_damping_n_s_m",
        kind: Kind::Float,
        unit: "N s/m",
        default: Default::Value("0.0"),
        range: Range::closed(0.0, 1e9),
        rule: None,
        meaning: "Added viscous damping on the vertical motion (e.g. a secondary suspension).",
        source: "",
        get: |c| Val::Float(c.vehicle.added_damping_n_s_m),
    },
    Field {
        path: "vehicle.gravity_m_s2",
        kind: Kind::Float,
        unit: "m/s²",
        default: Default::Value("9.81"),
        range: Range::closed(0.0, 1000.0),
        rule: None,
        meaning: "Gravitational acceleration.",
        source: "",
        get: |c| Val::Float(c.vehicle.gravity_m_s2),
    },
    Field {
        path: "propulsion.model",
        kind: Kind::Choice {
            of: &crate::case::PROPULSION_MODELS,
        },
        unit: "-",
        default: Default::Value("\"held\""),
        range: None,
        rule: None,
        meaning: "held: the speed is held (ideal propulsion, x not free); constant_thrust: F_p = the mean drag at the operating point; speed_control: F_p from a PI loop on the speed error.",
        source: "report Eq. 14 (the report's study holds the speed)",
        get: |c| Val::Text(&c.propulsion.model),
    },
    Field {
        path: "propulsion.bandwidth_hz",
        kind: Kind::Float,
        unit: "Hz",
        default: Default::Absent("none: speed_control needs it or both gains"),
        range: Range::closed(1e-4, 1e4),
        rule: Some(RULE_CONTROLLER),
        meaning: "Speed loop: natural frequency f_c of the closed loop m dv/dt = -k_p dv - k_i dx; k_i = m (2 pi f_c)^2, k_p = 2 zeta_c m (2 pi f_c).",
        source: "",
        get: |c| opt(&c.propulsion.bandwidth_hz),
    },
    Field {
        path: "propulsion.damping_ratio",
        kind: Kind::Float,
        unit: "-",
        default: Default::Absent("0.7071 (1/sqrt 2) with bandwidth_hz"),
        range: Range::closed(1e-3, 100.0),
        rule: Some(RULE_CONTROLLER),
        meaning: "Speed loop: damping ratio zeta_c of the closed loop.",
        source: "",
        get: |c| opt(&c.propulsion.damping_ratio),
    },
    Field {
        path: "propulsion.proportional_gain_n_s_m",
        kind: Kind::Float,
        unit: "N s/m",
        default: Default::Absent("none: from bandwidth_hz"),
        range: Range::closed(0.0, 1e12),
        rule: Some(RULE_CONTROLLER),
        meaning: "Speed loop given by its gains instead of its bandwidth: proportional gain k_p.",
        source: "",
        get: |c| opt(&c.propulsion.proportional_gain_n_s_m),
    },
    Field {
        path: "propulsion.integral_gain_n_m",
        kind: Kind::Float,
        unit: "N/m",
        default: Default::Absent("none: from bandwidth_hz"),
        range: Range::closed(0.0, 1e15),
        rule: Some(RULE_CONTROLLER),
        meaning: "Speed loop given by its gains instead of its bandwidth: integral gain k_i.",
        source: "",
        get: |c| opt(&c.propulsion.integral_gain_n_m),
    },
    Field {
        path: "propulsion.thrust_limit_n",
        kind: Kind::Float,
        unit: "N",
        default: Default::Absent("none: unlimited"),
        range: Range::closed(1.0, 1e9),
        rule: Some(RULE_THRUST_LIMIT),
        meaning: "Speed loop: largest thrust magnitude F_max; the integrator stops while the thrust is at the limit (anti-windup).",
        source: "",
        get: |c| opt(&c.propulsion.thrust_limit_n),
    },
    Field {
        path: "propulsion.aero_drag_n_s2_m2",
        kind: Kind::Float,
        unit: "N s²/m²",
        default: Default::Value("0.0"),
        range: Range::closed(0.0, 1e4),
        rule: None,
        meaning: "Aerodynamic drag coefficient k_ad = 0.5 rho C_d A: F_ad = k_ad v^2 (for example 0.5 * 1.2 kg/m^3 * 0.3 * 10 m^2 = 1.8). Acts on a free surge; with held the propulsion supplies it.",
        source: "report Eq. 14 (F_ad)",
        get: |c| Val::Float(c.propulsion.aero_drag_n_s2_m2),
    },
    Field {
        path: "suspension.body_mass_kg",
        kind: Kind::Float,
        unit: "kg",
        default: Default::Required,
        range: Range::closed(1.0, 1e7),
        rule: None,
        meaning: "Mass of the car body (required in the section: a body has mass).",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Float(s.body_mass_kg),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.body_inertia_kg_m2",
        kind: Kind::Floats {
            min_len: 3,
            max_len: 3,
        },
        unit: "kg m²",
        default: Default::Absent("none: needed when the body's pitch is free"),
        range: Range::closed(1.0, 1e12),
        rule: None,
        meaning: "Principal moments of inertia (Jx, Jy, Jz) of the car body about its centre of mass.",
        source: "",
        get: |c| match c.suspension.as_ref().and_then(|s| s.body_inertia_kg_m2.as_ref()) {
            Some(j) => Val::Floats(j),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.body_free_dofs",
        kind: Kind::Names {
            of: &crate::case::BODY_DOF_NAMES,
            min_len: 1,
        },
        unit: "-",
        default: Default::Value("[\"z\"]"),
        range: None,
        rule: Some(RULE_BODY_DOFS),
        meaning: "Degrees of freedom of the car body (its centre of mass), each named once.",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Names(&s.body_free_dofs),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.between",
        kind: Kind::Names {
            of: &crate::case::BODY_NAMES,
            min_len: 2,
        },
        unit: "-",
        default: Default::Value("[\"bogie\", \"body\"]"),
        range: None,
        rule: Some(RULE_BETWEEN),
        meaning: "The two bodies each element joins (bogie: the magnet-carrying vehicle of [vehicle]; body: the car body); the force acts on both with opposite signs.",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Names(&s.between),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.elements_x_m",
        kind: Kind::Floats {
            min_len: 1,
            max_len: MAX_ROWS,
        },
        unit: "m",
        default: Default::Value("[0.0]"),
        range: Range::closed(-100.0, 100.0),
        rule: None,
        meaning: "Longitudinal position of each element (on both bodies, y = 0): one entry per element.",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Floats(&s.elements_x_m),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.bogie_point_z_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Value("0.0"),
        range: Range::closed(-10.0, 10.0),
        rule: None,
        meaning: "Height of the attachment points above the bogie origin (the magnet plane).",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Float(s.bogie_point_z_m),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.body_point_z_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Value("0.0"),
        range: Range::closed(-10.0, 10.0),
        rule: None,
        meaning: "Height of the attachment points relative to the car body's centre of mass (negative: below it).",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Float(s.body_point_z_m),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.spring_n_m",
        kind: Kind::Floats {
            min_len: 3,
            max_len: 3,
        },
        unit: "N/m",
        default: Default::Required,
        range: Range::closed(0.0, 1e10),
        rule: Some(RULE_BODY_SPRING),
        meaning: "Spring rates (k_x, k_y, k_z) of each element on the relative displacement of its two points.",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Floats(&s.spring_n_m),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.damper_n_s_m",
        kind: Kind::Floats {
            min_len: 3,
            max_len: 3,
        },
        unit: "N s/m",
        default: Default::Value("[0.0, 0.0, 0.0]"),
        range: Range::closed(0.0, 1e9),
        rule: None,
        meaning: "Damper rates (c_x, c_y, c_z) of each element on the relative velocity of its two points; dissipates c |dv|^2.",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Floats(&s.damper_n_s_m),
            None => Val::Absent,
        },
    },
    Field {
        path: "suspension.bogies",
        kind: Kind::Choice {
            of: &crate::case::BOGIE_LAYOUTS,
        },
        unit: "-",
        default: Default::Value("\"one\""),
        range: None,
        rule: Some(RULE_BOGIES),
        meaning: "one: one bogie (the vehicle of [vehicle]) carries every magnet row; per_row: each magnet row rides on its own bogie (mass, inertia and free dofs of [vehicle] each, origin at the row centre), every element repeated on each bogie at the row's y on the car body.",
        source: "",
        get: |c| match &c.suspension {
            Some(s) => Val::Text(&s.bogies),
            None => Val::Absent,
        },
    },
    Field {
        path: "operating.gap_min_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Value("0.05"),
        range: Range::closed(1e-3, 2.0),
        rule: Some(RULE_GAP_MIN),
        meaning: "Smallest gap (magnet filament plane to coil filament plane) searched for the equilibrium.",
        source: "",
        get: |c| Val::Float(c.operating.gap_min_m),
    },
    Field {
        path: "operating.gap_max_m",
        kind: Kind::Float,
        unit: "m",
        default: Default::Value("0.5"),
        range: Range::closed(1e-3, 2.0),
        rule: Some(RULE_GAP_MAX),
        meaning: "Largest gap searched for the equilibrium.",
        source: "",
        get: |c| Val::Float(c.operating.gap_max_m),
    },
    Field {
        path: "numerics.window_tolerance",
        kind: Kind::Float,
        unit: "-",
        default: Default::Value("1e-9"),
        range: Range::closed(1e-15, 1e-2),
        rule: None,
        meaning: "A coil's influence is neglected where its squared flux falls below this fraction of its peak (sets the coil window).",
        source: "",
        get: |c| Val::Float(c.numerics.window_tolerance),
    },
    Field {
        path: "numerics.coupling_tolerance",
        kind: Kind::Float,
        unit: "-",
        default: Default::Value("1e-5"),
        range: Range::closed(1e-9, 1e-1),
        rule: None,
        meaning: "Neighbour mutual inductances are kept while abs(L_m) >= coupling_tolerance L0 (1e-5: 15 neighbours for Table 1).",
        source: "",
        get: |c| Val::Float(c.numerics.coupling_tolerance),
    },
    Field {
        path: "numerics.samples_per_period",
        kind: Kind::Integer,
        unit: "-",
        default: Default::Value("64"),
        range: Range::closed(8.0, 4096.0),
        rule: None,
        meaning: "Time samples per coil period in the steady-state pulse.",
        source: "",
        get: |c| Val::Int(c.numerics.samples_per_period as u64),
    },
    // The `[network]` block (guideway coil circuits): its entries live in `super::network`.
    super::network::FIELD_PITCH,
    super::network::FIELD_NODES,
    super::network::FIELD_MAGNETS_PLANE,
    super::network::FIELD_MAGNETS_Y,
    super::network::FIELD_MAGNETS_PAIRING,
    super::network::FIELD_CLOSE,
    super::network::FIELD_LOOPS,
    super::network::FIELD_BRANCHES,
];

/// Meaning of the `[network]` section.
const NETWORK_MEANING: &str = super::network::SECTION_MEANING;

/// An optional number as [`Field::get`] reads it.
fn opt(x: &Option<f64>) -> Val<'_> {
    match x {
        Some(x) => Val::Float(*x),
        None => Val::Absent,
    }
}

/// The entry of `path` (`guideway.rows_y_m[1]` finds `guideway.rows_y_m`).
pub fn field(path: &str) -> Option<&'static Field> {
    let base = path.split('[').next().unwrap_or(path);
    FIELDS.iter().find(|f| f.path == base)
}

/// A field's value outside what it allows (the origin, file and line, added by the caller).
pub(super) fn invalid(field: &str, value: impl ToString, allowed: impl Into<String>) -> CaseError {
    CaseError::Invalid {
        origin: String::new(),
        field: field.to_string(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

impl Field {
    /// What the field's own entry allows, as the messages and the reference say it.
    pub fn allowed(&self) -> String {
        let range = self.range.map(|r| r.text()).unwrap_or_default();
        match self.kind {
            Kind::Integer if self.range.is_some_and(|r| r.lo == r.hi) => range,
            Kind::Integer => format!("an integer in {range}"),
            Kind::Float => format!("a finite number in {range}"),
            Kind::Bool => "true or false".into(),
            Kind::Text => "any text".into(),
            Kind::FileName => format!(
                "1 to {NAME_MAX_LEN} characters from {NAME_ALPHABET} (it names output folders)"
            ),
            Kind::Floats { min_len, max_len } => {
                let count = if min_len == max_len {
                    format!("{min_len}")
                } else {
                    format!("{min_len} to {max_len}")
                };
                format!("a list of {count} finite numbers, each in {range}")
            }
            Kind::Names { of, min_len } => format!(
                "a list of at least {min_len} distinct names from {}",
                of.join(", ")
            ),
            Kind::Choice { of } => format!("one of {}", of.join(", ")),
            Kind::Records {
                min_len, max_len, ..
            } => format!(
                "a list of {min_len} to {max_len} tables [[{}]], each with the keys of its table below",
                self.path
            ),
        }
    }

    /// The allowed range of a number, as messages say it: "a finite number in [a, b]".
    fn number_allowed(&self) -> String {
        match self.kind {
            Kind::Integer => self.allowed(),
            _ => format!(
                "a finite number in {}",
                self.range.map(|r| r.text()).unwrap_or_default()
            ),
        }
    }

    /// Check one number (`at` names it: the path, or `path[k]` for an array entry).
    fn check_number(&self, at: &str, x: f64) -> Result<(), CaseError> {
        let Some(range) = self.range else {
            return Ok(());
        };
        if !x.is_finite() || !range.contains(x) {
            return Err(invalid(at, shown(x), self.number_allowed()));
        }
        if x.is_subnormal() {
            return Err(invalid(
                at,
                shown(x),
                format!("{}, not subnormal", self.number_allowed()),
            ));
        }
        Ok(())
    }

    /// Check the value `v` of this field against its own entry (type details, length, range);
    /// the rules involving other fields are checked by the caller.
    pub fn check_value(&self, v: Val<'_>) -> Result<(), CaseError> {
        self.check_at(self.path, v)
    }

    /// As [`Field::check_value`] with the value named `path` in messages (an entry of an array
    /// of tables: `network.loops[2].length_m`).
    pub fn check_at(&self, path: &str, v: Val<'_>) -> Result<(), CaseError> {
        match (self.kind, v) {
            (
                Kind::Records {
                    min_len, max_len, ..
                },
                Val::Records(n),
            ) if n < min_len || n > max_len => Err(invalid(
                path,
                format!("a list of {n} tables"),
                self.allowed(),
            )),
            (_, Val::Absent) => Ok(()),
            (Kind::Integer, Val::Int(i)) => {
                let r = self.range.expect("integer fields have a range");
                if (i as f64) < r.lo || (i as f64) > r.hi {
                    Err(invalid(path, i, self.allowed()))
                } else {
                    Ok(())
                }
            }
            (Kind::Float, Val::Float(x)) => self.check_number(path, x),
            (Kind::FileName, Val::Text(s)) if !is_safe_name(s) => {
                Err(invalid(path, format!("{s:?}"), self.allowed()))
            }
            (Kind::Floats { min_len, max_len }, Val::Floats(xs)) => {
                if xs.len() < min_len || xs.len() > max_len {
                    return Err(invalid(
                        path,
                        format!("a list of {} values", xs.len()),
                        self.allowed(),
                    ));
                }
                for (k, x) in xs.iter().enumerate() {
                    self.check_number(&format!("{path}[{k}]"), *x)?;
                }
                Ok(())
            }
            (Kind::Choice { of }, Val::Text(name)) if !of.contains(&name) => {
                Err(invalid(path, format!("{name:?}"), self.allowed()))
            }
            (Kind::Names { of, min_len }, Val::Names(names)) => {
                if names.len() < min_len {
                    return Err(invalid(path, "[]", self.allowed()));
                }
                let one_of = format!("one of {}", of.join(", "));
                for (k, name) in names.iter().enumerate() {
                    let at = format!("{path}[{k}]");
                    let shown = format!("{name:?}");
                    if name == "x" && path == "vehicle.free_dofs" {
                        return Err(invalid(
                            &at,
                            shown,
                            format!("{one_of} (x is free when propulsion.model is not \"held\")"),
                        ));
                    }
                    if !of.contains(&name.as_str()) {
                        return Err(invalid(&at, shown, one_of));
                    }
                    if names[..k].contains(name) {
                        let why = if path == "suspension.between" {
                            RULE_BETWEEN
                        } else {
                            "a name not already listed"
                        };
                        return Err(invalid(&at, shown, why));
                    }
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

/// Escape `|` for a Markdown table cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

fn kind_text(kind: Kind) -> &'static str {
    match kind {
        Kind::Integer => "integer",
        Kind::Float => "number",
        Kind::Bool => "boolean",
        Kind::Text | Kind::FileName | Kind::Choice { .. } => "string",
        Kind::Floats { .. } => "array of numbers",
        Kind::Names { .. } => "array of strings",
        Kind::Records { .. } => "array of tables",
    }
}

fn default_text(d: Default) -> String {
    match d {
        Default::Required => "required".into(),
        Default::Value(v) => format!("`{v}`"),
        Default::Absent(why) => why.into(),
    }
}

/// `cases/REFERENCE.md`: every field of the case format, generated from [`FIELDS`].
pub fn reference_markdown() -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "# Case-file reference (format version {})\n\n",
        super::CASE_VERSION
    ));
    out.push_str(
        "<!-- Generated from src/case/fields.rs; do not edit. Regenerate with\n     \
         MAGLEV_REGENERATE=1 cargo test --release --test case_reference -->\n\n",
    );
    out.push_str(
        "A case is a TOML file describing one guideway and vehicle (see the shipped cases in this \
         folder). Keys carry their SI unit (`_m`, `_m2`, `_kg`, `_a`, `_s_m`); unknown keys are \
         errors. Every number must be finite, not subnormal and inside the range below; \
         `maglev-damping check CASE` validates a case and prints the quantities derived from it \
         (coil pitch, R, L, time constant, magnet layout, total MMF, mass, weight, gap range). A \
         bad case exits with code 2 and one message naming the field, the value, what is allowed \
         and the line. Lengths are at conductor / filament centre lines.\n\n\
         Editors that read JSON Schemas (taplo, Even Better TOML) check cases against \
         [`schema.json`](schema.json) when the first line of the case is `#:schema ./schema.json`.\n\n",
    );
    out.push_str(&format!(
        "`name` must be 1 to {NAME_MAX_LEN} characters from {NAME_ALPHABET}: it names the \
         output folder `reports/<command>/<name>/`, so it can never leave it.\n\n"
    ));
    for s in SECTIONS {
        if s.name.is_empty() {
            out.push_str("## Top level\n\n");
        } else {
            let req = if s.required { "required" } else { "optional" };
            out.push_str(&format!("## `[{}]` ({req})\n\n", s.name));
        }
        out.push_str(&format!("{}\n\n", s.meaning));
        out.push_str("| field | type | unit | default | allowed | meaning | source |\n");
        out.push_str("|---|---|---|---|---|---|---|\n");
        for f in FIELDS.iter().filter(|f| section_of(f.path) == s.name) {
            let key = f.path.rsplit('.').next().unwrap_or(f.path);
            let mut allowed = f.allowed();
            if let Some(rule) = f.rule {
                allowed.push_str("; ");
                allowed.push_str(rule);
            }
            out.push_str(&format!(
                "| `{key}` | {} | {} | {} | {} | {} | {} |\n",
                kind_text(f.kind),
                f.unit,
                cell(&default_text(f.default)),
                cell(&allowed),
                cell(f.meaning),
                if f.source.is_empty() {
                    "–".to_string()
                } else {
                    cell(f.source)
                },
            ));
        }
        out.push('\n');
        for f in FIELDS.iter().filter(|f| section_of(f.path) == s.name) {
            if let Kind::Records { columns, .. } = f.kind {
                records_markdown(&mut out, f.path, columns);
            }
        }
    }
    out
}

/// The keys of each table of an array of tables `[[path]]`, as a reference table.
fn records_markdown(out: &mut String, path: &str, columns: &[Field]) {
    out.push_str(&format!("### `[[{path}]]` entries\n\n"));
    out.push_str("| key | type | unit | default | allowed | meaning | source |\n");
    out.push_str("|---|---|---|---|---|---|---|\n");
    for c in columns {
        let key = c.path.rsplit('.').next().unwrap_or(c.path);
        let mut allowed = c.allowed();
        if let Some(rule) = c.rule {
            allowed.push_str("; ");
            allowed.push_str(rule);
        }
        out.push_str(&format!(
            "| `{key}` | {} | {} | {} | {} | {} | {} |\n",
            kind_text(c.kind),
            c.unit,
            cell(&default_text(c.default)),
            cell(&allowed),
            cell(c.meaning),
            if c.source.is_empty() {
                "–".to_string()
            } else {
                cell(c.source)
            },
        ));
    }
    out.push('\n');
}

/// The table of a dotted path, empty for the top level.
fn section_of(path: &str) -> &str {
    path.rsplit_once('.').map(|(s, _)| s).unwrap_or("")
}

/// The JSON value of a default's TOML text.
fn default_json(text: &str) -> Value {
    let doc: toml::Table = toml::from_str(&format!("v = {text}")).expect("defaults are TOML");
    serde_json::to_value(&doc["v"]).expect("defaults are plain values")
}

fn number_schema(range: Option<Range>, integer: bool) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert(
        "type".into(),
        json!(if integer { "integer" } else { "number" }),
    );
    if let Some(r) = range {
        m.insert("minimum".into(), json!(r.lo));
        m.insert("maximum".into(), json!(r.hi));
        if !integer && r.contains(0.0) {
            // Not subnormal: no x with 0 < |x| < f64::MIN_POSITIVE.
            m.insert(
                "not".into(),
                json!({
                    "exclusiveMinimum": -f64::MIN_POSITIVE,
                    "exclusiveMaximum": f64::MIN_POSITIVE,
                    "not": { "const": 0 },
                }),
            );
        }
    }
    m
}

fn field_schema(f: &Field) -> Value {
    let mut m = match f.kind {
        Kind::Integer => number_schema(f.range, true),
        Kind::Float => number_schema(f.range, false),
        Kind::Bool => Map::from_iter([("type".into(), json!("boolean"))]),
        Kind::Text => Map::from_iter([("type".into(), json!("string"))]),
        Kind::FileName => Map::from_iter([
            ("type".into(), json!("string")),
            ("pattern".into(), json!(NAME_PATTERN)),
        ]),
        Kind::Floats { min_len, max_len } => Map::from_iter([
            ("type".into(), json!("array")),
            ("items".into(), Value::Object(number_schema(f.range, false))),
            ("minItems".into(), json!(min_len)),
            ("maxItems".into(), json!(max_len)),
        ]),
        Kind::Choice { of } => {
            Map::from_iter([("type".into(), json!("string")), ("enum".into(), json!(of))])
        }
        Kind::Names { of, min_len } => Map::from_iter([
            ("type".into(), json!("array")),
            ("items".into(), json!({ "type": "string", "enum": of })),
            ("minItems".into(), json!(min_len)),
            ("uniqueItems".into(), json!(true)),
        ]),
        Kind::Records {
            min_len,
            max_len,
            columns,
        } => {
            let mut props = Map::new();
            let mut required = Vec::new();
            for c in columns {
                let key = c.path.rsplit('.').next().unwrap_or(c.path);
                props.insert(key.into(), field_schema(c));
                if c.default == Default::Required {
                    required.push(json!(key));
                }
            }
            Map::from_iter([
                ("type".into(), json!("array")),
                (
                    "items".into(),
                    json!({
                        "type": "object",
                        "additionalProperties": false,
                        "required": required,
                        "properties": props,
                    }),
                ),
                ("minItems".into(), json!(min_len)),
                ("maxItems".into(), json!(max_len)),
            ])
        }
    };
    let mut text = f.meaning.to_string();
    if f.unit != "-" {
        text.push_str(&format!(" Unit: {}.", f.unit));
    }
    text.push_str(&format!(" Allowed: {}", f.allowed()));
    if let Some(rule) = f.rule {
        text.push_str(&format!("; {rule}"));
    }
    text.push('.');
    if !f.source.is_empty() {
        text.push_str(&format!(" Source: {}.", f.source));
    }
    m.insert("description".into(), json!(text));
    if let Default::Value(v) = f.default {
        m.insert("default".into(), default_json(v));
    }
    Value::Object(m)
}

/// `cases/schema.json`: the JSON Schema (draft-07, what taplo reads) of the case format,
/// generated from [`SECTIONS`] and [`FIELDS`]. It checks types, ranges, array lengths, names
/// and unknown keys; the rules between fields ([`Field::rule`]) are left to the program.
pub fn json_schema() -> Value {
    let mut tables = Vec::new();
    for s in SECTIONS {
        let mut props = Map::new();
        let mut required = Vec::new();
        for f in FIELDS.iter().filter(|f| section_of(f.path) == s.name) {
            let key = f.path.rsplit('.').next().unwrap_or(f.path);
            props.insert(key.into(), field_schema(f));
            if f.default == Default::Required {
                required.push(json!(key));
            }
        }
        tables.push((s, props, required));
    }
    let (top, mut root_props, mut root_required) = tables.remove(0);
    for (s, props, required) in tables {
        root_props.insert(
            s.name.into(),
            json!({
                "type": "object",
                "description": s.meaning,
                "additionalProperties": false,
                "required": required,
                "properties": props,
            }),
        );
        if s.required {
            root_required.push(json!(s.name));
        }
    }
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": format!("maglev-damping case file, format version {}", super::CASE_VERSION),
        "description": format!("{} Generated from src/case/fields.rs; see cases/REFERENCE.md.", top.meaning),
        "type": "object",
        "additionalProperties": false,
        "required": root_required,
        "properties": root_props,
    })
}

/// [`json_schema`] as the committed text (pretty, final newline).
pub fn json_schema_text() -> String {
    let mut text = serde_json::to_string_pretty(&json_schema()).expect("a JSON value");
    text.push('\n');
    text
}
