//! The one seam between the solver and everything that watches it: an
//! [`Observer`] receives every step's state (step 0 is the static start). The
//! summary, the MCAP log and tests are observers; the solver knows none of them.

use crate::model::Model;
use crate::model::excitation::Strike;
use crate::model::layout::TrackLayout;
use crate::outcome::RunOutcome;
use crate::state::{TrackState, VehicleMotion, WheelState};

/// An error raised by an observer (an I/O error of a log, say); it stops the run.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// The state after one step, borrowed from the solver.
pub struct StepView<'a> {
    /// Step number (0 = static equilibrium at the start).
    pub step: usize,
    /// Simulated time.
    pub t_s: f64,
    /// Leading-wheel position.
    pub front_x_m: f64,
    /// The model being run.
    pub model: &'a Model,
    /// The simulated rail at this step: the whole track (`model.layout`), or
    /// the moving window where it is now. Chainages go through it.
    pub layout: &'a TrackLayout,
    /// Track state.
    pub track: &'a TrackState,
    /// Vehicle state.
    pub vehicle: &'a VehicleMotion,
    /// Wheels, from the front.
    pub wheels: &'a [WheelState],
    /// Newton iterations of this step.
    pub newton_iterations: usize,
    /// Remaining Newton residual of this step.
    pub newton_residual_n: f64,
    /// Loss-of-contact events so far (a wheel going from contact to no contact).
    pub separations: usize,
    /// Times a void under a hanging sleeper closed so far (its ballast went
    /// from no force to force).
    pub void_closings: usize,
    /// Times a void opened again so far.
    pub void_openings: usize,
    /// The wheel flats' strikes during this step (none at step 0; see
    /// [`crate::model::excitation::strike`]).
    pub strikes: &'a [Strike],
}

/// Watches a run.
pub trait Observer {
    /// Called at step 0 and after every step.
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError>;
    /// Called once at the end, whatever the status.
    fn finish(&mut self, _model: &Model, _outcome: &RunOutcome) -> Result<(), ObserverError> {
        Ok(())
    }
}
