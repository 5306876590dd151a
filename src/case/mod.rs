//! Case files: the TOML description of one guideway + vehicle configuration.
//!
//! A case file is data only (no physics here). Keys carry their SI unit (`_m`, `_m2`, `_kg`,
//! `_s_m`, `_a`); every field is described once in [`fields::FIELDS`] (type, unit, default,
//! range, meaning, source), from which validation ([`Case::validate`], messages naming the
//! field, the value and the allowed range), `cases/REFERENCE.md` and `cases/schema.json` are
//! produced. Unknown keys are errors (typos matter).
//!
//! Format version 1:
//! ```toml
//! version = 1
//! name = "argonne-two-scm"
//! [guideway]   # coil_length_m, coil_width_m, coil_spacing_m, conductor_area_m2, conductivity_s_m, coupling, rows_y_m
//! [magnets]    # count, length_m, width_m, mmf_a, pole_pitch_m, alternating, rows_y_m
//! [vehicle]    # mass_kg, center_of_mass_m, inertia_kg_m2, free_dofs, added_damping_n_s_m, gravity_m_s2
//! [propulsion] # optional: model (held, constant_thrust, speed_control), controller, aerodynamic drag
//! [suspension] # optional: a car body on secondary springs and dampers above the vehicle (the bogie)
//! [operating]  # optional: gap search range for the equilibrium
//! [numerics]   # optional: tolerances and resolutions
//! [network]    # optional: the guideway as a coil network, [[network.loops]], [[network.branches]]
//! ```

pub mod fields;
mod lines;
pub mod network;
mod validate;

use serde::{Deserialize, Serialize};
use std::path::Path;

pub use validate::CaseError;

/// The case embedded in the binary and used when no case file is given (report Table 1).
pub const DEFAULT_CASE_TOML: &str = include_str!("../../cases/argonne-two-scm.toml");
/// The one-SCM case of the report (Figure 12), embedded for the report command.
pub const ONE_SCM_CASE_TOML: &str = include_str!("../../cases/argonne-one-scm.toml");
/// The 0.4 m coil case of the report (Figures 13-15), embedded for the report command.
pub const COIL_04_CASE_TOML: &str = include_str!("../../cases/argonne-two-scm-coil-0.4m.toml");
/// The report's two SCMs on a bogie under a car body (`[suspension]`, issue 19), embedded for
/// the report command.
pub const BOGIE_CASE_TOML: &str = include_str!("../../cases/argonne-two-scm-bogie.toml");
/// The two-row vehicle with one bogie per magnet row under a car body
/// (`suspension.bogies = "per_row"`, issue 19), embedded for the report.
pub const TWO_BOGIE_CASE_TOML: &str = include_str!("../../cases/two-row-vehicle-bogies.toml");

/// The only case-file format version this program reads.
pub const CASE_VERSION: u32 = 1;

/// One complete configuration: guideway, magnets, vehicle, operating range and numerics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Format version; must equal [`CASE_VERSION`].
    pub version: u32,
    /// Short identifier used in output file names.
    pub name: String,
    /// Free text shown in reports.
    #[serde(default)]
    pub description: String,
    /// The loop-coil guideway.
    pub guideway: GuidewaySpec,
    /// The vehicle-borne superconducting magnets.
    pub magnets: MagnetSpec,
    /// Rigid-body properties of the vehicle.
    pub vehicle: VehicleSpec,
    /// Longitudinal motion: how the speed is held (report Eq. 14).
    #[serde(default)]
    pub propulsion: PropulsionSpec,
    /// A car body on a secondary suspension above the magnet-carrying vehicle (the bogie);
    /// none by default (one rigid vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub suspension: Option<SuspensionSpec>,
    /// Operating range (equilibrium gap search).
    #[serde(default)]
    pub operating: OperatingSpec,
    /// Numerical tolerances and resolutions.
    #[serde(default)]
    pub numerics: NumericsSpec,
    /// The guideway as a coil network (module [`network`]); none by default (the rows of
    /// `[guideway]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub network: Option<network::NetworkSpec>,
}

/// An endless row of identical rectangular loop coils in the plane z = 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuidewaySpec {
    /// Coil side along the track, at the conductor centre line (m).
    pub coil_length_m: f64,
    /// Coil side across the track, at the conductor centre line (m).
    pub coil_width_m: f64,
    /// Clear space between neighbouring coils along the track (m); pitch = length + spacing.
    pub coil_spacing_m: f64,
    /// Conductor cross-section (m^2), treated as a square for the self inductance.
    pub conductor_area_m2: f64,
    /// Conductor conductivity (S/m).
    pub conductivity_s_m: f64,
    /// Include the mutual inductances between guideway coils (default true).
    #[serde(default = "default_true")]
    pub coupling: bool,
    /// Neighbour mutuals averaged over the conductor sections (default false: filaments).
    #[serde(default)]
    pub close_conductors: bool,
    /// Lateral positions `y` of the coil rows (m), default `[0.0]`: one row on the track centre
    /// line. Rows are identical, aligned along x, and not coupled to each other magnetically
    /// (each row's coils couple only to their own row's neighbours).
    #[serde(default = "default_rows")]
    pub rows_y_m: Vec<f64>,
}

/// A row of identical rectangular superconducting magnets, centred on the body origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagnetSpec {
    /// Number of magnets in the row.
    pub count: usize,
    /// Magnet side along the track (m).
    pub length_m: f64,
    /// Magnet side across the track (m).
    pub width_m: f64,
    /// Magnetomotive force of each magnet (ampere-turns).
    pub mmf_a: f64,
    /// Centre-to-centre distance of consecutive magnets (m). Not stated in the report.
    pub pole_pitch_m: f64,
    /// Consecutive magnets of opposite polarity (default true, report Eq. 12).
    #[serde(default = "default_true")]
    pub alternating: bool,
    /// Lateral positions `y` of the magnet rows in the body frame (m), default `[0.0]`: the row
    /// of `count` magnets is repeated at each (a vehicle with a left and a right row:
    /// `[-1.2, 1.2]`). The body origin is in the magnet plane (`vehicle.center_of_mass_m` places
    /// the centre of mass relative to it).
    #[serde(default = "default_rows")]
    pub rows_y_m: Vec<f64>,
}

/// Rigid-body data of the vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Total mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the body frame (m), default `[0, 0, 0]`: the body origin, in the
    /// magnet plane. The pose is that of the body origin; an offset couples translations and
    /// rotations in the kinetic energy and adds the gravity moment and stiffness (a centre of
    /// mass above the magnets, `z > 0`, lowers the roll and pitch stiffness by `m g z`).
    #[serde(default)]
    pub center_of_mass_m: [f64; 3],
    /// Principal moments of inertia (Jx, Jy, Jz) about the centre of mass (kg m^2); needed only
    /// when a rotation is free.
    #[serde(default)]
    pub inertia_kg_m2: Option<[f64; 3]>,
    /// Degrees of freedom that move: names from x, y, z, roll, pitch, yaw (default `["z"]`).
    /// `x` is never free here: the speed is held (ideal propulsion control).
    #[serde(default = "default_free_dofs")]
    pub free_dofs: Vec<String>,
    /// Added viscous damping on the vertical motion (N s/m), e.g. a secondary suspension.
    #[serde(default)]
    pub added_damping_n_s_m: f64,
    /// Gravitational acceleration (m/s^2).
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: f64,
}

/// The propulsion and the longitudinal motion (report Eq. 14, `m dv_x/dt = F_p + Q_x - F_ad`).
///
/// `model` is one of [`PROPULSION_MODELS`]: `held` (the speed is held, ideal propulsion of
/// infinite stiffness: `x` is not a degree of freedom; the default, the report's study),
/// `constant_thrust` (`F_p` equal to the mean drag at the operating point), `speed_control`
/// (a PI loop on the speed error, `F_p = F_0 + k_p (v_0 - v_x) + k_i ∫(v_0 - v_x) dt`, given by
/// its bandwidth and damping ratio or by its gains, optionally limited to `|F_p| <= F_max`).
/// With any model but `held` the surge `x` is free.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropulsionSpec {
    /// `held`, `constant_thrust` or `speed_control`.
    #[serde(default = "default_propulsion_model")]
    pub model: String,
    /// Speed loop: natural frequency of the closed loop `f_c` (Hz); `k_i = m (2π f_c)²`,
    /// `k_p = 2 ζ_c m (2π f_c)` with `m` the vehicle mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bandwidth_hz: Option<f64>,
    /// Speed loop: damping ratio `ζ_c` of the closed loop (default `1/√2` with
    /// `bandwidth_hz`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
    /// Speed loop given by its gains instead: proportional gain `k_p` (N s/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proportional_gain_n_s_m: Option<f64>,
    /// Speed loop given by its gains instead: integral gain `k_i` (N/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integral_gain_n_m: Option<f64>,
    /// Largest thrust magnitude `F_max` of the speed loop (N), none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_limit_n: Option<f64>,
    /// Aerodynamic drag coefficient `k_ad = ½ ρ C_d A` (N s²/m²): `F_ad = k_ad v_x |v_x|`;
    /// default 0. Used when the surge is free (with `held` the propulsion supplies it).
    #[serde(default)]
    pub aero_drag_n_s2_m2: f64,
}

/// The propulsion models of [`PropulsionSpec::model`].
pub const PROPULSION_MODELS: [&str; 3] = ["held", "constant_thrust", "speed_control"];

fn default_propulsion_model() -> String {
    "held".to_string()
}

impl Default for PropulsionSpec {
    fn default() -> Self {
        PropulsionSpec {
            model: default_propulsion_model(),
            bandwidth_hz: None,
            damping_ratio: None,
            proportional_gain_n_s_m: None,
            integral_gain_n_m: None,
            thrust_limit_n: None,
            aero_drag_n_s2_m2: 0.0,
        }
    }
}

impl PropulsionSpec {
    /// The speed is held (`x` is not free).
    pub fn is_held(&self) -> bool {
        self.model == "held"
    }
}

/// A car body above the magnet-carrying vehicle (the bogie, `[vehicle]`), joined to it by
/// identical secondary suspension elements (a spring and a damper per axis each).
///
/// Element `e` sits at `x_e` (`elements_x_m[e]`, `y = 0`) on both bodies: at height
/// `bogie_point_z_m` above the bogie origin and `body_point_z_m` from the car body's centre of
/// mass. The car body's coordinates are the displacements of its centre of mass (and its
/// rotations) from the position where every element is relaxed with the bogie at the same
/// coordinates; its weight compresses the springs by `m_b g / Σ k_z` at the equilibrium
/// ([`crate::effects::suspension`]). The car body's surge is not free: with a free bogie
/// surge its longitudinal springs act between the bogie and the steady motion `x = v t`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionSpec {
    /// Mass of the car body (kg).
    pub body_mass_kg: f64,
    /// Principal moments of inertia (Jx, Jy, Jz) of the car body about its centre of mass
    /// (kg m^2); needed when its pitch is free.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_inertia_kg_m2: Option<[f64; 3]>,
    /// Free dofs of the car body: from [`BODY_DOF_NAMES`] (default `["z"]`).
    #[serde(default = "default_free_dofs")]
    pub body_free_dofs: Vec<String>,
    /// The two bodies each element joins, from [`BODY_NAMES`] (default `["bogie", "body"]`).
    #[serde(default = "default_between")]
    pub between: Vec<String>,
    /// Longitudinal positions of the elements (m), the same on both bodies (default `[0.0]`).
    #[serde(default = "default_rows")]
    pub elements_x_m: Vec<f64>,
    /// Height of the attachment points above the bogie origin (m).
    #[serde(default)]
    pub bogie_point_z_m: f64,
    /// Height of the attachment points relative to the car body's centre of mass (m).
    #[serde(default)]
    pub body_point_z_m: f64,
    /// Spring rates of each element along x, y, z (N/m).
    pub spring_n_m: [f64; 3],
    /// Damper rates of each element along x, y, z (N s/m).
    #[serde(default)]
    pub damper_n_s_m: [f64; 3],
    /// How the magnets are carried, one of [`BOGIE_LAYOUTS`]: `one` (default: one bogie, the
    /// vehicle of `[vehicle]`, carries every magnet row) or `per_row` (each magnet row on its
    /// own bogie with the mass, inertia and free dofs of `[vehicle]`, its origin at the row's
    /// centre; every element is repeated on each bogie at `y = y_r` of the car body).
    #[serde(default = "default_bogies")]
    pub bogies: String,
}

/// The bogie layouts of `suspension.bogies`.
pub const BOGIE_LAYOUTS: [&str; 2] = ["one", "per_row"];

fn default_bogies() -> String {
    "one".to_string()
}

/// The bodies a suspension element may join: the magnet-carrying vehicle and the car body.
pub const BODY_NAMES: [&str; 2] = ["bogie", "body"];
/// The dofs the car body may have free.
pub const BODY_DOF_NAMES: [&str; 3] = ["z", "roll", "pitch"];

fn default_between() -> Vec<String> {
    vec!["bogie".to_string(), "body".to_string()]
}

/// Operating range used by the equilibrium search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatingSpec {
    /// Smallest gap searched for the equilibrium (m).
    #[serde(default = "default_gap_min")]
    pub gap_min_m: f64,
    /// Largest gap searched for the equilibrium (m).
    #[serde(default = "default_gap_max")]
    pub gap_max_m: f64,
}

/// Numerical tolerances and resolutions (defaults are the tested values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    /// Relative size below which a coil's influence is neglected: the coil window extends to
    /// where the squared flux of a coil falls below this fraction of its peak.
    #[serde(default = "default_window_tolerance")]
    pub window_tolerance: f64,
    /// Neighbour mutual inductances `L_m` are kept while `|L_m| >= coupling_tolerance · L0`.
    /// They fall off as `m^-3`, so this sets how many neighbours couple (1e-5: 15 for Table 1; the mean forces then
    /// move by < 1e-7 relative against 1e-7, see `tests/steady_state.rs`).
    #[serde(default = "default_coupling_tolerance")]
    pub coupling_tolerance: f64,
    /// Time samples per coil period in the steady-state pulse.
    #[serde(default = "default_samples_per_period")]
    pub samples_per_period: usize,
}

fn default_rows() -> Vec<f64> {
    vec![0.0]
}

fn default_true() -> bool {
    true
}
fn default_free_dofs() -> Vec<String> {
    vec!["z".to_string()]
}
fn default_gravity() -> f64 {
    9.81
}
fn default_gap_min() -> f64 {
    0.05
}
fn default_gap_max() -> f64 {
    0.5
}
fn default_window_tolerance() -> f64 {
    1e-9
}
fn default_coupling_tolerance() -> f64 {
    1e-5
}
fn default_samples_per_period() -> usize {
    64
}

impl Default for OperatingSpec {
    fn default() -> Self {
        OperatingSpec {
            gap_min_m: default_gap_min(),
            gap_max_m: default_gap_max(),
        }
    }
}

impl Default for NumericsSpec {
    fn default() -> Self {
        NumericsSpec {
            window_tolerance: default_window_tolerance(),
            coupling_tolerance: default_coupling_tolerance(),
            samples_per_period: default_samples_per_period(),
        }
    }
}

impl Case {
    /// Parse and validate a case from TOML text; `origin` names the source in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Case, CaseError> {
        let case: Case = toml::from_str(text).map_err(|e| CaseError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        case.validate().map_err(|e| match e {
            // Point at the field's line (or its table header's, when the field is defaulted).
            CaseError::Invalid { ref field, .. } => match lines::line_of(text, field) {
                Some(line) => e.with_origin(&format!("{origin}, line {line}")),
                None => e.with_origin(origin),
            },
            other => other.with_origin(origin),
        })?;
        Ok(case)
    }

    /// Read, parse and validate a case file.
    pub fn from_path(path: &Path) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|e| CaseError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Case::from_toml_str(&text, &path.display().to_string())
    }

    /// The embedded default case (report Table 1, two SCMs).
    pub fn default_case() -> Case {
        // The embedded text is tested to parse and validate (`tests::embedded_cases_are_valid`).
        Case::from_toml_str(DEFAULT_CASE_TOML, "embedded default case")
            .expect("embedded default case is valid")
    }

    /// Coil pitch p = coil length + spacing (m).
    pub fn coil_pitch_m(&self) -> f64 {
        self.guideway.coil_length_m + self.guideway.coil_spacing_m
    }

    /// Set a numeric field by its dotted path (e.g. `magnets.pole_pitch_m`, or an array entry
    /// such as `vehicle.center_of_mass_m[2]`; see [`field_slot`]), then re-validate.
    pub fn with_field(&self, path: &str, value: f64) -> Result<Case, CaseError> {
        let mut v = toml::Value::try_from(self).map_err(|e| CaseError::Parse {
            origin: "case".into(),
            message: e.to_string(),
        })?;
        let slot = field_slot_mut(&mut v, path).ok_or_else(|| CaseError::UnknownField {
            field: path.to_string(),
        })?;
        *slot = match slot {
            toml::Value::Integer(_) if value.fract() == 0.0 && (0.0..=1e15).contains(&value) => {
                toml::Value::Integer(value as i64)
            }
            toml::Value::Integer(_) => {
                return Err(CaseError::Invalid {
                    origin: String::new(),
                    field: path.to_string(),
                    value: value.to_string(),
                    allowed: "a non-negative integer".into(),
                })
            }
            toml::Value::Float(_) => toml::Value::Float(value),
            _ => {
                return Err(CaseError::UnknownField {
                    field: path.to_string(),
                })
            }
        };
        let case: Case = v
            .try_into()
            .map_err(|e: toml::de::Error| CaseError::Parse {
                origin: "case".into(),
                message: e.to_string(),
            })?;
        case.validate()?;
        Ok(case)
    }
}

/// One part of a dotted path: a key and the array indices after it (`rows_y_m[1]` is
/// `("rows_y_m", [1])`); `None` when malformed.
fn path_part(part: &str) -> Option<(&str, Vec<usize>)> {
    let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
    if name.is_empty() {
        return None;
    }
    let mut indices = Vec::new();
    while let Some(inner) = rest.strip_prefix('[') {
        let close = inner.find(']')?;
        indices.push(inner[..close].parse().ok()?);
        rest = &inner[close + 1..];
    }
    rest.is_empty().then_some((name, indices))
}

/// The value at a dotted path of keys, each optionally followed by array indices
/// (`vehicle.center_of_mass_m[2]`, `guideway.rows_y_m[0]`); `None` when any part is missing.
pub fn field_slot<'a>(value: &'a toml::Value, path: &str) -> Option<&'a toml::Value> {
    path.split('.').try_fold(value, |slot, part| {
        let (name, indices) = path_part(part)?;
        indices
            .into_iter()
            .try_fold(slot.get(name)?, |slot, i| slot.get(i))
    })
}

/// As [`field_slot`], mutable.
fn field_slot_mut<'a>(value: &'a mut toml::Value, path: &str) -> Option<&'a mut toml::Value> {
    path.split('.').try_fold(value, |slot, part| {
        let (name, indices) = path_part(part)?;
        indices
            .into_iter()
            .try_fold(slot.get_mut(name)?, |slot, i| slot.get_mut(i))
    })
}

#[cfg(test)]
mod tests;
