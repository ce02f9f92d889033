//! A run from Python, in Rust alone (no Python object is touched here, so it
//! runs with the GIL released): the log writer as `railvti simulate` builds
//! it, with a tap that builds the channels' tables from the very messages
//! the log gets ([`railvti_log::tables::ChannelTables`], the reader's own
//! builder), so the arrays Python gets are those `read_log` gives of the
//! same run's file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use railvti_core::solver::simulate_batch;
use railvti_core::{Model, RunStatus, Summary, simulate};
use railvti_log::Interest;
use railvti_log::channels::CHANNELS;
use railvti_log::tables::{ChannelTable, ChannelTables};
use railvti_log::{
    Compression, DiscardSink, LogOptions, LogTarget, LoggedError, McapObserver, MessageTap,
    ScenarioSource, run_logged,
};

/// What a run gives.
pub struct RunResult {
    /// The summary (`simulate --json`).
    pub summary: Summary,
    /// The tables of the channels asked for, by topic.
    pub channels: BTreeMap<String, ChannelTable>,
    /// The log written, if one was asked for.
    pub log: Option<PathBuf>,
}

/// Why a run gave nothing.
#[derive(Debug)]
pub enum RunFailure {
    /// The log's path or the run's input is wrong (Python: `ValueError`).
    BadInput(String),
    /// The run failed (Python: `RuntimeError`).
    Failed(String),
}

impl From<railvti_log::LogError> for RunFailure {
    fn from(e: railvti_log::LogError) -> Self {
        if e.is_bad_input() {
            RunFailure::BadInput(e.to_string())
        } else {
            RunFailure::Failed(e.to_string())
        }
    }
}

impl From<LoggedError> for RunFailure {
    /// A logged run's error; its message names the `.partial` it kept.
    fn from(e: LoggedError) -> Self {
        if e.is_bad_input() {
            RunFailure::BadInput(e.to_string())
        } else {
            RunFailure::Failed(e.to_string())
        }
    }
}

/// The log writer's tap: every message of a wanted channel into its table.
struct TableTap {
    wanted: Arc<[bool]>,
    tables: Arc<Mutex<(ChannelTables, Option<String>)>>,
}

impl MessageTap for TableTap {
    fn message(&mut self, channel: usize, log_time_ns: u64, json: &[u8]) {
        if !self.wanted.get(channel).copied().unwrap_or(false) {
            return;
        }
        let c = &CHANNELS[channel];
        if let Ok(mut t) = self.tables.lock()
            && t.1.is_none()
            && let Err((index, e)) =
                t.0.push(c.topic, c.schema_name, log_time_ns, json, &|_| true)
        {
            t.1 = Some(format!(
                "message {index} on `{}` is not valid JSON: {e}",
                c.topic
            ));
        }
    }

    /// The channels' last messages again: already taken.
    fn latest(&mut self, _channel: usize, _log_time_ns: u64, _json: &[u8]) {}

    fn interest(&self) -> Arc<Interest> {
        let wanted = Arc::clone(&self.wanted);
        Arc::new(move |i| wanted.get(i).copied().unwrap_or(false))
    }
}

/// Runs `model`, keeping the tables of the channels `wanted` (one flag per
/// entry of [`CHANNELS`]) and writing the log to `log` (as `simulate -o`,
/// `force` replacing an existing file) if given, through the log crate's one
/// logged run: a run that diverges still gives its result (the summary's
/// status says so) and its log; one stopped by an error after writing keeps
/// its `.partial`, which the error names.
pub fn run(
    model: &Model,
    source: &ScenarioSource,
    wanted: Vec<bool>,
    log: Option<(&Path, bool)>,
) -> Result<RunResult, RunFailure> {
    let wanted: Arc<[bool]> = wanted.into();
    let tables = TablesOf::new(&wanted)?;
    let tap = tables.tap(&wanted);
    let (summary, log) = match log {
        None => {
            let mut logger = McapObserver::with_tap(
                DiscardSink::default(),
                "<python>",
                model,
                source,
                &one_core(LogOptions::with_compression(Compression::None)),
                tap,
                false,
            )?;
            let outcome = simulate(model, &mut [&mut logger], None)
                .map_err(|e| RunFailure::Failed(e.to_string()))?;
            let summary = logger.summary().clone();
            drop(logger);
            check_outcome(&outcome.status)?;
            (summary, None)
        }
        Some((path, force)) => {
            let target = LogTarget {
                path,
                force,
                options: one_core(LogOptions::default()),
                tap: Some(tap),
            };
            let run = run_logged(model, source, target, &mut [], None)?;
            check_outcome(&run.outcome.status)?;
            (run.summary, Some(run.path))
        }
    };
    Ok(RunResult {
        summary,
        channels: tables.finish()?,
        log,
    })
}

/// Runs `models` (each with its source), those of one mesh stepped together
/// ([`railvti_core::solver::simulate_batch`]), keeping the tables
/// of the channels `wanted` of each, without logs; each result is what
/// [`run`] gives for that model alone.
pub fn run_many(
    models: &[(Model, ScenarioSource)],
    wanted: Vec<bool>,
) -> Vec<Result<RunResult, RunFailure>> {
    let wanted: Arc<[bool]> = wanted.into();
    let mut runs: Vec<Result<(TablesOf, McapObserver<DiscardSink>), RunFailure>> = models
        .iter()
        .map(|(model, source)| {
            let tables = TablesOf::new(&wanted)?;
            let logger = McapObserver::with_tap(
                DiscardSink::default(),
                "<python>",
                model,
                source,
                &one_core(LogOptions::with_compression(Compression::None)),
                tables.tap(&wanted),
                false,
            )?;
            Ok((tables, logger))
        })
        .collect();
    let mut lists: Vec<[&mut dyn railvti_core::Observer; 1]> = Vec::new();
    let mut started: Vec<&Model> = Vec::new();
    for ((model, _), run) in models.iter().zip(runs.iter_mut()) {
        if let Ok((_, logger)) = run {
            lists.push([logger]);
            started.push(model);
        }
    }
    let mut outcomes = simulate_batch(&started, &mut lists, None).into_iter();
    drop(lists);
    runs.into_iter()
        .map(|run| {
            let (tables, logger) = run?;
            let outcome = outcomes
                .next()
                .expect("an outcome for every run started")
                .map_err(|e| RunFailure::Failed(e.to_string()))?;
            let summary = logger.summary().clone();
            drop(logger);
            check_outcome(&outcome.status)?;
            Ok(RunResult {
                summary,
                channels: tables.finish()?,
                log: None,
            })
        })
        .collect()
}

/// The tables a run's tap fills.
struct TablesOf(Arc<Mutex<(ChannelTables, Option<String>)>>);

impl TablesOf {
    /// Tables declared for the channels `wanted`.
    fn new(wanted: &[bool]) -> Result<Self, RunFailure> {
        let tables = Arc::new(Mutex::new((ChannelTables::new(), None)));
        {
            let mut t = tables
                .lock()
                .map_err(|_| RunFailure::Failed("the tables' lock is poisoned".into()))?;
            for (c, _) in CHANNELS.iter().zip(wanted.iter()).filter(|(_, w)| **w) {
                t.0.declare(c.topic, c.schema_name);
            }
        }
        Ok(Self(tables))
    }

    /// The tap that fills them.
    fn tap(&self, wanted: &Arc<[bool]>) -> Box<dyn MessageTap> {
        Box::new(TableTap {
            wanted: Arc::clone(wanted),
            tables: Arc::clone(&self.0),
        })
    }

    /// The tables, once the writer has let go of them.
    fn finish(self) -> Result<BTreeMap<String, ChannelTable>, RunFailure> {
        let (tables, bad) = Arc::try_unwrap(self.0)
            .map_err(|_| RunFailure::Failed("the log writer still holds the tables".into()))?
            .into_inner()
            .map_err(|_| RunFailure::Failed("the tables' lock is poisoned".into()))?;
        if let Some(bad) = bad {
            return Err(RunFailure::Failed(bad));
        }
        Ok(tables.finish())
    }
}

/// The log encoded on the run's own thread: one core per run, so that runs
/// in N Python threads use N cores (as `railvti sweep` runs them).
fn one_core(options: LogOptions) -> LogOptions {
    LogOptions {
        writer_thread: false,
        ..options
    }
}

/// An interrupted run cannot happen here (nothing sets the stop flag);
/// complete and diverged runs give their result.
fn check_outcome(status: &RunStatus) -> Result<(), RunFailure> {
    match status {
        RunStatus::Interrupted => Err(RunFailure::Failed("the run was interrupted".into())),
        RunStatus::Complete | RunStatus::Diverged { .. } => Ok(()),
    }
}
