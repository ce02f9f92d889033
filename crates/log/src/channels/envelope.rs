//! `/line/envelope` (`railvti.LineEnvelope`): the envelopes along the whole
//! line ([`railvti_core::EnvelopeObserver`]), kept at every step at full resolution
//! and written once at the end of the run, whatever its status, in parts of
//! at most [`PART_BINS`] chainage bins and [`PART_BINS`] sleepers each.
//!
//! Units as in `/contact/wheel_rail`: deflections in m (positive downward),
//! forces in N (compression positive), times in s; a bin that no step
//! reached (outside the simulated rail, or no wheel passing) lacks the field
//! (absent, never `null`: one JSON type per field, which Foxglove-compatible
//! viewers need to parse the schema).
//!
//! Each bin and sleeper also carries the support there, from the model (the
//! same at every step, so computed once when the run starts, [`LineSupport`]):
//! per bin the support modulus and the rail's bending stiffness factor, per
//! sleeper its pad, ballast, mass, void and whether it is missing, beside the
//! times its void closed and opened over the run.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, grid_m};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::EnvelopeObserver;
use railvti_core::StepView;
use railvti_core::model::Model;

/// Topic of the envelopes along the line.
pub const TOPIC: &str = "/line/envelope";

/// Most chainage bins (and most sleepers) in one message (a message of 4096
/// bins is about 0.9 MB of JSON, 1.8 MB with as many sleepers).
pub const PART_BINS: usize = 4096;

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.LineEnvelope",
    schema: Schema::of::<LineEnvelope>(),
    rate: Rate::AtEnd,
    what: "per chainage bin (`output.envelope_step_m`) of the whole line: the support modulus and rail bending factor there, max and min rail deflection and contact force over the run (every step); per sleeper: its pad, ballast, mass and void, max pad and ballast force, void closings and openings",
    recorder: recorder::<EnvelopeSource>,
};

/// Envelopes along the whole line (track.length_m), computed at every step of the run at full
/// resolution and written once at the end of the run, whatever its status (complete, interrupted,
/// diverged), in parts. Units as /contact/wheel_rail: m and N; the support in SI (Pa, N/m, kg).
/// Channel /line/envelope.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct LineEnvelope {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
    /// equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time of the last step of the run (s).
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Number of the last step of the run (0 = static start).
    pub step: u64,
    /// This part of the envelopes, from 0 (parts are written in chainage order).
    pub part: u64,
    /// Number of parts the envelopes are written in (at most 4096 bins and 4096 sleepers each).
    pub parts: u64,
    /// Chainage step between bin centres, output.envelope_step_m (default: the element length, or
    /// the sleeper spacing on discrete support) (m).
    #[schemars(range(min = 0))]
    pub step_m: f64,
    /// Line index k of the first bin of this part (bin k is centred at k * step_m).
    pub first_bin: u64,
    /// Chainage bins of this part, in chainage order: a value at chainage x goes to bin round(x /
    /// step_m).
    #[numbers(len)]
    pub bins: Vec<EnvelopeBin>,
    /// Line index of the first sleeper of this part (sleepers counted from the start of the line).
    pub first_sleeper: u64,
    /// Sleepers of this part (discrete support anywhere on the line; empty for continuous support),
    /// in chainage order: every sleeper of the line's grid, missing ones included.
    #[numbers(len)]
    pub sleepers: Vec<SleeperEnvelope>,
}

/// One chainage bin of the envelopes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeBin {
    /// Chainage of the bin's centre along the line, k * step_m (m).
    pub x_m: f64,
    /// Support modulus under the rail at the bin's centre, from the scenario (the same at every
    /// step): the continuous foundation's modulus there (sections, ramps, modulus_csv), or where
    /// sleepers carry the rail the equivalent modulus of the nearest sleeper (the softer of two
    /// equally near, as with the default bins midway between sleepers), pad and ballast in series
    /// per sleeper spacing (62.3 MPa with Table 1), 0 for a missing or hanging sleeper (N/m per m
    /// of rail = Pa).
    #[schemars(range(min = 0))]
    pub support_modulus_n_per_m2: f64,
    /// The rail's bending stiffness over its own EI, the smallest of the rail elements overlapping
    /// the bin (each element's factor is the one at its middle, as the assembly takes it): below 1
    /// at a rail joint (track.joints), else 1 (ratio).
    #[schemars(range(min = 0))]
    pub bending_stiffness_factor: f64,
    /// Largest rail deflection in the bin over the run, positive downward, from every rail node of
    /// the simulated rail and the rail under every wheel at every step (m); absent if the
    /// simulated rail never covered the bin.
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub max_rail_w_m: Option<f64>,
    /// Simulation time at which max_rail_w_m first occurred (s); absent with it.
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub max_rail_w_t_s: Option<f64>,
    /// Smallest rail deflection in the bin over the run, negative upward (m); absent if never
    /// covered.
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub min_rail_w_m: Option<f64>,
    /// Largest wheel-rail contact force of any wheel in the bin over the run (N); absent if no wheel
    /// passed.
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub max_force_n: Option<f64>,
    /// Simulation time at which max_force_n first occurred (s); absent with it.
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub max_force_t_s: Option<f64>,
    /// Smallest wheel-rail contact force of any wheel in the bin over the run (N), 0 where a wheel
    /// lost contact; absent if no wheel passed.
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub min_force_n: Option<f64>,
}

/// One sleeper of the envelopes (discrete support).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct SleeperEnvelope {
    /// Chainage of the sleeper along the line (m).
    pub x_m: f64,
    /// Rail pad stiffness of the sleeper's rail seat, from the scenario (N/m).
    #[schemars(range(min = 0))]
    pub pad_stiffness_n_per_m: f64,
    /// Ballast stiffness under the sleeper per rail seat (N/m); over a void, once the void has
    /// closed.
    #[schemars(range(min = 0))]
    pub ballast_stiffness_n_per_m: f64,
    /// Sleeper mass per rail seat, half a sleeper (kg).
    #[schemars(range(min = 0))]
    pub sleeper_mass_kg: f64,
    /// Depth of the void between sleeper and ballast (m): the sleeper hangs and its ballast carries
    /// force only once the sleeper has moved down by it, never tension; absent where the ballast is
    /// bonded to the sleeper.
    #[schemars(range(min = 0))]
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub void_m: Option<f64>,
    /// True where no sleeper carries the rail: removed or broken (track.support.sleepers missing),
    /// or on a stretch of the line a continuous foundation carries.
    pub missing: bool,
    /// Largest rail pad force of the sleeper over the run, compression positive (N); absent if the
    /// simulated rail never covered it.
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub max_pad_force_n: Option<f64>,
    /// Largest ballast force under the sleeper over the run, compression positive (N); absent if
    /// never covered.
    #[numbers(nullable)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub max_ballast_force_n: Option<f64>,
    /// Times the sleeper's void closed over the run, its ballast going from no force to force
    /// (count); 0 without a void. Their sum over the line is the summary's void_closings.
    pub void_closings: u64,
    /// Times the void opened again, the ballast force back to 0 (count); their sum is the summary's
    /// void_openings.
    pub void_openings: u64,
}

/// A value the envelope reached (finite), else None.
fn reached(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The support along the line as the envelope reports it: the same at every
/// step, so taken from the model once, when the run starts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineSupport {
    /// Per bin: support modulus at its centre (Pa), see
    /// [`EnvelopeBin::support_modulus_n_per_m2`].
    pub modulus_n_per_m2: Vec<f64>,
    /// Per bin: the smallest bending stiffness factor of the rail elements
    /// overlapping it, see [`EnvelopeBin::bending_stiffness_factor`].
    pub bending_factor: Vec<f64>,
    /// Per sleeper of the line: its values (pad and ballast stiffness, mass,
    /// void, missing), see [`SleeperEnvelope`].
    pub sleepers: Vec<SleeperSupport>,
}

/// One sleeper's static values in [`LineSupport`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SleeperSupport {
    /// Rail pad stiffness (N/m).
    pub pad_stiffness_n_per_m: f64,
    /// Ballast stiffness (N/m).
    pub ballast_stiffness_n_per_m: f64,
    /// Sleeper mass (kg).
    pub mass_kg: f64,
    /// Void depth (m), None where bonded.
    pub void_m: Option<f64>,
    /// No sleeper carries the rail.
    pub missing: bool,
}

impl LineSupport {
    /// The support of `model` at the `bins` bins of `step_m` along its line
    /// (bin `k` centred at `k * step_m`) and at every sleeper of its line.
    pub fn new(model: &Model, bins: usize, step_m: f64) -> Self {
        let t = &model.scenario.track;
        let l = t.element_length_m;
        let elements = (t.length_m / l).round() as usize;
        let support = &model.support;
        let line = support.sleepers.as_ref();
        // the nearest sleeper's equivalent modulus; midway between two (as
        // the default bins lie), the softer one's
        let sleeper_modulus = |x: f64| -> Option<f64> {
            let line = line?;
            let (i, off) = line.nearest(x, l)?;
            let step_m = line.step_elements as f64 * l;
            let x_of = |j: usize| (line.first_node + j * line.step_elements) as f64 * l;
            [i.checked_sub(1), Some(i), Some(i + 1)]
                .into_iter()
                .flatten()
                .filter(|&j| j < line.props.len())
                .filter(|&j| (x_of(j) - x).abs() <= off + 1e-9 * step_m)
                .map(|j| line.props[j].equivalent_modulus_n_per_m2(line.spacing_m))
                .reduce(f64::min)
        };
        let modulus_at = |x: f64| match support.foundation_at(x) {
            Some(f) => f.modulus_n_per_m2,
            None => sleeper_modulus(x).unwrap_or(0.0),
        };
        let joints = &model.rail.joints;
        // the assembly scales each element by the factor at its middle
        let element_factor = |e: usize| joints.bending_factor_at((e as f64 + 0.5) * l);
        let h = 0.5 * step_m;
        let mut modulus_n_per_m2 = Vec::with_capacity(bins);
        let mut bending_factor = Vec::with_capacity(bins);
        for k in 0..bins {
            let x = k as f64 * step_m;
            modulus_n_per_m2.push(modulus_at(x));
            // the elements overlapping x - h .. x + h (not merely touching it)
            let first = ((x - h) / l + 1e-9).floor().max(0.0) as usize;
            let end = (((x + h) / l - 1e-9).ceil().max(0.0) as usize).min(elements);
            let factor = (first..end)
                .map(element_factor)
                .reduce(f64::min)
                .unwrap_or_else(|| joints.bending_factor_at(x));
            bending_factor.push(factor);
        }
        let sleepers = line.map_or_else(Vec::new, |line| {
            line.props
                .iter()
                .map(|p| SleeperSupport {
                    pad_stiffness_n_per_m: p.pad_stiffness_n_per_m,
                    ballast_stiffness_n_per_m: p.ballast_stiffness_n_per_m,
                    mass_kg: p.mass_kg,
                    void_m: p.void_m,
                    missing: !p.present,
                })
                .collect()
        });
        Self {
            modulus_n_per_m2,
            bending_factor,
            sleepers,
        }
    }
}

/// Keeps the envelopes at every step and fills the parts at the end.
pub(crate) struct EnvelopeSource {
    observer: EnvelopeObserver,
    support: LineSupport,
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

    fn new(model: &Model, output: &OutputSettings) -> Self {
        let observer = EnvelopeObserver::new(model, output.envelope_step_m(&model.scenario));
        let e = &observer.envelope;
        let support = LineSupport::new(model, e.bins(), e.step_m);
        let message = LineEnvelope {
            step_m: e.step_m,
            ..LineEnvelope::default()
        };
        Self {
            observer,
            support,
            message,
        }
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
            Timestamp::from_ns(crate::message_parts::time_ns(v.t_s)),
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
        let support = &self.support;
        let m = &mut self.message;
        m.part = part as u64;
        m.parts = parts as u64;
        let bins = (part * PART_BINS).min(e.bins())..((part + 1) * PART_BINS).min(e.bins());
        m.first_bin = bins.start as u64;
        m.bins.clear();
        m.bins.extend(bins.map(|k| EnvelopeBin {
            x_m: grid_m(e.bin_x_m(k)),
            support_modulus_n_per_m2: support.modulus_n_per_m2[k],
            bending_stiffness_factor: support.bending_factor[k],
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
        m.sleepers.extend(sleepers.map(|j| {
            let s = support.sleepers.get(j).copied().unwrap_or_default();
            SleeperEnvelope {
                x_m: grid_m(e.sleeper_x_m[j]),
                pad_stiffness_n_per_m: s.pad_stiffness_n_per_m,
                ballast_stiffness_n_per_m: s.ballast_stiffness_n_per_m,
                sleeper_mass_kg: s.mass_kg,
                void_m: s.void_m,
                missing: s.missing,
                max_pad_force_n: reached(e.max_pad_force_n[j]),
                max_ballast_force_n: reached(e.max_ballast_force_n[j]),
                void_closings: u64::from(e.void_closings[j]),
                void_openings: u64::from(e.void_openings[j]),
            }
        }));
        true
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
            sleepers: vec![
                SleeperEnvelope {
                    x_m: 0.3,
                    pad_stiffness_n_per_m: 200e6,
                    ballast_stiffness_n_per_m: 46e6,
                    sleeper_mass_kg: 150.0,
                    void_m: Some(2e-3),
                    missing: false,
                    max_pad_force_n: None,
                    max_ballast_force_n: Some(4e4),
                    void_closings: 3,
                    void_openings: 2,
                },
                SleeperEnvelope {
                    x_m: 0.9,
                    missing: true,
                    ..SleeperEnvelope::default()
                },
            ],
            ..LineEnvelope::default()
        };
        filled.bins[0].support_modulus_n_per_m2 = 62.3e6;
        filled.bins[1].bending_stiffness_factor = 0.25;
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
        // a value not reached is an absent field, never `null`
        assert!(!json.contains("null"), "{json}");
        let bin1 = serde_json::to_value(&filled.bins[1]).unwrap();
        assert!(bin1.get("max_force_n").is_none(), "{bin1}");
        assert!(json.contains(r#""max_rail_w_m":0.001"#), "{json}");
        let sleeper1 = serde_json::to_value(&filled.sleepers[1]).unwrap();
        assert!(sleeper1.get("void_m").is_none(), "{sleeper1}");
        assert_eq!(serde_json::from_str::<LineEnvelope>(&json).unwrap(), filled);
        assert!(json.contains(r#""missing":true"#), "{json}");
    }

    #[test]
    fn the_support_comes_from_the_model_by_bin_and_sleeper() {
        use railvti_core::scenario::{
            RailJoint, Scenario, SleeperRange, SupportKind, SupportRamp, SupportSection,
        };
        let mut s = Scenario::default();
        s.track.length_m = 40.0;
        s.track.support.kind = SupportKind::Continuous;
        s.track.support.ramps = vec![SupportRamp {
            from_m: 2.0,
            to_m: 4.0,
            from_modulus_mpa: 20.0,
            to_modulus_mpa: 60.0,
            damping_kns_per_m2: None,
        }];
        s.track.support.sections = vec![SupportSection {
            from_m: 6.0,
            to_m: 9.0,
            modulus_mpa: 0.0,
            damping_kns_per_m2: None,
            kind: Some(SupportKind::Discrete),
        }];
        s.track.support.sleepers = vec![
            SleeperRange {
                from_m: 7.5,
                to_m: 7.5,
                void_mm: Some(1.5),
                ..SleeperRange::default()
            },
            SleeperRange {
                from_m: 8.1,
                to_m: 8.1,
                missing: Some(true),
                ..SleeperRange::default()
            },
        ];
        s.track.joints = vec![RailJoint {
            x_m: 10.0,
            length_m: 0.2,
            bending_stiffness_factor: 0.25,
            dip_mm: 0.0,
            dip_length_m: 1.0,
        }];
        let model = Model::build(&s).unwrap();
        // bins of 0.1 m (the element length)
        let sup = LineSupport::new(&model, 401, 0.1);
        let k = |x: f64| sup.modulus_n_per_m2[(x * 10.0).round() as usize];
        assert_eq!(k(1.0), 62.3e6);
        assert_eq!(k(3.0), 40e6);
        assert!((k(2.5) - 30e6).abs() < 1e-6 * 30e6, "{}", k(2.5));
        assert_eq!(k(5.0), 62.3e6);
        let equivalent = 200e6 * 46e6 / 246e6 / 0.6;
        // sleepers at 6.3, 6.9, ..., 8.7: the nearest one's equivalent modulus
        assert_eq!(k(6.9), equivalent);
        assert_eq!(k(7.0), equivalent);
        assert_eq!(k(7.5), 0.0, "hanging");
        assert_eq!(k(7.4), 0.0, "nearest the hanging one");
        assert_eq!(k(7.2), 0.0, "midway: the softer");
        assert_eq!(k(6.6), equivalent, "midway between two bonded ones");
        assert_eq!(
            k(7.8),
            0.0,
            "midway between the hanging and the missing one"
        );
        assert_eq!(k(8.1), 0.0, "missing");
        assert_eq!(k(9.5), 62.3e6);
        // the joint's elements 9.9-10.0 and 10.0-10.1 (middles 9.95, 10.05)
        let f = |x: f64| sup.bending_factor[(x * 10.0).round() as usize];
        assert_eq!(
            (f(9.8), f(9.9), f(10.0), f(10.1), f(10.2)),
            (1.0, 0.25, 0.25, 0.25, 1.0)
        );
        // coarser bins: the smallest of their elements
        let coarse = LineSupport::new(&model, 41, 1.0);
        assert_eq!(coarse.bending_factor[10], 0.25);
        assert_eq!(coarse.bending_factor[9], 1.0);
        // per line sleeper: only the discrete section's are present
        let line = model.support.sleepers.as_ref().unwrap();
        assert_eq!(sup.sleepers.len(), line.props.len());
        let at = |x: f64| sup.sleepers[line.nearest(x, 0.1).unwrap().0];
        assert_eq!(at(7.5).void_m, Some(1.5e-3));
        assert!(!at(7.5).missing);
        assert!(at(8.1).missing && at(8.1).void_m.is_none());
        assert!(at(1.5).missing, "on the foundation");
        assert_eq!(at(6.9).pad_stiffness_n_per_m, 200e6);
        assert_eq!(at(6.9).ballast_stiffness_n_per_m, 46e6);
        assert_eq!(at(6.9).mass_kg, 150.0);
    }
}
