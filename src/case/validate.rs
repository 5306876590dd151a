//! Validation of a parsed case: every field checked against its entry in the field table
//! ([`super::fields::FIELDS`]: type, length, range, safe name), then the rules between fields
//! (coils and magnets must not overlap, rows in order, rotations need moments of inertia, the
//! gap range above the conductor). The "must be ..." of every message is the table's text.

use super::fields::{
    invalid, FIELDS, RULE_BETWEEN, RULE_BODY_DOFS, RULE_BODY_SPRING, RULE_BOGIES, RULE_COIL_ROWS,
    RULE_COIL_SPACING, RULE_CONDUCTOR_AREA, RULE_CONTROLLER, RULE_FREE_DOFS, RULE_GAP_MAX,
    RULE_GAP_MIN, RULE_MAGNET_ROWS, RULE_POLE_PITCH, RULE_THRUST_LIMIT,
};
use super::Case;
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

/// Row positions `ys` (m), each already in its range: increasing, neighbours at least
/// `min_distance` apart (`rule` says why).
fn check_row_order(
    field: &str,
    ys: &[f64],
    min_distance: f64,
    rule: &str,
) -> Result<(), CaseError> {
    for k in 1..ys.len() {
        if ys[k] < ys[k - 1] + min_distance {
            return Err(invalid(
                &format!("{field}[{k}]"),
                ys[k],
                format!(">= {field}[{}] + {min_distance:.4} m ({rule})", k - 1),
            ));
        }
    }
    Ok(())
}

impl Case {
    /// Check every field against its table entry, then the rules between fields; the first
    /// violation is returned.
    pub fn validate(&self) -> Result<(), CaseError> {
        for f in FIELDS {
            f.check_value((f.get)(self))?;
        }
        self.validate_guideway()?;
        self.validate_magnets()?;
        self.validate_vehicle()?;
        self.validate_propulsion()?;
        self.validate_suspension()?;
        self.validate_operating()?;
        self.validate_network()
    }

    fn validate_guideway(&self) -> Result<(), CaseError> {
        let g = &self.guideway;
        let side = g.conductor_area_m2.sqrt();
        // Neighbouring conductors must not overlap, and a loop must have an opening.
        if g.coil_spacing_m < side {
            return Err(invalid(
                "guideway.coil_spacing_m",
                g.coil_spacing_m,
                format!("{RULE_COIL_SPACING}; here {side:.4} m"),
            ));
        }
        let min_side = g.coil_length_m.min(g.coil_width_m);
        if side >= min_side {
            return Err(invalid(
                "guideway.conductor_area_m2",
                g.conductor_area_m2,
                format!("{RULE_CONDUCTOR_AREA}; here {min_side} m"),
            ));
        }
        // Rows side by side: the clear space between them must hold a conductor.
        check_row_order(
            "guideway.rows_y_m",
            &g.rows_y_m,
            g.coil_width_m + side,
            RULE_COIL_ROWS,
        )
    }

    fn validate_magnets(&self) -> Result<(), CaseError> {
        let m = &self.magnets;
        if m.count > 1 && m.pole_pitch_m < m.length_m {
            return Err(invalid(
                "magnets.pole_pitch_m",
                m.pole_pitch_m,
                format!("{RULE_POLE_PITCH}; here {} m", m.length_m),
            ));
        }
        check_row_order("magnets.rows_y_m", &m.rows_y_m, m.width_m, RULE_MAGNET_ROWS)
    }

    fn validate_vehicle(&self) -> Result<(), CaseError> {
        let v = &self.vehicle;
        for (k, name) in v.free_dofs.iter().enumerate() {
            let rotation = Dof::from_name(name).is_some_and(Dof::is_rotation);
            if rotation && v.inertia_kg_m2.is_none() {
                return Err(invalid(
                    &format!("vehicle.free_dofs[{k}]"),
                    format!("{name:?}"),
                    RULE_FREE_DOFS,
                ));
            }
        }
        Ok(())
    }

    fn validate_propulsion(&self) -> Result<(), CaseError> {
        let p = &self.propulsion;
        let given = |x: &Option<f64>| x.map(crate::case::fields::shown);
        let loop_fields = [
            ("propulsion.bandwidth_hz", given(&p.bandwidth_hz)),
            ("propulsion.damping_ratio", given(&p.damping_ratio)),
            (
                "propulsion.proportional_gain_n_s_m",
                given(&p.proportional_gain_n_s_m),
            ),
            ("propulsion.integral_gain_n_m", given(&p.integral_gain_n_m)),
        ];
        if p.model != "speed_control" {
            for (field, value) in &loop_fields {
                if let Some(v) = value {
                    return Err(invalid(field, v, RULE_CONTROLLER));
                }
            }
            if let Some(v) = given(&p.thrust_limit_n) {
                return Err(invalid("propulsion.thrust_limit_n", v, RULE_THRUST_LIMIT));
            }
            return Ok(());
        }
        let gains = [p.proportional_gain_n_s_m, p.integral_gain_n_m];
        match (p.bandwidth_hz, gains) {
            (Some(_), [None, None]) => Ok(()),
            (None, [Some(_), Some(_)]) if p.damping_ratio.is_none() => Ok(()),
            (None, [Some(_), Some(_)]) => Err(invalid(
                "propulsion.damping_ratio",
                given(&p.damping_ratio).unwrap_or_default(),
                RULE_CONTROLLER,
            )),
            (Some(b), _) => {
                let (field, v) = loop_fields[2..]
                    .iter()
                    .find(|(_, v)| v.is_some())
                    .cloned()
                    .unwrap_or(("propulsion.bandwidth_hz", Some(b.to_string())));
                Err(invalid(field, v.unwrap_or_default(), RULE_CONTROLLER))
            }
            (None, [kp, _]) => {
                let field = if kp.is_none() {
                    "propulsion.proportional_gain_n_s_m"
                } else {
                    "propulsion.integral_gain_n_m"
                };
                Err(invalid(field, "missing", RULE_CONTROLLER))
            }
        }
    }

    fn validate_suspension(&self) -> Result<(), CaseError> {
        let Some(s) = &self.suspension else {
            return Ok(());
        };
        // `check_value` has refused repeated names; the list must still name two bodies.
        if s.between.len() != 2 {
            return Err(invalid(
                "suspension.between",
                format!("{:?}", s.between),
                RULE_BETWEEN,
            ));
        }
        for (k, name) in s.body_free_dofs.iter().enumerate() {
            if name != "z" && s.body_inertia_kg_m2.is_none() {
                return Err(invalid(
                    &format!("suspension.body_free_dofs[{k}]"),
                    format!("{name:?}"),
                    RULE_BODY_DOFS,
                ));
            }
        }
        if s.bogies == "per_row" {
            self.validate_bogie_rows()?;
        }
        if s.body_free_dofs.iter().any(|d| d == "z") && s.spring_n_m[2] <= 0.0 {
            return Err(invalid(
                "suspension.spring_n_m[2]",
                s.spring_n_m[2],
                RULE_BODY_SPRING,
            ));
        }
        Ok(())
    }

    /// `suspension.bogies = "per_row"`: symmetric magnet rows over coil rows at the same y,
    /// the speed held, no centre-of-mass offset, no coil network ([`RULE_BOGIES`]).
    fn validate_bogie_rows(&self) -> Result<(), CaseError> {
        let rows = &self.magnets.rows_y_m;
        let n = rows.len();
        let symmetric = (0..n).all(|r| (rows[r] + rows[n - 1 - r]).abs() <= 1e-12);
        let why = if n < 2 || !symmetric {
            Some(format!("magnet rows {rows:?}"))
        } else if self.guideway.rows_y_m != *rows {
            Some(format!("coil rows {:?}", self.guideway.rows_y_m))
        } else if self.propulsion.model != "held" {
            Some(format!("propulsion.model = {:?}", self.propulsion.model))
        } else if self.vehicle.center_of_mass_m != [0.0; 3] {
            Some(format!(
                "centre of mass {:?}",
                self.vehicle.center_of_mass_m
            ))
        } else if self.network.is_some() {
            Some("a [network] guideway".to_string())
        } else {
            None
        };
        match why {
            Some(why) => Err(invalid(
                "suspension.bogies",
                format!("\"per_row\" with {why}"),
                RULE_BOGIES,
            )),
            None => Ok(()),
        }
    }

    fn validate_operating(&self) -> Result<(), CaseError> {
        let o = &self.operating;
        // The magnet filaments must stay outside the guideway conductor (half its side).
        let half_side = 0.5 * self.guideway.conductor_area_m2.sqrt();
        if o.gap_min_m <= half_side {
            return Err(invalid(
                "operating.gap_min_m",
                o.gap_min_m,
                format!("{RULE_GAP_MIN}; here {half_side:.4} m"),
            ));
        }
        if o.gap_max_m <= o.gap_min_m {
            return Err(invalid(
                "operating.gap_max_m",
                o.gap_max_m,
                format!("{RULE_GAP_MAX} = {}", o.gap_min_m),
            ));
        }
        Ok(())
    }
}
