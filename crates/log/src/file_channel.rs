//! A channel of a log file of its own (not a run log: `receptance.mcap`,
//! `degradation.mcap`): its topic, schema (derived from its message type),
//! how many messages, and a docs line, from which the writer, the schema
//! files and the README's section of that log derive.

use crate::channels::{ChannelDef, Schema, docs};
use crate::rates::Rate;

/// The definition of one channel of a log file of its own.
#[derive(Clone, Copy)]
pub struct FileChannel {
    /// MCAP topic.
    pub topic: &'static str,
    /// MCAP schema name (`railvti.<Type>`), the `title` of its schema and
    /// the stem of its file in `schemas/`.
    pub schema_name: &'static str,
    /// JSON Schema, derived from the message type (the file
    /// `schemas/<schema_name>.json`).
    pub schema: Schema,
    /// How many messages and at which log time, for the docs.
    pub messages: &'static str,
    /// What it holds, one line for the channel table of the docs.
    pub what: &'static str,
}

impl FileChannel {
    /// The schema's file name in `schemas/`.
    pub fn schema_file(&self) -> String {
        format!("{}.json", self.schema_name)
    }

    /// The text of its JSON Schema, as the log embeds it.
    pub fn schema_text(&self) -> String {
        self.schema.text(self.schema_name)
    }

    /// Its field table, rendered by the run registry's docs
    /// ([`docs::message_section`]), with the rate line replaced by the count
    /// of messages: the channel is only dressed as a [`ChannelDef`] for that
    /// (its recorder is borrowed and never called).
    pub(crate) fn message_section(&self) -> Option<String> {
        let dressed = ChannelDef {
            topic: self.topic,
            schema_name: self.schema_name,
            schema: self.schema,
            rate: Rate::AtEnd,
            what: self.what,
            ..crate::channels::CHANNELS[0]
        };
        let s = docs::message_section(&dressed)?;
        let start = s.find("\n\nRate: ")? + 2;
        let end = start + s[start..].find("\n\n")?;
        Some(format!(
            "{}Messages: {}.{}",
            &s[..start],
            self.messages,
            &s[end..]
        ))
    }
}

impl std::fmt::Debug for FileChannel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FileChannel")
            .field("topic", &self.topic)
            .field("schema_name", &self.schema_name)
            .finish_non_exhaustive()
    }
}
