//! The forward model: what railvti predicts for a measurement on a scenario.
//! A deflection or an axle-box acceleration comes from a dynamic run of the
//! scenario's vehicle (the moving window on a long line), sampled at every
//! step and interpolated linearly to the measured chainages or times; a
//! receptance from the frequency-domain solve of the track
//! ([`TrackReceptance`]), as `ln |H|` and the phase in radians (the real
//! and imaginary parts of `ln H`, so both residuals are relative).

use railvti_core::receptance::TrackReceptance;
use railvti_core::scenario::{ScenarioError, validate_track};
use railvti_core::solver::run::RunError;
use railvti_core::solver::simulate_batch;
use railvti_core::{
    Model, Observer, ObserverError, RunOutcome, RunStatus, Scenario, StepView, simulate,
};

use crate::measured::{Measurement, Quantity};

/// Why a prediction failed.
#[derive(Debug)]
pub(crate) enum ForwardError {
    /// The scenario with these values is not valid (a trial point outside
    /// what the model accepts).
    Invalid(ScenarioError),
    /// The data cannot be predicted by this scenario (a chainage the run
    /// never reaches).
    Mismatch(String),
    /// The run failed (diverged, no static equilibrium).
    Failed(String),
}

/// What the measurement needs from a run.
#[derive(Clone, Debug)]
pub(crate) struct Forward {
    /// The measurement.
    pub measurement: Measurement,
    /// The sensor's distance ahead of the leading wheel (relative deflection).
    pub sensor_offset_m: f64,
    /// The receptance's chainage.
    pub at_m: Option<f64>,
}

impl Forward {
    /// The data vector the fit compares with: the values, or for a
    /// receptance `ln |H|` then (if given) the phases in radians.
    pub(crate) fn data(&self) -> Vec<f64> {
        let m = &self.measurement;
        match m.quantity {
            Quantity::Receptance => {
                let mut d: Vec<f64> = m.value.iter().map(|v| v.ln()).collect();
                if let Some(p) = &m.phase_deg {
                    d.extend(p.iter().map(|p| p.to_radians()));
                }
                d
            }
            _ => m.value.clone(),
        }
    }

    /// Residuals `model - data`; a phase difference wrapped to (-pi, pi].
    pub(crate) fn residuals(&self, model: &[f64], data: &[f64]) -> Vec<f64> {
        let n = self.measurement.len();
        model
            .iter()
            .zip(data)
            .enumerate()
            .map(|(i, (m, d))| {
                let r = m - d;
                if self.measurement.quantity == Quantity::Receptance && i >= n {
                    let tau = std::f64::consts::TAU;
                    r - tau * (r / tau).round()
                } else {
                    r
                }
            })
            .collect()
    }

    /// The prediction on `scenario`, in [`Self::data`]'s order and units.
    pub(crate) fn predict(&self, scenario: &Scenario) -> Result<Vec<f64>, ForwardError> {
        match self.measurement.quantity {
            Quantity::Receptance => self.receptance(scenario),
            q => self.run(scenario, q),
        }
    }

    fn receptance(&self, scenario: &Scenario) -> Result<Vec<f64>, ForwardError> {
        validate_track(scenario).map_err(ForwardError::Invalid)?;
        let track =
            TrackReceptance::new(scenario).map_err(|e| ForwardError::Failed(e.to_string()))?;
        let at_m = self.at_m.unwrap_or(scenario.track.length_m / 2.0);
        track
            .check_position("--at", at_m)
            .map_err(|e| ForwardError::Mismatch(e.to_string()))?;
        let rows = track
            .sweep(&self.measurement.abscissa, &[(at_m, at_m)])
            .map_err(|e| ForwardError::Failed(e.to_string()))?;
        let mut out: Vec<f64> = rows.iter().map(|r| r[0].norm().ln()).collect();
        if self.measurement.phase_deg.is_some() {
            out.extend(rows.iter().map(|r| r[0].arg()));
        }
        Ok(out)
    }

    /// The predictions on `scenarios` (each [`Self::predict`]'s), the runs
    /// of one mesh stepped together in one batch
    /// ([`railvti_core::solver::simulate_batch`]), each what it gives alone.
    pub(crate) fn predict_many(
        &self,
        scenarios: Vec<Result<Scenario, ForwardError>>,
    ) -> Vec<Result<Vec<f64>, ForwardError>> {
        let quantity = self.measurement.quantity;
        if quantity == Quantity::Receptance || scenarios.len() < 2 {
            return scenarios
                .into_iter()
                .map(|s| s.and_then(|s| self.predict(&s)))
                .collect();
        }
        // the build validates the scenario
        let mut prepared: Vec<Result<(Model, Sampler), ForwardError>> = scenarios
            .into_iter()
            .map(|s| {
                let model = Model::build(&s?).map_err(ForwardError::Invalid)?;
                let sampler = self.sampler(&model, quantity)?;
                Ok((model, sampler))
            })
            .collect();
        let (models, samplers): (Vec<&Model>, Vec<&mut Sampler>) =
            prepared.iter_mut().flatten().map(|(m, s)| (&*m, s)).unzip();
        let mut lists: Vec<[&mut dyn Observer; 1]> = samplers
            .into_iter()
            .map(|s| [s as &mut dyn Observer])
            .collect();
        let outcomes = simulate_batch(&models, &mut lists, None);
        drop(lists);
        let mut outcomes = outcomes.into_iter();
        prepared
            .into_iter()
            .map(|p| {
                let (_, sampler) = p?;
                let outcome = outcomes.next().expect("a run for every model");
                self.sampled(outcome, &sampler)
            })
            .collect()
    }

    /// The sampler of `quantity` on `model`'s leading wheel.
    fn sampler(&self, model: &Model, quantity: Quantity) -> Result<Sampler, ForwardError> {
        let lead = model
            .vehicle
            .wheels
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.offset_m.total_cmp(&b.1.offset_m))
            .map(|(i, _)| i)
            .ok_or_else(|| ForwardError::Mismatch("the vehicle has no wheel".into()))?;
        let dof = model.vehicle.wheels[lead].dof;
        if quantity == Quantity::AxleBoxAcceleration && dof.is_none() {
            return Err(ForwardError::Mismatch(
                "an axle-box acceleration needs a vehicle with wheelsets (vehicle.kind = \"car\", \"train\" or \"quarter_car\"), not moving forces".into(),
            ));
        }
        Ok(Sampler {
            quantity,
            lead,
            dof,
            sensor_offset_m: self.sensor_offset_m,
            x: Vec::with_capacity(model.steps + 1),
            y: Vec::with_capacity(model.steps + 1),
        })
    }

    fn run(&self, scenario: &Scenario, quantity: Quantity) -> Result<Vec<f64>, ForwardError> {
        // the build validates the scenario
        let model = Model::build(scenario).map_err(ForwardError::Invalid)?;
        let mut sampler = self.sampler(&model, quantity)?;
        let outcome = simulate(&model, &mut [&mut sampler], None);
        self.sampled(outcome, &sampler)
    }

    /// The prediction from a run that ended with `outcome`, sampled by `sampler`.
    fn sampled(
        &self,
        outcome: Result<RunOutcome, RunError>,
        sampler: &Sampler,
    ) -> Result<Vec<f64>, ForwardError> {
        let outcome = outcome.map_err(|e| ForwardError::Failed(e.to_string()))?;
        if let RunStatus::Diverged { t_s, reason } = &outcome.status {
            return Err(ForwardError::Failed(format!(
                "diverged at {t_s} s: {reason}"
            )));
        }
        interpolate(&sampler.x, &sampler.y, &self.measurement).map_err(ForwardError::Mismatch)
    }
}

/// Watches a run: per step the abscissa (the leading wheel's chainage, or
/// the time) and the quantity.
struct Sampler {
    quantity: Quantity,
    lead: usize,
    dof: Option<usize>,
    sensor_offset_m: f64,
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Observer for Sampler {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        let wheel = &view.wheels[self.lead];
        let (x, y) = match self.quantity {
            Quantity::RailDeflection => (wheel.x_m, wheel.rail_w_m * 1e3),
            Quantity::RelativeDeflection => {
                let ahead_m = wheel.x_m + self.sensor_offset_m;
                if !view.layout.covers(ahead_m) {
                    return Err(format!(
                        "the sensor {} m ahead of the leading wheel, at {ahead_m} m, is off the simulated rail",
                        self.sensor_offset_m
                    )
                    .into());
                }
                let w_ahead = view.layout.rail_value_at(&view.track.u, ahead_m);
                (wheel.x_m, (wheel.rail_w_m - w_ahead) * 1e3)
            }
            Quantity::AxleBoxAcceleration => {
                (view.t_s, self.dof.map_or(0.0, |d| view.vehicle.a[d]))
            }
            Quantity::Receptance => return Ok(()),
        };
        self.x.push(x);
        self.y.push(y);
        Ok(())
    }
}

/// `y(x)` linearly interpolated at every measured abscissa; a row outside
/// the sampled range is an error naming it.
fn interpolate(x: &[f64], y: &[f64], m: &Measurement) -> Result<Vec<f64>, String> {
    let (Some(&first), Some(&last)) = (x.first(), x.last()) else {
        return Err("the run has no step".into());
    };
    let mut out = Vec::with_capacity(m.len());
    let mut k = 0;
    for (row, &a) in m.abscissa.iter().enumerate() {
        if a < first || a > last {
            return Err(format!(
                "{}: data row {} has {} = {a}, outside the run ({first} to {last}: the leading wheel's start_m to end_m, or the run's time)",
                m.path,
                row + 1,
                m.quantity.abscissa_column()
            ));
        }
        while k + 2 < x.len() && x[k + 1] < a {
            k += 1;
        }
        let (x0, x1) = (x[k], x[(k + 1).min(x.len() - 1)]);
        let s = if x1 > x0 {
            ((a - x0) / (x1 - x0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(y[k] + s * (y[(k + 1).min(y.len() - 1)] - y[k]));
    }
    Ok(out)
}
