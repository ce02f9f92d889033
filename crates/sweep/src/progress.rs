//! What a sweep tells whoever shows its progress ([`SweepProgress`]): what it
//! will run, each run that finishes, the end. How it is shown (a bar, a line
//! per run, nothing) is the caller's: the command line draws it.

use std::fmt;
use std::sync::{Arc, Mutex};

use super::manifest::Row;

/// Watches a sweep. Every method does nothing by default.
pub trait SweepProgress: Send {
    /// The sweep will run `to_run` runs; `line` says what it planned.
    fn planned(&mut self, _line: &str, _to_run: usize) {}
    /// A run finished with `row`: the `done`-th of `to_run`.
    fn finished(&mut self, _row: &Row, _done: usize, _to_run: usize) {}
    /// The sweep is over (its report follows).
    fn finish(&mut self) {}
}

/// Where a sweep reports its progress: a shared [`SweepProgress`], or
/// nowhere (the default: library use, tests).
#[derive(Clone, Default)]
pub struct ProgressSink(Option<Arc<Mutex<dyn SweepProgress>>>);

impl ProgressSink {
    /// Reports to `progress`.
    pub fn new(progress: impl SweepProgress + 'static) -> Self {
        Self(Some(Arc::new(Mutex::new(progress))))
    }

    /// Calls `f` on the progress, if there is one.
    pub(crate) fn with(&self, f: impl FnOnce(&mut dyn SweepProgress)) {
        if let Some(p) = &self.0 {
            // a panic while drawing leaves the drawing, not the sweep, broken
            let mut guard = p.lock().unwrap_or_else(|e| e.into_inner());
            f(&mut *guard);
        }
    }
}

impl fmt::Debug for ProgressSink {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.0.is_some() {
            "ProgressSink(shown)"
        } else {
            "ProgressSink(none)"
        })
    }
}
