//! One grid point: its computation and its row in the tables.
//!
//! A row holds the inputs (index, speed, field values), the equilibrium gap, the least-damped
//! mode (dof, ζ, frequency, Re λ, ambiguity) and the outcome. Points without a damping factor
//! (no equilibrium, numerical failure) keep their row with empty mode fields and a message.

use super::grid::GridSpec;
use crate::case::Case;
use crate::model::Maglev;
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
        Ok(point) => PointRow::from_point(index, values, &point),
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

    /// The row as one CSV line with its final `\n`.
    pub fn csv_line(&self) -> String {
        let fields: Vec<String> = self.csv_values().iter().map(ToString::to_string).collect();
        format!("{}\n", fields.join(","))
    }

    /// Reads a row from its CSV `line` (without the line end) of a table varying `n_fields`
    /// fields.
    pub fn parse(line: &str, n_fields: usize) -> Result<PointRow, String> {
        let f = split_csv_line(line)?;
        let want = 2 + n_fields + RESULT_COLUMNS.len();
        if f.len() != want {
            return Err(format!("{} fields, expected {want}", f.len()));
        }
        let num = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| format!("`{s}` is not a number"))
        };
        let opt = |s: &str| {
            if s.is_empty() {
                Ok(None)
            } else {
                num(s).map(Some)
            }
        };
        let r = &f[2 + n_fields..];
        let ambiguous = match r[6].as_str() {
            "" => None,
            "yes" => Some(true),
            "no" => Some(false),
            other => return Err(format!("ambiguous `{other}` is not yes or no")),
        };
        Ok(PointRow {
            index: f[0]
                .parse()
                .map_err(|_| format!("index `{}` is not a point index", f[0]))?,
            speed_m_s: num(&f[1])?,
            values: f[2..2 + n_fields]
                .iter()
                .map(|s| num(s))
                .collect::<Result<_, _>>()?,
            gap_m: opt(&r[0])?,
            quasi_static_hz: opt(&r[1])?,
            mode: (!r[2].is_empty()).then(|| r[2].clone()),
            zeta: opt(&r[3])?,
            frequency_hz: opt(&r[4])?,
            exponent_re: opt(&r[5])?,
            ambiguous,
            outcome: OutcomeTag::parse(&r[7])
                .ok_or_else(|| format!("unknown outcome `{}`", r[7]))?,
            message: r[8].clone(),
        })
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

/// Splits one CSV line into fields (RFC 4180 quoting with doubled inner quotes), the inverse of
/// [`CsvValue`]'s formatting.
fn split_csv_line(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        let mut field = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        field.push('"');
                    }
                    Some('"') => break,
                    Some(c) => field.push(c),
                    None => return Err("unterminated quoted field".into()),
                }
            }
            if !matches!(chars.peek(), None | Some(',')) {
                return Err("text after a quoted field".into());
            }
        } else {
            while let Some(&c) = chars.peek() {
                if c == ',' {
                    break;
                }
                field.push(c);
                chars.next();
            }
        }
        fields.push(field);
        if chars.next().is_none() {
            return Ok(fields);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_through_csv_lines() {
        let mut row = PointRow::empty(
            7,
            1.0 / 3.0,
            vec![0.1 + 0.2, 2.0],
            OutcomeTag::Failed,
            "a, \"quoted\"\nmessage",
        );
        let back = PointRow::parse(row.csv_line().trim_end_matches('\n'), 2).unwrap();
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
        let back = PointRow::parse(row.csv_line().trim_end_matches('\n'), 2).unwrap();
        assert_eq!(back, row);
        assert_eq!(back.zeta.unwrap().to_bits(), (-1.5e-7f64).to_bits());
        assert!(PointRow::parse("1,2", 2).is_err());
        assert!(PointRow::parse(&row.csv_line().replace("modes", "maybe"), 2).is_err());
    }
}
