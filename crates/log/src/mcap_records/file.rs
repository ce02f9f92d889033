//! The top-level records of an MCAP file of known size, read in order from a
//! byte source: each record's head (opcode, length) is checked against the
//! bytes left in the file and against [`MAX_RECORD_BYTES`] before anything of
//! its body is read or allocated. Optionally the bytes read are hashed, for
//! the data-end record's data-section CRC.

use std::fmt;
use std::io::{self, Read, Seek, SeekFrom};

use super::frames::HEAD_BYTES;
use crate::bounds::MAX_RECORD_BYTES;

/// A record's head, read from the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Head {
    /// Its opcode.
    pub opcode: u8,
    /// Where it starts (its opcode), from the file's start.
    pub offset: u64,
    /// The length of its body, as claimed.
    pub len: u64,
    /// The bytes of the file after its head.
    pub left: u64,
}

impl Head {
    /// Whether the file ends inside its body (a killed run's last record).
    pub(crate) fn is_cut(&self) -> bool {
        self.len > self.left
    }

    /// The bytes of its body that the file holds.
    pub(crate) fn present(&self) -> u64 {
        self.len.min(self.left)
    }
}

/// Why a record cannot be read.
#[derive(Debug)]
pub(crate) enum RecordError {
    /// The source failed (not by ending early).
    Io(io::Error),
    /// A length no record of a railvti log can have: damage.
    TooLarge {
        /// Where the record starts.
        offset: u64,
        /// Its opcode.
        opcode: u8,
        /// Its claimed length.
        claimed: u64,
        /// The bytes of the file after its head.
        left: u64,
    },
    /// The file ends inside the record's body.
    Cut {
        /// Where the record starts.
        offset: u64,
        /// Its claimed length.
        claimed: u64,
        /// The bytes of its body the file holds.
        present: u64,
    },
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io(e) => e.fmt(f),
            Self::TooLarge {
                opcode,
                claimed,
                left,
                ..
            } => write!(
                f,
                "record (opcode 0x{opcode:02x}) claims {claimed} bytes, more than the limit of {MAX_RECORD_BYTES} ({left} are left in the file)"
            ),
            Self::Cut {
                offset,
                claimed,
                present,
            } => write!(
                f,
                "the file ends inside the record at byte {offset}: it claims {claimed} bytes, {present} are in the file"
            ),
        }
    }
}

impl From<io::Error> for RecordError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

/// The records of a file of `bytes` bytes, from `src` (at the file's start).
pub(crate) struct FileRecords<R> {
    src: R,
    bytes: u64,
    /// The next byte `src` gives.
    at: u64,
    /// Bytes of the current record's body the file holds and that are not read yet.
    body_left: u64,
    /// All bytes read so far, while every byte was read (see [`Self::data_crc`]).
    hasher: Option<crc32fast::Hasher>,
    /// The data-section CRC as far as the data-end record's head.
    data_crc: Option<u32>,
}

/// Reads up to `buf.len()` bytes (fewer only at the end of the source).
fn fill(src: &mut impl Read, buf: &mut [u8]) -> io::Result<usize> {
    let mut got = 0;
    // bounded: every pass reads at least one byte or ends
    while got < buf.len() {
        match src.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

impl<R: Read> FileRecords<R> {
    /// The records after the magic bytes, or `None` if the file does not
    /// start with them. `hash` hashes what is read, for [`Self::data_crc`].
    pub(crate) fn open(mut src: R, bytes: u64, hash: bool) -> io::Result<Option<Self>> {
        let mut magic = [0u8; 8];
        if bytes < 8 || fill(&mut src, &mut magic)? < 8 || magic != *mcap::MAGIC {
            return Ok(None);
        }
        let mut hasher = hash.then(crc32fast::Hasher::new);
        if let Some(h) = &mut hasher {
            h.update(&magic);
        }
        Ok(Some(Self {
            src,
            bytes,
            at: 8,
            body_left: 0,
            hasher,
            data_crc: None,
        }))
    }

    fn read_hashed(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let got = fill(&mut self.src, buf)?;
        if let Some(h) = &mut self.hasher {
            h.update(&buf[..got]);
        }
        self.at += got as u64;
        Ok(got)
    }

    /// The next record's head: `Ok(None)` when fewer bytes than a head are
    /// left; `TooLarge` for a length beyond [`MAX_RECORD_BYTES`]. A head
    /// whose body the file does not hold whole ([`Head::is_cut`]) is the last.
    /// The rest of the previous record's body is read past.
    pub(crate) fn next_head(&mut self) -> Result<Option<Head>, RecordError> {
        if self.body_left > 0 {
            let mut skip = [0u8; 4096];
            // bounded: each pass reads at least one byte of what is left, or ends
            while self.body_left > 0 {
                let n = usize::try_from(self.body_left).map_or(skip.len(), |l| l.min(skip.len()));
                let got = self.read_hashed(&mut skip[..n])?;
                if got == 0 {
                    return Ok(None);
                }
                self.body_left -= got as u64;
            }
        }
        let offset = self.at;
        if self.bytes.saturating_sub(offset) < HEAD_BYTES as u64 {
            return Ok(None);
        }
        let mut head = [0u8; HEAD_BYTES];
        if fill(&mut self.src, &mut head)? < HEAD_BYTES {
            return Ok(None);
        }
        if head[0] == mcap::records::op::DATA_END {
            // the data-section CRC covers everything before the data-end record
            self.data_crc = self.hasher.as_ref().map(|h| h.clone().finalize());
        }
        if let Some(h) = &mut self.hasher {
            h.update(&head);
        }
        self.at += HEAD_BYTES as u64;
        let mut len = [0u8; 8];
        len.copy_from_slice(&head[1..]);
        let head = Head {
            opcode: head[0],
            offset,
            len: u64::from_le_bytes(len),
            left: self.bytes - offset - HEAD_BYTES as u64,
        };
        if head.len > MAX_RECORD_BYTES {
            return Err(RecordError::TooLarge {
                offset,
                opcode: head.opcode,
                claimed: head.len,
                left: head.left,
            });
        }
        self.body_left = head.present();
        Ok(Some(head))
    }

    /// Reads the body of `head` (the record just headed) into `buf`, which
    /// is sized to it only once the file is known to hold it.
    pub(crate) fn read_body(&mut self, head: &Head, buf: &mut Vec<u8>) -> Result<(), RecordError> {
        let cut = RecordError::Cut {
            offset: head.offset,
            claimed: head.len,
            present: head.present(),
        };
        let Ok(len) = usize::try_from(head.len) else {
            return Err(cut);
        };
        if head.is_cut() || self.body_left != head.len {
            return Err(cut);
        }
        buf.resize(len, 0);
        let got = self.read_hashed(buf)?;
        self.body_left -= got as u64;
        if got < len {
            return Err(cut);
        }
        Ok(())
    }

    /// The CRC of the bytes before the data-end record (what its
    /// `data_section_crc` states), once its head was read with hashing on.
    pub(crate) fn data_crc(&self) -> Option<u32> {
        self.data_crc
    }
}

impl<R: Read + Seek> FileRecords<R> {
    /// Reads what follows the head just read into `buf`, within the file but
    /// not only within the body (a chunk's header is checked against the
    /// record's length after reading it): how many bytes were read. Then
    /// [`Self::skip_body`] (hashing stops).
    pub(crate) fn read_after_head(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.hasher = None;
        let left = self.bytes.saturating_sub(self.at);
        let n = usize::try_from(left).map_or(buf.len(), |l| l.min(buf.len()));
        let got = fill(&mut self.src, &mut buf[..n])?;
        self.at += got as u64;
        self.body_left = self.body_left.saturating_sub(got as u64);
        Ok(got)
    }

    /// Moves past the rest of `head`'s body without reading it (hashing
    /// stops: [`Self::data_crc`] is then `None`).
    pub(crate) fn skip_body(&mut self, head: &Head) -> io::Result<()> {
        self.hasher = None;
        self.at = head.offset + HEAD_BYTES as u64 + head.len.min(head.left);
        self.body_left = 0;
        self.src.seek(SeekFrom::Start(self.at))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mcap::records::op;
    use std::io::Cursor;

    /// Counts the bytes asked of it: nothing is read that was not asked for.
    struct Counting<'a> {
        inner: &'a [u8],
        asked: usize,
    }

    impl Read for Counting<'_> {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            self.asked = self.asked.max(buf.len());
            self.inner.read(buf)
        }
    }

    fn file(records: &[(u8, &[u8])]) -> Vec<u8> {
        let mut f = mcap::MAGIC.to_vec();
        for (opcode, body) in records {
            f.push(*opcode);
            f.extend_from_slice(&(body.len() as u64).to_le_bytes());
            f.extend_from_slice(body);
        }
        f
    }

    #[test]
    fn a_length_beyond_the_file_is_refused_before_anything_is_allocated() {
        for claimed in [u64::MAX, MAX_RECORD_BYTES + 1] {
            let mut f = file(&[(op::METADATA, &[0; 40])]);
            f[9..17].copy_from_slice(&claimed.to_le_bytes());
            let n = f.len() as u64;
            let mut src = Counting {
                inner: &f,
                asked: 0,
            };
            let mut records = FileRecords::open(&mut src, n, false).unwrap().unwrap();
            let e = records.next_head().unwrap_err();
            assert!(
                matches!(e, RecordError::TooLarge { offset: 8, opcode: op::METADATA, claimed: c, left: 40 } if c == claimed),
                "{e:?}"
            );
            assert!(e.to_string().contains(&claimed.to_string()), "{e}");
            assert!(src.asked <= HEAD_BYTES, "asked for {} bytes", src.asked);
        }
        // Within the limit but beyond the file: the head comes back as cut,
        // and its body is refused with the buffer left as it was.
        let mut f = file(&[(op::METADATA, &[0; 40])]);
        f[9..17].copy_from_slice(&(MAX_RECORD_BYTES - 1).to_le_bytes());
        let n = f.len() as u64;
        let mut records = FileRecords::open(Cursor::new(&f), n, false)
            .unwrap()
            .unwrap();
        let head = records.next_head().unwrap().unwrap();
        assert!(head.is_cut() && head.present() == 40);
        let mut buf = Vec::new();
        let e = records.read_body(&head, &mut buf).unwrap_err();
        assert!(matches!(e, RecordError::Cut { present: 40, .. }), "{e:?}");
        assert_eq!(buf.capacity(), 0);
    }

    #[test]
    fn reads_heads_and_bodies_in_order_and_ends_at_a_cut_head() {
        let mut f = file(&[(op::METADATA, b"abc"), (op::DATA_END, &[0; 4])]);
        let whole = f.len();
        f.extend_from_slice(&[op::FOOTER, 1, 2]);
        let n = f.len() as u64;
        let mut records = FileRecords::open(Cursor::new(&f), n, true)
            .unwrap()
            .unwrap();
        let mut buf = Vec::new();
        let head = records.next_head().unwrap().unwrap();
        assert_eq!((head.opcode, head.offset, head.len), (op::METADATA, 8, 3));
        records.read_body(&head, &mut buf).unwrap();
        assert_eq!(buf, b"abc");
        let end = records.next_head().unwrap().unwrap();
        assert_eq!(end.opcode, op::DATA_END);
        assert_eq!(records.data_crc(), Some(crc32fast::hash(&f[..whole - 13])));
        // the data-end body is left unread: the next head reads past it
        assert!(records.next_head().unwrap().is_none());
        assert!(
            FileRecords::open(Cursor::new(b"not mcap"), 8, false)
                .unwrap()
                .is_none()
        );
    }
}
