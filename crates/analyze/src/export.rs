//! Writing tables to files: `runs`, `peaks` and `fits` as CSV, JSON (an
//! array of row objects) or Parquet, and `analyze export`: every channel of
//! one log as a Parquet file, so Python, R or DuckDB can take over.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::error::AnalyzeError;
use super::load::{ChannelFilter, read_log};
use super::runs::run_row;
use super::table::{FinishFrame, TableBuilder};

/// File format of written tables.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Format {
    /// Readable tables on stdout.
    #[default]
    Table,
    /// Comma-separated values, one file per table.
    Csv,
    /// A JSON array of row objects, one file per table.
    Json,
    /// Apache Parquet, one file per table.
    Parquet,
}

impl Format {
    /// Every format.
    pub const ALL: [Format; 4] = [Format::Table, Format::Csv, Format::Json, Format::Parquet];

    /// Its name (`table`, `csv`, `json`, `parquet`): what `--format` takes.
    pub fn name(self) -> &'static str {
        match self {
            Format::Table => "table",
            Format::Csv => "csv",
            Format::Json => "json",
            Format::Parquet => "parquet",
        }
    }

    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Table => "txt",
            Format::Csv => "csv",
            Format::Json => "json",
            Format::Parquet => "parquet",
        }
    }
}

fn write_err(path: &Path) -> impl Fn(String) -> AnalyzeError + '_ {
    move |message| AnalyzeError::Write {
        path: path.to_path_buf(),
        message,
    }
}

/// A copy whose all-null columns are text (CSV and Parquet want a real type).
fn writable(df: &DataFrame) -> Result<DataFrame, AnalyzeError> {
    let mut out = df.clone();
    for name in df.get_column_names_owned() {
        let c = df
            .column(&name)
            .map_err(super::error::polars_err("preparing a table for writing"))?;
        if c.dtype() == &DataType::Null {
            let cast = c
                .cast(&DataType::String)
                .map_err(super::error::polars_err("preparing a table for writing"))?;
            out.with_column(cast)
                .map_err(super::error::polars_err("preparing a table for writing"))?;
        }
    }
    Ok(out)
}

/// Writes `df` to `path` in `format` (not [`Format::Table`]).
pub fn write_table(df: &DataFrame, path: &Path, format: Format) -> Result<(), AnalyzeError> {
    let err = write_err(path);
    let mut df = writable(df)?;
    let file = File::create(path).map_err(|e| err(e.to_string()))?;
    let mut w = BufWriter::new(file);
    match format {
        Format::Csv => CsvWriter::new(&mut w)
            .finish(&mut df)
            .map_err(|e| err(e.to_string()))?,
        Format::Parquet => {
            ParquetWriter::new(&mut w)
                .finish(&mut df)
                .map_err(|e| err(e.to_string()))?;
        }
        Format::Json => {
            let rows = to_json_rows(&df);
            serde_json::to_writer_pretty(&mut w, &rows).map_err(|e| err(e.to_string()))?;
            w.write_all(b"\n").map_err(|e| err(e.to_string()))?;
        }
        Format::Table => {
            return Err(err(
                "the table format prints to stdout; choose csv, json or parquet".into(),
            ));
        }
    }
    w.flush().map_err(|e| err(e.to_string()))
}

/// The rows of `df` as JSON objects (non-finite numbers become null).
pub fn to_json_rows(df: &DataFrame) -> serde_json::Value {
    use serde_json::{Map, Value};
    let names = df.get_column_names_owned();
    let mut rows = Vec::with_capacity(df.height());
    for i in 0..df.height() {
        let mut m = Map::new();
        for (name, c) in names.iter().zip(df.columns()) {
            let v = c.get(i).map(|v| any_to_json(&v)).unwrap_or(Value::Null);
            m.insert(name.to_string(), v);
        }
        rows.push(Value::Object(m));
    }
    Value::Array(rows)
}

fn any_to_json(v: &AnyValue<'_>) -> serde_json::Value {
    use serde_json::Value;
    match super::table::cell_from_any(v) {
        super::table::Cell::Null => Value::Null,
        super::table::Cell::Bool(b) => Value::Bool(b),
        super::table::Cell::Int(i) => Value::from(i),
        super::table::Cell::Float(f) => {
            serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)
        }
        super::table::Cell::Str(s) => Value::String(s.to_string()),
        super::table::Cell::List(l) => Value::Array(
            l.into_iter()
                .map(|f| serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number))
                .collect(),
        ),
    }
}

/// The file name of a channel's table: `/contact/wheel_rail` -> `contact_wheel_rail`.
pub fn channel_file_stem(topic: &str) -> String {
    let s: String = topic
        .trim_start_matches('/')
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "channel".into() } else { s }
}

/// What `export` wrote.
#[derive(Debug)]
pub struct Exported {
    /// Files written, with the table's rows.
    pub files: Vec<(PathBuf, usize)>,
    /// Damage of the log, if any (the channels hold what was recovered).
    pub damage: Option<super::load::Damage>,
    /// Channels not exported (not JSON), with their message counts.
    pub skipped: Vec<(String, usize)>,
}

/// Writes every JSON channel of `log` as `<out>/<channel>.parquet`, its runs
/// row as `runs.parquet` and all metadata records as `metadata.json`.
pub fn export_log(log: &Path, out: &Path) -> Result<Exported, AnalyzeError> {
    let run = read_log(log, &ChannelFilter::All)?;
    std::fs::create_dir_all(out).map_err(|e| write_err(out)(e.to_string()))?;
    let mut files = Vec::new();
    for (topic, ch) in &run.channels {
        let path = out.join(format!("{}.parquet", channel_file_stem(topic)));
        write_table(&ch.table, &path, Format::Parquet)?;
        files.push((path, ch.table.height()));
    }
    if let Ok(row) = run_row(&run) {
        let mut t = TableBuilder::new();
        t.push_row(row.iter().map(|(n, c)| (n.as_str(), c.clone())));
        let df = t.finish_frame("runs")?;
        let path = out.join("runs.parquet");
        write_table(&df, &path, Format::Parquet)?;
        files.push((path, 1));
    }
    let path = out.join("metadata.json");
    let text =
        serde_json::to_string_pretty(&run.metadata).map_err(|e| write_err(&path)(e.to_string()))?;
    std::fs::write(&path, text + "\n").map_err(|e| write_err(&path)(e.to_string()))?;
    files.push((path, run.metadata.len()));
    Ok(Exported {
        files,
        damage: run.damage,
        skipped: run.skipped.into_iter().collect(),
    })
}
