//! A chunk's records: its sizes checked ([`bounds::check_chunk_sizes`])
//! before its buffer is reserved, opened whole into one reused buffer (one
//! zstd call, the output not zero-filled first) and checked against its CRC.

use std::fmt;

use mcap::records::ChunkHeader;

use crate::bounds;

/// Why a chunk's records cannot be had.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum ChunkError {
    /// Its claimed sizes cannot be true (what [`bounds::check_chunk_sizes`] says).
    Sizes(String),
    /// A compression this reader does not open (lz4 is left to the `mcap` crate).
    Compression(String),
    /// Its bytes do not decompress.
    Decompress(String),
    /// It opened into another size than its header claims.
    Length {
        /// What the header claims.
        claimed: u64,
        /// What it opened into.
        got: u64,
    },
    /// The opened records do not match the header's CRC.
    Crc {
        /// The header's CRC.
        saved: u32,
        /// The records' CRC.
        calculated: u32,
    },
}

impl fmt::Display for ChunkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Sizes(what) => f.write_str(what),
            Self::Compression(c) => write!(f, "chunk compression `{c}` is not read here"),
            Self::Decompress(e) => write!(f, "chunk does not decompress: {e}"),
            Self::Length { claimed, got } => write!(
                f,
                "chunk claims {claimed} uncompressed bytes and holds {got}"
            ),
            // the `mcap` crate's words for it
            Self::Crc { saved, calculated } => write!(
                f,
                "{}",
                mcap::McapError::BadChunkCrc {
                    saved: *saved,
                    calculated: *calculated
                }
            ),
        }
    }
}

/// One buffer for the chunks of files read one after another.
#[derive(Default)]
pub(crate) struct ChunkOpener {
    buf: Vec<u8>,
    zstd: Option<zstd::bulk::Decompressor<'static>>,
}

impl ChunkOpener {
    /// The records of the chunk of `header` whose compressed bytes are `data`.
    pub(crate) fn open<'a>(
        &'a mut self,
        header: &ChunkHeader,
        data: &'a [u8],
    ) -> Result<&'a [u8], ChunkError> {
        // never reserve what a damaged header claims
        bounds::check_chunk_sizes(
            &header.compression,
            header.compressed_size,
            data.len() as u64,
            header.uncompressed_size,
        )
        .map_err(ChunkError::Sizes)?;
        let size = usize::try_from(header.uncompressed_size)
            .map_err(|_| ChunkError::Sizes("chunk too large for this machine".into()))?;
        let records: &[u8] = match header.compression.as_str() {
            "" => data,
            "zstd" => {
                if self.zstd.is_none() {
                    self.zstd = Some(
                        zstd::bulk::Decompressor::new()
                            .map_err(|e| ChunkError::Decompress(e.to_string()))?,
                    );
                }
                let Some(z) = self.zstd.as_mut() else {
                    unreachable!("made above")
                };
                self.buf.clear();
                self.buf.reserve(size);
                z.decompress_to_buffer(data, &mut self.buf)
                    .map_err(|e| ChunkError::Decompress(e.to_string()))?;
                &self.buf
            }
            other => return Err(ChunkError::Compression(other.into())),
        };
        if records.len() != size {
            return Err(ChunkError::Length {
                claimed: header.uncompressed_size,
                got: records.len() as u64,
            });
        }
        if header.uncompressed_crc != 0 {
            let calculated = crc32fast::hash(records);
            if calculated != header.uncompressed_crc {
                return Err(ChunkError::Crc {
                    saved: header.uncompressed_crc,
                    calculated,
                });
            }
        }
        Ok(records)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(compression: &str, records: &[u8], compressed: usize) -> ChunkHeader {
        ChunkHeader {
            message_start_time: 0,
            message_end_time: 0,
            uncompressed_size: records.len() as u64,
            uncompressed_crc: crc32fast::hash(records),
            compression: compression.into(),
            compressed_size: compressed as u64,
        }
    }

    #[test]
    fn a_flipped_byte_in_a_chunk_is_a_crc_mismatch() {
        let records = b"the records of a chunk".to_vec();
        let mut opener = ChunkOpener::default();
        let h = header("", &records, records.len());
        assert_eq!(opener.open(&h, &records), Ok(&records[..]));
        let mut flipped = records.clone();
        flipped[5] ^= 0x40;
        let e = opener.open(&h, &flipped).unwrap_err();
        assert!(matches!(e, ChunkError::Crc { saved, .. } if saved == h.uncompressed_crc));
        assert!(e.to_string().contains("CRC"), "{e}");
        // compressed: the same bytes flipped before compressing
        let z = zstd::bulk::compress(&flipped, 1).unwrap();
        let h = header("zstd", &records, z.len());
        assert!(matches!(opener.open(&h, &z), Err(ChunkError::Crc { .. })));
    }

    #[test]
    fn impossible_sizes_are_refused_before_the_buffer_is_reserved() {
        let mut opener = ChunkOpener::default();
        let mut h = header("zstd", b"x", 10);
        h.uncompressed_size = u64::MAX;
        assert!(matches!(
            opener.open(&h, &[0; 10]),
            Err(ChunkError::Sizes(_))
        ));
        assert_eq!(opener.buf.capacity(), 0);
        let h = header("lz4", b"x", 1);
        assert!(matches!(
            opener.open(&h, b"x"),
            Err(ChunkError::Compression(_))
        ));
    }
}
