//! A probability estimated by a share of runs, `k` of `n`, with its Wilson
//! score interval (Wilson 1927): the interval of every `p` that a two-sided
//! normal score test at the 95 % level would not reject,
//!
//! ```text
//! centre = (p + z^2 / 2n) / (1 + z^2 / n)
//! half   = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / 4n^2)
//! ```
//!
//! with `p = k / n` and `z = 1.959964` (the normal's 97.5 % quantile). Unlike
//! the normal (Wald) interval it stays inside `0..=1` and is not empty at
//! `k = 0` (then `0 ..= z^2 / (n + z^2)`) or `k = n`, which is the case that
//! matters for rare exceedances.

/// The normal's 97.5 % quantile: the score of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// A share of runs and its interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proportion {
    /// Runs counted (`k`).
    pub k: usize,
    /// Runs with a value (`n`).
    pub n: usize,
    /// `k / n`.
    pub p: f64,
    /// The Wilson interval's lower end.
    pub lo: f64,
    /// The Wilson interval's upper end.
    pub hi: f64,
}

impl Proportion {
    /// `k` of `n` with its Wilson interval at score `z`; `None` for `n = 0`.
    pub fn wilson(k: usize, n: usize, z: f64) -> Option<Self> {
        if n == 0 || k > n {
            return None;
        }
        let nf = n as f64;
        let p = k as f64 / nf;
        let z2 = z * z;
        let d = 1.0 + z2 / nf;
        let centre = (p + z2 / (2.0 * nf)) / d;
        let half = z / d * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
        // exact ends where the formula's rounding would leave a hair
        let lo = if k == 0 {
            0.0
        } else {
            (centre - half).max(0.0)
        };
        let hi = if k == n {
            1.0
        } else {
            (centre + half).min(1.0)
        };
        Some(Self { k, n, p, lo, hi })
    }

    /// `k` of `n` with the 95 % Wilson interval.
    pub fn wilson95(k: usize, n: usize) -> Option<Self> {
        Self::wilson(k, n, Z95)
    }

    /// The interval's width.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(p: Proportion, lo: f64, hi: f64) {
        assert!(
            (p.lo - lo).abs() < 5e-5 && (p.hi - hi).abs() < 5e-5,
            "{p:?} vs {lo}..{hi}"
        );
    }

    #[test]
    fn wilson_intervals_are_the_published_ones() {
        // Newcombe (1998), "Two-sided confidence intervals for the single
        // proportion", Statistics in Medicine 17:857-872: its four worked
        // examples, method 3 (the score interval without continuity correction).
        close(Proportion::wilson95(81, 263).unwrap(), 0.2553, 0.3662);
        close(Proportion::wilson95(15, 148).unwrap(), 0.0624, 0.1605);
        close(Proportion::wilson95(0, 20).unwrap(), 0.0, 0.1611);
        close(Proportion::wilson95(1, 29).unwrap(), 0.0061, 0.1718);
        // k = 0: exactly 0 .. z^2 / (n + z^2); k = n mirrors it
        let zero = Proportion::wilson95(0, 50).unwrap();
        assert_eq!(zero.lo, 0.0);
        assert!((zero.hi - Z95 * Z95 / (50.0 + Z95 * Z95)).abs() < 1e-15);
        let all = Proportion::wilson95(50, 50).unwrap();
        assert_eq!(all.hi, 1.0);
        assert!((all.lo - (1.0 - zero.hi)).abs() < 1e-15);
        assert!(Proportion::wilson95(0, 0).is_none());
    }

    #[test]
    fn the_interval_shrinks_like_one_over_sqrt_n() {
        for p in [0.05, 0.3, 0.5] {
            let n = 400;
            let k = (p * n as f64) as usize;
            let w = Proportion::wilson95(k, n).unwrap().width();
            let w4 = Proportion::wilson95(4 * k, 4 * n).unwrap().width();
            let ratio = w / w4;
            // exactly 2 for large n; the z^2/n terms make it a little more
            println!("p = {p}: width at n = {n}: {w:.5}, at 4n: {w4:.5}, ratio {ratio:.4}");
            assert!((ratio - 2.0).abs() < 0.03, "p = {p}: ratio {ratio}");
        }
    }
}
