//! `manifest.csv`: one row per run (`index, run, file`, one column per axis,
//! `status, error, wall_s`, then the peaks of its summary), in plan order.
//! Written and read with `csv-core` (fields holding a comma, a quote or a line
//! break are quoted, quotes doubled), atomically (a temporary file renamed
//! over the old one), so a reader or an interrupted sweep never sees half a
//! manifest. Not the `csv` crate: it turns on `serde_core`'s default features,
//! which rebuilds serde and polars for the whole workspace (about 25 minutes
//! here), and its reader is as lenient as `csv-core`'s.

use std::fmt::Write as _;
use std::path::Path;

use super::error::SweepError;
use railvti_core::Summary;
use railvti_core::{TextFileError, read_text};

/// File name of a whole study's manifest.
pub const MANIFEST: &str = "manifest.csv";

/// Largest manifest read (bytes): a row is a few hundred bytes, so this holds
/// about a million runs.
pub const MAX_MANIFEST_BYTES: u64 = 256 << 20;

/// File name of the manifest of shard `index` of `count`.
pub fn shard_manifest_name(index: usize, count: usize) -> String {
    format!("manifest-shard-{index}-of-{count}.csv")
}

/// Takes the exclusive lock of `manifest` (the empty file `.<manifest>.lock`
/// beside it, left in place), held until the returned file is dropped: one
/// sweep per manifest at a time. Shards have manifests of their own, so they
/// run side by side; two runs into one log are refused by the log's own lock.
pub fn lock(manifest: &Path) -> Result<std::fs::File, SweepError> {
    let name = manifest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let lock = manifest.with_file_name(format!(".{name}.lock"));
    let file = std::fs::File::options()
        .write(true)
        .create(true)
        .truncate(false)
        .open(&lock)
        .map_err(|e| SweepError::io(&lock, "cannot create the manifest's lock file", e))?;
    match file.try_lock() {
        Ok(()) => {
            remove_stale_temporaries(manifest);
            Ok(file)
        }
        Err(std::fs::TryLockError::WouldBlock) => Err(SweepError::Busy {
            manifest: manifest.to_path_buf(),
            lock,
        }),
        Err(std::fs::TryLockError::Error(e)) => {
            Err(SweepError::io(&lock, "cannot lock the manifest", e))
        }
    }
}

/// Columns before the parameters.
pub const LEADING_COLUMNS: [&str; 3] = ["index", "run", "file"];
/// Columns between the parameters and the peaks.
pub const STATUS_COLUMNS: [&str; 3] = ["status", "error", "wall_s"];

type Peak = fn(&Summary) -> f64;

/// The peaks of a summary written per run, with their column names.
pub const PEAKS: [(&str, Peak); 13] = [
    ("max_rail_deflection_mm", |s| s.max_rail_deflection_mm),
    ("max_rail_deflection_x_m", |s| s.max_rail_deflection_x_m),
    ("max_rail_deflection_t_s", |s| s.max_rail_deflection_t_s),
    ("rd_mm_per_t", |s| s.rd_mm_per_t),
    ("max_contact_force_kn", |s| s.max_contact_force_kn),
    ("min_contact_force_kn", |s| s.min_contact_force_kn),
    ("dynamic_factor", |s| s.dynamic_factor),
    ("static_wheel_load_kn", |s| s.static_wheel_load_kn),
    ("axle_load_t", |s| s.axle_load_t),
    ("axial_force_kn", |s| s.axial_force_kn),
    ("separations", |s| s.separations as f64),
    ("steps", |s| s.steps as f64),
    ("dofs", |s| s.dofs as f64),
];

/// Whether `name` is one of the manifest's own columns (not usable as an axis name).
pub fn is_reserved_column(name: &str) -> bool {
    LEADING_COLUMNS
        .iter()
        .chain(&STATUS_COLUMNS)
        .chain(PEAKS.iter().map(|(n, _)| n))
        .any(|c| c.eq_ignore_ascii_case(name))
}

/// How a run ended, as the manifest says it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunState {
    /// The run is complete.
    Ok,
    /// The run failed: an impossible combination, a divergence, a log error.
    Failed,
    /// The run was stopped by SIGINT/SIGTERM.
    Interrupted,
    /// Merge only: the study plans the run but no manifest has it.
    Missing,
}

impl RunState {
    /// `ok`, `failed`, `interrupted` or `missing`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Failed => "failed",
            Self::Interrupted => "interrupted",
            Self::Missing => "missing",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        [Self::Ok, Self::Failed, Self::Interrupted, Self::Missing]
            .into_iter()
            .find(|r| r.label() == s)
    }
}

/// One run in the manifest. Numbers are kept as written (shortest round-trip
/// text), so merging manifests changes nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Position in the study's plan.
    pub index: usize,
    /// Run name.
    pub run: String,
    /// The log, relative to the manifest's folder (empty: none was written).
    pub file: String,
    /// Parameter values, one per parameter column.
    pub params: Vec<String>,
    /// How the run ended.
    pub status: RunState,
    /// Why it failed (empty if it did not).
    pub error: String,
    /// Wall time of the run (build, solve, log), s; empty if it did not run.
    pub wall_s: String,
    /// One text per [`PEAKS`] column (empty: no summary).
    pub peaks: Vec<String>,
}

fn number_text(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

impl Row {
    /// A row without peaks.
    pub fn new(
        index: usize,
        run: &str,
        params: Vec<String>,
        status: RunState,
        error: impl Into<String>,
    ) -> Self {
        Self {
            index,
            run: run.into(),
            file: String::new(),
            params,
            status,
            error: error.into(),
            wall_s: String::new(),
            peaks: vec![String::new(); PEAKS.len()],
        }
    }

    /// Fills the peaks from `summary`.
    pub fn with_summary(mut self, summary: &Summary) -> Self {
        self.peaks = PEAKS.iter().map(|(_, f)| number_text(f(summary))).collect();
        self
    }

    /// Sets the wall time.
    pub fn with_wall_s(mut self, wall_s: f64) -> Self {
        self.wall_s = format!("{wall_s:.4}");
        self
    }

    /// Sets the file.
    pub fn with_file(mut self, file: impl Into<String>) -> Self {
        self.file = file.into();
        self
    }

    /// The value of peak column `name`, if the row has one.
    pub fn peak(&self, name: &str) -> Option<f64> {
        let i = PEAKS.iter().position(|(n, _)| *n == name)?;
        self.peaks.get(i)?.parse().ok()
    }
}

/// A manifest: its parameter columns and its rows, in plan order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Manifest {
    /// Parameter (axis) column names.
    pub parameters: Vec<String>,
    /// Rows by ascending `index`.
    pub rows: Vec<Row>,
}

/// Appends `field` to `out` as one CSV field, quoted and escaped by `csv-core`
/// when it holds a comma, a quote or a line break, and also when it starts or
/// ends with whitespace (as the manifest always did, for readers that trim).
fn push_field(out: &mut Vec<u8>, field: &str) {
    if field.is_empty() {
        return;
    }
    let style = if field.trim() == field {
        csv_core::QuoteStyle::Necessary
    } else {
        csv_core::QuoteStyle::Always
    };
    let mut writer = csv_core::WriterBuilder::new().quote_style(style).build();
    let at = out.len();
    // `csv_core::Writer::field` writes at most 2 + 2 * len bytes (all quotes).
    out.resize(at + 2 + 2 * field.len(), 0);
    let (_, _, body) = writer.field(field.as_bytes(), &mut out[at..]);
    let (_, close) = writer.finish(&mut out[at + body..]);
    out.truncate(at + body + close);
}

fn push_record<'a>(out: &mut Vec<u8>, fields: impl IntoIterator<Item = &'a str>) {
    for (i, f) in fields.into_iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        push_field(out, f);
    }
    out.push(b'\n');
}

/// Checks that the quotes of CSV `text` are strict RFC 4180: a quoted field
/// is closed, and its closing quote is followed by a comma, a line break or
/// the end. `csv-core` reads any input (`"a"b` as `ab`, an unclosed quote to
/// the end of the file), so this keeps a damaged manifest an error that names
/// the 1-based line.
fn check_quotes(text: &str) -> Result<(), String> {
    let mut bytes = text.bytes().peekable();
    let (mut line, mut quoted, mut at_field_start) = (1, false, true);
    while let Some(b) = bytes.next() {
        match b {
            b'"' if quoted && bytes.peek() == Some(&b'"') => {
                bytes.next();
            }
            b'"' if quoted => {
                quoted = false;
                if !matches!(bytes.peek(), None | Some(b',' | b'\n' | b'\r')) {
                    return Err(format!("line {line}: text after a closing quote"));
                }
            }
            b'"' if at_field_start => quoted = true,
            b'\n' => line += 1,
            _ => {}
        }
        at_field_start = !quoted && matches!(b, b',' | b'\n');
    }
    if quoted {
        return Err(format!("line {line}: a quoted field is not closed"));
    }
    Ok(())
}

/// Splits CSV text into records of fields with `csv-core` (RFC 4180: quoted
/// fields may hold commas, doubled quotes and line breaks; blank lines are
/// skipped), after `check_quotes`. Errors give the 1-based line.
pub fn parse_csv(text: &str) -> Result<Vec<Vec<String>>, String> {
    use csv_core::ReadRecordResult as R;
    check_quotes(text)?;
    let mut reader = csv_core::Reader::new();
    let mut input = text.as_bytes();
    let (mut out, mut ends) = (vec![0u8; 1024], vec![0usize; 64]);
    let (mut n_out, mut n_ends) = (0, 0);
    let mut records = Vec::new();
    loop {
        let (result, n_in, o, e) =
            reader.read_record(input, &mut out[n_out..], &mut ends[n_ends..]);
        input = &input[n_in..];
        n_out += o;
        n_ends += e;
        match result {
            R::InputEmpty => {}
            R::OutputFull => out.resize(2 * out.len(), 0),
            R::OutputEndsFull => ends.resize(2 * ends.len(), 0),
            R::Record => {
                let mut start = 0;
                let mut record = Vec::with_capacity(n_ends);
                for &end in &ends[..n_ends] {
                    // fields end at ASCII separators of UTF-8 text: still UTF-8
                    let field = std::str::from_utf8(&out[start..end]).map_err(|_| {
                        format!("record {}: a field is not UTF-8", records.len() + 1)
                    })?;
                    record.push(field.to_owned());
                    start = end;
                }
                records.push(record);
                (n_out, n_ends) = (0, 0);
            }
            R::End => return Ok(records),
        }
    }
}

impl Manifest {
    /// An empty manifest with these parameter columns.
    pub fn new(parameters: Vec<String>) -> Self {
        Self {
            parameters,
            rows: Vec::new(),
        }
    }

    /// The column names.
    pub fn header(&self) -> Vec<&str> {
        LEADING_COLUMNS
            .iter()
            .copied()
            .chain(self.parameters.iter().map(String::as_str))
            .chain(STATUS_COLUMNS.iter().copied())
            .chain(PEAKS.iter().map(|(n, _)| *n))
            .collect()
    }

    /// The manifest as CSV text.
    pub fn to_csv(&self) -> String {
        let mut out = Vec::new();
        push_record(&mut out, self.header());
        for r in &self.rows {
            let index = r.index.to_string();
            let fields = [index.as_str(), &r.run, &r.file]
                .into_iter()
                .chain(r.params.iter().map(String::as_str))
                .chain([r.status.label(), &r.error, &r.wall_s])
                .chain(r.peaks.iter().map(String::as_str));
            push_record(&mut out, fields);
        }
        // Whole UTF-8 fields, ASCII quotes and separators: still UTF-8.
        String::from_utf8(out).expect("CSV of UTF-8 fields is UTF-8")
    }

    /// Parses manifest CSV; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, SweepError> {
        let bad = |message: String| SweepError::Manifest {
            path: path.into(),
            message,
        };
        let records = parse_csv(text).map_err(bad)?;
        let Some((header, body)) = records.split_first() else {
            return Err(bad("empty file: expected a header line".into()));
        };
        let col = |name: &str| {
            header.iter().position(|h| h == name).ok_or_else(|| {
                bad(format!(
                    "no column `{name}`: this is not a railvti sweep manifest"
                ))
            })
        };
        let (file_col, status_col) = (col("file")?, col("status")?);
        if col("index")? != 0 || col("run")? != 1 || file_col != 2 || status_col < file_col {
            return Err(bad(
                "columns out of order: expected index, run, file, parameters..., status".into(),
            ));
        }
        let parameters: Vec<String> = header[file_col + 1..status_col].to_vec();
        let (error_col, wall_col) = (col("error")?, col("wall_s")?);
        let peak_cols: Vec<Option<usize>> = PEAKS
            .iter()
            .map(|(n, _)| header.iter().position(|h| h == n))
            .collect();
        let mut rows = Vec::with_capacity(body.len());
        for (k, rec) in body.iter().enumerate() {
            let line = k + 2;
            if rec.len() == 1 && rec[0].is_empty() {
                continue;
            }
            if rec.len() != header.len() {
                return Err(bad(format!(
                    "record {line}: {} fields, expected {} like the header",
                    rec.len(),
                    header.len()
                )));
            }
            let index = rec[0].parse().map_err(|_| {
                bad(format!(
                    "record {line}: index = `{}`: expected a whole number",
                    rec[0]
                ))
            })?;
            let status = RunState::parse(&rec[status_col]).ok_or_else(|| {
                bad(format!(
                    "record {line}: status = `{}`: expected ok, failed, interrupted or missing",
                    rec[status_col]
                ))
            })?;
            rows.push(Row {
                index,
                run: rec[1].clone(),
                file: rec[file_col].clone(),
                params: rec[file_col + 1..status_col].to_vec(),
                status,
                error: rec[error_col].clone(),
                wall_s: rec[wall_col].clone(),
                peaks: peak_cols
                    .iter()
                    .map(|c| c.map(|c| rec[c].clone()).unwrap_or_default())
                    .collect(),
            });
        }
        rows.sort_by_key(|r| r.index);
        Ok(Self { parameters, rows })
    }

    /// Reads and parses the manifest at `path`.
    pub fn read(path: &Path) -> Result<Self, SweepError> {
        let text = read_text(path, MAX_MANIFEST_BYTES).map_err(|e| match e {
            TextFileError::Io(e) => SweepError::io(path, "cannot read the manifest", e),
            too_large => SweepError::Manifest {
                path: path.into(),
                message: too_large.to_string(),
            },
        })?;
        Self::parse(&text, path)
    }

    /// Writes the manifest to `path` atomically (temporary file, then rename).
    pub fn write(&self, path: &Path) -> Result<(), SweepError> {
        write_atomic(path, &self.to_csv())
    }

    /// Inserts or replaces the row of `row.index`, keeping plan order.
    pub fn put(&mut self, row: Row) {
        match self.rows.binary_search_by_key(&row.index, |r| r.index) {
            Ok(i) => self.rows[i] = row,
            Err(i) => self.rows.insert(i, row),
        }
    }

    /// Counts of rows per status: (ok, failed, interrupted, missing).
    pub fn counts(&self) -> (usize, usize, usize, usize) {
        let n = |s: RunState| self.rows.iter().filter(|r| r.status == s).count();
        (
            n(RunState::Ok),
            n(RunState::Failed),
            n(RunState::Interrupted),
            n(RunState::Missing),
        )
    }
}

/// Joins manifests of one study: rows by plan index, a row of a later manifest
/// replacing one of an earlier manifest (give them oldest first); `missing`
/// rows are ignored. An error if the parameter columns differ or one index
/// names two different runs (the manifests are of different studies).
pub fn merge(manifests: &[(String, Manifest)]) -> Result<Manifest, String> {
    let Some((_, first)) = manifests.first() else {
        return Ok(Manifest::default());
    };
    let mut out = Manifest::new(first.parameters.clone());
    let mut origin: Vec<(usize, &str)> = Vec::new();
    for (name, m) in manifests {
        if m.parameters != out.parameters {
            return Err(format!(
                "{name} has parameter columns [{}], expected [{}] like {}",
                m.parameters.join(", "),
                out.parameters.join(", "),
                manifests[0].0
            ));
        }
        for r in m.rows.iter().filter(|r| r.status != RunState::Missing) {
            if let Some(old) = out.rows.iter().find(|o| o.index == r.index)
                && old.run != r.run
            {
                let other = origin
                    .iter()
                    .find(|(i, _)| *i == r.index)
                    .map_or("", |(_, n)| n);
                return Err(format!(
                    "run {} is `{}` in {name} but `{}` in {other}: the manifests are of different studies",
                    r.index, r.run, old.run
                ));
            }
            origin.retain(|(i, _)| *i != r.index);
            origin.push((r.index, name));
            out.put(r.clone());
        }
    }
    Ok(out)
}

/// Removes the temporaries of `manifest` ([`write_atomic`]'s `.<name>.tmp-<pid>`)
/// that a sweep killed while writing it left behind. Called under the
/// manifest's lock, so no live sweep is writing one; best effort.
fn remove_stale_temporaries(manifest: &Path) {
    let (Some(dir), Some(name)) = (manifest.parent(), manifest.file_name()) else {
        return;
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name();
        let file = file.to_string_lossy();
        if let Some(pid) = file.strip_prefix(&prefix)
            && !pid.is_empty()
            && pid.bytes().all(|b| b.is_ascii_digit())
        {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Writes `text` to `path` through a temporary file in the same folder and a
/// rename, so readers see the old or the new file, never a part.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), SweepError> {
    use std::io::Write;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut tmp_name = String::new();
    let _ = write!(
        tmp_name,
        ".{}.tmp-{}",
        path.file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default(),
        std::process::id()
    );
    let tmp = dir.join(tmp_name);
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| {
            f.write_all(text.as_bytes())?;
            f.sync_all()
        })
        .and_then(|()| std::fs::rename(&tmp, path));
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        SweepError::io(path, "cannot write", e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_what_needs_quoting_and_reads_it_back() {
        let mut m = Manifest::new(vec!["case".into()]);
        let s = Summary {
            max_rail_deflection_mm: 1.25,
            separations: 2,
            ..Summary::default()
        };
        m.put(Row::new(
            1,
            "b",
            vec!["x, \"y\"".into()],
            RunState::Failed,
            "line 1\nline 2, with \"quotes\"",
        ));
        m.put(
            Row::new(0, "a", vec!["plain".into()], RunState::Ok, "")
                .with_summary(&s)
                .with_wall_s(0.5)
                .with_file("a.mcap"),
        );
        let text = m.to_csv();
        assert!(
            text.starts_with("index,run,file,case,status,error,wall_s,max_rail_deflection_mm,")
        );
        assert!(text.contains("\"x, \"\"y\"\"\""));
        let back = Manifest::parse(&text, Path::new("m.csv")).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.rows[0].peak("max_rail_deflection_mm"), Some(1.25));
        assert_eq!(back.rows[0].peak("separations"), Some(2.0));
        assert_eq!(back.counts(), (1, 1, 0, 0));
    }

    #[test]
    fn csv_records_split_on_rfc_4180_and_damaged_quoting_is_an_error() {
        let text = "a,b\r\n\"x\"\"y\",\"1\n2\"\r\n\r\nc,\n";
        let records = parse_csv(text).unwrap();
        assert_eq!(
            records,
            [vec!["a", "b"], vec!["x\"y", "1\n2"], vec!["c", ""]]
        );
        let e = parse_csv("h\n\"a\"b,c\n").unwrap_err();
        assert_eq!(e, "line 2: text after a closing quote");
        let e = parse_csv("h\nx,\"open\nmore\n").unwrap_err();
        assert_eq!(e, "line 4: a quoted field is not closed");
        let long = "x".repeat(5000);
        let wide = vec!["1"; 300].join(",");
        let records = parse_csv(&format!("{long},{wide}\n")).unwrap();
        assert_eq!((records[0][0].len(), records[0].len()), (5000, 301));
    }

    #[test]
    fn bad_manifests_are_reported_with_the_file_and_record() {
        let e = Manifest::parse("a,b\n1,2\n", Path::new("m.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("m.csv") && e.contains("no column"), "{e}");
        let m = Manifest::new(vec![]);
        let text = format!("{}x,y\n", m.to_csv());
        let e = Manifest::parse(&text, Path::new("m.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("record 2"), "{e}");
    }

    #[test]
    fn merge_prefers_later_manifests_and_rejects_other_studies() {
        let mut a = Manifest::new(vec!["p".into()]);
        a.put(Row::new(
            0,
            "p=1",
            vec!["1".into()],
            RunState::Failed,
            "boom",
        ));
        a.put(Row::new(2, "p=3", vec!["3".into()], RunState::Ok, ""));
        let mut b = Manifest::new(vec!["p".into()]);
        b.put(Row::new(0, "p=1", vec!["1".into()], RunState::Ok, ""));
        b.put(Row::new(1, "p=2", vec!["2".into()], RunState::Missing, ""));
        let m = merge(&[("a".into(), a.clone()), ("b".into(), b)]).unwrap();
        assert_eq!(m.rows.len(), 2);
        assert_eq!(m.rows[0].status, RunState::Ok);
        let mut c = Manifest::new(vec!["p".into()]);
        c.put(Row::new(2, "p=4", vec!["4".into()], RunState::Ok, ""));
        let e = merge(&[("a".into(), a.clone()), ("c".into(), c)]).unwrap_err();
        assert!(e.contains("different studies"), "{e}");
        let e = merge(&[
            ("a".into(), a),
            ("d".into(), Manifest::new(vec!["q".into()])),
        ])
        .unwrap_err();
        assert!(e.contains("parameter columns"), "{e}");
    }
}
