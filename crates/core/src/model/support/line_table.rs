//! Line data from CSV files (`track.support.modulus_csv`,
//! `track.support.sleepers_csv`): rows of numbers keyed by chainage, comma,
//! semicolon or whitespace separated, `#` comments allowed, with a header
//! line naming the columns. Every error names the file, the scenario field,
//! the line and the column.

use crate::scenario::ScenarioError;

/// Largest line-data file read (bytes): far above any real line (a row per
/// sleeper of 1000 km is about 60 MB), and a bound on what a damaged or
/// wrong path can make the reader allocate.
pub const MAX_LINE_FILE_BYTES: u64 = 256 << 20;

/// A table of numbers with named columns, rows in increasing chainage.
#[derive(Clone, Debug, PartialEq)]
pub struct LineTable {
    /// Column names (from the header, or the defaults given).
    pub columns: Vec<String>,
    /// Rows, each with one value per column.
    pub rows: Vec<Vec<f64>>,
}

impl LineTable {
    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

/// The cells of a line: comma, semicolon or whitespace separated.
pub fn cells(line: &str) -> Vec<&str> {
    line.split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter(|c| !c.is_empty())
        .collect()
}

/// Reads `path` for scenario field `field`. The first column is the
/// chainage and must increase. `allowed` lists the column names accepted
/// (the first is the chainage's); if `headerless`, a file without a header
/// line has the first of them, in order, as many as its first row has. At
/// least `min_columns` columns and `min_rows` rows. With `none_allowed`, a
/// cell `none` (after the chainage) is a value not given: NaN in the row.
pub fn read(
    path: &str,
    field: &str,
    allowed: &[&str],
    headerless: bool,
    min_columns: usize,
    min_rows: usize,
    none_allowed: bool,
) -> Result<LineTable, ScenarioError> {
    let err = |expected: String| ScenarioError::invalid(field, path, expected);
    let meta = std::fs::metadata(path).map_err(|e| err(format!("a readable CSV file ({e})")))?;
    if meta.len() > MAX_LINE_FILE_BYTES {
        return Err(err(format!(
            "a CSV file of at most {MAX_LINE_FILE_BYTES} bytes (it has {})",
            meta.len()
        )));
    }
    // bounded again while reading: the file may grow after the check above
    let text = crate::text_file::read_text(path.as_ref(), MAX_LINE_FILE_BYTES).map_err(|e| {
        err(format!(
            "a readable UTF-8 CSV file of at most {MAX_LINE_FILE_BYTES} bytes ({e})"
        ))
    })?;
    parse(
        &text,
        path,
        field,
        allowed,
        headerless,
        min_columns,
        min_rows,
        none_allowed,
    )
}

/// [`read`] of a file's `text` already read (`path` names it in errors).
#[allow(clippy::too_many_arguments)]
pub fn parse(
    text: &str,
    path: &str,
    field: &str,
    allowed: &[&str],
    headerless: bool,
    min_columns: usize,
    min_rows: usize,
    none_allowed: bool,
) -> Result<LineTable, ScenarioError> {
    let err = |expected: String| ScenarioError::invalid(field, path, expected);
    let mut columns: Option<Vec<String>> = None;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells = cells(line);
        let numbers: Option<Vec<f64>> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| match *c {
                "none" if none_allowed && i > 0 => Some(f64::NAN),
                c => c.parse::<f64>().ok(),
            })
            .collect();
        let Some(numbers) = numbers else {
            if columns.is_none() && rows.is_empty() {
                for c in &cells {
                    if !allowed.contains(c) {
                        return Err(err(format!(
                            "a header of known columns ({}); line {} names `{c}`",
                            allowed.join(", "),
                            n + 1
                        )));
                    }
                }
                if cells.first() != allowed.first() {
                    return Err(err(format!(
                        "`{}` as the first column (line {} starts with `{}`)",
                        allowed[0],
                        n + 1,
                        cells[0]
                    )));
                }
                columns = Some(cells.iter().map(|c| c.to_string()).collect());
                continue;
            }
            return Err(err(format!("rows of numbers (line {} is `{line}`)", n + 1)));
        };
        let cols = match &mut columns {
            Some(cols) => cols,
            None if headerless && numbers.len() <= allowed.len() => columns.insert(
                allowed[..numbers.len()]
                    .iter()
                    .map(|c| c.to_string())
                    .collect(),
            ),
            None => {
                return Err(err(format!(
                    "a header line naming the columns ({}) before line {}",
                    allowed.join(", "),
                    n + 1
                )));
            }
        };
        if numbers.len() != cols.len() || numbers.len() < min_columns {
            return Err(err(format!(
                "{} numbers per row ({}; line {} has {})",
                cols.len().max(min_columns),
                cols.join(", "),
                n + 1,
                numbers.len()
            )));
        }
        let given = |v: &f64| !(none_allowed && v.is_nan());
        if let Some(bad) = numbers.iter().position(|v| given(v) && !v.is_finite()) {
            return Err(err(format!(
                "finite numbers (line {} has {} = {})",
                n + 1,
                cols[bad],
                numbers[bad]
            )));
        }
        if let Some(last) = rows.last()
            && numbers[0] <= last[0]
        {
            return Err(err(format!(
                "increasing {} (line {} has {} after {})",
                cols[0],
                n + 1,
                numbers[0],
                last[0]
            )));
        }
        rows.push(numbers);
    }
    if rows.len() < min_rows {
        return Err(err(format!("at least {min_rows} rows of numbers")));
    }
    Ok(LineTable {
        columns: columns.unwrap_or_default(),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(name: &str, text: &str) -> String {
        let dir = std::env::temp_dir().join(format!("railvti-line-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    }

    const COLS: &[&str] = &["chainage_m", "modulus_mpa", "damping_kns_per_m2"];

    #[test]
    fn reads_with_and_without_a_header() {
        let p = file("a.csv", "# line\n0, 40\n10;60\n20 80\n");
        let t = read(&p, "f", COLS, true, 2, 2, false).unwrap();
        assert_eq!(t.columns, vec!["chainage_m", "modulus_mpa"]);
        assert_eq!(t.rows[2], vec![20.0, 80.0]);
        let p = file(
            "b.csv",
            "chainage_m,damping_kns_per_m2,modulus_mpa\n0,1,40\n5,2,50\n",
        );
        let t = read(&p, "f", COLS, true, 2, 2, false).unwrap();
        assert_eq!(t.column("modulus_mpa"), Some(2));
    }

    #[test]
    fn errors_name_the_file_line_and_column() {
        for (text, needle) in [
            ("0,40\n0,50\n", "increasing chainage_m (line 2"),
            ("0,40\n5,x\n", "line 2 is `5,x`"),
            ("chainage_m,speed\n0,1\n", "names `speed`"),
            ("0,40\n5,inf\n", "modulus_mpa = inf"),
            ("0,40,1\n5,50\n", "line 2 has 2"),
            ("0,40\n", "at least 2 rows"),
        ] {
            let p = file("bad.csv", text);
            let e = read(&p, "track.support.modulus_csv", COLS, true, 2, 2, false)
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
            assert!(e.contains("track.support.modulus_csv") && e.contains("bad.csv"));
        }
        let e = read("/nonexistent/x.csv", "f", COLS, true, 2, 2, false).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/x.csv"));
    }
}
