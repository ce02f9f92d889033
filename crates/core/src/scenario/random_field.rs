//! `[[track.support.random_fields]]`: a random field of one support property
//! along the line, multiplying what the track, its sections, ramps, CSV rows
//! and sleeper ranges give there.

use serde::{Deserialize, Serialize};

use crate::random::{Correlation, Distribution};

/// The support property a field multiplies.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FieldProperty {
    /// The continuous foundation's modulus, one value per element.
    Modulus,
    /// The pad stiffness, one value per sleeper.
    PadStiffness,
    /// The ballast stiffness, one value per sleeper.
    BallastStiffness,
    /// The sleeper mass, one value per sleeper.
    SleeperMass,
}

impl FieldProperty {
    /// Whether its values sit on the sleepers (else on the elements).
    pub fn on_sleepers(self) -> bool {
        self != Self::Modulus
    }
}

/// The one-point distribution of a field's factor (mean 1).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FieldMarginal {
    /// Log-normal: `exp(sigma z - sigma^2 / 2)`, `sigma^2 = ln(1 + cov^2)`.
    Lognormal,
    /// Normal `1 + cov z`, truncated below `floor`.
    Normal,
    /// Gamma of shape `1 / cov^2`, by its quantile of `Phi(z)`.
    Gamma,
}

/// A random field of a support property by chainage: the property is its
/// deterministic value times `F^-1(Phi(z(x)))`, with `z` a stationary
/// standard Gaussian field of the given correlation (of `z`; for the
/// log-normal factor the factor's own correlation is
/// `(exp(sigma^2 rho) - 1) / (exp(sigma^2) - 1)`) and `F` the factor's
/// distribution of mean 1 and coefficient of variation `cov`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RandomField {
    /// What it multiplies.
    pub property: FieldProperty,
    /// The factor's distribution (default log-normal).
    #[serde(default = "default_marginal")]
    pub distribution: FieldMarginal,
    /// The factor's coefficient of variation (std / mean), >= 0; 0 leaves
    /// the property as it is.
    pub cov: f64,
    /// The Gaussian field's correlation length `theta` (m).
    pub correlation_length_m: f64,
    /// Its correlation function (default exponential).
    #[serde(default)]
    pub correlation: Correlation,
    /// The normal factor's floor (a fraction of the mean, in (0, 1); default
    /// 0.05): the factor is drawn from the normal conditioned on being above it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<f64>,
    /// The seed of the field.
    pub seed: u64,
}

fn default_marginal() -> FieldMarginal {
    FieldMarginal::Lognormal
}

/// The normal factor's default floor.
pub const DEFAULT_NORMAL_FLOOR: f64 = 0.05;

impl RandomField {
    /// The factor's distribution (mean 1, this CoV).
    pub fn factor_distribution(&self) -> Distribution {
        match self.distribution {
            FieldMarginal::Lognormal => Distribution::Lognormal {
                mean: 1.0,
                cov: self.cov,
            },
            FieldMarginal::Normal => Distribution::Normal {
                mean: 1.0,
                std: self.cov,
                floor: Some(self.floor.unwrap_or(DEFAULT_NORMAL_FLOOR)),
            },
            FieldMarginal::Gamma => Distribution::Gamma {
                mean: 1.0,
                cov: self.cov,
            },
        }
    }
}
