//! Bounded Levenberg-Marquardt (Marquardt 1963; the bounds by projection,
//! as in Kanzow, Yamashita & Fukushima 2004) on the unknowns scaled by
//! their starting magnitude: each iteration takes the Jacobian
//! ([`crate::jacobian`]), chooses a field's smoothness weight by GCV
//! ([`crate::smoothness`]), and solves `(A + lambda diag A) d = -g` with `A
//! = J^T J + alpha L^T L`, `g = J^T r + alpha L^T r_l`, projecting `z + d`
//! onto the bounds; a step that lowers the cost is taken (lambda / 5), one
//! that does not, or whose run fails or is refused, is retried with lambda
//! x 10; with two cores the trials at lambda and 10 lambda run side by side. Converged when no unknown moves by more than 1e-4 of its scale or
//! the cost falls by less than 1e-12 of itself.

use nalgebra::{DMatrix, DVector};

use crate::jacobian::{Column, evaluate, jacobian};
use crate::smoothness;

/// Step below which the fit has converged (scaled units).
const STEP_TOLERANCE: f64 = 1e-4;
/// Relative cost decrease below which the fit has converged.
const COST_TOLERANCE: f64 = 1e-12;
/// Damping increases tried per iteration before giving up.
const MAX_TRIES: usize = 12;

/// The problem in scaled unknowns `z = p / scale`.
pub(crate) struct Problem<'a, F> {
    /// Scales (the starting magnitudes).
    pub scale: Vec<f64>,
    /// Bounds in `z`.
    pub lower_z: Vec<f64>,
    /// Upper bounds in `z`.
    pub upper_z: Vec<f64>,
    /// Each unknown's reach in the data.
    pub columns: Vec<Column>,
    /// The field's unknowns in chainage order (regularised), if any.
    pub field: Option<Vec<usize>>,
    /// Data residuals at a batch of points of values (their runs stepped
    /// together).
    pub eval: &'a F,
    /// Most iterations.
    pub max_iterations: usize,
}

/// Where the fit ended.
#[derive(Clone, Debug)]
pub(crate) struct Solution {
    /// Scaled unknowns.
    pub z: Vec<f64>,
    /// Data residuals there.
    pub r: Vec<f64>,
    /// The last Jacobian (`n x m`).
    pub jac: DMatrix<f64>,
    /// The smoothness weight (0 without a field).
    pub alpha: f64,
    /// Iterations (Jacobians) taken.
    pub iterations: usize,
    /// Forward runs made.
    pub runs: usize,
    /// Whether a tolerance was met (else the iteration limit or no step
    /// lowering the cost ended it).
    pub converged: bool,
    /// Why it stopped.
    pub stop: String,
}

/// The fit's error: a finite-difference run failed.
#[derive(Debug)]
pub(crate) struct JacobianFailed<E>(pub E);

/// A trial step that lowered the cost: its point, residuals and cost.
type Trial = (Vec<f64>, Vec<f64>, f64);

fn values(z: &[f64], scale: &[f64]) -> Vec<f64> {
    z.iter().zip(scale).map(|(z, s)| z * s).collect()
}

fn penalty(z: &[f64], scale: &[f64], field: &Option<Vec<usize>>, alpha: f64) -> f64 {
    match field {
        Some(f) if alpha > 0.0 => alpha * smoothness::rows(z, scale, f).0.norm_squared(),
        _ => 0.0,
    }
}

/// Runs the fit from `z0`, whose residuals are `r0`.
/// After each taken step `progress` gets the iterations so far, the runs so
/// far and the data's residual sum of squares.
pub(crate) fn fit<E, F>(
    problem: &Problem<'_, F>,
    z0: Vec<f64>,
    r0: Vec<f64>,
    progress: &mut dyn FnMut(usize, usize, f64),
) -> Result<Solution, JacobianFailed<E>>
where
    F: Fn(&[Vec<f64>]) -> Vec<Result<Vec<f64>, E>> + Sync,
    E: Send,
{
    let p = problem;
    let m = z0.len();
    let groups = crate::jacobian::colour(&p.columns);
    let mut z = z0;
    let mut r = r0;
    let n = r.len();
    let mut runs = 0;
    // trial steps run side by side, one per core (at most 2: lambda, 10 lambda)
    let side_by_side = rayon::current_num_threads().clamp(1, 2);
    let mut lambda = 1e-3;
    let mut alpha = 0.0;
    let mut jac_last = DMatrix::zeros(n, m);
    let (mut converged, mut stop) = (false, String::from("the iteration limit"));
    let mut iterations = 0;
    while iterations < p.max_iterations {
        iterations += 1;
        let (jac, k) = jacobian(&z, &p.scale, &p.upper_z, &r, &p.columns, &groups, p.eval)
            .map_err(JacobianFailed)?;
        runs += k;
        let jm = DMatrix::from_row_slice(n, m, &jac);
        let rv = DVector::from_column_slice(&r);
        let jtj = jm.transpose() * &jm;
        let jtr = jm.transpose() * &rv;
        let mut a = jtj.clone();
        let mut g = jtr.clone();
        if let Some(f) = &p.field {
            let (rl, l) = smoothness::rows(&z, &p.scale, f);
            alpha = smoothness::gcv_weight(&jtj, &jtr, rv.norm_squared(), n, &rl, &l);
            a += l.transpose() * &l * alpha;
            g += l.transpose() * &rl * alpha;
        }
        jac_last = jm;
        let cost = rv.norm_squared() + penalty(&z, &p.scale, &p.field, alpha);
        let max_diag = (0..m).map(|j| a[(j, j)]).fold(0.0, f64::max);
        let mut accepted = None;
        let mut tries = 0;
        while accepted.is_none() && tries < MAX_TRIES {
            let lambdas: Vec<f64> = (0..side_by_side)
                .map(|i| lambda * 10f64.powi(i as i32))
                .collect();
            tries += lambdas.len();
            let steps: Vec<Option<Vec<f64>>> = lambdas
                .iter()
                .map(|l| {
                    let mut damped = a.clone();
                    for j in 0..m {
                        damped[(j, j)] +=
                            l * a[(j, j)].max(1e-12 * max_diag).max(f64::MIN_POSITIVE);
                    }
                    let d = -damped.cholesky()?.solve(&g);
                    Some(
                        (0..m)
                            .map(|j| (z[j] + d[j]).clamp(p.lower_z[j], p.upper_z[j]))
                            .collect(),
                    )
                })
                .collect();
            let points: Vec<Vec<f64>> = steps
                .iter()
                .flatten()
                .map(|z_new| values(z_new, &p.scale))
                .collect();
            runs += points.len();
            let mut evaluated = evaluate(p.eval, &points).into_iter();
            let tried: Vec<Option<Trial>> = steps
                .into_iter()
                .map(|z_new| {
                    let z_new = z_new?;
                    let r_new = evaluated.next()?.ok()?;
                    let c = r_new.iter().map(|x| x * x).sum::<f64>()
                        + penalty(&z_new, &p.scale, &p.field, alpha);
                    (c < cost).then_some((z_new, r_new, c))
                })
                .collect();
            match tried
                .into_iter()
                .enumerate()
                .find_map(|(i, t)| t.map(|t| (i, t)))
            {
                Some((i, t)) => {
                    accepted = Some(t);
                    lambda = (lambdas[i] / 5.0).max(1e-12);
                }
                None => lambda = lambdas[lambdas.len() - 1] * 10.0,
            }
        }
        let Some((z_new, r_new, c)) = accepted else {
            converged = true;
            stop = "no step lowers the cost (a minimum within the runs' precision)".into();
            break;
        };
        let moved = (0..m).map(|j| (z_new[j] - z[j]).abs()).fold(0.0, f64::max);
        z = z_new;
        r = r_new;
        progress(iterations, runs, r.iter().map(|x| x * x).sum());
        if moved < STEP_TOLERANCE {
            converged = true;
            stop = format!("the step ({moved:.1e} of the scale) is below {STEP_TOLERANCE:e}");
            break;
        }
        if cost - c < COST_TOLERANCE * cost {
            converged = true;
            stop = format!("the cost fell by less than {COST_TOLERANCE:e} of itself");
            break;
        }
    }
    Ok(Solution {
        z,
        r,
        jac: jac_last,
        alpha,
        iterations,
        runs,
        converged,
        stop,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exponential decay y = a exp(-b t) + noise-free data: recovered exactly,
    /// a bound that excludes the truth is met at the bound.
    #[test]
    fn recovers_a_nonlinear_model_and_respects_bounds() {
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.25).collect();
        let data: Vec<f64> = t.iter().map(|t| 2.5 * (-1.3 * t).exp()).collect();
        let one = |p: &[f64]| -> Result<Vec<f64>, ()> {
            Ok(t.iter()
                .zip(&data)
                .map(|(t, d)| p[0] * (-p[1] * t).exp() - d)
                .collect())
        };
        let eval = |ps: &[Vec<f64>]| ps.iter().map(|p| one(p)).collect::<Vec<_>>();
        let problem = Problem {
            scale: vec![1.0, 1.0],
            lower_z: vec![0.0, 0.0],
            upper_z: vec![10.0, 10.0],
            columns: vec![Column { rows: None }, Column { rows: None }],
            field: None,
            eval: &eval,
            max_iterations: 100,
        };
        let s = fit(
            &problem,
            vec![1.0, 0.5],
            one(&[1.0, 0.5]).unwrap(),
            &mut |_, _, _| {},
        )
        .unwrap();
        assert!(s.converged, "{}", s.stop);
        assert!(
            (s.z[0] - 2.5).abs() < 1e-4 && (s.z[1] - 1.3).abs() < 1e-4,
            "{:?}",
            s.z
        );
        let bounded = Problem {
            upper_z: vec![2.0, 10.0],
            ..problem
        };
        let s = fit(
            &bounded,
            vec![1.0, 0.5],
            one(&[1.0, 0.5]).unwrap(),
            &mut |_, _, _| {},
        )
        .unwrap();
        assert_eq!(s.z[0], 2.0);
    }
}
