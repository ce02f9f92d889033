//! Stage 1 of a step, the predictor: the part of the new state that the
//! last step fixes. The track's `y* = L^-1 R` with
//! `R = M (b0 u + b2 v + b3 a) + C (a1 u + b4 v + a5 a)` (Newmark:
//! `b = a0, a2, a3, a4`) and the vehicle's `u_v* = K^_v^-1 (g + M_v p_v +
//! C_v q_v)`: the new displacements if no contact or constraint force
//! acted. Generalized-alpha adds the last step's stiffness and forces,
//! weighted `af / (1 - af)`.

use multiversion::multiversion;
use nalgebra::DVector;

use super::generalized_alpha::AlphaScheme;
use super::vehicle_matrices::VehicleMatrices;
use crate::linalg::banded::{BandPair, BandedCholesky, SymBanded};
use crate::model::layout::TrackLayout;
use crate::model::support::UnilateralConstraint;
use crate::model::vehicle::VehicleModel;
use crate::state::{TrackState, VehicleMotion, WheelState};

/// The predictor's results and work buffers.
pub(super) struct Predictor {
    /// `M`'s vector `b0 u + b2 v + b3 a`.
    p: Vec<f64>,
    /// `C`'s vector `a1 u + b4 v + a5 a`.
    q: Vec<f64>,
    /// The track's right-hand side, forward-solved: `y* = L^-1 R`.
    pub(super) y_star: Vec<f64>,
    /// `K u_n` (generalized-alpha only; else empty).
    k_u: Vec<f64>,
    pv: DVector<f64>,
    qv: DVector<f64>,
    rhs_v: DVector<f64>,
    /// The vehicle's predicted displacements `u_v*`.
    pub(super) uv_star: DVector<f64>,
}

impl Predictor {
    /// Buffers for `n` track DOFs and `nv` vehicle DOFs (`K u_n` kept when
    /// `scheme` is not plain Newmark).
    pub(super) fn new(n: usize, nv: usize, scheme: &AlphaScheme) -> Self {
        Self {
            p: vec![0.0; n],
            q: vec![0.0; n],
            y_star: vec![0.0; n],
            k_u: if scheme.is_newmark() {
                Vec::new()
            } else {
                vec![0.0; n]
            },
            pv: DVector::zeros(nv),
            qv: DVector::zeros(nv),
            rhs_v: DVector::zeros(nv),
            uv_star: DVector::zeros(nv),
        }
    }

    /// The work vectors, for diagnostics.
    pub(super) fn work_vectors(&self) -> [&[f64]; 7] {
        [
            &self.p,
            &self.q,
            &self.y_star,
            self.pv.as_slice(),
            self.qv.as_slice(),
            self.rhs_v.as_slice(),
            self.uv_star.as_slice(),
        ]
    }

    /// The track's `y*` from `track` at `t`, the wheels at `t` and the
    /// constraints' forces at `t` (the last two for generalized-alpha,
    /// whose `stiffness` is `Some`).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn track(
        &mut self,
        scheme: &AlphaScheme,
        mass_damping: &BandPair,
        stiffness: Option<&SymBanded>,
        chol: &BandedCholesky,
        layout: &TrackLayout,
        track: &TrackState,
        wheels: &[WheelState],
        constraints: &[UnilateralConstraint],
    ) {
        let coefficients = PredictorCoefficients::of(scheme);
        for ((((p, q), u), v), a) in self
            .p
            .iter_mut()
            .zip(self.q.iter_mut())
            .zip(&track.u)
            .zip(&track.v)
            .zip(&track.a)
        {
            (*p, *q) = coefficients.pq(*u, *v, *a);
        }
        mass_damping.mul2(&self.p, &self.q, &mut self.y_star);
        if let Some(k) = stiffness {
            let mut y = std::mem::take(&mut self.y_star);
            self.add_previous_step(scheme, k, layout, track, wheels, constraints, &mut y, 1, 0);
            self.y_star = y;
        }
        chol.forward(&mut self.y_star);
    }

    /// Generalized-alpha's terms of the last step in the right-hand side
    /// `y` (entry `i` at `y[i * stride + lane]`): `- w K u_n + w F_n`,
    /// `w = af / (1 - af)`, with the wheels' and the constraints' forces.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add_previous_step(
        &mut self,
        scheme: &AlphaScheme,
        stiffness: &SymBanded,
        layout: &TrackLayout,
        track: &TrackState,
        wheels: &[WheelState],
        constraints: &[UnilateralConstraint],
        y: &mut [f64],
        stride: usize,
        lane: usize,
    ) {
        let w = scheme.previous_weight();
        stiffness.mul_vec(&track.u, &mut self.k_u);
        for (i, ku) in self.k_u.iter().enumerate() {
            y[i * stride + lane] -= w * ku;
        }
        for state in wheels {
            let (dofs, vals) = layout.interpolation(state.x_m);
            for (d, nv) in dofs.iter().zip(vals) {
                if let Some(i) = d {
                    y[*i * stride + lane] += w * nv * state.force_n;
                }
            }
        }
        for c in constraints {
            y[c.dof * stride + lane] -= w * track.constraint_force_n[c.slot];
        }
    }

    /// The vehicle's `u_v*` from `vehicle` and the wheels' forces at `t`
    /// (`matrices` are `veh`'s).
    pub(super) fn vehicle(
        &mut self,
        scheme: &AlphaScheme,
        veh: &VehicleModel,
        matrices: &VehicleMatrices,
        vehicle: &VehicleMotion,
        wheels: &[WheelState],
    ) {
        if veh.dof_names.is_empty() {
            return;
        }
        let nm = scheme.newmark;
        let [b0, b2, b3, b4] = scheme.predictor();
        self.pv.copy_from(&vehicle.u);
        self.pv *= b0;
        self.pv.axpy(b2, &vehicle.v, 1.0);
        self.pv.axpy(b3, &vehicle.a, 1.0);
        self.qv.copy_from(&vehicle.u);
        self.qv *= nm.a1;
        self.qv.axpy(b4, &vehicle.v, 1.0);
        self.qv.axpy(nm.a5, &vehicle.a, 1.0);
        self.rhs_v.copy_from(&veh.gravity_n);
        if !scheme.is_newmark() {
            // generalized-alpha: g / (1 - af) - w (K_v u_n + E F_n)
            let w = scheme.previous_weight();
            self.rhs_v *= 1.0 / (1.0 - scheme.alpha_f);
            let stiffness = matrices.stiffness.as_ref();
            let stiffness = stiffness.expect("K_v kept for generalized-alpha");
            stiffness.gemv(&mut self.rhs_v, -w, &vehicle.u, 1.0);
            for (state, wheel) in wheels.iter().zip(&veh.wheels) {
                if let Some(d) = wheel.dof {
                    self.rhs_v[d] -= w * state.force_n;
                }
            }
        }
        matrices.mass.gemv(&mut self.rhs_v, 1.0, &self.pv, 1.0);
        matrices.damping.gemv(&mut self.rhs_v, 1.0, &self.qv, 1.0);
        matrices
            .flexibility
            .gemv(&mut self.uv_star, 1.0, &self.rhs_v, 0.0);
    }
}

/// The predictor's vectors of one DOF: `p = b0 u + b2 v + b3 a` (times `M`)
/// and `q = a1 u + b4 v + a5 a` (times `C`), one definition for a run alone
/// and for a batch's lanes.
#[derive(Clone, Copy, Debug)]
pub(super) struct PredictorCoefficients {
    b: [f64; 4],
    a1: f64,
    a5: f64,
}

impl PredictorCoefficients {
    /// Those of `scheme` ([`AlphaScheme::predictor`]).
    pub(super) fn of(scheme: &AlphaScheme) -> Self {
        Self {
            b: scheme.predictor(),
            a1: scheme.newmark.a1,
            a5: scheme.newmark.a5,
        }
    }

    /// `(p, q)` of a DOF with displacement `u`, velocity `v`, acceleration `a`.
    #[inline(always)]
    pub(super) fn pq(&self, u: f64, v: f64, a: f64) -> (f64, f64) {
        let [b0, b2, b3, b4] = self.b;
        (b0 * u + b2 * v + b3 * a, self.a1 * u + b4 * v + self.a5 * a)
    }
}

/// `(p, q)` of every DOF of the state `u`, `v`, `a` into lane `lane` of the
/// interleaved `p` and `q` (a batch's; compiled for AVX2 too).
#[multiversion(targets("x86_64+avx2"))]
pub(super) fn pq_rows_lane<const L: usize>(
    c: &PredictorCoefficients,
    u: &[f64],
    v: &[f64],
    a: &[f64],
    p: &mut [[f64; L]],
    q: &mut [[f64; L]],
    lane: usize,
) {
    let state = u.iter().zip(v).zip(a);
    for ((((u, v), a), p), q) in state.zip(p.iter_mut()).zip(q.iter_mut()) {
        (p[lane], q[lane]) = c.pq(*u, *v, *a);
    }
}
