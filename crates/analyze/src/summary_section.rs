//! A finished log's metadata, read from its summary section without touching
//! its chunks: the footer says where the summary section starts, the summary
//! section's CRC is checked, its statistics give the message count and its
//! metadata index says where each metadata record is. Only a file that ends
//! with a sound footer and summary section is read this way; for any other
//! (a killed run's `.partial`, damage) the answer is `None` and the caller
//! reads the whole file (see [`super::load`]). The chunks are not looked at.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use mcap::records::{Record, op};

use railvti_log::parse::parse_record;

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
/// The largest summary section read (a railvti log's is a few hundred bytes
/// per chunk): a larger one is left to the whole-file reader.
const MAX_SUMMARY_BYTES: u64 = 64 << 20;

/// Reads the summary of `path`, or `None` if the file has no sound summary
/// section with statistics (or cannot be read: the whole-file reader then
/// names the problem).
pub fn read_finished(path: &Path) -> Option<Finished> {
    let file = File::open(path).ok()?;
    let bytes = file.metadata().ok()?.len();
    finished_from(file, bytes)
}

/// [`read_finished`] of a source of `bytes` bytes.
pub fn finished_from(mut file: impl Read + Seek, bytes: u64) -> Option<Finished> {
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
    if summary_start < 8
        || summary_start >= footer_at
        || footer_at - summary_start > MAX_SUMMARY_BYTES
    {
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
        // Only the two kinds needed are parsed (and only as what they say they are).
        if ![op::STATISTICS, op::METADATA_INDEX].contains(&opcode) {
            continue;
        }
        match parse_record(opcode, body).ok()? {
            Record::Statistics(s) => messages = Some(s.message_count),
            Record::MetadataIndex(i) => indexes.push(i),
            _ => return None,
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
        let [(op::METADATA, body)] = records(&record)?[..] else {
            return None;
        };
        match parse_record(op::METADATA, body).ok()? {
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
    use railvti_core::{Model, Scenario, simulate};
    use railvti_log::{LogOptions, McapObserver, ScenarioSource};

    /// A short real log, written to a temporary file.
    fn real_log(name: &str) -> (std::path::PathBuf, Vec<u8>) {
        let mut s = Scenario::default();
        s.vehicle.end_m = s.vehicle.start_m + 0.05;
        let model = Model::build(&s).unwrap();
        let sink = std::io::Cursor::new(Vec::new());
        let options = LogOptions::default();
        let source = ScenarioSource::default();
        let mut log = McapObserver::new(sink, "<memory>", &model, &source, &options).unwrap();
        simulate(&model, &mut [&mut log], None).unwrap();
        let bytes = log.into_inner().unwrap().into_inner();
        let path = std::env::temp_dir().join(format!("railvti-{}-{name}", std::process::id()));
        std::fs::write(&path, &bytes).unwrap();
        (path, bytes)
    }

    #[test]
    fn a_finished_log_is_read_from_its_end_and_damage_gives_none() {
        let (path, bytes) = real_log("finished.mcap");
        let f = read_finished(&path).expect("a sound finished log");
        let _ = std::fs::remove_file(&path);
        assert_eq!(f.bytes, bytes.len() as u64);
        for record in [
            "railvti.scenario",
            "railvti.run",
            "railvti.peaks",
            "railvti.summary",
        ] {
            assert!(f.metadata.contains_key(record), "{record}");
        }
        let all = mcap::MessageStream::new(&bytes).unwrap().count() as u64;
        assert_eq!(f.messages, all);
        let read = |b: &[u8]| finished_from(std::io::Cursor::new(b), b.len() as u64);
        // Cut anywhere in the summary section or footer: no footer, no summary.
        let summary_start = summary_start(&bytes);
        for keep in (summary_start..bytes.len()).step_by(3) {
            assert!(read(&bytes[..keep]).is_none(), "cut to {keep}");
        }
        // Any byte of the summary section or footer changed: its CRC (or the
        // footer's own checks) says so, never a panic.
        let mut b = bytes.clone();
        for at in (summary_start..bytes.len()).step_by(3) {
            b[at] ^= 0x5a;
            assert!(read(&b).is_none(), "byte {at} changed");
            b[at] ^= 0x5a;
        }
        assert!(read(&b).is_some());
    }

    /// Where the summary section starts, from the footer.
    fn summary_start(bytes: &[u8]) -> usize {
        let footer = &bytes[bytes.len() - FOOTER_BYTES as usize..];
        u64::from_le_bytes(footer[9..17].try_into().unwrap()) as usize
    }

    #[test]
    fn a_short_attachment_in_the_summary_is_none_not_a_panic() {
        let mut file = mcap::MAGIC.to_vec();
        let summary_start = file.len() as u64;
        file.push(op::ATTACHMENT);
        file.extend_from_slice(&32u64.to_le_bytes());
        file.extend_from_slice(&[0u8; 32]);
        file.push(op::FOOTER);
        file.extend_from_slice(&20u64.to_le_bytes());
        file.extend_from_slice(&summary_start.to_le_bytes());
        file.extend_from_slice(&0u64.to_le_bytes());
        file.extend_from_slice(&0u32.to_le_bytes());
        file.extend_from_slice(mcap::MAGIC);
        let path = std::env::temp_dir().join(format!("railvti-{}-evil.mcap", std::process::id()));
        std::fs::write(&path, &file).unwrap();
        assert!(read_finished(&path).is_none());
        let _ = std::fs::remove_file(&path);
    }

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
