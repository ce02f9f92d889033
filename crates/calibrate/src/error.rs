//! What can go wrong in a calibration.

use railvti_core::scenario::ScenarioError;

/// A calibration's error.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// The measurement file cannot be read or cannot mean what it says.
    #[error("{0}")]
    Measured(ScenarioError),
    /// A `--fit` or `--fit-field` request is impossible (key, bounds).
    #[error("{option} {key}: {message}")]
    Unknown {
        /// The option (`--fit`, `--fit-field`, `--section-m`).
        option: &'static str,
        /// The key or text given.
        key: String,
        /// Why.
        message: String,
    },
    /// The scenario (before any fitted value) is not valid.
    #[error("invalid scenario: {0}")]
    Scenario(ScenarioError),
    /// The data and the model do not fit together (a chainage the run never
    /// reaches, fewer data than unknowns, a quantity the vehicle has not).
    #[error("{0}")]
    Mismatch(String),
    /// A forward run failed at the starting values.
    #[error("the model run failed: {0}")]
    Run(String),
}

impl CalibrationError {
    /// Whether the error is the input's (exit 2), not a failed run's.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Run(_))
    }

    pub(crate) fn unknown(option: &'static str, key: &str, message: impl Into<String>) -> Self {
        Self::Unknown {
            option,
            key: key.to_string(),
            message: message.into(),
        }
    }
}
