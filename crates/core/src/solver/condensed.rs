//! Stage 2 of a step, the condensed solve: the wheels' contact forces and
//! the support's unilateral constraint forces, solved together, exactly,
//! as a few equations in these forces alone.
//!
//! Each wheel's Hermite load vector `N_j` (and each constraint's, `-e_s`:
//! it pushes its DOF up) is forward-solved locally, `y_j = L^-1 N_j`; the
//! rail under force `i` is then `w_i = y_i . y* + sum_j G_ij F_j` with
//! `G_ij = y_i . y_j`, and with the vehicle's flexibility `Y_v` at the wheels
//! the closures are `d = c - (Y_v + G) F`. A semismooth Newton solves
//! `phi(F) = 0`: `F - h(d)` (Hertz) for a wheel and the complementarity
//! form of its law for a constraint
//! (see [`crate::model::support::StepUnilateralLaw`]).

use nalgebra::{DMatrix, DVector};

use super::load_vector::{LocalVector, WheelLoad, same_load};
use super::newmark::Newmark;
use super::step_failure::StepFailure;
use crate::linalg::banded::BandedCholesky;
use crate::linalg::dense::solve_in_place_spans;
use crate::model::Model;
use crate::model::layout::TrackLayout;
use crate::model::support::UnilateralConstraint;
use crate::state::{TrackState, WheelState};

/// Result of one step.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepReport {
    /// Newton iterations.
    pub iterations: usize,
    /// Final force residual `max |F - h(d)|`.
    pub residual_n: f64,
}

/// The condensed system of the wheels, then the constraints, and its buffers
/// (sized for the most constraints so far; only the first `nc` are used).
pub(super) struct Condensed {
    /// The forward-solved load vectors.
    pub(super) local: Vec<LocalVector>,
    /// Each wheel's load at the last set-up (its DOFs and weights), which
    /// its vector in `local` is the solve of.
    loads: Vec<WheelLoad>,
    /// Whether each wheel's vector was taken from another lane at the last
    /// set-up (its `G` with another such wheel is then that lane's too).
    taken: Vec<bool>,
    /// The rail flexibility between the forces `G_ij = y_i . y_j`.
    pub(super) g: DMatrix<f64>,
    /// Vehicle flexibility at the wheels `e_i^T K^_v^-1 e_j` (0 for moving
    /// forces), padded with zeros for the constraints.
    yv: DMatrix<f64>,
    /// The wheels' block of `yv`.
    yv_wheels: DMatrix<f64>,
    /// The rail under each force from the predictor alone, `y_i . y*`.
    pub(super) w_star: Vec<f64>,
    /// Closures at zero force.
    c: Vec<f64>,
    /// Closures (wheels: penetrations).
    pub(super) d: Vec<f64>,
    /// Forces (the first `nc` entries).
    pub(super) f: Vec<f64>,
    jac: Vec<f64>,
    /// Where each row of `jac` may not be +0.0 (`lo..hi`).
    jac_span: Vec<(usize, usize)>,
    /// The dense solve's scratch space.
    solve_work: Vec<usize>,
    step_f: Vec<f64>,
    /// The forces Newton solves for: the wheels with DOFs, every constraint.
    active: Vec<usize>,
    /// The step's coupling `A = Y_v + G`, row-major `nc x nc` (the sums the
    /// Newton's closures and Jacobian take, formed once a step).
    a: Vec<f64>,
    /// Each force's span of couplings `lo..hi`: `A_ij` is zero for `j`
    /// outside it (`a` holds row `i` only there).
    span: Vec<(usize, usize)>,
    /// The spans of `Y_v` alone (0..0 for a force without vehicle DOF).
    yv_span: Vec<(usize, usize)>,
    /// Each force's place in `active` (`usize::MAX` if Newton does not solve
    /// for it).
    active_index: Vec<usize>,
    /// Whether the constraints' load vectors, their block of `G` and
    /// `constraint_span` hold this factor's and these constraints' (the
    /// window has not moved since they were solved): they depend on nothing
    /// else, so a step takes them as they are.
    constraints_solved: bool,
    /// The spans of `Y_v` with the couplings among the constraints.
    constraint_span: Vec<(usize, usize)>,
}

impl Condensed {
    /// The system of `nw` wheels with vehicle flexibility `yv_wheels`, on
    /// `n` track DOFs, without constraints yet.
    pub(super) fn new(yv_wheels: DMatrix<f64>, n: usize) -> Self {
        let nw = yv_wheels.nrows();
        Self {
            local: (0..nw).map(|_| LocalVector::zeros(n)).collect(),
            loads: vec![([None; 4], [0.0; 4]); nw],
            taken: vec![false; nw],
            g: DMatrix::zeros(nw, nw),
            yv: yv_wheels.clone(),
            yv_wheels,
            w_star: vec![0.0; nw],
            c: vec![0.0; nw],
            d: vec![0.0; nw],
            f: vec![0.0; nw],
            jac: Vec::new(),
            jac_span: Vec::new(),
            solve_work: Vec::new(),
            step_f: Vec::new(),
            active: Vec::new(),
            a: Vec::new(),
            span: Vec::new(),
            yv_span: Vec::new(),
            active_index: Vec::new(),
            constraints_solved: false,
            constraint_span: Vec::new(),
        }
    }

    /// Sizes the buffers for `model`'s wheels and `constraints` constraints
    /// on `n` track DOFs (allocates only when there are more constraints
    /// than ever before). Called whenever the constraints or the factor
    /// change: the constraints' load vectors are solved again at the next
    /// step.
    pub(super) fn resize(&mut self, model: &Model, constraints: usize, n: usize) {
        self.constraints_solved = false;
        let nw = model.vehicle.wheels.len();
        let nc = nw + constraints;
        while self.local.len() < nc {
            self.local.push(LocalVector::zeros(n));
        }
        // the buffers keep their size when constraints leave (only the first
        // `nc` are used), so a window allocates only when it holds more
        // constraints than ever before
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
        self.jac_span.resize(na, (0, 0));
        self.step_f.resize(na, 0.0);
        self.active_index.clear();
        self.active_index.resize(nc, usize::MAX);
        for (b, &k) in self.active.iter().enumerate() {
            self.active_index[k] = b;
        }
        self.a.resize(nc * nc, 0.0);
        // Y_v's spans, always with the force's own diagonal
        self.yv_span.clear();
        for i in 0..nc {
            let mut span = (i, i + 1);
            for j in 0..nc {
                if self.yv[(i, j)] != 0.0 {
                    span = (span.0.min(j), span.1.max(j + 1));
                }
            }
            self.yv_span.push(span);
        }
    }

    /// The work vectors, for diagnostics.
    pub(super) fn work_vectors(&self) -> Vec<&[f64]> {
        let mut out: Vec<&[f64]> = self.local.iter().map(LocalVector::values).collect();
        out.extend([
            self.g.as_slice(),
            self.w_star.as_slice(),
            &self.c,
            &self.d,
            &self.f,
            &self.jac,
            &self.step_f,
        ]);
        out
    }

    /// Sets up the step's system: moves the wheels to `front_x_m` (their
    /// positions and excitations in `wheels`), forward-solves the load
    /// vectors of the wheels and `constraints` through `chol`, and takes the
    /// closures at zero force from the predictor (`y_star`, lane `lane` of
    /// the interleaved `y*` of `L` runs, and `uv_star`) and the starting
    /// forces from `wheels` and `track` at `t`. `shared` is another batch
    /// lane's system set up this step through a factor that is `chol` to
    /// the bit: a wheel whose load is the same as its wheel's there takes
    /// that wheel's vector instead of solving it again, and two such wheels
    /// take their `G_ij` (the same bits).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn set_up<const L: usize>(
        &mut self,
        model: &Model,
        layout: &TrackLayout,
        chol: &BandedCholesky,
        wheels: &mut [WheelState],
        front_x_m: f64,
        constraints: &[UnilateralConstraint],
        track: &TrackState,
        (y_star, lane, uv_star): (&[[f64; L]], usize, &DVector<f64>),
        shared: Option<&Condensed>,
    ) {
        let veh = &model.vehicle;
        let hb = model.track.mass.half_bandwidth();
        let nw = veh.wheels.len();
        // the wheels' load vectors four at a time (their solves interleaved)
        for (group, states) in wheels.chunks_mut(4).enumerate() {
            let first = 4 * group;
            let loads = &mut self.loads[first..first + states.len()];
            for (k, state) in states.iter_mut().enumerate() {
                let j = first + k;
                let x = front_x_m - veh.wheels[j].offset_m;
                state.x_m = x;
                state.irregularity_m = model.wheel_excitation_m(j, x);
                loads[k] = layout.interpolation(x);
            }
            let vectors = &mut self.local[first..first + states.len()];
            // the vectors another lane solved for the same loads (its
            // set-up ran before this one in this step: the batch sets its
            // lanes up in order and names a leader only before a lane)
            let mut taken = [false; 4];
            if let Some(other) = shared
                && other.loads.len() == nw
            {
                for (k, (v, load)) in vectors.iter_mut().zip(loads.iter()).enumerate() {
                    if same_load(&other.loads[first + k], load) {
                        v.copy_from(&other.local[first + k]);
                        taken[k] = true;
                    }
                }
            }
            if states.len() == 4 && taken == [false; 4] {
                let four: &[WheelLoad; 4] = (&*loads).try_into().expect("four loads");
                LocalVector::forward_four(vectors, chol, hb, four);
            } else {
                for ((v, (dofs, vals)), taken) in vectors.iter_mut().zip(loads.iter()).zip(taken) {
                    if !taken {
                        v.forward(chol, hb, dofs, vals);
                    }
                }
            }
            self.taken[first..first + states.len()].copy_from_slice(&taken[..states.len()]);
        }
        // (the other lane's `G` among the wheels taken from it)
        let shared = shared.filter(|_| self.taken.contains(&true));
        let nc = nw + constraints.len();
        if !self.constraints_solved {
            self.solve_constraints(chol, hb, nw, constraints);
        }
        // `dot` is +0.0 for vectors that do not overlap: those entries are
        // set by the fill, and each force's span of couplings grows by the
        // forces whose vectors overlap its own (the constraints' among
        // themselves are kept from `solve_constraints`)
        self.g.view_mut((0, 0), (nw, nc)).fill(0.0);
        self.g.view_mut((nw, 0), (nc - nw, nw)).fill(0.0);
        self.span.clear();
        self.span.extend_from_slice(&self.constraint_span[..nc]);
        // a wheel's `y_i . y*` and `G_ii` in one pass, four wheels in
        // lockstep (a wheel's own span holds its diagonal already)
        for (group, vectors) in self.local[..nw].chunks(4).enumerate() {
            let mut sums = [(0.0, 0.0); 4];
            let others = shared.filter(|_| self.taken[4 * group..][..vectors.len()] == [true; 4]);
            if let Some(other) = others {
                // four vectors of the other lane's: their `G_ii` are its
                let by_full = LocalVector::dots_lane::<L, 4>(vectors, y_star, lane);
                for (k, s) in sums.iter_mut().enumerate() {
                    let i = 4 * group + k;
                    *s = (by_full[k], other.g[(i, i)]);
                }
            } else if vectors.len() == 4 {
                sums = LocalVector::dots::<L, 4>(vectors, y_star, lane);
            } else {
                for (v, s) in vectors.chunks(1).zip(&mut sums) {
                    [*s] = LocalVector::dots::<L, 1>(v, y_star, lane);
                }
            }
            for (k, (w_star, gii)) in sums.into_iter().take(vectors.len()).enumerate() {
                let i = 4 * group + k;
                self.w_star[i] = w_star;
                self.g[(i, i)] = gii;
            }
        }
        for i in 0..nc {
            for j in 0..i.min(nw) {
                let theirs = shared.filter(|_| i < nw && self.taken[i] && self.taken[j]);
                self.couple_pair(i, j, theirs);
            }
        }
        // d_i = c_i - sum_j A_ij F_j, A = Y_v + G, F_i = h_i(d_i)
        for (i, (state, wheel)) in wheels.iter().zip(&veh.wheels).enumerate() {
            let z_star = wheel.dof.map_or(0.0, |d| uv_star[d]);
            self.c[i] = z_star - self.w_star[i] - state.irregularity_m;
            self.f[i] = if wheel.dof.is_some() {
                state.force_n
            } else {
                wheel.static_load_n
            };
        }
        for (k, con) in constraints.iter().enumerate() {
            let i = nw + k;
            self.w_star[i] = self.local[i].dot_lane(y_star, lane);
            // d = w - gap and the constrained DOF w = -(y_k . y*)
            self.c[i] = -self.w_star[i] - con.law.gap_m;
            self.f[i] = track.constraint_force_n[con.slot];
        }
        self.couple(nc);
    }

    /// The constraints' load vectors (a unit upward load on each one's DOF)
    /// forward-solved through `chol`, their block of `G` and the spans of
    /// `Y_v` grown by their couplings among themselves.
    fn solve_constraints(
        &mut self,
        chol: &BandedCholesky,
        hb: usize,
        nw: usize,
        constraints: &[UnilateralConstraint],
    ) {
        for (k, con) in constraints.iter().enumerate() {
            self.local[nw + k].forward(chol, hb, &[Some(con.dof)], &[-1.0]);
        }
        let nc = nw + constraints.len();
        self.g.view_mut((nw, nw), (nc - nw, nc - nw)).fill(0.0);
        self.span.clear();
        self.span.extend_from_slice(&self.yv_span[..nc]);
        for i in nw..nc {
            for j in nw..=i {
                self.couple_pair(i, j, None);
            }
        }
        self.constraint_span.clear();
        self.constraint_span.extend_from_slice(&self.span);
        self.constraints_solved = true;
    }

    /// `G_ij = G_ji = y_i . y_j` if the two vectors overlap (else it stays
    /// the +0.0 it was set to), and the spans of `i` and `j` grown by each
    /// other; `G_ij` of `other` if both vectors are copies of its.
    fn couple_pair(&mut self, i: usize, j: usize, other: Option<&Condensed>) {
        if !self.local[i].overlaps(&self.local[j]) {
            return;
        }
        let gij = match other {
            Some(other) => other.g[(i, j)],
            None => self.local[i].dot(&self.local[j]),
        };
        self.g[(i, j)] = gij;
        self.g[(j, i)] = gij;
        let (si, sj) = (&mut self.span[i], (j, j + 1));
        *si = (si.0.min(sj.0), si.1.max(sj.1));
        let (sj, si) = (&mut self.span[j], (i, i + 1));
        *sj = (sj.0.min(si.0), sj.1.max(si.1));
    }

    /// `A = Y_v + G` of the first `nc` forces over each force's span of
    /// couplings (outside it `A_ij` is zero).
    fn couple(&mut self, nc: usize) {
        let ld = self.g.nrows();
        debug_assert_eq!(ld, self.yv.nrows());
        let (yv, g) = (self.yv.as_slice(), self.g.as_slice());
        for (i, &(lo, hi)) in self.span.iter().enumerate() {
            for j in lo..hi {
                self.a[i * nc + j] = yv[j * ld + i] + g[j * ld + i];
            }
        }
    }

    /// `A_ij = Y_v,ij + G_ij` wherever it is.
    fn coupling(&self, i: usize, j: usize) -> f64 {
        self.yv[(i, j)] + self.g[(i, j)]
    }

    /// The closure `d_i = c_i - sum_j A_ij F_j` (the sum in order of `j`),
    /// over the span of `i`'s couplings alone if `forces_finite`: a term
    /// with `A_ij` zero is then a zero, which leaves the sum as it is unless
    /// the sum is a zero (then all the terms are taken).
    fn closure(&self, i: usize, nc: usize, forces_finite: bool) -> f64 {
        let mut d = self.c[i];
        if forces_finite {
            let (lo, hi) = self.span[i];
            let mut zero = d == 0.0;
            for (aij, fj) in self.a[i * nc + lo..i * nc + hi].iter().zip(&self.f[lo..hi]) {
                d -= aij * fj;
                zero |= d == 0.0;
            }
            if !zero {
                return d;
            }
            d = self.c[i];
        }
        for (j, fj) in self.f[..nc].iter().enumerate() {
            d -= self.coupling(i, j) * fj;
        }
        d
    }

    /// Newton on the contact forces of the wheels with DOFs (moving forces are
    /// fixed) and the constraints' forces: `phi_i(F) = 0` with
    /// `phi = F - h(d)` for a wheel and the complementarity form of the
    /// constraint's law for a constraint, `d = c - (Y_v + G) F`; on `track`'s
    /// state before the step.
    pub(super) fn solve(
        &mut self,
        model: &Model,
        nm: &Newmark,
        constraints: &[UnilateralConstraint],
        track: &TrackState,
    ) -> Result<StepReport, StepFailure> {
        let nw = model.vehicle.wheels.len();
        let nc = self.f.len();
        let na = self.active.len();
        if na == 0 {
            return Ok(StepReport::default());
        }
        let s = &model.solver;
        let tol = s.contact_tolerance_n;
        let mut residual = f64::INFINITY;
        for iteration in 1..=s.max_newton_iterations {
            // closures or penetrations and residuals at the current forces
            let forces_finite = self.f.iter().all(|f| f.is_finite());
            for a in 0..na {
                let i = self.active[a];
                self.d[i] = self.closure(i, nc, forces_finite);
            }
            residual = 0.0;
            for (a, &i) in self.active.iter().enumerate() {
                // phi_i and its derivatives by F_i and by d_i
                let (phi, dphi_df, dphi_dd) = if i < nw {
                    let (h, slope) = model.contact[i].force_and_slope(self.d[i]);
                    (self.f[i] - h, 1.0, -slope)
                } else {
                    let con = &constraints[i - nw];
                    // the DOF's new velocity is v0 + a1 w (Newmark)
                    let v0 = -(nm.a1 * track.u[con.dof]
                        + nm.a4 * track.v[con.dof]
                        + nm.a5 * track.a[con.dof]);
                    con.law.in_step(nm.a1, v0).residual(self.f[i], self.d[i])
                };
                residual = f64::max(residual, phi.abs());
                self.step_f[a] = -phi;
                if dphi_dd.is_finite() {
                    // off the couplings `0 - dphi_dd * A_ik` is `0 - (a zero)`: +0
                    let row = &mut self.jac[a * na..(a + 1) * na];
                    let (lo, hi) = self.span[i];
                    let ai = &self.a[i * nc..(i + 1) * nc];
                    row.fill(0.0);
                    let mut span = (a, a + 1);
                    for (&b, aik) in self.active_index[lo..hi].iter().zip(&ai[lo..hi]) {
                        if b != usize::MAX && b != a {
                            row[b] = 0.0 - dphi_dd * aik;
                            span = (span.0.min(b), span.1.max(b + 1));
                        }
                    }
                    row[a] = dphi_df - dphi_dd * ai[i];
                    self.jac_span[a] = span;
                } else {
                    for (b, &k) in self.active.iter().enumerate() {
                        let own = if a == b { dphi_df } else { 0.0 };
                        self.jac[a * na + b] = own - dphi_dd * self.coupling(i, k);
                    }
                    self.jac_span[a] = (0, na);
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
            if !solve_in_place_spans(
                &mut self.jac,
                &mut self.step_f,
                na,
                &self.jac_span,
                &mut self.solve_work,
            ) {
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
