//! Shards: deterministic slices of a grid for the tasks of a batch job array, their manifest,
//! and the merge that joins them into one table.
//!
//! Shard `I/N` (1-based) computes the points with `index mod N = I - 1`: interleaved, so each
//! shard gets a similar share of slow and fast points. A whole map is shard `1/1`.

use super::grid::{read_spec, GridSpec};
use super::journal::read_journal;
use super::point::PointRow;
use super::SweepError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};

/// File name of the shard manifest in a run directory.
pub const MANIFEST_FILE: &str = "shard.toml";

/// The `index`-th (1-based) of `count` slices of a grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `I/N` with `1 <= I <= N`.
    pub fn parse(text: &str) -> Result<Shard, SweepError> {
        let bad = || {
            SweepError::BadGrid(format!(
                "--shard `{text}`: expected I/N with 1 <= I <= N, e.g. 2/3"
            ))
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Point `index` belongs to this shard.
    pub fn contains(&self, point: usize) -> bool {
        point % self.count == self.index - 1
    }

    /// The shard's points of a grid of `n_points`, ascending.
    pub fn points(&self, n_points: usize) -> Vec<usize> {
        (self.index - 1..n_points).step_by(self.count).collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// `shard.toml`: which slice a run directory computes and how far it got.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardManifest {
    /// 1-based shard number.
    pub shard: usize,
    /// Number of shards.
    pub shards: usize,
    /// Points in this shard.
    pub points: usize,
    /// Points finished when the manifest was last written (informative; the journal decides).
    pub done: usize,
}

impl ShardManifest {
    /// The manifest of `shard` of a grid of `n_points`, `done` of them finished.
    pub fn new(shard: Shard, n_points: usize, done: usize) -> ShardManifest {
        ShardManifest {
            shard: shard.index,
            shards: shard.count,
            points: shard.points(n_points).len(),
            done,
        }
    }

    /// The slice it describes.
    pub fn shard(&self) -> Shard {
        Shard {
            index: self.shard,
            count: self.shards,
        }
    }
}

/// Reads the shard manifest of run directory `dir`.
pub fn read_manifest(dir: &Path) -> Result<ShardManifest, SweepError> {
    let path = dir.join(MANIFEST_FILE);
    let m: ShardManifest = crate::sweep::read_toml(&path)?;
    if m.shard == 0 || m.shard > m.shards {
        return Err(SweepError::Malformed {
            path,
            line: 0,
            message: format!("shard {}/{} is not a slice", m.shard, m.shards),
        });
    }
    Ok(m)
}

/// Writes the shard manifest of run directory `dir`, atomically.
pub fn write_manifest(dir: &Path, m: &ShardManifest) -> Result<(), SweepError> {
    let text = toml::to_string(m).expect("manifest serialises to TOML");
    Ok(crate::report::write_atomic(
        &dir.join(MANIFEST_FILE),
        text.as_bytes(),
    )?)
}

/// Joins the run directories `dirs` (the shards of one map) into the full table, ordered by
/// point index. They must share one grid spec and one shard count, hold each shard once, and
/// together cover every point exactly once.
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<(GridSpec, Vec<PointRow>), SweepError> {
    let first = dirs
        .first()
        .ok_or_else(|| SweepError::BadGrid("merge needs at least one shard directory".into()))?;
    let spec = read_spec(first)?;
    let mut seen: Vec<Option<&Path>> = Vec::new();
    let mut rows = Vec::with_capacity(spec.n_points());
    for dir in dirs {
        let mismatch = |message: String| SweepError::Mismatch {
            path: dir.clone(),
            message,
        };
        if let Some(d) = read_spec(dir)?.difference(&spec) {
            return Err(mismatch(format!(
                "grid differs from that of {} ({d})",
                first.display()
            )));
        }
        let shard = read_manifest(dir)?.shard();
        if seen.is_empty() {
            seen = vec![None; shard.count];
        }
        if shard.count != seen.len() {
            return Err(mismatch(format!(
                "shard {shard} is not one of {} shards like {}",
                seen.len(),
                first.display()
            )));
        }
        if let Some(other) = seen[shard.index - 1] {
            return Err(mismatch(format!(
                "shard {shard} is also in {}",
                other.display()
            )));
        }
        seen[shard.index - 1] = Some(dir);
        let read = read_journal(dir, &spec, shard)?;
        if let Some((line, why)) = read.damaged.first() {
            return Err(SweepError::Malformed {
                path: dir.join(super::journal::JOURNAL_FILE),
                line: *line,
                message: format!(
                    "{why}; {} damaged rows in shard {shard}: run it again with --resume, which computes them again",
                    read.damaged.len()
                ),
            });
        }
        let done = read.rows;
        let expected = shard.points(spec.n_points());
        if done.len() != expected.len() {
            let missing = expected
                .iter()
                .find(|&&i| done.binary_search_by_key(&i, |r| r.index).is_err());
            return Err(mismatch(format!(
                "shard {shard} has {} of its {} points (first missing: point {}); run it again with --resume",
                done.len(),
                expected.len(),
                missing.map_or("?".to_string(), ToString::to_string)
            )));
        }
        rows.extend(done);
    }
    if let Some(k) = seen.iter().position(Option::is_none) {
        return Err(SweepError::BadGrid(format!(
            "shard {}/{} is missing from the directories given",
            k + 1,
            seen.len()
        )));
    }
    rows.sort_by_key(|r| r.index);
    Ok((spec, rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_points() {
        let n = 10;
        let mut all: Vec<usize> = (1..=3)
            .flat_map(|i| Shard { index: i, count: 3 }.points(n))
            .collect();
        all.sort();
        assert_eq!(all, (0..n).collect::<Vec<_>>());
        assert_eq!(Shard::parse("2/3").unwrap().points(n), vec![1, 4, 7]);
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
