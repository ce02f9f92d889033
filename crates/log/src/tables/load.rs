//! Reads one MCAP log into tables: one [`Table`] per JSON channel (see
//! [`super::flatten`] for the columns) and the metadata records by name.
//!
//! The file is streamed record by record (memory: the tables of this one file
//! plus one chunk), chunk CRCs are checked before a chunk's messages are used,
//! and reading stops at the data-end record. A sound file takes the quick way
//! ([`super::records`]); any other is read again through
//! [`mcap::sans_io::LinearReader`] (both come from the record source,
//! `crate::mcap_records`). A file that ends early (a killed run) or
//! whose data turns bad is read up to its last complete chunk and reported as
//! [`Damage`].

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::{Path, PathBuf};

use super::columns::{Cell, Table};
use super::flatten::{Flattener, Keep};
use super::json::JsonError;
use super::records::{QuickReader, Step};
use crate::FileError;
use crate::mcap_records::linear::{LinearRecords, LinearStop};
use crate::peaks::fields;
use mcap::records::Record;

pub use crate::peaks::fields::LOG_TIME_COLUMN;

/// Why a log cannot be read into tables.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file does not start like an MCAP file.
    #[error("{path}: not an MCAP file ({reason})")]
    NotMcap {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The file cannot be read.
    #[error(transparent)]
    Io(FileError),
    /// A message on a decoded channel is not JSON.
    #[error("{path}: message {index} on `{topic}` is not valid JSON: {reason}")]
    BadMessage {
        /// The file.
        path: PathBuf,
        /// The channel.
        topic: String,
        /// The message's position on its channel.
        index: usize,
        /// The parser's complaint.
        reason: String,
    },
}

/// Which channels, and which of their fields, to decode.
#[derive(Clone, Debug, Default)]
pub enum ChannelFilter {
    /// Every field of every JSON channel.
    #[default]
    All,
    /// Every field of these topics (others are counted but not decoded).
    Only(BTreeSet<String>),
    /// The channels and fields the peaks read ([`fields::peaks_need`]).
    Peaks,
}

impl ChannelFilter {
    fn wants(&self, topic: &str) -> bool {
        match self {
            ChannelFilter::All => true,
            ChannelFilter::Only(set) => set.contains(topic),
            ChannelFilter::Peaks => fields::PEAK_TOPICS.contains(&topic),
        }
    }
}

/// How a file was damaged, and what could be saved.
#[derive(Clone, Debug, PartialEq)]
pub struct Damage {
    /// The file simply ends early (a killed run), rather than holding bad data.
    pub truncated: bool,
    /// The reader's complaint (`MCAP file ended in the middle of a record`).
    pub reason: String,
    /// Messages read before the damage (all channels, decoded or not).
    pub recovered_messages: usize,
}

/// One decoded channel.
#[derive(Debug)]
pub struct ChannelTable<T = Table> {
    /// Schema name (`railvti.ContactState`), empty if none.
    pub schema: String,
    /// Messages read.
    pub messages: usize,
    /// The rows.
    pub table: T,
}

/// One log, read: its tables are [`Table`]s, or what a user of them makes of
/// them ([`LogTables::try_map`]; `analyze` makes polars frames).
#[derive(Debug)]
pub struct LogTables<T = Table> {
    /// The file.
    pub path: PathBuf,
    /// Its size.
    pub bytes: u64,
    /// Metadata records by name (`railvti.scenario`), each a key-value map.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Decoded channels by topic.
    pub channels: BTreeMap<String, ChannelTable<T>>,
    /// Channels seen but not decoded (filtered out, or not JSON), with their message counts.
    pub skipped: BTreeMap<String, usize>,
    /// Messages in the file (all channels).
    pub messages: usize,
    /// Set if the file ended early or turned bad.
    pub damage: Option<Damage>,
}

impl<T> LogTables<T> {
    /// The channel's table, if the file has messages on it (a channel declared
    /// without messages counts as missing).
    pub fn table(&self, topic: &str) -> Option<&T> {
        self.channels
            .get(topic)
            .filter(|c| c.messages > 0)
            .map(|c| &c.table)
    }

    /// The topics of the file that have messages, decoded or not, comma-separated (for messages).
    pub fn topics(&self) -> String {
        let decoded = self
            .channels
            .iter()
            .filter(|(_, c)| c.messages > 0)
            .map(|(t, _)| t);
        let all: BTreeSet<&str> = decoded
            .chain(self.skipped.keys())
            .map(String::as_str)
            .collect();
        if all.is_empty() {
            "none".into()
        } else {
            all.into_iter().collect::<Vec<_>>().join(", ")
        }
    }

    /// The same log with every channel's table turned by `f` (given the
    /// topic and the table); the first error ends it.
    pub fn try_map<U, E>(
        self,
        mut f: impl FnMut(&str, T) -> Result<U, E>,
    ) -> Result<LogTables<U>, E> {
        let mut channels = BTreeMap::new();
        for (topic, c) in self.channels {
            let table = f(&topic, c.table)?;
            let c = ChannelTable {
                schema: c.schema,
                messages: c.messages,
                table,
            };
            channels.insert(topic, c);
        }
        Ok(LogTables {
            path: self.path,
            bytes: self.bytes,
            metadata: self.metadata,
            channels,
            skipped: self.skipped,
            messages: self.messages,
            damage: self.damage,
        })
    }
}

struct ChannelInfo {
    topic: String,
    schema: String,
    decode: bool,
}

struct Building {
    schema: String,
    messages: usize,
    table: Flattener,
}

/// The tables of a log's channels, built message by message: what the file
/// reader does with each JSON message, also for messages that never reach a
/// file (the Python package's runs).
#[derive(Default)]
pub struct ChannelTables {
    building: BTreeMap<String, Building>,
}

impl ChannelTables {
    /// No channel yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Declares `topic` (a table without rows until a message comes).
    pub fn declare(&mut self, topic: &str, schema: &str) {
        if !self.building.contains_key(topic) {
            self.building.insert(
                topic.to_string(),
                Building {
                    schema: schema.to_string(),
                    messages: 0,
                    table: Flattener::new(),
                },
            );
        }
    }

    /// Appends the rows of message `json` of `topic`, logged at
    /// `log_time_ns`, keeping the leaves `keep` accepts. Errors: the
    /// message's position on its channel, and the parser's complaint.
    pub fn push(
        &mut self,
        topic: &str,
        schema: &str,
        log_time_ns: u64,
        json: &[u8],
        keep: Keep<'_>,
    ) -> Result<(), (usize, JsonError)> {
        self.declare(topic, schema);
        let Some(b) = self.building.get_mut(topic) else {
            unreachable!("declared above")
        };
        let fixed = [(LOG_TIME_COLUMN, Cell::Int(log_time_ns as i64))];
        b.table
            .push(json, &fixed, keep)
            .map_err(|e| (b.messages, e))?;
        b.messages += 1;
        Ok(())
    }

    /// The finished tables by topic.
    pub fn finish(self) -> BTreeMap<String, ChannelTable> {
        self.building
            .into_iter()
            .map(|(topic, b)| {
                let table = ChannelTable {
                    schema: b.schema,
                    messages: b.messages,
                    table: b.table.finish(),
                };
                (topic, table)
            })
            .collect()
    }
}

/// What [`Collector::record`] found.
enum Outcome {
    Next,
    /// The data section ended.
    Stop,
    /// A record the file should not hold: stop, keep what was read.
    Damaged(Damage),
}

/// The tables and metadata of one file, record by record.
struct Collector<'f> {
    path: &'f Path,
    filter: &'f ChannelFilter,
    keep_all: bool,
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, ChannelInfo>,
    building: ChannelTables,
    skipped: BTreeMap<String, usize>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    messages: usize,
}

impl<'f> Collector<'f> {
    fn new(path: &'f Path, filter: &'f ChannelFilter) -> Self {
        Self {
            path,
            filter,
            keep_all: !matches!(filter, ChannelFilter::Peaks),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            building: ChannelTables::new(),
            skipped: BTreeMap::new(),
            metadata: BTreeMap::new(),
            messages: 0,
        }
    }

    /// Takes one record. Errors: a message on a decoded channel that is not JSON.
    fn record(&mut self, record: Record<'_>) -> Result<Outcome, ReadError> {
        match record {
            Record::Schema { header, .. } => {
                self.schemas
                    .insert(header.id, (header.name, header.encoding));
            }
            Record::Channel(c) => {
                let schema = self
                    .schemas
                    .get(&c.schema_id)
                    .map(|s| s.0.clone())
                    .unwrap_or_default();
                let decode = c.message_encoding == "json" && self.filter.wants(&c.topic);
                self.channels.insert(
                    c.id,
                    ChannelInfo {
                        topic: c.topic,
                        schema,
                        decode,
                    },
                );
            }
            Record::Message { header, data } => {
                self.messages += 1;
                let Some(info) = self.channels.get(&header.channel_id) else {
                    return Ok(Outcome::Damaged(Damage {
                        truncated: false,
                        reason: format!("message on unknown channel id {}", header.channel_id),
                        recovered_messages: self.messages - 1,
                    }));
                };
                if !info.decode {
                    match self.skipped.get_mut(&info.topic) {
                        Some(n) => *n += 1,
                        None => {
                            self.skipped.insert(info.topic.clone(), 1);
                        }
                    }
                    return Ok(Outcome::Next);
                }
                let keep_all = self.keep_all;
                let topic = &info.topic;
                self.building
                    .push(topic, &info.schema, header.log_time, &data, &|p| {
                        keep_all || fields::peaks_need(topic, p)
                    })
                    .map_err(|(index, e)| ReadError::BadMessage {
                        path: self.path.to_path_buf(),
                        topic: topic.clone(),
                        index,
                        reason: e.to_string(),
                    })?;
            }
            Record::Metadata(m) => {
                self.metadata.insert(m.name, m.metadata);
            }
            Record::DataEnd(_) => return Ok(Outcome::Stop),
            _ => {}
        }
        Ok(Outcome::Next)
    }

    /// The log, with the tables finished.
    fn finish(self, bytes: u64, damage: Option<Damage>) -> LogTables {
        let path = self.path;
        let mut tables = self.building.finish();
        // Channels declared without messages are still "present" (empty tables).
        for info in self.channels.values() {
            if info.decode && !tables.contains_key(&info.topic) {
                tables.insert(
                    info.topic.clone(),
                    ChannelTable {
                        schema: info.schema.clone(),
                        messages: 0,
                        table: Table::default(),
                    },
                );
            }
        }
        LogTables {
            path: path.to_path_buf(),
            bytes,
            metadata: self.metadata,
            channels: tables,
            skipped: self.skipped,
            messages: self.messages,
            damage,
        }
    }
}

thread_local! {
    /// Each thread's buffers for the quick way, kept from file to file.
    static QUICK: RefCell<QuickReader> = RefCell::default();
}

/// Reads `path`. Errors: the file cannot be opened, does not start like an
/// MCAP file, or holds a message that is not valid JSON on a decoded channel.
///
/// A sound file is read the quick way ([`QuickReader`]); one that is not, or
/// that the quick way does not know, is read again the careful way.
pub fn read_log(path: &Path, filter: &ChannelFilter) -> Result<LogTables, ReadError> {
    let io_err = |source| ReadError::Io(FileError::new(path, "cannot read", source));
    let file = File::open(path).map_err(io_err)?;
    let bytes = file.metadata().map_err(io_err)?.len();
    let mut source = BufReader::with_capacity(1 << 18, file);

    let mut collector = Collector::new(path, filter);
    let quick = QUICK
        .with_borrow_mut(|quick| {
            quick.read(&mut source, bytes, |record| {
                Ok(match collector.record(record)? {
                    Outcome::Next => Step::Next,
                    Outcome::Stop => Step::Stop,
                    Outcome::Damaged(_) => Step::Retry,
                })
            })
        })
        .map_err(io_err)?;
    if let Ok(result) = quick {
        result?;
        return Ok(collector.finish(bytes, None));
    }
    careful_way(path, filter, bytes, source)
}

/// Reads `source` (a file of `bytes` bytes) the careful way: through the
/// record source's [`LinearRecords`] (the `mcap` crate's reader, given only
/// the part of the file that [`crate::mcap_records::framing::check_framing`] found sound),
/// which names what is wrong with a damaged file and stops at its last sound
/// chunk. A length field that cannot be true ends the sound part; it is
/// reported as the damage.
fn careful_way(
    path: &Path,
    filter: &ChannelFilter,
    bytes: u64,
    source: impl Read + Seek,
) -> Result<LogTables, ReadError> {
    let io_err = |source| ReadError::Io(FileError::new(path, "cannot read", source));
    let mut records = LinearRecords::open(source, bytes, |o| o.with_prevalidate_chunk_crcs(true))
        .map_err(io_err)?;
    let mut collector = Collector::new(path, filter);
    let mut seen_record = false;
    let end = records.next_with(|record| {
        seen_record = true;
        match collector.record(record) {
            Ok(Outcome::Next) => None,
            Ok(Outcome::Stop) => Some(Ok(None)),
            Ok(Outcome::Damaged(d)) => Some(Ok(Some(d))),
            Err(e) => Some(Err(e)),
        }
    });
    let damage = match end {
        None => None,
        Some(Ok(Ok(damage))) => damage,
        Some(Ok(Err(e))) => return Err(e),
        Some(Err(LinearStop::Io(e))) => return Err(io_err(e)),
        Some(Err(LinearStop::Parse(e))) if !seen_record => {
            return Err(ReadError::NotMcap {
                path: path.to_path_buf(),
                reason: e.to_string(),
            });
        }
        Some(Err(LinearStop::Parse(e))) => Some(Damage {
            truncated: false,
            reason: format!("bad record: {e}"),
            recovered_messages: collector.messages,
        }),
        Some(Err(LinearStop::Reader(e))) => {
            // The reader's complaint, unless it only ran into the end of the sound part.
            let (truncated, reason) = match (&e, records.violation()) {
                (mcap::McapError::UnexpectedEof, Some(v)) => (false, v.to_string()),
                (e, _) => (
                    matches!(
                        e,
                        mcap::McapError::UnexpectedEof | mcap::McapError::UnexpectedEoc
                    ),
                    e.to_string(),
                ),
            };
            if !seen_record {
                return Err(ReadError::NotMcap {
                    path: path.to_path_buf(),
                    reason: match records.violation() {
                        Some(_) => reason,
                        None => describe_start_error(&e),
                    },
                });
            }
            Some(Damage {
                truncated,
                reason,
                recovered_messages: collector.messages,
            })
        }
    };
    if !seen_record && damage.is_none() {
        return Err(ReadError::NotMcap {
            path: path.to_path_buf(),
            reason: "no MCAP record in the file".into(),
        });
    }
    Ok(collector.finish(bytes, damage))
}

fn describe_start_error(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::BadMagic => "it does not start with the MCAP magic bytes".into(),
        mcap::McapError::UnexpectedEof => "the file is empty or shorter than an MCAP header".into(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../samples/paper-baseline.mcap"
    );

    /// Equal, NaN equal to NaN.
    fn same_table(a: &Table, b: &Table) -> bool {
        format!("{a:?}") == format!("{b:?}")
    }

    fn same(a: &LogTables, b: &LogTables) {
        assert_eq!(a.messages, b.messages);
        assert_eq!(a.metadata, b.metadata);
        assert_eq!(a.skipped, b.skipped);
        assert_eq!(a.damage, b.damage);
        assert_eq!(
            a.channels.keys().collect::<Vec<_>>(),
            b.channels.keys().collect::<Vec<_>>()
        );
        for (topic, t) in &a.channels {
            let u = &b.channels[topic];
            assert_eq!((t.messages, &t.schema), (u.messages, &u.schema), "{topic}");
            assert!(same_table(&t.table, &u.table), "{topic} differs");
        }
    }

    #[test]
    fn the_quick_and_the_careful_way_read_a_sound_file_alike() {
        let path = Path::new(SAMPLE);
        for filter in [ChannelFilter::All, ChannelFilter::Peaks] {
            let bytes = std::fs::metadata(path).unwrap().len();
            let careful = careful_way(path, &filter, bytes, File::open(path).unwrap()).unwrap();
            let quick = read_log(path, &filter).unwrap();
            assert!(careful.messages > 1000 && careful.channels.len() >= 5);
            same(&quick, &careful);
        }
    }

    #[test]
    fn a_damaged_file_falls_back_to_the_careful_way() {
        let data = std::fs::read(SAMPLE).unwrap();
        let dir = std::env::temp_dir().join(format!("railvti-load-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // Cut in the middle, and one byte flipped inside the second chunk.
        let mut chunks = Vec::new();
        let mut at = 8;
        while at + 9 <= data.len() {
            let len = u64::from_le_bytes(data[at + 1..at + 9].try_into().unwrap()) as usize;
            if data[at] == mcap::records::op::CHUNK {
                chunks.push((at + 9, len));
            }
            at += 9 + len;
        }
        let (start, len) = chunks[1];
        let mut flipped = data.clone();
        flipped[start + len / 2] ^= 0x40;
        for (name, bytes) in [
            ("cut.mcap", &data[..data.len() / 2]),
            ("flipped.mcap", &flipped[..]),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, bytes).unwrap();
            let mut quick = QuickReader::default();
            let outcome = quick
                .read(File::open(&path).unwrap(), bytes.len() as u64, |_| {
                    Ok::<_, ()>(Step::Next)
                })
                .unwrap();
            assert_eq!(outcome, Err(super::super::records::Irregular), "{name}");
            let log = read_log(&path, &ChannelFilter::All).unwrap();
            let careful = careful_way(
                &path,
                &ChannelFilter::All,
                bytes.len() as u64,
                File::open(&path).unwrap(),
            )
            .unwrap();
            assert!(log.damage.is_some(), "{name}: no damage reported");
            same(&log, &careful);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
