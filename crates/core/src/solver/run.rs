//! The time loop: static start, then Newmark steps at constant speed from the
//! start to the end position, every step shown to the observers.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::events::StepEvents;
use super::integrator::{Integrator, SetupError, StepFailure, StepReport};
use super::statics::{StaticError, static_equilibrium};
use crate::model::Model;
use crate::observer::{Observer, ObserverError, StepView};
use crate::outcome::{RunOutcome, RunStatus};
use crate::state::{TrackState, VehicleMotion, WheelState};

/// A run that could not start or was stopped by an observer.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// No static equilibrium.
    #[error(transparent)]
    Static(#[from] StaticError),
    /// The effective matrices could not be factored.
    #[error("cannot set up the time integration: {0}")]
    Setup(#[from] SetupError),
    /// An observer failed (e.g. the log could not be written).
    #[error("{0}")]
    Observer(ObserverError),
}

/// Runs `model`, showing every step to `observers`. `stop` ends the run at the
/// current step (status `Interrupted`). Divergence is a status, not an error, so
/// observers can still close their logs.
pub fn simulate(
    model: &Model,
    observers: &mut [&mut dyn Observer],
    stop: Option<&AtomicBool>,
) -> Result<RunOutcome, RunError> {
    let mut run = RunState::start(model, observers)?;
    for step in 1..=model.steps {
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            run.status = RunStatus::Interrupted;
            break;
        }
        run.follow(step)?;
        let front_x_m = model.front_x_m(run.t_s(step));
        let RunState {
            integrator,
            track,
            vehicle,
            wheels,
            ..
        } = &mut run;
        match integrator.step(track, vehicle, wheels, front_x_m) {
            Ok(report) => run.show_step(step, report, observers)?,
            Err(failure) => {
                run.diverge(step, &failure);
                break;
            }
        }
    }
    run.finish(observers)
}

/// A run under way: its integrator, its state after the last step, its
/// events and how it stands; the one time loop of [`simulate`] and of a
/// batch's lanes ([`super::batch`]).
pub(super) struct RunState<'m> {
    model: &'m Model,
    pub(super) integrator: Integrator<'m>,
    pub(super) track: TrackState,
    pub(super) vehicle: VehicleMotion,
    pub(super) wheels: Vec<WheelState>,
    events: StepEvents,
    started: Instant,
    loop_start: Instant,
    pub(super) status: RunStatus,
    /// Steps done.
    done: usize,
}

impl<'m> RunState<'m> {
    /// The static start of `model`, shown to `observers` as step 0.
    pub(super) fn start(
        model: &'m Model,
        observers: &mut [&mut dyn Observer],
    ) -> Result<Self, RunError> {
        let started = Instant::now();
        let st = static_equilibrium(model, model.start_m)?;
        let integrator = Integrator::new(model).map_err(RunError::Setup)?;
        let events = StepEvents::new(model, &st.wheels);
        let run = Self {
            model,
            integrator,
            track: st.track,
            vehicle: st.vehicle,
            wheels: st.wheels,
            events,
            started,
            loop_start: started,
            status: RunStatus::Complete,
            done: 0,
        };
        let v0 = run.view(0, st.iterations, 0.0);
        for o in observers.iter_mut() {
            o.observe(&v0).map_err(RunError::Observer)?;
        }
        Ok(Self {
            loop_start: Instant::now(),
            ..run
        })
    }

    /// The time at the end of step `step`.
    pub(super) fn t_s(&self, step: usize) -> f64 {
        step as f64 * self.model.dt_s
    }

    /// Moves the window (if any) to where the leading wheel is at the end
    /// of step `step`.
    pub(super) fn follow(&mut self, step: usize) -> Result<(), RunError> {
        let front_x_m = self.model.front_x_m(self.t_s(step));
        self.integrator
            .follow(front_x_m, &mut self.track)
            .map_err(RunError::Setup)?;
        Ok(())
    }

    /// Step `step` done with `report`: collects its events and shows it to
    /// `observers`.
    pub(super) fn show_step(
        &mut self,
        step: usize,
        report: StepReport,
        observers: &mut [&mut dyn Observer],
    ) -> Result<(), RunError> {
        self.events
            .collect(self.model, &self.wheels, self.t_s(step));
        self.done = step;
        let v = self.view(step, report.iterations, report.residual_n);
        for o in observers.iter_mut() {
            o.observe(&v).map_err(RunError::Observer)?;
        }
        Ok(())
    }

    /// Step `step` failed: the run has diverged there.
    pub(super) fn diverge(&mut self, step: usize, failure: &StepFailure) {
        self.status = RunStatus::Diverged {
            t_s: self.t_s(step),
            reason: failure.to_string(),
        };
    }

    /// The view of the state after step `step`, whose Newton took
    /// `iterations` to `residual_n`.
    fn view(&self, step: usize, iterations: usize, residual_n: f64) -> StepView<'_> {
        let model = self.model;
        let t_s = self.t_s(step);
        // the support's constraints are its hanging sleepers' voids
        let (void_closings, void_openings) = self.integrator.constraint_events();
        StepView {
            step,
            t_s,
            front_x_m: model.front_x_m(t_s),
            model,
            layout: self.integrator.layout(),
            track: &self.track,
            vehicle: &self.vehicle,
            wheels: &self.wheels,
            newton_iterations: iterations,
            newton_residual_n: residual_n,
            separations: self.events.separations,
            void_closings,
            void_openings,
            strikes: self.events.strikes(),
        }
    }

    /// Ends the run: its outcome, shown to `observers`.
    pub(super) fn finish(
        self,
        observers: &mut [&mut dyn Observer],
    ) -> Result<RunOutcome, RunError> {
        let outcome = RunOutcome {
            status: self.status,
            steps: self.done,
            dofs: self.model.dofs(),
            wall_s: self.started.elapsed().as_secs_f64(),
            loop_wall_s: self.loop_start.elapsed().as_secs_f64(),
            window_moves: self.integrator.window_moves(),
        };
        for o in observers.iter_mut() {
            o.finish(self.model, &outcome).map_err(RunError::Observer)?;
        }
        Ok(outcome)
    }
}
