//! The one error type of the sweep boundary. A bad study
//! ([`SweepError::is_bad_input`]) names the study file, the field and the
//! value; a failure of the sweep itself names the file it could not write. A failed *run* is not an error: it is a
//! row with status `failed` in the manifest.

use std::path::PathBuf;

use railvti_log::FileError;

/// An error of `railvti sweep` that stops the whole sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The study file could not be read.
    #[error("cannot read study {}: {source}", .path.display())]
    ReadStudy {
        /// The study file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The study is not valid TOML or has unknown or mistyped fields.
    #[error("{}: {message}", .path.display())]
    StudyParse {
        /// The study file.
        path: PathBuf,
        /// What the parser said (line, column, field).
        message: String,
    },
    /// A field of the study holds an impossible value.
    #[error("{}: {field} = {value}: expected {expected}", .path.display())]
    StudyInvalid {
        /// The study file.
        path: PathBuf,
        /// The field, e.g. `axis[1].count`.
        field: String,
        /// The value found.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The base scenario file named by the study could not be read.
    #[error("{}: scenario = {}: cannot read it: {source}", .study.display(), .path.display())]
    ReadScenario {
        /// The study file.
        study: PathBuf,
        /// The scenario file (resolved against the study's folder).
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Not one combination of the study gives a valid scenario.
    #[error("{}: none of the {runs} combinations is a valid scenario; the first, `{first_run}`, fails with: {first_error}", .path.display())]
    NoValidCombination {
        /// The study file.
        path: PathBuf,
        /// Number of combinations.
        runs: usize,
        /// Name of the first combination.
        first_run: String,
        /// Its error.
        first_error: String,
    },
    /// `--shard I/N` is malformed or out of range.
    #[error("--shard {text}: {message}")]
    BadShard {
        /// The argument as given.
        text: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The arguments do not fit together.
    #[error("{0}")]
    Usage(String),
    /// A manifest could not be parsed, or manifests to merge do not fit together.
    #[error("{}: {message}", .path.display())]
    Manifest {
        /// The manifest (or folder).
        path: PathBuf,
        /// What was found and what was expected.
        message: String,
    },
    /// Another `railvti sweep` is running into the same manifest.
    #[error(
        "{}: another railvti sweep is writing this manifest right now ({} is locked); wait for it to finish or stop it",
        .manifest.display(), .lock.display()
    )]
    Busy {
        /// The manifest both sweeps would write.
        manifest: PathBuf,
        /// Its lock file.
        lock: PathBuf,
    },
    /// A file or folder of the sweep could not be written or read.
    #[error(transparent)]
    Io(#[from] FileError),
}

impl SweepError {
    /// Whether the input is at fault (the study, the arguments, a
    /// manifest), not the sweep's files or another sweep holding the folder.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Io(_) | Self::Busy { .. })
    }

    /// An [`SweepError::Io`] error.
    pub fn io(path: impl Into<PathBuf>, action: impl Into<String>, source: std::io::Error) -> Self {
        Self::Io(FileError::new(path, action, source))
    }

    /// A [`SweepError::StudyInvalid`] error.
    pub(crate) fn invalid(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        value: impl ToString,
        expected: impl Into<String>,
    ) -> Self {
        Self::StudyInvalid {
            path: path.into(),
            field: field.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}
