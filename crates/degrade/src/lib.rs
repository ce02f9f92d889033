//! The degradation loop (issue 32): the track's ballast settles under
//! traffic, and the settled track changes the loads that settle it.
//!
//! Each loop step runs one dynamic passage of every vehicle of the traffic
//! over the track as it is now (`passage.rs`), takes each sleeper's load
//! cycles (`railvti_core::CycleAmplitudeObserver`: one per axle), chooses
//! the most axle passes that settle no sleeper by more than
//! `degradation.max_increment_mm` (`railvti_core::settlement::step_axle_passes`,
//! the adaptive step of Nielsen & Li 2018), advances each sleeper's
//! settlement law by them, and turns the settlement so far into the track's
//! new state (`railvti_core::solver::PreloadedTrack::settle`: new voids, the
//! rail's settled level), which the next step's passages run on. After the
//! traffic, one more passage shows the final track's loads.
//!
//! Every step's passage scenario is written as `DIR/steps/NNNN/TRAFFIC.toml`
//! (with its level as `level.csv` beside it), so `railvti simulate` reruns
//! any passage alone; the steps' records go to `DIR/degradation.jsonl`, one
//! JSON object per line ([`LoopStep`]), read back by [`read_records`].

mod passage;
mod records;
mod resume;
mod run;

pub use passage::Passage;
pub use records::{
    MAX_RECORD_LINE_BYTES, MAX_RECORDS_BYTES, RECORDS_FILE, Records, RecordsError, parse_records,
    read_records,
};
pub use run::{DegradeError, DegradeOptions, Degraded, LoggedSteps, LoopStep, degrade};
