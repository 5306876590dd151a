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

use std::cell::RefCell;
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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
    /// Another run of the program holds the output folder ([`super::lock`]).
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

thread_local! {
    /// The open batch of this thread: `(temporary, final)` paths waiting for the rename.
    static STAGED: RefCell<Option<Vec<(PathBuf, PathBuf)>>> = const { RefCell::new(None) };
}

/// Files written together: renamed into place only when all of them were written (see the
/// module docs). Dropping an uncommitted batch removes its temporary files.
#[must_use = "an uncommitted batch writes nothing"]
pub struct OutputBatch {
    open: bool,
}

impl OutputBatch {
    /// Starts deferring the renames of the files written on this thread. Batches do not nest:
    /// a second `begin` on the same thread joins the first (its commit renames nothing).
    pub fn begin() -> OutputBatch {
        let fresh = STAGED.with(|s| {
            let mut s = s.borrow_mut();
            let fresh = s.is_none();
            if fresh {
                *s = Some(Vec::new());
            }
            fresh
        });
        OutputBatch { open: fresh }
    }

    /// Renames every file of the batch into place, in the order written. A target that cannot
    /// be replaced (a directory of that name) is found first, and then nothing is renamed; a
    /// rename failing later (rare: renames need no space) removes the files not yet renamed.
    /// The error names the target.
    pub fn commit(mut self) -> Result<(), OutputError> {
        if !self.open {
            return Ok(());
        }
        self.open = false;
        let staged = STAGED.with(|s| s.borrow_mut().take()).unwrap_or_default();
        let remove_all = |from: usize| {
            staged[from..].iter().for_each(|(t, _)| {
                let _ = fs::remove_file(t);
            })
        };
        // A target that is a directory cannot be replaced: found before anything is renamed.
        if let Some((_, path)) = staged.iter().find(|(_, p)| p.is_dir()) {
            remove_all(0);
            return Err(OutputError::Write {
                path: path.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::IsADirectory,
                    "a directory of that name is in the way",
                ),
            });
        }
        let mut dirs: Vec<&Path> = Vec::new();
        for (k, (tmp, path)) in staged.iter().enumerate() {
            if let Err(source) = fs::rename(tmp, path) {
                remove_all(k);
                return Err(OutputError::Write {
                    path: path.clone(),
                    source,
                });
            }
            if let Some(d) = path.parent().filter(|d| !dirs.contains(d)) {
                dirs.push(d);
            }
        }
        dirs.into_iter().for_each(sync_dir);
        Ok(())
    }
}

impl Drop for OutputBatch {
    fn drop(&mut self) {
        if self.open {
            let staged = STAGED.with(|s| s.borrow_mut().take()).unwrap_or_default();
            for (tmp, _) in staged {
                let _ = fs::remove_file(tmp);
            }
        }
    }
}

/// Makes renames in `dir` durable; not all platforms can open a directory, so best effort.
fn sync_dir(dir: &Path) {
    if !dir.as_os_str().is_empty() {
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
}

/// Flushes the file at `tmp` to disk and renames it to `path` (or, inside an [`OutputBatch`],
/// leaves the rename to its commit); removes `tmp` on failure.
pub(crate) fn commit_temp(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    let synced = File::open(tmp).and_then(|f| f.sync_all());
    let staged = synced.is_ok()
        && STAGED.with(|s| match s.borrow_mut().as_mut() {
            Some(list) => {
                list.push((tmp.to_path_buf(), path.to_path_buf()));
                true
            }
            None => false,
        });
    if staged {
        return Ok(());
    }
    let result = synced.and_then(|()| fs::rename(tmp, path));
    if let Err(source) = result {
        let _ = fs::remove_file(tmp);
        return Err(OutputError::Write {
            path: path.to_path_buf(),
            source,
        });
    }
    // Make the rename itself durable.
    if let Some(dir) = path.parent() {
        sync_dir(dir);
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

/// [`prepare_output_dir`], then the folder's exclusive lock for `command` ([`super::lock`]),
/// held until the returned [`DirLock`] is dropped (keep it for the whole run).
pub fn open_output_dir(dir: &Path, command: &str) -> Result<(PathBuf, DirLock), OutputError> {
    let dir = prepare_output_dir(dir)?;
    let lock = lock_output_dir(&dir, command)?;
    Ok((dir, lock))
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

    #[test]
    fn a_batch_renames_on_commit_and_a_dropped_batch_keeps_the_old_files() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
        write_atomic(&a, b"old a").unwrap();
        write_atomic(&b, b"old b").unwrap();
        {
            let batch = OutputBatch::begin();
            write_atomic(&a, b"new a").unwrap();
            // Not yet visible: the old file is still there, the new one under a temporary name.
            assert_eq!(fs::read(&a).unwrap(), b"old a");
            drop(batch); // a failure before the second file: nothing replaced
        }
        assert_eq!(fs::read(&a).unwrap(), b"old a");
        assert_eq!(
            entries(dir.path()),
            vec!["a.txt", "b.txt"],
            "temporary left"
        );
        let batch = OutputBatch::begin();
        write_atomic(&a, b"new a").unwrap();
        write_json(&b, &1).unwrap();
        batch.commit().unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"new a");
        assert_eq!(fs::read_to_string(&b).unwrap(), "1\n");
        assert_eq!(entries(dir.path()), vec!["a.txt", "b.txt"]);
        // Outside a batch, writes are immediate again.
        write_atomic(&a, b"third").unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"third");
    }

    #[test]
    fn a_failed_rename_at_commit_names_the_target_and_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let blocked = dir.path().join("blocked");
        fs::create_dir(&blocked).unwrap();
        fs::write(blocked.join("inside"), b"x").unwrap(); // a non-empty directory: no rename over it
        let batch = OutputBatch::begin();
        write_atomic(&blocked, b"file").unwrap();
        write_atomic(&dir.path().join("later.txt"), b"later").unwrap();
        let err = batch.commit().unwrap_err();
        assert!(
            err.to_string().contains(&blocked.display().to_string()),
            "{err}"
        );
        assert_eq!(entries(dir.path()), vec!["blocked"], "temporaries left");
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
