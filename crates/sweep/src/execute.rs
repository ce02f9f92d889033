//! One run of a sweep: build the model, stream the run into its MCAP file
//! through the log crate's one logged run (`<name>.mcap.partial`, renamed
//! when finished, or left by its policy), return its summary; or a batch of
//! runs stepped together, each into its own log. This is the only place of
//! the sweep that writes logs.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use railvti_core::Summary;
use railvti_core::model::Model;
use railvti_core::scenario::Scenario;
use railvti_log::{BatchItem, LogOptions, LogTarget, ScenarioSource, run_logged, run_logged_batch};

/// Runs `scenario` into `path`, replacing an existing file or stale `.partial`
/// only once the new log is finished. The returned summary's `status` says how
/// the run ended (`complete`, `diverged`, `interrupted`); the file is renamed
/// in every one of these cases. An `Err` says why there is no log: the model
/// cannot be built or the log cannot be started (no file is left), or the
/// run stopped with an error after writing (the message names the
/// `.partial` kept, which `railvti recover` rescues).
pub fn execute(
    scenario: &Scenario,
    source: &ScenarioSource,
    path: &Path,
    stop: Option<&AtomicBool>,
) -> Result<Summary, String> {
    let model = build(scenario)?;
    run_logged(&model, source, target(path), &mut [], stop)
        .map(|run| run.summary)
        .map_err(|e| e.to_string())
}

/// Runs `runs` (each a scenario, its source and its log's path) stepped
/// together in one batch ([`run_logged_batch`]), each result what
/// [`execute`] gives for that run alone. Runs whose model cannot be built
/// fail alone; runs of another mesh than the others run alone.
pub fn execute_batch(
    runs: &[(&Scenario, ScenarioSource, &Path)],
    stop: Option<&AtomicBool>,
) -> Vec<Result<Summary, String>> {
    let models: Vec<Result<Model, String>> = runs.iter().map(|(s, _, _)| build(s)).collect();
    let items: Vec<BatchItem<'_>> = models
        .iter()
        .zip(runs)
        .filter_map(|(m, (_, source, path))| {
            m.as_ref().ok().map(|model| BatchItem {
                model,
                source,
                target: target(path),
            })
        })
        .collect();
    let mut batch = run_logged_batch(items, stop).into_iter();
    models
        .iter()
        .map(|m| {
            m.as_ref().map_err(Clone::clone).and_then(|_| {
                batch
                    .next()
                    .expect("a result for every model built")
                    .map(|run| run.summary)
                    .map_err(|e| e.to_string())
            })
        })
        .collect()
}

fn build(scenario: &Scenario) -> Result<Model, String> {
    Model::build(scenario).map_err(|e| format!("invalid scenario: {e}"))
}

/// A run's log at `path`, replaced once finished.
fn target(path: &Path) -> LogTarget<'_> {
    LogTarget {
        path,
        force: true,
        // One core per run: the sweep already runs one run per core, so the log is
        // encoded on the run's own thread rather than on a writer thread.
        options: LogOptions {
            writer_thread: false,
            ..LogOptions::default()
        },
        tap: None,
    }
}
