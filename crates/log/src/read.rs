//! Reading railvti logs back: what a file says about its run (status, summary,
//! scenario, channels) and the messages of one channel, decoded into the types
//! of [`super::messages`]. A finished file is read through its summary section
//! (no chunk is decompressed); an unfinished `.partial` by one linear pass.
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

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, ErrorKind, Read, Seek, SeekFrom};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use mcap::records::{Record, op};
use mcap::sans_io::{
    LinearReadEvent, LinearReader, LinearReaderOptions, SummaryReadEvent, SummaryReader,
    SummaryReaderOptions,
};
use serde::de::DeserializeOwned;

use super::error::LogError;
use super::metadata;
use railvti_core::scenario::Scenario;
use railvti_core::summary::Summary;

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
    // no footer: an unfinished file, read it linearly
    let summary = read_summary_section(&mut file).unwrap_or_default();
    let mut info = match summary {
        Some(s) => info_from_summary(path, &mut file, &s)?,
        None => info_from_scan(path, file)?,
    };
    if let Some(m) = info.metadata.get(metadata::SUMMARY) {
        let s = metadata::summary_from_metadata(m).map_err(|e| {
            LogError::invalid(path, format!("bad {} metadata: {e}", metadata::SUMMARY))
        })?;
        info.status = match s.status.as_str() {
            "complete" => LogStatus::Complete,
            "interrupted" => LogStatus::Interrupted,
            "diverged" => LogStatus::Diverged,
            other => {
                return Err(LogError::invalid(
                    path,
                    format!(
                        "{} has status `{other}`; expected complete, interrupted or diverged",
                        metadata::SUMMARY
                    ),
                ));
            }
        };
        info.summary = Some(s);
    } else if info.metadata.contains_key(metadata::RECOVERY) {
        info.status = LogStatus::Recovered;
    }
    Ok(info)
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
    if let Ok(Some(summary)) = read_summary_section(&mut file) {
        let Some(idx) = summary.attachment_indexes.iter().find(|a| a.name == name) else {
            return Err(LogError::invalid(path, format!("no attachment `{name}`")));
        };
        let buf = read_span(path, &mut file, idx.offset, idx.length)?;
        if let Some(Ok(Record::Attachment { data, .. })) =
            mcap::read::LinearReader::sans_magic(&buf).next()
        {
            return Ok(data.into_owned());
        }
        return Err(LogError::invalid(
            path,
            format!("the attachment index of `{name}` does not point to an attachment"),
        ));
    }
    let mut found = None;
    scan_records(BufReader::new(open(path)?), path, |rec| {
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
    Ok(TopicMessages {
        inner: mcap::io::MessageReader::new(BufReader::new(open(path)?)),
        topic: topic.into(),
        path: path.into(),
        _t: PhantomData,
    })
}

/// Iterator of [`read_messages`].
pub struct TopicMessages<T> {
    inner: mcap::io::MessageReader<BufReader<File>>,
    topic: String,
    path: PathBuf,
    _t: PhantomData<T>,
}

impl<T: DeserializeOwned> Iterator for TopicMessages<T> {
    type Item = Result<(u64, T), LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let m = match self.inner.next()? {
                Ok(m) => m,
                Err(e) => return Some(Err(LogError::mcap(&self.path, "cannot read a message", e))),
            };
            if m.channel.topic != self.topic {
                continue;
            }
            return Some(
                serde_json::from_slice(&m.data)
                    .map(|t| (m.log_time, t))
                    .map_err(|source| LogError::Json {
                        path: self.path.clone(),
                        topic: self.topic.clone(),
                        source,
                    }),
            );
        }
    }
}

/// The summary section of a finished file (None if it has none); an error if
/// the file has no valid footer (e.g. a `.partial`).
fn read_summary_section(file: &mut File) -> Result<Option<mcap::Summary>, mcap::McapError> {
    let size = file.metadata()?.len();
    file.seek(SeekFrom::Start(0))?;
    let mut r =
        SummaryReader::new_with_options(SummaryReaderOptions::default().with_file_size(size));
    while let Some(event) = r.next_event() {
        match event? {
            SummaryReadEvent::ReadRequest(n) => {
                let got = read_retrying(file, r.insert(n))?;
                r.notify_read(got);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let pos = file.seek(to)?;
                r.notify_seeked(pos);
            }
        }
    }
    Ok(r.finish())
}

fn read_retrying(src: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    loop {
        match src.read(buf) {
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            other => return other,
        }
    }
}

fn read_span(path: &Path, file: &mut File, offset: u64, length: u64) -> Result<Vec<u8>, LogError> {
    let len = usize::try_from(length)
        .map_err(|_| LogError::invalid(path, "a record is larger than memory"))?;
    let mut buf = vec![0; len];
    file.seek(SeekFrom::Start(offset))
        .and_then(|_| file.read_exact(&mut buf))
        .map_err(|e| {
            LogError::io(
                path,
                format!("cannot read {length} bytes at offset {offset}"),
                e,
            )
        })?;
    Ok(buf)
}

fn read_library(path: &Path, file: &mut File) -> Result<String, LogError> {
    let mut library = String::new();
    file.seek(SeekFrom::Start(0))
        .map_err(|e| LogError::io(path, "cannot seek", e))?;
    scan_records(BufReader::new(file.take(64 * 1024)), path, |rec| {
        if let Record::Header(h) = rec {
            library = h.library;
        }
        Ok(false)
    })?;
    Ok(library)
}

fn info_from_summary(path: &Path, file: &mut File, s: &mcap::Summary) -> Result<LogInfo, LogError> {
    let mut metadata = BTreeMap::new();
    for idx in &s.metadata_indexes {
        let buf = read_span(path, file, idx.offset, idx.length)?;
        match mcap::read::LinearReader::sans_magic(&buf).next() {
            Some(Ok(Record::Metadata(m))) => {
                metadata.insert(m.name, m.metadata);
            }
            _ => {
                return Err(LogError::invalid(
                    path,
                    format!(
                        "the index of metadata `{}` does not point to a metadata record",
                        idx.name
                    ),
                ));
            }
        }
    }
    let counts = s
        .stats
        .as_ref()
        .map(|st| st.channel_message_counts.clone())
        .unwrap_or_default();
    let mut ids: Vec<u16> = s.channels.keys().copied().collect();
    ids.sort_unstable();
    let channels = ids
        .iter()
        .map(|id| {
            let c = &s.channels[id];
            channel_info(c, counts.get(id).copied().unwrap_or(0))
        })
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
    scan_records(BufReader::new(file), path, |rec| {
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
pub type ScanStop = Option<mcap::McapError>;

/// Reads the records of an MCAP stream in file order, decompressing each chunk
/// only after checking its CRC, and hands them to `f` (which returns false to
/// stop). Returns `Ok(None)` at the end of the stream, `Ok(Some(e))` at the
/// first record that cannot be read (a truncated file ends like this), and an
/// error if the stream is not MCAP at all or `f` fails.
pub(crate) fn scan_records<R: Read>(
    mut src: R,
    path: &Path,
    mut f: impl FnMut(Record<'_>) -> Result<bool, LogError>,
) -> Result<ScanStop, LogError> {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true),
    );
    let mut seen_record = false;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(n)) => {
                let got = read_retrying(&mut src, reader.insert(n))
                    .map_err(|e| LogError::io(path, "cannot read", e))?;
                reader.notify_read(got);
            }
            Ok(LinearReadEvent::Record { opcode, data }) => {
                seen_record = true;
                let record = match super::parse::parse_record(opcode, data) {
                    Ok(r) => r,
                    Err(e) => return Ok(Some(e)),
                };
                let stop_after = opcode == op::FOOTER;
                if !f(record)? || stop_after {
                    return Ok(None);
                }
            }
            Err(mcap::McapError::BadMagic) if !seen_record => {
                return Err(LogError::invalid(
                    path,
                    "not an MCAP file (bad magic bytes at the start)",
                ));
            }
            Err(e) if !seen_record => {
                return Err(LogError::invalid(
                    path,
                    format!("not a readable MCAP file: {e}"),
                ));
            }
            Err(e) => return Ok(Some(e)),
        }
    }
    Ok(None)
}
