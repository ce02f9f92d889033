//! Checks of `track.support.random_fields`: each error names the field, the
//! value and the range.

use super::ScenarioError;
use crate::scenario::{FieldMarginal, FieldProperty, SupportKind, Track};

/// Largest coefficient of variation of a field's factor.
const MAX_FIELD_COV: f64 = 10.0;

/// Checks every random field of `t`'s support; `has_sleepers` says whether
/// the line has sleepers anywhere.
pub(super) fn check(t: &Track, has_sleepers: bool) -> Result<(), ScenarioError> {
    let sp = &t.support;
    let has_foundation = sp.kind == SupportKind::Continuous
        || !sp.ramps.is_empty()
        || sp.modulus_csv.is_some()
        || sp
            .sections
            .iter()
            .any(|s| s.kind.unwrap_or(SupportKind::Continuous) == SupportKind::Continuous);
    for (i, f) in sp.random_fields.iter().enumerate() {
        let field = |name: &str| format!("track.support.random_fields.{i}.{name}");
        let exists = match f.property {
            FieldProperty::Modulus => has_foundation,
            _ => has_sleepers,
        };
        if !exists {
            let (value, expected) = match f.property {
                FieldProperty::Modulus => (
                    "modulus",
                    "a property of this support: the line has no continuous foundation, so pad_stiffness, ballast_stiffness or sleeper_mass",
                ),
                FieldProperty::PadStiffness => (
                    "pad_stiffness",
                    "a property of this support: the line has no sleepers, so modulus",
                ),
                FieldProperty::BallastStiffness => (
                    "ballast_stiffness",
                    "a property of this support: the line has no sleepers, so modulus",
                ),
                FieldProperty::SleeperMass => (
                    "sleeper_mass",
                    "a property of this support: the line has no sleepers, so modulus",
                ),
            };
            return Err(ScenarioError::invalid(field("property"), value, expected));
        }
        if !(f.cov >= 0.0 && f.cov <= MAX_FIELD_COV) {
            return Err(ScenarioError::invalid(
                field("cov"),
                f.cov,
                format!("a coefficient of variation from 0 to {MAX_FIELD_COV}"),
            ));
        }
        if !(f.correlation_length_m > 0.0 && f.correlation_length_m.is_finite()) {
            return Err(ScenarioError::invalid(
                field("correlation_length_m"),
                f.correlation_length_m,
                "a correlation length > 0 m",
            ));
        }
        match (f.distribution, f.floor) {
            (FieldMarginal::Normal, Some(floor)) if !(floor > 0.0 && floor < 1.0) => {
                return Err(ScenarioError::invalid(
                    field("floor"),
                    floor,
                    "a fraction of the mean in (0, 1): the normal factor is truncated below it",
                ));
            }
            (FieldMarginal::Lognormal | FieldMarginal::Gamma, Some(floor)) => {
                return Err(ScenarioError::invalid(
                    field("floor"),
                    floor,
                    "no floor: only the normal distribution is truncated (lognormal and gamma factors are positive)",
                ));
            }
            _ => {}
        }
    }
    Ok(())
}
