//! One writer per output folder: an exclusive lock held for the whole run of a command, and
//! the removal of temporary files that killed runs left behind.
//!
//! [`lock_output_dir`] creates (or reuses) the hidden file [`LOCK_FILE`] in the folder and takes
//! an exclusive advisory lock on it with `File::try_lock` (`flock` on Linux, std since Rust
//! 1.89; no crate needed). A second command that wants the same folder does not wait: it fails
//! at once with [`OutputError::Locked`], naming the folder and the holder (process id, command
//! and start time, which the holder writes into the lock file). The operating system releases
//! the lock when the holder exits, however it exits (a kill included), so a killed run never
//! blocks the next one.
//!
//! The lock file is removed again when the [`DirLock`] is dropped (a clean end leaves no trace).
//! Removing a lock file is only safe together with a check on the other side: a run that locked
//! the file just before its holder unlinked it would hold a lock on a file no longer in the
//! folder. So after taking the lock, [`lock_output_dir`] checks that the path still names the
//! file it locked (same device and inode) and otherwise starts over.
//!
//! Holding the lock, no other run of this program writes into the folder, so every temporary
//! file of [`super::output`] found there (`.NAME.tmp-PID-N[.ext]`) was left by a killed run:
//! [`lock_output_dir`] removes them.

use super::output::OutputError;
use std::fs::{self, File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// File name of the lock in an output folder.
pub const LOCK_FILE: &str = ".maglev-damping.lock";

/// Attempts at taking the lock when it keeps being removed under us (each removal means another
/// run just ended; a handful of rounds is plenty).
const LOCK_ATTEMPTS: usize = 16;

/// The exclusive lock on an output folder, released (and its file removed) when dropped.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

impl DirLock {
    /// The folder locked.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Unlink while still holding the lock (see the module docs), then unlock.
        let _ = fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// Same file: device and inode (Unix); elsewhere the check is skipped.
#[cfg(unix)]
fn same_file(a: &fs::Metadata, b: &fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}
#[cfg(not(unix))]
fn same_file(_: &fs::Metadata, _: &fs::Metadata) -> bool {
    true
}

/// Takes the exclusive lock of the existing folder `dir` for `command` (a word for the message
/// a second writer gets), then removes the temporary files killed runs left there. A folder
/// locked by another run is [`OutputError::Locked`], naming the folder and that run.
pub fn lock_output_dir(dir: &Path, command: &str) -> Result<DirLock, OutputError> {
    let path = dir.join(LOCK_FILE);
    let io_err = |source: std::io::Error| OutputError::Write {
        path: path.clone(),
        source,
    };
    for _ in 0..LOCK_ATTEMPTS {
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io_err)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                return Err(OutputError::Locked {
                    path: dir.to_path_buf(),
                    holder: if holder.is_empty() {
                        "another run (starting)".to_string()
                    } else {
                        holder.to_string()
                    },
                });
            }
            Err(fs::TryLockError::Error(e)) => return Err(io_err(e)),
        }
        let still_there = match (file.metadata(), fs::metadata(&path)) {
            (Ok(a), Ok(b)) => same_file(&a, &b),
            _ => false,
        };
        if !still_there {
            continue; // its holder removed it as we locked it: lock the new one
        }
        let since = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let me = format!(
            "`maglev-damping {command}` (process {}, started at Unix time {since} s)\n",
            std::process::id()
        );
        file.set_len(0)
            .and_then(|()| file.rewind())
            .and_then(|()| file.write_all(me.as_bytes()))
            .map_err(io_err)?;
        remove_stale_temps(dir);
        return Ok(DirLock { file, path });
    }
    Err(io_err(std::io::Error::other(
        "the lock file kept being replaced by other runs",
    )))
}

/// A temporary file of [`super::output`]: `.NAME.tmp-PID-N` plus an optional extension.
pub fn is_temp_name(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else {
        return false;
    };
    let Some((_, tail)) = rest.rsplit_once(".tmp-") else {
        return false;
    };
    let tail = tail.split_once('.').map_or(tail, |(t, _)| t);
    let mut parts = tail.split('-');
    let digits =
        |s: Option<&str>| s.is_some_and(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()));
    digits(parts.next()) && digits(parts.next()) && parts.next().is_none()
}

/// Removes the temporary files (see [`is_temp_name`]) directly in `dir`; best effort. Call only
/// while holding the folder's lock. Returns how many were removed.
pub fn remove_stale_temps(dir: &Path) -> usize {
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter(|e| is_temp_name(&e.file_name().to_string_lossy()))
        .filter(|e| fs::remove_file(e.path()).is_ok())
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_second_writer_is_refused_naming_folder_and_holder() {
        let dir = tempfile::tempdir().unwrap();
        let first = lock_output_dir(dir.path(), "map").unwrap();
        let err = lock_output_dir(dir.path(), "forces").unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains(&dir.path().display().to_string())
                && msg.contains("maglev-damping map")
                && msg.contains(&format!("process {}", std::process::id())),
            "{msg}"
        );
        drop(first);
        assert!(!dir.path().join(LOCK_FILE).exists(), "lock file left");
        let again = lock_output_dir(dir.path(), "forces").unwrap();
        assert_eq!(again.dir(), dir.path());
    }

    #[test]
    fn stale_temporary_files_are_removed_and_others_kept() {
        let dir = tempfile::tempdir().unwrap();
        let names = [
            ".map.json.tmp-123-4",
            ".zeta-cut.png.tmp-99-0.png",
            "map.csv",
            ".hidden",
            ".x.tmp-a-1",
            ".x.tmp-1-2-3",
        ];
        for n in names {
            fs::write(dir.path().join(n), b"x").unwrap();
        }
        let lock = lock_output_dir(dir.path(), "merge").unwrap();
        let mut left: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != LOCK_FILE)
            .collect();
        left.sort();
        assert_eq!(
            left,
            vec![".hidden", ".x.tmp-1-2-3", ".x.tmp-a-1", "map.csv"]
        );
        drop(lock);
    }

    #[derive(Debug, Clone)]
    enum Op {
        Lock(usize),
        Release(usize),
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Any sequence of lock and release calls from four would-be writers: at most one holds
        /// the folder at a time, a free folder is always granted, and nothing panics.
        #[test]
        fn at_most_one_holder_whatever_the_order(ops in prop::collection::vec(
            prop_oneof![(0..4usize).prop_map(Op::Lock), (0..4usize).prop_map(Op::Release)], 1..40)
        ) {
            let dir = tempfile::tempdir().unwrap();
            let mut held: Vec<Option<DirLock>> = (0..4).map(|_| None).collect();
            for op in ops {
                match op {
                    Op::Lock(k) if held[k].is_none() => {
                        let free = held.iter().all(Option::is_none);
                        match lock_output_dir(dir.path(), "map") {
                            Ok(l) => { prop_assert!(free, "granted while held"); held[k] = Some(l); }
                            Err(OutputError::Locked { .. }) => prop_assert!(!free, "refused while free"),
                            Err(e) => prop_assert!(false, "{e}"),
                        }
                    }
                    Op::Lock(_) => {}
                    Op::Release(k) => held[k] = None,
                }
                prop_assert!(held.iter().filter(|h| h.is_some()).count() <= 1);
            }
        }
    }
}
