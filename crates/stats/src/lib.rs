//! `railvti analyze stats`: the results of many runs as distributions.
//! Plain tables ([`railvti_log::tables::Table`]) and no polars, so the
//! command line (through `railvti-analyze`, which turns them into polars
//! frames, files and plots) and the Python package give the same tables.
//!
//! From the runs ([`sample`]: which runs, their varied inputs, their
//! outputs) and their envelopes along the line ([`risk::Lines`]):
//! - per output ([`outputs`]): n, mean, standard deviation, the mean's
//!   standard error and interval, quantiles ([`describe`]: type 7), and the
//!   probability of exceeding each threshold with its Wilson interval
//!   ([`proportion`]);
//! - how each estimate converged with the number of runs ([`convergence`]);
//! - the sensitivity of each output to each varied input
//!   ([`sensitivity`]: Spearman's rho from [`rank`], first-order indices
//!   from the given runs, [`first_order`]);
//! - along the line, per bin: quantiles and the exceedance probability, a
//!   risk map ([`risk`]).
//!
//! ```
//! use railvti_stats::{Options, analyze, sample::{Column, Sample}};
//! let sample = Sample {
//!     files: (0..5).map(|i| format!("run{i}.mcap")).collect(),
//!     rows: (0..5).collect(),
//!     outputs: vec![Column {
//!         name: "max_contact_force_kn".into(),
//!         values: [180.0, 195.0, 205.0, 190.0, 230.0].map(Some).to_vec(),
//!         categories: None,
//!     }],
//!     ..Default::default()
//! };
//! let options = Options {
//!     thresholds: vec!["max_contact_force_kn=200".parse().unwrap()],
//!     ..Default::default()
//! };
//! let a = analyze(sample, None, &options).unwrap();
//! let p = a.exceedance[0].share.unwrap();
//! assert_eq!((p.k, p.n, p.p), (2, 5, 0.4));
//! assert_eq!(a.stats[0].describe.as_ref().unwrap().quantiles[1], 195.0);
//! ```

pub mod convergence;
pub mod describe;
pub mod first_order;
pub mod outputs;
pub mod proportion;
pub mod rank;
pub mod risk;
pub mod sample;
pub mod sensitivity;
pub mod threshold;

pub use sample::{RunRow, Sample};
pub use threshold::{BadInput, Threshold};

use railvti_log::tables::{Table, TableBuilder};

/// A table builder with `columns` in place, so an empty table has them too.
pub(crate) fn builder(columns: &[&str]) -> TableBuilder {
    let mut t = TableBuilder::new();
    for c in columns {
        t.column_index(c);
    }
    t
}

/// What to compute.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// The thresholds (`--threshold COLUMN=VALUE`).
    pub thresholds: Vec<Threshold>,
    /// The bins along the line (`--bin-m`; default the envelopes' own).
    pub bin_m: Option<f64>,
    /// Only these outputs (`--output`; empty: every output).
    pub outputs: Vec<String>,
}

/// Everything `analyze stats` computes.
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The runs, inputs and outputs (with the line's extremes).
    pub sample: Sample,
    /// Per output.
    pub stats: Vec<outputs::OutputStats>,
    /// Per output and threshold.
    pub exceedance: Vec<outputs::Exceedance>,
    /// Per output, statistic and number of runs.
    pub convergence: Vec<convergence::Step>,
    /// Per output and input.
    pub sensitivity: Vec<sensitivity::Sensitivity>,
    /// The envelopes by bin (`None`: no run has one).
    pub binned: Option<risk::Binned>,
    /// The line's quantities.
    pub line_quantities: Vec<risk::LineQuantity>,
    /// Per line quantity and bin.
    pub line_quantiles: Vec<risk::BinQuantiles>,
    /// Per threshold on a line quantity and bin.
    pub risk: Vec<risk::BinRisk>,
}

/// The fewest runs a distribution is made of.
pub const MIN_RUNS: usize = 2;

/// Analyzes `sample`, with `lines` aligned with the rows the sample was
/// made of ([`Sample::rows`]). Errors: fewer than [`MIN_RUNS`] runs, a
/// threshold on a column that is neither an output nor a line quantity, a
/// bad `--bin-m`.
pub fn analyze(
    mut sample: Sample,
    lines: Option<risk::Lines>,
    options: &Options,
) -> Result<Analysis, BadInput> {
    if sample.files.len() < MIN_RUNS {
        let left = if sample.left_out.is_empty() {
            String::new()
        } else {
            format!(
                " ({} left out: {})",
                sample.left_out.len(),
                sample
                    .left_out
                    .iter()
                    .map(|l| format!("{}: {}", l.file, l.why))
                    .collect::<Vec<_>>()
                    .join("; ")
            )
        };
        return Err(BadInput {
            option: "LOG...".into(),
            message: format!(
                "{} finished run{}{left}: a distribution needs at least {MIN_RUNS}",
                sample.files.len(),
                if sample.files.len() == 1 { "" } else { "s" }
            ),
        });
    }
    let lines = lines.map(|l| risk::Lines {
        runs: sample
            .rows
            .iter()
            .map(|&i| l.runs.get(i).cloned().flatten())
            .collect(),
        quantities: l.quantities,
    });
    if let Some(l) = &lines {
        for c in risk::line_outputs(l) {
            if sample.output(&c.name).is_none() {
                sample.push_output(c);
            }
        }
    }
    if !options.outputs.is_empty() {
        for name in &options.outputs {
            if sample.output(name).is_none() {
                return Err(BadInput {
                    option: format!("--output {name}"),
                    message: format!("no output `{name}`; {}", listing(&sample)),
                });
            }
        }
        sample.outputs.retain(|c| options.outputs.contains(&c.name));
    }
    let quantities: Vec<risk::LineQuantity> = lines
        .as_ref()
        .map(|l| l.quantities.clone())
        .unwrap_or_default();
    for t in &options.thresholds {
        let output = sample.outputs.iter().any(|c| t.applies_to(&c.name));
        let line = quantities.iter().any(|q| q.name == t.column);
        if !(output || line) {
            return Err(unknown_column(t, &sample, &quantities));
        }
    }
    let has_line = lines
        .as_ref()
        .is_some_and(|l| l.runs.iter().any(Option::is_some));
    let binned = match (&lines, has_line) {
        (Some(l), true) => Some(risk::bin(l, options.bin_m)?),
        _ => None,
    };
    let (line_quantiles, risk) = match (&lines, &binned) {
        (Some(l), Some(b)) => (
            risk::bin_quantiles(l, b),
            risk::risk_map(l, b, &options.thresholds),
        ),
        _ => (Vec::new(), Vec::new()),
    };
    Ok(Analysis {
        stats: outputs::output_stats(&sample),
        exceedance: outputs::exceedances(&sample, &options.thresholds),
        convergence: convergence::convergence(&sample, &options.thresholds),
        sensitivity: sensitivity::sensitivities(&sample),
        sample,
        binned,
        line_quantities: quantities,
        line_quantiles,
        risk,
    })
}

/// `outputs: a, b, ... (and N per wheel, probe or body: see the stats table)`.
fn listing(s: &Sample) -> String {
    let outputs: Vec<&str> = s.outputs.iter().map(|c| c.name.as_str()).collect();
    let shown: Vec<&str> = outputs
        .iter()
        .copied()
        .filter(|n| !n.contains('.') || n.starts_with("line."))
        .collect();
    let more = if shown.len() < outputs.len() {
        format!(
            " (and {} per wheel, probe or body: see the stats table)",
            outputs.len() - shown.len()
        )
    } else {
        String::new()
    };
    format!("outputs: {}{more}", shown.join(", "))
}

/// The error of a threshold on a column nobody has, with the valid names.
fn unknown_column(t: &Threshold, s: &Sample, quantities: &[risk::LineQuantity]) -> BadInput {
    let line: Vec<&str> = quantities.iter().map(|q| q.name.as_str()).collect();
    BadInput {
        option: format!("--threshold {}={}", t.column, t.value),
        message: format!(
            "no output or line column `{}`; {}; line: {}",
            t.column,
            listing(s),
            if line.is_empty() {
                "none (no /line/envelope read)".to_string()
            } else {
                line.join(", ")
            }
        ),
    }
}

impl Analysis {
    /// The tables by name: `stats`, `exceedance`, `convergence`,
    /// `sensitivity`, `line_quantiles`, `risk`.
    pub fn tables(&self) -> Vec<(&'static str, Table)> {
        vec![
            ("stats", outputs::stats_table(&self.stats)),
            ("exceedance", outputs::exceedance_table(&self.exceedance)),
            (
                "convergence",
                convergence::convergence_table(&self.convergence),
            ),
            (
                "sensitivity",
                sensitivity::sensitivity_table(&self.sensitivity),
            ),
            ("line_quantiles", risk::quantile_table(&self.line_quantiles)),
            ("risk", risk::risk_table(&self.risk)),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sample::Column;

    fn sample(n: usize) -> Sample {
        Sample {
            files: (0..n).map(|i| format!("run{i}")).collect(),
            rows: (0..n).collect(),
            outputs: vec![Column {
                name: "max_contact_force_kn".into(),
                values: (0..n).map(|i| Some(100.0 + i as f64)).collect(),
                categories: None,
            }],
            ..Default::default()
        }
    }

    #[test]
    fn empty_tables_keep_their_columns() {
        let a = analyze(sample(3), None, &Options::default()).unwrap();
        for (name, t) in a.tables() {
            assert!(
                t.columns.len() >= 6,
                "{name}: {:?}",
                t.names().collect::<Vec<_>>()
            );
        }
        let (_, risk) = a.tables().pop().unwrap();
        assert_eq!(risk.rows, 0);
    }

    #[test]
    fn bad_input_names_the_option_and_value() {
        let e = analyze(sample(1), None, &Options::default()).unwrap_err();
        assert!(
            e.message
                .contains("1 finished run: a distribution needs at least 2"),
            "{e}"
        );
        let o = Options {
            thresholds: vec!["max_force=3".parse().unwrap()],
            ..Default::default()
        };
        let e = analyze(sample(3), None, &o).unwrap_err();
        assert_eq!(e.option, "--threshold max_force=3");
        assert!(e.message.contains("outputs: max_contact_force_kn"), "{e}");
        let o = Options {
            outputs: vec!["nosuch".into()],
            ..Default::default()
        };
        assert_eq!(
            analyze(sample(3), None, &o).unwrap_err().option,
            "--output nosuch"
        );
    }
}
