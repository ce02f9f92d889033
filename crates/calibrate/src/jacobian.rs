//! The Jacobian of the residuals by forward finite differences, the runs in
//! parallel (rayon). A field's sections are coloured (Curtis, Powell & Reid
//! 1974): a datum is moved only by the sections within the vehicle's reach
//! of it, so sections far enough apart are perturbed in one run and each
//! datum's change is given to the one section of the run within its reach;
//! beyond that reach the derivative is taken as zero. A field of S sections
//! thus costs a few runs per Jacobian instead of S.

use railvti_core::solver::AUTO_LANES;
use rayon::prelude::*;

/// Relative finite-difference step, of the parameter's scale.
pub(crate) const STEP: f64 = 1e-3;

/// How one unknown is perturbed: its scaled value's step and, for a field's
/// section, the data (by index range) it can move.
#[derive(Clone, Debug)]
pub(crate) struct Column {
    /// The data rows this unknown can move (`None`: all).
    pub rows: Option<std::ops::Range<usize>>,
}

/// Groups of unknowns perturbed together: unknowns whose row ranges do not
/// overlap share a run (greedily, in order); an unknown moving every row is
/// alone.
pub(crate) fn colour(columns: &[Column]) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (j, c) in columns.iter().enumerate() {
        let Some(rows) = &c.rows else {
            groups.push(vec![j]);
            continue;
        };
        let fits = groups.iter_mut().find(|g| {
            g.iter().all(|&k| match &columns[k].rows {
                Some(r) => r.end <= rows.start || rows.end <= r.start,
                None => false,
            })
        });
        match fits {
            Some(g) => g.push(j),
            None => groups.push(vec![j]),
        }
    }
    groups
}

/// The residuals at `points` (each a point of values) by `eval`, which
/// takes a batch of points and steps their runs together: the points are
/// split over the worker threads first (so no core waits), in batches of
/// at most [`AUTO_LANES`].
pub(crate) fn evaluate<E, F>(eval: &F, points: &[Vec<f64>]) -> Vec<Result<Vec<f64>, E>>
where
    F: Fn(&[Vec<f64>]) -> Vec<Result<Vec<f64>, E>> + Sync,
    E: Send,
{
    let lanes = points
        .len()
        .div_ceil(rayon::current_num_threads().max(1))
        .clamp(1, AUTO_LANES);
    let batches: Vec<Vec<Result<Vec<f64>, E>>> = points.par_chunks(lanes).map(eval).collect();
    batches.into_iter().flatten().collect()
}

/// The Jacobian `d r_i / d z_j` (row-major, `n x m`) at scaled point `z`
/// (values `z * scale`), whose residuals are `r0`; `eval` gives the
/// residuals at a batch of points of values ([`evaluate`]). Returns the
/// Jacobian and the runs made, or the first failed run's error.
pub(crate) fn jacobian<E, F>(
    z: &[f64],
    scale: &[f64],
    upper_z: &[f64],
    r0: &[f64],
    columns: &[Column],
    groups: &[Vec<usize>],
    eval: &F,
) -> Result<(Vec<f64>, usize), E>
where
    F: Fn(&[Vec<f64>]) -> Vec<Result<Vec<f64>, E>> + Sync,
    E: Send,
{
    let (n, m) = (r0.len(), z.len());
    // forward steps, backward where the upper bound is too close
    let h: Vec<f64> = (0..m)
        .map(|j| {
            if z[j] + STEP <= upper_z[j] {
                STEP
            } else {
                -STEP
            }
        })
        .collect();
    let points: Vec<Vec<f64>> = groups
        .iter()
        .map(|g| {
            let mut p: Vec<f64> = z.iter().zip(scale).map(|(z, s)| z * s).collect();
            for &j in g {
                p[j] = (z[j] + h[j]) * scale[j];
            }
            p
        })
        .collect();
    let runs = evaluate(eval, &points);
    let mut jac = vec![0.0; n * m];
    for (g, r) in groups.iter().zip(runs) {
        let r = r?;
        for &j in g {
            let rows = columns[j].rows.clone().unwrap_or(0..n);
            for i in rows {
                jac[i * m + j] = (r[i] - r0[i]) / h[j];
            }
        }
    }
    Ok((jac, groups.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_apart_share_a_run_and_scalars_run_alone() {
        let c = |r: Option<std::ops::Range<usize>>| Column { rows: r };
        let cols = [
            c(Some(0..10)),
            c(Some(5..20)),
            c(Some(15..30)),
            c(Some(25..40)),
            c(None),
        ];
        assert_eq!(colour(&cols), vec![vec![0, 2], vec![1, 3], vec![4]]);
    }

    #[test]
    fn coloured_differences_equal_one_at_a_time_for_local_responses() {
        // r_i = sum_j (i in rows_j) z_j^2 * i: each datum moved by one unknown
        let rows = [0..3, 3..6, 6..9];
        let cols: Vec<Column> = rows
            .iter()
            .map(|r| Column {
                rows: Some(r.clone()),
            })
            .collect();
        let one = |p: &[f64]| -> Result<Vec<f64>, ()> {
            Ok((0..9).map(|i| p[i / 3] * p[i / 3] * i as f64).collect())
        };
        let eval = |ps: &[Vec<f64>]| ps.iter().map(|p| one(p)).collect::<Vec<_>>();
        let z = [1.0, 2.0, 3.0];
        let s = [1.0, 1.0, 1.0];
        let r0 = one(&z).unwrap();
        let up = [f64::INFINITY; 3];
        let (coloured, runs) = jacobian(&z, &s, &up, &r0, &cols, &colour(&cols), &eval).unwrap();
        assert_eq!(runs, 1);
        let alone: Vec<Vec<usize>> = (0..3).map(|j| vec![j]).collect();
        let (single, runs) = jacobian(&z, &s, &up, &r0, &cols, &alone, &eval).unwrap();
        assert_eq!(runs, 3);
        for (a, b) in coloured.iter().zip(&single) {
            assert!((a - b).abs() < 1e-12);
        }
        // d/dz (z^2 i) = 2 z i within the step's error
        assert!((coloured[4 * 3 + 1] - 2.0 * 2.0 * 4.0).abs() < 1e-2);
    }
}
