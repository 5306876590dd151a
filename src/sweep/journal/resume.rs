//! [`prepare_run`]: a run directory checked against the grid and the shard (grid spec,
//! manifest, journal), and the journal rewritten with its verified rows for a resume.

use super::format::{header_lines, journal_line};
use super::read::{read_journal, JournalRead};
use super::sync::Journal;
use super::JOURNAL_FILE;
use crate::sweep::grid::{read_spec, write_spec, GridSpec, SPEC_FILE};
use crate::sweep::point::PointRow;
use crate::sweep::shard::{read_manifest, write_manifest, Shard, ShardManifest, MANIFEST_FILE};
use crate::sweep::SweepError;
use std::path::Path;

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
    Ok((Journal::open_append(path)?, rows))
}
