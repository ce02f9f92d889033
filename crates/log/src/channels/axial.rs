//! `/rail/axial_force` (`railvti.AxialForce`): the rail's axial force, its
//! origin and sign convention, written at the start and whenever it changes.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;

/// Topic of the rail axial force.
pub const TOPIC: &str = "/rail/axial_force";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.AxialForce",
    schema: Schema::of::<AxialForce>(),
    rate: Rate::OnChange,
    what: "the rail's axial force, its origin and sign convention",
    recorder: recorder::<AxialSource>,
};

/// Where the rail's axial force comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum AxialOrigin {
    /// `N = -E A alpha_0 dT` of the restrained rail.
    TemperatureChange,
    /// Given as `track.axial.force_kn`.
    GivenForce,
    /// No axial force.
    #[default]
    None,
}

/// Axial force of the rail, which enters the rail beam as geometric stiffness (eq. 22-24). Written
/// at step 0 and whenever it changes. Channel /rail/axial_force.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct AxialForce {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
    /// equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time (s); step 0 is the static equilibrium at t = 0.
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Time step number (0 = static start).
    pub step: u64,
    /// Axial force of the rail, tension positive (N).
    pub force_n: f64,
    /// Where the force comes from: temperature_change (N = -E A alpha_0 dT, a rise compresses the
    /// rail), given_force (track.axial.force_kn) or none (no unit).
    #[numbers(skip)]
    pub origin: AxialOrigin,
    /// Rail temperature change from the neutral temperature (degC, i.e. K); present when origin is
    /// temperature_change.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub temperature_change_c: Option<f64>,
    /// Sign of force_n (no unit): tension positive, compression negative.
    #[schemars(extend("const" = "tension positive"))]
    pub sign_convention: String,
}

/// The sign convention written into every [`AxialForce`].
pub const AXIAL_SIGN_CONVENTION: &str = "tension positive";

/// Fills [`AxialForce`] and tells when the force has changed.
pub(crate) struct AxialSource {
    message: AxialForce,
    /// The force of the last step offered (None before step 0).
    last_n: Option<f64>,
}

impl Source for AxialSource {
    type Message = AxialForce;

    fn new(model: &Model, _output: &OutputSettings) -> Self {
        let axial_setting = &model.scenario.track.axial;
        let (origin, temperature_change_c) =
            match (axial_setting.temperature_change_c, axial_setting.force_kn) {
                (Some(dt), _) => (AxialOrigin::TemperatureChange, Some(dt)),
                (None, Some(_)) => (AxialOrigin::GivenForce, None),
                (None, None) => (AxialOrigin::None, None),
            };
        let message = AxialForce {
            origin,
            temperature_change_c,
            sign_convention: AXIAL_SIGN_CONVENTION.into(),
            ..AxialForce::default()
        };
        Self {
            message,
            last_n: None,
        }
    }

    fn message(&self) -> &AxialForce {
        &self.message
    }

    fn message_mut(&mut self) -> &mut AxialForce {
        &mut self.message
    }

    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.message;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        m.force_n = v.model.rail.axial_force_n;
        m.force_n.is_finite()
    }

    fn changed(&mut self, v: &StepView<'_>) -> bool {
        let now = v.model.rail.axial_force_n;
        let changed = self.last_n != Some(now);
        self.last_n = Some(now);
        changed
    }
}
