//! The framing check: how much of an MCAP file a reader may be given, from
//! the heads of its records and its chunks' headers against the limits of
//! [`crate::bounds`], and the `mcap` reader's options for that part.

use std::io::{self, Read, Seek, SeekFrom};

use mcap::records::op;
use mcap::sans_io::LinearReaderOptions;

use super::file::{FileRecords, Head, RecordError};
use crate::bounds::{MAX_CHUNK_UNCOMPRESSED, Violation, check_chunk_sizes};

/// A chunk header up to and including the compression string's length.
const CHUNK_FIXED: usize = 8 + 8 + 8 + 4 + 4;

/// What [`check_framing`] found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Framing {
    /// Bytes of the file that may be handed to a reader: the whole file, or up
    /// to the first record whose lengths cannot be true.
    pub sound_end: u64,
    /// That record, if any.
    pub violation: Option<Violation>,
    /// The largest uncompressed size of a chunk before `sound_end`.
    pub largest_chunk: u64,
}

/// Walks the record framing of an MCAP file of `bytes` bytes from the start
/// (opcode and length of each record, and each chunk's header; nothing else
/// is read: the heads come from [`FileRecords`]) and returns how much of it a
/// reader may be given. A file that does not start with the magic bytes, or
/// ends in the middle of a record, is left to the reader to name. Leaves `src`
/// at its start.
pub(crate) fn check_framing(src: &mut (impl Read + Seek), bytes: u64) -> io::Result<Framing> {
    let mut framing = Framing {
        sound_end: bytes,
        violation: None,
        largest_chunk: 0,
    };
    src.seek(SeekFrom::Start(0))?;
    if let Some(mut records) = FileRecords::open(&mut *src, bytes, false)? {
        // bounded: every head moves at least its 9 bytes on in a file of `bytes`
        loop {
            let head = match records.next_head() {
                Ok(Some(head)) => head,
                Ok(None) => break,
                Err(RecordError::Io(e)) => return Err(e),
                Err(e @ RecordError::TooLarge { offset, .. }) => {
                    framing.sound_end = offset;
                    framing.violation = Some(Violation {
                        offset,
                        what: e.to_string(),
                    });
                    break;
                }
                Err(RecordError::Cut { .. }) => break,
            };
            if head.opcode == op::CHUNK {
                match chunk_header(&mut records, &head)? {
                    Ok(Some(uncompressed)) => {
                        framing.largest_chunk = framing.largest_chunk.max(uncompressed)
                    }
                    Ok(None) => {}
                    Err(what) => {
                        framing.sound_end = head.offset;
                        framing.violation = Some(Violation {
                            offset: head.offset,
                            what,
                        });
                        break;
                    }
                }
            }
            if head.is_cut() || head.opcode == op::FOOTER {
                // the last record: whole (the footer), or cut off (a killed run)
                break;
            }
            records.skip_body(&head)?;
        }
    }
    src.seek(SeekFrom::Start(0))?;
    Ok(framing)
}

/// Whether the header of the chunk `head` can be true: its uncompressed size,
/// `None` if the file ends inside the header, or what is wrong.
fn chunk_header<R: Read + Seek>(
    records: &mut FileRecords<R>,
    head: &Head,
) -> io::Result<Result<Option<u64>, String>> {
    let len = head.len;
    let mut fixed = [0u8; CHUNK_FIXED];
    if records.read_after_head(&mut fixed)? < CHUNK_FIXED {
        return Ok(Ok(None));
    }
    let uncompressed = u64_at(&fixed, 16);
    let name_len = u64::from(u32::from_le_bytes([
        fixed[28], fixed[29], fixed[30], fixed[31],
    ]));
    let header = CHUNK_FIXED as u64 + name_len + 8;
    if header > len {
        return Ok(Err(format!(
            "chunk header claims {header} bytes, the chunk record holds {len}"
        )));
    }
    if header > head.left {
        return Ok(Ok(None));
    }
    // within the record and the file: at most `bytes`
    let mut name = vec![0u8; name_len as usize];
    let mut size = [0u8; 8];
    if records.read_after_head(&mut name)? < name.len() || records.read_after_head(&mut size)? < 8 {
        return Ok(Ok(None));
    }
    let compressed = u64::from_le_bytes(size);
    let compression = String::from_utf8_lossy(&name);
    if compressed > len - header {
        return Ok(Err(format!(
            "chunk claims {compressed} compressed bytes, the chunk record holds {}",
            len - header
        )));
    }
    let present = compressed.min(head.left - header);
    Ok(
        check_chunk_sizes(&compression, compressed, present, uncompressed)
            .map(|()| Some(uncompressed)),
    )
}

/// The `mcap` reader's options for a file whose framing is `framing`: its
/// `record_length_limit` is the larger of the sound bytes and the largest
/// chunk, so no record, inside a chunk or not, may claim more.
pub(crate) fn reader_options(framing: &Framing) -> LinearReaderOptions {
    let limit = framing
        .sound_end
        .max(framing.largest_chunk)
        .clamp(1 << 16, MAX_CHUNK_UNCOMPRESSED);
    LinearReaderOptions::default().with_record_length_limit(usize::try_from(limit).unwrap_or(0))
}

fn u64_at(buf: &[u8], at: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&buf[at..at + 8]);
    u64::from_le_bytes(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::{RATIO_SLACK, capped_request};
    use std::io::Cursor;

    fn chunk(compression: &str, compressed: &[u8], uncompressed: u64) -> Vec<u8> {
        let mut body = Vec::new();
        body.extend_from_slice(&0u64.to_le_bytes());
        body.extend_from_slice(&0u64.to_le_bytes());
        body.extend_from_slice(&uncompressed.to_le_bytes());
        body.extend_from_slice(&0u32.to_le_bytes());
        body.extend_from_slice(&(compression.len() as u32).to_le_bytes());
        body.extend_from_slice(compression.as_bytes());
        body.extend_from_slice(&(compressed.len() as u64).to_le_bytes());
        body.extend_from_slice(compressed);
        let mut rec = vec![op::CHUNK];
        rec.extend_from_slice(&(body.len() as u64).to_le_bytes());
        rec.extend_from_slice(&body);
        rec
    }

    fn framing(records: &[Vec<u8>]) -> Framing {
        let mut file = mcap::MAGIC.to_vec();
        for r in records {
            file.extend_from_slice(r);
        }
        let n = file.len() as u64;
        check_framing(&mut Cursor::new(file), n).unwrap()
    }

    #[test]
    fn a_sound_chunk_passes_and_an_impossible_ratio_does_not() {
        let f = framing(&[chunk("zstd", &[0; 100], 5000)]);
        assert_eq!(f.violation, None);
        assert_eq!(f.largest_chunk, 5000);
        let f = framing(&[
            chunk("zstd", &[0; 100], 5000),
            chunk("zstd", &[0; 100], 531_739_764_245_694_346),
        ]);
        let v = f.violation.unwrap();
        assert_eq!(v.offset, 8 + 9 + 40 + 4 + 100);
        assert!(v.what.contains("531739764245694346"), "{v}");
        assert_eq!(f.sound_end, v.offset);
        let f = framing(&[chunk("zstd", &[0; 100], 100 * 1024 + RATIO_SLACK + 1)]);
        assert!(f.violation.unwrap().what.contains("1024:1"));
        let f = framing(&[chunk("", &[0; 100], MAX_CHUNK_UNCOMPRESSED + 1)]);
        assert!(f.violation.is_some());
    }

    #[test]
    fn a_huge_record_length_is_damage_and_a_cut_record_is_not() {
        let mut rec = vec![op::METADATA];
        rec.extend_from_slice(&(1u64 << 40).to_le_bytes());
        rec.extend_from_slice(&[0; 20]);
        let f = framing(&[rec.clone()]);
        assert_eq!(f.sound_end, 8);
        assert!(f.violation.unwrap().what.contains("1099511627776"));
        rec[1..9].copy_from_slice(&1000u64.to_le_bytes());
        let f = framing(&[rec]);
        assert_eq!((f.sound_end, f.violation), (8 + 9 + 20, None));
    }

    #[test]
    fn a_read_request_never_exceeds_what_is_left() {
        assert_eq!(capped_request(usize::MAX, 10), 10);
        assert_eq!(capped_request(5, 10), 5);
        let opts = reader_options(&Framing {
            sound_end: 1000,
            violation: None,
            largest_chunk: u64::MAX,
        });
        assert_eq!(opts.record_length_limit, Some(1 << 30));
    }
}
