//! One run of a sweep: build the model, stream the run into its MCAP file
//! through the log's writer (`<name>.mcap.partial`, renamed when finished),
//! return its summary. This is the only place of the sweep that writes logs.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use railvti_core::model::Model;
use railvti_core::scenario::Scenario;
use railvti_core::solver::simulate;
use railvti_core::summary::Summary;
use railvti_log::{LogOptions, McapObserver, OutputFile, ScenarioSource};

/// Runs `scenario` into `path`, replacing an existing file or stale `.partial`
/// only once the new log is finished. The returned summary's `status` says how
/// the run ended (`complete`, `diverged`, `interrupted`); the file is kept in
/// every one of these cases. An `Err` (the model cannot be built, the log
/// cannot be written) leaves no file behind and says why.
pub fn execute(
    scenario: &Scenario,
    source: &ScenarioSource,
    path: &Path,
    stop: Option<&AtomicBool>,
) -> Result<Summary, String> {
    let model = Model::build(scenario).map_err(|e| format!("invalid scenario: {e}"))?;
    let (out, sink) = OutputFile::create(path, true).map_err(|e| e.to_string())?;
    // One core per run: the sweep already runs one run per core, so the log is
    // encoded on the run's own thread rather than on a writer thread.
    let options = LogOptions {
        writer_thread: false,
        ..LogOptions::default()
    };
    let mut log = match McapObserver::new(sink, path, &model, source, &options) {
        Ok(log) => log,
        Err(e) => {
            let _ = out.discard();
            return Err(e.to_string());
        }
    };
    if let Err(e) = simulate(&model, &mut [&mut log], stop) {
        drop(log);
        let _ = out.discard();
        return Err(e.to_string());
    }
    let summary = log.summary().clone();
    let Some(sink) = log.into_inner() else {
        let _ = out.discard();
        return Err(format!("{}: the log was not finished", path.display()));
    };
    out.commit(sink).map_err(|e| e.to_string())?;
    Ok(summary)
}
