//! Resuming: a planned run is skipped when its `.mcap` exists, is a finished
//! log with status `complete`, and the resolved scenario embedded in it equals
//! the one planned now. Anything else (no file, a `.partial` of a killed run,
//! a truncated, diverged or interrupted log, a changed scenario) is redone.

use std::path::Path;

use railvti_core::Summary;
use railvti_core::scenario::Scenario;
use railvti_log::{LogStatus, partial_path, read_info, read_scenario};

/// What is on disk for a planned run.
#[derive(Clone, Debug, PartialEq)]
pub enum Existing {
    /// A complete log of exactly this scenario: skip the run, reuse its summary.
    Done(Box<Summary>),
    /// The run must be (re)done, and why.
    Redo(String),
}

impl Existing {
    /// Whether the run can be skipped.
    pub fn is_done(&self) -> bool {
        matches!(self, Self::Done(_))
    }
}

/// Checks the log at `path` against the `planned` scenario.
pub fn check(path: &Path, planned: &Scenario) -> Existing {
    if !path.exists() {
        return Existing::Redo(if partial_path(path).exists() {
            "only a .partial of an unfinished run".into()
        } else {
            "not run yet".into()
        });
    }
    let info = match read_info(path) {
        Ok(i) => i,
        Err(e) => return Existing::Redo(format!("unreadable: {e}")),
    };
    if !info.finished_file || info.status != LogStatus::Complete {
        let what = if info.finished_file {
            ""
        } else {
            ", file truncated"
        };
        return Existing::Redo(format!("status {}{what}", info.status.label()));
    }
    let Some(summary) = info.summary else {
        return Existing::Redo("no summary in the log".into());
    };
    match read_scenario(path) {
        Ok(s) if &s == planned => Existing::Done(Box::new(summary)),
        Ok(_) => Existing::Redo("its scenario differs from the planned one".into()),
        Err(e) => Existing::Redo(format!("no readable scenario: {e}")),
    }
}
