//! What a damaged length field may make a reader allocate: never what it
//! claims, at most what the file can hold: the limits the record source
//! (`crate::mcap_records`) applies. Every MCAP reader of the project
//! ([`super::read`], [`mod@super::recover`], `railvti analyze`) reads through
//! that source, which checks the framing (`mcap_records::framing`) before the `mcap` crate's
//! [`LinearReader`](mcap::sans_io::LinearReader) sees a byte (that reader
//! allocates whatever a record header or chunk header claims; see
//! `docs/mcap.md` and `docs/mcap-upstream-issue.md`).
//!
//! The limits (also in `docs/mcap.md`):
//! * a record's claimed length against the bytes left in the file: a record
//!   that claims more than is left is the file's last record (a cut-off run),
//!   and one that claims more than [`MAX_RECORD_BYTES`] as well is damage;
//! * a chunk's header: its compression string and compressed size within its
//!   record, its uncompressed size at most [`MAX_CHUNK_UNCOMPRESSED`] and at
//!   most [`MAX_COMPRESSION_RATIO`] times its compressed bytes (those present
//!   in the file) plus [`RATIO_SLACK`];
//! * the `mcap` reader's own `record_length_limit` (`mcap_records::framing::reader_options`): the
//!   larger of the file's size and the largest sound chunk's uncompressed size,
//!   so a record inside a chunk cannot claim more either;
//! * a read request of the reader is filled with at most the bytes left
//!   ([`capped_request`]).

use std::fmt;

/// The largest record (outside chunks) read: 1 GiB. A railvti log's records
/// are chunks of a few MiB, attachments and metadata of a few KiB.
pub(crate) const MAX_RECORD_BYTES: u64 = 1 << 30;
/// The largest uncompressed chunk read: 1 GiB (railvti writes chunks of 4 MiB
/// by default).
pub(crate) const MAX_CHUNK_UNCOMPRESSED: u64 = 1 << 30;
/// The largest compression ratio believed of a chunk: railvti's JSON messages
/// compress about 10:1 with zstd; 1024:1 leaves room for very repetitive data.
pub(crate) const MAX_COMPRESSION_RATIO: u64 = 1024;
/// Uncompressed bytes allowed on top of the ratio (so a tiny chunk may still
/// claim a few records).
pub(crate) const RATIO_SLACK: u64 = 1 << 20;

/// A length field that cannot be true.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Violation {
    /// Where the record starts.
    pub offset: u64,
    /// What is wrong.
    pub what: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "damaged record at byte {}: {}", self.offset, self.what)
    }
}

impl std::error::Error for Violation {}

/// Whether a chunk's claimed sizes can be true: `Err` names what is wrong.
/// `present` is how many of its compressed bytes the file holds.
pub(crate) fn check_chunk_sizes(
    compression: &str,
    compressed: u64,
    present: u64,
    uncompressed: u64,
) -> Result<(), String> {
    if uncompressed > MAX_CHUNK_UNCOMPRESSED {
        return Err(format!(
            "chunk claims {uncompressed} uncompressed bytes, more than the limit of {MAX_CHUNK_UNCOMPRESSED}"
        ));
    }
    let bound = compressed
        .min(present)
        .saturating_mul(MAX_COMPRESSION_RATIO)
        .saturating_add(RATIO_SLACK);
    if !compression.is_empty() && uncompressed > bound {
        return Err(format!(
            "chunk claims {uncompressed} uncompressed bytes from {compressed} compressed ({present} in the file), more than {MAX_COMPRESSION_RATIO}:1 plus {RATIO_SLACK}"
        ));
    }
    Ok(())
}

/// How many bytes to hand the reader for a read request of `want` when
/// `left` bytes are left: never more than is there.
pub(crate) fn capped_request(want: usize, left: u64) -> usize {
    usize::try_from(left).map_or(want, |left| want.min(left))
}
