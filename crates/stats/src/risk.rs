//! Along the line: per chainage bin, the quantiles of each envelope
//! quantity over the runs (the `line_quantiles` table) and the probability
//! that a quantity exceeds a threshold there (the `risk` table, a risk
//! map), from every run's `/line/envelope`.
//!
//! **Bins**: bin `k` of a log's envelope is centred at `k * step_m`, so runs
//! with one step share their bins whatever their length (a bin a run does
//! not reach has no value of it). Runs with different steps, or `--bin-m
//! M`, are put on bins of `M` (bin `j` centred at `j * M`, holding the
//! envelope bins nearest its centre, a tie going to the higher bin): each run's value in a bin is its extreme
//! there (the largest of a maximum, the smallest of a minimum), so a peak is
//! never averaged away. Without `--bin-m`, runs of different steps take the
//! largest step.
//!
//! `line_quantiles`: `quantity`, `chainage_m`, `n` (runs with a value in the
//! bin), `q05`, `q50`, `q95` (type 7). `risk`: `quantity`, `threshold`,
//! `chainage_m`, `n`, `exceed` (runs above the threshold there), `p`,
//! `p_lo95`, `p_hi95` (Wilson).

use std::collections::BTreeMap;

use railvti_log::tables::{Cell, Table};

use super::describe::quantile;
use super::proportion::Proportion;
use super::sample::Column;
use super::threshold::{BadInput, Threshold};

/// The envelope columns of the `line` table (`railvti analyze line`), with
/// how each combines over bins and whether its extreme over the line is an
/// output of its own (the sleepers' pad and ballast forces, which the peaks
/// take from the probes only; the line's largest deflection and contact
/// force are already the peaks'). `railvti-analyze` checks it against its
/// `line` table.
pub const LINE_COLUMNS: [(&str, Extreme, bool); 7] = [
    ("max_rail_deflection_mm", Extreme::Max, false),
    ("min_rail_deflection_mm", Extreme::Min, false),
    ("max_contact_force_kn", Extreme::Max, false),
    ("min_contact_force_kn", Extreme::Min, false),
    ("max_pad_force_kn", Extreme::Max, true),
    ("max_ballast_force_kn", Extreme::Max, true),
    ("support_modulus_mpa", Extreme::Min, false),
];

/// The quantities of [`LINE_COLUMNS`].
pub fn line_quantities() -> Vec<LineQuantity> {
    LINE_COLUMNS
        .iter()
        .map(|&(name, extreme, as_output)| LineQuantity {
            name: name.to_string(),
            extreme,
            as_output,
        })
        .collect()
}

/// Whether a quantity's extreme in a bin is its largest or its smallest value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extreme {
    /// A maximum envelope.
    Max,
    /// A minimum envelope (and the support: its softest value).
    Min,
}

/// An envelope quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct LineQuantity {
    /// Its column (`max_contact_force_kn`).
    pub name: String,
    /// How bins combine.
    pub extreme: Extreme,
    /// Whether its extreme over the line is an output (`line.<name>`), for
    /// the quantities the peaks table does not already hold.
    pub as_output: bool,
}

/// One run's envelope.
#[derive(Clone, Debug, PartialEq)]
pub struct LineRun {
    /// The step between its bins (m).
    pub step_m: f64,
    /// Every bin's chainage (m).
    pub chainage_m: Vec<f64>,
    /// Per quantity (in the order of [`Lines::quantities`]): every bin's value.
    pub values: Vec<Vec<Option<f64>>>,
}

/// The envelopes of the runs of a sample, in run order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Lines {
    /// The quantities.
    pub quantities: Vec<LineQuantity>,
    /// Per run: its envelope (`None`: the log has none).
    pub runs: Vec<Option<LineRun>>,
}

/// The runs' values by bin.
#[derive(Clone, Debug, PartialEq)]
pub struct Binned {
    /// The bins' width (m).
    pub bin_m: f64,
    /// Whether that is the runs' own step (each value a bin of the log).
    pub native: bool,
    /// Every bin's centre (m), ascending.
    pub chainage_m: Vec<f64>,
    /// Per quantity, per bin: the values of the runs that have one.
    pub values: Vec<Vec<Vec<f64>>>,
}

/// The steps of the runs' envelopes, smallest and largest.
pub fn step_range(lines: &Lines) -> Option<(f64, f64)> {
    lines
        .runs
        .iter()
        .flatten()
        .map(|r| r.step_m)
        .filter(|s| s.is_finite() && *s > 0.0)
        .fold(None, |r, s| {
            Some(r.map_or((s, s), |(a, b): (f64, f64)| (a.min(s), b.max(s))))
        })
}

/// Puts every run's envelope on common bins (of `bin_m`, else the runs' step).
pub fn bin(lines: &Lines, bin_m: Option<f64>) -> Result<Binned, BadInput> {
    if let Some(m) = bin_m
        && !(m.is_finite() && m > 0.0)
    {
        return Err(BadInput {
            option: format!("--bin-m {m}"),
            message: "expected a finite bin width > 0 (m)".into(),
        });
    }
    let range = step_range(lines);
    let same = range.is_some_and(|(a, b)| (b - a) <= 1e-9 * b);
    let (width, native) = match (bin_m, range) {
        (Some(m), Some((a, b))) => (m, same && (m - b).abs() <= 1e-9 * b.max(a)),
        (Some(m), None) => (m, false),
        (None, Some((_, b))) => (b, same),
        (None, None) => (1.0, true),
    };
    let q = lines.quantities.len();
    // per bin: the chainage a run gave it first (the runs' own bin centres
    // when native), and the values
    let mut by_bin: BTreeMap<i64, (f64, Vec<Vec<f64>>)> = BTreeMap::new();
    for run in lines.runs.iter().flatten() {
        // this run's extreme per bin and quantity
        let mut mine: BTreeMap<i64, (f64, Vec<Option<f64>>)> = BTreeMap::new();
        for (i, &x) in run.chainage_m.iter().enumerate() {
            let j = (x / width).round() as i64;
            let (_, slot) = mine.entry(j).or_insert_with(|| (x, vec![None; q]));
            for (k, quantity) in lines.quantities.iter().enumerate() {
                let Some(v) = run.values[k]
                    .get(i)
                    .copied()
                    .flatten()
                    .filter(|v| v.is_finite())
                else {
                    continue;
                };
                let better = match (slot[k], quantity.extreme) {
                    (None, _) => true,
                    (Some(old), Extreme::Max) => v > old,
                    (Some(old), Extreme::Min) => v < old,
                };
                if better {
                    slot[k] = Some(v);
                }
            }
        }
        for (j, (x, vals)) in mine {
            let (_, all) = by_bin.entry(j).or_insert_with(|| (x, vec![Vec::new(); q]));
            for (k, v) in vals.into_iter().enumerate() {
                if let Some(v) = v {
                    all[k].push(v);
                }
            }
        }
    }
    let chainage_m: Vec<f64> = by_bin
        .iter()
        .map(|(&j, (x, _))| if native { *x } else { j as f64 * width })
        .collect();
    let mut values = vec![Vec::with_capacity(by_bin.len()); q];
    for (_, vals) in by_bin.into_values() {
        for (k, v) in vals.into_iter().enumerate() {
            values[k].push(v);
        }
    }
    Ok(Binned {
        bin_m: width,
        native,
        chainage_m,
        values,
    })
}

/// One bin's quantiles of one quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct BinQuantiles {
    /// The quantity.
    pub quantity: String,
    /// The bin's centre (m).
    pub chainage_m: f64,
    /// Runs with a value there.
    pub n: usize,
    /// 5, 50 and 95 % (type 7).
    pub q: [f64; 3],
}

/// One bin's exceedance of one threshold.
#[derive(Clone, Debug, PartialEq)]
pub struct BinRisk {
    /// The quantity.
    pub quantity: String,
    /// The threshold.
    pub threshold: f64,
    /// The bin's centre (m).
    pub chainage_m: f64,
    /// The share of runs above the threshold there.
    pub share: Proportion,
}

/// The quantiles of every quantity in every bin where a run has a value.
pub fn bin_quantiles(lines: &Lines, b: &Binned) -> Vec<BinQuantiles> {
    let mut out = Vec::new();
    for (quantity, per_bin) in lines.quantities.iter().zip(&b.values) {
        for (x, v) in b.chainage_m.iter().zip(per_bin) {
            if v.is_empty() {
                continue;
            }
            let mut v = v.clone();
            v.sort_by(f64::total_cmp);
            out.push(BinQuantiles {
                quantity: quantity.name.clone(),
                chainage_m: *x,
                n: v.len(),
                q: [0.05, 0.5, 0.95].map(|p| quantile(&v, p)),
            });
        }
    }
    out
}

/// The risk map of every threshold on a line quantity.
pub fn risk_map(lines: &Lines, b: &Binned, thresholds: &[Threshold]) -> Vec<BinRisk> {
    let mut out = Vec::new();
    for t in thresholds {
        let Some(k) = lines.quantities.iter().position(|q| q.name == t.column) else {
            continue;
        };
        for (x, v) in b.chainage_m.iter().zip(&b.values[k]) {
            let above = v.iter().filter(|v| **v > t.value).count();
            if let Some(share) = Proportion::wilson95(above, v.len()) {
                out.push(BinRisk {
                    quantity: t.column.clone(),
                    threshold: t.value,
                    chainage_m: *x,
                    share,
                });
            }
        }
    }
    out
}

/// The outputs `line.<name>` of each quantity marked
/// [`LineQuantity::as_output`]: every run's extreme of it over the whole
/// line (null without an envelope).
pub fn line_outputs(lines: &Lines) -> Vec<Column> {
    let mut out = Vec::new();
    for (k, q) in lines.quantities.iter().enumerate() {
        if !q.as_output {
            continue;
        }
        let values: Vec<Option<f64>> = lines
            .runs
            .iter()
            .map(|r| {
                r.as_ref()?.values[k]
                    .iter()
                    .flatten()
                    .copied()
                    .filter(|v| v.is_finite())
                    .reduce(|a, b| match q.extreme {
                        Extreme::Max => a.max(b),
                        Extreme::Min => a.min(b),
                    })
            })
            .collect();
        if values.iter().any(Option::is_some) {
            out.push(Column {
                name: format!("line.{}", q.name),
                values,
                categories: None,
            });
        }
    }
    out
}

/// The `line_quantiles` table.
pub fn quantile_table(rows: &[BinQuantiles]) -> Table {
    let mut t = crate::builder(&["quantity", "chainage_m", "n", "q05", "q50", "q95"]);
    for r in rows {
        t.set("quantity", Cell::Str(r.quantity.as_str().into()));
        t.set("chainage_m", Cell::Float(r.chainage_m));
        t.set("n", Cell::Int(r.n as i64));
        for (name, v) in ["q05", "q50", "q95"].iter().zip(r.q) {
            t.set(name, Cell::Float(v));
        }
        t.end_row();
    }
    t.finish()
}

/// The `risk` table.
pub fn risk_table(rows: &[BinRisk]) -> Table {
    let mut t = crate::builder(&[
        "quantity",
        "threshold",
        "chainage_m",
        "n",
        "exceed",
        "p",
        "p_lo95",
        "p_hi95",
    ]);
    for r in rows {
        t.set("quantity", Cell::Str(r.quantity.as_str().into()));
        t.set("threshold", Cell::Float(r.threshold));
        t.set("chainage_m", Cell::Float(r.chainage_m));
        t.set("n", Cell::Int(r.share.n as i64));
        t.set("exceed", Cell::Int(r.share.k as i64));
        t.set("p", Cell::Float(r.share.p));
        t.set("p_lo95", Cell::Float(r.share.lo));
        t.set("p_hi95", Cell::Float(r.share.hi));
        t.end_row();
    }
    t.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines() -> Lines {
        let run = |step: f64, f: &[f64]| LineRun {
            step_m: step,
            chainage_m: (0..f.len()).map(|k| k as f64 * step).collect(),
            values: vec![f.iter().map(|v| Some(*v)).collect()],
        };
        Lines {
            quantities: vec![LineQuantity {
                name: "max_contact_force_kn".into(),
                extreme: Extreme::Max,
                as_output: true,
            }],
            runs: vec![
                Some(run(0.5, &[100.0, 150.0, 210.0, 120.0])),
                Some(run(0.5, &[100.0, 220.0, 190.0])),
                None,
                Some(run(0.5, &[90.0, 120.0, 130.0, 260.0, 250.0])),
            ],
        }
    }

    #[test]
    fn bins_are_shared_by_index_and_the_risk_is_the_share_above() {
        let l = lines();
        let b = bin(&l, None).unwrap();
        assert!(b.native);
        assert_eq!(b.chainage_m, [0.0, 0.5, 1.0, 1.5, 2.0]);
        assert_eq!(b.values[0][1], [150.0, 220.0, 120.0]);
        assert_eq!(b.values[0][4], [250.0]);
        let t: Threshold = "max_contact_force_kn=200".parse().unwrap();
        let r = risk_map(&l, &b, &[t]);
        let p: Vec<(usize, usize)> = r.iter().map(|r| (r.share.k, r.share.n)).collect();
        assert_eq!(p, [(0, 3), (1, 3), (1, 3), (1, 2), (1, 1)]);
        let q = bin_quantiles(&l, &b);
        assert_eq!(q[1].q[1], 150.0);
        // the line's maximum per run; the run without a line has none
        let o = line_outputs(&l);
        assert_eq!(o[0].name, "line.max_contact_force_kn");
        assert_eq!(o[0].values, [Some(210.0), Some(220.0), None, Some(260.0)]);
    }

    #[test]
    fn coarser_bins_keep_each_runs_extreme() {
        let l = lines();
        let b = bin(&l, Some(1.0)).unwrap();
        assert!(!b.native);
        // bins centred at 0, 1, 2 m: bin 1 holds x = 0.5 (halfway goes up)
        // and 1.0, bin 2 holds 1.5 and 2.0
        assert_eq!(b.chainage_m, [0.0, 1.0, 2.0]);
        assert_eq!(b.values[0][1], [210.0, 220.0, 130.0]);
        assert_eq!(b.values[0][2], [120.0, 260.0]);
        for bad in [0.0, -1.0, f64::NAN] {
            assert!(
                bin(&l, Some(bad))
                    .unwrap_err()
                    .option
                    .starts_with("--bin-m")
            );
        }
    }
}
