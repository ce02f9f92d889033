//! Reads one MCAP log into polars: the log crate's tables
//! ([`railvti_log::tables`], which defines the columns: see its `flatten`),
//! one [`DataFrame`] per JSON channel, and the metadata records by name.

use std::path::Path;

use polars::prelude::DataFrame;
use railvti_log::tables;

use super::error::AnalyzeError;
use super::table::frame;

pub use railvti_log::peaks::fields::LOG_TIME_COLUMN;
pub use railvti_log::tables::{ChannelFilter, Damage};

/// One decoded channel, its rows a polars frame.
pub type ChannelTable = tables::ChannelTable<DataFrame>;

/// One log, read: [`tables::LogTables`] with polars frames
/// (`log.table(topic)` is a channel's frame).
pub type RunLog = tables::LogTables<DataFrame>;

/// Reads `path` ([`tables::read_log`]) into polars. Errors: the file cannot
/// be opened, does not start like an MCAP file, or holds a message that is
/// not valid JSON on a decoded channel.
pub fn read_log(path: &Path, filter: &ChannelFilter) -> Result<RunLog, AnalyzeError> {
    tables::read_log(path, filter)?
        .try_map(|topic, table| frame(table, &format!("{} channel `{topic}`", path.display())))
}
