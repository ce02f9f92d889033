//! `/solver/step` (`railvti.SolverStep`): diagnostics of each time step.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;

/// Topic of the solver diagnostics.
pub const TOPIC: &str = "/solver/step";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.SolverStep",
    schema: Schema::of::<SolverStep>(),
    rate: Rate::EveryNSteps("solver_every_n_steps"),
    what: "Newton iterations and residual, separations, void closings and openings (diagnostics)",
    recorder: recorder::<SolverSource>,
};

/// Diagnostics of one time step of the coupled Newmark / contact-Newton solver. Channel
/// /solver/step.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct SolverStep {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
    /// equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time (s); step 0 is the static equilibrium at t = 0.
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Time step number (0 = static start).
    pub step: u64,
    /// Position of the leading wheel (m).
    pub front_x_m: f64,
    /// Newton iterations on the contact forces in this step (count).
    pub newton_iterations: u64,
    /// Remaining contact-force residual max abs(F - h(d)) of this step (N).
    #[schemars(range(min = 0))]
    pub newton_residual_n: f64,
    /// Loss-of-contact events so far: a wheel going from contact to no contact (count).
    pub separations: u64,
    /// Times a void under a hanging sleeper closed so far, its ballast going from no force to force
    /// (count); at the end, the summary's void_closings.
    pub void_closings: u64,
    /// Times such a void opened again so far, its ballast force back to 0 (count); at the end, the
    /// summary's void_openings.
    pub void_openings: u64,
    /// Wheels touching the rail after this step (count).
    pub wheels_in_contact: u64,
}

/// Fills [`SolverStep`].
pub(crate) struct SolverSource {
    message: SolverStep,
}

impl Source for SolverSource {
    type Message = SolverStep;

    fn new(_model: &Model, _output: &OutputSettings) -> Self {
        Self {
            message: SolverStep::default(),
        }
    }

    fn message(&self) -> &SolverStep {
        &self.message
    }

    fn message_mut(&mut self) -> &mut SolverStep {
        &mut self.message
    }

    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.message;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        m.front_x_m = v.front_x_m;
        m.newton_iterations = v.newton_iterations as u64;
        m.newton_residual_n = v.newton_residual_n;
        m.separations = v.separations as u64;
        (m.void_closings, m.void_openings) = (v.void_closings as u64, v.void_openings as u64);
        m.wheels_in_contact = v.wheels.iter().filter(|w| w.in_contact).count() as u64;
        v.front_x_m.is_finite() && v.newton_residual_n.is_finite()
    }
}
