//! The smoothness regularisation of a field: rows
//! `sqrt(alpha) (ln p_{j+1} - ln p_j)` over neighbouring sections (a penalty on jumps of the log
//! modulus, so a factor costs the same at 20 and 200 MPa), and the rule
//! choosing the weight `alpha`: generalized cross-validation (Golub, Heath &
//! Wahba 1979) of the problem linearised at each Gauss-Newton iterate
//! (Haber & Oldenburg 2000), minimised over a log grid of weights.

use nalgebra::{DMatrix, DVector};

/// The penalty's rows at scaled point `z` (values `z * scale`) for the
/// field's unknowns `indices` (in chainage order): the residuals `ln p_{j+1}
/// - ln p_j` and their Jacobian in `z` (`q x m`).
pub(crate) fn rows(z: &[f64], scale: &[f64], indices: &[usize]) -> (DVector<f64>, DMatrix<f64>) {
    let q = indices.len().saturating_sub(1);
    let mut r = DVector::zeros(q);
    let mut l = DMatrix::zeros(q, z.len());
    for (k, w) in indices.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let (pa, pb) = (z[a] * scale[a], z[b] * scale[b]);
        r[k] = pb.ln() - pa.ln();
        // d ln p / d z = scale / p = 1 / z
        l[(k, b)] = 1.0 / z[b];
        l[(k, a)] = -1.0 / z[a];
    }
    (r, l)
}

/// The weight minimising the GCV function of the linearised problem
/// `min |r + J d|^2 + alpha |r_l + L d|^2`: `n |r + J d|^2 / (n -
/// tr(A^-1 J^T J))^2`, over `alpha = 10^k tr(J^T J) / tr(L^T L)` for `k`
/// from -8 to 4 in steps of 0.25.
pub(crate) fn gcv_weight(
    jtj: &DMatrix<f64>,
    jtr: &DVector<f64>,
    rtr: f64,
    n: usize,
    r_l: &DVector<f64>,
    l: &DMatrix<f64>,
) -> f64 {
    let ltl = l.transpose() * l;
    let ltr = l.transpose() * r_l;
    let base = jtj.trace() / ltl.trace().max(f64::MIN_POSITIVE);
    let mut best = (f64::INFINITY, 0.0);
    for k in 0..=48 {
        let alpha = base * 10f64.powf(-8.0 + 0.25 * k as f64);
        let a = jtj + &ltl * alpha;
        let Some(chol) = a.clone().cholesky() else {
            continue;
        };
        let d = -chol.solve(&(jtr + &ltr * alpha));
        // |r + J d|^2 = r'r + 2 d'J'r + d'J'J d
        let fit = rtr + 2.0 * d.dot(jtr) + d.dot(&(jtj * &d));
        let trace = chol.solve(jtj).trace();
        let dof = n as f64 - trace;
        if dof <= 0.0 {
            continue;
        }
        let g = n as f64 * fit.max(0.0) / (dof * dof);
        if g < best.0 {
            best = (g, alpha);
        }
    }
    best.1
}
