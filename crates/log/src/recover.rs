//! `railvti recover`: rewrites what is readable of a killed run's `.partial`
//! log into a valid, indexed MCAP file. Every chunk that was completely written
//! (and passes its CRC) is kept with its schemas, channels and messages, as are
//! the metadata and attachments before it; reading stops at the first record
//! that is cut off. A `railvti.recovery` metadata record says what was kept.
//! The run's `railvti.summary` is kept when it reads back (the writer puts it
//! after the last message, so the run's whole data came with it: a run killed
//! between writing it and renaming the file recovers as `complete`); a damaged
//! one is left out, and the recovery record names the fault.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use mcap::records::{Metadata, Record};
use mcap::{Attachment, WriteOptions, Writer};

use super::error::LogError;
use super::metadata;
use super::output::{OutputFile, RECOVERING_SUFFIX};
use super::read::{run_summary, scan_records};

/// What `recover` kept.
#[derive(Clone, Debug)]
pub struct Recovery {
    /// The recovered file.
    pub output: PathBuf,
    /// Messages kept.
    pub messages: u64,
    /// Log time (ns) of the last message kept.
    pub last_log_time_ns: Option<u64>,
    /// Why reading stopped (None: the input ended cleanly).
    pub stopped_at: Option<String>,
}

/// Whether `input` can be recovered from: a file that exists (not a folder).
pub fn check_input(input: &Path) -> Result<(), LogError> {
    if input.is_dir() {
        return Err(LogError::invalid(
            input,
            "is a directory; expected the .partial log of a killed run",
        ));
    }
    if !input.exists() {
        return Err(LogError::invalid(input, "does not exist"));
    }
    Ok(())
}

/// Recovers `input` into `output` (refusing to replace an existing `output`
/// unless `force`). The input is left as it is.
pub fn recover(input: &Path, output: &Path, force: bool) -> Result<Recovery, LogError> {
    check_input(input)?;
    if input == output {
        return Err(LogError::invalid(
            output,
            "the recovered file must differ from the input",
        ));
    }
    // A run still writing its .partial: recovering now would miss its end.
    if super::output::is_locked(input)? {
        return Err(LogError::InUse { path: input.into() });
    }
    let open = || File::open(input).map_err(|e| LogError::io(input, "cannot open", e));
    let mut library = String::new();
    scan_records(open()?, input, |rec| {
        if let Record::Header(h) = rec {
            library = h.library;
        }
        Ok(false)
    })?;
    let (out, sink) = OutputFile::create_with_suffix(output, force, RECOVERING_SUFFIX)?;
    let partial = out.partial().to_path_buf();
    match rewrite(input, &partial, open()?, sink, &library) {
        Ok((sink, mut recovery)) => {
            recovery.output = out.commit(sink)?;
            Ok(recovery)
        }
        Err(e) => {
            let _ = out.discard();
            Err(e)
        }
    }
}

fn rewrite(
    input: &Path,
    partial: &Path,
    src: File,
    sink: std::io::BufWriter<File>,
    library: &str,
) -> Result<(std::io::BufWriter<File>, Recovery), LogError> {
    let werr = |action: &'static str| move |e| LogError::mcap(partial, action, e);
    let opts = WriteOptions::new()
        .library(if library.is_empty() {
            super::writer::library()
        } else {
            library.to_string()
        })
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1)
        .compression_threads(0);
    let mut writer =
        Writer::with_options(sink, opts).map_err(werr("cannot start the MCAP file"))?;
    let mut messages = 0u64;
    let mut last = None;
    let mut dropped_summary = None;
    let stop = scan_records(src, input, |rec| {
        match rec {
            Record::Schema { header, data } => {
                writer
                    .add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                    .map_err(werr("cannot copy a schema"))?;
            }
            Record::Channel(c) => {
                writer
                    .add_channel_with_id(
                        c.id,
                        c.schema_id,
                        &c.topic,
                        &c.message_encoding,
                        &c.metadata,
                    )
                    .map_err(werr("cannot copy a channel"))?;
            }
            Record::Message { header, data } => {
                writer
                    .write_to_known_channel(&header, &data)
                    .map_err(werr("cannot copy a message"))?;
                messages += 1;
                last = Some(header.log_time);
            }
            // A summary that does not read back would make the recovered
            // log unreadable: it is left out, and the recovery record says why.
            Record::Metadata(m)
                if m.name == metadata::SUMMARY && run_summary(&m.metadata).is_err() =>
            {
                dropped_summary = run_summary(&m.metadata).err();
            }
            Record::Metadata(m) => writer
                .write_metadata(&m)
                .map_err(werr("cannot copy metadata"))?,
            Record::Attachment { header, data, .. } => writer
                .attach(&Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name,
                    media_type: header.media_type,
                    data,
                })
                .map_err(werr("cannot copy an attachment"))?,
            Record::DataEnd(_) => return Ok(false),
            _ => {}
        }
        Ok(true)
    })?;
    let stopped_at = stop.map(|e| e.to_string());
    let (_, now) = metadata::now_utc();
    let mut m = BTreeMap::new();
    m.insert("source".to_string(), input.display().to_string());
    m.insert("program".to_string(), super::writer::library());
    m.insert("recovered_at_utc".to_string(), now);
    m.insert("messages".to_string(), messages.to_string());
    m.insert(
        "last_log_time_ns".to_string(),
        last.map_or_else(String::new, |t| t.to_string()),
    );
    m.insert(
        "stopped_at".to_string(),
        stopped_at
            .clone()
            .unwrap_or_else(|| "end of the data section".into()),
    );
    if let Some(why) = dropped_summary {
        m.insert("dropped_summary".to_string(), why);
    }
    writer
        .write_metadata(&Metadata {
            name: metadata::RECOVERY.into(),
            metadata: m,
        })
        .map_err(werr("cannot write the recovery metadata"))?;
    writer
        .finish()
        .map_err(werr("cannot finish the MCAP file"))?;
    Ok((
        writer.into_inner(),
        Recovery {
            output: PathBuf::new(),
            messages,
            last_log_time_ns: last,
            stopped_at,
        },
    ))
}
