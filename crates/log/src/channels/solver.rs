//! `/solver/step` (`railvti.SolverStep`): diagnostics of each time step.

use serde::{Deserialize, Serialize};

use super::{ChannelDef, Source, recorder};
use crate::messages::{Timestamp, time_ns};
use crate::numbers::{Numbers, head, int};
use crate::rates::Rate;
use railvti_core::model::Model;
use railvti_core::observer::StepView;

/// Topic of the solver diagnostics.
pub const TOPIC: &str = "/solver/step";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.SolverStep",
    schema: include_str!("../../../../schemas/railvti.SolverStep.json"),
    rate: Rate::EveryNSteps("solver_every_n_steps"),
    what: "Newton iterations and residual, separations, void closings and openings (diagnostics)",
    recorder: recorder::<SolverSource>,
};

/// `/solver/step` (`railvti.SolverStep`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverStep {
    /// Simulation time.
    pub timestamp: Timestamp,
    /// Simulation time (s).
    pub t_s: f64,
    /// Step number.
    pub step: u64,
    /// Leading-wheel position (m).
    pub front_x_m: f64,
    /// Newton iterations of the step.
    pub newton_iterations: u64,
    /// Remaining Newton residual (N).
    pub newton_residual_n: f64,
    /// Loss-of-contact events so far.
    pub separations: u64,
    /// Times a void under a hanging sleeper closed, so far.
    pub void_closings: u64,
    /// Times a void opened again, so far.
    pub void_openings: u64,
    /// Wheels in contact after the step.
    pub wheels_in_contact: u64,
}

impl Numbers for SolverStep {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        f(&mut self.front_x_m);
        int(&mut self.newton_iterations, f);
        f(&mut self.newton_residual_n);
        int(&mut self.separations, f);
        int(&mut self.void_closings, f);
        int(&mut self.void_openings, f);
        int(&mut self.wheels_in_contact, f);
    }
}

/// Fills [`SolverStep`].
pub(crate) struct SolverSource {
    message: SolverStep,
}

impl Source for SolverSource {
    type Message = SolverStep;

    fn new(_model: &Model) -> Self {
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
