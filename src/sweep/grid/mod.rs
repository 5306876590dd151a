//! The grid of a map: base case, method, speeds and varied fields, and the case of each point.
//!
//! | file | owns |
//! |---|---|
//! | `mod.rs` | [`GridSpec`], [`Axis`]: the checks of a grid, point indices, the case of each point |
//! | `method.rs` | [`MapMethod`] and its name in `grid.toml` |
//! | `ranges.rs` | [`parse_range`] and the size checks of the command line's value lists |
//! | `file.rs` | [`read_spec`] and writing `grid.toml` |

mod file;
mod method;
mod ranges;

pub use file::read_spec;
pub(in crate::sweep) use file::{write_spec, SPEC_FILE};
pub use method::MapMethod;
pub use ranges::{check_vary_texts, parse_range, range_len};

use super::SweepError;
use crate::case::Case;
use serde::{Deserialize, Serialize};

/// Largest number of points in one map (a guard against a mistyped step).
pub const MAX_POINTS: usize = 10_000_000;
/// Most field combinations of a map: each is a case built and validated before the first point
/// ([`GridSpec::cases`], ~0.1 ms each), so this bounds that set-up to seconds.
pub const MAX_COMBINATIONS: usize = 100_000;
/// Format version of `grid.toml`.
pub(super) const GRID_VERSION: u32 = 1;

/// One varied case field and its values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Dotted path of the field (e.g. `magnets.pole_pitch_m`).
    pub field: String,
    /// Its values, strictly increasing.
    pub values: Vec<f64>,
}

/// Everything that determines a map's numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Format version of the spec file.
    pub version: u32,
    /// Eigenvalue route(s).
    #[serde(with = "method::method_name")]
    pub method: MapMethod,
    /// Speeds (m/s), strictly increasing.
    pub speeds_m_s: Vec<f64>,
    /// Varied fields; the first is the heat map's y axis, the last runs fastest in the index.
    pub vary: Vec<Axis>,
    /// The coordinates (`z`, `pitch`, `body.z`, ...) whose modes the map's least-damped ζ is
    /// taken over; empty: every mode. With a free surge under constant thrust the least damped
    /// is the surge's static instability, so a heave map names `z` here (`map --mode z`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub modes: Vec<String>,
    /// The case every point starts from.
    pub case: Case,
}

/// The current value of the numeric field at dotted `path` of `case`, if there is one.
pub fn field_value(case: &Case, path: &str) -> Option<f64> {
    let v = toml::Value::try_from(case).ok()?;
    let slot = crate::case::field_slot(&v, path)?;
    match slot {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

impl GridSpec {
    /// A checked grid: speeds and every axis non-empty and strictly increasing, each field a
    /// numeric field of `case` named once, at most [`MAX_POINTS`] points. The cases of the points
    /// are checked by [`GridSpec::cases`].
    pub fn new(
        case: Case,
        method: impl Into<MapMethod>,
        speeds_m_s: Vec<f64>,
        vary: Vec<Axis>,
    ) -> Result<GridSpec, SweepError> {
        let method = method.into();
        let ascending = |v: &[f64]| {
            !v.is_empty() && v.iter().all(|x| x.is_finite()) && v.windows(2).all(|w| w[1] > w[0])
        };
        if !ascending(&speeds_m_s) {
            return Err(SweepError::BadGrid(
                "--speeds: a map needs strictly increasing speeds".into(),
            ));
        }
        let per_row = case
            .suspension
            .as_ref()
            .is_some_and(|s| s.bogies == "per_row");
        if per_row && method != MapMethod::Floquet {
            return Err(SweepError::BadGrid(format!(
                "case {} has suspension.bogies = \"per_row\": the Hill route is not yet supported on a vehicle of several bogies (use --method floquet)",
                case.name
            )));
        }
        if vary.is_empty() {
            return Err(SweepError::BadGrid(
                "a map needs at least one --vary FIELD=A:B:STEP".into(),
            ));
        }
        for (k, axis) in vary.iter().enumerate() {
            if field_value(&case, &axis.field).is_none() {
                return Err(SweepError::InvalidPoint {
                    field: axis.field.clone(),
                    value: axis.values.first().copied().unwrap_or(f64::NAN),
                    source: Box::new(crate::case::CaseError::UnknownField {
                        field: axis.field.clone(),
                    }),
                });
            }
            if vary[..k].iter().any(|a| a.field == axis.field) {
                return Err(SweepError::BadGrid(format!(
                    "--vary {} is given twice",
                    axis.field
                )));
            }
            if !ascending(&axis.values) {
                return Err(SweepError::BadGrid(format!(
                    "--vary {}: values must be strictly increasing",
                    axis.field
                )));
            }
        }
        let combos = vary
            .iter()
            .try_fold(1_usize, |n, a| n.checked_mul(a.values.len()));
        if combos.is_none_or(|c| c > MAX_COMBINATIONS) {
            let shown = combos.map_or("more than usize::MAX".to_string(), |c| c.to_string());
            return Err(SweepError::BadGrid(format!(
                "--vary: {shown} field combinations; at most {MAX_COMBINATIONS} (each is a case checked before the run)"
            )));
        }
        let n = vary
            .iter()
            .try_fold(speeds_m_s.len(), |n, a| n.checked_mul(a.values.len()));
        if n.is_none_or(|n| n > MAX_POINTS) {
            return Err(SweepError::BadGrid(format!(
                "the map has more than {MAX_POINTS} points"
            )));
        }
        Ok(GridSpec {
            version: GRID_VERSION,
            method,
            speeds_m_s,
            vary,
            modes: Vec::new(),
            case,
        })
    }

    /// The grid with its least-damped ζ taken over the modes of `modes` only (see
    /// [`GridSpec::modes`]); each must be a free coordinate of the case, named once.
    pub fn with_modes(mut self, modes: Vec<String>) -> Result<GridSpec, SweepError> {
        let names = crate::vehicle::Vehicle::from_case(&self.case).mode_names();
        for (k, m) in modes.iter().enumerate() {
            if !names.contains(m) {
                return Err(SweepError::BadGrid(format!(
                    "--mode {m}: not a free coordinate of the case (its coordinates: {})",
                    names.join(", ")
                )));
            }
            if modes[..k].contains(m) {
                return Err(SweepError::BadGrid(format!("--mode {m} is given twice")));
            }
        }
        self.modes = modes;
        Ok(self)
    }

    /// Number of field combinations (product of the axis lengths).
    pub fn n_combos(&self) -> usize {
        self.vary.iter().map(|a| a.values.len()).product()
    }

    /// Number of points.
    pub fn n_points(&self) -> usize {
        self.n_combos() * self.speeds_m_s.len()
    }

    /// `(speed index, combination index)` of point `index`.
    pub fn split(&self, index: usize) -> (usize, usize) {
        let nv = self.speeds_m_s.len();
        (index % nv, index / nv)
    }

    /// Index of each axis's value in combination `combo` (last axis fastest).
    pub fn combo_indices(&self, combo: usize) -> Vec<usize> {
        let mut rest = combo;
        let mut idx = vec![0; self.vary.len()];
        for (k, axis) in self.vary.iter().enumerate().rev() {
            idx[k] = rest % axis.values.len();
            rest /= axis.values.len();
        }
        idx
    }

    /// The combination index of per-axis value indices `idx`.
    pub fn combo_of(&self, idx: &[usize]) -> usize {
        self.vary
            .iter()
            .zip(idx)
            .fold(0, |c, (axis, &i)| c * axis.values.len() + i)
    }

    /// Field values of combination `combo`, one per axis.
    pub fn combo_values(&self, combo: usize) -> Vec<f64> {
        self.combo_indices(combo)
            .iter()
            .zip(&self.vary)
            .map(|(&i, a)| a.values[i])
            .collect()
    }

    /// Speed and field values of point `index`.
    pub fn inputs(&self, index: usize) -> (f64, Vec<f64>) {
        let (iv, combo) = self.split(index);
        (self.speeds_m_s[iv], self.combo_values(combo))
    }

    /// The case of every combination, each set field by field with [`Case::with_field`] and
    /// validated; the first failure names the field and the value.
    pub fn cases(&self) -> Result<Vec<Case>, SweepError> {
        (0..self.n_combos())
            .map(|combo| {
                let values = self.combo_values(combo);
                self.vary
                    .iter()
                    .zip(values)
                    .try_fold(self.case.clone(), |case, (axis, value)| {
                        case.with_field(&axis.field, value).map_err(|source| {
                            SweepError::InvalidPoint {
                                field: axis.field.clone(),
                                value,
                                source: Box::new(source),
                            }
                        })
                    })
            })
            .collect()
    }

    /// The spec as TOML text (floats in shortest round-trip form).
    pub fn to_toml(&self) -> String {
        // A derived Serialize of plain data with no maps keyed by non-strings cannot fail.
        toml::to_string(self).expect("grid spec serialises to TOML")
    }

    /// The first difference from `other`, in words, or `None` if they are equal.
    pub fn difference(&self, other: &GridSpec) -> Option<String> {
        if self == other {
            return None;
        }
        let fields = |s: &GridSpec| s.vary.iter().map(|a| a.field.clone()).collect::<Vec<_>>();
        Some(if self.method != other.method {
            format!(
                "method {} differs from {}",
                other.method.name(),
                self.method.name()
            )
        } else if self.speeds_m_s != other.speeds_m_s {
            "the speeds differ".into()
        } else if fields(self) != fields(other) {
            format!(
                "varied fields {:?} differ from {:?}",
                fields(other),
                fields(self)
            )
        } else if self.vary != other.vary {
            "the values of the varied fields differ".into()
        } else {
            "the base case differs".into()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::curve::Method;

    /// A map whose field combinations exceed [`MAX_COMBINATIONS`] is refused at once, naming
    /// the count and the limit, before any case is built (it would stall in `cases()`).
    #[test]
    fn too_many_field_combinations_are_refused_up_front() {
        let values = |n: usize| (0..n).map(|k| 1.6 + k as f64 * 1e-6).collect::<Vec<f64>>();
        let vary = vec![
            Axis {
                field: "magnets.pole_pitch_m".into(),
                values: values(1000),
            },
            Axis {
                field: "vehicle.mass_kg".into(),
                values: (0..101).map(|k| 5000.0 + k as f64).collect(),
            },
        ];
        let err = GridSpec::new(Case::default_case(), Method::Hill, vec![10.0], vary)
            .expect_err("101 000 combinations");
        let msg = err.to_string();
        assert!(msg.contains("101000") && msg.contains("100000"), "{msg}");
    }

    fn spec() -> GridSpec {
        let axis = |field: &str, values: Vec<f64>| Axis {
            field: field.into(),
            values,
        };
        let vary = vec![
            axis("magnets.pole_pitch_m", vec![1.7, 1.8, 1.9]),
            axis("magnets.count", vec![1.0, 2.0]),
        ];
        GridSpec::new(
            Case::default_case(),
            Method::Hill,
            vec![5.0, 5.0 + (0.1 + 0.2), 10.0],
            vary,
        )
        .unwrap()
    }

    #[test]
    fn point_indices_split_and_recombine() {
        let s = spec();
        assert_eq!((s.n_combos(), s.n_points()), (6, 18));
        for combo in 0..s.n_combos() {
            assert_eq!(s.combo_of(&s.combo_indices(combo)), combo);
        }
        assert_eq!(s.combo_values(3), vec![1.8, 2.0]);
        assert_eq!(s.inputs(10), (s.speeds_m_s[1], vec![1.8, 2.0]));
    }

    #[test]
    fn spec_round_trips_through_toml_bit_for_bit() {
        let mut s = spec();
        s.case.guideway.conductivity_s_m = 1.0 / 3.0 * 1e8;
        s.vary[0].values = vec![1.0 / 3.0 + 1.5, 1.7000000000000002, 1.9];
        let back: GridSpec = toml::from_str(&s.to_toml()).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.to_toml(), s.to_toml());
    }

    #[test]
    fn bad_points_name_the_field_and_value() {
        let mut s = spec();
        s.vary[0].values = vec![1.0, 1.8];
        let err = s.cases().unwrap_err().to_string();
        assert!(
            err.contains("magnets.pole_pitch_m") && err.contains("= 1"),
            "{err}"
        );
        let unknown = GridSpec::new(
            Case::default_case(),
            Method::Hill,
            vec![5.0],
            vec![Axis {
                field: "magnets.nothing".into(),
                values: vec![1.0],
            }],
        );
        assert!(unknown.unwrap_err().to_string().contains("magnets.nothing"));
        let text = GridSpec::new(
            Case::default_case(),
            Method::Hill,
            vec![5.0],
            vec![Axis {
                field: "name".into(),
                values: vec![1.0],
            }],
        );
        assert!(text.is_err());
        assert_eq!(
            field_value(&Case::default_case(), "magnets.pole_pitch_m"),
            Some(1.8)
        );
    }
}
