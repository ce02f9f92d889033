//! One logged run: the only place that creates a log's `.partial`, writes
//! the run into it (with the live view's or Python's [`MessageTap`], if
//! any) and then renames it or leaves it. `railvti simulate -o`, every run
//! of a sweep, `railvti.simulate(log=...)` in Python ([`run_logged`]) and
//! the receptance log ([`PartialLog`]) follow the one policy:
//!
//! - **The log was finished** (the run ended `complete`, `diverged` or
//!   `interrupted`; a receptance written whole): the `.partial` is renamed
//!   to the final path. The log's status says how the run ended.
//! - **Nothing of the run was written** (the output exists, its folder does
//!   not, the `.partial` cannot be created or its head cannot be written;
//!   the run found no static equilibrium or could not factor its matrices,
//!   so it never logged a step): no `.partial` is left
//!   ([`LoggedError::NotCreated`], [`LoggedError::NotStarted`]).
//! - **The run or the writing stopped with an error after something was
//!   written** (a full disk, a value that cannot be logged, a failed
//!   rename): the `.partial` is kept, since `railvti recover` rescues its
//!   complete chunks, and the error names it ([`LoggedError::Kept`]).
//!
//! An existing file at the final path is never touched before the rename
//! ([`OutputFile`]).

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use railvti_core::Observer;
use railvti_core::Summary;
use railvti_core::model::Model;
use railvti_core::solver::RunOutcome;
use railvti_core::solver::run::{RunError, simulate};
use railvti_core::solver::simulate_batch;

use crate::error::LogError;
use crate::metadata::ScenarioSource;
use crate::output::OutputFile;
use crate::worker::MessageTap;
use crate::writer::{LogOptions, McapObserver};

/// Why a logged run or write gave no log, and what it left on disk.
#[derive(Debug, thiserror::Error)]
pub enum LoggedError {
    /// The log could not be created or started; no `.partial` is left.
    #[error(transparent)]
    NotCreated(LogError),
    /// The run failed before it logged a step; its `.partial` was removed.
    #[error(transparent)]
    NotStarted(RunError),
    /// The run or the writing stopped after something was written: what
    /// was written is kept in `partial`.
    #[error(
        "{cause}; what was written is kept in {} (`railvti recover {}` rescues its complete chunks)",
        .partial.display(), .partial.display()
    )]
    Kept {
        /// What stopped it.
        cause: Cause,
        /// The `.partial` kept.
        partial: PathBuf,
    },
}

/// What stopped a run whose `.partial` is kept.
#[derive(Debug, thiserror::Error)]
pub enum Cause {
    /// The log could not be written, finished or renamed.
    #[error(transparent)]
    Log(LogError),
    /// The run failed (an observer, the moving window's matrices).
    #[error(transparent)]
    Run(RunError),
}

impl LoggedError {
    /// Whether the user's input is at fault (an existing output, a folder
    /// that does not exist, a `.partial` in the way): only before anything
    /// was written.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, Self::NotCreated(e) if e.is_bad_input())
    }

    /// The `.partial` left on disk, if any.
    pub fn kept(&self) -> Option<&Path> {
        match self {
            Self::Kept { partial, .. } => Some(partial),
            _ => None,
        }
    }
}

/// A log being written into its `.partial`, which it renames or leaves by
/// the policy of this module.
#[derive(Debug)]
pub struct PartialLog {
    out: OutputFile,
}

impl PartialLog {
    /// Creates `path.partial` (see [`OutputFile::create`]); on failure no
    /// `.partial` is left.
    pub fn create(path: &Path, force: bool) -> Result<(Self, BufWriter<File>), LoggedError> {
        let (out, sink) = OutputFile::create(path, force).map_err(LoggedError::NotCreated)?;
        Ok((Self { out }, sink))
    }

    /// The `.partial` being written: the path to name in the writer's errors.
    pub fn partial(&self) -> &Path {
        self.out.partial()
    }

    /// Renames the finished log to its final path; if that fails, the
    /// `.partial` (a whole log) is kept.
    pub fn commit(self, sink: BufWriter<File>) -> Result<PathBuf, LoggedError> {
        let partial = self.partial().to_path_buf();
        self.out.commit(sink).map_err(|e| LoggedError::Kept {
            cause: Cause::Log(e),
            partial,
        })
    }

    /// Nothing of the run was written: removes the `.partial` and returns
    /// `error` (kept after all, named, if it cannot be removed).
    pub fn remove(self, error: LoggedError) -> LoggedError {
        let partial = self.partial().to_path_buf();
        match self.out.discard() {
            Ok(()) => error,
            Err(e) => LoggedError::Kept {
                cause: Cause::Log(e),
                partial,
            },
        }
    }

    /// Something was written when `cause` stopped it: keeps the `.partial`.
    pub fn keep(self, cause: Cause) -> LoggedError {
        LoggedError::Kept {
            cause,
            partial: self.partial().to_path_buf(),
        }
    }
}

/// Where and how a run is logged.
pub struct LogTarget<'a> {
    /// The final path (`run.mcap`); the run is written to `run.mcap.partial`.
    pub path: &'a Path,
    /// Replace an existing file (only once the new log is finished) and a stale `.partial`.
    pub force: bool,
    /// How the log is written.
    pub options: LogOptions,
    /// Every encoded message also goes to this tap (the live view, Python's tables).
    pub tap: Option<Box<dyn MessageTap>>,
}

/// A run whose log was finished and renamed to its final path.
#[derive(Debug)]
pub struct LoggedRun {
    /// How the run ended (its status: complete, diverged or interrupted).
    pub outcome: RunOutcome,
    /// The run's peaks (`simulate --json`).
    pub summary: Summary,
    /// Messages written.
    pub messages: u64,
    /// The log, at its final path.
    pub path: PathBuf,
    /// Its size (bytes).
    pub bytes: u64,
}

/// Runs `model` into the log `target`, the logger first among the
/// observers, then `extra` (a pacer, a progress bar); `stop` ends the run at
/// the current step (status `interrupted`). The `.partial` is renamed or
/// left by the policy of this module.
pub fn run_logged<'o>(
    model: &Model,
    source: &ScenarioSource,
    target: LogTarget<'_>,
    extra: &mut [&mut (dyn Observer + 'o)],
    stop: Option<&AtomicBool>,
) -> Result<LoggedRun, LoggedError> {
    let mut open = OpenLog::create(model, source, target)?;
    let mut observers: Vec<&mut dyn Observer> = Vec::with_capacity(1 + extra.len());
    observers.push(&mut open.logger);
    for o in extra.iter_mut() {
        observers.push(&mut **o);
    }
    let result = simulate(model, &mut observers, stop);
    drop(observers);
    open.close(result)
}

/// One log item of a batch ([`run_logged_batch`]): a model, its scenario's
/// text and where its log goes.
pub struct BatchItem<'a> {
    /// The model.
    pub model: &'a Model,
    /// Its scenario as the log records it.
    pub source: &'a ScenarioSource,
    /// Its log.
    pub target: LogTarget<'a>,
}

/// Runs `items` stepped together where they share a mesh
/// ([`railvti_core::solver::simulate_batch`]), each into its own log by the
/// policy of [`run_logged`]; each result is what `run_logged` gives for that
/// item alone (its log the same, bit for bit, but for its wall times).
pub fn run_logged_batch(
    items: Vec<BatchItem<'_>>,
    stop: Option<&AtomicBool>,
) -> Vec<Result<LoggedRun, LoggedError>> {
    let models: Vec<&Model> = items.iter().map(|i| i.model).collect();
    let mut opened: Vec<Result<OpenLog, LoggedError>> = items
        .into_iter()
        .map(|i| OpenLog::create(i.model, i.source, i.target))
        .collect();
    let mut started: Vec<&Model> = Vec::new();
    let mut lists: Vec<[&mut dyn Observer; 1]> = Vec::new();
    for (model, o) in models.iter().zip(opened.iter_mut()) {
        if let Ok(open) = o {
            started.push(model);
            lists.push([&mut open.logger]);
        }
    }
    let results = simulate_batch(&started, &mut lists, stop);
    drop(lists);
    let mut results = results.into_iter();
    opened
        .into_iter()
        .map(|o| {
            let open = o?;
            let result = results.next().expect("a result for every log opened");
            open.close(result)
        })
        .collect()
}

/// A log opened for a run: its `.partial` and its writer.
struct OpenLog {
    log: PartialLog,
    partial: PathBuf,
    logger: McapObserver<BufWriter<File>>,
}

impl OpenLog {
    /// Creates the `.partial` of `target` and starts `model`'s log in it.
    fn create(
        model: &Model,
        source: &ScenarioSource,
        target: LogTarget<'_>,
    ) -> Result<Self, LoggedError> {
        let (log, sink) = PartialLog::create(target.path, target.force)?;
        let partial = log.partial().to_path_buf();
        let started = match target.tap {
            None => McapObserver::new(sink, &partial, model, source, &target.options),
            Some(tap) => {
                McapObserver::with_tap(sink, &partial, model, source, &target.options, tap, true)
            }
        };
        match started {
            Ok(logger) => Ok(Self {
                log,
                partial,
                logger,
            }),
            Err(e) => Err(log.remove(LoggedError::NotCreated(e))),
        }
    }

    /// The run ended with `result`: finishes the log and renames it, or
    /// keeps or removes its `.partial` by this module's policy.
    fn close(self, result: Result<RunOutcome, RunError>) -> Result<LoggedRun, LoggedError> {
        let Self {
            log,
            partial,
            logger,
        } = self;
        let outcome = match result {
            Ok(outcome) => outcome,
            Err(e) => {
                let wrote = logger.messages() > 0;
                // The writer closes the file (without `railvti.summary`) first.
                drop(logger);
                return Err(if wrote {
                    log.keep(Cause::Run(e))
                } else {
                    log.remove(LoggedError::NotStarted(e))
                });
            }
        };
        let summary = logger.summary().clone();
        let messages = logger.messages();
        let Some(sink) = logger.into_inner() else {
            return Err(log.keep(Cause::Log(LogError::invalid(
                &partial,
                "the log was not finished",
            ))));
        };
        let path = log.commit(sink)?;
        let bytes = std::fs::metadata(&path).map_or(0, |m| m.len());
        Ok(LoggedRun {
            outcome,
            summary,
            messages,
            path,
            bytes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use railvti_core::scenario::{Scenario, parse_override};
    use railvti_core::solver::RunStatus;
    use railvti_core::{ObserverError, StepView};

    fn temp_dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("railvti-logged-run-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// The baseline, 0.2 m of it.
    fn model() -> Model {
        let mut s = Scenario::default();
        s.vehicle.end_m = s.vehicle.start_m + 0.2;
        Model::build(&s).unwrap()
    }

    fn target(path: &Path) -> LogTarget<'_> {
        LogTarget {
            path,
            force: false,
            options: LogOptions::default(),
            tap: None,
        }
    }

    /// An observer that fails at step `at`.
    struct FailAt(usize);

    impl Observer for FailAt {
        fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
            if v.step == self.0 {
                return Err(format!("a test failure at step {}", v.step).into());
            }
            Ok(())
        }
    }

    #[test]
    fn a_complete_run_is_renamed_and_leaves_no_partial() {
        let dir = temp_dir("complete");
        let path = dir.join("run.mcap");
        let run = run_logged(
            &model(),
            &ScenarioSource::default(),
            target(&path),
            &mut [],
            None,
        )
        .unwrap();
        assert_eq!(run.outcome.status, RunStatus::Complete);
        assert_eq!(run.path, path);
        assert_eq!(run.bytes, std::fs::metadata(&path).unwrap().len());
        assert!(run.messages > 0);
        assert!(!crate::partial_path(&path).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_run_stopped_by_an_error_after_writing_keeps_its_partial_and_names_it() {
        let dir = temp_dir("stopped");
        let path = dir.join("run.mcap");
        let e = run_logged(
            &model(),
            &ScenarioSource::default(),
            target(&path),
            &mut [&mut FailAt(3)],
            None,
        )
        .unwrap_err();
        let partial = crate::partial_path(&path);
        assert_eq!(e.kept(), Some(partial.as_path()));
        assert!(!e.is_bad_input());
        let text = e.to_string();
        assert!(text.contains("a test failure at step 3"), "{text}");
        assert!(
            text.contains(&format!(
                "what was written is kept in {}",
                partial.display()
            )),
            "{text}"
        );
        assert!(partial.exists() && !path.exists());
        // what it holds is the run's head, which `recover` rescues
        let info = crate::read_info(&partial).unwrap();
        assert!(info.summary.is_none() && info.messages > 0, "{info:?}");
        // and the next run into the path is told so
        let e = run_logged(
            &model(),
            &ScenarioSource::default(),
            target(&path),
            &mut [],
            None,
        )
        .unwrap_err();
        assert!(
            matches!(e, LoggedError::NotCreated(LogError::PartialExists { .. })),
            "{e}"
        );
        assert!(e.is_bad_input());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_diverged_run_is_a_finished_log_under_its_name() {
        let dir = temp_dir("diverged");
        let path = dir.join("run.mcap");
        // a 10 000 km bump (as tests/no_nonfinite_logged.rs): Newton gives up
        let overrides: Vec<_> = [
            "irregularity=[{kind=\"v_dip\",x_m=30.0,depth_mm=-1e10}]",
            "solver.max_penetration_mm=1e300",
            "vehicle.end_m=31",
        ]
        .iter()
        .map(|o| parse_override(o).unwrap())
        .collect();
        let s = Scenario::parse_with_overrides("", "<test>", &overrides).unwrap();
        let m = Model::build(&s).unwrap();
        let run = run_logged(&m, &ScenarioSource::default(), target(&path), &mut [], None).unwrap();
        assert!(
            matches!(run.outcome.status, RunStatus::Diverged { .. }),
            "{:?}",
            run.outcome.status
        );
        assert_eq!(run.summary.status, "diverged");
        assert!(!crate::partial_path(&path).exists());
        assert_eq!(
            crate::read_info(&path).unwrap().status,
            crate::LogStatus::Diverged
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_run_that_cannot_start_leaves_no_file() {
        let dir = temp_dir("not-started");
        let path = dir.join("no-such-folder").join("run.mcap");
        let e = run_logged(
            &model(),
            &ScenarioSource::default(),
            target(&path),
            &mut [],
            None,
        )
        .unwrap_err();
        assert!(matches!(e, LoggedError::NotCreated(_)), "{e}");
        assert!(e.is_bad_input() && e.kept().is_none(), "{e}");
        assert!(!dir.join("no-such-folder").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_run_that_never_logged_a_step_removes_its_partial() {
        let dir = temp_dir("no-step");
        let path = dir.join("run.mcap");
        let mut m = model();
        // a track without stiffness has no static equilibrium
        let (n, band) = (m.track.stiffness.size(), m.track.stiffness.half_bandwidth());
        m.track.stiffness = railvti_core::linalg::banded::SymBanded::zeros(n, band);
        let e =
            run_logged(&m, &ScenarioSource::default(), target(&path), &mut [], None).unwrap_err();
        assert!(
            matches!(e, LoggedError::NotStarted(RunError::Static(_))),
            "{e}"
        );
        assert!(e.kept().is_none() && !e.is_bad_input(), "{e}");
        assert!(!e.to_string().contains(".partial"), "{e}");
        assert!(!crate::partial_path(&path).exists() && !path.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failure_before_anything_was_written_removes_the_partial() {
        let dir = temp_dir("removed");
        let path = dir.join("run.mcap");
        let (log, _sink) = PartialLog::create(&path, false).unwrap();
        assert!(crate::partial_path(&path).exists());
        let e = log.remove(LoggedError::NotCreated(LogError::invalid(&path, "a test")));
        assert!(e.kept().is_none(), "{e}");
        assert!(!crate::partial_path(&path).exists() && !path.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
