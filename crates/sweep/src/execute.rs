//! One run of a sweep: build the model, stream the run into its MCAP file
//! through the log crate's one logged run (`<name>.mcap.partial`, renamed
//! when finished, or left by its policy), return its summary. This is the
//! only place of the sweep that writes logs.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use railvti_core::Summary;
use railvti_core::model::Model;
use railvti_core::scenario::Scenario;
use railvti_log::{LogOptions, LogTarget, ScenarioSource, run_logged};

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
    let model = Model::build(scenario).map_err(|e| format!("invalid scenario: {e}"))?;
    let target = LogTarget {
        path,
        force: true,
        // One core per run: the sweep already runs one run per core, so the log is
        // encoded on the run's own thread rather than on a writer thread.
        options: LogOptions {
            writer_thread: false,
            ..LogOptions::default()
        },
        tap: None,
    };
    run_logged(&model, source, target, &mut [], stop)
        .map(|run| run.summary)
        .map_err(|e| e.to_string())
}
