//! Reading railvti logs back: what a file says about its run (status, summary,
//! scenario, channels) and the messages of one channel, decoded into the types
//! of [`super::messages`]. A finished file is read through its summary section
//! (no chunk is decompressed); an unfinished `.partial` by one linear pass.
//! [`read_finished`] is the summary section alone, for `railvti analyze`.
//!
//! ```no_run
//! use railvti_log::{read_info, read_messages, messages::WheelRailContact, schemas::WHEEL_RAIL};
//! let info = read_info("run.mcap".as_ref()).unwrap();
//! println!("{:?}: max contact force {:?} kN", info.status, info.summary.map(|s| s.max_contact_force_kn));
//! for m in read_messages::<WheelRailContact>("run.mcap".as_ref(), WHEEL_RAIL).unwrap() {
//!     let (_log_time_ns, msg) = m.unwrap();
//!     println!("{} {}", msg.t_s, msg.wheels[0].force_n);
//! }
//! ```

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::read::ChannelAccumulator;
use mcap::records::{AttachmentIndex, MetadataIndex, Record, Statistics, op};
use serde::de::DeserializeOwned;

use super::bounds;
use super::error::LogError;
use super::mcap_records::frames::{frames, only_record};
use super::mcap_records::linear::{LinearRecords, LinearStop};
#[cfg(test)]
use super::mcap_records::summary::FOOTER_BYTES;
use super::mcap_records::summary::summary_bytes;
use super::metadata;
use super::parse::parse_record;
use railvti_core::Summary;
use railvti_core::scenario::Scenario;

/// How the run in a log ended, as far as the file tells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogStatus {
    /// All steps done.
    Complete,
    /// Stopped by SIGINT/SIGTERM, file finished properly.
    Interrupted,
    /// The solution diverged; the file holds everything up to the failed step.
    Diverged,
    /// Rewritten by `railvti recover` from a killed run's `.partial`: no summary.
    Recovered,
    /// No `railvti.summary`: the writer was killed (a `.partial`) or the file is foreign.
    Unfinished,
}

impl LogStatus {
    /// `complete`, `interrupted`, `diverged`, `recovered` or `unfinished`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Complete => "complete",
            Self::Interrupted => "interrupted",
            Self::Diverged => "diverged",
            Self::Recovered => "recovered",
            Self::Unfinished => "unfinished",
        }
    }
}

/// One channel of a log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema_name: String,
    /// Schema encoding.
    pub schema_encoding: String,
    /// Schema text.
    pub schema: String,
    /// Message encoding.
    pub message_encoding: String,
    /// Messages on the channel.
    pub messages: u64,
}

/// What a log says about its run.
#[derive(Clone, Debug)]
pub struct LogInfo {
    /// The file.
    pub path: PathBuf,
    /// Header `library` (`railvti 0.1.0`).
    pub library: String,
    /// Whether the file is a finished MCAP (summary section and footer).
    pub finished_file: bool,
    /// How the run ended.
    pub status: LogStatus,
    /// `railvti.summary`, if present.
    pub summary: Option<Summary>,
    /// All metadata records by name (`railvti.scenario`, `railvti.run`, ...).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachment names.
    pub attachments: Vec<String>,
    /// Channels in id order.
    pub channels: Vec<ChannelInfo>,
    /// Messages in the file.
    pub messages: u64,
    /// First and last message log time (ns), if any.
    pub time_range_ns: Option<(u64, u64)>,
}

impl LogInfo {
    /// A metadata record's value.
    pub fn meta(&self, record: &str, key: &str) -> Option<&str> {
        self.metadata.get(record)?.get(key).map(String::as_str)
    }

    /// The channel of `topic`.
    pub fn channel(&self, topic: &str) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.topic == topic)
    }
}

fn open(path: &Path) -> Result<File, LogError> {
    File::open(path).map_err(|e| LogError::io(path, "cannot open", e))
}

/// Reads what `path` says about its run: status, summary, metadata, channels.
pub fn read_info(path: &Path) -> Result<LogInfo, LogError> {
    let mut file = open(path)?;
    // no sound summary section (e.g. a `.partial`): read the file linearly
    let summary = file
        .metadata()
        .ok()
        .and_then(|m| summary_section(&mut file, m.len()));
    let mut info = match summary {
        Some(s) => info_from_summary(path, &mut file, &s)?,
        None => info_from_scan(path, file)?,
    };
    if let Some(m) = info.metadata.get(metadata::SUMMARY) {
        let (s, status) = run_summary(m).map_err(|e| LogError::invalid(path, e))?;
        info.status = status;
        info.summary = Some(s);
    } else if info.metadata.contains_key(metadata::RECOVERY) {
        info.status = LogStatus::Recovered;
    }
    Ok(info)
}

/// The summary in a `railvti.summary` record and the status it states, or
/// what is wrong with it.
pub fn run_summary(record: &BTreeMap<String, String>) -> Result<(Summary, LogStatus), String> {
    let s = metadata::summary_from_metadata(record)
        .map_err(|e| format!("bad {} metadata: {e}", metadata::SUMMARY))?;
    let status = match s.status.as_str() {
        "complete" => LogStatus::Complete,
        "interrupted" => LogStatus::Interrupted,
        "diverged" => LogStatus::Diverged,
        other => {
            return Err(format!(
                "{} has status `{other}`; expected complete, interrupted or diverged",
                metadata::SUMMARY
            ));
        }
    };
    Ok((s, status))
}

/// The resolved scenario of a log (its `scenario.resolved.toml` attachment).
pub fn read_scenario(path: &Path) -> Result<Scenario, LogError> {
    let text = read_attachment(path, metadata::SCENARIO_RESOLVED)?;
    let text = String::from_utf8(text)
        .map_err(|_| LogError::invalid(path, "the resolved scenario is not UTF-8 text"))?;
    Scenario::from_toml(
        &text,
        &format!("{} ({})", path.display(), metadata::SCENARIO_RESOLVED),
    )
    .map_err(|e| LogError::invalid(path, e.to_string()))
}

/// The bytes of attachment `name`.
pub fn read_attachment(path: &Path, name: &str) -> Result<Vec<u8>, LogError> {
    let mut file = open(path)?;
    let size = file.metadata().map_or(0, |m| m.len());
    if let Some(summary) = summary_section(&mut file, size) {
        let Some(idx) = summary.attachment_indexes.iter().find(|a| a.name == name) else {
            return Err(LogError::invalid(path, format!("no attachment `{name}`")));
        };
        let body = indexed_record(&mut file, &summary, idx.offset, idx.length, op::ATTACHMENT)
            .map_err(|e| span_error(path, idx.offset, idx.length, e))?;
        if let Some(Ok(Record::Attachment { header, data, .. })) =
            body.as_deref().map(|b| parse_record(op::ATTACHMENT, b))
            && header.name == name
        {
            return Ok(data.into_owned());
        }
        return Err(LogError::invalid(
            path,
            format!("the attachment index of `{name}` does not point to an attachment"),
        ));
    }
    let mut found = None;
    scan_records(open(path)?, path, |rec| {
        if let Record::Attachment { header, data, .. } = rec
            && header.name == name
        {
            found = Some(data.into_owned());
            return Ok(false);
        }
        Ok(true)
    })?;
    found.ok_or_else(|| LogError::invalid(path, format!("no attachment `{name}`")))
}

/// The messages of `topic`, in file order, decoded as `T`: `(log_time_ns, T)`.
/// A truncated file yields its readable messages, then one error.
pub fn read_messages<T: DeserializeOwned>(
    path: &Path,
    topic: &str,
) -> Result<TopicMessages<T>, LogError> {
    let file = open(path)?;
    let bytes = file
        .metadata()
        .map_err(|e| LogError::io(path, "cannot read", e))?
        .len();
    let records = LinearRecords::open(file, bytes, |o| o)
        .map_err(|e| LogError::io(path, "cannot read", e))?;
    Ok(TopicMessages {
        records,
        channels: BTreeMap::new(),
        done: false,
        topic: topic.into(),
        path: path.into(),
        _t: PhantomData,
    })
}

/// Iterator of [`read_messages`]: the `mcap` reader's records, parsed by the
/// guarded `parse_record` (the crate's own message reader panics on a short
/// attachment).
pub struct TopicMessages<T> {
    records: LinearRecords<File>,
    /// Topic of each channel id seen.
    channels: BTreeMap<u16, String>,
    done: bool,
    topic: String,
    path: PathBuf,
    _t: PhantomData<T>,
}

impl<T: DeserializeOwned> TopicMessages<T> {
    /// The last item: the damage, or the reader's error.
    fn fail(&mut self, e: Option<mcap::McapError>) -> Option<Result<(u64, T), LogError>> {
        self.done = true;
        match (e, self.records.violation()) {
            (None | Some(mcap::McapError::UnexpectedEof), Some(v)) => {
                Some(Err(LogError::invalid(&self.path, v.to_string())))
            }
            (Some(e), _) => Some(Err(LogError::mcap(&self.path, "cannot read a message", e))),
            (None, None) => None,
        }
    }
}

impl<T: DeserializeOwned> Iterator for TopicMessages<T> {
    type Item = Result<(u64, T), LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let channels = &mut self.channels;
        let topic = &self.topic;
        let next = self.records.next_with(|record| match record {
            Record::Channel(c) => {
                channels.insert(c.id, c.topic);
                None
            }
            Record::Message { header, data } if channels.get(&header.channel_id) == Some(topic) => {
                Some((header.log_time, serde_json::from_slice::<T>(&data)))
            }
            _ => None,
        });
        match next {
            None => self.fail(None),
            Some(Err(LinearStop::Reader(e))) => self.fail(Some(e)),
            Some(Err(LinearStop::Io(e))) => {
                self.done = true;
                Some(Err(LogError::io(&self.path, "cannot read", e)))
            }
            Some(Err(LinearStop::Parse(e))) => {
                self.done = true;
                Some(Err(LogError::mcap(&self.path, "cannot read a message", e)))
            }
            Some(Ok((log_time, message))) => Some(message.map(|t| (log_time, t)).map_err(
                |source| LogError::Json {
                    path: self.path.clone(),
                    topic: self.topic.clone(),
                    source,
                },
            )),
        }
    }
}

fn read_library(path: &Path, file: &mut File) -> Result<String, LogError> {
    let mut library = String::new();
    file.seek(SeekFrom::Start(0))
        .map_err(|e| LogError::io(path, "cannot seek", e))?;
    scan_records(&mut *file, path, |rec| {
        if let Record::Header(h) = rec {
            library = h.library;
        }
        Ok(false)
    })?;
    Ok(library)
}

fn info_from_summary(
    path: &Path,
    file: &mut File,
    s: &SummarySection,
) -> Result<LogInfo, LogError> {
    let metadata = metadata_records(file, s).map_err(|e| match e {
        IndexError::Io {
            offset,
            length,
            source,
        } => span_error(path, offset, length, source),
        IndexError::NotMetadata(name) => LogError::invalid(
            path,
            format!("the index of metadata `{name}` does not point to a metadata record"),
        ),
    })?;
    let counts = s.stats.as_ref().map(|st| &st.channel_message_counts);
    let channels = s
        .channels
        .iter()
        .map(|c| channel_info(c, counts.and_then(|n| n.get(&c.id)).copied().unwrap_or(0)))
        .collect();
    let stats = s.stats.as_ref();
    Ok(LogInfo {
        path: path.into(),
        library: read_library(path, file)?,
        finished_file: true,
        status: LogStatus::Unfinished,
        summary: None,
        metadata,
        attachments: s
            .attachment_indexes
            .iter()
            .map(|a| a.name.clone())
            .collect(),
        channels,
        messages: stats.map_or(0, |st| st.message_count),
        time_range_ns: stats
            .filter(|st| st.message_count > 0)
            .map(|st| (st.message_start_time, st.message_end_time)),
    })
}

fn channel_info(c: &mcap::Channel<'_>, messages: u64) -> ChannelInfo {
    ChannelInfo {
        topic: c.topic.clone(),
        schema_name: c
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default(),
        schema_encoding: c
            .schema
            .as_ref()
            .map(|s| s.encoding.clone())
            .unwrap_or_default(),
        schema: c
            .schema
            .as_ref()
            .map(|s| String::from_utf8_lossy(&s.data).into_owned())
            .unwrap_or_default(),
        message_encoding: c.message_encoding.clone(),
        messages,
    }
}

fn info_from_scan(path: &Path, mut file: File) -> Result<LogInfo, LogError> {
    file.seek(SeekFrom::Start(0))
        .map_err(|e| LogError::io(path, "cannot seek", e))?;
    let mut info = LogInfo {
        path: path.into(),
        library: String::new(),
        finished_file: false,
        status: LogStatus::Unfinished,
        summary: None,
        metadata: BTreeMap::new(),
        attachments: Vec::new(),
        channels: Vec::new(),
        messages: 0,
        time_range_ns: None,
    };
    let mut schemas: BTreeMap<u16, (String, String, String)> = BTreeMap::new();
    let mut channel_ids: BTreeMap<u16, usize> = BTreeMap::new();
    scan_records(file, path, |rec| {
        match rec {
            Record::Header(h) => info.library = h.library,
            Record::Metadata(m) => {
                info.metadata.insert(m.name, m.metadata);
            }
            Record::Attachment { header, .. } => info.attachments.push(header.name),
            Record::Schema { header, data } => {
                schemas.insert(
                    header.id,
                    (
                        header.name,
                        header.encoding,
                        String::from_utf8_lossy(&data).into_owned(),
                    ),
                );
            }
            Record::Channel(c) => {
                if let std::collections::btree_map::Entry::Vacant(slot) = channel_ids.entry(c.id) {
                    let (name, encoding, text) =
                        schemas.get(&c.schema_id).cloned().unwrap_or_default();
                    slot.insert(info.channels.len());
                    info.channels.push(ChannelInfo {
                        topic: c.topic,
                        schema_name: name,
                        schema_encoding: encoding,
                        schema: text,
                        message_encoding: c.message_encoding,
                        messages: 0,
                    });
                }
            }
            Record::Message { header, .. } => {
                info.messages += 1;
                if let Some(&i) = channel_ids.get(&header.channel_id) {
                    info.channels[i].messages += 1;
                }
                let t = header.log_time;
                info.time_range_ns = Some(
                    info.time_range_ns
                        .map_or((t, t), |(a, b)| (a.min(t), b.max(t))),
                );
            }
            Record::DataEnd(_) => return Ok(false),
            _ => {}
        }
        Ok(true)
    })?;
    Ok(info)
}

/// Why a linear scan ended before the end of the data section.
pub type ScanStop = Option<StopReason>;

/// What stopped a linear scan early.
#[derive(Debug)]
pub enum StopReason {
    /// The `mcap` reader's complaint (a truncated file ends with `UnexpectedEof`).
    Mcap(mcap::McapError),
    /// A length field that cannot be true (`mcap_records::framing::check_framing`).
    Damaged(bounds::Violation),
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Mcap(e) => e.fmt(f),
            Self::Damaged(v) => v.fmt(f),
        }
    }
}

/// Reads the records of an MCAP stream in file order, decompressing each chunk
/// only after checking its CRC, and hands them to `f` (which returns false to
/// stop). Returns `Ok(None)` at the end of the stream, `Ok(Some(e))` at the
/// first record that cannot be read (a truncated file ends like this, a
/// damaged length field too: see [`bounds`]), and an error if the stream is
/// not MCAP at all or `f` fails.
pub(crate) fn scan_records<R: Read + Seek>(
    mut src: R,
    path: &Path,
    mut f: impl FnMut(Record<'_>) -> Result<bool, LogError>,
) -> Result<ScanStop, LogError> {
    let bytes = src
        .seek(SeekFrom::End(0))
        .map_err(|e| LogError::io(path, "cannot seek", e))?;
    let mut records = LinearRecords::open(src, bytes, |o| {
        o.with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
    })
    .map_err(|e| LogError::io(path, "cannot read", e))?;
    let mut seen_record = false;
    let end = records.next_with(|record| {
        seen_record = true;
        let stop_after = record.opcode() == op::FOOTER;
        match f(record) {
            Ok(true) if !stop_after => None,
            other => Some(other),
        }
    });
    let damaged = |e: Option<mcap::McapError>| match (e, records.violation()) {
        (None | Some(mcap::McapError::UnexpectedEof), Some(v)) => {
            Some(StopReason::Damaged(v.clone()))
        }
        (e, _) => e.map(StopReason::Mcap),
    };
    match end {
        None => Ok(damaged(None)),
        Some(Ok(done)) => done.map(|_| None),
        Some(Err(LinearStop::Io(e))) => Err(LogError::io(path, "cannot read", e)),
        Some(Err(LinearStop::Parse(e))) => Ok(Some(StopReason::Mcap(e))),
        Some(Err(LinearStop::Reader(mcap::McapError::BadMagic))) if !seen_record => Err(
            LogError::invalid(path, "not an MCAP file (bad magic bytes at the start)"),
        ),
        Some(Err(LinearStop::Reader(e))) if !seen_record => {
            let why = damaged(Some(e)).map_or_else(String::new, |r| r.to_string());
            Err(LogError::invalid(
                path,
                format!("not a readable MCAP file: {why}"),
            ))
        }
        Some(Err(LinearStop::Reader(e))) => Ok(damaged(Some(e))),
    }
}

/// What `railvti analyze` needs of a finished log, from its summary section
/// alone (see [`read_finished`]).
#[derive(Debug, Default)]
pub struct Finished {
    /// The file's size.
    pub bytes: u64,
    /// Messages in the file (the statistics record).
    pub messages: u64,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

/// A finished log's message count and metadata, read from its summary section
/// without touching its chunks, or `None` if the file has no sound summary
/// section with statistics, a metadata index points to anything but the
/// metadata record it names, or the file cannot be read (a killed run's
/// `.partial`, damage: the caller then reads the whole file, which names the
/// problem).
pub fn read_finished(path: &Path) -> Option<Finished> {
    let file = File::open(path).ok()?;
    let bytes = file.metadata().ok()?.len();
    finished_from(file, bytes)
}

/// [`read_finished`] of a source of `bytes` bytes.
pub fn finished_from(mut file: impl Read + Seek, bytes: u64) -> Option<Finished> {
    let summary = summary_section(&mut file, bytes)?;
    Some(Finished {
        bytes,
        messages: summary.stats.as_ref()?.message_count,
        metadata: metadata_records(&mut file, &summary).ok()?,
    })
}

/// What the summary section of a finished log says. The one reader of it, for
/// [`read_info`], [`read_attachment`] and [`read_finished`], on the record
/// source's summary section and frames (`crate::mcap_records`) rather than the
/// `mcap` crate's summary reader, which checks no CRC, reads a summary of any
/// size and parses every record with the parser that panics on a short
/// attachment (see [`super::parse`]).
pub(crate) struct SummarySection {
    /// Where the summary section starts (where the data section ends).
    summary_start: u64,
    /// The statistics record, if any.
    stats: Option<Statistics>,
    /// Channels, with their schemas, in id order.
    channels: Vec<Arc<mcap::Channel<'static>>>,
    /// Where each metadata record is.
    metadata_indexes: Vec<MetadataIndex>,
    /// Where each attachment is.
    attachment_indexes: Vec<AttachmentIndex>,
}

/// Records that may only be in the data section.
const DATA_SECTION_ONLY: [u8; 8] = [
    op::HEADER,
    op::FOOTER,
    op::MESSAGE,
    op::CHUNK,
    op::MESSAGE_INDEX,
    op::ATTACHMENT,
    op::METADATA,
    op::DATA_END,
];
/// The summary section of a source of `bytes` bytes, or `None` if it ends
/// with no sound footer and summary section: the footer must be whole, the
/// section within the file and at most 64 MiB, its CRC (when not 0) right
/// ([`summary_bytes`]), its records fill it exactly, are of the kinds a summary
/// section holds and parse (through the guarded parser), and its schemas and
/// channels agree as the `mcap` crate requires.
/// Only statistics, schemas, channels and metadata and attachment indexes
/// are parsed; the chunks are not looked at.
pub(crate) fn summary_section(file: &mut (impl Read + Seek), bytes: u64) -> Option<SummarySection> {
    let summary = summary_bytes(file, bytes).ok()?;
    let summary_start = summary.start;
    let mut section = SummarySection {
        summary_start,
        stats: None,
        channels: Vec::new(),
        metadata_indexes: Vec::new(),
        attachment_indexes: Vec::new(),
    };
    let mut channels = ChannelAccumulator::default();
    let mut channel_ids = BTreeSet::new();
    for frame in frames(&summary.bytes) {
        let (opcode, body) = frame.ok().map(|f| (f.opcode, f.body))?;
        // A record of the data section has no place here (MCAP spec); of the
        // others, only the kinds needed are parsed (and only as what they say
        // they are): chunk indexes, summary offsets and custom records are not.
        if DATA_SECTION_ONLY.contains(&opcode) {
            return None;
        }
        if ![
            op::STATISTICS,
            op::METADATA_INDEX,
            op::ATTACHMENT_INDEX,
            op::SCHEMA,
            op::CHANNEL,
        ]
        .contains(&opcode)
        {
            continue;
        }
        match parse_record(opcode, body).ok()? {
            Record::Statistics(s) => section.stats = Some(s),
            Record::MetadataIndex(i) => section.metadata_indexes.push(i),
            Record::AttachmentIndex(i) => section.attachment_indexes.push(i),
            Record::Schema { header, data } => {
                channels.add_schema_from_slice(header, &data).ok()?
            }
            Record::Channel(c) => {
                channel_ids.insert(c.id);
                channels.add_channel(c).ok()?;
            }
            _ => return None,
        }
    }
    section.channels = channel_ids
        .into_iter()
        .filter_map(|id| channels.get(id))
        .collect();
    Some(section)
}

/// Why a metadata index could not be followed.
enum IndexError {
    /// Reading the record failed.
    Io {
        /// Where the record is.
        offset: u64,
        /// Its length.
        length: u64,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The index (of this name) points outside the data section or to
    /// anything but the one metadata record of its name.
    NotMetadata(String),
}

/// The metadata records the summary section's indexes point to, by name.
fn metadata_records(
    file: &mut (impl Read + Seek),
    s: &SummarySection,
) -> Result<BTreeMap<String, BTreeMap<String, String>>, IndexError> {
    let mut metadata = BTreeMap::new();
    for index in &s.metadata_indexes {
        let body = indexed_record(file, s, index.offset, index.length, op::METADATA).map_err(
            |source| IndexError::Io {
                offset: index.offset,
                length: index.length,
                source,
            },
        )?;
        match body.as_deref().map(|b| parse_record(op::METADATA, b)) {
            Some(Ok(Record::Metadata(m))) if m.name == index.name => {
                metadata.insert(m.name, m.metadata);
            }
            _ => return Err(IndexError::NotMetadata(index.name.clone())),
        }
    }
    Ok(metadata)
}

/// The body of the record an index points to: `Ok(None)` unless the span
/// (`offset`, `length`) lies in the data section and holds exactly one record
/// of kind `opcode`.
fn indexed_record(
    file: &mut (impl Read + Seek),
    s: &SummarySection,
    offset: u64,
    length: u64,
    opcode: u8,
) -> std::io::Result<Option<Vec<u8>>> {
    let Some(end) = offset.checked_add(length) else {
        return Ok(None);
    };
    let Ok(len) = usize::try_from(length) else {
        return Ok(None);
    };
    if offset < 8 || end > s.summary_start {
        return Ok(None);
    }
    let mut record = vec![0u8; len];
    file.seek(SeekFrom::Start(offset))?;
    file.read_exact(&mut record)?;
    if only_record(&record).is_none_or(|r| r.opcode != opcode) {
        return Ok(None);
    }
    record.drain(..9);
    Ok(Some(record))
}

fn span_error(path: &Path, offset: u64, length: u64, e: std::io::Error) -> LogError {
    LogError::io(
        path,
        format!("cannot read {length} bytes at offset {offset}"),
        e,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LogOptions, McapObserver, ScenarioSource};
    use railvti_core::{Model, Scenario, simulate};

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
        // The summary section says what a pass over the whole file finds.
        let info = read_info(&path).unwrap();
        let scan = info_from_scan(&path, File::open(&path).unwrap()).unwrap();
        assert!(info.finished_file && !scan.finished_file);
        assert_eq!(info.channels, scan.channels);
        assert_eq!(info.metadata, scan.metadata);
        assert_eq!(info.attachments, scan.attachments);
        assert_eq!(info.library, scan.library);
        assert_eq!(
            (info.messages, info.time_range_ns),
            (scan.messages, scan.time_range_ns)
        );
        assert_eq!(f.metadata, info.metadata);
        let scenario = read_attachment(&path, metadata::SCENARIO_RESOLVED).unwrap();
        assert!(!scenario.is_empty());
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
        // The `mcap` crate's summary reader, which `read_info` used, panics here.
        let info = read_info(&path).unwrap();
        assert!(!info.finished_file);
        assert!(read_attachment(&path, "x").is_err());
        let _ = std::fs::remove_file(&path);
    }
}
