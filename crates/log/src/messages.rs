//! The railvti message types, one struct per `schemas/railvti.<Type>.json`,
//! each defined with its channel in [`crate::channels`] and re-exported here,
//! and the parts they share (time stamps, grid positions). The writer keeps
//! one instance of each and overwrites its numbers every step (no allocation
//! per message); readers deserialize into the same types.
//!
//! Signs: displacements, velocities and accelerations are positive downward,
//! pitch positive nose-down, the axial force tension positive, an irregularity
//! positive where it lowers the rail top.

use crate::numbers::Numbers;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use crate::channels::axial::{AXIAL_SIGN_CONVENTION, AxialForce, AxialOrigin};
pub use crate::channels::contact::{WheelContact, WheelRailContact};
pub use crate::channels::deflection::RailDeflection;
pub use crate::channels::envelope::{EnvelopeBin, LineEnvelope, SleeperEnvelope};
pub use crate::channels::probes::{ProbeSample, TrackProbes};
pub use crate::channels::solver::SolverStep;
pub use crate::channels::vehicle::{BodyState, CarState, VehicleState};

/// Simulation time as seconds and nanoseconds since the start of the run (Foxglove convention);
/// equals the message log_time.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Numbers,
)]
#[serde(deny_unknown_fields)]
#[schemars(title = "time")]
pub struct Timestamp {
    /// Whole seconds (s).
    pub sec: u32,
    /// Nanoseconds within the second (ns).
    #[schemars(range(min = 0, max = 999999999))]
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
