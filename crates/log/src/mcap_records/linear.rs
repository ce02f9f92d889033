//! The careful way through any file, sound or not: the `mcap` crate's
//! [`LinearReader`], which names what is wrong with a damaged file in its own
//! words and keeps what can be kept, given only the part of the file that
//! [`framing::check_framing`] found sound, its length limit from
//! [`framing::reader_options`], each read request capped at the bytes left,
//! and its records parsed by the guarded [`parse_record`].

use std::io::{self, BufReader, ErrorKind, Read, Seek, Take};

use mcap::McapError;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::framing;
use crate::bounds::{self, Violation};
use crate::parse::parse_record;

/// What ended the records early.
#[derive(Debug)]
pub(crate) enum LinearStop {
    /// Reading the source failed.
    Io(io::Error),
    /// The `mcap` reader's complaint (a file that ends early: `UnexpectedEof`).
    Reader(McapError),
    /// A record the guarded parser refused.
    Parse(McapError),
}

/// The records of a file, the careful way.
pub(crate) struct LinearRecords<R> {
    reader: LinearReader,
    source: Take<BufReader<R>>,
    violation: Option<Violation>,
}

impl<R: Read + Seek> LinearRecords<R> {
    /// The records of `src` (a file of `bytes` bytes, read from its start),
    /// with the reader's options from [`framing::reader_options`] turned by
    /// `options`.
    pub(crate) fn open(
        mut src: R,
        bytes: u64,
        options: impl FnOnce(LinearReaderOptions) -> LinearReaderOptions,
    ) -> io::Result<Self> {
        let framing = framing::check_framing(&mut src, bytes)?;
        Ok(Self {
            reader: LinearReader::new_with_options(options(framing::reader_options(&framing))),
            source: BufReader::new(src).take(framing.sound_end),
            violation: framing.violation,
        })
    }
}

impl<R: Read> LinearRecords<R> {
    /// The damaged length field where the sound part ends, if any: what a
    /// reader that runs into that end (`UnexpectedEof`) reports instead.
    pub(crate) fn violation(&self) -> Option<&Violation> {
        self.violation.as_ref()
    }

    /// Hands the next records to `f` until it gives a value: `Some(Ok)` with
    /// it, `Some(Err)` at the first record that cannot be read, `None` when
    /// the reader ends (after the footer, or the data end where the options
    /// say so).
    pub(crate) fn next_with<T>(
        &mut self,
        mut f: impl FnMut(Record<'_>) -> Option<T>,
    ) -> Option<Result<T, LinearStop>> {
        // bounded: each pass hands over a record or reads bytes of the sound
        // part, and a request the source cannot fill ends the reader
        loop {
            match self.reader.next_event()? {
                Err(e) => return Some(Err(LinearStop::Reader(e))),
                Ok(LinearReadEvent::ReadRequest(n)) => {
                    let n = bounds::capped_request(n, self.source.limit());
                    match read_retrying(&mut self.source, self.reader.insert(n)) {
                        Ok(got) => self.reader.notify_read(got),
                        Err(e) => return Some(Err(LinearStop::Io(e))),
                    }
                }
                Ok(LinearReadEvent::Record { opcode, data }) => match parse_record(opcode, data) {
                    Err(e) => return Some(Err(LinearStop::Parse(e))),
                    Ok(record) => {
                        if let Some(t) = f(record) {
                            return Some(Ok(t));
                        }
                    }
                },
            }
        }
    }
}

fn read_retrying(src: &mut impl Read, buf: &mut [u8]) -> io::Result<usize> {
    loop {
        match src.read(buf) {
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            other => return other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mcap::records::op;
    use std::io::Cursor;

    /// A file of `n` messages in chunks of ~1 KiB, and where each chunk
    /// starts and its length.
    fn file(n: u64) -> (Vec<u8>, Vec<(usize, usize)>) {
        let bytes = crate::mcap_records::test_file(Some(mcap::Compression::Zstd), n);
        let mut chunks = Vec::new();
        let mut at = 8;
        while at + 9 <= bytes.len() {
            let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
            if bytes[at] == op::CHUNK {
                chunks.push((at, len));
            }
            at += 9 + len;
        }
        (bytes, chunks)
    }

    /// The messages read and what ended the records.
    fn read(bytes: &[u8]) -> (u64, Option<LinearStop>, Option<String>) {
        let mut records = LinearRecords::open(Cursor::new(bytes), bytes.len() as u64, |o| {
            o.with_prevalidate_chunk_crcs(true)
        })
        .unwrap();
        let mut messages = 0;
        let end = records.next_with(|r| {
            messages += u64::from(matches!(r, Record::Message { .. }));
            None::<()>
        });
        let note = records.violation().map(|v| v.to_string());
        (messages, end.map(|e| e.unwrap_err()), note)
    }

    #[test]
    fn a_truncated_file_ends_where_it_was_cut_with_the_readers_words() {
        let (bytes, chunks) = file(300);
        assert!(chunks.len() > 4);
        assert!(matches!(read(&bytes), (300, None, None)));
        let cut = chunks[3].0 + 20;
        let (messages, end, note) = read(&bytes[..cut]);
        assert!(messages > 0 && messages < 300);
        assert!(
            matches!(end, Some(LinearStop::Reader(McapError::UnexpectedEof))),
            "{end:?}"
        );
        assert_eq!(note, None);
        assert_eq!(
            McapError::UnexpectedEof.to_string(),
            "MCAP file ended in the middle of a record",
            "the note a truncated file gets"
        );
    }

    #[test]
    fn a_length_of_u64_max_ends_the_sound_part_with_its_note() {
        let (mut bytes, chunks) = file(300);
        let at = chunks[2].0;
        bytes[at + 1..at + 9].copy_from_slice(&u64::MAX.to_le_bytes());
        let (messages, end, note) = read(&bytes);
        assert!(messages > 0 && messages < 300);
        assert!(
            matches!(end, Some(LinearStop::Reader(McapError::UnexpectedEof))),
            "{end:?}"
        );
        let left = bytes.len() - at - 9;
        assert_eq!(
            note.unwrap(),
            format!(
                "damaged record at byte {at}: record (opcode 0x06) claims 18446744073709551615 bytes, more than the limit of 1073741824 ({left} are left in the file)"
            )
        );
    }

    #[test]
    fn a_flipped_byte_in_a_chunk_is_the_readers_crc_mismatch() {
        let (mut bytes, chunks) = file(300);
        // in the compressed records of the second chunk (not its header)
        let (at, len) = chunks[1];
        bytes[at + 9 + len / 2] ^= 0x40;
        let (messages, end, _) = read(&bytes);
        assert!(messages < 300);
        assert!(
            matches!(
                end,
                Some(LinearStop::Reader(
                    McapError::BadChunkCrc { .. } | McapError::DecompressionError(_)
                ))
            ),
            "{end:?}"
        );
    }
}
