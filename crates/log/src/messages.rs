//! The railvti message types, one struct per `schemas/railvti.<Type>.json`.
//! The writer keeps one instance of each and overwrites its numbers every step
//! (no allocation per message); readers deserialize into the same types.
//!
//! Signs: displacements, velocities and accelerations are positive downward,
//! pitch positive nose-down, the axial force tension positive, an irregularity
//! positive where it lowers the rail top.

use serde::{Deserialize, Serialize};

/// Foxglove's `time`: simulation time since the start of the run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Timestamp {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds within the second.
    pub nsec: u32,
}

impl Timestamp {
    /// From nanoseconds since the start of the run.
    pub fn from_ns(ns: u64) -> Self {
        Self {
            sec: (ns / 1_000_000_000) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }

    /// Nanoseconds since the start of the run.
    pub fn ns(&self) -> u64 {
        u64::from(self.sec) * 1_000_000_000 + u64::from(self.nsec)
    }
}

/// Simulation time in whole nanoseconds, the `log_time` of a message at `t_s`.
pub fn time_ns(t_s: f64) -> u64 {
    (t_s * 1e9).round().max(0.0) as u64
}

/// A grid position (node, sleeper) rounded to the nanometre, so that `i * 0.1`
/// is written as `0.3`, not `0.30000000000000004`.
pub fn grid_m(x_m: f64) -> f64 {
    (x_m * 1e9).round() / 1e9
}

/// `/vehicle/state` (`railvti.VehicleState`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleState {
    /// Simulation time.
    pub timestamp: Timestamp,
    /// Simulation time (s).
    pub t_s: f64,
    /// Step number (0 = static start).
    pub step: u64,
    /// Cars from the front.
    pub cars: Vec<CarState>,
}

/// One car of [`VehicleState`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarState {
    /// Car name (`car1`).
    pub car: String,
    /// Position of the car's leading wheel (m).
    pub x_m: f64,
    /// Rigid bodies of the car.
    pub bodies: Vec<BodyState>,
}

/// One rigid body of a [`CarState`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyState {
    /// Body name (`car1.carbody`).
    pub name: String,
    /// Position of the body's centre (m).
    pub x_m: f64,
    /// Bounce, positive downward (m).
    pub bounce_m: f64,
    /// Bounce velocity (m/s).
    pub bounce_m_per_s: f64,
    /// Bounce acceleration (m/s^2).
    pub bounce_m_per_s2: f64,
    /// Pitch, positive nose-down (rad); None for a body without pitch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_rad: Option<f64>,
    /// Pitch rate (rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_rad_per_s: Option<f64>,
    /// Pitch acceleration (rad/s^2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_rad_per_s2: Option<f64>,
}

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

/// `/rail/deflection` (`railvti.RailDeflection`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailDeflection {
    /// Simulation time.
    pub timestamp: Timestamp,
    /// Simulation time (s).
    pub t_s: f64,
    /// Step number.
    pub step: u64,
    /// Node positions (m).
    pub x_m: Vec<f64>,
    /// Node deflections (m).
    pub w_m: Vec<f64>,
    /// Node rotations (rad).
    pub theta_rad: Vec<f64>,
    /// Sleeper positions (m), discrete support.
    pub sleeper_x_m: Vec<f64>,
    /// Sleeper displacements (m), discrete support.
    pub sleeper_w_m: Vec<f64>,
}

/// `/track/probes` (`railvti.TrackProbes`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackProbes {
    /// Simulation time.
    pub timestamp: Timestamp,
    /// Simulation time (s).
    pub t_s: f64,
    /// Step number.
    pub step: u64,
    /// Probes in scenario order.
    pub probes: Vec<ProbeSample>,
}

/// One probe of [`TrackProbes`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSample {
    /// Probe name.
    pub name: String,
    /// Probe position (m).
    pub x_m: f64,
    /// Rail deflection (m).
    pub displacement_m: f64,
    /// Rail velocity (m/s).
    pub velocity_m_per_s: f64,
    /// Rail acceleration (m/s^2).
    pub acceleration_m_per_s2: f64,
    /// Continuous support: foundation force per metre of rail (N/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub foundation_pressure_n_per_m: Option<f64>,
    /// Discrete support: the nearest sleeper's position (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleeper_x_m: Option<f64>,
    /// Discrete support: that sleeper's displacement (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleeper_displacement_m: Option<f64>,
    /// Discrete support: pad force (N), compression positive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pad_force_n: Option<f64>,
    /// Discrete support: ballast force (N), compression positive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast_force_n: Option<f64>,
}

/// `/solver/step` (`railvti.SolverStep`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverStep {
    /// Simulation time.
    pub timestamp: Timestamp,
    /// Simulation time (s).
    pub t_s: f64,
    /// Step number.
    pub step: u64,
    /// Leading-wheel position (m).
    pub front_x_m: f64,
    /// Newton iterations of the step.
    pub newton_iterations: u64,
    /// Remaining Newton residual (N).
    pub newton_residual_n: f64,
    /// Loss-of-contact events so far.
    pub separations: u64,
    /// Wheels in contact after the step.
    pub wheels_in_contact: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamp_splits_nanoseconds() {
        let t = Timestamp::from_ns(time_ns(1.25));
        assert_eq!((t.sec, t.nsec), (1, 250_000_000));
        assert_eq!(t.ns(), 1_250_000_000);
        assert_eq!(time_ns(5e-5 * 3.0), 150_000);
    }

    #[test]
    fn optional_fields_are_left_out_not_null() {
        let b = BodyState::default();
        let s = serde_json::to_string(&b).unwrap();
        assert!(!s.contains("null") && !s.contains("pitch"), "{s}");
    }
}
