//! Reading a journal back: [`read_journal`] verifies the header and every row (module docs
//! of [`super`]) and keeps the rows of the grid and the shard.

use super::format::{digest_line, header_lines, row_crc};
use super::JOURNAL_FILE;
use crate::sweep::grid::{GridSpec, SPEC_FILE};
use crate::sweep::point::PointRow;
use crate::sweep::shard::Shard;
use crate::sweep::SweepError;
use std::path::Path;

/// What [`read_journal`] found: verified rows (sorted by point index, each once) and the
/// damaged lines.
#[derive(Debug, Default)]
pub struct JournalRead {
    /// Rows whose checksum verified, that belong to the grid and the shard.
    pub rows: Vec<PointRow>,
    /// `(line, why)` of every damaged row (one-based line of the file); their points are
    /// missing from `rows`.
    pub damaged: Vec<(usize, String)>,
}

/// Reads and verifies the journal in `dir` (see the module docs) against `spec` and `shard`.
/// A missing journal has no rows; a journal whose header is not that of `spec` is refused.
pub fn read_journal(dir: &Path, spec: &GridSpec, shard: Shard) -> Result<JournalRead, SweepError> {
    let path = dir.join(JOURNAL_FILE);
    let bytes = match std::fs::read(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(JournalRead::default()),
        Err(source) => return Err(SweepError::Read { path, source }),
    };
    parse_journal(&bytes, spec, shard).map_err(|(line, message)| SweepError::Malformed {
        path,
        line,
        message,
    })
}

/// [`read_journal`] on the bytes of a journal; errors are `(line, message)`.
pub fn parse_journal(
    bytes: &[u8],
    spec: &GridSpec,
    shard: Shard,
) -> Result<JournalRead, (usize, String)> {
    let header = header_lines(spec);
    let mut out = JournalRead::default();
    if bytes.is_empty() {
        return Ok(out);
    }
    check_header(bytes, &header, spec)?;
    let body = &bytes[header.len()..];
    let n_columns = PointRow::header(&vec![String::new(); spec.vary.len()]).len() + 1;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(body);
    let mut record = csv::StringRecord::new();
    let mut rows: Vec<(usize, PointRow)> = Vec::new();
    loop {
        let line = reader.position().line() as usize + 2;
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                // Not UTF-8 or similar: the rest of the file cannot be trusted to split into
                // the same records; everything from here on is damaged.
                out.damaged.push((line, format!("unreadable: {e}")));
                break;
            }
        }
        let end = reader.position().byte() as usize;
        let terminated = end > 0 && matches!(body.get(end - 1), Some(b'\n'));
        let fields: Vec<&str> = record.iter().collect();
        let verdict = if !terminated {
            Err("cut short (a run killed while writing it)".to_string())
        } else if fields.len() != n_columns {
            Err(format!("{} fields, expected {n_columns}", fields.len()))
        } else if row_crc(&fields[..n_columns - 1]) != fields[n_columns - 1] {
            Err("checksum does not match the row (the row was changed)".to_string())
        } else {
            PointRow::from_fields(&fields[..n_columns - 1], spec.vary.len())
        };
        match verdict {
            Ok(row) => rows.push((line, row)),
            Err(why) => out.damaged.push((line, why)),
        }
    }
    out.rows = checked_rows(rows, spec, shard)?;
    Ok(out)
}

/// The journal's first lines must be this grid's header: the digest line (another grid, case
/// or program version otherwise) and the column header.
fn check_header(bytes: &[u8], header: &str, spec: &GridSpec) -> Result<(), (usize, String)> {
    if bytes.starts_with(header.as_bytes()) {
        return Ok(());
    }
    let first = digest_line(spec);
    Err(if !bytes.starts_with(first.as_bytes()) {
        (
            1,
            format!(
                "not the journal of this grid: expected `{}` (another grid or case, another program version, or a damaged header); use another --out or remove it",
                first.trim_end()
            ),
        )
    } else {
        (
            2,
            "damaged column header; remove the journal or use another --out".to_string(),
        )
    })
}

/// The verified rows `(line, row)` in point order: each on the grid and in `shard`, a point
/// written twice only with the same results (kept once).
fn checked_rows(
    mut rows: Vec<(usize, PointRow)>,
    spec: &GridSpec,
    shard: Shard,
) -> Result<Vec<PointRow>, (usize, String)> {
    for (line, row) in &rows {
        if !row.matches_grid(spec) {
            return Err((
                *line,
                format!("point {} does not match the grid in {SPEC_FILE}", row.index),
            ));
        }
        if !shard.contains(row.index) {
            return Err((
                *line,
                format!("point {} is not in shard {shard}", row.index),
            ));
        }
    }
    rows.sort_by_key(|(_, r)| r.index);
    let mut out: Vec<PointRow> = Vec::with_capacity(rows.len());
    for (line, row) in rows {
        match out.last() {
            Some(last) if last.index == row.index && *last == row => {}
            Some(last) if last.index == row.index => {
                return Err((
                    line,
                    format!("point {} appears twice with different results", row.index),
                ))
            }
            _ => out.push(row),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::format::{journal_line, JOURNAL_VERSION};
    use super::*;
    use crate::case::Case;
    use crate::stability::curve::Method;
    use crate::sweep::{Axis, OutcomeTag};
    use proptest::prelude::*;

    fn spec() -> GridSpec {
        let vary = vec![Axis {
            field: "magnets.pole_pitch_m".into(),
            values: vec![1.7, 1.8, 1.9],
        }];
        GridSpec::new(
            Case::default_case(),
            Method::Hill,
            vec![0.5, 12.0, 20.0],
            vary,
        )
        .unwrap()
    }

    /// Rows like a real map's: no equilibrium at the slowest speed, modes elsewhere, a message
    /// with a comma, a quote and a line break.
    fn rows(spec: &GridSpec) -> Vec<PointRow> {
        (0..spec.n_points())
            .map(|i| {
                let (speed, values) = spec.inputs(i);
                let modes = speed > 1.0;
                PointRow {
                    index: i,
                    speed_m_s: speed,
                    values,
                    gap_m: modes.then_some(0.1524 + i as f64 * 1.0e-3 / 3.0),
                    quasi_static_hz: modes.then_some(1.726 + i as f64 / 7.0),
                    mode: modes.then(|| "z".to_string()),
                    zeta: modes.then_some(0.0293 - i as f64 * 0.011 / 3.0),
                    frequency_hz: modes.then_some(1.73 + i as f64 / 9.0),
                    exponent_re: modes.then_some(-0.3175 + i as f64 / 11.0),
                    ambiguous: modes.then_some(i % 2 == 0),
                    outcome: if modes {
                        OutcomeTag::Modes
                    } else {
                        OutcomeTag::NoEquilibrium
                    },
                    zeta_hill: modes.then_some(0.0293 - i as f64 * 0.011 / 3.0 + 1e-9),
                    route_difference: modes.then_some(1e-9),
                    routes_differ: modes.then_some(i % 3 == 0),
                    note: if modes && i % 2 == 0 {
                        format!("runner-up harmonic, \"k = -1\" ({i})")
                    } else {
                        String::new()
                    },
                    message: if modes {
                        String::new()
                    } else {
                        format!("lift 12.5 N, \"far\" below\nthe weight ({i})")
                    },
                }
            })
            .collect()
    }

    fn journal(spec: &GridSpec, rows: &[PointRow]) -> String {
        let mut text = header_lines(spec);
        rows.iter().for_each(|r| text.push_str(&journal_line(r)));
        text
    }

    /// No accepted row differs from the row that was written.
    fn only_true_rows(read: &JournalRead, truth: &[PointRow]) -> bool {
        read.rows.iter().all(|r| truth.contains(r))
    }

    #[test]
    fn an_intact_journal_reads_back_every_row_quoted_line_breaks_included() {
        let s = spec();
        let truth = rows(&s);
        let text = journal(&s, &truth);
        assert!(text.contains("\"lift 12.5 N, \"\"far\"\" below\nthe weight (0)\""));
        let read = parse_journal(text.as_bytes(), &s, Shard::WHOLE).unwrap();
        assert_eq!(read.rows, truth);
        assert!(read.damaged.is_empty());
        // A line cut short by a kill is damaged, the rows before it kept.
        let cut = &text[..text.len() - 7];
        let read = parse_journal(cut.as_bytes(), &s, Shard::WHOLE).unwrap();
        assert_eq!(read.rows, truth[..truth.len() - 1]);
        assert_eq!(read.damaged.len(), 1);
        assert!(
            read.damaged[0].1.contains("cut short"),
            "{:?}",
            read.damaged
        );
    }

    /// Issue 21 item 1: one changed digit of ζ, a deleted character or a shortened number left
    /// a row that still parsed, and `--resume` took it for a result. Every such corruption of
    /// every row is now found: the row is reported damaged (its point computed again), never
    /// accepted with changed contents.
    #[test]
    fn every_changed_digit_deleted_character_and_shortened_number_is_detected() {
        let s = spec();
        let truth = rows(&s);
        let text = journal(&s, &truth);
        let header = header_lines(&s).len();
        let (mut tried, mut detected) = (0, 0);
        let mut check = |damaged: String| {
            tried += 1;
            let read = match parse_journal(damaged.as_bytes(), &s, Shard::WHOLE) {
                Ok(read) => read,
                Err(_) => {
                    detected += 1; // refused as a whole, naming the line
                    return;
                }
            };
            assert!(
                only_true_rows(&read, &truth),
                "a damaged row was accepted:\n{damaged}"
            );
            if read.rows.len() < truth.len() {
                detected += 1;
            }
        };
        let body: Vec<char> = text[header..].chars().collect();
        for k in 0..body.len() {
            let c = body[k];
            let at = |replacement: Option<char>| {
                let mut b = body.clone();
                match replacement {
                    Some(r) => b[k] = r,
                    None => {
                        b.remove(k);
                    }
                }
                format!("{}{}", &text[..header], b.into_iter().collect::<String>())
            };
            if c.is_ascii_digit() {
                check(at(Some(if c == '9' { '0' } else { (c as u8 + 1) as char })));
            }
            if c != '\n' {
                check(at(None));
            }
        }
        // Shortened numbers: the last digit of every numeric field dropped.
        for line in text[header..].split_inclusive('\n') {
            for (start, field) in line
                .match_indices(',')
                .map(|(i, _)| i + 1)
                .zip(line.split(',').skip(1))
            {
                if field.len() > 2 && field.parse::<f64>().is_ok() {
                    let pos = header + text[header..].find(line).unwrap() + start + field.len() - 1;
                    check(format!("{}{}", &text[..pos], &text[pos + 1..]));
                }
            }
        }
        eprintln!("journal corruptions detected: {detected} of {tried}");
        assert!(tried > 900, "{tried} corruptions tried");
        assert_eq!(detected, tried, "corruptions detected out of tried");
    }

    #[test]
    fn a_journal_of_another_grid_or_version_is_refused_naming_line_1() {
        let s = spec();
        let mut other = spec();
        other.case.vehicle.mass_kg += 1.0;
        let text = journal(&other, &rows(&other));
        let (line, msg) = parse_journal(text.as_bytes(), &s, Shard::WHOLE).unwrap_err();
        assert_eq!(line, 1);
        assert!(msg.contains("not the journal of this grid"), "{msg}");
        // A journal of the same grid written by the previous format (2: no route-check
        // columns) is refused at its first line, not read as damaged rows.
        let previous = journal(&s, &rows(&s)).replacen(
            &format!("format {JOURNAL_VERSION},"),
            &format!("format {},", JOURNAL_VERSION - 1),
            1,
        );
        let (line, msg) = parse_journal(previous.as_bytes(), &s, Shard::WHOLE).unwrap_err();
        assert_eq!(line, 1);
        assert!(msg.contains("another program version"), "{msg}");
        let old = "index,speed_m_s,magnets.pole_pitch_m,gap_m\n";
        assert_eq!(
            parse_journal(old.as_bytes(), &s, Shard::WHOLE)
                .unwrap_err()
                .0,
            1
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Random byte damage (overwrites, insertions, deletions, truncation) anywhere after the
        /// header: no panic, and no accepted row differs from one that was written.
        #[test]
        fn reader_fuzz_no_panic_no_false_row(
            edits in prop::collection::vec((any::<u16>(), any::<u8>(), 0..3u8), 1..8),
            cut in any::<u16>(),
        ) {
            let s = spec();
            let truth = rows(&s);
            let text = journal(&s, &truth);
            let header = header_lines(&s).len();
            let mut b = text.into_bytes();
            for (pos, byte, kind) in edits {
                let k = header + pos as usize % (b.len() - header);
                match kind {
                    0 => b[k] = byte,
                    1 => b.insert(k, byte),
                    _ => { b.remove(k); }
                }
            }
            let keep = header + cut as usize % (b.len() - header + 1);
            b.truncate(keep);
            if let Ok(read) = parse_journal(&b, &s, Shard::WHOLE) {
                prop_assert!(only_true_rows(&read, &truth));
            }
        }

        /// Arbitrary bytes, header included: an answer, never a panic.
        #[test]
        fn reader_fuzz_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
            let _ = parse_journal(&bytes, &spec(), Shard::WHOLE);
        }
    }
}
