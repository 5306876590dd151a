//! Files on disk: atomic writes, output directories, JSON and CSV.
//!
//! Every file the program produces goes through [`write_atomic`]: the bytes are written to a
//! hidden temporary file in the target's own directory, flushed to disk (`fsync`) and renamed
//! over the target. A reader therefore sees either the old file or the complete new one, never
//! a half-written file, and an interrupted run leaves no partial output under the final name.
//!
//! A command that writes several files wraps them in an [`OutputBatch`]: while it is open on a
//! thread, the files written on that thread are complete and flushed under their temporary
//! names but not renamed; [`OutputBatch::commit`] renames them all at the end. A failure in
//! the middle (a full disk, a figure that cannot be drawn) drops the batch, which removes the
//! temporary files: an existing output directory keeps its previous files, all of them, rather
//! than a mix of old and new ones.
//!
//! | file | owns |
//! |---|---|
//! | `mod.rs` | [`OutputError`], JSON text and files, output directories |
//! | `atomic.rs` | [`write_atomic`], temporary paths and their commit, [`OutputBatch`] |

mod atomic;

pub(crate) use atomic::{commit_temp, temp_path_for};
pub use atomic::{write_atomic, OutputBatch};

use std::fs::{self, OpenOptions};
use std::path::{Path, PathBuf};

pub use super::csv::{CsvTable, CsvValue};
use super::lock::{lock_output_dir, DirLock};

/// A failure to write output, naming the path concerned.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output directory could not be created.
    #[error("cannot create output directory {path}: {source}")]
    CreateDir {
        /// Directory that was to be created.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// The output path exists but is not a directory.
    #[error("output path {path} exists and is not a directory")]
    NotADirectory {
        /// The offending path.
        path: PathBuf,
    },
    /// The output directory exists but a file cannot be created in it.
    #[error("output directory {path} is not writable: {source}")]
    NotWritable {
        /// The directory.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// Writing, flushing or renaming a file failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file that was being written.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// A value could not be serialised to JSON.
    #[error("cannot serialise JSON for {path}: {source}")]
    Json {
        /// The file that was being written.
        path: PathBuf,
        /// Underlying serialisation error.
        source: serde_json::Error,
    },
    /// Another run of the program holds the output folder ([`crate::report::lock`]).
    #[error("output folder {path} is in use by {holder}; wait for that run to end or give another --out")]
    Locked {
        /// The folder.
        path: PathBuf,
        /// Who holds it, as the holder wrote it into the lock file.
        holder: String,
    },
    /// A number to be written is NaN or infinite ([`CsvTable::write`] refuses them).
    #[error(
        "{path}: row {row}, column `{column}` is {value}, not a finite number; nothing written"
    )]
    NonFinite {
        /// The file that was to be written.
        path: PathBuf,
        /// Zero-based data row.
        row: usize,
        /// The column's name.
        column: String,
        /// The value as text (`NaN`, `inf`, `-inf`).
        value: String,
    },
    /// A CSV row does not have as many fields as the header.
    #[error("CSV table for {path}: row {row} has {got} fields, the header has {expected}")]
    CsvShape {
        /// The file that was being written.
        path: PathBuf,
        /// Zero-based row index.
        row: usize,
        /// Number of header fields.
        expected: usize,
        /// Number of fields in the row.
        got: usize,
    },
}

/// `value` as pretty-printed JSON with a final newline: the text of every JSON file and of
/// every `--json` output.
pub fn json_text<T: serde::Serialize + ?Sized>(value: &T) -> Result<String, serde_json::Error> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    Ok(text)
}

/// Writes `value` as pretty-printed JSON ([`json_text`]) to `path`, atomically.
pub fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), OutputError> {
    let text = json_text(value).map_err(|source| OutputError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomic(path, text.as_bytes())
}

/// Creates `dir` (with its parents) if needed and checks that files can be created in it.
///
/// Returns the directory path. The check creates and removes a probe file, so a read-only
/// directory is reported here, before any computation, rather than after it.
pub fn prepare_output_dir(dir: &Path) -> Result<PathBuf, OutputError> {
    if dir.exists() && !dir.is_dir() {
        return Err(OutputError::NotADirectory {
            path: dir.to_path_buf(),
        });
    }
    fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let probe = temp_path_for(&dir.join("write-probe"), "");
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|source| OutputError::NotWritable {
            path: dir.to_path_buf(),
            source,
        })?;
    let _ = fs::remove_file(&probe);
    Ok(dir.to_path_buf())
}

/// [`prepare_output_dir`], then the folder's exclusive lock for `command` ([`crate::report::lock`]),
/// held until the returned [`DirLock`] is dropped (keep it for the whole run).
pub fn open_output_dir(dir: &Path, command: &str) -> Result<(PathBuf, DirLock), OutputError> {
    let dir = prepare_output_dir(dir)?;
    let lock = lock_output_dir(&dir, command)?;
    Ok((dir, lock))
}

#[cfg(test)]
mod tests {
    use super::atomic::tests::entries;
    use super::*;

    #[test]
    fn json_is_written_pretty() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("v.json");
        write_json(&path, &vec![1.5, 2.0]).unwrap();
        let back: Vec<f64> = serde_json::from_str(&fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(back, vec![1.5, 2.0]);
    }

    #[test]
    fn prepare_output_dir_creates_nested_dirs_and_rejects_files() {
        let dir = tempfile::tempdir().unwrap();
        let nested = dir.path().join("x").join("y");
        assert_eq!(prepare_output_dir(&nested).unwrap(), nested);
        assert!(nested.is_dir());
        assert!(entries(&nested).is_empty(), "probe file left behind");
        let file = dir.path().join("f");
        fs::write(&file, b"").unwrap();
        let err = prepare_output_dir(&file).unwrap_err();
        assert!(matches!(err, OutputError::NotADirectory { .. }));
        assert!(err.to_string().contains(&file.display().to_string()));
    }

    #[cfg(unix)]
    #[test]
    fn read_only_directory_is_reported_with_its_path() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let ro = dir.path().join("ro");
        fs::create_dir(&ro).unwrap();
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).unwrap();
        // Root (and CAP_DAC_OVERRIDE) writes into read-only directories: detect, then skip.
        let writable_anyway = fs::File::create(ro.join("root-check")).is_ok();
        let result = prepare_output_dir(&ro);
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o755)).unwrap();
        if writable_anyway {
            eprintln!("skipped: running with permission to write read-only directories");
            return;
        }
        let err = result.unwrap_err();
        assert!(matches!(err, OutputError::NotWritable { .. }), "{err:?}");
        assert!(err.to_string().contains(&ro.display().to_string()), "{err}");
    }
}
