//! Synthetic measurements (`railvti calibrate synthesize`): railvti's own
//! prediction of a quantity on a scenario, at given abscissae, with seeded
//! Gaussian noise; the data of twin experiments (a known track fitted
//! back) and of the calibration sample. A receptance's noise is relative:
//! the magnitude times `exp(noise e)` and the phase plus `noise e'` radians.

use railvti_core::Scenario;
use railvti_core::random::{Uniforms, standard_normal_quantile};

use crate::error::CalibrationError;
use crate::forward::{Forward, ForwardError};
use crate::measured::{Measurement, Quantity};

/// What to synthesize.
#[derive(Clone, Debug)]
pub struct Synthetic {
    /// The quantity.
    pub quantity: Quantity,
    /// The abscissae (chainages, frequencies or times), increasing.
    pub abscissa: Vec<f64>,
    /// The noise's standard deviation, in the value's unit (relative for a
    /// receptance).
    pub noise: f64,
    /// The noise's seed.
    pub seed: u64,
    /// A relative-deflection sensor's distance ahead of the leading wheel (m).
    pub sensor_offset_m: f64,
    /// A receptance's chainage (default: the track's middle).
    pub at_m: Option<f64>,
    /// Whether a receptance gets a phase column.
    pub phase: bool,
}

/// The measurement `what` describes on `scenario`, named `path`.
pub fn synthesize(
    scenario: &Scenario,
    what: &Synthetic,
    path: &str,
) -> Result<Measurement, CalibrationError> {
    if !(what.noise.is_finite() && what.noise >= 0.0) {
        return Err(CalibrationError::unknown(
            "--noise",
            &what.noise.to_string(),
            "a standard deviation >= 0",
        ));
    }
    if what
        .abscissa
        .windows(2)
        .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        || what.abscissa.is_empty()
    {
        return Err(CalibrationError::Mismatch(
            "synthesize: abscissae must increase (--from < --to, --points >= 2)".into(),
        ));
    }
    let phase = what.quantity == Quantity::Receptance && what.phase;
    let n = what.abscissa.len();
    let forward = Forward {
        measurement: Measurement {
            path: path.to_string(),
            quantity: what.quantity,
            abscissa: what.abscissa.clone(),
            value: vec![1.0; n],
            phase_deg: phase.then(|| vec![0.0; n]),
        },
        sensor_offset_m: what.sensor_offset_m,
        at_m: what.at_m,
    };
    let model = forward.predict(scenario).map_err(|e| match e {
        ForwardError::Invalid(e) => CalibrationError::Scenario(e),
        ForwardError::Mismatch(m) => CalibrationError::Mismatch(m),
        ForwardError::Failed(m) => CalibrationError::Run(m),
    })?;
    let mut u = Uniforms::new(what.seed);
    let mut e = || standard_normal_quantile(u.next_open01());
    let (value, phase_deg) = if what.quantity == Quantity::Receptance {
        let value = model[..n]
            .iter()
            .map(|l| (l + what.noise * e()).exp())
            .collect();
        let phase_deg = phase.then(|| {
            model[n..]
                .iter()
                .map(|p| (p + what.noise * e()).to_degrees())
                .collect()
        });
        (value, phase_deg)
    } else {
        (model.iter().map(|v| v + what.noise * e()).collect(), None)
    };
    Ok(Measurement {
        path: path.to_string(),
        quantity: what.quantity,
        abscissa: what.abscissa.clone(),
        value,
        phase_deg,
    })
}

/// The continuous support modulus of `scenario` (MPa) at every element's
/// middle, as `(chainage_m, modulus_mpa)`: the truth a fitted field is
/// compared with (`synthesize --modulus-out`).
pub fn modulus_profile(scenario: &Scenario) -> Result<Vec<(f64, f64)>, CalibrationError> {
    let model =
        railvti_core::model::WholeTrack::build(scenario).map_err(CalibrationError::Scenario)?;
    let layout = &model.layout;
    let step = layout.element_length_m;
    let mut out = Vec::with_capacity(layout.elements);
    for e in 0..layout.elements {
        let x = (e as f64 + 0.5) * step;
        let Some(f) = model.support.foundation_at(x) else {
            return Err(CalibrationError::Mismatch(format!(
                "--modulus-out: the track has sleepers at {x} m, not a continuous modulus"
            )));
        };
        out.push((x, f.modulus_n_per_m2 / 1e6));
    }
    Ok(out)
}
