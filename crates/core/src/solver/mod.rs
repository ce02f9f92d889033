//! How the system moves: Newmark integration with the wheel-rail contact
//! solved every step, and the static start.

pub mod generalized_alpha;
pub mod integrator;
pub mod newmark;
pub mod run;
pub mod statics;

pub use crate::outcome::{RunOutcome, RunStatus};
pub use run::{RunError, simulate};
