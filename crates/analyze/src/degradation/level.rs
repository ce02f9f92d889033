//! The settled longitudinal level's standard deviation per window, step by
//! step: the `level_std` table.
//!
//! A step's level is `DIR/steps/NNNN/level.csv` (header `x_m,r_mm`, one row
//! per rail node, the rail lowered positive); a step without the file ran
//! on a flat level (0 everywhere). Windows of `window_m` start at the
//! level's first node and tile it; only windows wholly inside it are kept,
//! a shorter remainder at the far end is left out (and said). A window
//! holds the nodes with `from_m <= x < to_m` (the last window also its end
//! node), and its `level_std_mm` is their standard deviation about their
//! mean, over the nodes' count (population, not `n - 1`); null for a window
//! without a node.

use std::path::{Path, PathBuf};

use polars::prelude::DataFrame;

use super::records::DegradationLoop;
use crate::error::AnalyzeError;
use crate::table::{Cell, FinishFrame, TableBuilder};

/// A step's level file in its folder.
pub const LEVEL_FILE: &str = "level.csv";
/// The largest level file read (bytes), as the line data's CSV files.
pub const MAX_LEVEL_BYTES: u64 = 256 << 20;
/// The default window (m).
pub const DEFAULT_WINDOW_M: f64 = 200.0;

/// A settled level: the rail nodes' chainage and level.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// Chainage of each node (m, increasing).
    pub x_m: Vec<f64>,
    /// The rail's level at each node (mm, lowered positive).
    pub r_mm: Vec<f64>,
}

/// Reads a level file (refused naming the file and line when malformed).
pub fn read_level(path: &Path) -> Result<Level, AnalyzeError> {
    let bad = |message: String| AnalyzeError::BadFile {
        path: path.to_path_buf(),
        message,
    };
    let text = railvti_core::read_text(path, MAX_LEVEL_BYTES).map_err(|e| bad(e.to_string()))?;
    parse_level(&text).map_err(bad)
}

/// The level of a file's `text`, or what is wrong with it.
pub fn parse_level(text: &str) -> Result<Level, String> {
    let mut lines = text.lines();
    let header = lines.next().map(str::trim);
    if header != Some("x_m,r_mm") {
        return Err(format!(
            "line 1: header {:?}: expected \"x_m,r_mm\"",
            header.unwrap_or("")
        ));
    }
    let mut level = Level {
        x_m: Vec::new(),
        r_mm: Vec::new(),
    };
    for (i, row) in lines.enumerate() {
        let number = i + 2;
        let fields: Vec<&str> = row.trim().split(',').map(str::trim).collect();
        let [x, r] = fields[..] else {
            return Err(format!(
                "line {number}: {row:?}: expected two numbers, x_m,r_mm"
            ));
        };
        let num = |name: &str, s: &str| -> Result<f64, String> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {number}: {name} = {s:?}: expected a finite number"))
        };
        let (x, r) = (num("x_m", x)?, num("r_mm", r)?);
        if let Some(&before) = level.x_m.last()
            && x <= before
        {
            return Err(format!(
                "line {number}: x_m = {x} after {before}: expected increasing chainages"
            ));
        }
        level.x_m.push(x);
        level.r_mm.push(r);
    }
    if level.x_m.len() < 2 {
        return Err("fewer than two rows: no level to window".into());
    }
    Ok(level)
}

/// The windows wholly inside `from_m..=to_m`, `window_m` long, from its
/// start, and the length of the remainder left out (m).
pub fn windows(from_m: f64, to_m: f64, window_m: f64) -> (Vec<(f64, f64)>, f64) {
    let span = to_m - from_m;
    // a hair of tolerance, so a span of exactly n windows gives n
    let n = (span / window_m * (1.0 + 1e-12)).floor().max(0.0) as usize;
    let w: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let a = from_m + k as f64 * window_m;
            let b = if k + 1 == n && (to_m - (a + window_m)).abs() <= 1e-9 * window_m {
                to_m
            } else {
                a + window_m
            };
            (a, b)
        })
        .collect();
    let covered = w.last().map_or(from_m, |&(_, b)| b);
    (w, (to_m - covered).max(0.0))
}

/// The standard deviation of `level` in each window (mm; None: no node).
pub fn window_stds(level: &Level, windows: &[(f64, f64)]) -> Vec<Option<f64>> {
    let end = level.x_m.last().copied().unwrap_or(f64::NAN);
    windows
        .iter()
        .map(|&(a, b)| {
            let inside: Vec<f64> = level
                .x_m
                .iter()
                .zip(&level.r_mm)
                .filter(|(x, _)| a <= **x && (**x < b || (b == end && **x == b)))
                .map(|(_, r)| *r)
                .collect();
            if inside.is_empty() {
                return None;
            }
            let n = inside.len() as f64;
            let mean = inside.iter().sum::<f64>() / n;
            Some((inside.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt())
        })
        .collect()
}

/// The `level_std` table and its notes (steps left out, the remainder).
pub struct LevelStd {
    /// `step, mgt, from_m, to_m, level_std_mm`.
    pub table: DataFrame,
    /// The windows (m).
    pub windows: Vec<(f64, f64)>,
    /// The largest window's standard deviation of the last record's level
    /// (mm; None: no window, or its level unknown).
    pub last_max_mm: Option<f64>,
    /// What was left out, for stderr.
    pub notes: Vec<String>,
}

/// The `level_std` table of `l`'s steps in windows of `window_m`.
pub fn level_std(l: &DegradationLoop, window_m: f64) -> Result<LevelStd, AnalyzeError> {
    let mut notes = Vec::new();
    // each step's level: read, flat (no file), or unknown (no step folder)
    let mut levels: Vec<(usize, f64, Option<Level>)> = Vec::new();
    let mut missing = Vec::new();
    for r in &l.records {
        let dir = l.step_dir(r.step);
        let path: PathBuf = dir.join(LEVEL_FILE);
        if path.exists() {
            levels.push((r.step, r.mgt_before, Some(read_level(&path)?)));
        } else if dir.is_dir() {
            levels.push((r.step, r.mgt_before, None));
        } else {
            missing.push(r.step);
        }
    }
    if !missing.is_empty() {
        notes.push(format!(
            "level_std: no folder {} for steps {:?}: their level is unknown, left out",
            l.dir.join("steps").display(),
            missing
        ));
    }
    // the chainages: the first level file's nodes, else the sleepers' span
    let (from_m, to_m) = match levels.iter().find_map(|(_, _, v)| v.as_ref()) {
        Some(v) => (v.x_m[0], v.x_m[v.x_m.len() - 1]),
        None => {
            let x = &l.records[0].sleeper_x_m;
            (x[0], x[x.len() - 1])
        }
    };
    let (windows, remainder_m) = windows(from_m, to_m, window_m);
    if windows.is_empty() {
        notes.push(format!(
            "level_std: the level from {from_m} to {to_m} m is shorter than one window of {window_m} m (--window-m): no window"
        ));
    } else if remainder_m > 1e-9 * window_m {
        notes.push(format!(
            "level_std: the last {} m of the level (to {to_m} m) are shorter than a window of {window_m} m: left out",
            crate::report::significant(remainder_m, 4)
        ));
    }
    let mut t = TableBuilder::new();
    let mut last_max_mm = None;
    for (step, mgt, level) in &levels {
        let stds = match level {
            Some(v) => window_stds(v, &windows),
            None => vec![Some(0.0); windows.len()],
        };
        if *step == l.last().step {
            last_max_mm = stds.iter().flatten().copied().reduce(f64::max);
        }
        for (&(a, b), s) in windows.iter().zip(stds) {
            t.set("step", Cell::Int(*step as i64));
            t.set("mgt", Cell::Float(*mgt));
            t.set("from_m", Cell::Float(a));
            t.set("to_m", Cell::Float(b));
            t.set("level_std_mm", s.map_or(Cell::Null, Cell::Float));
            t.end_row();
        }
    }
    let table = if t.rows() == 0 {
        empty_table()?
    } else {
        t.finish_frame("level_std")?
    };
    Ok(LevelStd {
        table,
        windows,
        last_max_mm,
        notes,
    })
}

/// The `level_std` table without rows (its columns typed).
fn empty_table() -> Result<DataFrame, AnalyzeError> {
    use polars::prelude::{Column, DataType};
    let columns = vec![
        Column::new_empty("step".into(), &DataType::Int64),
        Column::new_empty("mgt".into(), &DataType::Float64),
        Column::new_empty("from_m".into(), &DataType::Float64),
        Column::new_empty("to_m".into(), &DataType::Float64),
        Column::new_empty("level_std_mm".into(), &DataType::Float64),
    ];
    DataFrame::new(0, columns).map_err(crate::error::polars_err(
        "building the empty level_std table",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(to_m: f64, step_m: f64, amplitude_mm: f64, wavelength_m: f64) -> Level {
        let n = (to_m / step_m).round() as usize;
        let x_m: Vec<f64> = (0..=n).map(|i| i as f64 * step_m).collect();
        let r_mm = x_m
            .iter()
            .map(|x| 0.3 + amplitude_mm * (2.0 * std::f64::consts::PI * x / wavelength_m).sin())
            .collect();
        Level { x_m, r_mm }
    }

    #[test]
    fn a_sine_over_whole_wavelengths_has_the_std_of_its_amplitude_over_root_two() {
        // 410 m of nodes every 0.5 m: two windows of 200 m, 10 m left out
        let level = sine(410.0, 0.5, 2.0, 25.0);
        let (w, rest) = windows(0.0, 410.0, 200.0);
        assert_eq!(w, [(0.0, 200.0), (200.0, 400.0)]);
        assert!((rest - 10.0).abs() < 1e-9, "{rest}");
        for s in window_stds(&level, &w) {
            let s = s.unwrap();
            assert!((s - 2.0 / 2f64.sqrt()).abs() < 1e-12, "{s}");
        }
        // a flat level: 0
        let flat = Level {
            r_mm: vec![1.5; level.x_m.len()],
            ..level
        };
        assert_eq!(window_stds(&flat, &w), [Some(0.0), Some(0.0)]);
    }

    #[test]
    fn windows_tile_the_level_and_the_last_holds_the_end_node() {
        let (w, rest) = windows(0.0, 400.0, 200.0);
        assert_eq!((w.clone(), rest), (vec![(0.0, 200.0), (200.0, 400.0)], 0.0));
        let level = Level {
            x_m: vec![0.0, 100.0, 200.0, 300.0, 400.0],
            r_mm: vec![0.0, 2.0, 0.0, 0.0, 4.0],
        };
        // [0, 200): 0, 2 -> 1; [200, 400]: 0, 0, 4 -> sqrt(32/9)
        let s = window_stds(&level, &w);
        assert_eq!(s[0], Some(1.0));
        assert!((s[1].unwrap() - (32.0f64 / 9.0).sqrt()).abs() < 1e-15);
        assert_eq!(windows(0.0, 80.0, 200.0), (vec![], 80.0));
        // a window between two nodes holds none
        assert_eq!(window_stds(&level, &[(10.0, 20.0)]), [None]);
    }

    #[test]
    fn a_malformed_level_is_refused_naming_the_line() {
        assert!(parse_level("x_m,r_mm\n0,0\n1,0.5\n").is_ok());
        assert!(parse_level("x_m,r_mm\r\n0,0\r\n1,0.5\r\n").is_ok());
        let e = |t: &str| parse_level(t).unwrap_err();
        assert!(
            e("x,r\n0,0\n").starts_with("line 1: header"),
            "{}",
            e("x,r\n")
        );
        assert!(e("x_m,r_mm\n0,0\n1\n").starts_with("line 3: \"1\": expected two numbers"));
        assert!(e("x_m,r_mm\n0,0\n1,abc\n").starts_with("line 3: r_mm = \"abc\""));
        assert!(e("x_m,r_mm\n0,0\n1,inf\n").contains("a finite number"));
        assert!(e("x_m,r_mm\n0,0\n0,1\n").contains("expected increasing chainages"));
        assert!(e("x_m,r_mm\n0,0\n").contains("fewer than two rows"));
        assert!(e("").starts_with("line 1: header \"\""));
    }
}
