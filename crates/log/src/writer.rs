//! [`McapObserver`]: an [`Observer`] that streams every channel of a run into
//! an MCAP file as the steps are produced. Nothing is collected for the end:
//! each due message is filled (no allocation), its numbers are copied into a
//! reused batch buffer, and full batches go to the writer thread
//! ([`super::worker`]), which encodes the JSON and compresses it into the open
//! chunk (or, with [`LogOptions::writer_thread`] off, are encoded on the
//! calling thread: one core per run, for sweeps that fill every core with
//! runs). A chunk is closed when it reaches the chunk size or when
//! `flush_interval_s` of wall time has passed, so a killed run loses at most
//! that much.
//!
//! File layout: header (`library = railvti <version>`), the metadata records
//! `railvti.scenario` and `railvti.run` and the two scenario attachments (all
//! before the first chunk, so they split none), the chunks with the schemas,
//! channels and messages (last the end-of-run channel `/line/envelope`,
//! whatever the run's status), then `railvti.summary`, the summary section
//! with chunk indexes, and the footer.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use mcap::records::Metadata;
use mcap::{Attachment, WriteOptions, Writer};

use super::capture::Capture;
use super::channels::{CHANNELS, MESSAGE_ENCODING, SCHEMA_ENCODING};
use super::error::LogError;
use super::metadata::{self, LogSettings, ScenarioSource};
use super::rates::Period;
use super::schedule::Schedule;
use super::worker::Interest;
use super::worker::{self, BATCH_BYTES, Command, Encoder, MessageBatch, MessageTap, Slot, Worker};
use crate::output_settings::OutputSettings;
use crate::peaks::{LivePeaks, record};
use railvti_core::model::Model;
use railvti_core::solver::RunOutcome;
use railvti_core::{Observer, ObserverError, StepView};
use railvti_core::{Summary, SummaryObserver};

/// Chunk compression.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Compression {
    /// Uncompressed chunks.
    None,
    /// LZ4 frames.
    Lz4,
    /// Zstandard (the default).
    #[default]
    Zstd,
}

impl Compression {
    /// `none`, `lz4` or `zstd`.
    pub fn label(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Lz4 => "lz4",
            Self::Zstd => "zstd",
        }
    }

    fn mcap(self) -> Option<mcap::Compression> {
        match self {
            Self::None => None,
            Self::Lz4 => Some(mcap::Compression::Lz4),
            Self::Zstd => Some(mcap::Compression::Zstd),
        }
    }
}

impl std::str::FromStr for Compression {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Self::None),
            "lz4" => Ok(Self::Lz4),
            "zstd" => Ok(Self::Zstd),
            other => Err(format!(
                "unknown compression `{other}`: expected none, lz4 or zstd"
            )),
        }
    }
}

/// How the log is written.
#[derive(Clone, Debug)]
pub struct LogOptions {
    /// Chunk compression (default zstd).
    pub compression: Compression,
    /// Compression level (zstd default 1: fast, most of the ratio on this data; lz4 0 = default).
    pub compression_level: u32,
    /// Target uncompressed chunk size; None: the scenario's `output.chunk_size_kib`.
    pub chunk_size_bytes: Option<u64>,
    /// Longest wall time between two flushed chunks; None: the scenario's `output.flush_interval_s`.
    pub flush_interval_s: Option<f64>,
    /// zstd worker threads (0: compress on the thread that encodes).
    pub compression_threads: u32,
    /// Encode and compress on a writer thread of its own (default), so the
    /// simulation waits for neither; off, everything runs on the calling
    /// thread: a bit slower for one run, but one core per run, which is what a
    /// sweep running one run per core wants.
    pub writer_thread: bool,
    /// A log reproducible to the byte: Some(the start time to record, in
    /// seconds since the Unix epoch, e.g. `SOURCE_DATE_EPOCH`). Then the
    /// metadata and attachments carry that time instead of the clock's,
    /// chunks close by size only (no wall-clock flush: a killed run can lose
    /// the open chunk), and `railvti.summary` leaves out the machine's
    /// timings (`wall_s`, `dof_steps_per_s`); `railvti.run` says
    /// `reproducible = true`. None (default): the clock's time and timings.
    pub reproducible_start_s: Option<u64>,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            compression: Compression::Zstd,
            compression_level: 1,
            chunk_size_bytes: None,
            flush_interval_s: None,
            compression_threads: 0,
            writer_thread: true,
            reproducible_start_s: None,
        }
    }
}

impl LogOptions {
    /// Options with the given compression and default settings otherwise.
    pub fn with_compression(compression: Compression) -> Self {
        Self {
            compression,
            compression_level: if compression == Compression::Zstd {
                1
            } else {
                0
            },
            ..Self::default()
        }
    }
}

/// Where the batches are encoded.
enum Backend<W: Write + Seek + Send + 'static> {
    /// On the writer thread.
    Thread(Worker<W>),
    /// On the simulation's thread.
    Inline(Box<Encoder<W>>),
}

/// Streams a run into an MCAP file (any `Write + Seek + Send`, e.g. a `BufWriter<File>`).
pub struct McapObserver<W: Write + Seek + Send + 'static> {
    backend: Option<Backend<W>>,
    finished: Option<W>,
    path: PathBuf,
    /// Every channel's message, refilled from each step.
    capture: Capture,
    batch: MessageBatch,
    peaks: SummaryObserver,
    /// The analysis peaks of the messages logged, for `railvti.peaks`.
    live: LivePeaks,
    /// Longest wall time between flushed chunks; None: by size only, a
    /// reproducible log (whose `railvti.summary` leaves out the machine's
    /// timings).
    flush_every: Option<Duration>,
    last_flush: Instant,
    messages: u64,
    /// Log time of the last step, that of the messages written at the end.
    last_log_time_ns: u64,
    /// Without a file: the channels the live view takes now.
    interest: Option<std::sync::Arc<Interest>>,
    /// The step after which the run ends unless stopped.
    last_planned_step: usize,
}

/// The metadata of a channel in the log (and in the live view): its period
/// (`every_n_steps`: a number, `on change`, `at end` or `per event`) and, for
/// a channel written every n steps, its `rate_hz`.
pub fn channel_metadata(period: Period, dt_s: f64) -> BTreeMap<String, String> {
    let mut meta = BTreeMap::new();
    meta.insert("every_n_steps".to_string(), period.label());
    if let Some(n) = period.every_n_steps() {
        meta.insert("rate_hz".to_string(), (1.0 / (n as f64 * dt_s)).to_string());
    }
    meta
}

/// A sink that keeps nothing, for a run whose messages only go to a
/// [`MessageTap`] (a live view without a file).
#[derive(Debug, Default)]
pub struct DiscardSink {
    position: u64,
    len: u64,
}

impl Write for DiscardSink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.position += buf.len() as u64;
        self.len = self.len.max(self.position);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for DiscardSink {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        let at = match to {
            std::io::SeekFrom::Start(n) => Some(n),
            std::io::SeekFrom::End(d) => self.len.checked_add_signed(d),
            std::io::SeekFrom::Current(d) => self.position.checked_add_signed(d),
        };
        self.position = at.ok_or_else(|| {
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "seek before the start")
        })?;
        Ok(self.position)
    }
}

/// The library string of the MCAP header.
pub(crate) fn library() -> String {
    format!("railvti {}", env!("CARGO_PKG_VERSION"))
}

impl<W: Write + Seek + Send + 'static> McapObserver<W> {
    /// Starts the log of `model` on `sink`: header, metadata, attachments,
    /// schemas and channels, then the writer thread. `path` names the file in
    /// error messages.
    pub fn new(
        sink: W,
        path: impl Into<PathBuf>,
        model: &Model,
        source: &ScenarioSource,
        options: &LogOptions,
    ) -> Result<Self, LogError> {
        Self::start(sink, path.into(), model, source, options, None)
    }

    /// As [`Self::new`], and every encoded message also goes to `tap` (the
    /// live view); with `to_file` false nothing is written into `sink` but the
    /// file's head (give it a [`DiscardSink`]) and only what `tap`'s interest takes is
    /// encoded.
    pub fn with_tap(
        sink: W,
        path: impl Into<PathBuf>,
        model: &Model,
        source: &ScenarioSource,
        options: &LogOptions,
        tap: Box<dyn MessageTap>,
        to_file: bool,
    ) -> Result<Self, LogError> {
        Self::start(
            sink,
            path.into(),
            model,
            source,
            options,
            Some((tap, to_file)),
        )
    }

    fn start(
        sink: W,
        path: PathBuf,
        model: &Model,
        source: &ScenarioSource,
        options: &LogOptions,
        tap: Option<(Box<dyn MessageTap>, bool)>,
    ) -> Result<Self, LogError> {
        let err = |action: &str| {
            let path = path.clone();
            let action = action.to_string();
            move |e| LogError::mcap(path, action, e)
        };
        // The resolved scenario lists every `[output]` setting, defaults included.
        let mut scenario = model.scenario.clone();
        let output = OutputSettings::resolve(&mut scenario, &source.source)?;
        let flush_interval_s = options.flush_interval_s.unwrap_or(output.flush_interval_s);
        let chunk_size_bytes = options
            .chunk_size_bytes
            .unwrap_or(output.chunk_size_kib * 1024);
        let opts = WriteOptions::new()
            .library(library())
            .compression(options.compression.mcap())
            .compression_level(options.compression_level)
            .compression_threads(options.compression_threads)
            .chunk_size(Some(chunk_size_bytes));
        let mut writer =
            Writer::with_options(sink, opts).map_err(err("cannot start the MCAP file"))?;
        let schedule = Schedule::new(&output, model.dt_s);
        let (start_ns, start_utc) = match options.reproducible_start_s {
            Some(s) => (s.saturating_mul(1_000_000_000), metadata::rfc3339_utc(s)),
            None => metadata::now_utc(),
        };
        let settings = LogSettings {
            compression: options.compression.label().into(),
            chunk_size_bytes,
            flush_interval_s: options
                .reproducible_start_s
                .is_none()
                .then_some(flush_interval_s),
        };
        writer
            .write_metadata(&Metadata {
                name: metadata::SCENARIO.into(),
                metadata: metadata::scenario_metadata(&scenario),
            })
            .map_err(err("cannot write the scenario metadata"))?;
        writer
            .write_metadata(&Metadata {
                name: metadata::RUN.into(),
                metadata: metadata::run_metadata(model, source, &start_utc, &schedule, &settings),
            })
            .map_err(err("cannot write the run metadata"))?;
        for (name, text) in [
            (metadata::SCENARIO_GIVEN, source.text.clone()),
            (metadata::SCENARIO_RESOLVED, scenario.to_toml()),
        ] {
            writer
                .attach(&Attachment {
                    log_time: 0,
                    create_time: start_ns,
                    name: name.into(),
                    media_type: metadata::TOML_MEDIA_TYPE.into(),
                    data: Cow::Owned(text.into_bytes()),
                })
                .map_err(err("cannot attach the scenario"))?;
        }
        let mut ids = [0u16; CHANNELS.len()];
        for ((id, c), period) in ids.iter_mut().zip(&CHANNELS).zip(&schedule.periods) {
            let schema = writer
                .add_schema(c.schema_name, SCHEMA_ENCODING, c.schema_text().as_bytes())
                .map_err(err("cannot add a schema"))?;
            *id = writer
                .add_channel(
                    schema,
                    c.topic,
                    MESSAGE_ENCODING,
                    &channel_metadata(*period, model.dt_s),
                )
                .map_err(err("cannot add a channel"))?;
        }
        // The first chunk (schemas and channels) goes out now, so that even a
        // run killed at once leaves a readable file.
        writer
            .flush()
            .map_err(err("cannot flush the file header"))?;
        let capture = Capture::new(model, &output, schedule);
        let slots = capture
            .templates()
            .into_iter()
            .zip(ids)
            .zip(&CHANNELS)
            .zip(&schedule.periods)
            .map(|(((template, channel_id), c), period)| Slot {
                channel_id,
                topic: c.topic,
                template,
                sparse: !matches!(period, Period::Every(_)),
            })
            .collect();
        let mut encoder = Encoder::new(writer, slots, path.clone());
        let mut interest = None;
        if let Some((tap, to_file)) = tap {
            if !to_file {
                interest = Some(tap.interest());
            }
            encoder = encoder.with_tap(tap, to_file);
        }
        let backend = if options.writer_thread {
            Backend::Thread(worker::spawn(encoder)?)
        } else {
            Backend::Inline(Box::new(encoder))
        };
        Ok(Self {
            backend: Some(backend),
            finished: None,
            path,
            capture,
            batch: MessageBatch {
                bytes: Vec::with_capacity(BATCH_BYTES + 64 * 1024),
            },
            peaks: SummaryObserver::new(),
            live: LivePeaks::new(),
            flush_every: options
                .reproducible_start_s
                .is_none()
                .then(|| Duration::from_secs_f64(flush_interval_s.max(1e-3))),
            last_flush: Instant::now(),
            messages: 0,
            last_log_time_ns: 0,
            interest,
            last_planned_step: model.steps,
        })
    }

    /// The run's peaks so far (complete once the run has finished): the same
    /// numbers the log stores as `railvti.summary`.
    pub fn summary(&self) -> &Summary {
        &self.peaks.summary
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// The finished sink, once the run has finished (None before).
    pub fn into_inner(mut self) -> Option<W> {
        self.finished.take()
    }

    fn finished_error(&self) -> LogError {
        LogError::invalid(&self.path, "the log was already finished")
    }

    /// Sends `cmd` to the writer thread; if it has stopped, returns its error.
    fn send(&mut self, cmd: Command) -> Result<(), LogError> {
        let Some(Backend::Thread(w)) = &self.backend else {
            return Err(self.finished_error());
        };
        if w.tx.send(cmd).is_ok() {
            return Ok(());
        }
        Err(self
            .join()
            .err()
            .unwrap_or_else(|| LogError::invalid(&self.path, "the log writer stopped")))
    }

    /// Waits for the writer thread and returns its result; an inline encoder
    /// is dropped, which closes the file without `railvti.summary`.
    fn join(&mut self) -> Result<W, LogError> {
        match self.backend.take() {
            None => Err(self.finished_error()),
            Some(Backend::Inline(encoder)) => {
                drop(encoder);
                Err(LogError::invalid(
                    &self.path,
                    "the log was abandoned before the run finished",
                ))
            }
            Some(Backend::Thread(w)) => {
                drop(w.tx);
                w.handle.join().unwrap_or_else(|_| {
                    Err(LogError::invalid(
                        &self.path,
                        "the log writer thread panicked",
                    ))
                })
            }
        }
    }

    /// Hands the current batch (if any) on and starts a fresh one.
    fn send_batch(&mut self) -> Result<(), LogError> {
        if self.batch.bytes.is_empty() {
            return Ok(());
        }
        match &mut self.backend {
            None => Err(self.finished_error()),
            Some(Backend::Inline(encoder)) => {
                let written = encoder.write_batch(&self.batch.bytes);
                self.batch.bytes.clear();
                written
            }
            Some(Backend::Thread(w)) => {
                let fresh = w
                    .recycled
                    .try_recv()
                    .unwrap_or_else(|_| Vec::with_capacity(BATCH_BYTES + 64 * 1024));
                let full = std::mem::replace(&mut self.batch.bytes, fresh);
                self.send(Command::Batch(full))
            }
        }
    }

    fn observe_step(&mut self, v: &StepView<'_>) -> Result<(), LogError> {
        if self.backend.is_none() {
            return Err(self.finished_error());
        }
        self.last_log_time_ns = crate::messages::time_ns(v.t_s);
        let Self {
            path,
            capture,
            batch,
            messages,
            live,
            interest,
            last_planned_step,
            ..
        } = self;
        // everything at step 0 (the scene takes its reference from it) and at
        // the last planned step (the latest state a later client gets)
        let only = interest
            .as_deref()
            .filter(|_| v.step > 0 && v.step < *last_planned_step);
        capture
            .capture(v, batch, messages, live, only)
            .map_err(|e| LogError::NonFinite {
                path: path.clone(),
                topic: e.topic.into(),
                step: v.step,
            })?;
        if self.batch.bytes.len() >= BATCH_BYTES {
            self.send_batch()?;
        }
        if self
            .flush_every
            .is_some_and(|every| self.last_flush.elapsed() >= every)
        {
            self.flush()?;
        }
        Ok(())
    }

    /// Sends what is batched, then closes the open chunk and flushes it to the
    /// sink, so that everything written so far survives a kill.
    pub fn flush(&mut self) -> Result<(), LogError> {
        self.send_batch()?;
        match &mut self.backend {
            Some(Backend::Inline(encoder)) => encoder.flush()?,
            _ => self.send(Command::Flush)?,
        }
        self.last_flush = Instant::now();
        Ok(())
    }

    /// Writes the channels written at the end of the run (the envelopes
    /// along the line), sends the rest, writes `railvti.peaks` (if the peaks
    /// of what was logged are complete), `railvti.summary` and the summary
    /// section; the sink is then available from [`Self::into_inner`].
    fn close(&mut self) -> Result<(), LogError> {
        loop {
            let Self {
                capture,
                batch,
                messages,
                live,
                last_log_time_ns,
                ..
            } = self;
            if !capture.end_message(batch, messages, live, *last_log_time_ns) {
                break;
            }
            if self.batch.bytes.len() >= BATCH_BYTES {
                self.send_batch()?;
            }
        }
        self.send_batch()?;
        let mut records = Vec::new();
        if let Some(peaks) = std::mem::take(&mut self.live).finish() {
            records.push(Metadata {
                name: record::PEAKS_RECORD.into(),
                metadata: record::to_metadata(&peaks),
            });
        }
        records.push(Metadata {
            name: metadata::SUMMARY.into(),
            metadata: if self.flush_every.is_none() {
                metadata::reproducible_summary_metadata(&self.peaks.summary)
            } else {
                metadata::summary_metadata(&self.peaks.summary)
            },
        });
        self.finished = Some(match self.backend.take() {
            Some(Backend::Inline(encoder)) => encoder.finish(records)?,
            backend => {
                self.backend = backend;
                self.send(Command::Finish(records))?;
                self.join()?
            }
        });
        Ok(())
    }
}

impl<W: Write + Seek + Send + 'static> Drop for McapObserver<W> {
    /// A run that failed: let the writer thread close the file (without
    /// `railvti.summary`) before the caller looks at it.
    fn drop(&mut self) {
        let _ = self.send_batch();
        let _ = self.join();
    }
}

impl<W: Write + Seek + Send + 'static> Observer for McapObserver<W> {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        self.peaks.observe(view)?;
        Ok(self.observe_step(view)?)
    }

    fn finish(&mut self, model: &Model, outcome: &RunOutcome) -> Result<(), ObserverError> {
        self.peaks.finish(model, outcome)?;
        Ok(self.close()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compression_parses_its_labels() {
        for c in [Compression::None, Compression::Lz4, Compression::Zstd] {
            assert_eq!(c.label().parse::<Compression>(), Ok(c));
        }
        assert!(
            "brotli"
                .parse::<Compression>()
                .unwrap_err()
                .contains("none, lz4 or zstd")
        );
    }
}
