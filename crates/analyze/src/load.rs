//! Reads one MCAP log into polars: one [`DataFrame`] per JSON channel, from
//! the log crate's tables ([`railvti_log::tables`], which defines the
//! columns: see its `flatten`), and the metadata records by name.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use polars::prelude::DataFrame;
use railvti_log::tables::{self, ReadError};

use super::error::AnalyzeError;
use super::table::frame;

pub use railvti_log::peaks::fields::LOG_TIME_COLUMN;
pub use railvti_log::tables::{ChannelFilter, Damage};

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

impl From<ReadError> for AnalyzeError {
    fn from(e: ReadError) -> Self {
        match e {
            ReadError::NotMcap { path, reason } => AnalyzeError::NotMcap { path, reason },
            ReadError::Io(e) => AnalyzeError::Io(e),
            ReadError::BadMessage {
                path,
                topic,
                index,
                reason,
            } => AnalyzeError::BadMessage {
                path,
                topic,
                index,
                reason,
            },
        }
    }
}

/// Reads `path` ([`tables::read_log`]) into polars. Errors: the file cannot
/// be opened, does not start like an MCAP file, or holds a message that is
/// not valid JSON on a decoded channel.
pub fn read_log(path: &Path, filter: &ChannelFilter) -> Result<RunLog, AnalyzeError> {
    let log = tables::read_log(path, filter)?;
    let mut channels = BTreeMap::new();
    for (topic, c) in log.channels {
        let what = format!("{} channel `{topic}`", path.display());
        channels.insert(
            topic,
            ChannelTable {
                schema: c.schema,
                messages: c.messages,
                frame: frame(c.table, &what)?,
            },
        );
    }
    Ok(RunLog {
        path: log.path,
        bytes: log.bytes,
        metadata: log.metadata,
        channels,
        skipped: log.skipped,
        messages: log.messages,
        damage: log.damage,
    })
}
