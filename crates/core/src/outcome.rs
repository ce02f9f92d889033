//! How a run ended ([`RunStatus`]) and what it did ([`RunOutcome`]): what
//! the solver returns and every observer is told at the end.

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// All steps done.
    Complete,
    /// Stopped on request (SIGINT/SIGTERM) at the current step.
    Interrupted,
    /// Stopped because the solution diverged.
    Diverged {
        /// Time of the failed step.
        t_s: f64,
        /// Why.
        reason: String,
    },
}

impl RunStatus {
    /// `complete`, `interrupted` or `diverged`.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Complete => "complete",
            Self::Interrupted => "interrupted",
            Self::Diverged { .. } => "diverged",
        }
    }
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// How it ended.
    pub status: RunStatus,
    /// Steps completed.
    pub steps: usize,
    /// DOFs of the coupled system.
    pub dofs: usize,
    /// Wall time of the whole run (setup, statics, loop).
    pub wall_s: f64,
    /// Wall time of the time loop only.
    pub loop_wall_s: f64,
    /// Bays the moving window advanced and times it was refactored because
    /// the track under it changed (0, 0 on a whole track).
    pub window_moves: (usize, usize),
}

impl RunOutcome {
    /// DOF-steps per second of the time loop.
    pub fn dof_steps_per_s(&self) -> f64 {
        self.dofs as f64 * self.steps as f64 / self.loop_wall_s.max(1e-12)
    }
}
