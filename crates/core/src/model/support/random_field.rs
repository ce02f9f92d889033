//! The support's random fields (`track.support.random_fields`): each a
//! Gaussian field by circulant embedding (`crate::random::gaussian_field`)
//! on the line's grid (the elements' middles for the modulus, the sleepers
//! for the sleeper properties), turned into factors of mean 1 and
//! multiplied into what the deterministic support gives there. Drawn once
//! over the whole line when the model is built, so a moving window sees the
//! same field as the whole track.

use super::SupportModel;
use crate::random::{gaussian_field, standard_normal_cdf};
use crate::scenario::{FieldMarginal, FieldProperty, RandomField, ScenarioError, Track};

/// Largest variance error of an inexact embedding that is still used (with
/// a note): beyond it the field is refused.
const MAX_VARIANCE_ERROR: f64 = 0.01;

/// The factors of `field` at `n` points `step_m` apart.
pub(super) fn factors(field: &RandomField, n: usize, step_m: f64) -> (Vec<f64>, f64) {
    let (z, embedding) = gaussian_field(
        n,
        step_m,
        field.correlation,
        field.correlation_length_m,
        field.seed,
    );
    let factor = field.factor_distribution();
    let sigma2 = field.cov.mul_add(field.cov, 1.0).ln();
    let sigma = sigma2.sqrt();
    let values = z
        .into_iter()
        .map(|z| match field.distribution {
            // exp(sigma z - sigma^2/2) is F^-1(Phi(z)), without the round trip
            FieldMarginal::Lognormal => (sigma * z - 0.5 * sigma2).exp(),
            _ => factor.quantile(standard_normal_cdf(z).clamp(1e-16, 1.0 - 1e-16)),
        })
        .collect();
    (values, embedding.variance_error)
}

/// Multiplies the fields of `t.support.random_fields` into `model`.
pub(super) fn apply(t: &Track, model: &mut SupportModel) -> Result<(), ScenarioError> {
    let l = t.element_length_m;
    for (i, field) in t.support.random_fields.iter().enumerate() {
        if field.cov == 0.0 {
            continue;
        }
        let name = format!("track.support.random_fields.{i}");
        let (n, step_m) = match (field.property.on_sleepers(), &model.sleepers) {
            (false, _) => ((t.length_m / l).round() as usize, l),
            (true, Some(line)) => (line.props.len(), line.step_elements as f64 * l),
            (true, None) => {
                return Err(ScenarioError::invalid(
                    format!("{name}.property"),
                    format!("{:?}", field.property),
                    "a sleeper property on a line with sleepers",
                ));
            }
        };
        let (values, variance_error) = factors(field, n, step_m);
        if variance_error > MAX_VARIANCE_ERROR {
            return Err(ScenarioError::invalid(
                format!("{name}.correlation_length_m"),
                field.correlation_length_m,
                format!(
                    "a length the line can embed exactly: a gaussian correlation this long on this line embeds with a {:.1} % error of the variance (at most {} %); use a shorter one, the exponential correlation or a longer line",
                    100.0 * variance_error,
                    100.0 * MAX_VARIANCE_ERROR
                ),
            ));
        }
        if variance_error > 0.0 {
            model.notes.push(format!(
                "{name}: its circulant embedding is not exact: eigenvalues summing to {:.2e} of the total were set to 0, so its variance is low by that share",
                variance_error
            ));
        }
        match (field.property, &mut model.sleepers) {
            (FieldProperty::Modulus, _) => {
                let f = &mut model.foundation.modulus_factors;
                if f.is_empty() {
                    *f = values;
                } else {
                    f.iter_mut().zip(&values).for_each(|(a, b)| *a *= b);
                }
            }
            (property, Some(line)) => {
                for (p, v) in line.props.iter_mut().zip(&values) {
                    match property {
                        FieldProperty::PadStiffness => p.pad_stiffness_n_per_m *= v,
                        FieldProperty::BallastStiffness => p.ballast_stiffness_n_per_m *= v,
                        FieldProperty::SleeperMass => p.mass_kg *= v,
                        FieldProperty::Modulus => {}
                    }
                }
            }
            (_, None) => {}
        }
    }
    Ok(())
}
