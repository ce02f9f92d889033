//! The runs as a sample: which runs take part, their varied inputs and
//! their outputs, one column each, in run order.
//!
//! - **Runs**: those whose run finished (`status = complete` and a sound,
//!   `complete` file); the others (diverged, interrupted, damaged) are left
//!   out and listed with the reason, since their peaks describe a part of
//!   the passage only. (A table without a `status` column, made by hand,
//!   has every run taken.)
//! - **Inputs**: the scenario keys of the runs table (not `file`, `bytes`,
//!   `messages`, `complete`, `status`, `name`, `run.*`, `summary.*`, nor a
//!   seed: a key `seed` or `*_seed` numbers the random draws, it is not a
//!   quantity) that take more than one value across the runs. Numbers are
//!   numbers, booleans 0 and 1; a text key is categorical (its values
//!   numbered in sorted order), which only the first-order index can use.
//! - **Outputs**: every number of the peaks row but its bookkeeping (the
//!   times, places and elements of the peaks: `P.t_s`, `P.x_m`, `P.wheel`,
//!   ...), then the line's extremes where the caller adds them
//!   ([`Sample::push_output`]).

use std::collections::{BTreeSet, HashMap};

use railvti_log::peaks::{Cell, is_bookkeeping_name};

/// The runs table's columns that describe the file, not the scenario.
const NOT_INPUTS: &[&str] = &["file", "bytes", "messages", "complete", "status", "name"];

/// One run: its file, and its cells of the runs and the peaks tables.
#[derive(Clone, Copy, Debug)]
pub struct RunRow<'a> {
    /// The file.
    pub file: &'a str,
    /// Its runs row (`file`, `status`, `complete`, the scenario keys, ...).
    pub run: &'a [(String, Cell)],
    /// Its peaks row.
    pub peaks: &'a [(String, Cell)],
}

/// One input or output across the runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Its name in the runs or peaks table.
    pub name: String,
    /// One value per run (`None`: the run has none).
    pub values: Vec<Option<f64>>,
    /// For a text input: the texts its values number (value `i` is
    /// `categories[i]`).
    pub categories: Option<Vec<String>>,
}

impl Column {
    /// The runs with a value, and those values.
    pub fn present(&self) -> (Vec<usize>, Vec<f64>) {
        self.values
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.filter(|v| v.is_finite()).map(|v| (i, v)))
            .unzip()
    }
}

/// A run left out, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LeftOut {
    /// The file.
    pub file: String,
    /// Why (its status, or a damaged file).
    pub why: String,
}

/// The runs that take part, their varied inputs and their outputs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    /// The runs' files, in run order.
    pub files: Vec<String>,
    /// Their indices in the rows the sample was made of.
    pub rows: Vec<usize>,
    /// The varied inputs.
    pub inputs: Vec<Column>,
    /// The outputs.
    pub outputs: Vec<Column>,
    /// The runs left out.
    pub left_out: Vec<LeftOut>,
}

/// Whether runs-table column `name` can be an input (a scenario key that is no seed).
pub fn is_input_name(name: &str) -> bool {
    let last = name.rsplit('.').next().unwrap_or(name);
    !(NOT_INPUTS.contains(&name)
        || name.starts_with("run.")
        || name.starts_with("summary.")
        || last == "seed"
        || last.ends_with("_seed"))
}

fn text(run: &[(String, Cell)], name: &str) -> Option<Cell> {
    run.iter().find(|(n, _)| n == name).map(|(_, c)| c.clone())
}

/// A row's cells by name (the first of a name given twice).
fn by_name(row: &[(String, Cell)]) -> HashMap<&str, &Cell> {
    let mut m = HashMap::with_capacity(row.len());
    for (n, c) in row {
        m.entry(n.as_str()).or_insert(c);
    }
    m
}

/// Why a run does not take part, if it does not.
fn left_out_why(run: &[(String, Cell)]) -> Option<String> {
    if text(run, "complete") == Some(Cell::Bool(false)) {
        return Some("damaged file (read up to its last complete chunk)".into());
    }
    match text(run, "status") {
        // a table without the column (made by hand) says nothing against it
        None => None,
        Some(Cell::Str(s)) if &*s == "complete" => None,
        Some(Cell::Str(s)) => Some(format!("status {s}")),
        Some(_) => Some("no run summary (the run did not finish)".into()),
    }
}

impl Sample {
    /// The sample of `rows` (in run order).
    pub fn from_rows(rows: &[RunRow<'_>]) -> Self {
        let mut s = Sample::default();
        let mut used: Vec<&RunRow<'_>> = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            match left_out_why(r.run) {
                Some(why) => s.left_out.push(LeftOut {
                    file: r.file.to_string(),
                    why,
                }),
                None => {
                    used.push(r);
                    s.rows.push(i);
                }
            }
        }
        s.files = used.iter().map(|r| r.file.to_string()).collect();
        let run_cells: Vec<HashMap<&str, &Cell>> = used.iter().map(|r| by_name(r.run)).collect();
        let peak_cells: Vec<HashMap<&str, &Cell>> = used.iter().map(|r| by_name(r.peaks)).collect();
        // columns in order of first appearance
        let mut input_names: Vec<&str> = Vec::new();
        let mut output_names: Vec<&str> = Vec::new();
        let mut seen = BTreeSet::new();
        for r in &used {
            for (name, _) in r.run.iter() {
                if is_input_name(name) && seen.insert(("in", name.as_str())) {
                    input_names.push(name);
                }
            }
            for (name, cell) in r.peaks.iter() {
                if name != "file"
                    && !is_bookkeeping_name(name)
                    && matches!(cell, Cell::Float(_) | Cell::Int(_) | Cell::Null)
                    && seen.insert(("out", name.as_str()))
                {
                    output_names.push(name);
                }
            }
        }
        for name in input_names {
            let cells: Vec<Option<Cell>> = run_cells
                .iter()
                .map(|r| r.get(name).map(|c| (*c).clone()))
                .collect();
            if let Some(c) = input_column(name, &cells) {
                s.inputs.push(c);
            }
        }
        for name in output_names {
            let values: Vec<Option<f64>> = peak_cells
                .iter()
                .map(|r| r.get(name).and_then(|c| c.as_f64()))
                .collect();
            // a column of text or booleans in some run is not an output
            let numeric = peak_cells.iter().all(|r| {
                matches!(
                    r.get(name),
                    None | Some(Cell::Float(_) | Cell::Int(_) | Cell::Null)
                )
            });
            if numeric && values.iter().any(Option::is_some) {
                s.outputs.push(Column {
                    name: name.to_string(),
                    values,
                    categories: None,
                });
            }
        }
        s
    }

    /// Appends an output (one value per run of [`Sample::files`]).
    pub fn push_output(&mut self, c: Column) {
        self.outputs.push(c);
    }

    /// The output named `name`.
    pub fn output(&self, name: &str) -> Option<&Column> {
        self.outputs.iter().find(|c| c.name == name)
    }
}

/// The input column of `cells` (one per run), if it varies.
fn input_column(name: &str, cells: &[Option<Cell>]) -> Option<Column> {
    let texts = cells
        .iter()
        .flatten()
        .any(|c| matches!(c, Cell::Str(_) | Cell::List(_)));
    let (values, categories) = if texts {
        let all: BTreeSet<String> = cells.iter().flatten().filter_map(Cell::to_text).collect();
        let categories: Vec<String> = all.into_iter().collect();
        let values: Vec<Option<f64>> = cells
            .iter()
            .map(|c| {
                let t = c.as_ref()?.to_text()?;
                categories.iter().position(|k| *k == t).map(|i| i as f64)
            })
            .collect();
        (values, Some(categories))
    } else {
        let values: Vec<Option<f64>> = cells
            .iter()
            .map(|c| match c {
                Some(Cell::Bool(b)) => Some(f64::from(u8::from(*b))),
                Some(c) => c.as_f64(),
                None => None,
            })
            .collect();
        (values, None)
    };
    let distinct: BTreeSet<u64> = values.iter().flatten().map(|v: &f64| v.to_bits()).collect();
    (distinct.len() > 1).then(|| Column {
        name: name.to_string(),
        values,
        categories,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(pairs: &[(&str, Cell)]) -> Vec<(String, Cell)> {
        pairs
            .iter()
            .map(|(n, c)| (n.to_string(), c.clone()))
            .collect()
    }

    #[test]
    fn inputs_vary_outputs_are_numbers_and_unfinished_runs_are_left_out() {
        let done = |speed: f64, kind: &str, seed: f64| {
            cells(&[
                ("file", Cell::Str("f".into())),
                ("complete", Cell::Bool(true)),
                ("status", Cell::Str("complete".into())),
                ("name", Cell::Str(format!("run{speed}").into())),
                ("vehicle.speed_kmh", Cell::Float(speed)),
                ("track.support.modulus_mpa", Cell::Float(62.3)),
                ("track.support.kind", Cell::Str(kind.into())),
                ("track.support.random_fields.0.seed", Cell::Float(seed)),
                ("summary.max_contact_force_kn", Cell::Float(speed)),
            ])
        };
        let peaks = |f: f64| {
            cells(&[
                ("file", Cell::Str("f".into())),
                ("max_contact_force_kn", Cell::Float(f)),
                ("max_contact_force_kn.t_s", Cell::Float(0.1)),
                ("max_contact_force_kn.wheel", Cell::Str("w1".into())),
                ("contact_loss_count", Cell::Int(2)),
                ("static_wheel_load_kn.source", Cell::Str("summary".into())),
            ])
        };
        let mut diverged = done(300.0, "discrete", 4.0);
        diverged[2].1 = Cell::Str("diverged".into());
        let runs = [
            done(100.0, "continuous", 1.0),
            done(160.0, "discrete", 2.0),
            diverged,
            done(200.0, "discrete", 3.0),
        ];
        let peak_rows = [peaks(140.0), peaks(150.0), peaks(900.0), peaks(170.0)];
        let names = ["a", "b", "c", "d"];
        let rows: Vec<RunRow<'_>> = (0..4)
            .map(|i| RunRow {
                file: names[i],
                run: &runs[i],
                peaks: &peak_rows[i],
            })
            .collect();
        let s = Sample::from_rows(&rows);
        assert_eq!(s.files, ["a", "b", "d"]);
        assert_eq!(s.rows, [0, 1, 3]);
        assert_eq!(
            s.left_out,
            [LeftOut {
                file: "c".into(),
                why: "status diverged".into()
            }]
        );
        let inputs: Vec<&str> = s.inputs.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(inputs, ["vehicle.speed_kmh", "track.support.kind"]);
        assert_eq!(
            s.inputs[1].categories.as_deref(),
            Some(&["continuous".to_string(), "discrete".to_string()][..])
        );
        assert_eq!(s.inputs[1].values, [Some(0.0), Some(1.0), Some(1.0)]);
        let outputs: Vec<&str> = s.outputs.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(outputs, ["max_contact_force_kn", "contact_loss_count"]);
        assert_eq!(s.outputs[0].values, [Some(140.0), Some(150.0), Some(170.0)]);
    }
}
