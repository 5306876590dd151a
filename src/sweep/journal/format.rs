//! The journal's lines (format version [`JOURNAL_VERSION`], module docs of [`super`]): the
//! grid digest, the column header, and each row as a CSV record ending in the CRC-32 of its
//! fields.

use crate::sweep::grid::GridSpec;
use crate::sweep::point::PointRow;

/// Format version of the journal.
pub const JOURNAL_VERSION: u32 = 3;

/// Name of the checksum column.
const CRC_COLUMN: &str = "row_crc32";

/// First line of the journal of `spec`: format and grid digest.
pub(super) fn digest_line(spec: &GridSpec) -> String {
    format!(
        "# maglev-damping map journal, format {JOURNAL_VERSION}, grid {:08x}\n",
        crc32fast::hash(spec.to_toml().as_bytes())
    )
}

/// The checksum of a row's fields (each followed by 0x1f).
pub(super) fn row_crc<S: AsRef<str>>(fields: &[S]) -> String {
    let mut h = crc32fast::Hasher::new();
    for f in fields {
        h.update(f.as_ref().as_bytes());
        h.update(&[0x1f]);
    }
    format!("{:08x}", h.finalize())
}

/// `fields` as one CSV record (RFC 4180 quoting by the `csv` crate) ending in `\n`.
fn csv_record<S: AsRef<[u8]>>(fields: &[S]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing into memory cannot fail, and the writer's output is UTF-8 when its fields are.
    w.write_record(fields).expect("CSV record into memory");
    String::from_utf8(w.into_inner().expect("CSV record into memory"))
        .expect("CSV of UTF-8 fields is UTF-8")
}

/// The two header lines of the journal of `spec`.
pub(super) fn header_lines(spec: &GridSpec) -> String {
    let fields: Vec<String> = spec.vary.iter().map(|a| a.field.clone()).collect();
    let mut columns = PointRow::header(&fields);
    columns.push(CRC_COLUMN.to_string());
    digest_line(spec) + &csv_record(&columns)
}

/// A row as its journal line: the CSV record of its fields and their checksum.
pub fn journal_line(row: &PointRow) -> String {
    let mut fields = row.text_fields();
    fields.push(row_crc(&fields));
    csv_record(&fields)
}
