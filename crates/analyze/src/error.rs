//! What can go wrong while analyzing logs. Every message names the file (or
//! the option) and says what was found and what was expected.

use std::path::PathBuf;

use railvti_log::tables::ReadError;
use thiserror::Error;

/// An error of `railvti analyze`.
#[derive(Debug, Error)]
pub enum AnalyzeError {
    /// A path given on the command line does not exist or cannot be listed.
    #[error("{path}: {message}")]
    Path {
        /// The path.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// No `*.mcap` file was found under the given paths.
    #[error("no .mcap file found in {0}")]
    NoFiles(String),
    /// The file cannot be read, does not start like an MCAP file, or holds a
    /// message that is not JSON ([`ReadError`]).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The file holds no `railvti.scenario` metadata record.
    #[error(
        "{path}: no `{record}` metadata record: not a railvti log, or the run was killed before it was written"
    )]
    MissingScenario {
        /// The file.
        path: PathBuf,
        /// The record name looked for.
        record: String,
    },
    /// A peak that was asked for needs a channel the file does not have.
    #[error(
        "{path}: `{peak}` needs channel `{channel}`, which has no messages in the file (channels with messages: {present})"
    )]
    MissingChannel {
        /// The file.
        path: PathBuf,
        /// The requested peak (column) name.
        peak: String,
        /// The channel it needs.
        channel: String,
        /// The channels the file has.
        present: String,
    },
    /// A column named on the command line does not exist.
    #[error("{option}: no column `{name}` in the {table} table{hint}")]
    UnknownColumn {
        /// The option that named it (`--fit`, `--by`).
        option: String,
        /// The name given.
        name: String,
        /// The table searched.
        table: String,
        /// Close matches, formatted (may be empty).
        hint: String,
    },
    /// An input file other than a log (a degradation loop's records or
    /// level) is missing, too large or malformed.
    #[error("{path}: {message}")]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong, where (line), and what was expected.
        message: String,
    },
    /// A command-line value is malformed.
    #[error("{option}: {message}")]
    Usage {
        /// The option.
        option: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// polars refused an operation (a bug or an unexpected column type).
    #[error("{context}: {source}")]
    Polars {
        /// What was being done.
        context: String,
        /// polars' error.
        source: polars::error::PolarsError,
    },
    /// Writing an output file failed.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The output file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl AnalyzeError {
    /// Whether the error is the user's input (exit code 2) rather than a failure
    /// of the machine (exit code 1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(
            self,
            AnalyzeError::Polars { .. } | AnalyzeError::Write { .. }
        )
    }

    /// Whether the error concerns one input file, so `--keep-going` may skip it.
    pub fn is_per_file(&self) -> bool {
        matches!(
            self,
            AnalyzeError::Read(_)
                | AnalyzeError::MissingScenario { .. }
                | AnalyzeError::MissingChannel { .. }
        )
    }
}

/// Wraps a polars error with what was being done.
pub(crate) fn polars_err(
    context: impl Into<String>,
) -> impl FnOnce(polars::error::PolarsError) -> AnalyzeError {
    let context = context.into();
    move |source| AnalyzeError::Polars { context, source }
}
