//! A finished file's summary section, read from its end: the footer whole,
//! the section within the file and at most [`MAX_SUMMARY_BYTES`] (checked
//! before its buffer is allocated), and its CRC right when the footer states
//! one. Its records are then [`super::frames`] of the bytes.

use std::fmt;
use std::io::{self, Read, Seek, SeekFrom};

use mcap::records::op;

/// Footer record (opcode, length, 20-byte body) and closing magic.
pub(crate) const FOOTER_BYTES: u64 = 1 + 8 + 20 + 8;
/// The largest summary section read (a railvti log's is a few hundred bytes
/// per chunk): a larger one is left to the linear reader.
pub(crate) const MAX_SUMMARY_BYTES: u64 = 64 << 20;

/// A summary section's bytes.
pub(crate) struct SummaryBytes {
    /// Where it starts (where the data section ends).
    pub start: u64,
    /// Its records.
    pub bytes: Vec<u8>,
}

/// Why a file has no summary section to read.
#[derive(Debug)]
pub(crate) enum SummaryError {
    /// Reading failed (or the file is shorter than it said).
    Io(io::Error),
    /// The file does not end with a footer record and the magic bytes.
    NoFooter,
    /// The footer has no summary section (offset 0), or one outside the file.
    Offset(u64),
    /// The section is larger than [`MAX_SUMMARY_BYTES`].
    TooLarge(u64),
    /// Its CRC does not match.
    Crc {
        /// The footer's CRC.
        saved: u32,
        /// The section's.
        calculated: u32,
    },
}

impl fmt::Display for SummaryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io(e) => e.fmt(f),
            Self::NoFooter => f.write_str("the file does not end with an MCAP footer"),
            Self::Offset(at) => write!(f, "the footer's summary offset {at} is outside the file"),
            Self::TooLarge(n) => write!(
                f,
                "the summary section holds {n} bytes, more than the limit of {MAX_SUMMARY_BYTES}"
            ),
            Self::Crc { saved, calculated } => write!(
                f,
                "{}",
                mcap::McapError::BadSummaryCrc {
                    saved: *saved,
                    calculated: *calculated
                }
            ),
        }
    }
}

impl From<io::Error> for SummaryError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

/// The summary section of a source of `bytes` bytes.
pub(crate) fn summary_bytes(
    file: &mut (impl Read + Seek),
    bytes: u64,
) -> Result<SummaryBytes, SummaryError> {
    if bytes < 8 + FOOTER_BYTES {
        return Err(SummaryError::NoFooter);
    }
    let footer_at = bytes - FOOTER_BYTES;
    let mut tail = [0u8; FOOTER_BYTES as usize];
    file.seek(SeekFrom::Start(footer_at))?;
    file.read_exact(&mut tail)?;
    if tail[29..] != mcap::MAGIC[..] || tail[0] != op::FOOTER || tail[1..9] != 20u64.to_le_bytes() {
        return Err(SummaryError::NoFooter);
    }
    let mut word = [0u8; 8];
    word.copy_from_slice(&tail[9..17]);
    let start = u64::from_le_bytes(word);
    let mut crc = [0u8; 4];
    crc.copy_from_slice(&tail[25..29]);
    let saved = u32::from_le_bytes(crc);
    if start < 8 || start >= footer_at {
        return Err(SummaryError::Offset(start));
    }
    let len = footer_at - start;
    if len > MAX_SUMMARY_BYTES {
        return Err(SummaryError::TooLarge(len));
    }
    let len = usize::try_from(len).map_err(|_| SummaryError::TooLarge(len))?;
    let mut summary = vec![0u8; len];
    file.seek(SeekFrom::Start(start))?;
    file.read_exact(&mut summary)?;
    if saved != 0 {
        // The CRC covers the summary section and the footer up to the CRC itself.
        let mut hasher = crc32fast::Hasher::new();
        hasher.update(&summary);
        hasher.update(&tail[..25]);
        let calculated = hasher.finalize();
        if calculated != saved {
            return Err(SummaryError::Crc { saved, calculated });
        }
    }
    Ok(SummaryBytes {
        start,
        bytes: summary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    /// A file of a summary section holding `summary` and a footer with its CRC.
    fn file(summary: &[u8]) -> Vec<u8> {
        let mut f = mcap::MAGIC.to_vec();
        let start = f.len() as u64;
        f.extend_from_slice(summary);
        let footer_at = f.len();
        f.push(op::FOOTER);
        f.extend_from_slice(&20u64.to_le_bytes());
        f.extend_from_slice(&start.to_le_bytes());
        f.extend_from_slice(&0u64.to_le_bytes());
        let crc = crc32fast::hash(&f[start as usize..]);
        f.extend_from_slice(&crc.to_le_bytes());
        f.extend_from_slice(mcap::MAGIC);
        assert_eq!(f.len() - footer_at, FOOTER_BYTES as usize);
        f
    }

    fn read(f: &[u8]) -> Result<SummaryBytes, SummaryError> {
        summary_bytes(&mut Cursor::new(f), f.len() as u64)
    }

    #[test]
    fn a_sound_summary_reads_and_a_flipped_byte_is_a_crc_mismatch() {
        let f = file(b"0123456789");
        let s = read(&f).unwrap();
        assert_eq!((s.start, &s.bytes[..]), (8, &b"0123456789"[..]));
        let mut bad = f.clone();
        bad[12] ^= 1;
        assert!(matches!(read(&bad), Err(SummaryError::Crc { .. })));
        // a cut file has no footer
        assert!(matches!(
            read(&f[..f.len() - 1]),
            Err(SummaryError::NoFooter)
        ));
    }

    #[test]
    fn a_summary_offset_outside_the_file_is_refused_before_allocating() {
        let mut f = file(b"0123456789");
        let at = f.len() - FOOTER_BYTES as usize + 9;
        f[at..at + 8].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(matches!(read(&f), Err(SummaryError::Offset(u64::MAX))));
    }
}
