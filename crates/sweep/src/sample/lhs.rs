//! Latin hypercube points: in every dimension the n points fall one in each
//! of the n equal strata of (0, 1), the strata dealt to the points by a
//! seeded permutation and each point uniform within its stratum.

use railvti_core::random::Uniforms;

/// The coordinates of one dimension of an `n`-point Latin hypercube, from
/// the stream `uniforms`: a Fisher-Yates permutation of the strata (n
/// draws), then the position within each stratum (n draws). Point `i` lies
/// in stratum `floor(u_i n)`, strictly inside (0, 1).
pub(super) fn lhs_dimension(n: usize, uniforms: &mut Uniforms) -> Vec<f64> {
    let mut strata: Vec<usize> = (0..n).collect();
    for k in (1..n).rev() {
        let j = ((uniforms.next_open01() * (k + 1) as f64) as usize).min(k);
        strata.swap(k, j);
    }
    strata
        .into_iter()
        .map(|p| in_stratum(p, n, uniforms.next_open01()))
        .collect()
}

/// `(p + v) / n` for `v` in (0, 1), nudged by whole ulps where rounding
/// would put it on a stratum's edge, so that `floor(u n) == p` always.
fn in_stratum(p: usize, n: usize, v: f64) -> f64 {
    let nf = n as f64;
    let mut u = (p as f64 + v) / nf;
    while (u * nf).floor() as usize > p || u >= 1.0 {
        u = u.next_down();
    }
    while ((u * nf).floor() as usize) < p || u <= 0.0 {
        u = u.next_up();
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_stratum_holds_exactly_one_point() {
        for (n, seed) in [(1, 0), (2, 1), (7, 2), (200, 3), (10_007, 4)] {
            let u = lhs_dimension(n, &mut Uniforms::new(seed));
            let mut count = vec![0; n];
            for &x in &u {
                assert!(x > 0.0 && x < 1.0, "{x}");
                count[(x * n as f64).floor() as usize] += 1;
            }
            assert!(count.iter().all(|&c| c == 1), "n = {n}");
        }
    }

    #[test]
    fn the_edges_of_strata_are_kept() {
        // v next to 1 rounds (p + v) up to p + 1 for large p: nudged back.
        let v = 1.0 - f64::EPSILON / 4.0;
        for (p, n) in [(999_999, 1_000_000), (3, 7), (0, 1)] {
            let u = in_stratum(p, n, v);
            assert_eq!((u * n as f64).floor() as usize, p, "{p}/{n}");
            assert!(u < 1.0);
        }
        assert!(in_stratum(0, 1_000_000, f64::MIN_POSITIVE) > 0.0);
    }

    #[test]
    fn the_permutation_depends_on_the_stream() {
        let a = lhs_dimension(50, &mut Uniforms::new(1));
        let b = lhs_dimension(50, &mut Uniforms::new(2));
        let strata = |u: &[f64]| -> Vec<usize> { u.iter().map(|x| (x * 50.0) as usize).collect() };
        assert_ne!(strata(&a), strata(&b));
        assert_eq!(a, lhs_dimension(50, &mut Uniforms::new(1)));
    }
}
