//! Atomic files ([`write_atomic`]: a hidden temporary file in the target's directory,
//! flushed and renamed over the target) and the [`OutputBatch`] that defers the renames of a
//! thread's files to one commit (module docs of [`super`]).

use super::OutputError;
use std::cell::RefCell;
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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

#[cfg(test)]
pub(super) mod tests {
    use super::super::write_json;
    use super::*;

    /// The names in `dir`, sorted.
    pub(in crate::report::output) fn entries(dir: &Path) -> Vec<String> {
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
}
