//! The receptance log: `railvti receptance --out DIR` writes
//! `DIR/receptance.mcap`, a small MCAP file of its own (not a run log), with
//! its own registry of channels, [`CHANNELS`]: one definition per channel
//! (topic, schema name, schema derived from its message type in
//! `receptance/messages.rs`, how many messages, a docs line), from which the
//! writer, the schema files `schemas/railvti.Receptance*.json` and the
//! receptance section of `schemas/README.md` ([`readme_section`]) derive:
//! both written with `RAILVTI_BLESS=1 cargo test --release --test tests
//! channels` and checked by `tests/channels.rs`.
//!
//! - `/receptance` (`railvti.Receptance`): one message per frequency, the
//!   fields of [`ReceptanceRow`], in the order of the rows (increasing
//!   frequency). `log_time` = `publish_time` = the row's index in
//!   nanoseconds (0, 1, 2, ...): a receptance has no time, the index is
//!   monotonic whatever the frequencies, and the Plot panel draws the fields
//!   against it (timestamp x axis: log-spaced frequencies, so a log frequency
//!   axis; an x axis path on the same topic draws nothing in Lichtblick).
//! - `/receptance/resonances` (`railvti.ReceptanceResonances`): one message,
//!   the [`ResonanceSummary`], at `log_time` 0 before the rows.
//!
//! The messages are the core's records converted to the log's message types
//! (the names every output uses, their keys written in sorted order); as in
//! every railvti log, an absent value (`transfer` without a response point,
//! a resonance not found) is left out, never `null`. The file also holds
//! `railvti.scenario` (every resolved parameter, as in a run log),
//! [`RECORD`] (program, request, source) and the attachment
//! `scenario.resolved.toml`, so that [`read_scenario`](crate::read_scenario)
//! gives the scenario back.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::Metadata;
use mcap::{Attachment, WriteOptions, Writer};
use serde_json::Value;

use crate::channels::Schema;
use crate::error::LogError;
use crate::file_channel::{self, FileChannel, add_channels, channel_tables, regenerate_section};
use crate::logged_run::{Cause, LoggedError, PartialLog};
use crate::metadata;
use crate::writer::{Compression, library};
use railvti_core::scenario::Scenario;

pub use railvti_core::receptance::{
    MeasuredComparison, ReceptanceRow, ReceptanceValue, ResonanceSummary,
};

mod messages;

/// Topic of the receptance, one message per frequency.
pub const RECEPTANCE: &str = "/receptance";
/// Topic of the resonances, one message.
pub const RESONANCES: &str = "/receptance/resonances";

/// Metadata record describing the receptance (program, request, scenario source).
pub const RECORD: &str = "railvti.receptance";
/// Version of the receptance log's layout (channels, schemas, metadata), for readers.
pub const LOG_FORMAT: &str = "railvti-receptance-mcap/1";

/// `/receptance`.
pub const RECEPTANCE_CHANNEL: FileChannel = FileChannel {
    topic: RECEPTANCE,
    schema_name: "railvti.Receptance",
    schema: Schema::of::<messages::Receptance>(),
    messages: "one per frequency, in increasing frequency; log time = the frequency's index (ns)",
    what: "the point receptance (and the transfer receptance, with `--response-at`) at one frequency: magnitude, phase, real and imaginary parts",
};

/// `/receptance/resonances`.
pub const RESONANCES_CHANNEL: FileChannel = FileChannel {
    topic: RESONANCES,
    schema_name: "railvti.ReceptanceResonances",
    schema: Schema::of::<messages::ReceptanceResonances>(),
    messages: "one, at log time 0, before the rows",
    what: "the static flexibility, track resonance, pinned-pinned frequency and antiresonance, every peak, and the comparison with a measured receptance",
};

/// Every channel of the receptance log, in the order they are registered
/// (the order of their MCAP schema and channel ids).
pub const CHANNELS: [FileChannel; 2] = [RESONANCES_CHANNEL, RECEPTANCE_CHANNEL];

/// The channel of `topic`, if it is one of the receptance log's.
pub fn channel(topic: &str) -> Option<&'static FileChannel> {
    CHANNELS.iter().find(|c| c.topic == topic)
}

/// `v` with its keys in sorted order, at every depth: the order the
/// receptance log has always written (serde_json's maps keep the order of
/// insertion, the fields' declared order, which the schemas and the docs
/// tables show).
fn sorted_keys(v: Value) -> Value {
    match v {
        Value::Object(m) => {
            let mut members: Vec<(String, Value)> =
                m.into_iter().map(|(k, v)| (k, sorted_keys(v))).collect();
            members.sort_by(|a, b| a.0.cmp(&b.0));
            Value::Object(members.into_iter().collect())
        }
        Value::Array(a) => Value::Array(a.into_iter().map(sorted_keys).collect()),
        other => other,
    }
}

fn value_is_finite(v: &ReceptanceValue) -> bool {
    let ReceptanceValue {
        magnitude_m_per_n,
        phase_deg,
        real_m_per_n,
        imag_m_per_n,
    } = *v;
    [magnitude_m_per_n, phase_deg, real_m_per_n, imag_m_per_n]
        .iter()
        .all(|x| x.is_finite())
}

/// Whether every number of `row` is finite (JSON has no NaN: serde would
/// write `null`).
pub fn row_is_finite(row: &ReceptanceRow) -> bool {
    let ReceptanceRow {
        frequency_hz,
        point,
        transfer,
    } = row;
    frequency_hz.is_finite()
        && value_is_finite(point)
        && transfer.as_ref().is_none_or(value_is_finite)
}

/// The first field of `s` holding a NaN or an infinity, if any. Every field
/// is named (no `..`), so a field added to the summary must be added here.
pub fn summary_non_finite(s: &ResonanceSummary) -> Option<&'static str> {
    let ResonanceSummary {
        beam: _,
        support: _,
        at_m,
        response_at_m,
        static_flexibility_m_per_n,
        track_resonance_hz,
        track_resonance_m_per_n,
        track_resonance_at_m,
        pinned_pinned_span_estimate_hz,
        pinned_pinned_hz,
        pinned_pinned_m_per_n,
        pinned_pinned_mid_span_m,
        pinned_pinned_over_sleeper_hz,
        pinned_pinned_over_sleeper_m_per_n,
        pinned_pinned_over_sleeper_m,
        peaks_hz,
        measured,
        notes: _,
    } = s;
    let fields = [
        ("at_m", Some(*at_m)),
        ("response_at_m", *response_at_m),
        (
            "static_flexibility_m_per_n",
            Some(*static_flexibility_m_per_n),
        ),
        ("track_resonance_hz", *track_resonance_hz),
        ("track_resonance_m_per_n", *track_resonance_m_per_n),
        ("track_resonance_at_m", Some(*track_resonance_at_m)),
        (
            "pinned_pinned_span_estimate_hz",
            *pinned_pinned_span_estimate_hz,
        ),
        ("pinned_pinned_hz", *pinned_pinned_hz),
        ("pinned_pinned_m_per_n", *pinned_pinned_m_per_n),
        ("pinned_pinned_mid_span_m", *pinned_pinned_mid_span_m),
        (
            "pinned_pinned_over_sleeper_hz",
            *pinned_pinned_over_sleeper_hz,
        ),
        (
            "pinned_pinned_over_sleeper_m_per_n",
            *pinned_pinned_over_sleeper_m_per_n,
        ),
        (
            "pinned_pinned_over_sleeper_m",
            *pinned_pinned_over_sleeper_m,
        ),
    ];
    if let Some((name, _)) = fields
        .iter()
        .find(|(_, v)| v.is_some_and(|v| !v.is_finite()))
    {
        return Some(name);
    }
    if peaks_hz.iter().any(|f| !f.is_finite()) {
        return Some("peaks_hz");
    }
    if let Some(MeasuredComparison {
        file: _,
        points: _,
        rms_log10_difference,
        rms_difference_db,
    }) = measured
    {
        if !rms_log10_difference.is_finite() {
            return Some("measured.rms_log10_difference");
        }
        if !rms_difference_db.is_finite() {
            return Some("measured.rms_difference_db");
        }
    }
    None
}

/// The `/receptance` message of `row` (None if a value is not finite).
pub fn row_message(row: &ReceptanceRow) -> Option<Value> {
    if !row_is_finite(row) {
        return None;
    }
    serde_json::to_value(messages::Receptance::from(row))
        .ok()
        .map(sorted_keys)
}

/// The `/receptance/resonances` message of `summary` (None if a value is not
/// finite, or its beam or support is a name the schema does not list).
pub fn resonances_message(summary: &ResonanceSummary) -> Option<Value> {
    if summary_non_finite(summary).is_some() {
        return None;
    }
    let message = messages::ReceptanceResonances::try_from(summary).ok()?;
    serde_json::to_value(message).ok().map(sorted_keys)
}

/// The encoded messages: (channel index in [`CHANNELS`], log time, JSON bytes).
fn encode(
    path: &Path,
    rows: &[ReceptanceRow],
    summary: &ResonanceSummary,
) -> Result<Vec<(usize, u64, Vec<u8>)>, LogError> {
    if rows.is_empty() {
        return Err(LogError::invalid(
            path,
            "no receptance to log: expected at least one frequency",
        ));
    }
    if let Some(field) = summary_non_finite(summary) {
        return Err(LogError::invalid(
            path,
            format!("{RESONANCES}: `{field}` is NaN or infinite; JSON cannot hold it"),
        ));
    }
    let json = |topic: &str, v: &Value| {
        serde_json::to_vec(v).map_err(|source| LogError::Json {
            path: path.into(),
            topic: topic.into(),
            source,
        })
    };
    let mut out = Vec::with_capacity(rows.len() + 1);
    let resonances = messages::ReceptanceResonances::try_from(summary)
        .map_err(|e| LogError::invalid(path, format!("{RESONANCES}: {e}")))?;
    let resonances = serde_json::to_value(resonances).map_err(|source| LogError::Json {
        path: path.into(),
        topic: RESONANCES.into(),
        source,
    })?;
    out.push((0, 0, json(RESONANCES, &sorted_keys(resonances))?));
    for (i, row) in rows.iter().enumerate() {
        let Some(message) = row_message(row) else {
            return Err(LogError::invalid(
                path,
                format!(
                    "{RECEPTANCE}: row {i} ({} Hz): a value is NaN or infinite; JSON cannot hold it",
                    row.frequency_hz
                ),
            ));
        };
        out.push((1, i as u64, json(RECEPTANCE, &message)?));
    }
    Ok(out)
}

/// `railvti.receptance`: program, format, start time, scenario, the frequencies and positions.
fn record(
    scenario: &Scenario,
    source: &str,
    start_utc: &str,
    rows: &[ReceptanceRow],
    summary: &ResonanceSummary,
) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_string(), v);
    };
    put("program", "railvti receptance".into());
    put("version", env!("CARGO_PKG_VERSION").into());
    put("log_format", LOG_FORMAT.into());
    put("mcap_library", format!("mcap-rust/{}", mcap::VERSION));
    put("start_time_utc", start_utc.into());
    put("scenario_name", scenario.name.clone());
    put("scenario_source", source.into());
    put("frequencies", rows.len().to_string());
    if let (Some(first), Some(last)) = (rows.first(), rows.last()) {
        put("from_hz", first.frequency_hz.to_string());
        put("to_hz", last.frequency_hz.to_string());
    }
    put("at_m", summary.at_m.to_string());
    // as in a run log's `railvti.run`: a JSON array of sentences
    put(
        "notes",
        serde_json::to_string(&summary.notes).unwrap_or_default(),
    );
    if let Some(r) = summary.response_at_m {
        put("response_at_m", r.to_string());
    }
    put("compression", Compression::Zstd.label().into());
    put(
        "log_time",
        format!("{RECEPTANCE}: the frequency's index (ns); {RESONANCES}: 0"),
    );
    m
}

/// Writes the receptance `rows` and its `summary` as an MCAP log at `path`
/// (zstd chunks; `scenario_toml` is the resolved scenario, `Scenario::to_toml`,
/// and `scenario_source` names where it came from). Written as
/// `path.partial` and renamed when complete; an existing `path` is refused
/// unless `force` (and stays untouched until the new log is complete).
/// Every value is checked before the file is created; a write that fails
/// leaves the `.partial` as a logged run does ([`crate::LoggedError`]).
/// Returns the number of messages written (the rows and the resonances).
pub fn write_receptance_log(
    path: &Path,
    force: bool,
    scenario_toml: &str,
    scenario_source: &str,
    rows: &[ReceptanceRow],
    summary: &ResonanceSummary,
) -> Result<u64, LoggedError> {
    // a receptance needs the track only: the vehicle is not validated (a
    // short track need not hold the default car)
    let scenario = Scenario::parse_with_overrides(scenario_toml, scenario_source, &[])
        .and_then(|s| railvti_core::scenario::validate_track(&s).map(|()| s))
        .map_err(|e| LogError::invalid(path, format!("the scenario to record is not valid: {e}")))
        .map_err(LoggedError::NotCreated)?;
    let messages = encode(path, rows, summary).map_err(LoggedError::NotCreated)?;
    let content = Content {
        scenario: &scenario,
        scenario_toml,
        scenario_source,
        rows,
        summary,
        messages: &messages,
    };
    let (log, sink) = PartialLog::create(path, force)?;
    write_log(log, sink, |sink| sink, &content)?;
    Ok(messages.len() as u64)
}

/// What the receptance log holds.
struct Content<'a> {
    scenario: &'a Scenario,
    scenario_toml: &'a str,
    scenario_source: &'a str,
    rows: &'a [ReceptanceRow],
    summary: &'a ResonanceSummary,
    /// The encoded messages (see [`encode`]).
    messages: &'a [(usize, u64, Vec<u8>)],
}

/// Writes `content` into `log` through `sink` (the `.partial`'s writer, as
/// given or wrapped; `file` unwraps it for the rename): a log whose head
/// cannot be written is removed, one that fails after it is kept.
fn write_log<W: std::io::Write + std::io::Seek>(
    log: PartialLog,
    sink: W,
    file: impl FnOnce(W) -> BufWriter<File>,
    content: &Content<'_>,
) -> Result<PathBuf, LoggedError> {
    let partial = log.partial().to_path_buf();
    let (writer, ids) = match start_mcap(&partial, sink, content) {
        Ok(started) => started,
        Err(e) => return Err(log.remove(LoggedError::NotCreated(e))),
    };
    match write_messages(&partial, writer, &ids, content.messages) {
        Ok(sink) => log.commit(file(sink)),
        Err(e) => Err(log.keep(Cause::Log(e))),
    }
}

/// The log's head: the metadata, the attachment, the schemas and channels
/// (their ids, by [`CHANNELS`]).
fn start_mcap<W: std::io::Write + std::io::Seek>(
    path: &Path,
    sink: W,
    content: &Content<'_>,
) -> Result<(Writer<W>, Vec<u16>), LogError> {
    let err = |action: &'static str| move |e| LogError::mcap(path, action, e);
    let opts = WriteOptions::new()
        .library(library())
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1);
    let mut writer = Writer::with_options(sink, opts).map_err(err("cannot start the MCAP file"))?;
    let (start_ns, start_utc) = metadata::now_utc();
    let scenario = content.scenario;
    writer
        .write_metadata(&Metadata {
            name: metadata::SCENARIO.into(),
            metadata: scenario.flatten().into_iter().collect(),
        })
        .map_err(err("cannot write the scenario metadata"))?;
    writer
        .write_metadata(&Metadata {
            name: RECORD.into(),
            metadata: record(
                scenario,
                content.scenario_source,
                &start_utc,
                content.rows,
                content.summary,
            ),
        })
        .map_err(err("cannot write the receptance metadata"))?;
    writer
        .attach(&Attachment {
            log_time: 0,
            create_time: start_ns,
            name: metadata::SCENARIO_RESOLVED.into(),
            media_type: metadata::TOML_MEDIA_TYPE.into(),
            data: Cow::Borrowed(content.scenario_toml.as_bytes()),
        })
        .map_err(err("cannot attach the scenario"))?;
    let ids = add_channels(&mut writer, &CHANNELS).map_err(|(action, e)| err(action)(e))?;
    Ok((writer, ids))
}

/// The messages after the head, then the summary section; gives the sink back.
fn write_messages<W: std::io::Write + std::io::Seek>(
    path: &Path,
    mut writer: Writer<W>,
    ids: &[u16],
    messages: &[(usize, u64, Vec<u8>)],
) -> Result<W, LogError> {
    file_channel::write_messages(&mut writer, ids, messages)
        .map_err(|(action, e)| LogError::mcap(path, action, e))?;
    Ok(writer.into_inner())
}

/// Name of the README's generated receptance section.
pub const README_SECTION: &str = "receptance";

/// The README's receptance section: what the file holds, the channel table
/// and the field tables of every receptance channel, from [`CHANNELS`].
pub fn readme_section() -> String {
    let mut s = String::from(
        "## The receptance log (`railvti receptance`)\n\n\
         `railvti receptance --out DIR` writes `DIR/receptance.mcap`, a log of its own \
         (not a run: no time, no vehicle) with the channels below, zstd chunks, the \
         metadata records `railvti.scenario` (as in a run log) and `railvti.receptance` \
         (`program`, `version`, `log_format` (`railvti-receptance-mcap/1`), `start_time_utc`, \
         `scenario_name`, `scenario_source`, `frequencies`, `from_hz`, `to_hz`, `at_m`, \
         `response_at_m`, `notes` (a JSON array, as in the resonances), `compression`, `log_time`) and the attachment \
         `scenario.resolved.toml`. `log_time` = `publish_time` of a `/receptance` message \
         is the index of its frequency in nanoseconds (0, 1, 2, ...): plot its fields against \
         the log time (the Plot panel's timestamp x axis: the frequencies are log-spaced, so \
         a log frequency axis; `samples/foxglove-receptance-layout.json` does; an x axis \
         path on `/receptance` itself draws nothing in Lichtblick). The messages carry the names of \
         the JSON table `receptance.json` (the CSV and Parquet tables join them with `_`: \
         `point_magnitude_m_per_n`); an absent value is left out, never `null`.\n\n",
    );
    s.push_str(&channel_tables(&CHANNELS));
    s
}

/// `text` (the README) with its receptance section brought up to date;
/// where it has none yet, the section is added at the end, between its
/// markers.
pub fn regenerate_readme(text: &str) -> String {
    regenerate_section(text, README_SECTION, &readme_section())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sink that refuses the writes past its first `left` bytes, as a full disk does.
    struct Full<W> {
        inner: W,
        left: usize,
    }

    impl<W: std::io::Write> std::io::Write for Full<W> {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if buf.len() > self.left {
                return Err(std::io::Error::other("no space left (a test)"));
            }
            self.left -= buf.len();
            self.inner.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            self.inner.flush()
        }
    }

    impl<W: std::io::Seek> std::io::Seek for Full<W> {
        fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(to)
        }
    }

    /// Writes a small receptance log into `path` through a sink that takes
    /// `left(bytes of the whole log)` bytes.
    fn write_full(path: &Path, left: impl Fn(usize) -> usize) -> Result<PathBuf, LoggedError> {
        let scenario = Scenario::default();
        let rows: Vec<ReceptanceRow> = (1..=20)
            .map(|i| ReceptanceRow {
                frequency_hz: 10.0 * i as f64,
                point: value(1e-8 / i as f64),
                transfer: None,
            })
            .collect();
        let summary = summary();
        let messages = encode(path, &rows, &summary).unwrap();
        let content = Content {
            scenario: &scenario,
            scenario_toml: &scenario.to_toml(),
            scenario_source: "<test>",
            rows: &rows,
            summary: &summary,
            messages: &messages,
        };
        let (writer, ids) = start_mcap(path, std::io::Cursor::new(Vec::new()), &content).unwrap();
        let whole = write_messages(path, writer, &ids, &messages).unwrap();
        let left = left(whole.into_inner().len());
        let (log, sink) = PartialLog::create(path, false).unwrap();
        write_log(log, Full { inner: sink, left }, |f| f.inner, &content)
    }

    #[test]
    fn a_write_that_fails_after_the_head_keeps_the_partial_and_names_it() {
        let dir =
            std::env::temp_dir().join(format!("railvti-receptance-full-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("receptance.mcap");
        let partial = crate::partial_path(&path);
        // the log does not fit (the last byte of the file, or earlier: the
        // writer writes some bytes twice)
        let e = write_full(&path, |whole| whole - 1).unwrap_err();
        let text = e.to_string();
        assert_eq!(e.kept(), Some(partial.as_path()), "{text}");
        assert!(text.contains("no space left (a test)"), "{text}");
        assert!(
            text.contains(&format!(
                "what was written is kept in {}",
                partial.display()
            )),
            "{text}"
        );
        assert!(partial.exists() && !path.exists());
        std::fs::remove_file(&partial).unwrap();
        // no room for the head: nothing is left
        let e = write_full(&path, |_| 0).unwrap_err();
        assert!(matches!(e, LoggedError::NotCreated(_)), "{e}");
        assert!(!partial.exists() && !path.exists());
        // room for everything: the log, and no .partial
        assert_eq!(write_full(&path, |_| usize::MAX).unwrap(), path);
        assert!(!partial.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn value(m: f64) -> ReceptanceValue {
        ReceptanceValue {
            magnitude_m_per_n: m,
            phase_deg: -30.0,
            real_m_per_n: m * 0.866,
            imag_m_per_n: -m * 0.5,
        }
    }

    fn summary() -> ResonanceSummary {
        ResonanceSummary {
            beam: "euler_bernoulli".into(),
            support: "discrete".into(),
            at_m: 19.5,
            response_at_m: None,
            static_flexibility_m_per_n: 1e-8,
            track_resonance_hz: Some(120.0),
            track_resonance_m_per_n: Some(3e-8),
            track_resonance_at_m: 19.5,
            pinned_pinned_span_estimate_hz: None,
            pinned_pinned_hz: None,
            pinned_pinned_m_per_n: None,
            pinned_pinned_mid_span_m: None,
            pinned_pinned_over_sleeper_hz: None,
            pinned_pinned_over_sleeper_m_per_n: None,
            pinned_pinned_over_sleeper_m: None,
            peaks_hz: vec![120.0],
            measured: None,
            notes: Vec::new(),
        }
    }

    #[test]
    fn absent_values_are_left_out_and_non_finite_ones_refused() {
        let row = ReceptanceRow {
            frequency_hz: 100.0,
            point: value(1e-8),
            transfer: None,
        };
        let m = row_message(&row).unwrap();
        assert!(m.get("transfer").is_none(), "{m}");
        assert_eq!(m["point"]["magnitude_m_per_n"], 1e-8);
        // the payload's keys in the sorted order the receptance log has
        // always written, at every depth
        assert_eq!(
            serde_json::to_string(&m).unwrap(),
            r#"{"frequency_hz":100.0,"point":{"imag_m_per_n":-5e-9,"magnitude_m_per_n":1e-8,"phase_deg":-30.0,"real_m_per_n":8.66e-9}}"#
        );
        let nan = ReceptanceRow {
            transfer: Some(value(f64::NAN)),
            ..row
        };
        assert!(row_message(&nan).is_none());
        let s = resonances_message(&summary()).unwrap();
        assert!(
            s.get("pinned_pinned_hz").is_none() && s.get("measured").is_none(),
            "{s}"
        );
        assert_eq!(s["track_resonance_hz"], 120.0);
        let mut bad = summary();
        bad.measured = Some(MeasuredComparison {
            file: "m.csv".into(),
            points: 0,
            rms_log10_difference: f64::NAN,
            rms_difference_db: f64::NAN,
        });
        assert_eq!(
            summary_non_finite(&bad),
            Some("measured.rms_log10_difference")
        );
        assert!(resonances_message(&bad).is_none());
    }

    #[test]
    fn every_field_of_a_full_summary_is_written_with_its_keys_sorted() {
        let full = ResonanceSummary {
            beam: "timoshenko".into(),
            response_at_m: Some(19.8),
            pinned_pinned_span_estimate_hz: Some(1068.25),
            pinned_pinned_hz: Some(1072.5),
            pinned_pinned_m_per_n: Some(2e-9),
            pinned_pinned_mid_span_m: Some(19.8),
            pinned_pinned_over_sleeper_hz: Some(1122.0),
            pinned_pinned_over_sleeper_m_per_n: Some(1e-10),
            pinned_pinned_over_sleeper_m: Some(19.5),
            measured: Some(MeasuredComparison {
                file: "m.csv".into(),
                points: 7,
                rms_log10_difference: 0.25,
                rms_difference_db: 5.0,
            }),
            notes: vec!["a note".into()],
            ..summary()
        };
        let m = resonances_message(&full).unwrap();
        assert_eq!(
            serde_json::to_string(&m).unwrap(),
            concat!(
                r#"{"at_m":19.5,"beam":"timoshenko","measured":{"file":"m.csv","points":7,"#,
                r#""rms_difference_db":5.0,"rms_log10_difference":0.25},"notes":["a note"],"#,
                r#""peaks_hz":[120.0],"pinned_pinned_hz":1072.5,"pinned_pinned_m_per_n":2e-9,"#,
                r#""pinned_pinned_mid_span_m":19.8,"pinned_pinned_over_sleeper_hz":1122.0,"#,
                r#""pinned_pinned_over_sleeper_m":19.5,"pinned_pinned_over_sleeper_m_per_n":1e-10,"#,
                r#""pinned_pinned_span_estimate_hz":1068.25,"response_at_m":19.8,"#,
                r#""static_flexibility_m_per_n":1e-8,"support":"discrete","track_resonance_at_m":19.5,"#,
                r#""track_resonance_hz":120.0,"track_resonance_m_per_n":3e-8}"#
            )
        );
        let row = ReceptanceRow {
            frequency_hz: 50.0,
            point: value(1e-8),
            transfer: Some(value(2e-8)),
        };
        assert_eq!(
            serde_json::to_string(&row_message(&row).unwrap()).unwrap(),
            concat!(
                r#"{"frequency_hz":50.0,"point":{"imag_m_per_n":-5e-9,"magnitude_m_per_n":1e-8,"#,
                r#""phase_deg":-30.0,"real_m_per_n":8.66e-9},"transfer":{"imag_m_per_n":-1e-8,"#,
                r#""magnitude_m_per_n":2e-8,"phase_deg":-30.0,"real_m_per_n":1.732e-8}}"#
            )
        );
    }

    #[test]
    fn a_beam_or_support_the_schema_does_not_list_is_refused_by_name() {
        let path = Path::new("r.mcap");
        let rows = [ReceptanceRow {
            frequency_hz: 10.0,
            point: value(1e-8),
            transfer: None,
        }];
        let beam = ResonanceSummary {
            beam: "rayleigh".into(),
            ..summary()
        };
        assert!(resonances_message(&beam).is_none());
        let e = encode(path, &rows, &beam).unwrap_err().to_string();
        assert!(e.contains("r.mcap"), "{e}");
        assert!(
            e.contains("/receptance/resonances: `beam` is `rayleigh`: expected euler_bernoulli or timoshenko"),
            "{e}"
        );
        let support = ResonanceSummary {
            support: "floating".into(),
            ..summary()
        };
        let e = encode(path, &rows, &support).unwrap_err().to_string();
        assert!(
            e.contains("`support` is `floating`: expected continuous or discrete"),
            "{e}"
        );
    }

    #[test]
    fn the_schemas_are_titled_and_every_number_states_a_unit() {
        fn walk(name: &str, v: &Value) {
            if let Some(props) = v.get("properties").and_then(Value::as_object) {
                for (k, p) in props {
                    let d = p.get("description").and_then(Value::as_str).unwrap_or("");
                    assert!(!d.is_empty(), "{name}.{k} has no description");
                    let numeric = |t: &Value| {
                        matches!(
                            t.get("type").and_then(Value::as_str),
                            Some("number" | "integer")
                        )
                    };
                    if numeric(p) || p.get("items").is_some_and(numeric) {
                        assert!(d.contains('(') && d.contains(')'), "{name}.{k}: `{d}`");
                    }
                    walk(&format!("{name}.{k}"), p);
                }
            }
        }
        for c in &CHANNELS {
            let v: Value = serde_json::from_str(&c.schema_text()).unwrap();
            assert_eq!(v["title"], c.schema_name);
            assert_eq!(v["type"], "object");
            walk(c.schema_name, &v);
        }
    }

    #[test]
    fn the_readme_section_lists_every_channel_and_field() {
        let s = readme_section();
        for c in &CHANNELS {
            assert!(
                s.contains(&format!("| `{}` | `{}` |", c.topic, c.schema_name)),
                "{s}"
            );
            assert!(s.contains(&format!("### `{}` — `{}`", c.topic, c.schema_name)));
        }
        assert!(!s.contains("Rate:"), "{s}");
        assert!(s.contains("| `point.magnitude_m_per_n` | number |"), "{s}");
        assert!(s.contains("| `transfer` | object {"), "{s}");
        assert!(
            s.contains("| `measured.rms_difference_db` | number |"),
            "{s}"
        );
        let text = "# t\n\n## File-level records\n\nx\n";
        let once = regenerate_readme(text);
        assert!(
            once.starts_with("# t\n\n## File-level records\n\nx\n\n<!-- generated:receptance -->\n\n## The receptance log"),
            "{once}"
        );
        assert!(once.ends_with("\n<!-- end:receptance -->\n"));
        assert_eq!(regenerate_readme(&once), once, "stable once inserted");
    }
}
