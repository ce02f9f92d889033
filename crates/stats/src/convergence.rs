//! How each estimate converged with the number of runs: the estimates of
//! the first `k` runs in run order, for `k` = 10, 20, 50, 100, 200, 500,
//! ... below the number of runs, and all of them (the `convergence` table).
//!
//! Columns: `output`, `statistic` (`mean`, `sd`, `q05`, `q50`, `q95`,
//! `q99`, `p_exceed`), `threshold` (for `p_exceed`, else null), `runs`
//! (`k`), `n` (of them, runs with a value), `value`, `lo95` and `hi95` (the
//! mean's Student t interval, the exceedance's Wilson interval; null for
//! the others).

use railvti_log::tables::{Cell, Table};

use super::describe::{QUANTILES, describe};
use super::outputs::exceeding;
use super::sample::Sample;
use super::threshold::Threshold;

/// The numbers of runs at which the estimates are taken: 10, 20, 50, 100,
/// ... below `n`, then `n` (just `n` below 10).
pub fn checkpoints(n: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut decade = 10;
    'outer: loop {
        for m in [1, 2, 5] {
            let k = m * decade;
            if k >= n {
                break 'outer;
            }
            out.push(k);
        }
        decade *= 10;
    }
    if n > 0 {
        out.push(n);
    }
    out
}

/// One estimate after the first `runs` runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The output.
    pub output: String,
    /// `mean`, `sd`, `q05`, ..., `p_exceed`.
    pub statistic: &'static str,
    /// The threshold of a `p_exceed`.
    pub threshold: Option<f64>,
    /// The first `runs` runs.
    pub runs: usize,
    /// Of them, runs with a value.
    pub n: usize,
    /// The estimate.
    pub value: Option<f64>,
    /// Its 95 % interval, where it has one.
    pub interval: Option<(f64, f64)>,
}

/// The statistic of an exceedance probability.
pub const P_EXCEED: &str = "p_exceed";

/// The convergence of every output's estimates.
pub fn convergence(s: &Sample, thresholds: &[Threshold]) -> Vec<Step> {
    let ks = checkpoints(s.files.len());
    let mut out = Vec::new();
    for c in &s.outputs {
        let applying: Vec<&Threshold> = thresholds
            .iter()
            .filter(|t| t.applies_to(&c.name))
            .collect();
        for &k in &ks {
            let v: Vec<f64> = c.values[..k]
                .iter()
                .flatten()
                .copied()
                .filter(|v| v.is_finite())
                .collect();
            let d = describe(&v);
            let step = |statistic, value, interval| Step {
                output: c.name.clone(),
                statistic,
                threshold: None,
                runs: k,
                n: v.len(),
                value,
                interval,
            };
            out.push(step(
                "mean",
                d.as_ref().map(|d| d.mean),
                d.as_ref().and_then(|d| d.mean_interval),
            ));
            out.push(step("sd", d.as_ref().and_then(|d| d.sd), None));
            for (i, (name, _)) in QUANTILES.iter().enumerate() {
                out.push(step(name, d.as_ref().map(|d| d.quantiles[i]), None));
            }
            for t in &applying {
                let p = exceeding(&v, t.value);
                out.push(Step {
                    threshold: Some(t.value),
                    ..step(P_EXCEED, p.map(|p| p.p), p.map(|p| (p.lo, p.hi)))
                });
            }
        }
    }
    out
}

/// The `convergence` table.
pub fn convergence_table(steps: &[Step]) -> Table {
    let mut t = crate::builder(&[
        "output",
        "statistic",
        "threshold",
        "runs",
        "n",
        "value",
        "lo95",
        "hi95",
    ]);
    let num = |v: Option<f64>| v.map_or(Cell::Null, Cell::Float);
    for s in steps {
        t.set("output", Cell::Str(s.output.as_str().into()));
        t.set("statistic", Cell::Str(s.statistic.into()));
        t.set("threshold", num(s.threshold));
        t.set("runs", Cell::Int(s.runs as i64));
        t.set("n", Cell::Int(s.n as i64));
        t.set("value", num(s.value));
        t.set("lo95", num(s.interval.map(|i| i.0)));
        t.set("hi95", num(s.interval.map(|i| i.1)));
        t.end_row();
    }
    t.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Column;
    use railvti_core::random::{Uniforms, standard_normal_quantile};

    #[test]
    fn checkpoints_are_1_2_5_decades_then_all() {
        assert_eq!(checkpoints(7), [7]);
        assert_eq!(checkpoints(10), [10]);
        assert_eq!(checkpoints(11), [10, 11]);
        assert_eq!(checkpoints(250), [10, 20, 50, 100, 200, 250]);
        assert_eq!(checkpoints(1000), [10, 20, 50, 100, 200, 500, 1000]);
        assert!(checkpoints(0).is_empty());
    }

    #[test]
    fn the_estimates_close_in_like_one_over_sqrt_n() {
        // 100 samples of 2000 normal values, mean 10, sd 2; P(Y > 12) =
        // 1 - Phi(1) = 0.158655. The 95 % intervals after 500 and after 2000
        // runs: the estimates within 4.5 standard errors of the truth, and the
        // width shrinking like 1 / sqrt(n) (4x the runs, half the width: the
        // mean ratio over the samples within 0.04 of 2).
        let t: Threshold = "y=12".parse().unwrap();
        let mut u = Uniforms::new(99);
        let reps = 100;
        let mut ratios = [0.0; 2];
        for _ in 0..reps {
            let values: Vec<Option<f64>> = (0..2000)
                .map(|_| Some(10.0 + 2.0 * standard_normal_quantile(u.next_open01())))
                .collect();
            let s = Sample {
                files: vec![String::new(); values.len()],
                outputs: vec![Column {
                    name: "y".into(),
                    values,
                    categories: None,
                }],
                ..Default::default()
            };
            let steps = convergence(&s, std::slice::from_ref(&t));
            let at = |stat: &str, k: usize| {
                steps
                    .iter()
                    .find(|s| s.statistic == stat && s.runs == k)
                    .unwrap()
                    .clone()
            };
            for (i, (stat, truth)) in [("mean", 10.0), (P_EXCEED, 0.158_655)]
                .into_iter()
                .enumerate()
            {
                let [w500, w2000] = [500, 2000].map(|k| {
                    let s = at(stat, k);
                    let (lo, hi) = s.interval.unwrap();
                    let off = (s.value.unwrap() - truth).abs();
                    assert!(
                        off < 1.15 * (hi - lo),
                        "{stat} at {k}: {:?} vs {truth}",
                        s.value
                    );
                    hi - lo
                });
                ratios[i] += w500 / w2000 / reps as f64;
            }
            assert_eq!(at("q50", 10).n, 10);
        }
        println!(
            "95 % width after 500 runs / after 2000, mean of {reps} samples: mean {:.4}, p_exceed {:.4}",
            ratios[0], ratios[1]
        );
        for r in ratios {
            assert!((r - 2.0).abs() < 0.04, "{r}");
        }
    }
}
