//! The time loop: static start, then Newmark steps at constant speed from the
//! start to the end position, every step shown to the observers.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::events::StepEvents;
use super::integrator::{Integrator, SetupError};
use super::statics::{StaticError, static_equilibrium};
use crate::model::Model;
use crate::observer::{Observer, ObserverError, StepView};
use crate::outcome::{RunOutcome, RunStatus};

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
    let started = Instant::now();
    let st = static_equilibrium(model, model.start_m)?;
    let mut integrator = Integrator::new(model).map_err(RunError::Setup)?;
    let (mut track, mut vehicle, mut wheels) = (st.track, st.vehicle, st.wheels);
    let mut events = StepEvents::new(model, &wheels);
    let v0 = StepView {
        step: 0,
        t_s: 0.0,
        front_x_m: model.start_m,
        model,
        layout: integrator.layout(),
        track: &track,
        vehicle: &vehicle,
        wheels: &wheels,
        newton_iterations: st.iterations,
        newton_residual_n: 0.0,
        separations: 0,
        void_closings: 0,
        void_openings: 0,
        strikes: events.strikes(),
    };
    for o in observers.iter_mut() {
        o.observe(&v0).map_err(RunError::Observer)?;
    }
    let loop_start = Instant::now();
    let mut status = RunStatus::Complete;
    let mut done = 0;
    for step in 1..=model.steps {
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            status = RunStatus::Interrupted;
            break;
        }
        let t = step as f64 * model.dt_s;
        integrator
            .follow(model.front_x_m(t), &mut track)
            .map_err(RunError::Setup)?;
        let report =
            match integrator.step(&mut track, &mut vehicle, &mut wheels, model.front_x_m(t)) {
                Ok(r) => r,
                Err(failure) => {
                    status = RunStatus::Diverged {
                        t_s: t,
                        reason: failure.to_string(),
                    };
                    break;
                }
            };
        events.collect(model, &wheels, t);
        done = step;
        // the support's constraints are its hanging sleepers' voids
        let (void_closings, void_openings) = integrator.constraint_events();
        let v = StepView {
            step,
            t_s: t,
            front_x_m: model.front_x_m(t),
            model,
            layout: integrator.layout(),
            track: &track,
            vehicle: &vehicle,
            wheels: &wheels,
            newton_iterations: report.iterations,
            newton_residual_n: report.residual_n,
            separations: events.separations,
            void_closings,
            void_openings,
            strikes: events.strikes(),
        };
        for o in observers.iter_mut() {
            o.observe(&v).map_err(RunError::Observer)?;
        }
    }
    let outcome = RunOutcome {
        status,
        steps: done,
        dofs: model.dofs(),
        wall_s: started.elapsed().as_secs_f64(),
        loop_wall_s: loop_start.elapsed().as_secs_f64(),
        window_moves: integrator.window_moves(),
    };
    for o in observers.iter_mut() {
        o.finish(model, &outcome).map_err(RunError::Observer)?;
    }
    Ok(outcome)
}
