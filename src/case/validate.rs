//! Validation of a parsed case: every numeric field checked against its physical range.

use super::{Case, CASE_VERSION};
use crate::geometry::Dof;
use thiserror::Error;

/// A case file that cannot be used, with the field, the value and what is allowed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CaseError {
    /// The file could not be read.
    #[error("cannot read case file {path}: {message}")]
    Io {
        /// Path of the file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The TOML could not be parsed into a case (syntax, missing or unknown field, wrong type).
    #[error("{origin}: {message}")]
    Parse {
        /// Source of the text.
        origin: String,
        /// The parser's message, which names the line and the field.
        message: String,
    },
    /// A field has a value outside its allowed range.
    #[error("{origin}{sep}field `{field}` = {value} is not allowed: must be {allowed}", sep = if origin.is_empty() { "" } else { ": " })]
    Invalid {
        /// Source of the case (file path), empty when not known.
        origin: String,
        /// Dotted path of the field.
        field: String,
        /// The offending value as written.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// A dotted field path that names no numeric field.
    #[error("`{field}` is not a numeric field of the case file")]
    UnknownField {
        /// The path given.
        field: String,
    },
}

impl CaseError {
    /// Attach the source name to a validation error.
    pub fn with_origin(self, origin: &str) -> CaseError {
        match self {
            CaseError::Invalid {
                field,
                value,
                allowed,
                ..
            } => CaseError::Invalid {
                origin: origin.to_string(),
                field,
                value,
                allowed,
            },
            other => other,
        }
    }
}

fn invalid(field: &str, value: impl ToString, allowed: impl Into<String>) -> CaseError {
    CaseError::Invalid {
        origin: String::new(),
        field: field.to_string(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// Most coil or magnet rows in a case.
pub const MAX_ROWS: usize = 8;

/// Row positions `ys` (m): 1 to [`MAX_ROWS`] finite values within ±100 m, in increasing order,
/// neighbours at least `min_distance` apart (rows of `what` do not overlap).
fn check_rows(field: &str, ys: &[f64], min_distance: f64, what: &str) -> Result<(), CaseError> {
    if ys.is_empty() || ys.len() > MAX_ROWS {
        return Err(invalid(
            field,
            format!("a list of {} values", ys.len()),
            format!("a list of 1 to {MAX_ROWS} lateral positions (m)"),
        ));
    }
    for (k, y) in ys.iter().enumerate() {
        check_range(&format!("{field}[{k}]"), *y, -100.0, 100.0, false)?;
        if k > 0 && *y < ys[k - 1] + min_distance {
            return Err(invalid(
                &format!("{field}[{k}]"),
                y,
                format!(
                    ">= {field}[{}] + {min_distance:.4} m (increasing, {what} rows must not overlap)",
                    k - 1
                ),
            ));
        }
    }
    Ok(())
}

/// `value` must be finite and inside `[lo, hi]` (with `lo` excluded when `open_lo`).
fn check_range(field: &str, value: f64, lo: f64, hi: f64, open_lo: bool) -> Result<(), CaseError> {
    let above = if open_lo { value > lo } else { value >= lo };
    if value.is_finite() && above && value <= hi {
        Ok(())
    } else {
        let bracket = if open_lo { "(" } else { "[" };
        Err(invalid(
            field,
            value,
            format!("a finite number in {bracket}{lo}, {hi}]"),
        ))
    }
}

impl Case {
    /// Check every field; the first violation is returned.
    pub fn validate(&self) -> Result<(), CaseError> {
        if self.version != CASE_VERSION {
            return Err(invalid("version", self.version, format!("{CASE_VERSION}")));
        }
        if self.name.trim().is_empty() {
            return Err(invalid("name", "\"\"", "a non-empty string"));
        }
        self.validate_guideway()?;
        self.validate_magnets()?;
        self.validate_vehicle()?;
        self.validate_operating()?;
        self.validate_numerics()
    }

    fn validate_guideway(&self) -> Result<(), CaseError> {
        let g = &self.guideway;
        check_range("guideway.coil_length_m", g.coil_length_m, 0.0, 100.0, true)?;
        check_range("guideway.coil_width_m", g.coil_width_m, 0.0, 100.0, true)?;
        check_range(
            "guideway.conductor_area_m2",
            g.conductor_area_m2,
            0.0,
            1.0,
            true,
        )?;
        check_range(
            "guideway.conductivity_s_m",
            g.conductivity_s_m,
            0.0,
            1e10,
            true,
        )?;
        let side = g.conductor_area_m2.sqrt();
        // Neighbouring conductors must not overlap, and a loop must have an opening.
        check_range("guideway.coil_spacing_m", g.coil_spacing_m, side, 100.0, false).map_err(
            |_| {
                invalid(
                    "guideway.coil_spacing_m",
                    g.coil_spacing_m,
                    format!(">= the conductor side sqrt(conductor_area_m2) = {side:.4} m (else neighbouring coils overlap)"),
                )
            },
        )?;
        let min_side = g.coil_length_m.min(g.coil_width_m);
        if side >= min_side {
            return Err(invalid(
                "guideway.conductor_area_m2",
                g.conductor_area_m2,
                format!("a square conductor narrower than the coil's shorter side {min_side} m"),
            ));
        }
        // Rows side by side: the clear space between them must hold a conductor.
        check_rows(
            "guideway.rows_y_m",
            &g.rows_y_m,
            g.coil_width_m + side,
            "coil",
        )
    }

    fn validate_magnets_rows(&self) -> Result<(), CaseError> {
        let m = &self.magnets;
        check_rows("magnets.rows_y_m", &m.rows_y_m, m.width_m, "magnet")
    }

    fn validate_magnets(&self) -> Result<(), CaseError> {
        let m = &self.magnets;
        if m.count == 0 || m.count > 64 {
            return Err(invalid("magnets.count", m.count, "an integer in [1, 64]"));
        }
        check_range("magnets.length_m", m.length_m, 0.0, 100.0, true)?;
        check_range("magnets.width_m", m.width_m, 0.0, 100.0, true)?;
        check_range("magnets.mmf_a", m.mmf_a, 0.0, 1e9, true)?;
        check_range("magnets.pole_pitch_m", m.pole_pitch_m, 0.0, 1000.0, true)?;
        if m.count > 1 && m.pole_pitch_m < m.length_m {
            return Err(invalid(
                "magnets.pole_pitch_m",
                m.pole_pitch_m,
                format!(
                    ">= magnets.length_m = {} m (else neighbouring magnets overlap)",
                    m.length_m
                ),
            ));
        }
        self.validate_magnets_rows()
    }

    fn validate_vehicle(&self) -> Result<(), CaseError> {
        let v = &self.vehicle;
        check_range("vehicle.mass_kg", v.mass_kg, 0.0, 1e9, true)?;
        check_range("vehicle.gravity_m_s2", v.gravity_m_s2, 0.0, 1000.0, false)?;
        check_range(
            "vehicle.added_damping_n_s_m",
            v.added_damping_n_s_m,
            0.0,
            1e12,
            false,
        )?;
        if v.free_dofs.is_empty() {
            return Err(invalid(
                "vehicle.free_dofs",
                "[]",
                "a non-empty list of y, z, roll, pitch, yaw",
            ));
        }
        for (k, name) in v.free_dofs.iter().enumerate() {
            let field = format!("vehicle.free_dofs[{k}]");
            let dof = Dof::from_name(name).ok_or_else(|| {
                invalid(
                    &field,
                    format!("\"{name}\""),
                    "one of y, z, roll, pitch, yaw",
                )
            })?;
            if dof == Dof::X {
                return Err(invalid(
                    &field,
                    "\"x\"",
                    "one of y, z, roll, pitch, yaw (the speed is held)",
                ));
            }
            if v.free_dofs[..k].contains(name) {
                return Err(invalid(
                    &field,
                    format!("\"{name}\""),
                    "a name not already listed",
                ));
            }
            if dof.is_rotation() && v.inertia_kg_m2.is_none() {
                return Err(invalid(
                    &field,
                    format!("\"{name}\""),
                    "a translation unless vehicle.inertia_kg_m2 is given",
                ));
            }
        }
        for (k, ck) in v.center_of_mass_m.iter().enumerate() {
            check_range(
                &format!("vehicle.center_of_mass_m[{k}]"),
                *ck,
                -100.0,
                100.0,
                false,
            )?;
        }
        if let Some(j) = v.inertia_kg_m2 {
            for (k, jk) in j.iter().enumerate() {
                check_range(&format!("vehicle.inertia_kg_m2[{k}]"), *jk, 0.0, 1e12, true)?;
            }
        }
        Ok(())
    }

    fn validate_operating(&self) -> Result<(), CaseError> {
        let o = &self.operating;
        // The magnet filaments must stay outside the guideway conductor (half its side).
        let half_side = 0.5 * self.guideway.conductor_area_m2.sqrt();
        check_range("operating.gap_min_m", o.gap_min_m, half_side, 10.0, true).map_err(|_| {
            invalid(
                "operating.gap_min_m",
                o.gap_min_m,
                format!("> half the conductor side ({half_side:.4} m): the magnets would overlap the coils"),
            )
        })?;
        check_range("operating.gap_max_m", o.gap_max_m, o.gap_min_m, 10.0, true)
    }

    fn validate_numerics(&self) -> Result<(), CaseError> {
        let n = &self.numerics;
        check_range(
            "numerics.window_tolerance",
            n.window_tolerance,
            1e-15,
            1e-2,
            false,
        )?;
        check_range(
            "numerics.coupling_tolerance",
            n.coupling_tolerance,
            1e-9,
            1e-1,
            false,
        )?;
        if !(8..=4096).contains(&n.samples_per_period) {
            return Err(invalid(
                "numerics.samples_per_period",
                n.samples_per_period,
                "an integer in [8, 4096]",
            ));
        }
        Ok(())
    }
}
