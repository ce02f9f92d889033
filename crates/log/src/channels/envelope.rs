//! `/line/envelope` (`railvti.LineEnvelope`): the envelopes along the whole
//! line ([`railvti_core::envelope`]), kept at every step at full resolution
//! and written once at the end of the run, whatever its status, in parts of
//! at most [`PART_BINS`] chainage bins and [`PART_BINS`] sleepers each.
//!
//! Units as in `/contact/wheel_rail`: deflections in m (positive downward),
//! forces in N (compression positive), times in s; a bin that no step
//! reached (outside the simulated rail, or no wheel passing) holds `null`.

use serde::{Deserialize, Serialize};

use super::{ChannelDef, Source, recorder};
use crate::messages::{Timestamp, grid_m};
use crate::numbers::{Numbers, head, int, len, nullable};
use crate::peaks::LivePeaks;
use crate::rates::Rate;
use railvti_core::envelope::EnvelopeObserver;
use railvti_core::model::Model;
use railvti_core::observer::StepView;

/// Topic of the envelopes along the line.
pub const TOPIC: &str = "/line/envelope";

/// Most chainage bins (and most sleepers) in one message (a message of 4096
/// bins is about 0.9 MB of JSON).
pub const PART_BINS: usize = 4096;

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.LineEnvelope",
    schema: include_str!("../../../../schemas/railvti.LineEnvelope.json"),
    rate: Rate::AtEnd,
    what: "per chainage bin (`output.envelope_step_m`) of the whole line: max and min rail deflection and contact force over the run (every step); per sleeper: max pad and ballast force",
    recorder: recorder::<EnvelopeSource>,
};

/// `/line/envelope` (`railvti.LineEnvelope`): one part of the envelopes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineEnvelope {
    /// Simulation time of the last step.
    pub timestamp: Timestamp,
    /// Simulation time of the last step (s).
    pub t_s: f64,
    /// Number of the last step.
    pub step: u64,
    /// This part (from 0).
    pub part: u64,
    /// Parts of the envelopes.
    pub parts: u64,
    /// Chainage step between bin centres (m).
    pub step_m: f64,
    /// Line index of the first bin of this part.
    pub first_bin: u64,
    /// Chainage bins, in chainage order.
    pub bins: Vec<EnvelopeBin>,
    /// Line index of the first sleeper of this part.
    pub first_sleeper: u64,
    /// Sleepers (discrete support), in chainage order.
    pub sleepers: Vec<SleeperEnvelope>,
}

/// One chainage bin of [`LineEnvelope`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeBin {
    /// Chainage of the bin's centre (m).
    pub x_m: f64,
    /// Largest rail deflection (m).
    pub max_rail_w_m: Option<f64>,
    /// When it first occurred (s).
    pub max_rail_w_t_s: Option<f64>,
    /// Smallest rail deflection (m).
    pub min_rail_w_m: Option<f64>,
    /// Largest contact force of a wheel passing the bin (N).
    pub max_force_n: Option<f64>,
    /// When it first occurred (s).
    pub max_force_t_s: Option<f64>,
    /// Smallest contact force of a wheel passing the bin (N).
    pub min_force_n: Option<f64>,
}

/// One sleeper of [`LineEnvelope`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SleeperEnvelope {
    /// Chainage of the sleeper (m).
    pub x_m: f64,
    /// Largest rail pad force (N).
    pub max_pad_force_n: Option<f64>,
    /// Largest ballast force (N).
    pub max_ballast_force_n: Option<f64>,
}

impl Numbers for LineEnvelope {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        int(&mut self.part, f);
        int(&mut self.parts, f);
        f(&mut self.step_m);
        int(&mut self.first_bin, f);
        len(&mut self.bins, f);
        for b in &mut self.bins {
            f(&mut b.x_m);
            nullable(&mut b.max_rail_w_m, f);
            nullable(&mut b.max_rail_w_t_s, f);
            nullable(&mut b.min_rail_w_m, f);
            nullable(&mut b.max_force_n, f);
            nullable(&mut b.max_force_t_s, f);
            nullable(&mut b.min_force_n, f);
        }
        int(&mut self.first_sleeper, f);
        len(&mut self.sleepers, f);
        for s in &mut self.sleepers {
            f(&mut s.x_m);
            nullable(&mut s.max_pad_force_n, f);
            nullable(&mut s.max_ballast_force_n, f);
        }
    }
}

/// A value the envelope reached (finite), else None.
fn reached(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Keeps the envelopes at every step and fills the parts at the end.
pub(crate) struct EnvelopeSource {
    observer: EnvelopeObserver,
    message: LineEnvelope,
}

impl EnvelopeSource {
    /// Parts the envelopes take.
    fn parts(&self) -> usize {
        let e = &self.observer.envelope;
        e.bins()
            .div_ceil(PART_BINS)
            .max(e.sleeper_x_m.len().div_ceil(PART_BINS))
            .max(1)
    }
}

impl Source for EnvelopeSource {
    type Message = LineEnvelope;

    fn new(model: &Model) -> Self {
        let observer = EnvelopeObserver::new(model);
        let message = LineEnvelope {
            step_m: observer.envelope.step_m,
            ..LineEnvelope::default()
        };
        Self { observer, message }
    }

    fn message(&self) -> &LineEnvelope {
        &self.message
    }

    fn message_mut(&mut self) -> &mut LineEnvelope {
        &mut self.message
    }

    /// Never due at a step (the channel is written at the end).
    fn fill(&mut self, _v: &StepView<'_>) -> bool {
        true
    }

    fn watch(&mut self, v: &StepView<'_>) {
        self.observer.observe_step(v);
        let m = &mut self.message;
        (m.timestamp, m.t_s, m.step) = (
            Timestamp::from_ns(crate::messages::time_ns(v.t_s)),
            v.t_s,
            v.step as u64,
        );
    }

    fn fill_end(&mut self, part: usize) -> bool {
        let parts = self.parts();
        if part >= parts {
            return false;
        }
        let e = &self.observer.envelope;
        let m = &mut self.message;
        m.part = part as u64;
        m.parts = parts as u64;
        let bins = (part * PART_BINS).min(e.bins())..((part + 1) * PART_BINS).min(e.bins());
        m.first_bin = bins.start as u64;
        m.bins.clear();
        m.bins.extend(bins.map(|k| EnvelopeBin {
            x_m: grid_m(e.bin_x_m(k)),
            max_rail_w_m: reached(e.max_rail_w_m[k]),
            max_rail_w_t_s: reached(e.max_rail_w_m[k]).and(reached(e.max_rail_w_t_s[k])),
            min_rail_w_m: reached(e.min_rail_w_m[k]),
            max_force_n: reached(e.max_contact_force_n[k]),
            max_force_t_s:
                reached(e.max_contact_force_n[k]).and(reached(e.max_contact_force_t_s[k])),
            min_force_n: reached(e.min_contact_force_n[k]),
        }));
        let n = e.sleeper_x_m.len();
        let sleepers = (part * PART_BINS).min(n)..((part + 1) * PART_BINS).min(n);
        m.first_sleeper = sleepers.start as u64;
        m.sleepers.clear();
        m.sleepers.extend(sleepers.map(|j| SleeperEnvelope {
            x_m: grid_m(e.sleeper_x_m[j]),
            max_pad_force_n: reached(e.max_pad_force_n[j]),
            max_ballast_force_n: reached(e.max_ballast_force_n[j]),
        }));
        true
    }

    fn offer(&self, live: &mut LivePeaks) {
        live.envelope(&self.message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_carry_parts_of_any_length_into_a_template() {
        let mut filled = LineEnvelope {
            t_s: 0.5,
            step: 10,
            parts: 2,
            step_m: 0.1,
            first_bin: 4096,
            bins: vec![
                EnvelopeBin {
                    x_m: 409.6,
                    max_rail_w_m: Some(1e-3),
                    max_rail_w_t_s: Some(0.25),
                    min_rail_w_m: Some(-1e-4),
                    ..EnvelopeBin::default()
                },
                EnvelopeBin::default(),
            ],
            sleepers: vec![SleeperEnvelope {
                x_m: 0.3,
                max_pad_force_n: None,
                max_ballast_force_n: Some(4e4),
            }],
            ..LineEnvelope::default()
        };
        let mut values = Vec::new();
        filled.numbers(&mut |x| values.push(*x));
        let mut template = LineEnvelope::default();
        let mut it = values.iter();
        template.numbers(&mut |x| *x = *it.next().unwrap());
        assert!(it.next().is_none());
        assert_eq!(template, filled);
        // and back to a shorter part
        let mut short = LineEnvelope::default();
        let mut values = Vec::new();
        short.numbers(&mut |x| values.push(*x));
        let mut it = values.iter();
        template.numbers(&mut |x| *x = *it.next().unwrap());
        assert_eq!(template, short);
        let json = serde_json::to_string(&filled).unwrap();
        assert!(json.contains(r#""max_force_n":null"#), "{json}");
    }
}
