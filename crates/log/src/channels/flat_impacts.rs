//! `/vehicle/flat_impacts` (`railvti.FlatImpact`): one message per strike of
//! a wheel flat, with its impact peak ([`railvti_core::ImpactWindows`]: the largest
//! contact force of the struck wheel from the strike over a quarter
//! revolution, cut short by the wheel's next strike).
//!
//! A message is written after the step that closes its window, so its
//! `timestamp`, `t_s` and `step` are that step's (the log time, as on every
//! channel); the strike's own time is `strike_t_s`. The windows still open
//! when the run ends are written then, with `complete` false.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;
use railvti_core::{Impact, ImpactWindows};

/// Topic of the wheel flats' impacts.
pub const TOPIC: &str = "/vehicle/flat_impacts";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.FlatImpact",
    schema: Schema::of::<FlatImpact>(),
    rate: Rate::PerEvent,
    what: "per strike of a wheel flat: when and where it struck, which wheel and flat, the wheel's peak contact force over the following quarter revolution and its static load",
    recorder: recorder::<FlatImpactSource>,
};

/// One strike of a wheel flat and its impact peak. Written once per strike, after the step that
/// closes its window, and at the end of the run for the windows still open. Channel
/// /vehicle/flat_impacts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct FlatImpact {
    /// Simulation time of the step after which the message was written (the step that closed the
    /// impact's window) as seconds and nanoseconds since the start of the run (Foxglove
    /// convention); equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time of that step (s).
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Its time step number (0 = static start).
    pub step: u64,
    /// The struck wheel: its index in the vehicle's wheel list, from the front (no unit).
    pub wheel: u64,
    /// The flat: its index in vehicle.wheel_flats (no unit).
    pub flat: u64,
    /// When the flat's centre was under the wheel's contact point (s), interpolated in its step.
    #[schemars(range(min = 0))]
    pub strike_t_s: f64,
    /// Chainage of the wheel at the strike (m).
    pub chainage_m: f64,
    /// Impact peak: the largest contact force of the wheel from the strike's step over a quarter
    /// revolution of travel (pi R / 2), or until the wheel's next strike if sooner (N, compression
    /// positive).
    pub peak_force_n: f64,
    /// When the peak first occurred (s).
    #[schemars(range(min = 0))]
    pub peak_t_s: f64,
    /// Chainage of the wheel at the peak (m).
    pub peak_x_m: f64,
    /// Static load of the wheel, for reference (N).
    pub static_load_n: f64,
    /// Time of the last step counted in the window (s).
    #[schemars(range(min = 0))]
    pub window_end_t_s: f64,
    /// False if the run ended before the window did (then the peak is over what was run).
    pub complete: bool,
}

/// Keeps the impact windows and fills [`FlatImpact`] from those that close.
pub(crate) struct FlatImpactSource {
    message: FlatImpact,
    windows: ImpactWindows,
    /// The impacts closed by the last step watched (or open at the end).
    closed: Vec<Impact>,
    /// The last step watched: time and number.
    last: (f64, usize),
}

impl FlatImpactSource {
    /// Fills the message from impact `i`, written at the last step; false if
    /// a value is not finite.
    fn fill_from(&mut self, i: usize) -> bool {
        let Some(i) = self.closed.get(i) else {
            return false;
        };
        let m = &mut self.message;
        let (t_s, step) = self.last;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(t_s)), t_s, step as u64);
        m.wheel = i.strike.wheel as u64;
        m.flat = i.strike.flat.unwrap_or_default() as u64;
        m.strike_t_s = i.strike.t_s;
        m.chainage_m = i.strike.x_m;
        m.peak_force_n = i.peak_force_n;
        m.peak_t_s = i.peak_t_s;
        m.peak_x_m = i.peak_x_m;
        m.static_load_n = i.static_load_n;
        m.window_end_t_s = i.window_end_t_s;
        m.complete = i.complete;
        [
            m.strike_t_s,
            m.chainage_m,
            m.peak_force_n,
            m.peak_t_s,
            m.peak_x_m,
            m.static_load_n,
            m.window_end_t_s,
        ]
        .iter()
        .all(|x| x.is_finite())
    }
}

impl Source for FlatImpactSource {
    type Message = FlatImpact;

    fn new(model: &Model, _output: &OutputSettings) -> Self {
        Self {
            message: FlatImpact::default(),
            windows: ImpactWindows::new(model),
            closed: Vec::with_capacity(model.vehicle.wheels.len()),
            last: (0.0, 0),
        }
    }

    fn message(&self) -> &FlatImpact {
        &self.message
    }

    fn message_mut(&mut self) -> &mut FlatImpact {
        &mut self.message
    }

    fn fill(&mut self, _v: &StepView<'_>) -> bool {
        true
    }

    fn watch(&mut self, v: &StepView<'_>) {
        self.closed.clear();
        // the scenario's flats only (an excitation pushed onto a model has no index)
        let flats = self
            .windows
            .observe(v)
            .iter()
            .filter(|i| i.strike.flat.is_some());
        self.closed.extend(flats);
        self.last = (v.t_s, v.step);
    }

    fn fill_event(&mut self, k: usize) -> Option<bool> {
        (k < self.closed.len()).then(|| self.fill_from(k))
    }

    fn fill_end(&mut self, part: usize) -> bool {
        if part == 0 {
            self.closed.clear();
            let flats = self
                .windows
                .finish()
                .iter()
                .filter(|i| i.strike.flat.is_some());
            self.closed.extend(flats);
        }
        part < self.closed.len() && self.fill_from(part)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_copy_a_message_into_a_template() {
        let mut filled = FlatImpact {
            timestamp: Timestamp { sec: 1, nsec: 5 },
            t_s: 1.000_000_005,
            step: 7,
            wheel: 2,
            flat: 1,
            strike_t_s: 0.9,
            chainage_m: 31.6,
            peak_force_n: 2.6e5,
            peak_t_s: 0.9004,
            peak_x_m: 31.61,
            static_load_n: 97_850.0,
            window_end_t_s: 0.96,
            complete: true,
        };
        let mut values = Vec::new();
        filled.numbers(&mut |x| values.push(*x));
        let mut template = FlatImpact::default();
        let mut it = values.iter();
        template.numbers(&mut |x| *x = *it.next().unwrap());
        assert!(it.next().is_none());
        assert_eq!(template, filled);
        // the fields `analyze impacts` reads are the message's, and its topic
        let json: serde_json::Value = serde_json::to_value(&filled).unwrap();
        for f in crate::peaks::fields::flat_impacts::FIELDS {
            assert!(json.get(f).is_some(), "{f}");
        }
        assert_eq!(crate::peaks::fields::flat_impacts::TOPIC, TOPIC);
    }
}
