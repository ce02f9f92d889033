//! The static equilibrium of the coupled system at the start position, so a
//! run starts without a start-up transient: `K_t u_t = sum N_j F_j`,
//! `K_v u_v = g - E F`, `F_j = h_j(z_wj - w_r(x_j) - r_j)` (`r_j` the summed
//! excitation of wheel `j`), solved by Newton
//! with a line search on `(u_v, F)` after condensing the track. The
//! support's unilateral constraints (its hanging sleepers' voids) are
//! solved by an active set around it: each is open or closed (its spring
//! `k (w - gap)` in `K_t` and the load `k gap`), and the set is updated until
//! every closed constraint is compressed and every open one is open.

use nalgebra::{DMatrix, DVector};

use crate::linalg::banded::BandedCholesky;
use crate::linalg::banded::SymBanded;
use crate::model::Model;
use crate::model::support::UnilateralConstraint;
use crate::state::{TrackState, VehicleMotion, WheelState};

/// Why there is no static equilibrium.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticError {
    /// The static track stiffness is not positive definite.
    #[error(
        "the track stiffness is not positive definite ({0}); an axial compression near the buckling force or a beam without support does this"
    )]
    Track(String),
    /// Newton found no equilibrium.
    #[error("no static equilibrium of the vehicle on the track: {0}")]
    Vehicle(String),
}

/// Rail velocities of the static deflection bowl carried along at the vehicle's
/// speed, `dw/dt = -V dw/dx` and `dtheta/dt = -V dtheta/dx` (slope and curvature
/// from the rail element; Euler-Bernoulli: `theta = dw/dx`), and the accelerations
/// that satisfy the equations of motion with them, `M a = -C v` (since `K u = F`).
/// Starting the rail at rest instead would shake it as the bowl starts to move.
/// A closed constraint's force beyond its spring (`F - k d`, its damper's
/// share) acts on its DOF too: `M a = -C v - sum e_k (F_k - k d_k)`.
fn convected_rates(
    model: &Model,
    u: &[f64],
    constraints: &[StaticConstraint],
) -> Result<Rates, StaticError> {
    let layout = &model.layout;
    let speed = model.speed_m_per_s;
    let mut v = vec![0.0; u.len()];
    for i in 0..layout.node_dofs.len() {
        let [w, theta] = layout.node_dofs[i];
        if let Some(d) = w {
            v[d] = -speed * layout.node_slope(u, i);
        }
        if let Some(d) = theta {
            v[d] = -speed * layout.node_curvature(u, i);
        }
    }
    // the support's own DOFs follow the rail statically (its own law)
    let slots = model.support.constraint_slots(layout);
    let mut closed = vec![false; slots];
    for sc in constraints {
        closed[sc.constraint.slot] = sc.closed;
    }
    model.support.follow_statically(layout, &mut v, &closed);
    let mut a = vec![0.0; u.len()];
    model.track.damping.mul_vec(&v, &mut a);
    let mut constraint_force_n = vec![0.0; slots];
    for sc in constraints.iter().filter(|sc| sc.closed) {
        let c = &sc.constraint;
        let d = c.closure_m(u);
        let f = c.law.force_n(d, v[c.dof]);
        constraint_force_n[c.slot] = f;
        a[c.dof] += f - c.law.stiffness_n_per_m * d;
    }
    a.iter_mut().for_each(|x| *x = -*x);
    let mass = BandedCholesky::factor(&model.track.mass)
        .map_err(|e| StaticError::Track(format!("mass matrix: {e}")))?;
    mass.solve(&mut a);
    Ok(Rates {
        v,
        a,
        constraint_force_n,
    })
}

/// The static start's rates and the closed constraints' forces.
struct Rates {
    v: Vec<f64>,
    a: Vec<f64>,
    constraint_force_n: Vec<f64>,
}

/// An equilibrium for one state of the constraints.
struct Solution {
    /// Track displacements.
    u: Vec<f64>,
    /// Vehicle displacements.
    uv: DVector<f64>,
    /// Wheel forces.
    f: DVector<f64>,
    /// Newton iterations.
    iterations: usize,
}

/// A unilateral constraint in the static active set.
#[derive(Clone, Copy, Debug)]
struct StaticConstraint {
    constraint: UnilateralConstraint,
    closed: bool,
}

/// Static state at the start: track, vehicle and wheels (the rail's rates are
/// those of the deflection bowl moving with the vehicle).
pub struct StaticState {
    /// Track displacements (velocities and accelerations zero).
    pub track: TrackState,
    /// Vehicle displacements (velocities and accelerations zero).
    pub vehicle: VehicleMotion,
    /// Wheels.
    pub wheels: Vec<WheelState>,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Most updates of the constraints' active set before the statics give up
/// (plus ten per constraint).
const MAX_ACTIVE_SET_ROUNDS: usize = 100;

/// Computes the static equilibrium with the leading wheel at `front_x_m`.
pub fn static_equilibrium(model: &Model, front_x_m: f64) -> Result<StaticState, StaticError> {
    let layout = &model.layout;
    let mut constraints: Vec<StaticConstraint> = model
        .support
        .constraints(layout)
        .map(|constraint| StaticConstraint {
            constraint,
            // every constraint starts closed (the bonded track, well
            // conditioned; a long stretch of open voids first would leave
            // the rail afloat)
            closed: true,
        })
        .collect();
    // each wheel's excitation, asked once per wheel
    let xs: Vec<f64> = model
        .vehicle
        .wheels
        .iter()
        .map(|w| front_x_m - w.offset_m)
        .collect();
    let r: Vec<f64> = xs
        .iter()
        .enumerate()
        .map(|(j, &x)| model.wheel_excitation_m(j, x))
        .collect();
    // the active set: flip every constraint on the wrong side of its gap;
    // if that returns to a set already tried (a cycle), flip only the worst
    let rounds = MAX_ACTIVE_SET_ROUNDS + 10 * constraints.len();
    let mut seen = std::collections::HashSet::new();
    for _ in 0..rounds {
        let sol = with_constraints(model, &xs, &r, &constraints)?;
        seen.insert(
            constraints
                .iter()
                .map(|sc| sc.closed)
                .collect::<Vec<bool>>(),
        );
        // how far each constraint is on the wrong side (0: right side)
        let wrong: Vec<f64> = constraints
            .iter()
            .map(|sc| {
                let d = sc.constraint.closure_m(&sol.u);
                if (d > 0.0) != sc.closed { d.abs() } else { 0.0 }
            })
            .collect();
        if wrong.iter().all(|&w| w == 0.0) {
            return finish(model, (&xs, &r), sol, &constraints);
        }
        let all: Vec<bool> = constraints
            .iter()
            .zip(&wrong)
            .map(|(sc, &w)| sc.closed != (w > 0.0))
            .collect();
        if !seen.contains(&all) {
            for (sc, closed) in constraints.iter_mut().zip(all) {
                sc.closed = closed;
            }
        } else {
            let worst = (0..wrong.len())
                .max_by(|&a, &b| wrong[a].total_cmp(&wrong[b]))
                .unwrap_or(0);
            constraints[worst].closed = !constraints[worst].closed;
        }
    }
    Err(StaticError::Vehicle(format!(
        "the support's {} unilateral constraints (sleepers over voids) did not settle open or closed in {rounds} rounds",
        constraints.len()
    )))
}

/// The equilibrium with the constraints open or closed as given: track
/// displacements, vehicle displacements, wheel forces, Newton iterations.
fn with_constraints(
    model: &Model,
    xs: &[f64],
    excitation_m: &[f64],
    constraints: &[StaticConstraint],
) -> Result<Solution, StaticError> {
    let n = model.layout.dofs;
    let mut stiffness: SymBanded = model.track.stiffness.clone();
    // the closed constraints' springs k (w - gap): k on the diagonal, k gap as a load
    let mut u0 = vec![0.0; n];
    for sc in constraints.iter().filter(|sc| sc.closed) {
        sc.constraint.add_closed_spring(&mut stiffness, &mut u0);
    }
    let chol = BandedCholesky::factor(&stiffness).map_err(|e| StaticError::Track(e.to_string()))?;
    chol.solve(&mut u0);
    let wheels = &model.vehicle.wheels;
    let nw = wheels.len();
    // unit responses z_j = K_t^-1 N_j and flexibility G_ij = N_i^T z_j
    let mut z = Vec::with_capacity(nw);
    for &x in xs {
        let mut v = vec![0.0; n];
        let (dofs, vals) = model.layout.interpolation(x);
        for (d, w) in dofs.iter().zip(vals) {
            if let Some(i) = d {
                v[*i] += w;
            }
        }
        chol.solve(&mut v);
        z.push(v);
    }
    let g = DMatrix::from_fn(nw, nw, |i, j| model.layout.rail_value_at(&z[j], xs[i]));
    // the rail under each wheel from the constraints' loads alone, taken off like an
    // irregularity
    let r: Vec<f64> = xs
        .iter()
        .zip(excitation_m)
        .map(|(&x, e)| e + model.layout.rail_value_at(&u0, x))
        .collect();

    let veh = &model.vehicle;
    let nv = veh.dof_names.len();
    let active: Vec<usize> = (0..nw).filter(|&i| wheels[i].dof.is_some()).collect();
    let mut f: DVector<f64> = DVector::from_iterator(nw, wheels.iter().map(|w| w.static_load_n));
    let mut uv = DVector::zeros(nv);
    let mut iterations = 0;
    if !active.is_empty() {
        let na = active.len();
        for &i in &active {
            let d0 = model.contact[i].penetration_m(f[i]);
            let w_r: f64 = (0..nw).map(|j| g[(i, j)] * f[j]).sum();
            uv[wheels[i].dof.unwrap_or(0)] = w_r + r[i] + d0;
        }
        let residual = |uv: &DVector<f64>, f: &DVector<f64>| -> (DVector<f64>, Vec<f64>) {
            let mut res = DVector::zeros(nv + na);
            let mut r1 = &veh.stiffness * uv - &veh.gravity_n;
            for &i in &active {
                r1[wheels[i].dof.unwrap_or(0)] += f[i];
            }
            res.rows_mut(0, nv).copy_from(&r1);
            let mut d = vec![0.0; nw];
            for (a, &i) in active.iter().enumerate() {
                let w_r: f64 = (0..nw).map(|j| g[(i, j)] * f[j]).sum();
                d[i] = uv[wheels[i].dof.unwrap_or(0)] - w_r - r[i];
                res[nv + a] = f[i] - model.contact[i].force_and_slope(d[i]).0;
            }
            (res, d)
        };
        let (mut res, mut d) = residual(&uv, &f);
        let tol = model.solver.contact_tolerance_n;
        loop {
            iterations += 1;
            if iterations > 200 {
                return Err(StaticError::Vehicle(format!(
                    "Newton did not converge in 200 iterations (residual {:.3e} N)",
                    res.amax()
                )));
            }
            let mut jac = DMatrix::zeros(nv + na, nv + na);
            jac.view_mut((0, 0), (nv, nv)).copy_from(&veh.stiffness);
            for (a, &i) in active.iter().enumerate() {
                let dof = wheels[i].dof.unwrap_or(0);
                jac[(dof, nv + a)] = 1.0;
                // regularised slope keeps the Jacobian regular while a wheel is off
                let d_floor = 1e-3 * model.contact[i].penetration_m(wheels[i].static_load_n);
                let slope = model.contact[i].force_and_slope(d[i].max(d_floor)).1;
                jac[(nv + a, dof)] = -slope;
                for (b, &k) in active.iter().enumerate() {
                    jac[(nv + a, nv + b)] = if a == b { 1.0 } else { 0.0 } + slope * g[(i, k)];
                }
            }
            let step = jac.lu().solve(&(-&res)).ok_or_else(|| {
                StaticError::Vehicle("singular Jacobian (a wheel without load path)".into())
            })?;
            let norm0 = res.norm();
            let mut t = 1.0;
            let (mut uv_new, mut f_new);
            loop {
                uv_new = &uv + step.rows(0, nv) * t;
                f_new = f.clone();
                for (a, &i) in active.iter().enumerate() {
                    f_new[i] += t * step[nv + a];
                }
                let (res_new, d_new) = residual(&uv_new, &f_new);
                if res_new.norm() < norm0 || t < 1e-6 {
                    res = res_new;
                    d = d_new;
                    break;
                }
                t *= 0.5;
            }
            let df = active
                .iter()
                .map(|&i| (f_new[i] - f[i]).abs())
                .fold(0.0, f64::max);
            uv = uv_new;
            f = f_new;
            if df <= tol && res.amax() <= tol {
                break;
            }
        }
    }
    let mut u = u0;
    for (j, zj) in z.iter().enumerate() {
        for (a, b) in u.iter_mut().zip(zj) {
            *a += f[j] * b;
        }
    }
    Ok(Solution {
        u,
        uv,
        f,
        iterations,
    })
}

/// The static state from the solution of [`with_constraints`].
fn finish(
    model: &Model,
    (xs, r): (&[f64], &[f64]),
    sol: Solution,
    constraints: &[StaticConstraint],
) -> Result<StaticState, StaticError> {
    let Solution {
        u,
        uv,
        f,
        iterations,
    } = sol;
    let wheels = &model.vehicle.wheels;
    let nw = wheels.len();
    let nv = model.vehicle.dof_names.len();
    let Rates {
        v,
        a,
        constraint_force_n,
    } = convected_rates(model, &u, constraints)?;
    let wheel_states = (0..nw)
        .map(|i| {
            let rail = model.layout.rail_value_at(&u, xs[i]);
            let (zw, d) = match wheels[i].dof {
                Some(dof) => (uv[dof], uv[dof] - rail - r[i]),
                None => (rail + r[i], 0.0),
            };
            WheelState {
                x_m: xs[i],
                force_n: f[i],
                penetration_m: d,
                rail_w_m: rail,
                irregularity_m: r[i],
                wheel_z_m: zw,
                in_contact: f[i] > 0.0,
            }
        })
        .collect();
    Ok(StaticState {
        track: TrackState {
            u,
            v,
            a,
            constraint_force_n,
        },
        vehicle: VehicleMotion {
            u: uv,
            v: DVector::zeros(nv),
            a: DVector::zeros(nv),
        },
        wheels: wheel_states,
        iterations,
    })
}
