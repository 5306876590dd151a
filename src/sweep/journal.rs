//! The journal `points.partial.csv`: one CSV row per finished point, written to the file (one
//! `write` call, unbuffered) as the point finishes, so that a killed or interrupted run loses at
//! most the points in flight. The data reach the disk (`fdatasync`) when [`Journal::sync_if_due`]
//! finds the last sync [`SYNC_INTERVAL`] ago (the `map` command calls it from a background
//! thread every interval, and `append` on each row) and when the run ends: a power loss loses at
//! most the rows of the last two intervals, which `--resume` recomputes. (A sync after every point
//! cost ~30 % of a Hill map's wall time at ~400 points/s.)
//!
//! Format (version [`JOURNAL_VERSION`]; 3 added the route-check columns and the note), written and read by the `csv` crate (so a field with a
//! comma, a quote or a line break reads back as written):
//!
//! 1. `# maglev-damping map journal, format 3, grid <crc32>`: the CRC-32 of the grid spec
//!    (`grid.toml`, which holds the whole base case), so a journal of another grid or case is
//!    recognised even when copied next to a foreign `grid.toml`;
//! 2. the column header ([`PointRow::header`] and `row_crc32`);
//! 3. one row per finished point, its last field the CRC-32 (hex) of all its other fields
//!    (each field's text followed by the byte 0x1f). CRC-32 detects every change of up to 32
//!    consecutive bits, hence every changed, deleted or inserted character of a field, and any
//!    other damage with probability 1 - 2^-32.
//!
//! [`read_journal`] verifies every row. A row that fails (wrong checksum, wrong field count, a
//! line cut short by a kill) is *damaged*: `map --resume` names its line and computes the
//! point again (the journal is rewritten with the verified rows first), `merge` refuses the
//! shard naming the line. A row that verifies but does not belong to the grid or the shard, or
//! a point present twice with different results, is refused.
use super::grid::{read_spec, write_spec, GridSpec, SPEC_FILE};
use super::point::PointRow;
use super::shard::{read_manifest, write_manifest, Shard, ShardManifest, MANIFEST_FILE};
use super::SweepError;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Longest time between two syncs of the journal to disk.
pub const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// File name of the journal in a run directory.
pub const JOURNAL_FILE: &str = "points.partial.csv";

/// The open journal of a run, appended to as points finish.
#[derive(Debug)]
pub struct Journal {
    file: File,
    path: PathBuf,
    last_sync: Instant,
    unsynced: bool,
}

impl Journal {
    /// Appends `row` to the file; syncs it to disk when the last sync is [`SYNC_INTERVAL`] ago.
    pub fn append(&mut self, row: &PointRow) -> Result<(), SweepError> {
        self.file
            .write_all(journal_line(row).as_bytes())
            .map_err(|source| self.write_error(source))?;
        self.unsynced = true;
        self.sync_if_due()
    }

    /// Syncs to disk when rows are unsynced and the last sync is [`SYNC_INTERVAL`] ago.
    pub fn sync_if_due(&mut self) -> Result<(), SweepError> {
        if self.unsynced && self.last_sync.elapsed() >= SYNC_INTERVAL {
            self.sync()?;
        }
        Ok(())
    }

    /// Syncs what was appended to disk (called at the end of a run).
    pub fn sync(&mut self) -> Result<(), SweepError> {
        if self.unsynced {
            self.file
                .sync_data()
                .map_err(|source| self.write_error(source))?;
            self.unsynced = false;
        }
        self.last_sync = Instant::now();
        Ok(())
    }

    fn write_error(&self, source: std::io::Error) -> SweepError {
        SweepError::Write {
            path: self.path.clone(),
            source,
        }
    }
}

/// Format version of the journal.
pub const JOURNAL_VERSION: u32 = 3;

/// Name of the checksum column.
const CRC_COLUMN: &str = "row_crc32";

/// First line of the journal of `spec`: format and grid digest.
fn digest_line(spec: &GridSpec) -> String {
    format!(
        "# maglev-damping map journal, format {JOURNAL_VERSION}, grid {:08x}\n",
        crc32fast::hash(spec.to_toml().as_bytes())
    )
}

/// The checksum of a row's fields (each followed by 0x1f).
fn row_crc<S: AsRef<str>>(fields: &[S]) -> String {
    let mut h = crc32fast::Hasher::new();
    for f in fields {
        h.update(f.as_ref().as_bytes());
        h.update(&[0x1f]);
    }
    format!("{:08x}", h.finalize())
}

/// `fields` as one CSV record (RFC 4180 quoting by the `csv` crate) ending in `\n`.
fn csv_record<S: AsRef<[u8]>>(fields: &[S]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing into memory cannot fail, and the writer's output is UTF-8 when its fields are.
    w.write_record(fields).expect("CSV record into memory");
    String::from_utf8(w.into_inner().expect("CSV record into memory"))
        .expect("CSV of UTF-8 fields is UTF-8")
}

/// The two header lines of the journal of `spec`.
fn header_lines(spec: &GridSpec) -> String {
    let fields: Vec<String> = spec.vary.iter().map(|a| a.field.clone()).collect();
    let mut columns = PointRow::header(&fields);
    columns.push(CRC_COLUMN.to_string());
    digest_line(spec) + &csv_record(&columns)
}

/// A row as its journal line: the CSV record of its fields and their checksum.
pub fn journal_line(row: &PointRow) -> String {
    let mut fields = row.text_fields();
    fields.push(row_crc(&fields));
    csv_record(&fields)
}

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

/// Opens run directory `dir` (which must exist) for computing `shard` of `spec`: checks any
/// earlier grid spec and shard manifest there, writes them, and returns the journal and the
/// rows already done. Without `resume`, a journal holding rows is an error (nothing is
/// overwritten); with it, the rows are kept and only missing points remain to compute.
pub fn prepare_run(
    dir: &Path,
    spec: &GridSpec,
    shard: Shard,
    resume: bool,
) -> Result<(Journal, Vec<PointRow>), SweepError> {
    let path = dir.join(JOURNAL_FILE);
    if dir.join(SPEC_FILE).exists() {
        if let Some(d) = read_spec(dir)?.difference(spec) {
            let message = format!(
                "this directory holds a map of another grid ({d}); use another --out or remove it"
            );
            return Err(SweepError::Mismatch {
                path: dir.join(SPEC_FILE),
                message,
            });
        }
    } else if path.exists() {
        let message = format!("{JOURNAL_FILE} without {SPEC_FILE}; use another --out or remove it");
        return Err(SweepError::Mismatch {
            path: dir.to_path_buf(),
            message,
        });
    }
    if dir.join(MANIFEST_FILE).exists() {
        let m = read_manifest(dir)?;
        if m.shard() != shard {
            let message = format!("this directory holds shard {}, not {shard}", m.shard());
            return Err(SweepError::Mismatch {
                path: dir.join(MANIFEST_FILE),
                message,
            });
        }
    }
    let JournalRead { rows, damaged } = read_journal(dir, spec, shard)?;
    let holds_points = !rows.is_empty() || !damaged.is_empty();
    if !resume && holds_points {
        let message =
            format!("already holds {} computed points of this map; pass --resume to continue it, or remove it", rows.len());
        return Err(SweepError::Mismatch { path, message });
    }
    const SHOWN: usize = 5;
    for (line, why) in damaged.iter().take(SHOWN) {
        eprintln!(
            "map: {}, line {line}: {why}; that point is computed again",
            path.display()
        );
    }
    if damaged.len() > SHOWN {
        eprintln!(
            "map: ... {} damaged rows in all, computed again",
            damaged.len()
        );
    }
    write_spec(dir, spec)?;
    write_manifest(dir, &ShardManifest::new(shard, spec.n_points(), rows.len()))?;
    // The journal from here on: its header and the verified rows (damaged ones dropped, so
    // that appends start on a clean line), replaced atomically.
    let mut text = header_lines(spec);
    rows.iter().for_each(|r| text.push_str(&journal_line(r)));
    crate::report::write_atomic(&path, text.as_bytes())?;
    let write_err = |source| SweepError::Write {
        path: path.clone(),
        source,
    };
    let file = OpenOptions::new()
        .append(true)
        .open(&path)
        .map_err(write_err)?;
    let journal = Journal {
        file,
        path,
        last_sync: Instant::now(),
        unsynced: false,
    };
    Ok((journal, rows))
}

#[cfg(test)]
mod tests {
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
