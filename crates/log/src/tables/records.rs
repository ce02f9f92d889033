//! The quick way through a sound MCAP file: its records in file order from
//! the record source (`mcap_records::file::FileRecords`), each chunk checked against its CRC and
//! opened whole into one reused buffer (`mcap_records::chunk::ChunkOpener`: one zstd call per
//! chunk, no copy through a stream, the output buffer not zero-filled first),
//! and the data section checked against the data-end record's CRC.
//!
//! It reads only what it is sure of. Anything unusual (the file ends early,
//! a length or CRC does not add up, a compression other than zstd or none, a
//! record that does not parse) makes it give up and say so, and the caller
//! reads the file again with [`mcap::sans_io::LinearReader`], which says
//! exactly what is wrong and keeps what can be kept (see [`super::load`]).

use std::io::{self, Read};

use mcap::records::{Record, op};

use crate::mcap_records::chunk::ChunkOpener;
use crate::mcap_records::file::{FileRecords, RecordError};
use crate::mcap_records::frames::frames;
use crate::parse::parse_record;

/// Why the quick way stopped: the file needs the careful reader.
#[derive(Debug, PartialEq)]
pub struct Irregular;

/// What the caller wants after a record.
#[derive(Debug, PartialEq)]
pub enum Step {
    /// Go on.
    Next,
    /// Stop here, the file is read.
    Stop,
    /// Stop, the file is to be read again the careful way.
    Retry,
}

/// Reusable buffers for reading files one after another on one thread.
#[derive(Default)]
pub struct QuickReader {
    body: Vec<u8>,
    chunks: ChunkOpener,
}

/// The result of [`QuickReader::read`]: the file was read (or `each` failed
/// with `E`), or it needs the careful reader.
pub type Quick<E> = Result<Result<(), E>, Irregular>;

impl QuickReader {
    /// Calls `each` with every record of `source` (a file of `len` bytes),
    /// the records inside chunks in place of the chunks, until `each` says
    /// stop or the data section ends. `Err(Irregular)` when the file is not
    /// plainly sound: the records already passed to `each` are then to be
    /// forgotten. Errors of `each` are passed on as they are.
    pub fn read<E>(
        &mut self,
        source: impl Read,
        len: u64,
        mut each: impl FnMut(Record<'_>) -> Result<Step, E>,
    ) -> io::Result<Quick<E>> {
        let QuickReader { body, chunks } = self;
        let Some(mut records) = FileRecords::open(source, len, true)? else {
            return Ok(Err(Irregular));
        };
        // bounded: every record moves at least its 9-byte head on in a file of `len`
        loop {
            let head = match records.next_head() {
                Ok(Some(head)) => head,
                Err(RecordError::Io(e)) => return Err(e),
                Ok(None) | Err(_) => return Ok(Err(Irregular)),
            };
            match records.read_body(&head, body) {
                Ok(()) => {}
                Err(RecordError::Io(e)) => return Err(e),
                Err(_) => return Ok(Err(Irregular)),
            }
            let Ok(record) = parse_record(head.opcode, body) else {
                return Ok(Err(Irregular));
            };
            let step = match record {
                Record::Chunk { header, data } => {
                    let Ok(opened) = chunks.open(&header, &data) else {
                        return Ok(Err(Irregular));
                    };
                    match chunk_records(opened, &mut each) {
                        Err(Irregular) => return Ok(Err(Irregular)),
                        Ok(Ok(step)) => step,
                        Ok(Err(e)) => return Ok(Ok(Err(e))),
                    }
                }
                Record::DataEnd(end) => {
                    let saved = end.data_section_crc;
                    if saved != 0 && records.data_crc() != Some(saved) {
                        return Ok(Err(Irregular));
                    }
                    Step::Stop
                }
                other => match each(other) {
                    Ok(step) => step,
                    Err(e) => return Ok(Ok(Err(e))),
                },
            };
            match step {
                Step::Next => {}
                Step::Stop => return Ok(Ok(Ok(()))),
                Step::Retry => return Ok(Err(Irregular)),
            }
        }
    }
}

/// Passes the records of one opened chunk to `each`: `Err(Irregular)` if the
/// chunk does not parse, else what `each` said last.
fn chunk_records<E>(
    records: &[u8],
    each: &mut impl FnMut(Record<'_>) -> Result<Step, E>,
) -> Result<Result<Step, E>, Irregular> {
    for frame in frames(records) {
        let frame = frame.map_err(|_| Irregular)?;
        // Only these belong in a chunk; anything else is for the careful reader.
        if !matches!(frame.opcode, op::SCHEMA | op::CHANNEL | op::MESSAGE) {
            return Err(Irregular);
        }
        let record = parse_record(frame.opcode, frame.body).map_err(|_| Irregular)?;
        match each(record) {
            Ok(Step::Next) => {}
            other => return Ok(other),
        }
    }
    Ok(Ok(Step::Next))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file of `n` JSON messages on one channel, in chunks of ~1 KiB.
    fn file(compression: Option<mcap::Compression>, n: u64) -> Vec<u8> {
        crate::mcap_records::test_file(compression, n)
    }

    fn messages(data: &[u8]) -> Result<Vec<u64>, Irregular> {
        let mut times = Vec::new();
        let read = QuickReader::default()
            .read(data, data.len() as u64, |r| {
                if let Record::Message { header, .. } = r {
                    times.push(header.log_time);
                }
                Ok::<_, ()>(Step::Next)
            })
            .unwrap();
        read.map(|r| r.map(|()| times).unwrap())
    }

    #[test]
    fn reads_zstd_and_plain_chunks_and_leaves_the_rest_to_the_careful_reader() {
        let all: Vec<u64> = (0..500).collect();
        assert_eq!(
            messages(&file(Some(mcap::Compression::Zstd), 500)),
            Ok(all.clone())
        );
        assert_eq!(messages(&file(None, 500)), Ok(all));
        assert_eq!(
            messages(&file(Some(mcap::Compression::Lz4), 500)),
            Err(Irregular)
        );
        let whole = file(Some(mcap::Compression::Zstd), 500);
        for cut in [0, 7, 100, whole.len() / 2] {
            assert_eq!(messages(&whole[..cut]), Err(Irregular), "cut at {cut}");
        }
        // Only the summary after the data-end record lost: the data is whole.
        assert_eq!(
            messages(&whole[..whole.len() - 1]).map(|m| m.len()),
            Ok(500)
        );
        assert_eq!(messages(b"not an MCAP file at all"), Err(Irregular));
    }

    #[test]
    fn a_changed_byte_outside_the_chunks_fails_the_data_section_crc() {
        let mut data = file(Some(mcap::Compression::Zstd), 50);
        assert_eq!(messages(&data).map(|m| m.len()), Ok(50));
        // the last byte of the header record's library text: it still parses
        let header_len = u64::from_le_bytes(data[9..17].try_into().unwrap()) as usize;
        data[17 + header_len - 1] ^= 0x01;
        assert_eq!(messages(&data), Err(Irregular));
    }
}
