//! The journal `points.partial.csv`: one CSV row per finished point, written to the file (one
//! `write` call, unbuffered) as the point finishes, so that a killed or interrupted run loses at
//! most the points in flight. The data reach the disk (`fdatasync`) when [`Journal::sync_if_due`]
//! finds the last sync [`SYNC_INTERVAL`] ago (the `map` command calls it from a background
//! thread every interval, and `append` on each row) and when the run ends: a power loss loses at
//! most the rows of the last two intervals, which `--resume` recomputes. (A sync after every point
//! cost ~30 % of a Hill map's wall time at ~400 points/s.)
//!
//! Format (version [`JOURNAL_VERSION`]; 3 added the route-check columns and the note), written and read by the `csv` crate (so a field with a
//! comma, a quote or a line break reads back as written):
//!
//! 1. `# maglev-damping map journal, format 3, grid <crc32>`: the CRC-32 of the grid spec
//!    (`grid.toml`, which holds the whole base case), so a journal of another grid or case is
//!    recognised even when copied next to a foreign `grid.toml`;
//! 2. the column header ([`PointRow::header`] and `row_crc32`);
//! 3. one row per finished point, its last field the CRC-32 (hex) of all its other fields
//!    (each field's text followed by the byte 0x1f). CRC-32 detects every change of up to 32
//!    consecutive bits, hence every changed, deleted or inserted character of a field, and any
//!    other damage with probability 1 - 2^-32.
//!
//! [`read_journal`] verifies every row. A row that fails (wrong checksum, wrong field count, a
//! line cut short by a kill) is *damaged*: `map --resume` names its line and computes the
//! point again (the journal is rewritten with the verified rows first), `merge` refuses the
//! shard naming the line. A row that verifies but does not belong to the grid or the shard, or
//! a point present twice with different results, is refused.
//!
//! | file | owns |
//! |---|---|
//! | `format.rs` | the lines: grid digest, column header, rows with their CRC-32 |
//! | `read.rs` | [`read_journal`]: the header and every row verified, the grid's and shard's rows kept |
//! | `sync.rs` | [`Journal`]: appending rows and syncing them to disk |
//! | `resume.rs` | [`prepare_run`]: the checks of a run directory, the journal rewritten for a resume |

mod format;
mod read;
mod resume;
mod sync;

pub use format::{journal_line, JOURNAL_VERSION};
pub use read::{parse_journal, read_journal, JournalRead};
pub use resume::prepare_run;
pub use sync::Journal;

use std::time::Duration;

/// Longest time between two syncs of the journal to disk.
pub const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// File name of the journal in a run directory.
pub const JOURNAL_FILE: &str = "points.partial.csv";
