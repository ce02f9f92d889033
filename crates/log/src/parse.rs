//! [`mcap::parse_record`] without its one panic: an attachment record whose
//! body is shorter than its own header says (a damaged or hostile file) makes
//! the `mcap` crate (0.26) slice out of bounds. Every reader of this program
//! parses records through [`parse_record`], which reports such a record as
//! [`mcap::McapError::BadAttachmentLength`] instead. Kept (rather than the
//! crate's own parser) until the `mcap` crate stops panicking on such records.

use mcap::McapError;
use mcap::records::{Record, op};

/// Bytes of an attachment's header (log and create time, name, media type,
/// data length), or `None` if the body is too short to hold it.
fn attachment_header_len(body: &[u8]) -> Option<usize> {
    let mut at = 16usize;
    for _ in 0..2 {
        let len = u32::from_le_bytes(body.get(at..at + 4)?.try_into().ok()?);
        at = at.checked_add(4)?.checked_add(usize::try_from(len).ok()?)?;
    }
    at.checked_add(8)
}

/// Parses one record (opcode and body), as [`mcap::parse_record`] does.
pub(crate) fn parse_record(opcode: u8, body: &[u8]) -> Result<Record<'_>, McapError> {
    if opcode == op::ATTACHMENT {
        // Its header and CRC, or the least a header with empty texts takes.
        let needed =
            attachment_header_len(body).map_or(16 + 4 + 4 + 8 + 4, |h| h.saturating_add(4));
        if needed > body.len() {
            return Err(McapError::BadAttachmentLength {
                header: needed as u64,
                available: body.len() as u64,
            });
        }
    }
    mcap::parse_record(opcode, body)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attachment(name: &str, data: &[u8], cut: usize) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(&[0; 16]);
        for s in [name, "text/plain"] {
            b.extend_from_slice(&(s.len() as u32).to_le_bytes());
            b.extend_from_slice(s.as_bytes());
        }
        b.extend_from_slice(&(data.len() as u64).to_le_bytes());
        b.extend_from_slice(data);
        b.extend_from_slice(&0u32.to_le_bytes());
        b.truncate(b.len() - cut);
        b
    }

    #[test]
    fn a_short_attachment_is_an_error_not_a_panic() {
        let whole = attachment("a.toml", b"x = 1", 0);
        assert!(matches!(
            parse_record(op::ATTACHMENT, &whole),
            Ok(Record::Attachment { .. })
        ));
        for cut in 1..whole.len() {
            let body = &whole[..whole.len() - cut];
            assert!(parse_record(op::ATTACHMENT, body).is_err(), "cut {cut}");
        }
        // The body the mcap crate slices out of bounds: a header and no CRC.
        let mut bare = attachment("a", b"", 0);
        bare.truncate(bare.len() - 4);
        assert!(parse_record(op::ATTACHMENT, &bare).is_err());
    }
}
