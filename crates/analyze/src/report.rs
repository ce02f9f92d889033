//! Readable tables on stdout: the runs that were read (with the scenario keys
//! that differ between them), the main peaks and the fits. The full tables
//! go to files with `--format csv|json|parquet --out DIR`.

use std::fmt::Write as _;

use polars::prelude::*;

use super::runs::FILE_COLUMN;
use super::table::{Cell, cell_from_any};

/// Peaks shown on stdout, when present.
const MAIN_PEAKS: &[&str] = &[
    "max_rail_deflection_mm",
    "rd_mm_per_t",
    "max_contact_force_kn",
    "min_contact_force_kn",
    "dynamic_factor",
    "contact_loss_count",
    "contact_loss_duration_s",
    "peak_axial_force_kn",
];

/// Fit columns shown on stdout.
const FIT_COLUMNS: &[&str] = &[
    "y", "x", "model", "group", "n", "a", "b", "r2", "se_b", "x_min", "x_max", "status",
];

/// Formats a number readably: 5 significant digits without trailing zeros,
/// scientific when very large or small.
pub fn number(v: f64) -> String {
    significant(v, 5)
}

/// `v` with `digits` significant digits, trailing zeros dropped.
pub fn significant(v: f64, digits: i32) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return v.to_string();
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        let s = format!("{v:.p$e}", p = (digits - 1).max(0) as usize);
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    } else {
        let decimals = (digits - 1 - mag).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

fn cell_text(c: &Cell) -> String {
    match c {
        Cell::Null => "-".into(),
        Cell::Float(f) => number(*f),
        other => other.to_text().unwrap_or_default(),
    }
}

/// Renders columns of `df` as an aligned text table (numbers right-aligned).
pub fn render(df: &DataFrame, columns: &[String]) -> String {
    let cols: Vec<&Column> = columns.iter().filter_map(|c| df.column(c).ok()).collect();
    let headers: Vec<String> = cols.iter().map(|c| c.name().to_string()).collect();
    let mut cells: Vec<Vec<String>> = Vec::with_capacity(df.height());
    for i in 0..df.height() {
        cells.push(
            cols.iter()
                .map(|c| {
                    c.get(i)
                        .map(|v| cell_text(&cell_from_any(&v)))
                        .unwrap_or_default()
                })
                .collect(),
        );
    }
    let widths: Vec<usize> = (0..cols.len())
        .map(|j| {
            cells
                .iter()
                .map(|r| r[j].chars().count())
                .chain([headers[j].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let numeric: Vec<bool> = cols
        .iter()
        .map(|c| c.dtype().is_primitive_numeric())
        .collect();
    let mut out = String::new();
    let line = |out: &mut String, row: &[String]| {
        let parts: Vec<String> = row
            .iter()
            .enumerate()
            .map(|(j, s)| {
                if numeric[j] {
                    format!("{s:>w$}", w = widths[j])
                } else {
                    format!("{s:<w$}", w = widths[j])
                }
            })
            .collect();
        let _ = writeln!(out, "  {}", parts.join("  ").trim_end());
    };
    line(&mut out, &headers);
    let _ = writeln!(
        out,
        "  {}",
        widths
            .iter()
            .map(|w| "-".repeat(*w))
            .collect::<Vec<_>>()
            .join("  ")
    );
    for r in &cells {
        line(&mut out, r);
    }
    out
}

/// Every column of `df`, readably.
pub fn render_all(df: &DataFrame) -> String {
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|c| c.to_string())
        .collect();
    render(df, &names)
}

/// Scenario columns whose value differs between runs (or a few key ones for one run).
fn varying_columns(runs: &DataFrame) -> Vec<String> {
    let mut out = Vec::new();
    for c in runs.columns() {
        let name = c.name().as_str();
        if matches!(
            name,
            FILE_COLUMN | "bytes" | "messages" | "complete" | "status" | "name"
        ) || name.starts_with("run.")
            || name.starts_with("summary.")
        {
            continue;
        }
        if c.n_unique().is_ok_and(|n| n > 1) {
            out.push(name.to_string());
        }
    }
    if runs.height() == 1 || out.is_empty() {
        for k in ["track.support.modulus_mpa", "vehicle.speed_kmh"] {
            if runs.column(k).is_ok() && !out.iter().any(|o| o == k) {
                out.push(k.into());
            }
        }
    }
    out
}

/// The runs table for stdout.
pub fn runs(runs: &DataFrame) -> String {
    let mut cols: Vec<String> = [FILE_COLUMN, "name", "status", "complete", "messages"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    cols.extend(varying_columns(runs));
    render(runs, &cols)
}

/// The main peaks for stdout.
pub fn peaks(peaks: &DataFrame) -> String {
    let mut cols = vec![FILE_COLUMN.to_string()];
    cols.extend(MAIN_PEAKS.iter().map(|s| s.to_string()));
    for c in peaks.get_column_names() {
        let n = c.as_str();
        if n.starts_with("vehicle.")
            && n.contains("carbody")
            && n.contains("max_abs_")
            && !n.ends_with(".t_s")
            && !n.ends_with(".x_m")
        {
            cols.push(n.to_string());
        }
    }
    render(peaks, &cols)
}

/// The fits for stdout.
pub fn fits(fits: &DataFrame) -> String {
    render(
        fits,
        &FIT_COLUMNS
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
    )
}

/// Shortens the `file` column to the part after the files' common folder.
pub fn short_files(df: &DataFrame) -> DataFrame {
    let Ok(col) = df.column(FILE_COLUMN).and_then(|c| c.str().cloned()) else {
        return df.clone();
    };
    let paths: Vec<String> = col
        .iter()
        .map(|s| s.unwrap_or_default().to_string())
        .collect();
    let common = common_dir(&paths);
    let short: Vec<String> = paths
        .iter()
        .map(|p| {
            p.strip_prefix(&common)
                .unwrap_or(p)
                .trim_start_matches('/')
                .to_string()
        })
        .collect();
    let mut out = df.clone();
    let _ = out.with_column(Column::new(FILE_COLUMN.into(), short));
    out
}

fn common_dir(paths: &[String]) -> String {
    let Some(first) = paths.first() else {
        return String::new();
    };
    let mut prefix: &str = first.rsplit_once('/').map_or("", |(d, _)| d);
    for p in paths {
        while !(prefix.is_empty() || p.starts_with(prefix) && p[prefix.len()..].starts_with('/')) {
            prefix = prefix.rsplit_once('/').map_or("", |(d, _)| d);
        }
    }
    prefix.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_readable() {
        assert_eq!(number(1.23456789), "1.2346");
        assert_eq!(number(123.456), "123.46");
        assert_eq!(number(10.0), "10");
        assert_eq!(number(0.005), "0.005");
        assert_eq!(number(0.000012), "1.2e-5");
        assert_eq!(number(-1.0e7), "-1e7");
        assert_eq!(number(0.0), "0");
    }

    #[test]
    fn common_folder_is_stripped() {
        assert_eq!(
            common_dir(&["runs/a/x.mcap".into(), "runs/b/y.mcap".into()]),
            "runs"
        );
        assert_eq!(common_dir(&["x.mcap".into()]), "");
    }
}
