//! Scenario pieces more than one benchmark builds.

use railvti::random::Correlation;
use railvti::scenario::{FieldMarginal, FieldProperty, RandomField};

/// A log-normal random field of `property` with exponential correlation:
/// coefficient of variation `cov`, correlation length `theta_m`, `seed`.
pub(crate) fn lognormal_field(
    property: FieldProperty,
    cov: f64,
    theta_m: f64,
    seed: u64,
) -> RandomField {
    RandomField {
        property,
        distribution: FieldMarginal::Lognormal,
        cov,
        correlation_length_m: theta_m,
        correlation: Correlation::Exponential,
        floor: None,
        seed,
    }
}
