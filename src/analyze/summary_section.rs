//! A finished log's metadata, read from its summary section without touching
//! its chunks: the footer says where the summary section starts, the summary
//! section's CRC is checked, its statistics give the message count and its
//! metadata index says where each metadata record is. Only a file that ends
//! with a sound footer and summary section is read this way; for any other
//! (a killed run, a recovered file, damage) the answer is `None` and the
//! caller reads the whole file (see [`super::load`]).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use mcap::records::{Record, op};

/// What the summary section of a finished log says.
#[derive(Debug, Default)]
pub struct Finished {
    /// The file's size.
    pub bytes: u64,
    /// Messages in the file (the statistics record).
    pub messages: u64,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

/// Footer record (opcode, length, 20-byte body) and closing magic.
const FOOTER_BYTES: u64 = 1 + 8 + 20 + 8;

/// Reads the summary of `path`, or `None` if the file has no sound summary
/// section with statistics (or cannot be read: the whole-file reader then
/// names the problem).
pub fn read_finished(path: &Path) -> Option<Finished> {
    let mut file = File::open(path).ok()?;
    let bytes = file.metadata().ok()?.len();
    if bytes < 8 + FOOTER_BYTES {
        return None;
    }
    let footer_at = bytes - FOOTER_BYTES;
    let mut tail = [0u8; FOOTER_BYTES as usize];
    file.seek(SeekFrom::Start(footer_at)).ok()?;
    file.read_exact(&mut tail).ok()?;
    if tail[29..] != mcap::MAGIC[..] || tail[0] != op::FOOTER || tail[1..9] != 20u64.to_le_bytes() {
        return None;
    }
    let word = |at: usize| u64::from_le_bytes(tail[at..at + 8].try_into().unwrap_or([0; 8]));
    let summary_start = word(9);
    let crc = u32::from_le_bytes(tail[25..29].try_into().unwrap_or([0; 4]));
    if summary_start < 8 || summary_start >= footer_at {
        return None;
    }
    let mut summary = vec![0u8; usize::try_from(footer_at - summary_start).ok()?];
    file.seek(SeekFrom::Start(summary_start)).ok()?;
    file.read_exact(&mut summary).ok()?;
    if crc != 0 {
        // The CRC covers the summary section and the footer up to the CRC itself.
        let mut hasher = crc32fast::Hasher::new();
        hasher.update(&summary);
        hasher.update(&tail[..25]);
        if hasher.finalize() != crc {
            return None;
        }
    }
    let mut messages = None;
    let mut indexes = Vec::new();
    for (opcode, body) in records(&summary)? {
        match mcap::read::parse_record(opcode, body).ok()? {
            Record::Statistics(s) => messages = Some(s.message_count),
            Record::MetadataIndex(i) => indexes.push(i),
            _ => {}
        }
    }
    let mut metadata = BTreeMap::new();
    for index in indexes {
        if index.offset < 8 || index.offset.checked_add(index.length)? > summary_start {
            return None;
        }
        let mut record = vec![0u8; usize::try_from(index.length).ok()?];
        file.seek(SeekFrom::Start(index.offset)).ok()?;
        file.read_exact(&mut record).ok()?;
        let [(opcode, body)] = records(&record)?[..] else {
            return None;
        };
        match mcap::read::parse_record(opcode, body).ok()? {
            Record::Metadata(m) if m.name == index.name => {
                metadata.insert(m.name, m.metadata);
            }
            _ => return None,
        }
    }
    Some(Finished {
        bytes,
        messages: messages?,
        metadata,
    })
}

/// The records (opcode, body) that exactly fill `buf`, or `None`.
fn records(mut buf: &[u8]) -> Option<Vec<(u8, &[u8])>> {
    let mut out = Vec::new();
    while !buf.is_empty() {
        if buf.len() < 9 {
            return None;
        }
        let len = usize::try_from(u64::from_le_bytes(buf[1..9].try_into().ok()?)).ok()?;
        let body = buf.get(9..9usize.checked_add(len)?)?;
        out.push((buf[0], body));
        buf = &buf[9 + len..];
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_must_fill_the_buffer_exactly() {
        let mut buf = vec![op::DATA_END];
        buf.extend_from_slice(&4u64.to_le_bytes());
        buf.extend_from_slice(&[0, 0, 0, 0]);
        assert_eq!(records(&buf).unwrap(), vec![(op::DATA_END, &[0u8; 4][..])]);
        assert!(records(&buf[..buf.len() - 1]).is_none());
        assert!(records(&buf[..5]).is_none());
    }
}
