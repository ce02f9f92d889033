//! `railvti analyze stats`: the runs of a batch and their envelopes along
//! the line handed to [`railvti_stats`] (which computes the distributions
//! in plain tables, shared with the Python package), and its tables as
//! polars frames and JSON.

use std::path::PathBuf;

use polars::prelude::DataFrame;
use rayon::prelude::*;
use serde_json::{Map, Value};

use super::batch::Batch;
use super::error::AnalyzeError;
use super::line::{self, Line, read_line};
use super::table::{Nullable, Table, Values, frame};
use railvti_stats::risk::{LineQuantity, LineRun, Lines, line_quantities};
use railvti_stats::{Analysis, Options, RunRow, Sample};

/// A log's envelope as the stats take it.
pub fn line_run(l: &Line, quantities: &[LineQuantity]) -> LineRun {
    LineRun {
        step_m: l.step_m,
        chainage_m: l.chainage_m.clone(),
        values: quantities
            .iter()
            .map(|q| {
                l.column(&q.name)
                    .map_or_else(|| vec![None; l.chainage_m.len()], <[_]>::to_vec)
            })
            .collect(),
    }
}

/// The envelopes of `files` (in parallel, in order): `None` with a note for
/// a log without `/line/envelope` or whose envelope cannot be read.
pub fn read_lines(files: &[PathBuf]) -> (Vec<Option<Line>>, Vec<String>) {
    let read: Vec<Result<Line, AnalyzeError>> = files.par_iter().map(|f| read_line(f)).collect();
    let mut notes = Vec::new();
    let lines = read
        .into_iter()
        .zip(files)
        .map(|(r, f)| match r {
            Ok(l) => Some(l),
            Err(e) => {
                notes.push(format!("{}: no envelope along the line ({e})", f.display()));
                None
            }
        })
        .collect();
    (lines, notes)
}

/// The sample of a batch's runs (in file order), and their envelopes (`lines`,
/// one per file of the batch, or none at all).
pub fn sample_of(batch: &Batch, lines: Option<&[Option<Line>]>) -> (Sample, Option<Lines>) {
    let files: Vec<String> = batch
        .files
        .iter()
        .map(|f| f.path.display().to_string())
        .collect();
    let rows: Vec<RunRow<'_>> = batch
        .files
        .iter()
        .zip(&files)
        .map(|(f, name)| RunRow {
            file: name,
            run: &f.run,
            peaks: &f.peaks,
        })
        .collect();
    let sample = Sample::from_rows(&rows);
    let lines = lines.map(|lines| {
        let quantities = line_quantities();
        Lines {
            runs: lines
                .iter()
                .map(|l| l.as_ref().map(|l| line_run(l, &quantities)))
                .collect(),
            quantities,
        }
    });
    (sample, lines)
}

/// Analyzes a batch (see [`railvti_stats::analyze`]); bad input (too few
/// runs, an unknown threshold column, a bad `--bin-m`) names the option.
pub fn analyze_batch(
    batch: &Batch,
    lines: Option<&[Option<Line>]>,
    options: &Options,
) -> Result<Analysis, AnalyzeError> {
    let (sample, lines) = sample_of(batch, lines);
    railvti_stats::analyze(sample, lines, options).map_err(|e| AnalyzeError::Usage {
        option: e.option,
        message: e.message,
    })
}

/// The tables of `a` as polars frames, by name.
pub fn frames(a: &Analysis) -> Result<Vec<(&'static str, DataFrame)>, AnalyzeError> {
    a.tables()
        .into_iter()
        .map(|(name, t)| Ok((name, frame(t, name)?)))
        .collect()
}

/// Row `i` of a numbers column.
fn at<T: Copy>(v: &Nullable<T>, i: usize) -> Option<T> {
    v.valid.as_ref().is_none_or(|ok| ok[i]).then(|| v.values[i])
}

/// A table as a JSON array of row objects (non-finite numbers as null).
pub fn table_json(t: &Table) -> Value {
    let cell = |v: &Values, i: usize| -> Value {
        match v {
            Values::Null(_) => Value::Null,
            Values::Bool(b) => b[i].map_or(Value::Null, Value::Bool),
            Values::Int(x) => at(x, i).map_or(Value::Null, |x| x.into()),
            Values::Float(x) => at(x, i)
                .and_then(serde_json::Number::from_f64)
                .map_or(Value::Null, Value::Number),
            Values::Str(s) => s[i]
                .as_deref()
                .map_or(Value::Null, |s| Value::String(s.into())),
            Values::List(l) => l[i].as_ref().map_or(Value::Null, |l| {
                Value::Array(
                    l.iter()
                        .map(|x| {
                            serde_json::Number::from_f64(*x).map_or(Value::Null, Value::Number)
                        })
                        .collect(),
                )
            }),
        }
    };
    Value::Array(
        (0..t.rows)
            .map(|i| {
                let mut m = Map::new();
                for (name, v) in &t.columns {
                    m.insert(name.clone(), cell(v, i));
                }
                Value::Object(m)
            })
            .collect(),
    )
}

/// Every table of `a` as one JSON object: `runs`, `left_out`, `inputs`,
/// `bin_m`, then the tables by name.
pub fn analysis_json(a: &Analysis) -> Value {
    let mut m = Map::new();
    m.insert("runs".into(), a.sample.files.len().into());
    m.insert(
        "left_out".into(),
        Value::Array(
            a.sample
                .left_out
                .iter()
                .map(|l| serde_json::json!({"file": l.file, "why": l.why}))
                .collect(),
        ),
    );
    m.insert(
        "inputs".into(),
        Value::Array(
            a.sample
                .inputs
                .iter()
                .map(|c| c.name.clone().into())
                .collect(),
        ),
    );
    m.insert(
        "bin_m".into(),
        a.binned
            .as_ref()
            .and_then(|b| serde_json::Number::from_f64(b.bin_m))
            .map_or(Value::Null, Value::Number),
    );
    for (name, t) in a.tables() {
        m.insert(name.into(), table_json(&t));
    }
    Value::Object(m)
}

/// The outputs shown on stdout and plotted unless `--output` names others:
/// the main peaks, the line's pad and ballast forces, where present.
pub const MAIN_OUTPUTS: &[&str] = &[
    "max_rail_deflection_mm",
    "rd_mm_per_t",
    "max_contact_force_kn",
    "min_contact_force_kn",
    "dynamic_factor",
    "line.max_pad_force_kn",
    "line.max_ballast_force_kn",
];

/// The line quantities plotted along the line besides the thresholded ones.
pub const MAIN_LINE: &[&str] = &[line::MAX_FORCE, line::MAX_DEFLECTION];

/// The `stats`, `exceedance` and `sensitivity` tables of `shown` outputs
/// only, for stdout.
pub fn shown_frames(a: &Analysis, shown: &[&str]) -> Result<[DataFrame; 3], AnalyzeError> {
    use railvti_stats::{outputs, sensitivity};
    let keep = |name: &str| shown.contains(&name);
    let stats: Vec<_> = a
        .stats
        .iter()
        .filter(|s| keep(&s.output))
        .cloned()
        .collect();
    let exceed: Vec<_> = a
        .exceedance
        .iter()
        .filter(|s| keep(&s.output))
        .cloned()
        .collect();
    let sens: Vec<_> = a
        .sensitivity
        .iter()
        .filter(|s| keep(&s.output))
        .cloned()
        .collect();
    Ok([
        frame(outputs::stats_table(&stats), "stats")?,
        frame(outputs::exceedance_table(&exceed), "exceedance")?,
        frame(sensitivity::sensitivity_table(&sens), "sensitivity")?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stats_know_the_line_tables_columns() {
        let stats: Vec<&str> = railvti_stats::risk::LINE_COLUMNS
            .iter()
            .map(|c| c.0)
            .collect();
        assert_eq!(stats, line::value_columns());
    }
}
