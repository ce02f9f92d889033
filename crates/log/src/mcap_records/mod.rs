//! The one source of MCAP records for every reader of the project: records
//! come as opcode, position and body, every length checked against the bytes
//! actually there before anything is allocated (and against the limits of
//! [`crate::bounds`]), every loop over input bounded by that input, and the
//! CRCs of the format checked wherever their data is read: a chunk's
//! uncompressed CRC when it is opened, the summary section's CRC in the
//! footer, the data section's in the data-end record (when the whole data
//! section was read), an attachment's by the `mcap` crate's parser.
//!
//! * [`frames`]: the records of a buffer in memory (an opened chunk, a
//!   summary section, an indexed record);
//! * [`file`]: the top-level records of a file, in order;
//! * [`chunk`]: a chunk's records, opened and checked;
//! * [`summary`]: a finished file's summary section, from its end;
//! * [`linear`]: the `mcap` crate's reader, bounded, for files that are not
//!   plainly sound (it names the damage in its own words).
//!
//! Built on it: the framing check ([`crate::mcap_records::framing::check_framing`]), the
//! quick reader of the log tables (`tables/records.rs`), the summary reader
//! and the linear scans of [`crate::read`] (which [`crate::recover`] uses),
//! and the careful reader of the log tables (`tables/load.rs`). Each maps the
//! typed errors here to its own messages and damage notes.

pub(crate) mod chunk;
pub(crate) mod file;
pub(crate) mod frames;
pub(crate) mod framing;
pub(crate) mod linear;
pub(crate) mod summary;

/// A file of `n` JSON messages `{"k": n}` on one channel `/t`, in chunks of
/// about 1 KiB: the readers' tests read it whole, cut or damaged.
#[cfg(test)]
pub(crate) fn test_file(compression: Option<mcap::Compression>, n: u64) -> Vec<u8> {
    let opts = mcap::WriteOptions::new()
        .compression(compression)
        .chunk_size(Some(1024));
    let mut out = std::io::Cursor::new(Vec::new());
    let mut w = mcap::Writer::with_options(&mut out, opts).unwrap();
    let schema = w.add_schema("t", "jsonschema", b"{}").unwrap();
    let channel = w
        .add_channel(schema, "/t", "json", &std::collections::BTreeMap::new())
        .unwrap();
    for k in 0..n {
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: k as u32,
            log_time: k,
            publish_time: k,
        };
        w.write_to_known_channel(&header, format!("{{\"k\":{k}}}").as_bytes())
            .unwrap();
    }
    w.finish().unwrap();
    drop(w);
    out.into_inner()
}
