//! The journal `points.partial.csv`: one CSV row per finished point, written to the file (one
//! `write` call, unbuffered) as the point finishes, so that a killed or interrupted run loses at
//! most the points in flight. The data reach the disk (`fdatasync`) when [`Journal::sync_if_due`]
//! finds the last sync [`SYNC_INTERVAL`] ago (the `map` command calls it from a background
//! thread every interval, and `append` on each row) and when the run ends: a power loss loses at
//! most the rows of the last two intervals, which `--resume` recomputes. (A sync after every point
//! cost ~30 % of a Hill map's wall time at ~400 points/s.)
//!
//! The first line is the table header. A resumed run keeps every complete row whose inputs
//! match the grid (bit for bit) and whose point belongs to the run's shard; a final line cut
//! short by the kill is dropped and the file truncated before the next append.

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
            .write_all(row.csv_line().as_bytes())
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

fn header_line(spec: &GridSpec) -> String {
    let fields: Vec<String> = spec.vary.iter().map(|a| a.field.clone()).collect();
    let mut t = crate::report::CsvTable::new(PointRow::header(&fields));
    t.rows.clear();
    t.to_string()
}

/// The rows of the journal in `dir`, sorted by point index, each checked against `spec` and
/// `shard`; also the byte length of the complete lines (a cut-off last line is not counted).
/// A missing or empty journal has no rows.
pub fn read_journal(
    dir: &Path,
    spec: &GridSpec,
    shard: Shard,
) -> Result<(Vec<PointRow>, u64), SweepError> {
    let path = dir.join(JOURNAL_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((Vec::new(), 0)),
        Err(source) => return Err(SweepError::Read { path, source }),
    };
    let complete = text.rfind('\n').map_or(0, |k| k + 1);
    let header = header_line(spec);
    if complete == 0 {
        return Ok((Vec::new(), 0));
    }
    let bad = |line: usize, message: String| SweepError::Malformed {
        path: path.clone(),
        line,
        message,
    };
    if !text.starts_with(&header) {
        return Err(bad(1, format!("header is not `{}`", header.trim_end())));
    }
    let mut rows: Vec<PointRow> = Vec::new();
    for (k, line) in text[header.len()..complete].lines().enumerate() {
        let row = PointRow::parse(line, spec.vary.len()).map_err(|m| bad(k + 2, m))?;
        if !row.matches_grid(spec) {
            return Err(bad(
                k + 2,
                format!("point {} does not match the grid in {SPEC_FILE}", row.index),
            ));
        }
        if !shard.contains(row.index) {
            return Err(bad(
                k + 2,
                format!("point {} is not in shard {shard}", row.index),
            ));
        }
        rows.push(row);
    }
    rows.sort_by_key(|r| r.index);
    let mut unique: Vec<PointRow> = Vec::with_capacity(rows.len());
    for row in rows {
        match unique.last() {
            Some(last) if last.index == row.index && *last == row => {}
            Some(last) if last.index == row.index => {
                return Err(bad(
                    0,
                    format!("point {} appears twice with different results", row.index),
                ))
            }
            _ => unique.push(row),
        }
    }
    Ok((unique, complete as u64))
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
    let (rows, complete) = read_journal(dir, spec, shard)?;
    if !resume && !rows.is_empty() {
        let message =
            format!("already holds {} computed points of this map; pass --resume to continue it, or remove it", rows.len());
        return Err(SweepError::Mismatch { path, message });
    }
    write_spec(dir, spec)?;
    write_manifest(dir, &ShardManifest::new(shard, spec.n_points(), rows.len()))?;
    let write_err = |source| SweepError::Write {
        path: path.clone(),
        source,
    };
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(write_err)?;
    file.set_len(complete).map_err(write_err)?;
    drop(file);
    let mut file = OpenOptions::new()
        .append(true)
        .open(&path)
        .map_err(write_err)?;
    if complete == 0 {
        file.write_all(header_line(spec).as_bytes())
            .and_then(|()| file.sync_data())
            .map_err(write_err)?;
    }
    let journal = Journal {
        file,
        path,
        last_sync: Instant::now(),
        unsynced: false,
    };
    Ok((journal, rows))
}
