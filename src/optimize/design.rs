//! The design space: which case fields vary, their bounds, the normalised coordinates
//! `u = (x − lo) / (hi − lo)`, and the linear geometric constraints.

use super::OptimizeError;
use crate::case::{Case, CaseError};
use crate::steady::REPORTED_HARMONICS;

/// One design variable: a numeric (floating-point) case field and its bounds.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DesignField {
    /// Dotted case path, e.g. `magnets.pole_pitch_m`.
    pub name: String,
    /// Lower bound (field unit).
    pub lo: f64,
    /// Upper bound (field unit).
    pub hi: f64,
}

/// A linear constraint `a·x + b ≥ 0` on the physical design `x`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LinearConstraint {
    /// What it expresses.
    pub label: String,
    /// Coefficients `a`, one per design field.
    pub coeffs: Vec<f64>,
    /// Constant `b` (fixed fields folded in).
    pub constant: f64,
}

impl LinearConstraint {
    /// `a·x + b` (≥ 0 when satisfied).
    pub fn value(&self, x: &[f64]) -> f64 {
        self.constant + self.coeffs.iter().zip(x).map(|(a, x)| a * x).sum::<f64>()
    }
}

/// A design-optimisation problem: base case, design fields, operating points, constraint floors.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Problem {
    /// The case the design fields are applied to.
    #[serde(skip)]
    pub base: Case,
    /// Design variables.
    pub fields: Vec<DesignField>,
    /// Design speeds (m/s).
    pub speeds: Vec<f64>,
    /// Design gap (m): ripple and mean lift are evaluated here.
    pub gap: f64,
    /// Harmonics `h = 1..=harmonics` in the objective.
    pub harmonics: usize,
    /// Optional floor on the mean lift / mean drag at every speed.
    pub lift_drag_min: Option<f64>,
    /// Optional floor on the least-damped ζ (equilibrium gap; Hill route, or Floquet on a coil
    /// network) at every speed.
    pub zeta_min: Option<f64>,
    /// Geometric constraints (magnets and coils do not overlap).
    pub linear: Vec<LinearConstraint>,
}

/// Harmonics in the objective unless set: h = 1..4 carry all but < 1 % of the ripple power of
/// the report's cases (h ≥ 5 amplitudes are below 1e-3 of the mean).
pub const DEFAULT_HARMONICS: usize = 4;

/// The value of the numeric field `path` of `case`.
pub fn field_value(case: &Case, path: &str) -> Result<f64, OptimizeError> {
    let bad = |message: &str| OptimizeError::Field {
        field: path.into(),
        message: message.into(),
    };
    let v = toml::Value::try_from(case).map_err(|e| bad(&e.to_string()))?;
    let slot = path
        .split('.')
        .try_fold(&v, |s, p| s.get(p))
        .ok_or_else(|| bad("not a field of the case"))?;
    slot.as_float()
        .ok_or_else(|| bad("not a floating-point field (only continuous fields can vary)"))
}

/// `case` with every `(path, value)` set, validated once at the end (so that, e.g., a pole pitch
/// and a magnet length may change together).
pub fn apply_fields(case: &Case, values: &[(&str, f64)]) -> Result<Case, CaseError> {
    let parse = |message: String| CaseError::Parse {
        origin: "design".into(),
        message,
    };
    let mut v = toml::Value::try_from(case).map_err(|e| parse(e.to_string()))?;
    for &(path, value) in values {
        let unknown = || CaseError::UnknownField {
            field: path.to_string(),
        };
        let slot = path
            .split('.')
            .try_fold(&mut v, |s, p| s.get_mut(p))
            .ok_or_else(unknown)?;
        if !slot.is_float() {
            return Err(unknown());
        }
        *slot = toml::Value::Float(value);
    }
    let out: Case = v
        .try_into()
        .map_err(|e: toml::de::Error| parse(e.to_string()))?;
    out.validate()?;
    Ok(out)
}

impl Problem {
    /// A problem over `fields` at `speeds` and `gap`, with the default harmonics and no optional
    /// floors. Checks fields, bounds, speeds and gap, and derives the geometric constraints.
    pub fn new(
        base: &Case,
        fields: Vec<DesignField>,
        speeds: Vec<f64>,
        gap: f64,
    ) -> Result<Problem, OptimizeError> {
        if fields.is_empty() {
            return Err(OptimizeError::Field {
                field: String::new(),
                message: "at least one design field is needed".into(),
            });
        }
        for (k, f) in fields.iter().enumerate() {
            field_value(base, &f.name)?;
            if fields[..k].iter().any(|g| g.name == f.name) {
                return Err(OptimizeError::Field {
                    field: f.name.clone(),
                    message: "given twice".into(),
                });
            }
            if !(f.lo.is_finite() && f.hi.is_finite() && f.lo < f.hi) {
                return Err(OptimizeError::Bounds {
                    field: f.name.clone(),
                    lo: f.lo,
                    hi: f.hi,
                });
            }
        }
        if speeds.is_empty() || speeds.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            let value = speeds
                .iter()
                .copied()
                .find(|v| !(v.is_finite() && *v > 0.0))
                .unwrap_or(f64::NAN);
            return Err(setting(
                "speed (m/s)",
                value,
                "finite and > 0, at least one",
            ));
        }
        let half_side = 0.5 * base.guideway.conductor_area_m2.sqrt();
        if !(gap.is_finite() && gap > half_side && gap <= 10.0) {
            return Err(setting(
                "design gap (m)",
                gap,
                &format!("in ({half_side:.4}, 10]"),
            ));
        }
        let linear = geometric_constraints(base, &fields);
        Ok(Problem {
            base: base.clone(),
            fields,
            speeds,
            gap,
            harmonics: DEFAULT_HARMONICS,
            lift_drag_min: None,
            zeta_min: None,
            linear,
        })
    }

    /// Set the number of harmonics in the objective (1..=[`REPORTED_HARMONICS`]).
    pub fn with_harmonics(mut self, k: usize) -> Result<Problem, OptimizeError> {
        if k == 0 || k > REPORTED_HARMONICS || 2 * k + 2 > self.base.numerics.samples_per_period {
            return Err(setting(
                "harmonics",
                k as f64,
                &format!("an integer in [1, {REPORTED_HARMONICS}] below samples_per_period / 2"),
            ));
        }
        self.harmonics = k;
        Ok(self)
    }

    /// Require mean lift / mean drag ≥ `floor` at every speed.
    pub fn with_lift_drag_min(mut self, floor: Option<f64>) -> Result<Problem, OptimizeError> {
        if let Some(x) = floor.filter(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(setting("lift/drag floor", x, "finite and > 0"));
        }
        self.lift_drag_min = floor;
        Ok(self)
    }

    /// Require the least-damped ζ ≥ `floor` at every speed (Hill route, ~0.1 s per speed; on a
    /// coil network Floquet, ~1-2 s).
    pub fn with_zeta_min(mut self, floor: Option<f64>) -> Result<Problem, OptimizeError> {
        if let Some(x) = floor.filter(|x| !(x.is_finite() && x.abs() < 1.0)) {
            return Err(setting("damping floor", x, "finite, in (-1, 1)"));
        }
        self.zeta_min = floor;
        Ok(self)
    }

    /// Number of design variables.
    pub fn dim(&self) -> usize {
        self.fields.len()
    }

    /// Physical design for normalised `u`.
    pub fn to_physical(&self, u: &[f64]) -> Vec<f64> {
        self.fields
            .iter()
            .zip(u)
            .map(|(f, u)| f.lo + u * (f.hi - f.lo))
            .collect()
    }

    /// Normalised coordinates of the physical design `x`.
    pub fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        self.fields
            .iter()
            .zip(x)
            .map(|(f, x)| (x - f.lo) / (f.hi - f.lo))
            .collect()
    }

    /// The base case's own design, clamped into the bounds.
    pub fn base_design(&self) -> Vec<f64> {
        let value = |f: &DesignField| {
            field_value(&self.base, &f.name)
                .unwrap_or(f.lo)
                .clamp(f.lo, f.hi)
        };
        self.fields.iter().map(value).collect()
    }

    /// The case with the physical design `x` applied.
    pub fn case_at(&self, x: &[f64]) -> Result<Case, CaseError> {
        let values: Vec<(&str, f64)> = self
            .fields
            .iter()
            .zip(x)
            .map(|(f, &x)| (f.name.as_str(), x))
            .collect();
        apply_fields(&self.base, &values)
    }

    /// The geometric constraints in normalised coordinates: rows `(a_u, b_u)` with
    /// `a_u·u + b_u ≥ 0`.
    pub fn linear_unit(&self) -> Vec<(Vec<f64>, f64)> {
        self.linear
            .iter()
            .map(|c| {
                let a: Vec<f64> = c
                    .coeffs
                    .iter()
                    .zip(&self.fields)
                    .map(|(a, f)| a * (f.hi - f.lo))
                    .collect();
                let b = c.constant
                    + c.coeffs
                        .iter()
                        .zip(&self.fields)
                        .map(|(a, f)| a * f.lo)
                        .sum::<f64>();
                (a, b)
            })
            .collect()
    }
}

fn setting(name: &str, value: f64, allowed: &str) -> OptimizeError {
    OptimizeError::Setting {
        name: name.into(),
        value,
        allowed: allowed.into(),
    }
}

/// `τ_p − l_magnet ≥ 0` (more than one magnet) and `spacing − √A ≥ 0`, when a varied field enters.
fn geometric_constraints(base: &Case, fields: &[DesignField]) -> Vec<LinearConstraint> {
    let index = |name: &str| fields.iter().position(|f| f.name == name);
    // `a·x + b` with `terms` = (field, sign, value when fixed).
    let build = |label: &str, terms: &[(&str, f64, f64)]| {
        let mut c = LinearConstraint {
            label: label.into(),
            coeffs: vec![0.0; fields.len()],
            constant: 0.0,
        };
        let mut varied = false;
        for &(name, sign, fixed) in terms {
            match index(name) {
                Some(k) => {
                    c.coeffs[k] += sign;
                    varied = true;
                }
                None => c.constant += sign * fixed,
            }
        }
        varied.then_some(c)
    };
    let mut out = Vec::new();
    if base.magnets.count > 1 {
        let terms = [
            ("magnets.pole_pitch_m", 1.0, base.magnets.pole_pitch_m),
            ("magnets.length_m", -1.0, base.magnets.length_m),
        ];
        out.extend(build("pole pitch >= magnet length", &terms));
    }
    let side = base.guideway.conductor_area_m2.sqrt();
    let terms = [
        ("guideway.coil_spacing_m", 1.0, base.guideway.coil_spacing_m),
        ("", -1.0, side),
    ];
    out.extend(build("coil spacing >= conductor side", &terms));
    out
}
