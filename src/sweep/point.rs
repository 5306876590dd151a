//! One grid point: its computation and its row in the tables.
//!
//! A row holds the inputs (index, speed, field values), the equilibrium gap, the least-damped
//! mode (dof, ζ, frequency, Re λ, ambiguity) and the outcome. Points without a damping factor
//! (no equilibrium, numerical failure) keep their row with empty mode fields and a message.

use super::grid::GridSpec;
use crate::case::Case;
use crate::model::Maglev;
use crate::report::csv::format_f64;
use crate::report::CsvValue;
use crate::stability::curve::{stability_point, Outcome, StabilityPoint};
use serde::Serialize;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What a point produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OutcomeTag {
    /// Modes were computed; the row holds the least-damped one.
    Modes,
    /// No equilibrium gap in the case's range.
    NoEquilibrium,
    /// A numerical failure.
    Failed,
}

impl OutcomeTag {
    /// The name used in tables.
    pub fn name(self) -> &'static str {
        match self {
            OutcomeTag::Modes => "modes",
            OutcomeTag::NoEquilibrium => "no_equilibrium",
            OutcomeTag::Failed => "failed",
        }
    }

    fn parse(s: &str) -> Option<OutcomeTag> {
        [
            OutcomeTag::Modes,
            OutcomeTag::NoEquilibrium,
            OutcomeTag::Failed,
        ]
        .into_iter()
        .find(|t| t.name() == s)
    }
}

/// The result of one grid point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointRow {
    /// Point index in the grid.
    pub index: usize,
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Values of the varied fields, in the order of the grid's axes.
    pub values: Vec<f64>,
    /// Equilibrium gap (m), when found.
    pub gap_m: Option<f64>,
    /// Quasi-static heave frequency (Hz), when an equilibrium was found.
    pub quasi_static_hz: Option<f64>,
    /// Dof of the least-damped mode.
    pub mode: Option<String>,
    /// Damping factor ζ of the least-damped mode.
    pub zeta: Option<f64>,
    /// Its frequency (Hz).
    pub frequency_hz: Option<f64>,
    /// Re λ of its exponent (1/s).
    pub exponent_re: Option<f64>,
    /// Its identification is ambiguous.
    pub ambiguous: Option<bool>,
    /// What the point produced.
    pub outcome: OutcomeTag,
    /// Why there is no damping factor (empty for modes); one line.
    pub message: String,
}

/// Columns of the fixed part after the field values.
const RESULT_COLUMNS: [&str; 9] = [
    "gap_m",
    "quasi_static_hz",
    "mode",
    "zeta",
    "frequency_hz",
    "exponent_re",
    "ambiguous",
    "outcome",
    "message",
];

/// Computes point `index` of `spec` with `model` built from `case` (the point's case). A panic
/// inside the numerics becomes a `failed` outcome rather than ending the run.
pub fn evaluate(spec: &GridSpec, index: usize, model: &Maglev, case: &Case) -> PointRow {
    let (speed, values) = spec.inputs(index);
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    match catch_unwind(AssertUnwindSafe(|| {
        stability_point(model, speed, range, spec.method)
    })) {
        Ok(point) => PointRow::from_point(index, values, &point).finite_or_failed(),
        Err(payload) => {
            let text = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            PointRow::empty(
                index,
                speed,
                values,
                OutcomeTag::Failed,
                &format!("panicked: {text}"),
            )
        }
    }
}

impl PointRow {
    fn empty(
        index: usize,
        speed_m_s: f64,
        values: Vec<f64>,
        outcome: OutcomeTag,
        message: &str,
    ) -> PointRow {
        PointRow {
            index,
            speed_m_s,
            values,
            gap_m: None,
            quasi_static_hz: None,
            mode: None,
            zeta: None,
            frequency_hz: None,
            exponent_re: None,
            ambiguous: None,
            outcome,
            message: message.replace(['\n', '\r'], " "),
        }
    }

    /// The row of a computed stability point.
    pub fn from_point(index: usize, values: Vec<f64>, p: &StabilityPoint) -> PointRow {
        let (tag, message) = match &p.outcome {
            Outcome::Modes { .. } => (OutcomeTag::Modes, ""),
            Outcome::NoEquilibrium { reason } => (OutcomeTag::NoEquilibrium, reason.as_str()),
            Outcome::Failed { message } => (OutcomeTag::Failed, message.as_str()),
        };
        let mut row = PointRow::empty(index, p.speed_m_s, values, tag, message);
        row.gap_m = p.gap_m;
        row.quasi_static_hz = p.quasi_static_hz;
        if let Some(m) = p.least_damped() {
            row.mode = Some(m.dof.clone());
            row.zeta = Some(m.zeta);
            row.frequency_hz = Some(m.frequency_hz);
            row.exponent_re = Some(m.exponent_re);
            row.ambiguous = Some(m.ambiguous);
        }
        row
    }

    /// ζ, or NaN for a point without a damping factor.
    pub fn zeta_or_nan(&self) -> f64 {
        self.zeta.unwrap_or(f64::NAN)
    }

    /// The table header for a grid varying `fields`.
    pub fn header(fields: &[String]) -> Vec<String> {
        let mut h = vec!["index".to_string(), "speed_m_s".to_string()];
        h.extend(fields.iter().cloned());
        h.extend(RESULT_COLUMNS.iter().map(|s| s.to_string()));
        h
    }

    /// The row's fields, in [`PointRow::header`] order.
    pub fn csv_values(&self) -> Vec<CsvValue> {
        let mut v: Vec<CsvValue> = vec![self.index.into(), self.speed_m_s.into()];
        v.extend(self.values.iter().map(|&x| CsvValue::from(x)));
        v.extend([
            self.gap_m.into(),
            self.quasi_static_hz.into(),
            self.mode.clone().into(),
            self.zeta.into(),
            self.frequency_hz.into(),
            self.exponent_re.into(),
            self.ambiguous.map(|a| if a { "yes" } else { "no" }).into(),
            self.outcome.name().into(),
            self.message.as_str().into(),
        ]);
        v
    }

    /// The row's fields as plain text (unquoted), in [`PointRow::header`] order: what the
    /// journal writes (through the `csv` crate) and its checksum covers.
    pub fn text_fields(&self) -> Vec<String> {
        self.csv_values()
            .iter()
            .map(|v| match v {
                CsvValue::Num(x) => format_f64(*x),
                CsvValue::Int(i) => i.to_string(),
                CsvValue::Text(t) => t.clone(),
                CsvValue::Empty => String::new(),
            })
            .collect()
    }

    /// Reads a row from its fields `f` ([`PointRow::text_fields`]) of a table varying
    /// `n_fields` fields.
    pub fn from_fields<S: AsRef<str>>(f: &[S], n_fields: usize) -> Result<PointRow, String> {
        let want = 2 + n_fields + RESULT_COLUMNS.len();
        if f.len() != want {
            return Err(format!("{} fields, expected {want}", f.len()));
        }
        let f: Vec<&str> = f.iter().map(AsRef::as_ref).collect();
        let num = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{s}` is not a finite number"))
        };
        let opt = |s: &str| {
            if s.is_empty() {
                Ok(None)
            } else {
                num(s).map(Some)
            }
        };
        let r = &f[2 + n_fields..];
        let ambiguous = match r[6] {
            "" => None,
            "yes" => Some(true),
            "no" => Some(false),
            other => return Err(format!("ambiguous `{other}` is not yes or no")),
        };
        Ok(PointRow {
            index: f[0]
                .parse()
                .map_err(|_| format!("index `{}` is not a point index", f[0]))?,
            speed_m_s: num(f[1])?,
            values: f[2..2 + n_fields]
                .iter()
                .map(|s| num(s))
                .collect::<Result<_, _>>()?,
            gap_m: opt(r[0])?,
            quasi_static_hz: opt(r[1])?,
            mode: (!r[2].is_empty()).then(|| r[2].to_string()),
            zeta: opt(r[3])?,
            frequency_hz: opt(r[4])?,
            exponent_re: opt(r[5])?,
            ambiguous,
            outcome: OutcomeTag::parse(r[7])
                .ok_or_else(|| format!("unknown outcome `{}`", r[7]))?,
            message: r[8].to_string(),
        })
    }

    /// A row whose numbers are all finite, or else the same point as a `failed` outcome naming
    /// the first quantity that is not (issue 21: a non-finite result is an outcome with a
    /// message, never a number in a table).
    pub fn finite_or_failed(self) -> PointRow {
        let named = [
            ("gap_m", self.gap_m),
            ("quasi_static_hz", self.quasi_static_hz),
            ("zeta", self.zeta),
            ("frequency_hz", self.frequency_hz),
            ("exponent_re", self.exponent_re),
        ];
        match named
            .iter()
            .find(|(_, v)| v.is_some_and(|x| !x.is_finite()))
        {
            None => self,
            Some((name, v)) => PointRow::empty(
                self.index,
                self.speed_m_s,
                self.values.clone(),
                OutcomeTag::Failed,
                &format!(
                    "{name} = {} is not a finite number",
                    format_f64(v.unwrap_or(f64::NAN))
                ),
            ),
        }
    }

    /// The row's inputs equal point `index` of `spec`, bit for bit.
    pub fn matches_grid(&self, spec: &GridSpec) -> bool {
        if self.index >= spec.n_points() {
            return false;
        }
        let (speed, values) = spec.inputs(self.index);
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        same(speed, self.speed_m_s)
            && values.len() == self.values.len()
            && values.iter().zip(&self.values).all(|(&a, &b)| same(a, b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_through_text_fields() {
        let mut row = PointRow::empty(
            7,
            1.0 / 3.0,
            vec![0.1 + 0.2, 2.0],
            OutcomeTag::Failed,
            "a, \"quoted\"\nmessage",
        );
        let back = PointRow::from_fields(&row.text_fields(), 2).unwrap();
        assert_eq!(back, row);
        assert_eq!(back.message, "a, \"quoted\" message");
        row.outcome = OutcomeTag::Modes;
        row.message.clear();
        (row.gap_m, row.zeta, row.mode, row.ambiguous) = (
            Some(0.1524 + 1.0 / 3.0e17),
            Some(-1.5e-7),
            Some("z".into()),
            Some(false),
        );
        let back = PointRow::from_fields(&row.text_fields(), 2).unwrap();
        assert_eq!(back, row);
        assert_eq!(back.zeta.unwrap().to_bits(), (-1.5e-7f64).to_bits());
        assert!(PointRow::from_fields(&["1", "2"], 2).is_err());
        let mut f = row.text_fields();
        f[11] = "maybe".into();
        assert!(PointRow::from_fields(&f, 2).is_err());
        f = row.text_fields();
        f[7] = "NaN".into();
        assert!(
            PointRow::from_fields(&f, 2).is_err(),
            "a NaN ζ is not read back"
        );
    }

    /// A NaN or infinite result becomes a `failed` point naming the quantity.
    #[test]
    fn non_finite_results_become_failed_outcomes() {
        let mut row = PointRow::empty(3, 10.0, vec![1.8], OutcomeTag::Modes, "");
        (row.gap_m, row.zeta, row.mode) = (Some(0.15), Some(f64::NAN), Some("z".into()));
        let failed = row.clone().finite_or_failed();
        assert_eq!(failed.outcome, OutcomeTag::Failed);
        assert_eq!((failed.zeta, failed.gap_m), (None, None));
        assert_eq!(failed.message, "zeta = NaN is not a finite number");
        row.zeta = Some(0.01);
        assert_eq!(row.clone().finite_or_failed(), row);
    }
}
