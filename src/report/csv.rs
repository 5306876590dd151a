//! CSV tables of results, written so that numbers read back exactly.
//!
//! Floating-point fields use Rust's shortest round-trip representation (plain decimal for
//! 1e-4 <= |v| < 1e15, otherwise scientific, e.g. `1.5e-7`), so that parsing a field back with
//! `str::parse::<f64>` gives the identical `f64`; NaN and infinities print as `NaN`, `inf`,
//! `-inf`, which `str::parse` also accepts. Text fields are quoted (RFC 4180, doubled inner
//! quotes) only when they contain a comma, a quote, a line break or leading/trailing spaces.

use super::output::{write_atomic, OutputError};
use std::fmt;
use std::path::Path;

/// One field of a CSV table.
#[derive(Debug, Clone, PartialEq)]
pub enum CsvValue {
    /// A floating-point number, printed in shortest round-trip form.
    Num(f64),
    /// An integer.
    Int(i64),
    /// Free text, quoted when needed.
    Text(String),
    /// An empty field.
    Empty,
}

impl From<f64> for CsvValue {
    fn from(v: f64) -> Self {
        CsvValue::Num(v)
    }
}
impl From<i64> for CsvValue {
    fn from(v: i64) -> Self {
        CsvValue::Int(v)
    }
}
impl From<usize> for CsvValue {
    fn from(v: usize) -> Self {
        i64::try_from(v).map_or(CsvValue::Num(v as f64), CsvValue::Int)
    }
}
impl From<&str> for CsvValue {
    fn from(v: &str) -> Self {
        CsvValue::Text(v.to_string())
    }
}
impl From<String> for CsvValue {
    fn from(v: String) -> Self {
        CsvValue::Text(v)
    }
}
impl<T: Into<CsvValue>> From<Option<T>> for CsvValue {
    fn from(v: Option<T>) -> Self {
        v.map_or(CsvValue::Empty, Into::into)
    }
}

/// Formats `v` so that `parse::<f64>()` returns exactly `v`.
pub fn format_f64(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if v == 0.0 || (1e-4..1e15).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Quotes a text field if it would otherwise be misread.
fn quote(s: &str) -> String {
    let needs = s.contains([',', '"', '\n', '\r']) || s.trim() != s;
    if needs {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl fmt::Display for CsvValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CsvValue::Num(v) => f.write_str(&format_f64(*v)),
            CsvValue::Int(i) => write!(f, "{i}"),
            CsvValue::Text(s) => f.write_str(&quote(s)),
            CsvValue::Empty => Ok(()),
        }
    }
}

/// A table with a header row; every row should have as many fields as the header.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CsvTable {
    /// Column names, with units (e.g. `speed_m_s`).
    pub header: Vec<String>,
    /// Data rows.
    pub rows: Vec<Vec<CsvValue>>,
}

impl CsvTable {
    /// An empty table with the given column names.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        CsvTable {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn push(&mut self, row: Vec<CsvValue>) {
        self.rows.push(row);
    }

    /// Writes the table atomically to `path`; a row whose length differs from the header's, or
    /// a number that is NaN or infinite, is an error and nothing is written: a result that is
    /// not a finite number must reach the table as an outcome with a message (or an empty
    /// field), never as `NaN` or `inf`.
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        if let Some(e) = self.first_non_finite(path) {
            return Err(e);
        }
        let expected = self.header.len();
        if let Some((row, r)) = self
            .rows
            .iter()
            .enumerate()
            .find(|(_, r)| r.len() != expected)
        {
            return Err(OutputError::CsvShape {
                path: path.to_path_buf(),
                row,
                expected,
                got: r.len(),
            });
        }
        write_atomic(path, self.to_string().as_bytes())
    }
}

impl CsvTable {
    /// The first NaN or infinite number of the table, as the error that names it.
    fn first_non_finite(&self, path: &Path) -> Option<OutputError> {
        self.rows.iter().enumerate().find_map(|(row, r)| {
            r.iter().enumerate().find_map(|(k, v)| match v {
                CsvValue::Num(x) if !x.is_finite() => Some(OutputError::NonFinite {
                    path: path.to_path_buf(),
                    row,
                    column: self.header.get(k).cloned().unwrap_or_default(),
                    value: format_f64(*x),
                }),
                _ => None,
            })
        })
    }
}

/// The whole table as CSV text, one `\n`-terminated line per row after the header.
impl fmt::Display for CsvTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let header: Vec<String> = self.header.iter().map(|h| quote(h)).collect();
        writeln!(f, "{}", header.join(","))?;
        for row in &self.rows {
            let fields: Vec<String> = row.iter().map(ToString::to_string).collect();
            writeln!(f, "{}", fields.join(","))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_exactly() {
        let values = [
            0.1 + 0.2,
            -0.0,
            1.0 / 3.0,
            6.02214076e23,
            -1.602176634e-19,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            1e15,
            9.999999999999999e14,
            1e-4,
            123456.789,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for v in values {
            let s = format_f64(v);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v} printed as {s}");
        }
        assert!(format_f64(f64::NAN).parse::<f64>().unwrap().is_nan());
        assert_eq!(format_f64(1.5e-7), "1.5e-7");
        assert_eq!(format_f64(0.25), "0.25");
    }

    #[test]
    fn table_text_quotes_only_when_needed() {
        let mut t = CsvTable::new(["speed_m_s", "note, remark"]);
        t.push(vec![100.0.into(), "plain".into()]);
        t.push(vec![0.1.into(), "say \"hi\", twice".into()]);
        t.push(vec![CsvValue::Int(3), CsvValue::Empty]);
        let text = t.to_string();
        assert_eq!(
            text,
            "speed_m_s,\"note, remark\"\n100,plain\n0.1,\"say \"\"hi\"\", twice\"\n3,\n"
        );
    }

    #[test]
    fn written_table_parses_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let xs: Vec<f64> = (0..50)
            .map(|i| (i as f64 * 0.37).sin() * 10f64.powi(i - 25))
            .collect();
        let mut t = CsvTable::new(["x"]);
        xs.iter().for_each(|&x| t.push(vec![x.into()]));
        t.write(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let back: Vec<f64> = text.lines().skip(1).map(|l| l.parse().unwrap()).collect();
        assert_eq!(back, xs);
    }

    /// Issue 21 item 4: `forces` wrote `NaN` and `-inf` into `forces.csv`. A table holding a
    /// non-finite number is refused, naming the row and column, and nothing is written.
    #[test]
    fn non_finite_numbers_are_refused_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nan.csv");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut t = CsvTable::new(["speed_m_s", "lift_n"]);
            t.push(vec![1.0.into(), 2.0.into()]);
            t.push(vec![1.0.into(), bad.into()]);
            let msg = t.write(&path).unwrap_err().to_string();
            assert!(
                msg.contains("row 1") && msg.contains("`lift_n`") && msg.contains(&format_f64(bad)),
                "{msg}"
            );
            assert!(!path.exists());
        }
    }

    #[test]
    fn ragged_row_is_rejected_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.csv");
        let mut t = CsvTable::new(["a", "b"]);
        t.push(vec![1.0.into()]);
        let err = t.write(&path).unwrap_err();
        assert!(matches!(
            err,
            OutputError::CsvShape {
                row: 0,
                expected: 2,
                got: 1,
                ..
            }
        ));
        assert!(!path.exists());
    }
}
