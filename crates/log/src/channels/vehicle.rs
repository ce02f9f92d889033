//! `/vehicle/state` (`railvti.VehicleState`): displacement, velocity and
//! acceleration of every vehicle DOF, per car and rigid body.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;

/// Topic of the vehicle state.
pub const TOPIC: &str = "/vehicle/state";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "railvti.VehicleState",
    schema: Schema::of::<VehicleState>(),
    rate: Rate::EveryNSteps("vehicle_every_n_steps"),
    what: "displacement, velocity, acceleration of every vehicle DOF, per car and body; car positions",
    recorder: recorder::<VehicleSource>,
};

/// State of every vehicle DOF after one time step, per car and per rigid body. Displacements are
/// positive downward (bounce) and nose-down (pitch), measured from the unloaded position of the
/// vehicle model. Channel /vehicle/state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct VehicleState {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
    /// equals the message log_time.
    pub timestamp: Timestamp,
    /// Simulation time (s); step 0 is the static equilibrium at t = 0.
    #[schemars(range(min = 0))]
    pub t_s: f64,
    /// Time step number (0 = static start).
    pub step: u64,
    /// One entry per car of the train, from the front (a single entry for a quarter car or moving
    /// forces).
    pub cars: Vec<CarState>,
}

/// One car (or moving force), from the front.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct CarState {
    /// Car name (car1, car2, ...).
    pub car: String,
    /// Position along the track of this car's leading wheel (m).
    pub x_m: f64,
    /// Rigid bodies of the car (carbody, bogies, wheels); empty for moving forces. Each body's DOFs
    /// are named `<body>.bounce_m` and `<body>.pitch_rad` in the railvti.run metadata.
    pub bodies: Vec<BodyState>,
}

/// One rigid body of a car.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct BodyState {
    /// Body name, e.g. car1.carbody, car1.bogie1, car1.wheel1.
    pub name: String,
    /// Position of the body's centre along the track (m).
    pub x_m: f64,
    /// Vertical displacement, positive downward (m).
    pub bounce_m: f64,
    /// Vertical velocity, positive downward (m/s).
    pub bounce_m_per_s: f64,
    /// Vertical acceleration, positive downward (m/s^2).
    pub bounce_m_per_s2: f64,
    /// Pitch angle, positive nose-down (rad). Absent for bodies without pitch (wheels).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub pitch_rad: Option<f64>,
    /// Pitch rate, positive nose-down (rad/s). Absent for bodies without pitch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub pitch_rad_per_s: Option<f64>,
    /// Pitch acceleration, positive nose-down (rad/s^2). Absent for bodies without pitch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub pitch_rad_per_s2: Option<f64>,
}

/// Number of cars of the vehicle (at least 1).
pub fn car_count(model: &Model) -> usize {
    let v = &model.vehicle;
    v.wheels
        .iter()
        .map(|w| w.car)
        .chain(v.bodies.iter().map(|b| b.car))
        .max()
        .map_or(1, |c| c + 1)
}

/// Fills [`VehicleState`].
pub(crate) struct VehicleSource {
    message: VehicleState,
    /// Per car: indices into `model.vehicle.bodies`.
    car_bodies: Vec<Vec<usize>>,
    /// Per car: the smallest offset behind the leading wheel of its wheels.
    car_offset_m: Vec<f64>,
}

impl Source for VehicleSource {
    type Message = VehicleState;

    fn new(model: &Model, _output: &OutputSettings) -> Self {
        let v = &model.vehicle;
        let cars = car_count(model);
        let mut car_bodies = vec![Vec::new(); cars];
        for (i, b) in v.bodies.iter().enumerate() {
            car_bodies[b.car].push(i);
        }
        let car_offset_m = (0..cars)
            .map(|c| {
                v.wheels
                    .iter()
                    .filter(|w| w.car == c)
                    .map(|w| w.offset_m)
                    .fold(f64::INFINITY, f64::min)
            })
            .map(|o| if o.is_finite() { o } else { 0.0 })
            .collect();
        let message = VehicleState {
            cars: car_bodies
                .iter()
                .enumerate()
                .map(|(c, bodies)| CarState {
                    car: format!("car{}", c + 1),
                    x_m: 0.0,
                    bodies: bodies
                        .iter()
                        .map(|&b| {
                            let body = &v.bodies[b];
                            let pitch = body.pitch_dof.map(|_| 0.0);
                            BodyState {
                                name: body.name.clone(),
                                pitch_rad: pitch,
                                pitch_rad_per_s: pitch,
                                pitch_rad_per_s2: pitch,
                                ..BodyState::default()
                            }
                        })
                        .collect(),
                })
                .collect(),
            ..VehicleState::default()
        };
        Self {
            message,
            car_bodies,
            car_offset_m,
        }
    }

    fn message(&self) -> &VehicleState {
        &self.message
    }

    fn message_mut(&mut self) -> &mut VehicleState {
        &mut self.message
    }

    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let (ts, t) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s);
        let m = &mut self.message;
        (m.timestamp, m.t_s, m.step) = (ts, t, v.step as u64);
        let (u, vel, acc) = (&v.vehicle.u, &v.vehicle.v, &v.vehicle.a);
        let bodies = &v.model.vehicle.bodies;
        let mut finite = true;
        for ((car, idx), offset) in m
            .cars
            .iter_mut()
            .zip(&self.car_bodies)
            .zip(&self.car_offset_m)
        {
            car.x_m = v.front_x_m - offset;
            for (b, &i) in car.bodies.iter_mut().zip(idx) {
                let body = &bodies[i];
                let z = body.bounce_dof;
                b.x_m = v.front_x_m - body.offset_m;
                (b.bounce_m, b.bounce_m_per_s, b.bounce_m_per_s2) = (u[z], vel[z], acc[z]);
                finite &= u[z].is_finite() && vel[z].is_finite() && acc[z].is_finite();
                if let Some(p) = body.pitch_dof {
                    (b.pitch_rad, b.pitch_rad_per_s, b.pitch_rad_per_s2) =
                        (Some(u[p]), Some(vel[p]), Some(acc[p]));
                    finite &= u[p].is_finite() && vel[p].is_finite() && acc[p].is_finite();
                }
            }
        }
        finite
    }
}
