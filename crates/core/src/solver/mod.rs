//! How the system moves: Newmark integration with the wheel-rail contact
//! solved every step, and the static start.

mod condensed;
mod correct;
mod events;
pub mod generalized_alpha;
pub mod integrator;
mod load_vector;
pub mod newmark;
mod predict;
pub mod run;
pub mod statics;
mod step_failure;
mod window_follow;

pub use crate::outcome::{RunOutcome, RunStatus};
pub use run::{RunError, simulate};
