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

/// Registers `channels` with `writer` (a schema and a channel each, in
/// order); their MCAP channel ids.
pub(crate) fn add_channels<W: std::io::Write + std::io::Seek>(
    writer: &mut mcap::Writer<W>,
    channels: &[FileChannel],
) -> Result<Vec<u16>, (&'static str, mcap::McapError)> {
    let mut ids = Vec::with_capacity(channels.len());
    for c in channels {
        let schema = writer
            .add_schema(
                c.schema_name,
                crate::channels::SCHEMA_ENCODING,
                c.schema_text().as_bytes(),
            )
            .map_err(|e| ("cannot add a schema", e))?;
        let id = writer
            .add_channel(
                schema,
                c.topic,
                crate::channels::MESSAGE_ENCODING,
                &std::collections::BTreeMap::new(),
            )
            .map_err(|e| ("cannot add a channel", e))?;
        ids.push(id);
    }
    Ok(ids)
}

/// Writes `messages` (index into `ids`, log time, JSON bytes), each
/// channel's sequence counted from 0, and finishes the file.
pub(crate) fn write_messages<W: std::io::Write + std::io::Seek>(
    writer: &mut mcap::Writer<W>,
    ids: &[u16],
    messages: &[(usize, u64, Vec<u8>)],
) -> Result<(), (&'static str, mcap::McapError)> {
    let mut sequence = vec![0u32; ids.len()];
    for (c, log_time, data) in messages {
        let header = mcap::records::MessageHeader {
            channel_id: ids[*c],
            sequence: sequence[*c],
            log_time: *log_time,
            publish_time: *log_time,
        };
        sequence[*c] += 1;
        writer
            .write_to_known_channel(&header, data)
            .map_err(|e| ("cannot write a message", e))?;
    }
    writer
        .finish()
        .map(|_| ())
        .map_err(|e| ("cannot finish the MCAP file", e))
}

/// The channel table and the field tables of `channels`, for a README
/// section after its introduction.
pub(crate) fn channel_tables(channels: &[FileChannel]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("| channel | schema | messages | what |\n|---|---|---|---|\n");
    for c in channels {
        let _ = writeln!(
            s,
            "| `{}` | `{}` | {} | {} |",
            c.topic, c.schema_name, c.messages, c.what
        );
    }
    for c in channels {
        if let Some(section) = c.message_section() {
            let _ = write!(s, "\n{section}");
        }
    }
    s
}

/// `text` (a README) with its section `name` replaced by `section`; where it
/// has none yet, the section is added at the end, between its markers.
pub(crate) fn regenerate_section(text: &str, name: &str, section: &str) -> String {
    if let Some(fresh) = docs::splice(text, name, section) {
        return fresh;
    }
    let text = text.trim_end();
    format!("{text}\n\n<!-- generated:{name} -->\n\n{section}\n<!-- end:{name} -->\n")
}
