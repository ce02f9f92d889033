//! The one error type of the log boundary: every message names the file and
//! says what was found and what was expected.

use std::path::PathBuf;

/// A file or folder that could not be created, opened, read, renamed or
/// written: the one I/O error of railvti's file boundaries (the log's
/// [`LogError::Io`] and the sweep's `SweepError::Io` hold it), naming the path
/// and what was being done.
#[derive(Debug, thiserror::Error)]
#[error("{}: {action}: {source}", .path.display())]
pub struct FileError {
    /// The file or folder.
    pub path: PathBuf,
    /// What was being done (`cannot create`, `cannot rename to run.mcap`).
    pub action: String,
    /// The I/O error.
    #[source]
    pub source: std::io::Error,
}

impl FileError {
    /// The error of `action` on `path`.
    pub fn new(
        path: impl Into<PathBuf>,
        action: impl Into<String>,
        source: std::io::Error,
    ) -> Self {
        Self {
            path: path.into(),
            action: action.into(),
            source,
        }
    }
}

/// An error writing, reading or recovering a railvti MCAP log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The output exists and `--force` was not given.
    #[error("{} already exists; pass --force to replace it (it stays untouched until the new log is complete)", .path.display())]
    Exists {
        /// The existing output.
        path: PathBuf,
    },
    /// A `.partial` log of an earlier (killed) run is in the way.
    #[error(
        "{} exists: a log of an earlier run that did not finish. Recover it with `railvti recover {}`, or pass --force to discard it",
        .path.display(), .path.display()
    )]
    PartialExists {
        /// The stale partial file.
        path: PathBuf,
    },
    /// Another process is writing this `.partial` right now (it holds its lock).
    #[error(
        "{} is being written by another railvti process (the file is locked); wait for it to finish or stop it",
        .path.display()
    )]
    InUse {
        /// The locked partial file.
        path: PathBuf,
    },
    /// A file could not be created, opened, renamed or written.
    #[error(transparent)]
    Io(#[from] FileError),
    /// The MCAP writer or reader failed.
    #[error("{}: {action}: {source}", .path.display())]
    Mcap {
        /// The file (or `<memory>`).
        path: PathBuf,
        /// What was being done.
        action: String,
        /// The MCAP error.
        #[source]
        source: mcap::McapError,
    },
    /// A message could not be encoded or decoded as JSON.
    #[error("{}: message on {topic}: {source}", .path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The channel.
        topic: String,
        /// The JSON error.
        #[source]
        source: serde_json::Error,
    },
    /// A value to be logged is NaN or infinite (JSON cannot hold it).
    #[error("{}: {topic} at step {step}: a value is NaN or infinite; JSON cannot hold it", .path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// The channel.
        topic: String,
        /// The step.
        step: usize,
    },
    /// The scenario's `[output]` settings are not valid.
    #[error("invalid scenario: {0}")]
    Settings(#[from] railvti_core::scenario::ScenarioError),
    /// The file is not what a railvti log should be.
    #[error("{}: {message}", .path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What was found and what was expected.
        message: String,
    },
}

impl LogError {
    /// An [`LogError::Io`] error.
    pub(crate) fn io(
        path: impl Into<PathBuf>,
        action: impl Into<String>,
        source: std::io::Error,
    ) -> Self {
        Self::Io(FileError::new(path, action, source))
    }

    /// An [`LogError::Mcap`] error; an I/O error inside it becomes
    /// [`LogError::Io`], so the message says what the system said (`No space
    /// left on device`), not only that the MCAP writer failed.
    pub(crate) fn mcap(
        path: impl Into<PathBuf>,
        action: impl Into<String>,
        source: mcap::McapError,
    ) -> Self {
        match source {
            mcap::McapError::Io(e) => Self::io(path, action, e),
            source => Self::Mcap {
                path: path.into(),
                action: action.into(),
                source,
            },
        }
    }

    /// An [`LogError::Invalid`] error.
    pub(crate) fn invalid(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Invalid {
            path: path.into(),
            message: message.into(),
        }
    }

    /// Whether this error is the user's to fix (an existing output, a file that
    /// is not a log) rather than a failure of the run.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Self::Exists { .. }
                | Self::PartialExists { .. }
                | Self::Invalid { .. }
                | Self::Settings(_)
        )
    }
}
