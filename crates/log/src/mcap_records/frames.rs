//! The records of a buffer already in memory (an opened chunk, a summary
//! section, an indexed record): opcode, where it starts and its body, each
//! length checked against the bytes left before it is sliced. Nothing is
//! allocated, and every step moves at least the 9 bytes of a record's head on.

use std::fmt;

/// Opcode and length in front of every record.
pub(crate) const HEAD_BYTES: usize = 9;

/// One record of a buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Frame<'a> {
    /// Its opcode.
    pub opcode: u8,
    /// Where it starts (its opcode), in bytes from the buffer's start.
    pub offset: usize,
    /// Its body.
    pub body: &'a [u8],
}

/// Why the records do not fill the buffer exactly.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum FrameError {
    /// Fewer bytes than a record's head are left at `offset`.
    CutHead {
        /// Where the head starts.
        offset: usize,
        /// The bytes left there.
        left: usize,
    },
    /// The record at `offset` claims more bytes than are left after its head.
    CutBody {
        /// Where the record starts.
        offset: usize,
        /// Its opcode.
        opcode: u8,
        /// Its claimed length.
        claimed: u64,
        /// The bytes left after its head.
        left: usize,
    },
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::CutHead { offset, left } => write!(
                f,
                "{left} bytes at byte {offset}, fewer than a record's {HEAD_BYTES}-byte head"
            ),
            Self::CutBody {
                offset,
                opcode,
                claimed,
                left,
            } => write!(
                f,
                "record (opcode 0x{opcode:02x}) at byte {offset} claims {claimed} bytes, {left} are left"
            ),
        }
    }
}

/// The records of a buffer, in order; ends after the first error.
pub(crate) struct Frames<'a> {
    buf: &'a [u8],
    at: usize,
}

/// The records that fill `buf`.
pub(crate) fn frames(buf: &[u8]) -> Frames<'_> {
    Frames { buf, at: 0 }
}

/// The one record that fills `buf` exactly, or `None`.
pub(crate) fn only_record(buf: &[u8]) -> Option<Frame<'_>> {
    let mut all = frames(buf);
    match (all.next(), all.next()) {
        (Some(Ok(frame)), None) => Some(frame),
        _ => None,
    }
}

impl<'a> Iterator for Frames<'a> {
    type Item = Result<Frame<'a>, FrameError>;

    fn next(&mut self) -> Option<Self::Item> {
        let offset = self.at;
        let rest = self.buf.get(offset..).filter(|r| !r.is_empty())?;
        // an error ends the records: nothing after it is read
        self.at = self.buf.len();
        let Some((head, after)) = rest.split_first_chunk::<HEAD_BYTES>() else {
            return Some(Err(FrameError::CutHead {
                offset,
                left: rest.len(),
            }));
        };
        let mut len = [0u8; 8];
        len.copy_from_slice(&head[1..]);
        let claimed = u64::from_le_bytes(len);
        let body = usize::try_from(claimed).ok().and_then(|n| after.get(..n));
        let Some(body) = body else {
            return Some(Err(FrameError::CutBody {
                offset,
                opcode: head[0],
                claimed,
                left: after.len(),
            }));
        };
        self.at = offset + HEAD_BYTES + body.len();
        Some(Ok(Frame {
            opcode: head[0],
            offset,
            body,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mcap::records::op;

    #[test]
    fn records_must_fill_the_buffer_exactly() {
        let mut buf = vec![op::DATA_END];
        buf.extend_from_slice(&4u64.to_le_bytes());
        buf.extend_from_slice(&[0, 0, 0, 0]);
        let all: Vec<_> = frames(&buf).collect();
        assert_eq!(
            all,
            vec![Ok(Frame {
                opcode: op::DATA_END,
                offset: 0,
                body: &[0u8; 4][..]
            })]
        );
        assert!(only_record(&buf).is_some());
        let cut: Vec<_> = frames(&buf[..buf.len() - 1]).collect();
        assert!(matches!(
            cut[..],
            [Err(FrameError::CutBody {
                claimed: 4,
                left: 3,
                ..
            })]
        ));
        assert!(only_record(&buf[..buf.len() - 1]).is_none());
        let head: Vec<_> = frames(&buf[..5]).collect();
        assert_eq!(head, vec![Err(FrameError::CutHead { offset: 0, left: 5 })]);
        assert_eq!(frames(&[]).count(), 0);
    }

    #[test]
    fn a_length_of_u64_max_is_refused_and_ends_the_records() {
        let mut buf = vec![op::METADATA];
        buf.extend_from_slice(&u64::MAX.to_le_bytes());
        buf.extend_from_slice(&[0; 30]);
        let all: Vec<_> = frames(&buf).collect();
        assert_eq!(
            all,
            vec![Err(FrameError::CutBody {
                offset: 0,
                opcode: op::METADATA,
                claimed: u64::MAX,
                left: 30
            })]
        );
    }
}
