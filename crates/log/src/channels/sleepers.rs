//! `/track/sleepers` (`railvti.TrackSleepers`): what the support carries
//! along the simulated rail, at the rail-shape rate: per sleeper its
//! chainage, pad and ballast force, displacement and velocity and whether
//! its void is open; on continuous support the foundation's force per bay.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, grid_m, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;
use railvti_core::model::layout::TrackLayout;
use railvti_core::model::support::{SupportForces, SupportModel, SupportPoint, void_closed};

/// Topic of the support's forces along the rail.
pub const TOPIC: &str = "/track/sleepers";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.TrackSleepers",
    schema: Schema::of::<TrackSleepers>(),
    rate: Rate::Hz("deflection_rate_hz"),
    what: "per sleeper of the simulated rail: chainage, pad and ballast force, displacement, velocity, void open; on continuous support the foundation force per bay, as arrays against their chainages",
    recorder: recorder::<SleepersSource>,
};

/// What the support carries along the simulated rail at one time step, as arrays so that
/// Foxglove's Plot panel can draw `pad_force_n[:]` against `x_m[:]`: one entry per sleeper (discrete
/// support) and one per rail element, a bay (its foundation's force, continuous support). Forces
/// are compression positive. Channel /track/sleepers, at the rate of /rail/deflection.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct TrackSleepers {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove
    /// convention); equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time (s); step 0 is the static equilibrium at t = 0.
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Time step number (0 = static start).
    pub step: u64,
    /// Position of every sleeper of the simulated rail along the track (m); empty for
    /// continuous support.
    pub x_m: Vec<f64>,
    /// Rail pad force of every sleeper, pad stiffness times rail seat less sleeper displacement
    /// plus pad damping times their velocity difference (N); 0 for a missing sleeper.
    pub pad_force_n: Vec<f64>,
    /// Ballast force under every sleeper (N): the bonded ballast's spring and damper, over a void
    /// the force the step solved (0 while the void is open).
    pub ballast_force_n: Vec<f64>,
    /// Displacement of every sleeper, positive downward (m).
    pub displacement_m: Vec<f64>,
    /// Velocity of every sleeper, positive downward (m/s).
    pub velocity_m_per_s: Vec<f64>,
    /// Whether each sleeper hangs over an open void, its ballast carrying nothing (no unit);
    /// false where the ballast is bonded or the void has closed.
    pub void_open: Vec<bool>,
    /// Centre of every bay (rail element) of the simulated rail (m); empty for discrete
    /// support.
    pub bay_x_m: Vec<f64>,
    /// Force of the continuous foundation over each bay, the foundation pressure integrated
    /// over the element (N); 0 in a bay where sleepers carry the rail.
    pub foundation_force_n: Vec<f64>,
}

/// Fills [`TrackSleepers`].
pub(crate) struct SleepersSource {
    message: TrackSleepers,
    /// Line node of the rail's first node in the message's chainages (a
    /// moving window rewrites them when it has moved).
    first_node: usize,
    /// Per sleeper of the simulated rail: whether it hangs over a void (fixed
    /// for a sleeper; found again with the chainages when the window moves).
    hangs: Vec<bool>,
}

/// Gauss-Legendre points of a bay, as fractions of its length from its
/// start: two points integrate the cubic deflection of an element exactly.
const GAUSS_2: [f64; 2] = [0.211_324_865_405_187_1, 0.788_675_134_594_812_9];

impl SleepersSource {
    /// The chainages and the hanging sleepers of `layout`, the rail where it is.
    fn place(&mut self, layout: &TrackLayout, support: &SupportModel) {
        self.hangs = (0..layout.sleepers.len())
            .map(|i| {
                support
                    .sleeper(layout, i)
                    .is_some_and(|p| p.void_law().is_some())
            })
            .collect();
        let m = &mut self.message;
        for (x, s) in m.x_m.iter_mut().zip(&layout.sleepers) {
            *x = grid_m(s.x_m);
        }
        for (e, x) in m.bay_x_m.iter_mut().enumerate() {
            *x = grid_m(bay_centre_m(layout, e));
        }
        self.first_node = layout.first_node;
    }
}

impl Source for SleepersSource {
    type Message = TrackSleepers;

    fn new(model: &Model, _output: &OutputSettings) -> Self {
        let layout = &model.layout;
        let sleepers = layout.sleepers.len();
        // bays only where a foundation carries the rail somewhere
        let continuous = (0..layout.elements).any(|e| {
            model
                .support
                .foundation_at(bay_centre_m(layout, e))
                .is_some()
        });
        let bays = if continuous { layout.elements } else { 0 };
        let mut source = Self {
            message: TrackSleepers {
                x_m: vec![0.0; sleepers],
                pad_force_n: vec![0.0; sleepers],
                ballast_force_n: vec![0.0; sleepers],
                displacement_m: vec![0.0; sleepers],
                velocity_m_per_s: vec![0.0; sleepers],
                void_open: vec![false; sleepers],
                bay_x_m: vec![0.0; bays],
                foundation_force_n: vec![0.0; bays],
                ..TrackSleepers::default()
            },
            first_node: layout.first_node,
            hangs: Vec::new(),
        };
        source.place(layout, &model.support);
        source
    }

    fn message(&self) -> &TrackSleepers {
        &self.message
    }

    fn message_mut(&mut self) -> &mut TrackSleepers {
        &mut self.message
    }

    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let layout = v.layout;
        if layout.first_node != self.first_node {
            self.place(layout, &v.model.support);
        }
        let (support, track) = (&v.model.support, v.track);
        let m = &mut self.message;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        let mut finite = true;
        for (index, s) in layout.sleepers.iter().enumerate() {
            let (pad, ballast) =
                match support.forces_at(layout, track, SupportPoint::Sleeper { index }) {
                    Some(SupportForces::Sleeper {
                        pad_force_n,
                        ballast_force_n,
                        ..
                    }) => (pad_force_n, ballast_force_n),
                    _ => (0.0, 0.0),
                };
            m.pad_force_n[index] = pad;
            m.ballast_force_n[index] = ballast;
            m.displacement_m[index] = track.u[s.dof];
            m.velocity_m_per_s[index] = track.v[s.dof];
            m.void_open[index] = self.hangs[index] && !void_closed(ballast);
            finite &= pad.is_finite() && ballast.is_finite() && track.u[s.dof].is_finite();
        }
        let length_m = layout.element_length_m;
        for (e, force) in m.foundation_force_n.iter_mut().enumerate() {
            let start_m = layout.node_x_m(e);
            *force = GAUSS_2
                .iter()
                .map(|g| {
                    let x_m = start_m + g * length_m;
                    match support.forces_at(layout, track, SupportPoint::Foundation { x_m }) {
                        Some(SupportForces::Foundation { pressure_n_per_m }) => {
                            0.5 * length_m * pressure_n_per_m
                        }
                        _ => 0.0,
                    }
                })
                .sum();
            finite &= force.is_finite();
        }
        finite
    }
}

/// Chainage of the centre of element `e` of `layout`.
fn bay_centre_m(layout: &TrackLayout, e: usize) -> f64 {
    layout.node_x_m(e) + 0.5 * layout.element_length_m
}
