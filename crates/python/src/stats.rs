//! `railvti.stats`: the tables of `railvti analyze stats` from tables given
//! in Python (the `runs`, `peaks` and `line` tables that `railvti analyze
//! --out` and `railvti analyze line --out` write, or any of the same shape),
//! computed by the same code ([`railvti_stats`]) and handed back as the
//! columns of [`crate::convert::table`], which `railvti/_tables.py` makes
//! polars frames of.

use std::collections::HashMap;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use railvti_log::peaks::Cell;
use railvti_stats::risk::{LineRun, Lines, line_quantities};
use railvti_stats::{Options, RunRow, Sample, Threshold};

/// A table as Python gives it: (column name, one value per row).
type Columns<'py> = Vec<(String, Vec<Bound<'py, PyAny>>)>;

/// One Python value as a cell (`None`, bool, int, float, str).
fn cell(v: &Bound<'_, PyAny>, table: &str, column: &str) -> PyResult<Cell> {
    if v.is_none() {
        return Ok(Cell::Null);
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Cell::Bool(b.is_true()));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(match v.extract::<i64>() {
            Ok(i) => Cell::Int(i),
            Err(_) => Cell::Float(v.extract::<f64>()?),
        });
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Cell::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Cell::Str(v.extract::<String>()?.into()));
    }
    Err(PyValueError::new_err(format!(
        "{table}: column `{column}` holds a {}; expected None, bool, int, float or str",
        v.get_type().name()?
    )))
}

/// A table's rows as cells, and its length.
fn rows(t: &Columns<'_>, table: &str) -> PyResult<Vec<Vec<(String, Cell)>>> {
    let n = t.first().map_or(0, |c| c.1.len());
    if let Some((name, c)) = t.iter().find(|c| c.1.len() != n) {
        return Err(PyValueError::new_err(format!(
            "{table}: column `{name}` has {} values, the first column {n}",
            c.len()
        )));
    }
    let mut out = vec![Vec::with_capacity(t.len()); n];
    for (name, values) in t {
        for (row, v) in out.iter_mut().zip(values) {
            row.push((name.clone(), cell(v, table, name)?));
        }
    }
    Ok(out)
}

fn text_of<'a>(row: &'a [(String, Cell)], name: &str) -> Option<&'a str> {
    row.iter()
        .find(|(n, _)| n == name)
        .and_then(|(_, c)| match c {
            Cell::Str(s) => Some(&**s),
            _ => None,
        })
}

/// The envelopes of `line` (rows of the `line` table) for each run file.
fn lines_of(line: &[Vec<(String, Cell)>], files: &[String]) -> PyResult<Lines> {
    let quantities = line_quantities();
    let mut by_file: HashMap<&str, LineRun> = HashMap::new();
    for row in line {
        let file = text_of(row, "file")
            .ok_or_else(|| PyValueError::new_err("line: every row needs its `file` (text)"))?;
        let x = row
            .iter()
            .find(|(n, _)| n == "chainage_m")
            .and_then(|(_, c)| c.as_f64())
            .ok_or_else(|| {
                PyValueError::new_err(format!("line: a row of {file} has no number `chainage_m`"))
            })?;
        let run = by_file.entry(file).or_insert_with(|| LineRun {
            step_m: f64::NAN,
            chainage_m: Vec::new(),
            values: vec![Vec::new(); quantities.len()],
        });
        run.chainage_m.push(x);
        for (k, q) in quantities.iter().enumerate() {
            let v = row
                .iter()
                .find(|(n, _)| *n == q.name)
                .and_then(|(_, c)| c.as_f64());
            run.values[k].push(v);
        }
    }
    // the step: the smallest distance between a run's bins (the table has none)
    for run in by_file.values_mut() {
        let mut x = run.chainage_m.clone();
        x.sort_by(f64::total_cmp);
        run.step_m = x
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d > 0.0)
            .fold(f64::NAN, f64::min);
    }
    Ok(Lines {
        runs: files.iter().map(|f| by_file.remove(f.as_str())).collect(),
        quantities,
    })
}

/// The tables of `railvti analyze stats` (see `railvti.stats`): a dict of
/// name -> columns, and `runs` and `left_out`.
#[pyfunction]
#[pyo3(signature = (runs, peaks, line=None, *, thresholds=Vec::new(), bin_m=None, outputs=Vec::new()))]
pub fn stats<'py>(
    py: Python<'py>,
    runs: Columns<'py>,
    peaks: Columns<'py>,
    line: Option<Columns<'py>>,
    thresholds: Vec<(String, f64)>,
    bin_m: Option<f64>,
    outputs: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let run_rows = rows(&runs, "runs")?;
    let peak_rows = rows(&peaks, "peaks")?;
    let line_rows = line.as_ref().map(|l| rows(l, "line")).transpose()?;
    let files: Vec<String> = run_rows
        .iter()
        .enumerate()
        .map(|(i, r)| text_of(r, "file").map_or_else(|| format!("row {i}"), String::from))
        .collect();
    // each run's peaks: by `file` where both tables have it, else by position
    let peaks_by_file: HashMap<&str, usize> = peak_rows
        .iter()
        .enumerate()
        .filter_map(|(i, r)| Some((text_of(r, "file")?, i)))
        .collect();
    let empty: Vec<(String, Cell)> = Vec::new();
    let mut given = Vec::with_capacity(run_rows.len());
    for (i, (r, file)) in run_rows.iter().zip(&files).enumerate() {
        let p = match peaks_by_file.get(file.as_str()) {
            Some(&k) => &peak_rows[k],
            None if peaks_by_file.is_empty() => peak_rows.get(i).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "peaks: {} rows for {} runs (without `file` columns the rows pair by position)",
                    peak_rows.len(),
                    run_rows.len()
                ))
            })?,
            None => &empty,
        };
        given.push((r, p));
    }
    let thresholds: Vec<Threshold> = thresholds
        .into_iter()
        .map(|(column, value)| format!("{column}={value}").parse::<Threshold>())
        .collect::<Result<_, _>>()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let lines = line_rows
        .as_deref()
        .map(|l| lines_of(l, &files))
        .transpose()?;
    let options = Options {
        thresholds,
        bin_m,
        outputs,
    };
    let analysis = py
        .detach(|| {
            let rows: Vec<RunRow<'_>> = given
                .iter()
                .zip(&files)
                .map(|((r, p), f)| RunRow {
                    file: f,
                    run: r,
                    peaks: p,
                })
                .collect();
            railvti_stats::analyze(Sample::from_rows(&rows), lines, &options)
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    for (name, t) in analysis.tables() {
        out.set_item(name, crate::convert::table(py, t)?)?;
    }
    out.set_item("runs", analysis.sample.files.len())?;
    let left: Vec<(String, String)> = analysis
        .sample
        .left_out
        .iter()
        .map(|l| (l.file.clone(), l.why.clone()))
        .collect();
    out.set_item("left_out", left)?;
    Ok(out)
}
