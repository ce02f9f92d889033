//! The messages of the degradation log, [`DegradationStep`] and
//! [`DegradationSleepers`]: one loop step as the log writes it, their JSON
//! Schema derived from these types (the doc comments are the descriptions)
//! like every run channel's.

use schemars::JsonSchema;
use serde::Serialize;

use super::LoopState;

/// One step of the degradation loop (railvti degrade): the traffic so far
/// and the state of the track its passages ran on. log_time = publish_time
/// = the million gross tonnes before the step, in nanoseconds (so the Plot
/// panel's time axis reads MGT in seconds). Channel /degradation/step.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct DegradationStep {
    /// The step's number, from 0 (the initial track) (no unit).
    #[schemars(range(min = 0))]
    step: u64,
    /// Axle passes before this step (no unit).
    #[schemars(range(min = 0))]
    axle_passes: f64,
    /// Million gross tonnes before this step (MGT).
    #[schemars(range(min = 0))]
    mgt: f64,
    /// Axle passes this step adds before the next passages; 0 on the last
    /// step, the final track (no unit).
    #[schemars(range(min = 0))]
    step_axle_passes: f64,
    /// The largest settlement of any sleeper so far (mm).
    #[schemars(range(min = 0))]
    max_settlement_mm: f64,
    /// Chainage of the sleeper that settled most (m).
    max_settlement_at_m: f64,
    /// The sleepers' mean settlement so far (mm).
    #[schemars(range(min = 0))]
    mean_settlement_mm: f64,
    /// Sleepers hanging over a void (no unit).
    #[schemars(range(min = 0))]
    hanging_sleepers: u64,
    /// The deepest void between a sleeper and its ballast (mm; 0 if none).
    #[schemars(range(min = 0))]
    max_void_mm: f64,
    /// The peak wheel-rail contact force of the step's passages, over the
    /// traffic's vehicles (kN).
    max_contact_force_kn: f64,
    /// The largest load cycle on any sleeper's ballast in the step's
    /// passages (kN).
    max_cycle_kn: f64,
}

/// Every sleeper at one step of the degradation loop: one array element per
/// line sleeper, in increasing chainage. log_time as /degradation/step.
/// Channel /degradation/sleepers.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct DegradationSleepers {
    /// The step's number (no unit).
    #[schemars(range(min = 0))]
    step: u64,
    /// Million gross tonnes before this step (MGT).
    #[schemars(range(min = 0))]
    mgt: f64,
    /// Each sleeper's chainage (m).
    sleeper_x_m: Vec<f64>,
    /// Each sleeper's ballast settlement so far (mm).
    settlement_mm: Vec<f64>,
    /// Each sleeper's void, the gap it travels before its ballast carries
    /// force (mm; 0 where its ballast is in contact, see hanging).
    void_mm: Vec<f64>,
    /// Whether each sleeper hangs over a void.
    hanging: Vec<bool>,
    /// Each sleeper's largest load cycle in the step's passages (kN).
    largest_cycle_kn: Vec<f64>,
}

impl DegradationStep {
    pub(crate) fn of(s: &LoopState<'_>) -> Self {
        let (max_settlement_mm, max_settlement_at_m) =
            s.settlement_mm.iter().zip(s.sleeper_x_m).fold(
                (0.0, s.sleeper_x_m.first().copied().unwrap_or(0.0)),
                |(m, at), (&v, &x)| {
                    if v > m { (v, x) } else { (m, at) }
                },
            );
        let n = s.settlement_mm.len().max(1) as f64;
        Self {
            step: s.step as u64,
            axle_passes: s.axle_passes_before,
            mgt: s.mgt_before,
            step_axle_passes: s.axle_passes,
            max_settlement_mm,
            max_settlement_at_m,
            mean_settlement_mm: s.settlement_mm.iter().sum::<f64>() / n,
            hanging_sleepers: s.void_mm.iter().filter(|v| v.is_some()).count() as u64,
            max_void_mm: s.void_mm.iter().flatten().copied().fold(0.0, f64::max),
            max_contact_force_kn: s.max_contact_force_kn.iter().copied().fold(0.0, f64::max),
            max_cycle_kn: s.largest_cycle_kn.iter().copied().fold(0.0, f64::max),
        }
    }
}

impl DegradationSleepers {
    pub(crate) fn of(s: &LoopState<'_>) -> Self {
        Self {
            step: s.step as u64,
            mgt: s.mgt_before,
            sleeper_x_m: s.sleeper_x_m.to_vec(),
            settlement_mm: s.settlement_mm.to_vec(),
            void_mm: s.void_mm.iter().map(|v| v.unwrap_or(0.0)).collect(),
            hanging: s.void_mm.iter().map(Option::is_some).collect(),
            largest_cycle_kn: s.largest_cycle_kn.to_vec(),
        }
    }
}
