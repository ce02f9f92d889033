//! `/rail/deflection` (`railvti.RailDeflection`): the deflection and rotation
//! of every rail node (and the sleepers' displacements) as arrays.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, grid_m, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;

/// Topic of the rail deflection profile.
pub const TOPIC: &str = "/rail/deflection";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.RailDeflection",
    schema: Schema::of::<RailDeflection>(),
    rate: Rate::Hz("deflection_rate_hz"),
    what: "deflection and rotation of every rail node, as arrays against `x_m[]`",
    recorder: recorder::<DeflectionSource>,
};

/// Deflection profile of the whole rail at one time step: one entry per beam node, so that
/// Foxglove's Plot panel can draw `w_m[:]` against `x_m[:]`. Channel /rail/deflection.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct RailDeflection {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
    /// equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time (s); step 0 is the static equilibrium at t = 0.
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Time step number (0 = static start).
    pub step: u64,
    /// Position of every rail node along the track (m).
    pub x_m: Vec<f64>,
    /// Rail deflection at every node, positive downward (m).
    pub w_m: Vec<f64>,
    /// Rail rotation dw/dx at every node (rad).
    pub theta_rad: Vec<f64>,
    /// Position of every sleeper (m); empty for continuous support.
    pub sleeper_x_m: Vec<f64>,
    /// Displacement of every sleeper, positive downward (m); empty for continuous support.
    pub sleeper_w_m: Vec<f64>,
}

/// Fills [`RailDeflection`].
pub(crate) struct DeflectionSource {
    message: RailDeflection,
    /// Line node of the rail's first node in `message.x_m` (a moving window
    /// rewrites the chainages when it has moved).
    first_node: usize,
}

impl Source for DeflectionSource {
    type Message = RailDeflection;

    fn new(model: &Model, _output: &OutputSettings) -> Self {
        let layout = &model.layout;
        let nodes = layout.node_dofs.len();
        let message = RailDeflection {
            x_m: (0..nodes).map(|i| grid_m(layout.node_x_m(i))).collect(),
            w_m: vec![0.0; nodes],
            theta_rad: vec![0.0; nodes],
            sleeper_x_m: layout.sleepers.iter().map(|s| grid_m(s.x_m)).collect(),
            sleeper_w_m: vec![0.0; layout.sleepers.len()],
            ..RailDeflection::default()
        };
        Self {
            message,
            first_node: layout.first_node,
        }
    }

    fn message(&self) -> &RailDeflection {
        &self.message
    }

    fn message_mut(&mut self) -> &mut RailDeflection {
        &mut self.message
    }

    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.message;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        let layout = v.layout;
        if layout.first_node != self.first_node {
            self.first_node = layout.first_node;
            for (i, x) in m.x_m.iter_mut().enumerate() {
                *x = grid_m(layout.node_x_m(i));
            }
            for (x, s) in m.sleeper_x_m.iter_mut().zip(&layout.sleepers) {
                *x = grid_m(s.x_m);
            }
        }
        let u = &v.track.u;
        let mut finite = true;
        for (i, (w, th)) in m.w_m.iter_mut().zip(m.theta_rad.iter_mut()).enumerate() {
            *w = layout.node_w(u, i);
            *th = layout.node_theta(u, i);
            finite &= w.is_finite() && th.is_finite();
        }
        for (w, s) in m.sleeper_w_m.iter_mut().zip(&layout.sleepers) {
            *w = u[s.dof];
            finite &= w.is_finite();
        }
        finite
    }
}
