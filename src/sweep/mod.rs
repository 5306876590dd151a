//! Stability maps: the least-damped damping factor ζ over speed × one or more case fields
//! (DESIGN §7), computed point by point so that a run can be interrupted, resumed, split into
//! shards for a batch scheduler and merged again.
//!
//! A map is a [`GridSpec`]: a base case, a method, the speeds and the varied fields (dotted
//! paths of [`crate::case::Case::with_field`]). Point `i` of the grid has
//! `speed = speeds[i mod n_v]` and field values from `combo = i div n_v`, with the last varied
//! field running fastest. Every point is computed on its own ([`evaluate`]) with the same code
//! whatever the thread count, so the numbers do not depend on scheduling; tables are ordered by
//! point index.
//!
//! Files of a run directory (the journal is the one place this module writes; final tables and
//! figures go through [`crate::report`]):
//!
//! | file | holds |
//! |---|---|
//! | `grid.toml` | the [`GridSpec`], checked on `--resume` and by `merge` |
//! | `shard.toml` | the [`Shard`] this directory computes (`1/1` for a whole map) |
//! | `points.partial.csv` | the journal: a grid digest, then one checksummed row per finished point, appended and flushed as it finishes |
//!
//! Floats are written in shortest round-trip form ([`crate::report::csv::format_f64`]) and read
//! back with `str::parse`, so a resumed or merged table is bit-identical to an uninterrupted one.
//!
//! | module | owns |
//! |---|---|
//! | `grid/` | [`GridSpec`], value ranges, the method, `grid.toml`, the case of every grid point |
//! | `point.rs` | [`PointRow`]: one point's result, its CSV row, [`evaluate`] |
//! | `journal/` | the partial file: its lines and checksums, reading them back, append and sync, resume checks |
//! | `shard.rs` | [`Shard`] slices, the shard manifest, [`merge_dirs`] |
//! | `critical.rs` | critical speeds (ζ = 0) per field combination |
//! | `run.rs` | the model of a point ([`PointModel`]: the vehicle, and the coil network of a `[network]` case), evaluating a list of points in parallel |

mod critical;
mod grid;
mod journal;
mod point;
mod run;
mod shard;

pub use critical::{
    critical_speeds_of_map, grid_zero_crossings, CriticalSpeed, GRID_INTERPOLATION_POINTS,
};
pub use grid::{
    check_vary_texts, field_value, parse_range, range_len, read_spec, Axis, GridSpec, MapMethod,
    MAX_POINTS,
};
pub use journal::{
    journal_line, parse_journal, prepare_run, read_journal, Journal, JournalRead, JOURNAL_FILE,
    JOURNAL_VERSION, SYNC_INTERVAL,
};
pub use point::{evaluate, OutcomeTag, PointRow};
pub use run::{build_models, run_points, table_speeds, PointModel, MAP_TABLE_COMBOS};
pub use shard::{merge_dirs, read_manifest, write_manifest, Shard, ShardManifest, MANIFEST_FILE};

use std::path::PathBuf;
use thiserror::Error;

/// What can go wrong with a map's input or its files.
#[derive(Debug, Error)]
pub enum SweepError {
    /// A value range `A:B:STEP` that cannot be read.
    #[error("{what} `{text}`: {why}; expected A:B:STEP with A <= B and STEP > 0, or a comma list of increasing numbers")]
    BadRange {
        /// The argument concerned (e.g. `--vary magnets.pole_pitch_m`).
        what: String,
        /// The text given.
        text: String,
        /// What is wrong.
        why: String,
    },
    /// A grid point whose case does not validate (bad field or value).
    #[error("--vary {field} = {value}: {source}")]
    InvalidPoint {
        /// Dotted path of the varied field.
        field: String,
        /// The value that was set.
        value: f64,
        /// The case's message.
        source: Box<crate::case::CaseError>,
    },
    /// The grid itself is unusable (empty, too large, a field twice, a bad shard).
    #[error("{0}")]
    BadGrid(String),
    /// A directory holds a map of another grid, or shards do not fit together.
    #[error("{path}: {message}")]
    Mismatch {
        /// The file or directory concerned.
        path: PathBuf,
        /// What differs.
        message: String,
    },
    /// A file of a run directory is malformed.
    #[error("{path}, line {line}: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// One-based line number (0: the whole file).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Reading a file failed.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Writing the journal or a manifest failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A final file could not be written.
    #[error(transparent)]
    Output(#[from] crate::report::OutputError),
}

impl SweepError {
    /// Errors in what the user asked for (exit code 2), as opposed to failures to write.
    pub fn is_input(&self) -> bool {
        !matches!(self, SweepError::Write { .. } | SweepError::Output(_))
    }
}

/// The TOML file `path` of a run directory read as a `T` (`grid.toml`, `shard.toml`): a file
/// that cannot be read is [`SweepError::Read`], text that is not a `T`
/// [`SweepError::Malformed`] (line 0: the whole file).
fn read_toml<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| SweepError::Malformed {
        path: path.to_path_buf(),
        line: 0,
        message: e.to_string(),
    })
}
