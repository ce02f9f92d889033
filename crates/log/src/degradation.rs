//! The degradation log: `railvti degrade SCENARIO --out DIR` writes
//! `DIR/degradation.mcap`, a log of its own (not a run), with its registry
//! of channels, [`CHANNELS`], from which the writer, the schema files
//! `schemas/railvti.Degradation*.json` and the degradation section of
//! `schemas/README.md` ([`readme_section`]) derive (written with
//! `RAILVTI_BLESS=1 cargo test --release --test tests channels`, checked by
//! `tests/channels.rs`).
//!
//! - `/degradation/step` (`railvti.DegradationStep`): one message per loop
//!   step, the traffic so far and the track's state in numbers.
//! - `/degradation/sleepers` (`railvti.DegradationSleepers`): one message
//!   per loop step, every sleeper's settlement, void and largest cycle.
//!
//! `log_time` = `publish_time` = the MGT before the step in nanoseconds
//! (the Plot panel's time axis reads MGT in seconds). The loop's record
//! `DIR/degradation.jsonl` is what a resumed loop reads back; this log is
//! written from it whole, when the loop ends, as `.partial` renamed once
//! complete. The file also holds `railvti.scenario`, [`RECORD`] and the
//! attachment `scenario.resolved.toml`.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;

use mcap::records::Metadata;
use mcap::{Attachment, WriteOptions, Writer};

use crate::channels::Schema;
use crate::error::LogError;
use crate::file_channel::{self, FileChannel, add_channels, channel_tables, regenerate_section};
use crate::logged_run::{Cause, LoggedError, PartialLog};
use crate::metadata;
use crate::writer::library;
use railvti_core::scenario::Scenario;

mod messages;

/// Topic of the loop's steps.
pub const STEP: &str = "/degradation/step";
/// Topic of the sleepers at each step.
pub const SLEEPERS: &str = "/degradation/sleepers";
/// Metadata record describing the loop (program, source, steps).
pub const RECORD: &str = "railvti.degradation";
/// Version of the degradation log's layout, for readers.
pub const LOG_FORMAT: &str = "railvti-degradation-mcap/1";

/// `/degradation/step`.
pub const STEP_CHANNEL: FileChannel = FileChannel {
    topic: STEP,
    schema_name: "railvti.DegradationStep",
    schema: Schema::of::<messages::DegradationStep>(),
    messages: "one per loop step; log time = the MGT before the step (ns)",
    what: "the traffic so far (axle passes, MGT), the step's axle passes, the largest and mean settlement, the hanging sleepers, the deepest void, the peak contact force and the largest cycle",
};

/// `/degradation/sleepers`.
pub const SLEEPERS_CHANNEL: FileChannel = FileChannel {
    topic: SLEEPERS,
    schema_name: "railvti.DegradationSleepers",
    schema: Schema::of::<messages::DegradationSleepers>(),
    messages: "one per loop step; log time = the MGT before the step (ns)",
    what: "per sleeper (arrays in chainage order): its chainage, settlement, void, whether it hangs, and its largest load cycle",
};

/// Every channel of the degradation log, in the order they are registered.
pub const CHANNELS: [FileChannel; 2] = [STEP_CHANNEL, SLEEPERS_CHANNEL];

/// The channel of `topic`, if it is one of the degradation log's.
pub fn channel(topic: &str) -> Option<&'static FileChannel> {
    CHANNELS.iter().find(|c| c.topic == topic)
}

/// One loop step as the log takes it (the loop's record, borrowed).
#[derive(Clone, Copy, Debug)]
pub struct LoopState<'a> {
    /// Step number.
    pub step: usize,
    /// Axle passes before the step.
    pub axle_passes_before: f64,
    /// Axle passes the step adds (0: the final track).
    pub axle_passes: f64,
    /// MGT before the step.
    pub mgt_before: f64,
    /// Each sleeper's chainage (m).
    pub sleeper_x_m: &'a [f64],
    /// Each sleeper's settlement (mm).
    pub settlement_mm: &'a [f64],
    /// Each sleeper's void (mm; None: bonded).
    pub void_mm: &'a [Option<f64>],
    /// Each sleeper's largest cycle (kN).
    pub largest_cycle_kn: &'a [f64],
    /// Each traffic vehicle's peak contact force (kN).
    pub max_contact_force_kn: &'a [f64],
}

fn finite(s: &LoopState<'_>) -> bool {
    [s.axle_passes_before, s.axle_passes, s.mgt_before]
        .iter()
        .chain(s.sleeper_x_m)
        .chain(s.settlement_mm)
        .chain(s.void_mm.iter().flatten())
        .chain(s.largest_cycle_kn)
        .chain(s.max_contact_force_kn)
        .all(|v| v.is_finite())
}

/// Writes the loop's `steps` as the degradation log at `path` (replacing an
/// earlier one once the new one is complete). `scenario_toml` is the
/// resolved scenario, `scenario_source` where it came from.
pub fn write_degradation_log(
    path: &Path,
    scenario: &Scenario,
    scenario_source: &str,
    steps: &[LoopState<'_>],
) -> Result<u64, LoggedError> {
    let mut messages = Vec::with_capacity(2 * steps.len());
    for s in steps {
        if !finite(s) {
            return Err(LoggedError::NotCreated(LogError::invalid(
                path,
                format!(
                    "step {}: a value is NaN or infinite; JSON cannot hold it",
                    s.step
                ),
            )));
        }
        let log_time = (s.mgt_before * 1e9).round() as u64;
        let json = |topic: &str, v: serde_json::Result<Vec<u8>>| {
            v.map_err(|source| {
                LoggedError::NotCreated(LogError::Json {
                    path: path.into(),
                    topic: topic.into(),
                    source,
                })
            })
        };
        messages.push((
            0,
            log_time,
            json(STEP, serde_json::to_vec(&messages::DegradationStep::of(s)))?,
        ));
        messages.push((
            1,
            log_time,
            json(
                SLEEPERS,
                serde_json::to_vec(&messages::DegradationSleepers::of(s)),
            )?,
        ));
    }
    let (log, sink) = PartialLog::create(path, true)?;
    let partial = log.partial().to_path_buf();
    let partial = partial.as_path();
    let err = |action: &'static str| move |e| LogError::mcap(partial, action, e);
    let opts = WriteOptions::new()
        .library(library())
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1);
    let mut writer =
        match Writer::with_options(sink, opts) {
            Ok(w) => w,
            Err(e) => {
                return Err(log.remove(LoggedError::NotCreated(
                    err("cannot start the MCAP file")(e),
                )));
            }
        };
    let result = (|| -> Result<(), LogError> {
        let (start_ns, start_utc) = metadata::now_utc();
        writer
            .write_metadata(&Metadata {
                name: metadata::SCENARIO.into(),
                metadata: scenario.flatten().into_iter().collect(),
            })
            .map_err(err("cannot write the scenario metadata"))?;
        let mut record = BTreeMap::new();
        record.insert("program".to_string(), "railvti degrade".to_string());
        record.insert("version".into(), env!("CARGO_PKG_VERSION").into());
        record.insert("log_format".into(), LOG_FORMAT.into());
        record.insert("start_time_utc".into(), start_utc);
        record.insert("scenario_name".into(), scenario.name.clone());
        record.insert("scenario_source".into(), scenario_source.into());
        record.insert("steps".into(), steps.len().to_string());
        record.insert("log_time".into(), "the MGT before the step (ns)".into());
        writer
            .write_metadata(&Metadata {
                name: RECORD.into(),
                metadata: record,
            })
            .map_err(err("cannot write the degradation metadata"))?;
        writer
            .attach(&Attachment {
                log_time: 0,
                create_time: start_ns,
                name: metadata::SCENARIO_RESOLVED.into(),
                media_type: metadata::TOML_MEDIA_TYPE.into(),
                data: Cow::Owned(scenario.to_toml().into_bytes()),
            })
            .map_err(err("cannot attach the scenario"))?;
        let ids = add_channels(&mut writer, &CHANNELS).map_err(|(action, e)| err(action)(e))?;
        file_channel::write_messages(&mut writer, &ids, &messages)
            .map_err(|(action, e)| err(action)(e))?;
        Ok(())
    })();
    match result {
        Ok(()) => {
            log.commit(writer.into_inner())?;
            Ok(messages.len() as u64)
        }
        Err(e) => {
            drop(writer);
            Err(log.keep(Cause::Log(e)))
        }
    }
}

/// Name of the README's generated degradation section.
pub const README_SECTION: &str = "degradation";

/// The README's degradation section: what the file holds, the channel table
/// and the field tables, from [`CHANNELS`].
pub fn readme_section() -> String {
    let mut s = String::from(
        "## The degradation log (`railvti degrade`)\n\n\
         `railvti degrade SCENARIO --out DIR` writes `DIR/degradation.mcap` when its loop \
         ends, a log of its own (not a run) with the channels below, zstd chunks, the \
         metadata records `railvti.scenario` (as in a run log) and `railvti.degradation` \
         (`program`, `version`, `log_format` (`railvti-degradation-mcap/1`), `start_time_utc`, \
         `scenario_name`, `scenario_source`, `steps`, `log_time`) and the attachment \
         `scenario.resolved.toml`. `log_time` = `publish_time` is the MGT before the step \
         in nanoseconds: the Plot panel's time axis reads MGT in seconds. The passages of \
         chosen steps are run logs of their own (`DIR/steps/NNNN/TRAFFIC.mcap`).\n\n",
    );
    s.push_str(&channel_tables(&CHANNELS));
    s
}

/// `text` (the README) with its degradation section brought up to date;
/// where it has none yet, the section is added at the end, between its
/// markers.
pub fn regenerate_readme(text: &str) -> String {
    regenerate_section(text, README_SECTION, &readme_section())
}
