//! Source lines of case-file fields, for error messages.
//!
//! Validation names a field by its dotted path (`magnets.length_m`, `vehicle.inertia_kg_m2[1]`);
//! [`line_of`] finds the line of that field in the TOML text from the parser's spans. The
//! lookup is generic (no field names here): it walks the path through the spanned document
//! ([`toml::de::DeTable::parse`]). When the field itself is absent (a default value, or a
//! key that is missing) it falls back to the nearest enclosing key that is written, i.e. the
//! table header (`[vehicle]`) or the array (`inertia_kg_m2 = [...]`).

use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One step of a dotted path: a table key or an array index.
#[derive(Debug, PartialEq)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// `a.b[2].c` → `[Key(a), Key(b), Index(2), Key(c)]`; `None` when the path is malformed.
fn steps(path: &str) -> Option<Vec<Step<'_>>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if key.is_empty() {
            return None;
        }
        out.push(Step::Key(key));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            out.push(Step::Index(rest.get(1..close)?.trim().parse().ok()?));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return None;
            }
        }
    }
    Some(out)
}

/// 1-based line of byte offset `at` in `text`.
fn line_at(text: &str, at: usize) -> usize {
    let at = at.min(text.len());
    text.as_bytes()[..at]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The 1-based line in `text` of the field at dotted `path`, or of its nearest enclosing
/// written key when the field is absent; `None` when the text does not parse or not even the
/// first key of the path is written.
pub(crate) fn line_of(text: &str, path: &str) -> Option<usize> {
    let steps = steps(path)?;
    let doc = DeTable::parse(text).ok()?;
    // Span of the deepest written element of the path: a key, or an array element.
    let mut found: Option<usize> = None;
    let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
    let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
    for step in &steps {
        let value: &Spanned<DeValue<'_>> = match (step, table, array) {
            (Step::Key(k), Some(t), _) => {
                let Some((key, value)) = t.iter().find(|(key, _)| key.get_ref().as_ref() == *k)
                else {
                    break;
                };
                found = Some(key.span().start);
                value
            }
            (Step::Index(i), _, Some(a)) => {
                let Some(value) = a.get(*i) else { break };
                found = Some(value.span().start);
                value
            }
            _ => break,
        };
        (table, array) = match value.get_ref() {
            DeValue::Table(t) => (Some(t), None),
            DeValue::Array(a) => (None, Some(&a[..])),
            _ => (None, None),
        };
    }
    found.map(|at| line_at(text, at))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "version = 1\n\
        name = \"n\"\n\
        \n\
        [vehicle]\n\
        mass_kg = 5.0\n\
        inertia_kg_m2 = [1.0,\n    2.0, 3.0]\n\
        free_dofs = [\"z\"]\n\
        [magnets]\n\
        count = 2\n\
        point = { x_m = 1.0 }\n";

    #[test]
    fn paths_split_into_keys_and_indices() {
        assert_eq!(
            steps("a.b[2][3].c"),
            Some(vec![
                Step::Key("a"),
                Step::Key("b"),
                Step::Index(2),
                Step::Index(3),
                Step::Key("c")
            ])
        );
        for bad in ["", "a..b", "a[x]", "a[1", "a[1]b", ".a"] {
            assert_eq!(steps(bad), None, "{bad}");
        }
    }

    #[test]
    fn fields_array_elements_and_inline_tables_are_found() {
        assert_eq!(line_of(TEXT, "version"), Some(1));
        assert_eq!(line_of(TEXT, "name"), Some(2));
        assert_eq!(line_of(TEXT, "vehicle.mass_kg"), Some(5));
        assert_eq!(line_of(TEXT, "vehicle.inertia_kg_m2"), Some(6));
        assert_eq!(line_of(TEXT, "vehicle.inertia_kg_m2[0]"), Some(6));
        assert_eq!(line_of(TEXT, "vehicle.inertia_kg_m2[2]"), Some(7));
        assert_eq!(line_of(TEXT, "vehicle.free_dofs[0]"), Some(8));
        assert_eq!(line_of(TEXT, "magnets.count"), Some(10));
        assert_eq!(line_of(TEXT, "magnets.point.x_m"), Some(11));
    }

    #[test]
    fn absent_fields_fall_back_to_the_enclosing_key() {
        // A defaulted field: the table header.
        assert_eq!(line_of(TEXT, "vehicle.gravity_m_s2"), Some(4));
        assert_eq!(line_of(TEXT, "magnets.length_m"), Some(9));
        // An index past the end: the array's key.
        assert_eq!(line_of(TEXT, "vehicle.inertia_kg_m2[7]"), Some(6));
        // A key below a number: the number's key.
        assert_eq!(line_of(TEXT, "vehicle.mass_kg.x"), Some(5));
        // Nothing of the path written, a malformed path, or text that does not parse.
        assert_eq!(line_of(TEXT, "numerics.window_tolerance"), None);
        assert_eq!(line_of(TEXT, "vehicle..mass_kg"), None);
        assert_eq!(line_of("version = = 1", "version"), None);
    }
}
