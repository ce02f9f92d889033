//! How the system moves: Newmark integration with the wheel-rail contact
//! solved every step, and the static start; and the track's static state
//! after its ballast or ground has settled (issue 32's degradation loop);
//! and batches of runs of one mesh stepped together, lane by lane.

pub mod batch;
mod condensed;
mod correct;
mod events;
pub mod generalized_alpha;
pub mod integrator;
mod load_vector;
pub mod newmark;
mod predict;
pub mod run;
mod settled_track;
pub mod statics;
mod step_failure;
mod vehicle_matrices;
mod window_follow;

pub use crate::outcome::{RunOutcome, RunStatus};
pub use batch::{AUTO_LANES, BatchKey, MAX_LANES, MAX_SIZE_RATIO, batch_groups, simulate_batch};
pub use run::{RunError, simulate};
pub use settled_track::{
    GRAVITY_M_PER_S2, PreloadedTrack, SettleError, SettledTrack, Settlement, settled_track,
};
