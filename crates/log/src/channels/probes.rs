//! `/track/probes` (`railvti.TrackProbes`): the rail's response at the
//! scenario's named probes and the support force there, from the support's
//! own force law ([`SupportModel::forces_at`]).

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, grid_m, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;
use railvti_core::model::support::{SupportForces, SupportModel, SupportPoint};

/// Topic of the track probes.
pub const TOPIC: &str = "/track/probes";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.TrackProbes",
    schema: Schema::of::<TrackProbes>(),
    rate: Rate::EveryNSteps("probes_every_n_steps"),
    what: "at the scenario's named probes: rail displacement, velocity, acceleration and support force (and sleeper)",
    recorder: recorder::<ProbesSource>,
};

/// Rail response at the user-named probe positions (scenario probes) after one time step. Channel
/// /track/probes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct TrackProbes {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
    /// equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time (s); step 0 is the static equilibrium at t = 0.
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Time step number (0 = static start).
    pub step: u64,
    /// One entry per probe, in scenario order.
    pub probes: Vec<ProbeSample>,
}

/// One probe.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct ProbeSample {
    /// Probe name from the scenario (`probes.<i>.name`).
    pub name: String,
    /// Probe position along the track (m).
    #[numbers(skip)] // fixed for the run
    pub x_m: f64,
    /// Rail deflection at the probe, positive downward (m).
    pub displacement_m: f64,
    /// Rail vertical velocity at the probe, positive downward (m/s).
    pub velocity_m_per_s: f64,
    /// Rail vertical acceleration at the probe, positive downward (m/s^2).
    pub acceleration_m_per_s2: f64,
    /// Continuous support only: force per metre of rail between rail and foundation, k w + c dw/dt,
    /// positive in compression (N/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub foundation_pressure_n_per_m: Option<f64>,
    /// Discrete support only: position of the sleeper nearest to the probe (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    #[numbers(skip)] // fixed for the run
    pub sleeper_x_m: Option<f64>,
    /// Discrete support only: displacement of that sleeper, positive downward (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub sleeper_displacement_m: Option<f64>,
    /// Discrete support only: rail pad force at that sleeper, k_p (w_rail - w_sleeper) + c_p
    /// d/dt(w_rail - w_sleeper), positive in compression (N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub pad_force_n: Option<f64>,
    /// Discrete support only: ballast force under that sleeper, k_b w_sleeper + c_b dw_sleeper/dt,
    /// positive in compression (N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub ballast_force_n: Option<f64>,
}

/// Fills [`TrackProbes`].
pub(crate) struct ProbesSource {
    message: TrackProbes,
    /// Per probe: the point of the support under it (None: a discrete
    /// support without sleepers).
    support_at: Vec<Option<SupportPoint>>,
    /// Line node of the rail's first node when `support_at` was found (a
    /// moving window renumbers its sleepers as it moves).
    first_node: usize,
}

impl Source for ProbesSource {
    type Message = TrackProbes;

    fn new(model: &Model, _output: &OutputSettings) -> Self {
        let layout = &model.layout;
        let support: &SupportModel = &model.support;
        let support_at: Vec<Option<SupportPoint>> = model
            .scenario
            .probes
            .iter()
            .map(|p| support.point_near(layout, p.x_m))
            .collect();
        let message = TrackProbes {
            probes: model
                .scenario
                .probes
                .iter()
                .zip(&support_at)
                .map(|(p, at)| {
                    // which support fields a probe carries is fixed for the run
                    let sleeper = match at {
                        Some(SupportPoint::Sleeper { index }) => Some(*index),
                        _ => None,
                    };
                    let foundation = matches!(at, Some(SupportPoint::Foundation { .. }));
                    let present = sleeper.map(|_| 0.0);
                    ProbeSample {
                        name: p.name.clone(),
                        x_m: p.x_m,
                        foundation_pressure_n_per_m: foundation.then_some(0.0),
                        sleeper_x_m: sleeper.map(|i| grid_m(layout.sleepers[i].x_m)),
                        sleeper_displacement_m: present,
                        pad_force_n: present,
                        ballast_force_n: present,
                        ..ProbeSample::default()
                    }
                })
                .collect(),
            ..TrackProbes::default()
        };
        Self {
            message,
            support_at,
            first_node: layout.first_node,
        }
    }

    fn message(&self) -> &TrackProbes {
        &self.message
    }

    fn message_mut(&mut self) -> &mut TrackProbes {
        &mut self.message
    }

    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.message;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        let layout = v.layout;
        if layout.first_node != self.first_node {
            self.first_node = layout.first_node;
            for (at, p) in self.support_at.iter_mut().zip(&m.probes) {
                *at = v.model.support.point_near(layout, p.x_m);
            }
        }
        let tr = v.track;
        let mut finite = true;
        for (p, at) in m.probes.iter_mut().zip(&self.support_at) {
            if !on_rail(v, p, *at) {
                // off a moving window: the line there is at rest
                p.displacement_m = 0.0;
                p.velocity_m_per_s = 0.0;
                p.acceleration_m_per_s2 = 0.0;
                for f in [
                    &mut p.foundation_pressure_n_per_m,
                    &mut p.sleeper_displacement_m,
                    &mut p.pad_force_n,
                    &mut p.ballast_force_n,
                ]
                .into_iter()
                .flatten()
                {
                    *f = 0.0;
                }
                continue;
            }
            let (w, wv) = (
                layout.rail_value_at(&tr.u, p.x_m),
                layout.rail_value_at(&tr.v, p.x_m),
            );
            p.displacement_m = w;
            p.velocity_m_per_s = wv;
            p.acceleration_m_per_s2 = layout.rail_value_at(&tr.a, p.x_m);
            finite &= w.is_finite() && wv.is_finite() && p.acceleration_m_per_s2.is_finite();
            let forces = at.and_then(|at| v.model.support.forces_at(layout, tr, at));
            match forces {
                Some(SupportForces::Foundation { pressure_n_per_m }) => {
                    p.foundation_pressure_n_per_m = Some(pressure_n_per_m);
                    finite &= pressure_n_per_m.is_finite();
                }
                Some(SupportForces::Sleeper {
                    sleeper_w_m,
                    pad_force_n,
                    ballast_force_n,
                }) => {
                    p.sleeper_displacement_m = Some(sleeper_w_m);
                    p.pad_force_n = Some(pad_force_n);
                    p.ballast_force_n = Some(ballast_force_n);
                    finite &= pad_force_n.is_finite()
                        && ballast_force_n.is_finite()
                        && sleeper_w_m.is_finite();
                }
                None => {}
            }
        }
        finite
    }
}

/// Whether probe `p` (and the sleeper it reports, `at`) lies on the simulated
/// rail: always on a whole track, on a moving window only while the window
/// covers it.
fn on_rail(v: &StepView<'_>, p: &ProbeSample, at: Option<SupportPoint>) -> bool {
    let layout = v.layout;
    if !layout.covers(p.x_m) {
        return false;
    }
    match (at, p.sleeper_x_m) {
        (Some(SupportPoint::Sleeper { index }), Some(x)) => layout
            .sleepers
            .get(index)
            .is_some_and(|s| grid_m(s.x_m) == x),
        _ => true,
    }
}
