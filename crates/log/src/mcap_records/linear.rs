//! The careful way through any file, sound or not: the `mcap` crate's
//! [`LinearReader`], which names what is wrong with a damaged file in its own
//! words and keeps what can be kept, given only the part of the file that
//! [`bounds::check_framing`] found sound, its length limit from
//! [`bounds::reader_options`], each read request capped at the bytes left,
//! and its records parsed by the guarded [`parse_record`].

use std::io::{self, BufReader, ErrorKind, Read, Seek, Take};

use mcap::McapError;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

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
    /// with the reader's options from [`bounds::reader_options`] turned by
    /// `options`.
    pub fn open(
        mut src: R,
        bytes: u64,
        options: impl FnOnce(LinearReaderOptions) -> LinearReaderOptions,
    ) -> io::Result<Self> {
        let framing = bounds::check_framing(&mut src, bytes)?;
        Ok(Self {
            reader: LinearReader::new_with_options(options(bounds::reader_options(&framing))),
            source: BufReader::new(src).take(framing.sound_end),
            violation: framing.violation,
        })
    }
}

impl<R: Read> LinearRecords<R> {
    /// The damaged length field where the sound part ends, if any: what a
    /// reader that runs into that end (`UnexpectedEof`) reports instead.
    pub fn violation(&self) -> Option<&Violation> {
        self.violation.as_ref()
    }

    /// Hands the next records to `f` until it gives a value: `Some(Ok)` with
    /// it, `Some(Err)` at the first record that cannot be read, `None` when
    /// the reader ends (after the footer, or the data end where the options
    /// say so).
    pub fn next_with<T>(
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
