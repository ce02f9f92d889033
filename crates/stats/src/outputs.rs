//! Per output: its statistics over the runs (the `stats` table) and, per
//! threshold that applies to it, the probability of exceeding it (the
//! `exceedance` table).
//!
//! `stats`: `output`, `n` (runs with a value), `missing` (runs without),
//! `mean`, `sd` (divisor n - 1), `se_mean` (`sd / sqrt(n)`), `mean_lo95`,
//! `mean_hi95` (Student's t), `min`, `q05`, `q50`, `q95`, `q99` (type 7),
//! `max`. With one value, `sd`, `se_mean` and the interval are null.
//!
//! `exceedance`: `output`, `threshold`, `n`, `exceed` (runs above the
//! threshold, strictly), `p` (`exceed / n`), `p_lo95`, `p_hi95` (Wilson).

use railvti_log::tables::{Cell, Table};

use super::describe::{Describe, QUANTILES, describe};
use super::proportion::Proportion;
use super::sample::{Column, Sample};
use super::threshold::Threshold;

/// One output's statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputStats {
    /// The output.
    pub output: String,
    /// Runs without a value.
    pub missing: usize,
    /// The statistics of the values (`None`: no run has one).
    pub describe: Option<Describe>,
}

/// One output's exceedance of one threshold.
#[derive(Clone, Debug, PartialEq)]
pub struct Exceedance {
    /// The output.
    pub output: String,
    /// The threshold.
    pub threshold: f64,
    /// The share of runs above it (`None`: no run has a value).
    pub share: Option<Proportion>,
}

/// The runs of `c` above `t`, of those with a value.
pub fn exceeding(values: &[f64], t: f64) -> Option<Proportion> {
    let k = values.iter().filter(|v| **v > t).count();
    Proportion::wilson95(k, values.len())
}

/// The statistics of every output of `s`.
pub fn output_stats(s: &Sample) -> Vec<OutputStats> {
    s.outputs
        .iter()
        .map(|c| {
            let (_, v) = c.present();
            OutputStats {
                output: c.name.clone(),
                missing: c.values.len() - v.len(),
                describe: describe(&v),
            }
        })
        .collect()
}

/// Every output's exceedance of every threshold that applies to it.
pub fn exceedances(s: &Sample, thresholds: &[Threshold]) -> Vec<Exceedance> {
    let mut out = Vec::new();
    for t in thresholds {
        for c in s.outputs.iter().filter(|c| t.applies_to(&c.name)) {
            out.push(exceedance(c, t));
        }
    }
    out
}

fn exceedance(c: &Column, t: &Threshold) -> Exceedance {
    let (_, v) = c.present();
    Exceedance {
        output: c.name.clone(),
        threshold: t.value,
        share: exceeding(&v, t.value),
    }
}

fn num(v: Option<f64>) -> Cell {
    v.map_or(Cell::Null, Cell::Float)
}

/// The `stats` table.
pub fn stats_table(stats: &[OutputStats]) -> Table {
    let mut t = crate::builder(&[
        "output",
        "n",
        "missing",
        "mean",
        "sd",
        "se_mean",
        "mean_lo95",
        "mean_hi95",
        "min",
        "q05",
        "q50",
        "q95",
        "q99",
        "max",
    ]);
    for s in stats {
        let d = s.describe.as_ref();
        t.set("output", Cell::Str(s.output.as_str().into()));
        t.set("n", Cell::Int(d.map_or(0, |d| d.n) as i64));
        t.set("missing", Cell::Int(s.missing as i64));
        t.set("mean", num(d.map(|d| d.mean)));
        t.set("sd", num(d.and_then(|d| d.sd)));
        t.set("se_mean", num(d.and_then(|d| d.se_mean)));
        t.set(
            "mean_lo95",
            num(d.and_then(|d| d.mean_interval).map(|i| i.0)),
        );
        t.set(
            "mean_hi95",
            num(d.and_then(|d| d.mean_interval).map(|i| i.1)),
        );
        t.set("min", num(d.map(|d| d.min)));
        for (k, (name, _)) in QUANTILES.iter().enumerate() {
            t.set(name, num(d.map(|d| d.quantiles[k])));
        }
        t.set("max", num(d.map(|d| d.max)));
        t.end_row();
    }
    t.finish()
}

/// The `exceedance` table.
pub fn exceedance_table(rows: &[Exceedance]) -> Table {
    let mut t = crate::builder(&[
        "output",
        "threshold",
        "n",
        "exceed",
        "p",
        "p_lo95",
        "p_hi95",
    ]);
    for e in rows {
        let p = e.share.as_ref();
        t.set("output", Cell::Str(e.output.as_str().into()));
        t.set("threshold", Cell::Float(e.threshold));
        t.set("n", Cell::Int(p.map_or(0, |p| p.n) as i64));
        t.set("exceed", Cell::Int(p.map_or(0, |p| p.k) as i64));
        t.set("p", num(p.map(|p| p.p)));
        t.set("p_lo95", num(p.map(|p| p.lo)));
        t.set("p_hi95", num(p.map(|p| p.hi)));
        t.end_row();
    }
    t.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exceedance_is_the_share_strictly_above() {
        let c = Column {
            name: "f".into(),
            values: vec![Some(1.0), Some(2.0), None, Some(2.0), Some(3.0)],
            categories: None,
        };
        let t: Threshold = "f=2".parse().unwrap();
        let e = exceedance(&c, &t);
        let p = e.share.unwrap();
        assert_eq!((p.k, p.n, p.p), (1, 4, 0.25));
        let s = Sample {
            files: vec!["a".into(); 5],
            outputs: vec![c],
            ..Default::default()
        };
        let st = output_stats(&s);
        assert_eq!(st[0].missing, 1);
        assert_eq!(st[0].describe.as_ref().unwrap().n, 4);
        let table = stats_table(&st);
        assert_eq!(table.rows, 1);
        let names: Vec<&str> = table.names().collect();
        assert_eq!(
            names,
            [
                "output",
                "n",
                "missing",
                "mean",
                "sd",
                "se_mean",
                "mean_lo95",
                "mean_hi95",
                "min",
                "q05",
                "q50",
                "q95",
                "q99",
                "max"
            ]
        );
    }
}
