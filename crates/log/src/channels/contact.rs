//! `/contact/wheel_rail` (`railvti.WheelRailContact`): the wheel-rail contact
//! of every wheel.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;

/// Topic of the wheel-rail contact.
pub const TOPIC: &str = "/contact/wheel_rail";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.WheelRailContact",
    schema: Schema::of::<WheelRailContact>(),
    rate: Rate::EveryNSteps("contact_every_n_steps"),
    what: "per wheel: position, contact force, penetration, rail deflection under it, irregularity, contact flag",
    recorder: recorder::<ContactSource>,
};

/// Wheel-rail contact of every wheel after one time step, wheels in order from the front. Channel
/// /contact/wheel_rail.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct WheelRailContact {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
    /// equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time (s); step 0 is the static equilibrium at t = 0.
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Time step number (0 = static start).
    pub step: u64,
    /// One entry per wheel, from the front.
    pub wheels: Vec<WheelContact>,
}

/// One wheel (or moving force).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct WheelContact {
    /// Wheel name, e.g. car1.wheel1 (force1 for a moving force).
    pub wheel: String,
    /// Position of the wheel along the track (m).
    pub x_m: f64,
    /// Wheel-rail contact force, positive pressing the rail down (N); the prescribed force for a
    /// moving force.
    pub force_n: f64,
    /// Hertz penetration z_wheel - w_rail - r, positive when the wheel presses into the rail (m); 0
    /// for a moving force.
    pub penetration_m: f64,
    /// Rail deflection under the wheel, positive downward (m).
    pub rail_w_m: f64,
    /// Rail-top irregularity under the wheel, positive for a dip that lowers the rail top (m).
    pub irregularity_m: f64,
    /// Wheel displacement, positive downward (m); rail deflection + irregularity for a moving
    /// force.
    pub wheel_z_m: f64,
    /// Whether the wheel touches the rail (no unit).
    pub in_contact: bool,
}

/// Fills [`WheelRailContact`].
pub(crate) struct ContactSource {
    message: WheelRailContact,
}

impl Source for ContactSource {
    type Message = WheelRailContact;

    fn new(model: &Model, _output: &OutputSettings) -> Self {
        let message = WheelRailContact {
            wheels: model
                .vehicle
                .wheels
                .iter()
                .map(|w| WheelContact {
                    wheel: w.name.clone(),
                    ..WheelContact::default()
                })
                .collect(),
            ..WheelRailContact::default()
        };
        Self { message }
    }

    fn message(&self) -> &WheelRailContact {
        &self.message
    }

    fn message_mut(&mut self) -> &mut WheelRailContact {
        &mut self.message
    }

    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.message;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        let mut finite = true;
        for (c, w) in m.wheels.iter_mut().zip(v.wheels) {
            c.x_m = w.x_m;
            c.force_n = w.force_n;
            c.penetration_m = w.penetration_m;
            c.rail_w_m = w.rail_w_m;
            c.irregularity_m = w.irregularity_m;
            c.wheel_z_m = w.wheel_z_m;
            c.in_contact = w.in_contact;
            finite &= [
                w.x_m,
                w.force_n,
                w.penetration_m,
                w.rail_w_m,
                w.irregularity_m,
                w.wheel_z_m,
            ]
            .iter()
            .all(|x| x.is_finite());
        }
        finite
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_copy_a_message_into_a_template() {
        let mut filled = WheelRailContact {
            timestamp: Timestamp { sec: 1, nsec: 5 },
            t_s: 1.000_000_005,
            step: 7,
            wheels: vec![WheelContact {
                wheel: "w".into(),
                x_m: 1.5,
                force_n: -2.0,
                in_contact: true,
                ..WheelContact::default()
            }],
        };
        let mut values = Vec::new();
        filled.numbers(&mut |x| values.push(*x));
        let mut template = WheelRailContact {
            wheels: vec![WheelContact {
                wheel: "w".into(),
                ..WheelContact::default()
            }],
            ..WheelRailContact::default()
        };
        let mut it = values.iter();
        template.numbers(&mut |x| *x = *it.next().unwrap());
        assert!(it.next().is_none());
        assert_eq!(template, filled);
    }
}
