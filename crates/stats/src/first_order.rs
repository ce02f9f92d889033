//! First-order (Sobol') sensitivity indices from given data:
//! `S_i = Var(E[Y | X_i]) / Var(Y)`, estimated from the runs as they are (no
//! special design), following Plischke, Borgonovo and Smith (2013), "Global
//! sensitivity measures from given data", EJOR 226:536-550: the runs are
//! split into classes of equal count by the rank of `X_i`, `E[Y | X_i]` is
//! each class's mean, and the index is the between-class share of the sum
//! of squares, the correlation ratio
//!
//! ```text
//! eta^2 = SS_between / SS_total = sum_c n_c (mean_c - mean)^2 / sum_r (y_r - mean)^2
//! ```
//!
//! - **Classes**: `floor(sqrt(n))` classes of (nearly) equal count, never
//!   splitting runs of equal `X_i` (a boundary moves past ties); an input
//!   with no more distinct values than that (a grid's levels, a list of
//!   choices, a text key) gets one class per value, so `E[Y | X_i = x]` is
//!   conditioned exactly.
//! - **Bias**: with `M` classes of noisy means, `eta^2` is biased upwards: an
//!   input without effect gets `(M - 1) / (n - 1)` on average. Kelley's
//!   (1935) correction, "An unbiased correlation ratio measure", PNAS
//!   21:554-559, removes it:
//!   `epsilon^2 = 1 - (n - 1) / (n - M) * SS_within / SS_total`
//!   (it can be slightly negative for an input without effect). A
//!   balanced full-factorial grid has no such noise (each level's mean is
//!   exact over the grid), so there `eta^2` is the index itself: the main
//!   effect's share of the grid's variance. The other bias, that a class
//!   averages `E[Y | X_i]` over its width, is `-S_i / M^2` for a linear
//!   effect of a uniform input and is not corrected.
//! - **Where the design does not allow it**: the index is a share of
//!   `Var(Y)` only for independent inputs; [`crate::sensitivity`] notes
//!   where the varied inputs are correlated beyond sampling noise.

/// How the index was estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Estimator {
    /// `eta^2` of one class per level of a balanced full-factorial grid.
    Grid,
    /// Kelley's `epsilon^2` of equal-count classes (or one per value).
    Sample,
}

impl Estimator {
    /// Its name in the sensitivity table.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Grid => "grid main effect (eta^2)",
            Estimator::Sample => "given data, equal-count classes, Kelley-corrected (epsilon^2)",
        }
    }
}

/// A first-order index and how it came about.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstOrder {
    /// Classes used (`M`).
    pub classes: usize,
    /// The correlation ratio `eta^2` (uncorrected).
    pub eta2: f64,
    /// The index: `eta^2` on a grid, Kelley's `epsilon^2` otherwise.
    pub index: f64,
}

/// Why there is no index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NoIndex {
    /// The input takes one value.
    OneClass,
    /// The output does not vary.
    ConstantOutput,
    /// Fewer than two runs per class on average.
    TooFewRuns {
        /// Runs.
        n: usize,
        /// Classes.
        classes: usize,
    },
}

impl std::fmt::Display for NoIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoIndex::OneClass => write!(f, "the input takes one value"),
            NoIndex::ConstantOutput => write!(f, "the output does not vary"),
            NoIndex::TooFewRuns { n, classes } => {
                write!(f, "{n} runs in {classes} classes: fewer than 2 per class")
            }
        }
    }
}

/// The default number of classes for `n` runs: `floor(sqrt(n))`, at least 1.
pub fn class_count(n: usize) -> usize {
    ((n as f64).sqrt().floor() as usize).max(1)
}

/// The classes of `x` (indices into it): one per distinct value if there are
/// at most `m`, else `m` of nearly equal count by rank, ties never split.
pub fn classes(x: &[f64], m: usize) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut distinct = 0;
    for (i, &k) in order.iter().enumerate() {
        if i == 0 || x[k] != x[order[i - 1]] {
            distinct += 1;
        }
    }
    let n = order.len();
    let mut out: Vec<Vec<usize>> = Vec::new();
    if distinct <= m {
        for (i, &k) in order.iter().enumerate() {
            if i == 0 || x[k] != x[order[i - 1]] {
                out.push(Vec::new());
            }
            if let Some(c) = out.last_mut() {
                c.push(k);
            }
        }
        return out;
    }
    let mut start = 0;
    for c in 1..=m {
        let mut end = (c * n).div_ceil(m).max(start);
        if c == m {
            end = n;
        }
        // move the boundary past runs equal to the last one taken
        while end < n && end > 0 && x[order[end]] == x[order[end - 1]] {
            end += 1;
        }
        if end > start {
            out.push(order[start..end].to_vec());
        }
        start = end;
        if start >= n {
            break;
        }
    }
    out
}

/// The first-order index of `y` on the classes given (`grid`: whether they
/// are the levels of a balanced full-factorial grid).
pub fn first_order(y: &[f64], classes: &[Vec<usize>], grid: bool) -> Result<FirstOrder, NoIndex> {
    let m = classes.len();
    let n: usize = classes.iter().map(Vec::len).sum();
    if m < 2 {
        return Err(NoIndex::OneClass);
    }
    if n < 2 * m {
        return Err(NoIndex::TooFewRuns { n, classes: m });
    }
    let mean = classes.iter().flatten().map(|&i| y[i]).sum::<f64>() / n as f64;
    let total: f64 = classes
        .iter()
        .flatten()
        .map(|&i| (y[i] - mean) * (y[i] - mean))
        .sum();
    if total.is_nan() || total <= 0.0 {
        return Err(NoIndex::ConstantOutput);
    }
    let mut within = 0.0;
    for c in classes {
        let cm = c.iter().map(|&i| y[i]).sum::<f64>() / c.len() as f64;
        within += c.iter().map(|&i| (y[i] - cm) * (y[i] - cm)).sum::<f64>();
    }
    let eta2 = (1.0 - within / total).clamp(0.0, 1.0);
    let index = if grid {
        eta2
    } else {
        (1.0 - (n - 1) as f64 / (n - m) as f64 * within / total).min(1.0)
    };
    Ok(FirstOrder {
        classes: m,
        eta2,
        index,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use railvti_core::random::Uniforms;

    fn index_of(x: &[f64], y: &[f64]) -> FirstOrder {
        first_order(y, &classes(x, class_count(x.len())), false).unwrap()
    }

    #[test]
    fn classes_have_equal_counts_and_keep_ties_together() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let c = classes(&x, 3);
        let sizes: Vec<usize> = c.iter().map(Vec::len).collect();
        assert_eq!(sizes, [4, 3, 3]);
        // ties across a boundary stay in one class
        let x = [1.0, 1.0, 1.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let c = classes(&x, 3);
        assert_eq!(c[0], [0, 1, 2, 3]);
        assert!(c.iter().all(|c| !c.is_empty()));
        assert_eq!(c.iter().map(Vec::len).sum::<usize>(), x.len());
        // few distinct values: one class per value
        let x = [2.0, 1.0, 2.0, 1.0, 3.0];
        assert_eq!(classes(&x, 3), [vec![1, 3], vec![0, 2], vec![4]]);
    }

    #[test]
    fn y_is_x1_plus_half_x2_gives_0_8_and_0_2() {
        // Y = X1 + 0.5 X2, X1 and X2 independent uniforms on 0..1:
        // Var(E[Y|X1]) = 1/12, Var(E[Y|X2]) = 0.25/12, Var(Y) = 1.25/12, so
        // S1 = 0.8 and S2 = 0.2; a third, unused input has S3 = 0.
        // 60 samples of n = 1000 (31 classes): the estimates' mean against the
        // closed form within 3 standard errors of that mean plus the
        // smoothing bias S/M^2, and each estimate within 4 of its sd.
        let (n, reps) = (1000, 60);
        let mut u = Uniforms::new(31);
        let mut est = [Vec::new(), Vec::new(), Vec::new()];
        let mut raw_dummy = Vec::new();
        for _ in 0..reps {
            let x1: Vec<f64> = (0..n).map(|_| u.next_open01()).collect();
            let x2: Vec<f64> = (0..n).map(|_| u.next_open01()).collect();
            let x3: Vec<f64> = (0..n).map(|_| u.next_open01()).collect();
            let y: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| a + 0.5 * b).collect();
            est[0].push(index_of(&x1, &y).index);
            est[1].push(index_of(&x2, &y).index);
            let dummy = index_of(&x3, &y);
            est[2].push(dummy.index);
            raw_dummy.push(dummy.eta2);
        }
        let m = class_count(n) as f64;
        for (i, want) in [0.8, 0.2, 0.0].into_iter().enumerate() {
            let e = &est[i];
            let mean = e.iter().sum::<f64>() / reps as f64;
            let sd = (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (reps - 1) as f64).sqrt();
            let se = sd / (reps as f64).sqrt();
            println!(
                "S{} = {mean:.4} (closed form {want}), sd of one estimate {sd:.4}",
                i + 1
            );
            assert!(
                (mean - want).abs() < 3.0 * se + want / (m * m),
                "S{}: {mean} vs {want} (se {se})",
                i + 1
            );
            assert!(
                e.iter()
                    .all(|v| (v - want).abs() < 4.0 * sd + want / (m * m))
            );
        }
        // without the correction the unused input gets (M - 1) / (n - 1)
        let raw = raw_dummy.iter().sum::<f64>() / reps as f64;
        let expected = (m - 1.0) / (n as f64 - 1.0);
        println!("uncorrected eta^2 of the unused input: {raw:.4} ((M-1)/(n-1) = {expected:.4})");
        assert!((raw - expected).abs() < 0.2 * expected);
    }

    #[test]
    fn a_balanced_grid_gives_its_exact_main_effects() {
        // Y = a_i + b_j on a 3 x 4 grid, twice over: Var over the grid of the
        // a's (levels 0, 1, 2: 2/3) and the b's (0, 2, 4, 6: 5), no interaction.
        let (a, b) = ([0.0, 1.0, 2.0], [0.0, 2.0, 4.0, 6.0]);
        let (mut x1, mut x2, mut y) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..2 {
            for &ai in &a {
                for &bj in &b {
                    x1.push(ai);
                    x2.push(bj);
                    y.push(ai + bj);
                }
            }
        }
        let s1 = first_order(&y, &classes(&x1, 3), true).unwrap();
        let s2 = first_order(&y, &classes(&x2, 4), true).unwrap();
        let (v1, v2) = (2.0 / 3.0, 5.0);
        assert!((s1.index - v1 / (v1 + v2)).abs() < 1e-12);
        assert!((s2.index - v2 / (v1 + v2)).abs() < 1e-12);
        assert_eq!(s1.classes, 3);
    }

    #[test]
    fn designs_without_an_index_say_why() {
        let y = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(
            first_order(&y, &classes(&[1.0; 4], 2), false),
            Err(NoIndex::OneClass)
        );
        assert_eq!(
            first_order(&[5.0; 4], &classes(&[1.0, 2.0, 1.0, 2.0], 2), false),
            Err(NoIndex::ConstantOutput)
        );
        assert_eq!(
            first_order(&y, &classes(&[1.0, 2.0, 3.0, 4.0], 3), false),
            Err(NoIndex::TooFewRuns { n: 4, classes: 3 })
        );
    }
}
