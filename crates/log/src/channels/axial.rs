//! `/rail/axial_force` (`railvti.AxialForce`): the rail's axial force, its
//! origin and sign convention, written at the start and whenever it changes.

use serde::{Deserialize, Serialize};

use super::{ChannelDef, Source, recorder};
use crate::messages::{Timestamp, time_ns};
use crate::numbers::{Numbers, head, opt};
use crate::peaks::LivePeaks;
use crate::rates::Rate;
use railvti_core::model::Model;
use railvti_core::observer::StepView;

/// Topic of the rail axial force.
pub const TOPIC: &str = "/rail/axial_force";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.AxialForce",
    schema: include_str!("../../../../schemas/railvti.AxialForce.json"),
    rate: Rate::OnChange,
    what: "the rail's axial force, its origin and sign convention",
    recorder: recorder::<AxialSource>,
};

/// Where the rail's axial force comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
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

/// `/rail/axial_force` (`railvti.AxialForce`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxialForce {
    /// Simulation time.
    pub timestamp: Timestamp,
    /// Simulation time (s).
    pub t_s: f64,
    /// Step number.
    pub step: u64,
    /// Axial force, tension positive (N).
    pub force_n: f64,
    /// Its origin.
    pub origin: AxialOrigin,
    /// Temperature change (degC), when that is the origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature_change_c: Option<f64>,
    /// Always `tension positive`.
    pub sign_convention: String,
}

/// The sign convention written into every [`AxialForce`].
pub const AXIAL_SIGN_CONVENTION: &str = "tension positive";

impl Numbers for AxialForce {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        f(&mut self.force_n);
        opt(&mut self.temperature_change_c, f);
    }
}

/// Fills [`AxialForce`] and tells when the force has changed.
pub(crate) struct AxialSource {
    message: AxialForce,
    /// The force of the last step offered (None before step 0).
    last_n: Option<f64>,
}

impl Source for AxialSource {
    type Message = AxialForce;

    fn new(model: &Model) -> Self {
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

    fn offer(&self, live: &mut LivePeaks) {
        live.axial(&self.message);
    }
}
