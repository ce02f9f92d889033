//! One Newmark step of the coupled vehicle-track system (eq. 20), exact and O(n):
//!
//! The track's effective matrix `K^ = K + a0 M + a1 C` is constant, factored
//! once as `L L^T`. Each step (1) forward-solves the predictor `y* = L^-1 R`;
//! (2) forward-solves each wheel's Hermite load vector `y_j = L^-1 N_j` locally
//! (it decays within metres); then the rail under wheel `i` is
//! `w_i = y_i . y* + sum_j (y_i . y_j) F_j`, since `N_i^T K^-1 N_j = y_i . y_j`;
//! (3) solves the few nonlinear Hertz equations for the wheel forces by Newton,
//! using the constant vehicle flexibility `E^T K^_v^-1 E`; (4) superposes and
//! back-solves once: `u_t = L^-T (y* + sum_j y_j F_j)`. No allocation per step.
//!
//! A sleeper hanging over a void is one more such constraint: its ballast is
//! out of `K^`, its load vector is `-e_s` (the ballast pushes the sleeper
//! up), and its force follows the unilateral [`VoidLaw`] within the step, so
//! the wheels and the voids near them are solved together, exactly, by a
//! semismooth Newton (the void's law as a complementarity, see
//! [`crate::model::support::StepVoidLaw`]).

use nalgebra::{DMatrix, DVector};

use super::generalized_alpha::AlphaScheme;
use super::newmark::Newmark;
use crate::linalg::banded::{BandPair, BandedCholesky, NotPositiveDefinite, flush_tiny};
use crate::linalg::dense::solve_in_place;
use crate::model::Model;
use crate::model::layout::TrackLayout;
use crate::model::support::{VoidLaw, void_closed};
use crate::model::window::WindowSpec;
use crate::state::{TrackState, VehicleMotion, WheelState};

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

/// Why a step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// Newton on the contact forces did not converge.
    Newton {
        /// Iterations used.
        iterations: usize,
        /// Remaining force residual.
        residual_n: f64,
    },
    /// A value became NaN or infinite.
    NonFinite(&'static str),
    /// A wheel penetrated the rail beyond the limit.
    Penetration {
        /// Wheel name.
        wheel: String,
        /// Penetration reached.
        penetration_m: f64,
    },
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Newton {
                iterations,
                residual_n,
            } => write!(
                f,
                "the contact Newton iteration did not converge in {iterations} iterations (residual {residual_n:.3e} N)"
            ),
            Self::NonFinite(what) => write!(f, "{what} became NaN or infinite"),
            Self::Penetration {
                wheel,
                penetration_m,
            } => write!(
                f,
                "runaway penetration: {wheel} penetrates the rail by {:.3} mm (limit solver.max_penetration_mm)",
                penetration_m * 1e3
            ),
        }
    }
}

/// A forward-solved wheel load vector `L^-1 N_j`, nonzero on `start..end`.
struct LocalVector {
    start: usize,
    end: usize,
    values: Vec<f64>,
}

impl LocalVector {
    fn dot_full(&self, full: &[f64]) -> f64 {
        self.values[self.start..self.end]
            .iter()
            .zip(&full[self.start..self.end])
            .map(|(a, b)| a * b)
            .sum()
    }

    fn dot(&self, other: &LocalVector) -> f64 {
        let (s, e) = (self.start.max(other.start), self.end.min(other.end));
        if s >= e {
            return 0.0;
        }
        self.values[s..e]
            .iter()
            .zip(&other.values[s..e])
            .map(|(a, b)| a * b)
            .sum()
    }
}

/// Relative size below which a forward-solved load vector is cut off (its tail
/// is then below double-precision round-off of the retained part).
const LOCAL_CUTOFF: f64 = 1e-17;

/// The moving window as the integrator keeps it (see [`crate::model::window`]).
struct MovingWindow {
    spec: WindowSpec,
    /// DOFs per bay: how far the state vectors shift per bay.
    bay_dofs: usize,
    /// The track under the window, to tell when it changes.
    signature: Vec<f64>,
    /// The same after a shift (kept so a shift allocates nothing).
    shifted: Vec<f64>,
    /// Times the window was refactored because the track under it changed.
    refactors: usize,
    /// Bays the window has advanced.
    bays: usize,
}

/// A sleeper of the simulated rail that hangs over a void: a constraint
/// solved with the wheel contacts.
#[derive(Clone, Copy, Debug)]
struct VoidConstraint {
    /// Index into the layout's sleepers.
    sleeper: usize,
    /// The sleeper's DOF.
    dof: usize,
    law: VoidLaw,
}

/// The integrator with its factorizations and work buffers.
pub struct Integrator<'m> {
    model: &'m Model,
    /// The simulated rail now: the whole track, or the window where it is.
    layout: TrackLayout,
    window: Option<MovingWindow>,
    nm: Newmark,
    /// The integration scheme (Newmark, generalized-alpha, HHT).
    scheme: AlphaScheme,
    /// The track's `K` (generalized-alpha only: its `K u_n` term; else empty).
    stiffness: Option<crate::linalg::banded::SymBanded>,
    /// `K u_n` (generalized-alpha only).
    k_u: Vec<f64>,
    chol: BandedCholesky,
    /// `M` and `C` of the track by full rows, for the predictor.
    mass_damping: BandPair,
    /// `K^_v^-1` of the vehicle.
    hv: DMatrix<f64>,
    /// Vehicle flexibility at the wheels `e_i^T K^_v^-1 e_j` (0 for moving
    /// forces), padded with zeros for the voids.
    yv: DMatrix<f64>,
    /// The wheels' block of `yv`.
    yv_wheels: DMatrix<f64>,
    /// Sleepers over voids on the simulated rail now (constraints after the wheels).
    voids: Vec<VoidConstraint>,
    /// Voids that closed (force from 0 to positive) and opened, so far.
    void_events: (usize, usize),
    // work buffers
    p: Vec<f64>,
    rhs: Vec<f64>,
    u_new: Vec<f64>,
    local: Vec<LocalVector>,
    g: DMatrix<f64>,
    pv: DVector<f64>,
    qv: DVector<f64>,
    rhs_v: DVector<f64>,
    uv_star: DVector<f64>,
    uv_new: DVector<f64>,
    w_star: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    f: Vec<f64>,
    jac: Vec<f64>,
    step_f: Vec<f64>,
    active: Vec<usize>,
}

/// The factor of the effective matrix `K + c_m M + a1 C` of `track`
/// (Newmark: `c_m = a0`).
fn effective_factor(
    track: &crate::model::track::TrackMatrices,
    scheme: &AlphaScheme,
) -> Result<BandedCholesky, SetupError> {
    let mut keff = track.stiffness.clone();
    keff.add_scaled(scheme.mass_coefficient(), &track.mass);
    keff.add_scaled(scheme.newmark.a1, &track.damping);
    BandedCholesky::factor(&keff).map_err(SetupError::Track)
}

/// Result of one step.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepReport {
    /// Newton iterations.
    pub iterations: usize,
    /// Final force residual `max |F - h(d)|`.
    pub residual_n: f64,
}

impl<'m> Integrator<'m> {
    /// Factors the effective matrices of `model`.
    pub fn new(model: &'m Model) -> Result<Self, SetupError> {
        let scheme = AlphaScheme::from_solver(&model.scenario.solver, model.dt_s)
            .map_err(|e| SetupError::Scheme(e.to_string()))?;
        let nm = scheme.newmark;
        let chol = effective_factor(&model.track, &scheme)?;
        let window = model.window.as_ref().map(|spec| {
            let mut signature = Vec::new();
            WindowSpec::support_signature(
                &model.layout,
                &model.support,
                &model.rail,
                &mut signature,
            );
            MovingWindow {
                spec: spec.clone(),
                bay_dofs: spec.bay_dofs(&model.layout),
                shifted: Vec::with_capacity(signature.len()),
                signature,
                refactors: 0,
                bays: 0,
            }
        });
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
            nm,
            scheme,
            stiffness: (!scheme.is_newmark()).then(|| model.track.stiffness.clone()),
            k_u: if scheme.is_newmark() {
                Vec::new()
            } else {
                vec![0.0; n]
            },
            chol,
            mass_damping: BandPair::new(&model.track.mass, &model.track.damping),
            hv,
            yv: yv.clone(),
            yv_wheels: yv,
            voids: Vec::new(),
            void_events: (0, 0),
            p: vec![0.0; n],
            rhs: vec![0.0; n],
            u_new: vec![0.0; n],
            local: (0..nw)
                .map(|_| LocalVector {
                    start: 0,
                    end: 0,
                    values: vec![0.0; n],
                })
                .collect(),
            g: DMatrix::zeros(nw, nw),
            pv: DVector::zeros(nv),
            qv: DVector::zeros(nv),
            rhs_v: DVector::zeros(nv),
            uv_star: DVector::zeros(nv),
            uv_new: DVector::zeros(nv),
            w_star: vec![0.0; nw],
            c: vec![0.0; nw],
            d: vec![0.0; nw],
            f: vec![0.0; nw],
            jac: Vec::new(),
            step_f: Vec::new(),
            active: Vec::new(),
        };
        integrator.find_voids();
        Ok(integrator)
    }

    /// Lists the voids of the simulated rail and sizes the constraint
    /// buffers for the wheels and them (allocates only when their number
    /// exceeds any before).
    fn find_voids(&mut self) {
        let model = self.model;
        let layout = &self.layout;
        self.voids.clear();
        self.voids.extend(
            model
                .support
                .voids(layout)
                .map(|(sleeper, law)| VoidConstraint {
                    sleeper,
                    dof: layout.sleepers[sleeper].dof,
                    law,
                }),
        );
        let nw = model.vehicle.wheels.len();
        let nc = nw + self.voids.len();
        let n = layout.dofs;
        while self.local.len() < nc {
            self.local.push(LocalVector {
                start: 0,
                end: 0,
                values: vec![0.0; n],
            });
        }
        // the buffers keep their size when voids leave (only the first `nc`
        // constraints are used), so a window allocates only when it holds more
        // voids than ever before
        if self.g.nrows() < nc {
            self.g = DMatrix::zeros(nc, nc);
            self.yv = DMatrix::zeros(nc, nc);
            self.yv
                .view_mut((0, 0), (nw, nw))
                .copy_from(&self.yv_wheels);
        }
        for v in [&mut self.w_star, &mut self.c, &mut self.d, &mut self.f] {
            v.resize(nc, 0.0);
        }
        self.active.clear();
        self.active
            .extend((0..nw).filter(|&i| model.vehicle.wheels[i].dof.is_some()));
        self.active.extend(nw..nc);
        let na = self.active.len();
        self.jac.resize(na * na, 0.0);
        self.step_f.resize(na, 0.0);
    }

    /// Voids that closed (their ballast force went from 0 to positive) and
    /// that opened, over the run so far.
    pub fn void_events(&self) -> (usize, usize) {
        self.void_events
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

    /// The work vectors of the last step (predictor, right-hand side, new
    /// displacements, the wheels' forward-solved load vectors, the vehicle's
    /// predictor and the contact unknowns), for diagnostics such as counting
    /// subnormal values.
    pub fn work_vectors(&self) -> Vec<&[f64]> {
        let mut out: Vec<&[f64]> = vec![&self.p, &self.rhs, &self.u_new];
        out.extend(self.local.iter().map(|lv| lv.values.as_slice()));
        out.extend([
            self.g.as_slice(),
            self.pv.as_slice(),
            self.qv.as_slice(),
            self.rhs_v.as_slice(),
            self.uv_star.as_slice(),
            self.uv_new.as_slice(),
            self.w_star.as_slice(),
            &self.c,
            &self.d,
            &self.f,
            &self.jac,
            &self.step_f,
        ]);
        out
    }

    /// Moves the window with the vehicle (nothing on a whole track): when the
    /// leading wheel at `front_x_m` has advanced a bay, the window drops the
    /// bays behind, appends bays ahead at rest, shifts `track` with it, and
    /// refactors only if the support under the window changed. Returns the
    /// number of bays moved.
    pub fn follow(&mut self, front_x_m: f64, track: &mut TrackState) -> Result<usize, SetupError> {
        let Some(w) = &mut self.window else {
            return Ok(0);
        };
        let l = self.layout.element_length_m;
        let first = w.spec.first_node_for(front_x_m, l);
        if first <= self.layout.first_node {
            return Ok(0);
        }
        let bays = (first - self.layout.first_node) / w.spec.bay_elements;
        let shift = bays * w.bay_dofs;
        // one sleeper per bay on a line with sleepers
        let sleeper_shift = if self.layout.sleepers.is_empty() {
            0
        } else {
            bays
        };
        for (x, shift) in [
            (&mut track.u, shift),
            (&mut track.v, shift),
            (&mut track.a, shift),
            (&mut track.void_force_n, sleeper_shift),
        ] {
            let n = x.len();
            if shift < n {
                x.copy_within(shift.., 0);
                x[n - shift..].fill(0.0);
            } else {
                x.fill(0.0);
            }
        }
        self.layout.advance(bays * w.spec.bay_elements);
        w.bays += bays;
        WindowSpec::support_signature(
            &self.layout,
            &self.model.support,
            &self.model.rail,
            &mut w.shifted,
        );
        if w.shifted != w.signature {
            let m = w
                .spec
                .assemble(&self.layout, &self.model.rail, &self.model.support);
            self.chol = effective_factor(&m, &self.scheme)?;
            self.mass_damping = BandPair::new(&m.mass, &m.damping);
            if self.stiffness.is_some() {
                self.stiffness = Some(m.stiffness);
            }
            std::mem::swap(&mut w.signature, &mut w.shifted);
            w.refactors += 1;
        }
        self.find_voids();
        Ok(bays)
    }

    /// Forward-solves the load vector of wheel `j` at `x` locally.
    fn local_forward(&mut self, j: usize, x: f64) {
        let (dofs, vals) = self.layout.interpolation(x);
        self.local_forward_of(j, &dofs, &vals);
    }

    /// Forward-solves constraint `j`'s load vector (weights `vals` at `dofs`) locally.
    fn local_forward_of(&mut self, j: usize, dofs: &[Option<usize>], vals: &[f64]) {
        let lv = &mut self.local[j];
        let mut start = usize::MAX;
        let mut last = 0;
        for d in dofs.iter().flatten() {
            start = start.min(*d);
            last = last.max(*d);
        }
        if start == usize::MAX {
            lv.start = 0;
            lv.end = 0;
            return;
        }
        for v in &mut lv.values[start..=last] {
            *v = 0.0;
        }
        for (d, w) in dofs.iter().zip(vals) {
            if let Some(i) = d {
                lv.values[*i] += w;
            }
        }
        let hb = self.model.track.mass.half_bandwidth();
        let end = self
            .chol
            .forward_local(&mut lv.values, start, last, LOCAL_CUTOFF, hb + 1);
        lv.start = start;
        lv.end = end;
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
        let nm = self.nm;
        let [b0, b2, b3, b4] = self.scheme.predictor();
        let model = self.model;
        let n = self.layout.dofs;
        // (1) track predictor: R = M (b0 u + b2 v + b3 a) + C (a1 u + b4 v + a5 a)
        // (Newmark: b = a0, a2, a3, a4)
        for ((((p, q), u), v), a) in self
            .p
            .iter_mut()
            .zip(self.u_new.iter_mut())
            .zip(&track.u)
            .zip(&track.v)
            .zip(&track.a)
        {
            *p = b0 * u + b2 * v + b3 * a;
            *q = nm.a1 * u + b4 * v + nm.a5 * a;
        }
        self.mass_damping.mul2(&self.p, &self.u_new, &mut self.rhs);
        let veh = &model.vehicle;
        if let Some(k) = &self.stiffness {
            // generalized-alpha: - w K u_n + w (the last step's loads), w = af / (1 - af)
            let w = self.scheme.previous_weight();
            k.mul_vec(&track.u, &mut self.k_u);
            for (r, ku) in self.rhs.iter_mut().zip(&self.k_u) {
                *r -= w * ku;
            }
            for state in wheels.iter() {
                let (dofs, vals) = self.layout.interpolation(state.x_m);
                for (d, nv) in dofs.iter().zip(vals) {
                    if let Some(i) = d {
                        self.rhs[*i] += w * nv * state.force_n;
                    }
                }
            }
            for vc in &self.voids {
                self.rhs[vc.dof] -= w * track.void_force_n[vc.sleeper];
            }
        }
        self.chol.forward(&mut self.rhs); // rhs = y*
        // (2) wheels' local load vectors and the rail flexibility between wheels
        let nw = veh.wheels.len();
        for (j, (state, wheel)) in wheels.iter_mut().zip(&veh.wheels).enumerate() {
            let x = front_x_m - wheel.offset_m;
            state.x_m = x;
            state.irregularity_m = model.wheel_excitation_m(j, x);
            self.local_forward(j, x);
        }
        // the voids: a unit upward load on the sleeper
        for k in 0..self.voids.len() {
            let dof = self.voids[k].dof;
            self.local_forward_of(nw + k, &[Some(dof)], &[-1.0]);
        }
        let nc = nw + self.voids.len();
        for i in 0..nc {
            for j in 0..=i {
                let gij = self.local[i].dot(&self.local[j]);
                self.g[(i, j)] = gij;
                self.g[(j, i)] = gij;
            }
        }
        // vehicle predictor u_v* = K^_v^-1 (g + M_v p_v + C_v q_v)
        let nv = veh.dof_names.len();
        if nv > 0 {
            self.pv.copy_from(&vehicle.u);
            self.pv *= b0;
            self.pv.axpy(b2, &vehicle.v, 1.0);
            self.pv.axpy(b3, &vehicle.a, 1.0);
            self.qv.copy_from(&vehicle.u);
            self.qv *= nm.a1;
            self.qv.axpy(b4, &vehicle.v, 1.0);
            self.qv.axpy(nm.a5, &vehicle.a, 1.0);
            self.rhs_v.copy_from(&veh.gravity_n);
            if !self.scheme.is_newmark() {
                // generalized-alpha: g / (1 - af) - w (K_v u_n + E F_n)
                let w = self.scheme.previous_weight();
                self.rhs_v *= 1.0 / (1.0 - self.scheme.alpha_f);
                self.rhs_v.gemv(-w, &veh.stiffness, &vehicle.u, 1.0);
                for (state, wheel) in wheels.iter().zip(&veh.wheels) {
                    if let Some(d) = wheel.dof {
                        self.rhs_v[d] -= w * state.force_n;
                    }
                }
            }
            self.rhs_v.gemv(1.0, &veh.mass, &self.pv, 1.0);
            self.rhs_v.gemv(1.0, &veh.damping, &self.qv, 1.0);
            self.uv_star.gemv(1.0, &self.hv, &self.rhs_v, 0.0);
        }
        // (3) contact: d_i = c_i - sum_j A_ij F_j, A = Y_v + G, F_i = h_i(d_i)
        for (i, (state, wheel)) in wheels.iter().zip(&veh.wheels).enumerate() {
            self.w_star[i] = self.local[i].dot_full(&self.rhs);
            let z_star = wheel.dof.map_or(0.0, |d| self.uv_star[d]);
            self.c[i] = z_star - self.w_star[i] - state.irregularity_m;
            self.f[i] = if wheel.dof.is_some() {
                state.force_n
            } else {
                wheel.static_load_n
            };
        }
        for (k, vc) in self.voids.iter().enumerate() {
            let i = nw + k;
            self.w_star[i] = self.local[i].dot_full(&self.rhs);
            // d = w_s - gap and the sleeper's rail-seat DOF w_s = -(y_v . u)
            self.c[i] = -self.w_star[i] - vc.law.gap_m;
            self.f[i] = track.void_force_n[vc.sleeper];
        }
        let report = self.solve_contact(track)?;
        // (4) superpose and back-solve
        self.u_new.copy_from_slice(&self.rhs);
        for (j, lv) in self.local.iter().enumerate().take(nc) {
            let fj = self.f[j];
            for (a, b) in self.u_new[lv.start..lv.end]
                .iter_mut()
                .zip(&lv.values[lv.start..lv.end])
            {
                *a += fj * b;
            }
        }
        self.chol.backward(&mut self.u_new);
        // a NaN anywhere reaches every entry through the forward and backward
        // solves, so the two ends tell whether the whole vector is finite
        if !(self.u_new[0].is_finite() && self.u_new[n - 1].is_finite()) {
            return Err(StepFailure::NonFinite("the rail displacement"));
        }
        for (((u, v), a), &un) in track
            .u
            .iter_mut()
            .zip(track.v.iter_mut())
            .zip(track.a.iter_mut())
            .zip(&self.u_new)
        {
            // flushed like the solves, so the far field stays exactly zero
            let an = flush_tiny(nm.a0 * (un - *u) - nm.a2 * *v - nm.a3 * *a);
            *v = flush_tiny(*v + (nm.a6 * *a + nm.a7 * an));
            *a = an;
            *u = un;
        }
        if !(track.a[0].is_finite() && track.a[n - 1].is_finite()) {
            return Err(StepFailure::NonFinite("the track acceleration"));
        }
        for (k, vc) in self.voids.iter().enumerate() {
            let (was, now) = (track.void_force_n[vc.sleeper], self.f[nw + k]);
            match (void_closed(was), void_closed(now)) {
                (false, true) => self.void_events.0 += 1,
                (true, false) => self.void_events.1 += 1,
                _ => {}
            }
            track.void_force_n[vc.sleeper] = now;
        }
        if nv > 0 {
            self.uv_new.copy_from(&self.uv_star);
            for (j, w) in veh.wheels.iter().enumerate() {
                if let Some(d) = w.dof {
                    self.uv_new.axpy(-self.f[j], &self.hv.column(d), 1.0);
                }
            }
            for i in 0..nv {
                let un = self.uv_new[i];
                let an = nm.a0 * (un - vehicle.u[i]) - nm.a2 * vehicle.v[i] - nm.a3 * vehicle.a[i];
                vehicle.v[i] += nm.a6 * vehicle.a[i] + nm.a7 * an;
                vehicle.a[i] = an;
                vehicle.u[i] = un;
            }
            if !vehicle.a.iter().all(|x| x.is_finite()) {
                return Err(StepFailure::NonFinite("the vehicle acceleration"));
            }
        }
        let max_pen = model.solver.max_penetration_m;
        for (i, (w, wheel)) in wheels.iter_mut().zip(&veh.wheels).enumerate() {
            w.force_n = self.f[i];
            w.rail_w_m = self.w_star[i] + (0..nc).map(|j| self.g[(i, j)] * self.f[j]).sum::<f64>();
            match wheel.dof {
                Some(d) => {
                    w.wheel_z_m = vehicle.u[d];
                    w.penetration_m = self.d[i];
                    w.in_contact = self.d[i] > 0.0;
                    if self.d[i] > max_pen {
                        return Err(StepFailure::Penetration {
                            wheel: wheel.name.clone(),
                            penetration_m: self.d[i],
                        });
                    }
                }
                None => {
                    w.wheel_z_m = w.rail_w_m + w.irregularity_m;
                    w.penetration_m = 0.0;
                    w.in_contact = true;
                }
            }
        }
        Ok(report)
    }

    /// Newton on the contact forces of the wheels with DOFs (moving forces are
    /// fixed) and the voids' ballast forces: `phi_i(F) = 0` with
    /// `phi = F - h(d)` for a wheel and the complementarity form of the void
    /// law for a void, `d = c - (Y_v + G) F`; on `track`'s state before the step.
    fn solve_contact(&mut self, track: &TrackState) -> Result<StepReport, StepFailure> {
        let model = self.model;
        let nw = model.vehicle.wheels.len();
        let nc = self.f.len();
        let na = self.active.len();
        if na == 0 {
            return Ok(StepReport::default());
        }
        let s = &model.solver;
        let nm = self.nm;
        let tol = s.contact_tolerance_n;
        let mut residual = f64::INFINITY;
        for iteration in 1..=s.max_newton_iterations {
            // closures or penetrations and residuals at the current forces
            for &i in &self.active {
                let mut d = self.c[i];
                for j in 0..nc {
                    d -= (self.yv[(i, j)] + self.g[(i, j)]) * self.f[j];
                }
                self.d[i] = d;
            }
            residual = 0.0;
            for (a, &i) in self.active.iter().enumerate() {
                // phi_i and its derivatives by F_i and by d_i
                let (phi, dphi_df, dphi_dd) = if i < nw {
                    let (h, slope) = model.contact[i].force_and_slope(self.d[i]);
                    (self.f[i] - h, 1.0, -slope)
                } else {
                    let vc = &self.voids[i - nw];
                    // the sleeper's new velocity is v0 + a1 w_s (Newmark)
                    let v0 = -(nm.a1 * track.u[vc.dof]
                        + nm.a4 * track.v[vc.dof]
                        + nm.a5 * track.a[vc.dof]);
                    vc.law.in_step(nm.a1, v0).residual(self.f[i], self.d[i])
                };
                residual = f64::max(residual, phi.abs());
                self.step_f[a] = -phi;
                for (b, &k) in self.active.iter().enumerate() {
                    let own = if a == b { dphi_df } else { 0.0 };
                    self.jac[a * na + b] = own - dphi_dd * (self.yv[(i, k)] + self.g[(i, k)]);
                }
            }
            if !residual.is_finite() {
                return Err(StepFailure::NonFinite("a contact force"));
            }
            if residual <= tol {
                return Ok(StepReport {
                    iterations: iteration - 1,
                    residual_n: residual,
                });
            }
            if !solve_in_place(&mut self.jac, &mut self.step_f, na) {
                return Err(StepFailure::Newton {
                    iterations: iteration,
                    residual_n: residual,
                });
            }
            for (a, &i) in self.active.iter().enumerate() {
                self.f[i] += self.step_f[a];
            }
        }
        Err(StepFailure::Newton {
            iterations: s.max_newton_iterations,
            residual_n: residual,
        })
    }
}
