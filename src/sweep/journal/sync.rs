//! [`Journal`]: the open journal of a run, each row one unbuffered `write`, synced to disk at
//! most [`SYNC_INTERVAL`] after it was written and at the end (module docs of
//! [`super`]).

use super::format::journal_line;
use super::SYNC_INTERVAL;
use crate::sweep::point::PointRow;
use crate::sweep::SweepError;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// The open journal of a run, appended to as points finish.
#[derive(Debug)]
pub struct Journal {
    file: File,
    path: PathBuf,
    last_sync: Instant,
    unsynced: bool,
}

impl Journal {
    /// Opens the journal at `path` (which must exist) for appending; nothing unsynced.
    pub(super) fn open_append(path: PathBuf) -> Result<Journal, SweepError> {
        match OpenOptions::new().append(true).open(&path) {
            Ok(file) => Ok(Journal {
                file,
                path,
                last_sync: Instant::now(),
                unsynced: false,
            }),
            Err(source) => Err(SweepError::Write { path, source }),
        }
    }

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
