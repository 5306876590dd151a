//! Files on disk: atomic writes, output directories, JSON and CSV.
//!
//! Every file the program produces goes through [`write_atomic`]: the bytes are written to a
//! hidden temporary file in the target's own directory, flushed to disk (`fsync`) and renamed
//! over the target. A reader therefore sees either the old file or the complete new one, never
//! a half-written file, and an interrupted run leaves no partial output under the final name.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

pub use super::csv::{CsvTable, CsvValue};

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

/// A fresh hidden temporary path next to `path`, whose name ends with `suffix`
/// (e.g. `".png"` where a back end chooses the format by extension).
pub(crate) fn temp_path_for(path: &Path, suffix: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let tmp = format!(".{name}.tmp-{}-{n}{suffix}", std::process::id());
    path.with_file_name(tmp)
}

/// Flushes the file at `tmp` to disk and renames it to `path`; removes `tmp` on failure.
pub(crate) fn commit_temp(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    let result = File::open(tmp)
        .and_then(|f| f.sync_all())
        .and_then(|()| fs::rename(tmp, path));
    if let Err(source) = result {
        let _ = fs::remove_file(tmp);
        return Err(OutputError::Write {
            path: path.to_path_buf(),
            source,
        });
    }
    // Make the rename itself durable; not all platforms can open a directory, so best effort.
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically: temporary file in the same directory, fsync, rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = temp_path_for(path, "");
    let written = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()));
    if let Err(source) = written {
        let _ = fs::remove_file(&tmp);
        return Err(OutputError::Write {
            path: path.to_path_buf(),
            source,
        });
    }
    commit_temp(&tmp, path)
}

/// Writes `value` as pretty-printed JSON (with a final newline) to `path`, atomically.
pub fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), OutputError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|source| OutputError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    text.push('\n');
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

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn write_atomic_replaces_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        assert_eq!(entries(dir.path()), vec!["a.txt".to_string()]);
    }

    #[test]
    fn write_atomic_into_missing_directory_names_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing").join("a.txt");
        let err = write_atomic(&path, b"x").unwrap_err();
        assert!(
            err.to_string().contains(&path.display().to_string()),
            "{err}"
        );
    }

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
        let writable_anyway = File::create(ro.join("root-check")).is_ok();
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
