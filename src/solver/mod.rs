//! How the system moves: banded factorization, Newmark integration with the
//! wheel-rail contact solved every step, and the static start.

pub mod banded;
pub mod dense;
pub mod integrator;
pub mod newmark;
pub mod run;
pub mod statics;

pub use run::{RunError, RunOutcome, RunStatus, simulate};
