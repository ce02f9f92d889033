//! One Newmark step of the coupled vehicle-track system (eq. 20), exact and
//! O(n), as a pipeline of stages, each in a file of its own under `solver/`
//! (the way rapier splits its physics pipeline); [`Integrator::step`] calls
//! them in order:
//!
//! 1. `predict.rs`: the track's `y* = L^-1 R` and the vehicle's `u_v*`, the
//!    new state if no contact force acted;
//! 2. `condensed.rs`: the wheels' contact forces and the support's
//!    unilateral constraint forces, by Newton on a few equations in these
//!    forces alone;
//! 3. `correct.rs`: superpose and back-solve once, update the velocities,
//!    accelerations, constraint forces and wheels.
//!
//! Before a step a moving window follows the vehicle (`window_follow.rs`,
//! [`Integrator::follow`]); after it the time loop collects the step's
//! events (`events.rs`: separations, strikes). The track's effective matrix
//! `K^ = K + a0 M + a1 C` is constant, factored once as `L L^T`; no
//! allocation per step.
//!
//! The support's unilateral constraints
//! ([`crate::model::support::constraint`]: a sleeper hanging over a void)
//! are forces like the wheels': each is out of `K^`, its load vector is
//! `-e_k` (it pushes its DOF up), and its force follows its
//! [`UnilateralLaw`](crate::model::support::UnilateralLaw) within the step,
//! so the wheels and the constraints near them are solved together,
//! exactly, by a semismooth Newton (the law as a complementarity, see
//! [`crate::model::support::StepUnilateralLaw`]).

use nalgebra::DMatrix;

use super::condensed::Condensed;
use super::correct::Corrector;
use super::generalized_alpha::AlphaScheme;
use super::predict::Predictor;
use super::window_follow::MovingWindow;
use crate::linalg::banded::{BandPair, BandedCholesky, NotPositiveDefinite, SymBanded};
use crate::model::Model;
use crate::model::layout::TrackLayout;
use crate::model::support::Constraints;
use crate::model::track::TrackMatrices;
use crate::state::{TrackState, VehicleMotion, WheelState};

pub use super::condensed::StepReport;
pub use super::step_failure::StepFailure;

/// Why the integration could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// The track's effective matrix `K + a0 M + a1 C` is not positive definite.
    #[error("effective track matrix: {0}")]
    Track(NotPositiveDefinite),
    /// The vehicle's effective matrix cannot be inverted.
    #[error("effective vehicle matrix is singular")]
    VehicleSingular,
    /// The integration scheme's settings are invalid.
    #[error("{0}")]
    Scheme(String),
}

/// The integrator with its factorizations and its stages' buffers.
pub struct Integrator<'m> {
    model: &'m Model,
    /// The simulated rail now: the whole track, or the window where it is.
    layout: TrackLayout,
    window: Option<MovingWindow>,
    /// The integration scheme (Newmark, generalized-alpha, HHT).
    scheme: AlphaScheme,
    /// The track's `K` (generalized-alpha only: its `K u_n` term).
    stiffness: Option<SymBanded>,
    chol: BandedCholesky,
    /// `M` and `C` of the track by full rows, for the predictor.
    mass_damping: BandPair,
    /// `K^_v^-1` of the vehicle.
    hv: DMatrix<f64>,
    /// The support's unilateral constraints on the simulated rail now (in
    /// the condensed system after the wheels), and their events so far.
    constraints: Constraints,
    predictor: Predictor,
    condensed: Condensed,
    corrector: Corrector,
}

/// The factor of the effective matrix `K + c_m M + a1 C` of `track`
/// (Newmark: `c_m = a0`).
fn effective_factor(
    track: &TrackMatrices,
    scheme: &AlphaScheme,
) -> Result<BandedCholesky, SetupError> {
    let mut keff = track.stiffness.clone();
    keff.add_scaled(scheme.mass_coefficient(), &track.mass);
    keff.add_scaled(scheme.newmark.a1, &track.damping);
    BandedCholesky::factor(&keff).map_err(SetupError::Track)
}

impl<'m> Integrator<'m> {
    /// Factors the effective matrices of `model`.
    pub fn new(model: &'m Model) -> Result<Self, SetupError> {
        let scheme = AlphaScheme::from_solver(&model.scenario.solver, model.dt_s)
            .map_err(|e| SetupError::Scheme(e.to_string()))?;
        let nm = scheme.newmark;
        let chol = effective_factor(&model.track, &scheme)?;
        let window = model
            .window
            .as_ref()
            .map(|spec| MovingWindow::new(spec, model));
        let veh = &model.vehicle;
        let nv = veh.dof_names.len();
        let kv = &veh.stiffness + &veh.mass * scheme.mass_coefficient() + &veh.damping * nm.a1;
        let hv = if nv > 0 {
            kv.try_inverse().ok_or(SetupError::VehicleSingular)?
        } else {
            DMatrix::zeros(0, 0)
        };
        let nw = veh.wheels.len();
        let yv = DMatrix::from_fn(nw, nw, |i, j| {
            match (veh.wheels[i].dof, veh.wheels[j].dof) {
                (Some(a), Some(b)) => hv[(a, b)],
                _ => 0.0,
            }
        });
        let n = model.layout.dofs;
        let mut integrator = Self {
            model,
            layout: model.layout.clone(),
            window,
            scheme,
            stiffness: (!scheme.is_newmark()).then(|| model.track.stiffness.clone()),
            chol,
            mass_damping: BandPair::new(&model.track.mass, &model.track.damping),
            hv,
            constraints: Constraints::default(),
            predictor: Predictor::new(n, nv, &scheme),
            condensed: Condensed::new(yv, n),
            corrector: Corrector::new(n, nv),
        };
        integrator.find_constraints();
        Ok(integrator)
    }

    /// Lists the support's constraints on the simulated rail and sizes the
    /// condensed system for the wheels and them.
    fn find_constraints(&mut self) {
        self.constraints.find(&self.model.support, &self.layout);
        self.condensed
            .resize(self.model, self.constraints.len(), self.layout.dofs);
    }

    /// The support's unilateral constraints that closed (their force went
    /// from 0 to positive) and that opened, over the run so far.
    pub fn constraint_events(&self) -> (usize, usize) {
        self.constraints.events()
    }

    /// The simulated rail now (on a moving window, where the window is).
    pub fn layout(&self) -> &TrackLayout {
        &self.layout
    }

    /// Bays the moving window has advanced and times it was refactored
    /// because the track under it changed (0, 0 on a whole track).
    pub fn window_moves(&self) -> (usize, usize) {
        self.window
            .as_ref()
            .map_or((0, 0), |w| (w.bays, w.refactors))
    }

    /// The work vectors of the last step (the predictor's, the condensed
    /// system's: the forward-solved load vectors and the contact unknowns,
    /// and the corrector's), for diagnostics such as counting subnormal
    /// values.
    pub fn work_vectors(&self) -> Vec<&[f64]> {
        let mut out: Vec<&[f64]> = self.predictor.work_vectors().to_vec();
        out.extend(self.condensed.work_vectors());
        out.extend(self.corrector.work_vectors());
        out
    }

    /// Moves the window with the vehicle (nothing on a whole track): when the
    /// leading wheel at `front_x_m` has advanced a bay, the window drops the
    /// bays behind, appends bays ahead at rest, shifts `track` with it, and
    /// refactors only if the support under the window changed. Returns the
    /// number of bays moved.
    pub fn follow(&mut self, front_x_m: f64, track: &mut TrackState) -> Result<usize, SetupError> {
        let Some(window) = &mut self.window else {
            return Ok(0);
        };
        let Some(moved) = window.follow(self.model, &mut self.layout, front_x_m, track) else {
            return Ok(0);
        };
        if let Some(m) = moved.matrices {
            self.chol = effective_factor(&m, &self.scheme)?;
            self.mass_damping = BandPair::new(&m.mass, &m.damping);
            if self.stiffness.is_some() {
                self.stiffness = Some(m.stiffness);
            }
        }
        self.find_constraints();
        Ok(moved.bays)
    }

    /// Advances `track`, `vehicle` and `wheels` from `t` to `t + dt`; `front_x_m`
    /// is the leading-wheel position at `t + dt`.
    pub fn step(
        &mut self,
        track: &mut TrackState,
        vehicle: &mut VehicleMotion,
        wheels: &mut [WheelState],
        front_x_m: f64,
    ) -> Result<StepReport, StepFailure> {
        let (model, nm) = (self.model, self.scheme.newmark);
        let nw = model.vehicle.wheels.len();
        let nc = nw + self.constraints.len();
        let constraints = self.constraints.as_slice();
        // (1) predict
        let stiffness = self.stiffness.as_ref();
        let p = &mut self.predictor;
        p.track(
            &self.scheme,
            &self.mass_damping,
            stiffness,
            &self.chol,
            &self.layout,
            track,
            wheels,
            constraints,
        );
        p.vehicle(&self.scheme, &model.vehicle, &self.hv, vehicle, wheels);
        // (2) the condensed solve of the contact and constraint forces
        let sys = &mut self.condensed;
        let predicted = (p.y_star.as_slice(), &p.uv_star);
        sys.set_up(
            model,
            &self.layout,
            &self.chol,
            wheels,
            front_x_m,
            constraints,
            track,
            predicted,
        );
        let report = sys.solve(model, &nm, constraints, track)?;
        // (3) correct
        let c = &mut self.corrector;
        c.track(&self.chol, &nm, &p.y_star, sys, nc, track)?;
        Corrector::constraints(sys, nw, &mut self.constraints, track);
        c.vehicle(model, &nm, &self.hv, &p.uv_star, sys, vehicle)?;
        Corrector::wheels(model, sys, nc, vehicle, wheels)?;
        Ok(report)
    }
}
