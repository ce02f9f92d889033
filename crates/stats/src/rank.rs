//! Spearman's rank correlation: Pearson's correlation of the ranks, ties
//! given the average of the ranks they span (so a monotone transform of
//! either variable leaves it unchanged, and ties need no special formula).

/// The ranks of `xs` (1-based), ties by their average rank.
pub fn average_ranks(xs: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..xs.len()).collect();
    order.sort_by(|&a, &b| xs[a].total_cmp(&xs[b]));
    let mut ranks = vec![0.0; xs.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i + 1;
        while j < order.len() && xs[order[j]] == xs[order[i]] {
            j += 1;
        }
        // positions i..j (0-based) hold ranks i+1..=j: their mean
        let r = (i + 1 + j) as f64 / 2.0;
        for &k in &order[i..j] {
            ranks[k] = r;
        }
        i = j;
    }
    ranks
}

/// Pearson's correlation of `a` and `b` (equal lengths); `None` if either
/// is constant or there are fewer than 2 pairs.
pub fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len().min(b.len());
    if n < 2 {
        return None;
    }
    let ma = a[..n].iter().sum::<f64>() / n as f64;
    let mb = b[..n].iter().sum::<f64>() / n as f64;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a[..n].iter().zip(&b[..n]) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    (saa > 0.0 && sbb > 0.0).then(|| (sab / (saa * sbb).sqrt()).clamp(-1.0, 1.0))
}

/// Spearman's rho of the pairs `(x[i], y[i])`; `None` if either is constant
/// or there are fewer than 3 pairs.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() < 3 || x.len() != y.len() {
        return None;
    }
    pearson(&average_ranks(x), &average_ranks(y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use railvti_core::random::Uniforms;

    #[test]
    fn ties_share_their_average_rank() {
        assert_eq!(
            average_ranks(&[10.0, 20.0, 10.0, 30.0, 20.0, 20.0]),
            [1.5, 4.0, 1.5, 6.0, 4.0, 4.0]
        );
    }

    #[test]
    fn a_monotone_transform_has_rho_one() {
        let mut u = Uniforms::new(7);
        let x: Vec<f64> = (0..200).map(|_| u.next_open01()).collect();
        let up: Vec<f64> = x.iter().map(|v| (5.0 * v).exp()).collect();
        let down: Vec<f64> = x.iter().map(|v| -v.powi(3)).collect();
        assert!((spearman(&x, &up).unwrap() - 1.0).abs() < 1e-12);
        assert!((spearman(&x, &down).unwrap() + 1.0).abs() < 1e-12);
        // ties in y (a step function) still give a rank correlation
        let step: Vec<f64> = x.iter().map(|v| (4.0 * v).floor()).collect();
        assert!(spearman(&x, &step).unwrap() > 0.9);
        assert_eq!(spearman(&x, &vec![1.0; x.len()]), None);
        assert_eq!(spearman(&[1.0, 2.0], &[2.0, 1.0]), None);
    }

    #[test]
    fn an_independent_pair_scatters_like_one_over_sqrt_n() {
        // Under independence rho has mean 0 and variance 1 / (n - 1) (exact
        // for ranks without ties): the spread over 400 samples of n = 50
        // against that, within the sampling error of a standard deviation.
        let (n, reps) = (50, 400);
        let mut u = Uniforms::new(2024);
        let rhos: Vec<f64> = (0..reps)
            .map(|_| {
                let x: Vec<f64> = (0..n).map(|_| u.next_open01()).collect();
                let y: Vec<f64> = (0..n).map(|_| u.next_open01()).collect();
                spearman(&x, &y).unwrap()
            })
            .collect();
        let mean = rhos.iter().sum::<f64>() / reps as f64;
        let sd = (rhos.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (reps - 1) as f64).sqrt();
        let want = 1.0 / ((n - 1) as f64).sqrt();
        let inside = rhos
            .iter()
            .filter(|r| r.abs() < 2.0 / (n as f64).sqrt())
            .count();
        println!(
            "rho of independent pairs, n = {n}: mean {mean:.4}, sd {sd:.4} (1/sqrt(n-1) = {want:.4}), \
             {inside} of {reps} within 2/sqrt(n)"
        );
        assert!(mean.abs() < 3.0 * want / (reps as f64).sqrt());
        // the sd of a sample sd is about sd / sqrt(2 (reps - 1))
        assert!((sd - want).abs() < 3.0 * want / (2.0 * (reps - 1) as f64).sqrt());
        // about 95 % (2/sqrt(n) is 1.98 standard deviations)
        assert!((inside as f64 / reps as f64 - 0.95).abs() < 0.035);
    }
}
