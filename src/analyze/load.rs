//! Reads one MCAP log into polars: one [`DataFrame`] per JSON channel (see
//! [`super::flatten`] for the columns) and the metadata records by name.
//!
//! The file is streamed record by record through [`mcap::sans_io::LinearReader`]
//! (memory: the tables of this one file plus one chunk), chunk CRCs are checked
//! before a chunk's messages are used, and reading stops at the data-end
//! record. A file that ends early (a killed run) or whose data turns bad is
//! read up to its last complete chunk and reported as [`Damage`].

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use polars::prelude::DataFrame;

use super::error::AnalyzeError;
use super::fields;
use super::flatten::Flattener;
use super::table::Cell;

/// The column every channel table starts with: the message's log time.
pub const LOG_TIME_COLUMN: &str = "log_time_ns";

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
pub struct ChannelTable {
    /// Schema name (`railvti.ContactState`), empty if none.
    pub schema: String,
    /// Messages read.
    pub messages: usize,
    /// The rows.
    pub frame: DataFrame,
}

/// One log, read.
#[derive(Debug)]
pub struct RunLog {
    /// The file.
    pub path: PathBuf,
    /// Its size.
    pub bytes: u64,
    /// Metadata records by name (`railvti.scenario`), each a key-value map.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Decoded channels by topic.
    pub channels: BTreeMap<String, ChannelTable>,
    /// Channels seen but not decoded (filtered out, or not JSON), with their message counts.
    pub skipped: BTreeMap<String, usize>,
    /// Messages in the file (all channels).
    pub messages: usize,
    /// Set if the file ended early or turned bad.
    pub damage: Option<Damage>,
}

impl RunLog {
    /// The channel's table, if the file has messages on it (a channel declared
    /// without messages counts as missing).
    pub fn frame(&self, topic: &str) -> Option<&DataFrame> {
        self.channels
            .get(topic)
            .filter(|c| c.messages > 0)
            .map(|c| &c.frame)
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

/// Reads `path`. Errors: the file cannot be opened, does not start like an
/// MCAP file, or holds a message that is not valid JSON on a decoded channel.
pub fn read_log(path: &Path, filter: &ChannelFilter) -> Result<RunLog, AnalyzeError> {
    let io_err = |source| AnalyzeError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_err)?;
    let bytes = file.metadata().map_err(io_err)?.len();
    let mut source = BufReader::with_capacity(1 << 18, file);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_prevalidate_chunk_crcs(true),
    );

    let mut schemas: HashMap<u16, (String, String)> = HashMap::new();
    let mut channels: HashMap<u16, ChannelInfo> = HashMap::new();
    let mut building: BTreeMap<String, Building> = BTreeMap::new();
    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();
    let mut metadata = BTreeMap::new();
    let mut messages = 0usize;
    let mut seen_record = false;
    let keep_all = !matches!(filter, ChannelFilter::Peaks);
    let mut damage = None;

    while let Some(event) = reader.next_event() {
        let event = match event {
            Ok(e) => e,
            Err(e) => {
                if !seen_record {
                    return Err(AnalyzeError::NotMcap {
                        path: path.to_path_buf(),
                        reason: describe_start_error(&e),
                    });
                }
                let truncated = matches!(
                    e,
                    mcap::McapError::UnexpectedEof | mcap::McapError::UnexpectedEoc
                );
                damage = Some(Damage {
                    truncated,
                    reason: e.to_string(),
                    recovered_messages: messages,
                });
                break;
            }
        };
        match event {
            LinearReadEvent::ReadRequest(need) => {
                let n = read_retrying(&mut source, reader.insert(need)).map_err(io_err)?;
                reader.notify_read(n);
            }
            LinearReadEvent::Record { opcode, data } => {
                let record = match mcap::parse_record(opcode, data) {
                    Ok(r) => r,
                    Err(e) if !seen_record => {
                        return Err(AnalyzeError::NotMcap {
                            path: path.to_path_buf(),
                            reason: e.to_string(),
                        });
                    }
                    Err(e) => {
                        damage = Some(Damage {
                            truncated: false,
                            reason: format!("bad record: {e}"),
                            recovered_messages: messages,
                        });
                        break;
                    }
                };
                seen_record = true;
                match record {
                    Record::Schema { header, .. } => {
                        schemas.insert(header.id, (header.name, header.encoding));
                    }
                    Record::Channel(c) => {
                        let schema = schemas
                            .get(&c.schema_id)
                            .map(|s| s.0.clone())
                            .unwrap_or_default();
                        let decode = c.message_encoding == "json" && filter.wants(&c.topic);
                        channels.insert(
                            c.id,
                            ChannelInfo {
                                topic: c.topic,
                                schema,
                                decode,
                            },
                        );
                    }
                    Record::Message { header, data } => {
                        messages += 1;
                        let Some(info) = channels.get(&header.channel_id) else {
                            damage = Some(Damage {
                                truncated: false,
                                reason: format!(
                                    "message on unknown channel id {}",
                                    header.channel_id
                                ),
                                recovered_messages: messages - 1,
                            });
                            break;
                        };
                        if !info.decode {
                            *skipped.entry(info.topic.clone()).or_default() += 1;
                            continue;
                        }
                        let b = building
                            .entry(info.topic.clone())
                            .or_insert_with(|| Building {
                                schema: info.schema.clone(),
                                messages: 0,
                                table: Flattener::new(),
                            });
                        let fixed = [(LOG_TIME_COLUMN, Cell::Int(header.log_time as i64))];
                        b.table
                            .push(&data, &fixed, &|p| {
                                keep_all || fields::peaks_need(&info.topic, p)
                            })
                            .map_err(|e| AnalyzeError::BadMessage {
                                path: path.to_path_buf(),
                                topic: info.topic.clone(),
                                index: b.messages,
                                reason: e.to_string(),
                            })?;
                        b.messages += 1;
                    }
                    Record::Metadata(m) => {
                        metadata.insert(m.name, m.metadata);
                    }
                    Record::DataEnd(_) => break,
                    _ => {}
                }
            }
        }
    }
    if !seen_record && damage.is_none() {
        return Err(AnalyzeError::NotMcap {
            path: path.to_path_buf(),
            reason: "no MCAP record in the file".into(),
        });
    }
    let mut tables = BTreeMap::new();
    for (topic, b) in building {
        let frame = b
            .table
            .finish(&format!("{} channel `{topic}`", path.display()))?;
        tables.insert(
            topic,
            ChannelTable {
                schema: b.schema,
                messages: b.messages,
                frame,
            },
        );
    }
    // Channels declared without messages are still "present" (empty tables).
    for info in channels.values() {
        if info.decode && !tables.contains_key(&info.topic) {
            tables.insert(
                info.topic.clone(),
                ChannelTable {
                    schema: info.schema.clone(),
                    messages: 0,
                    frame: DataFrame::empty(),
                },
            );
        }
    }
    Ok(RunLog {
        path: path.to_path_buf(),
        bytes,
        metadata,
        channels: tables,
        skipped,
        messages,
        damage,
    })
}

fn read_retrying(source: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    loop {
        match source.read(buf) {
            Ok(n) => return Ok(n),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        }
    }
}

fn describe_start_error(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::BadMagic => "it does not start with the MCAP magic bytes".into(),
        mcap::McapError::UnexpectedEof => "the file is empty or shorter than an MCAP header".into(),
        other => other.to_string(),
    }
}
