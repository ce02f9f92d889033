//! `/tf` (`foxglove.FrameTransform`): the frame `car`, which moves with the
//! train along the frame `track` of the 3D scene, so that a 3D panel can
//! follow the car (`followTf: "car"`) over a line of any length. Written with
//! the scene, at `output.scene_rate_hz`.
//!
//! The frame's origin is the centre of the first car (midway between its
//! leading and trailing wheel), on the rail's undeformed top: only its
//! chainage changes, and its axes are those of `track` (no rotation), so a
//! camera that follows it keeps its view of the car.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::scene::{Quaternion, Vector3};
use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;

/// Topic of the transforms.
pub const TOPIC: &str = "/tf";
/// The frame of the scene: x along the track, y across, z up (m).
pub const TRACK_FRAME: &str = "track";
/// The frame that moves with the first car.
pub const CAR_FRAME: &str = "car";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "foxglove.FrameTransform",
    schema: Schema::of::<FrameTransform>(),
    rate: Rate::Hz("scene_rate_hz"),
    what: "the frame `car` (the centre of the first car) in the scene's frame `track`, for a 3D panel to follow the car",
    recorder: recorder::<TfSource>,
};

/// Foxglove's `foxglove.FrameTransform`: the pose of the child frame in the
/// parent frame. Channel /tf.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
pub struct FrameTransform {
    /// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
    /// equals the message log_time.
    pub timestamp: Timestamp,
    /// Name of the parent frame: `track`.
    #[numbers(skip)]
    pub parent_frame_id: String,
    /// Name of the child frame: `car`.
    #[numbers(skip)]
    pub child_frame_id: String,
    /// Origin of the child frame in the parent frame: the chainage of the first car's centre as x
    /// (m).
    pub translation: Vector3,
    /// Rotation of the child frame: none (no unit).
    pub rotation: Quaternion,
}

/// Fills [`FrameTransform`] from the leading wheel's chainage.
pub(crate) struct TfSource {
    message: FrameTransform,
    /// The first car's centre behind the leading wheel (m).
    centre_behind_front_m: f64,
}

impl Source for TfSource {
    type Message = FrameTransform;

    fn new(model: &Model, _output: &OutputSettings) -> Self {
        let first_car = model.vehicle.wheels.iter().filter(|w| w.car == 0);
        let (front, back) = first_car.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), w| {
            (a.min(w.offset_m), b.max(w.offset_m))
        });
        let centre_behind_front_m = if front <= back {
            0.5 * (front + back)
        } else {
            0.0
        };
        Self {
            message: FrameTransform {
                parent_frame_id: TRACK_FRAME.into(),
                child_frame_id: CAR_FRAME.into(),
                ..FrameTransform::default()
            },
            centre_behind_front_m,
        }
    }

    fn message(&self) -> &FrameTransform {
        &self.message
    }

    fn message_mut(&mut self) -> &mut FrameTransform {
        &mut self.message
    }

    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.message;
        m.timestamp = Timestamp::from_ns(time_ns(v.t_s));
        m.translation.x = v.front_x_m - self.centre_behind_front_m;
        m.translation.x.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use railvti_core::Scenario;

    #[test]
    fn the_car_frame_sits_midway_between_the_first_cars_wheels() {
        let s = Scenario::default();
        let model = Model::build(&s).unwrap();
        let source = TfSource::new(&model, &OutputSettings::default());
        let offsets: Vec<f64> = model
            .vehicle
            .wheels
            .iter()
            .filter(|w| w.car == 0)
            .map(|w| w.offset_m)
            .collect();
        assert_eq!(offsets.len(), 4, "the baseline car has four wheels");
        // the baseline car: axles 2 x 1.25 m apart on bogies 2 x 9.5 m apart
        let wheelbase_m =
            2.0 * (s.vehicle.car.bogie_half_spacing_m + s.vehicle.car.axle_half_spacing_m);
        assert!((source.centre_behind_front_m - 0.5 * wheelbase_m).abs() < 1e-12);
        assert_eq!(source.message.rotation, Quaternion::default());
        assert_eq!(source.message.parent_frame_id, "track");
        assert_eq!(source.message.child_frame_id, "car");
    }
}
