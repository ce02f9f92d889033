//! `/contact/wheel_rail` (`railvti.WheelRailContact`): the wheel-rail contact
//! of every wheel.

use serde::{Deserialize, Serialize};

use super::{ChannelDef, Source, recorder};
use crate::messages::{Timestamp, time_ns};
use crate::numbers::{Numbers, flag, head};
use crate::peaks::LivePeaks;
use crate::rates::Rate;
use railvti_core::model::Model;
use railvti_core::observer::StepView;

/// Topic of the wheel-rail contact.
pub const TOPIC: &str = "/contact/wheel_rail";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.WheelRailContact",
    schema: include_str!("../../../../schemas/railvti.WheelRailContact.json"),
    rate: Rate::EveryNSteps("contact_every_n_steps"),
    what: "per wheel: position, contact force, penetration, rail deflection under it, irregularity, contact flag",
    recorder: recorder::<ContactSource>,
};

/// `/contact/wheel_rail` (`railvti.WheelRailContact`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelRailContact {
    /// Simulation time.
    pub timestamp: Timestamp,
    /// Simulation time (s).
    pub t_s: f64,
    /// Step number.
    pub step: u64,
    /// Wheels from the front.
    pub wheels: Vec<WheelContact>,
}

/// One wheel of [`WheelRailContact`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelContact {
    /// Wheel name (`car1.wheel1`, `force1`).
    pub wheel: String,
    /// Wheel position (m).
    pub x_m: f64,
    /// Contact force (N).
    pub force_n: f64,
    /// Penetration (m).
    pub penetration_m: f64,
    /// Rail deflection under the wheel (m).
    pub rail_w_m: f64,
    /// Irregularity under the wheel (m).
    pub irregularity_m: f64,
    /// Wheel displacement (m).
    pub wheel_z_m: f64,
    /// Whether the wheel touches the rail.
    pub in_contact: bool,
}

impl Numbers for WheelRailContact {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        for w in &mut self.wheels {
            f(&mut w.x_m);
            f(&mut w.force_n);
            f(&mut w.penetration_m);
            f(&mut w.rail_w_m);
            f(&mut w.irregularity_m);
            f(&mut w.wheel_z_m);
            flag(&mut w.in_contact, f);
        }
    }
}

/// Fills [`WheelRailContact`].
pub(crate) struct ContactSource {
    message: WheelRailContact,
}

impl Source for ContactSource {
    type Message = WheelRailContact;

    fn new(model: &Model) -> Self {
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

    fn offer(&self, live: &mut LivePeaks) {
        live.contact(&self.message);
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
