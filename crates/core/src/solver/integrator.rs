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
use super::correct::{Corrector, add_forces};
use super::generalized_alpha::AlphaScheme;
use super::predict::{Predictor, PredictorCoefficients, pq_rows_lane};
use super::vehicle_matrices::VehicleMatrices;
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
    /// The vehicle's `M_v`, `C_v`, `K_v` and `K^_v^-1` by their spans.
    vehicle_matrices: VehicleMatrices,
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
            vehicle_matrices: VehicleMatrices::new(veh, &hv, !scheme.is_newmark()),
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
        // (1) predict
        self.predictor.track(
            &self.scheme,
            &self.mass_damping,
            self.stiffness.as_ref(),
            &self.chol,
            &self.layout,
            track,
            wheels,
            self.constraints.as_slice(),
        );
        // (2) the condensed solve of the contact and constraint forces
        let report = self.solve_forces::<1>(track, vehicle, wheels, front_x_m, None, None)?;
        // (3) correct
        let nc = self.forces();
        let (nm, sys) = (self.scheme.newmark, &self.condensed);
        self.corrector
            .track(&self.chol, &nm, &self.predictor.y_star, sys, nc, track)?;
        self.finish_step(track, vehicle, wheels)?;
        Ok(report)
    }

    /// The wheels' and the constraints' forces of a step.
    fn forces(&self) -> usize {
        self.model.vehicle.wheels.len() + self.constraints.len()
    }

    /// Stage 2 with the vehicle's part of stage 1: the vehicle's prediction
    /// and the condensed solve of the forces, on the track's `y*` already
    /// predicted: its own, or a batch lane's, `Some((y, lane))` with `y`
    /// interleaved by lane. `shared` is a batch lane whose forces were set
    /// up this step through the same factor ([`Self::same_factor`]): the
    /// wheels at the same places take its load vectors.
    pub(super) fn solve_forces<const L: usize>(
        &mut self,
        track: &TrackState,
        vehicle: &VehicleMotion,
        wheels: &mut [WheelState],
        front_x_m: f64,
        lane_y_star: Option<(&[[f64; L]], usize)>,
        shared: Option<&Integrator<'_>>,
    ) -> Result<StepReport, StepFailure> {
        let model = self.model;
        let constraints = self.constraints.as_slice();
        let p = &mut self.predictor;
        p.vehicle(
            &self.scheme,
            &model.vehicle,
            &self.vehicle_matrices,
            vehicle,
            wheels,
        );
        let sys = &mut self.condensed;
        let predicted = match lane_y_star {
            Some((y, lane)) => (y, lane, &p.uv_star),
            None => (p.y_star.as_chunks::<L>().0, 0, &p.uv_star),
        };
        sys.set_up(
            model,
            &self.layout,
            &self.chol,
            wheels,
            front_x_m,
            constraints,
            track,
            predicted,
            shared.map(|other| &other.condensed),
        );
        sys.solve(model, &self.scheme.newmark, constraints, track)
    }

    /// Stage 3 after the track's new state is known: the constraints'
    /// forces, the vehicle and the wheels.
    fn finish_step(
        &mut self,
        track: &mut TrackState,
        vehicle: &mut VehicleMotion,
        wheels: &mut [WheelState],
    ) -> Result<(), StepFailure> {
        let (model, nm) = (self.model, self.scheme.newmark);
        let nw = model.vehicle.wheels.len();
        let nc = self.forces();
        let sys = &self.condensed;
        Corrector::constraints(sys, nw, &mut self.constraints, track);
        let c = &mut self.corrector;
        let hv = &self.vehicle_matrices.flexibility;
        c.vehicle(model, &nm, hv, &self.predictor.uv_star, sys, vehicle)?;
        Corrector::wheels(model, sys, nc, vehicle, wheels)?;
        Ok(())
    }

    /// Whether `other`'s track factor is this one's to the bit (a load
    /// solved through either gives the same vector).
    pub(super) fn same_factor(&self, other: &Integrator<'_>) -> bool {
        self.chol.same_bits(&other.chol)
    }

    /// Whether `other`'s track `M` and `C` are this one's to the bit.
    pub(super) fn same_mass_damping(&self, other: &Integrator<'_>) -> bool {
        self.mass_damping.same_bits(&other.mass_damping)
    }

    /// The track's factor and its `M` and `C` by rows, as a batch copies
    /// them into its lanes.
    pub(super) fn track_matrices(&self) -> (&BandedCholesky, &BandPair) {
        (&self.chol, &self.mass_damping)
    }

    /// A batch lane's stage 1 before the product with `M` and `C`: the
    /// predictor's `p` and `q` of `track` into lane `lane` of the
    /// interleaved `p` and `q` (entry `i` at `i * stride + lane`).
    pub(super) fn lane_pq<const L: usize>(
        &self,
        track: &TrackState,
        p: &mut [[f64; L]],
        q: &mut [[f64; L]],
        lane: usize,
    ) {
        let coefficients = PredictorCoefficients::of(&self.scheme);
        pq_rows_lane(&coefficients, &track.u, &track.v, &track.a, p, q, lane);
    }

    /// A batch lane's stage 1 between the product and the forward solve:
    /// generalized-alpha's terms of the last step (none for Newmark).
    pub(super) fn lane_previous_step(
        &mut self,
        track: &TrackState,
        wheels: &[WheelState],
        y: &mut [f64],
        stride: usize,
        lane: usize,
    ) {
        if let Some(k) = &self.stiffness {
            self.predictor.add_previous_step(
                &self.scheme,
                k,
                &self.layout,
                track,
                wheels,
                self.constraints.as_slice(),
                y,
                stride,
                lane,
            );
        }
    }

    /// A batch lane's right-hand side of the backward solve: adds its
    /// forces' loads to lane `lane` of `rhs`, which holds its `y*`.
    pub(super) fn lane_add_forces(&self, rhs: &mut [f64], stride: usize, lane: usize) {
        add_forces(&self.condensed, self.forces(), rhs, stride, lane);
    }

    /// A batch lane after the backward solve: the rest of stage 3 from its
    /// new displacements, lane `lane` of `u`.
    pub(super) fn lane_finish<const L: usize>(
        &mut self,
        u: &[[f64; L]],
        lane: usize,
        track: &mut TrackState,
        vehicle: &mut VehicleMotion,
        wheels: &mut [WheelState],
    ) -> Result<(), StepFailure> {
        Corrector::update_lane(&self.scheme.newmark, u, lane, track)?;
        self.finish_step(track, vehicle, wheels)
    }
}
