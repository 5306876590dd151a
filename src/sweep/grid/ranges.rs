//! The value lists of the command line: `A:B:STEP` or comma lists ([`parse_range`]), their
//! lengths counted without making them, and the size check of the `--vary` texts.

use super::{MAX_COMBINATIONS, MAX_POINTS};
use crate::sweep::SweepError;

/// Parses `A:B:STEP` (B included within half a step; values `A + k STEP`) or a comma list of
/// strictly increasing finite numbers. `what` names the argument in messages.
pub fn parse_range(what: &str, text: &str) -> Result<Vec<f64>, SweepError> {
    let bad = |why: &str| SweepError::BadRange {
        what: what.into(),
        text: text.into(),
        why: why.into(),
    };
    let numbers = |s: &str| -> Result<Vec<f64>, SweepError> {
        s.split([':', ','])
            .map(|p| p.trim().parse::<f64>().map_err(|_| bad("not a number")))
            .collect()
    };
    let values = if text.contains(':') {
        let [a, b, step] = numbers(text)?[..] else {
            return Err(bad("needs three fields"));
        };
        if !(a.is_finite() && b.is_finite() && step.is_finite() && step > 0.0 && a <= b) {
            return Err(bad("bad range"));
        }
        let n = ((b - a) / step + 0.5).floor() + 1.0;
        if n > MAX_POINTS as f64 {
            return Err(bad("too many values"));
        }
        (0..n as usize).map(|k| a + k as f64 * step).collect()
    } else {
        numbers(text)?
    };
    if values.iter().any(|v| !v.is_finite()) || values.windows(2).any(|w| w[1] <= w[0]) {
        return Err(bad("values must be finite and strictly increasing"));
    }
    Ok(values)
}

/// How many values [`parse_range`] would give for `text`, counted without making them (a
/// comma list counts its items; `A:B:STEP` its steps, in f64 so that no count overflows).
/// `None` when the text is not a range; [`parse_range`] then says why.
pub fn range_len(text: &str) -> Option<f64> {
    if text.contains(':') {
        let parts: Vec<f64> = text
            .split(':')
            .map(|p| p.trim().parse::<f64>().ok())
            .collect::<Option<_>>()?;
        let [a, b, step] = parts[..] else { return None };
        (a.is_finite() && b.is_finite() && step.is_finite() && step > 0.0 && a <= b)
            .then(|| ((b - a) / step + 0.5).floor() + 1.0)
    } else {
        Some(text.split(',').count() as f64)
    }
}

/// Checks the size of a grid from the `--vary` texts `FIELD=RANGE` alone, before any value
/// list is made (issue 21: 60 flags of 1e7 values each were all made, 4.8 GB, before the
/// duplicate check): each field once, at most [`MAX_COMBINATIONS`] combinations.
pub fn check_vary_texts(texts: &[String]) -> Result<(), SweepError> {
    let mut combos = 1.0_f64;
    let mut fields: Vec<&str> = Vec::new();
    for t in texts {
        let Some((field, range)) = t.split_once('=') else {
            continue;
        };
        let field = field.trim();
        if fields.contains(&field) {
            return Err(SweepError::BadGrid(format!(
                "--vary {field} is given twice"
            )));
        }
        fields.push(field);
        combos *= range_len(range).unwrap_or(1.0);
    }
    if combos > MAX_COMBINATIONS as f64 {
        return Err(SweepError::BadGrid(format!(
            "--vary: {combos:.3e} field combinations of {}; at most {MAX_COMBINATIONS} (each is a case checked before the run): fewer values (a larger STEP) or fewer --vary fields",
            fields.join(", ")
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_inclusively_and_reject_nonsense() {
        assert_eq!(
            parse_range("x", "1.6:2.0:0.2").unwrap(),
            vec![1.6, 1.8, 2.0]
        );
        assert_eq!(parse_range("x", "1,2.5").unwrap(), vec![1.0, 2.5]);
        for bad in ["", "2:1:1", "1:2:0", "1:2", "a", "2,1", "1,1", "nan"] {
            assert!(parse_range("x", bad).is_err(), "{bad}");
        }
    }
}
