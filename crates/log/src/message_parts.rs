//! The parts every railvti message shares: the time stamp (Foxglove's
//! `time`), the log time of a step and grid positions rounded to the
//! nanometre. Below the channels, which build their messages from them.

use crate::numbers::Numbers;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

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
