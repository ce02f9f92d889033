//! The parameters' uncertainty at the solution, from the Jacobian there:
//! the covariance `s^2 A^+ J^T J A^+` with `A = J^T J + alpha L^T L` (the
//! normal matrix, `J^T J` without a field's regularisation, when it is `s^2
//! (J^T J)^+`), `s^2` the residual variance over `n - tr(A^+ J^T J)` degrees
//! of freedom; standard errors, 95 % intervals (Student's t) and
//! correlations. A direction the data do not see (an eigenvalue of the
//! normal matrix, its diagonal scaled to one, below 1e-10 of the largest)
//! has no finite variance: a parameter in it has no standard error.

use nalgebra::{DMatrix, SymmetricEigen};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Relative eigenvalue below which a direction is unseen.
const UNSEEN: f64 = 1e-10;

/// The uncertainty of the scaled unknowns.
#[derive(Clone, Debug)]
pub(crate) struct Uncertainty {
    /// Standard errors (scaled units), `None` where the data do not see it.
    pub std_error: Vec<Option<f64>>,
    /// Correlations, `None` where either has no standard error.
    pub correlation: Vec<Vec<Option<f64>>>,
    /// The 97.5 % quantile of Student's t at the degrees of freedom.
    pub t975: f64,
    /// The residual standard deviation (data units).
    pub sigma: f64,
    /// Degrees of freedom, `n - tr(A^+ J^T J)`.
    pub dof: f64,
}

/// From the Jacobian `jtj = J^T J`, the normal matrix `a` and the data's
/// residual sum of squares over `n` data.
pub(crate) fn uncertainty(jtj: &DMatrix<f64>, a: &DMatrix<f64>, rss: f64, n: usize) -> Uncertainty {
    let m = a.nrows();
    let d: Vec<f64> = (0..m).map(|j| a[(j, j)].max(0.0).sqrt()).collect();
    let mut scaled = a.clone();
    for i in 0..m {
        for j in 0..m {
            let dd = d[i] * d[j];
            scaled[(i, j)] = if dd > 0.0 { a[(i, j)] / dd } else { 0.0 };
        }
    }
    let eig = SymmetricEigen::new(scaled);
    let largest = eig.eigenvalues.iter().cloned().fold(0.0, f64::max);
    // pseudo-inverse of the scaled matrix, and each unknown's weight in the
    // unseen directions
    let mut inv = DMatrix::zeros(m, m);
    let mut unseen = vec![0.0; m];
    for k in 0..m {
        let lambda = eig.eigenvalues[k];
        let v = eig.eigenvectors.column(k);
        if lambda > UNSEEN * largest {
            inv += v * v.transpose() / lambda;
        } else {
            for j in 0..m {
                unseen[j] += v[j] * v[j];
            }
        }
    }
    // back to the unknowns: A^+ = D^-1 inv D^-1
    for i in 0..m {
        for j in 0..m {
            let dd = d[i] * d[j];
            inv[(i, j)] = if dd > 0.0 { inv[(i, j)] / dd } else { 0.0 };
        }
    }
    let influence = &inv * jtj;
    let dof = (n as f64 - influence.trace()).max(1.0);
    let sigma2 = rss / dof;
    let cov = &influence * &inv * sigma2;
    let seen = |j: usize| d[j] > 0.0 && unseen[j] < 1e-6;
    let std_error: Vec<Option<f64>> = (0..m)
        .map(|j| seen(j).then(|| cov[(j, j)].max(0.0).sqrt()))
        .collect();
    let correlation = (0..m)
        .map(|i| {
            (0..m)
                .map(|j| match (std_error[i], std_error[j]) {
                    (Some(a), Some(b)) if a > 0.0 && b > 0.0 => {
                        Some((cov[(i, j)] / (a * b)).clamp(-1.0, 1.0))
                    }
                    _ => None,
                })
                .collect()
        })
        .collect();
    let t975 = StudentsT::new(0.0, 1.0, dof)
        .map(|t| t.inverse_cdf(0.975))
        .unwrap_or(1.959_963_984_540_054);
    Uncertainty {
        std_error,
        correlation,
        t975,
        sigma: sigma2.sqrt(),
        dof,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_fit_matches_the_textbook_errors() {
        // y = a + b x, x = 0..9: var(b) = s^2 / Sxx, var(a) = s^2 (1/n + xbar^2/Sxx)
        let n = 10;
        let j = DMatrix::from_fn(n, 2, |i, k| if k == 0 { 1.0 } else { i as f64 });
        let jtj = j.transpose() * &j;
        let rss = 8.0;
        let u = uncertainty(&jtj, &jtj, rss, n);
        let s2 = rss / 8.0;
        let sxx: f64 = (0..n).map(|i| (i as f64 - 4.5).powi(2)).sum();
        assert!((u.std_error[1].unwrap() - (s2 / sxx).sqrt()).abs() < 1e-12);
        let va = s2 * (1.0 / n as f64 + 4.5 * 4.5 / sxx);
        assert!((u.std_error[0].unwrap() - va.sqrt()).abs() < 1e-12);
        assert!((u.dof - 8.0).abs() < 1e-12);
        assert!((u.t975 - 2.306_004_135).abs() < 1e-6);
    }

    #[test]
    fn an_unseen_unknown_has_no_standard_error() {
        let j = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 2.0, 0.0, 3.0, 0.0]);
        let jtj = j.transpose() * &j;
        let u = uncertainty(&jtj, &jtj, 1.0, 3);
        assert!(u.std_error[0].is_some());
        assert!(u.std_error[1].is_none());
        // two unknowns that only their sum moves: both unseen
        let j = DMatrix::from_row_slice(3, 2, &[1.0, 1.0, 2.0, 2.0, 3.0, 3.0]);
        let jtj = j.transpose() * &j;
        let u = uncertainty(&jtj, &jtj, 1.0, 3);
        assert!(u.std_error.iter().all(Option::is_none));
    }
}
