//! `railvti analyze line`: the envelopes along the line (`/line/envelope`)
//! as a table by chainage, hot spots, threshold exceedances and a plot.
//!
//! The `line` table has one row per chainage bin of each log: `file`,
//! `name` and `status` (the run's, as in the runs table; with several logs
//! also the scenario keys whose values differ between them), `chainage_m`,
//! and the envelope quantities ([`QUANTITIES`]) in mm and kN, converted as
//! the run summary converts ([`to_mm`], [`to_kn`]), so the column maxima
//! are the summary's `max_rail_deflection_mm` and `max_contact_force_kn` to
//! the bit. A bin the run never reached is null. The sleepers' pad and
//! ballast forces (discrete support) go to the bin nearest each sleeper (the
//! largest where a bin holds several). The last column, `support_modulus_mpa`,
//! is the support there (`bins[].support_modulus_n_per_m2` in MPa: the
//! foundation's modulus, or the nearest sleeper's equivalent modulus, 0 at a
//! missing or hanging sleeper; null in a log older than the field).
//!
//! Hot spots ([`hot_spots`]): the highest bin of a quantity, then the highest
//! bin at least `spacing_m` from every one taken, and so on, so one peak (the
//! few bins around a dipped weld) gives one entry. Exceedances
//! ([`exceedances`]): every stretch of consecutive bins above a threshold.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use polars::prelude::DataFrame;

use super::error::AnalyzeError;
use super::load::{ChannelFilter, RunLog, read_log};
use super::runs::{FILE_COLUMN, scenario_of, typed};
use super::table::{Cell, FinishFrame, TableBuilder};
use railvti_log::peaks::fields::{self, envelope};
use railvti_log::peaks::{to_kn, to_mm};

/// The chainage column.
pub const CHAINAGE: &str = "chainage_m";
/// Column: the largest rail deflection of a bin (mm, positive down).
pub const MAX_DEFLECTION: &str = "max_rail_deflection_mm";
/// Column: the largest contact force of a bin (kN).
pub const MAX_FORCE: &str = "max_contact_force_kn";
/// Column: the support modulus at a bin (MPa).
pub const SUPPORT_MODULUS: &str = "support_modulus_mpa";
/// The field of `/line/envelope`'s bins it comes from (N/m per m of rail = Pa).
pub const SUPPORT_MODULUS_FIELD: &str = "support_modulus_n_per_m2";

/// One quantity of the `line` table: its column, the array and field of
/// `/line/envelope` it comes from, and its unit conversion.
pub type Quantity = (&'static str, &'static str, &'static str, fn(f64) -> f64);

/// The envelope quantities of the `line` table, and the support, in column order.
pub const QUANTITIES: [Quantity; 9] = [
    (
        MAX_DEFLECTION,
        envelope::BINS,
        envelope::MAX_RAIL_W_M,
        to_mm,
    ),
    (
        "max_rail_deflection_mm.t_s",
        envelope::BINS,
        envelope::MAX_RAIL_W_T_S,
        same,
    ),
    (
        "min_rail_deflection_mm",
        envelope::BINS,
        envelope::MIN_RAIL_W_M,
        to_mm,
    ),
    (MAX_FORCE, envelope::BINS, envelope::MAX_FORCE_N, to_kn),
    (
        "max_contact_force_kn.t_s",
        envelope::BINS,
        envelope::MAX_FORCE_T_S,
        same,
    ),
    (
        "min_contact_force_kn",
        envelope::BINS,
        envelope::MIN_FORCE_N,
        to_kn,
    ),
    (
        "max_pad_force_kn",
        envelope::SLEEPERS,
        envelope::MAX_PAD_FORCE_N,
        to_kn,
    ),
    (
        "max_ballast_force_kn",
        envelope::SLEEPERS,
        envelope::MAX_BALLAST_FORCE_N,
        to_kn,
    ),
    (
        SUPPORT_MODULUS,
        envelope::BINS,
        SUPPORT_MODULUS_FIELD,
        to_mpa,
    ),
];

fn same(x: f64) -> f64 {
    x
}

/// Pa to MPa (a division, so 62.3e6 Pa reads 62.3 MPa exactly).
fn to_mpa(x: f64) -> f64 {
    x / 1e6
}

/// The quantities hot spots and thresholds apply to (not the times).
pub fn value_columns() -> Vec<&'static str> {
    QUANTITIES
        .iter()
        .map(|q| q.0)
        .filter(|n| !n.ends_with(".t_s"))
        .collect()
}

/// The envelopes of one log by chainage bin.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// The log file.
    pub file: String,
    /// Scenario name.
    pub name: Option<String>,
    /// Run status (`complete`, `interrupted`, `diverged`).
    pub status: Option<String>,
    /// The scenario, key by key (value text).
    pub scenario: BTreeMap<String, String>,
    /// Chainage step between bins (m).
    pub step_m: f64,
    /// Chainage of every bin (m).
    pub chainage_m: Vec<f64>,
    /// Per quantity of [`QUANTITIES`], in that order: the value of every bin.
    pub values: Vec<Vec<Option<f64>>>,
}

impl Line {
    /// The values of column `name` (one of [`QUANTITIES`]).
    pub fn column(&self, name: &str) -> Option<&[Option<f64>]> {
        let i = QUANTITIES.iter().position(|q| q.0 == name)?;
        Some(&self.values[i])
    }
}

/// Reads the envelopes of the log at `path`.
pub fn read_line(path: &Path) -> Result<Line, AnalyzeError> {
    let filter = ChannelFilter::Only(BTreeSet::from([envelope::TOPIC.to_string()]));
    let log = read_log(path, &filter)?;
    line_of(&log)
}

/// The envelopes of `log`. Errors if it has no `/line/envelope` messages
/// (a run that did not finish, or a log older than the channel).
pub fn line_of(log: &RunLog) -> Result<Line, AnalyzeError> {
    let scenario = scenario_of(log)?.clone();
    let Some(df) = log.table(envelope::TOPIC) else {
        return Err(AnalyzeError::MissingChannel {
            path: log.path.clone(),
            peak: "the line table".into(),
            channel: envelope::TOPIC.into(),
            present: log.topics(),
        });
    };
    let ch = super::columns::Channel::new(df, envelope::TOPIC);
    let column = |array: &str, field: &str| -> Result<Vec<Option<f64>>, AnalyzeError> {
        let name = envelope::column(array, field);
        if ch.names().contains(&name.as_str()) {
            ch.f64s(&name, 1.0)
        } else {
            Ok(vec![None; df.height()])
        }
    };
    let step_m = if ch.names().contains(&"step_m") {
        ch.f64s("step_m", 1.0)?.into_iter().flatten().next()
    } else {
        None
    }
    .unwrap_or(f64::NAN);
    let bin_x = column(envelope::BINS, envelope::X_M)?;
    let sleeper_x = column(envelope::SLEEPERS, envelope::X_M)?;
    let rows: Vec<usize> = (0..df.height()).filter(|&i| bin_x[i].is_some()).collect();
    let chainage_m: Vec<f64> = rows.iter().filter_map(|&i| bin_x[i]).collect();
    let mut values = Vec::with_capacity(QUANTITIES.len());
    for (_, array, field, convert) in QUANTITIES {
        let raw = column(array, field)?;
        if array == envelope::BINS {
            values.push(rows.iter().map(|&i| raw[i].map(convert)).collect());
            continue;
        }
        // per sleeper: into the nearest bin, the largest where several
        let mut v: Vec<Option<f64>> = vec![None; chainage_m.len()];
        for (x, f) in sleeper_x.iter().zip(&raw) {
            let (Some(x), Some(f)) = (x, f) else { continue };
            if chainage_m.is_empty() || step_m.is_nan() || step_m <= 0.0 {
                break;
            }
            let k = ((x - chainage_m[0]) / step_m).round().max(0.0) as usize;
            let k = k.min(chainage_m.len() - 1);
            let f = convert(*f);
            if v[k].is_none_or(|old| f > old) {
                v[k] = Some(f);
            }
        }
        values.push(v);
    }
    let summary = log.metadata.get(fields::SUMMARY_RECORD);
    Ok(Line {
        file: log.path.display().to_string(),
        name: scenario.get("name").cloned(),
        status: summary.and_then(|s| s.get(fields::SUMMARY_STATUS)).cloned(),
        scenario,
        step_m,
        chainage_m,
        values,
    })
}

/// The scenario keys whose values differ between `lines`.
fn varying_keys(lines: &[Line]) -> Vec<String> {
    let mut keys: BTreeSet<&String> = BTreeSet::new();
    for l in lines {
        keys.extend(l.scenario.keys());
    }
    keys.into_iter()
        .filter(|k| k.as_str() != "name")
        .filter(|k| {
            let values: BTreeSet<Option<&String>> =
                lines.iter().map(|l| l.scenario.get(*k)).collect();
            values.len() > 1
        })
        .cloned()
        .collect()
}

/// The `line` table of `lines` (see the module docs for the columns).
pub fn line_table(lines: &[Line]) -> Result<DataFrame, AnalyzeError> {
    let varying = varying_keys(lines);
    let mut t = TableBuilder::new();
    let text = |s: &Option<String>| s.as_deref().map_or(Cell::Null, |s| Cell::Str(s.into()));
    for l in lines {
        let file = Cell::Str(l.file.as_str().into());
        let (name, status) = (text(&l.name), text(&l.status));
        let keys: Vec<(&str, Cell)> = varying
            .iter()
            .map(|k| {
                (
                    k.as_str(),
                    l.scenario.get(k).map_or(Cell::Null, |v| typed(v)),
                )
            })
            .collect();
        for (k, &x) in l.chainage_m.iter().enumerate() {
            t.set(FILE_COLUMN, file.clone());
            t.set("name", name.clone());
            t.set("status", status.clone());
            for (key, cell) in &keys {
                t.set(key, cell.clone());
            }
            t.set(CHAINAGE, Cell::Float(x));
            for (q, v) in QUANTITIES.iter().zip(&l.values) {
                t.set(q.0, v[k].map_or(Cell::Null, Cell::Float));
            }
            t.end_row();
        }
    }
    t.finish_frame("the line table")
}

/// A user threshold on a line column, `COLUMN=VALUE` (`--threshold`).
#[derive(Clone, Debug, PartialEq)]
pub struct Threshold {
    /// One of [`value_columns`].
    pub column: String,
    /// Exceeded where the column is above it (in the column's unit).
    pub value: f64,
}

impl std::str::FromStr for Threshold {
    type Err = AnalyzeError;

    fn from_str(s: &str) -> Result<Self, AnalyzeError> {
        // the syntax is `analyze stats`' (one definition of COLUMN=VALUE)
        let t: railvti_stats::Threshold =
            s.parse()
                .map_err(|e: railvti_stats::BadInput| AnalyzeError::Usage {
                    option: e.option,
                    message: e.message,
                })?;
        if !value_columns().contains(&t.column.as_str()) {
            return Err(AnalyzeError::UnknownColumn {
                option: format!("--threshold {s}"),
                name: t.column,
                table: "line".into(),
                hint: format!(" (valid: {})", value_columns().join(", ")),
            });
        }
        Ok(Self {
            column: t.column,
            value: t.value,
        })
    }
}

/// One hot spot: a bin and its value.
#[derive(Clone, Debug, PartialEq)]
pub struct HotSpot {
    /// Rank, from 1 (highest).
    pub rank: usize,
    /// Chainage of the bin (m).
    pub chainage_m: f64,
    /// Its value.
    pub value: f64,
    /// When it occurred (s), if the column has a time.
    pub t_s: Option<f64>,
}

/// The `top` highest bins of `column`, each at least `spacing_m` from every
/// higher one taken (ties: the lower chainage first).
pub fn hot_spots(line: &Line, column: &str, top: usize, spacing_m: f64) -> Vec<HotSpot> {
    let Some(values) = line.column(column) else {
        return Vec::new();
    };
    let times = line.column(&format!("{column}.t_s"));
    let mut order: Vec<(usize, f64)> = values
        .iter()
        .enumerate()
        .filter_map(|(k, v)| v.filter(|v| v.is_finite()).map(|v| (k, v)))
        .collect();
    order.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut taken: Vec<HotSpot> = Vec::new();
    for (k, v) in order {
        if taken.len() >= top {
            break;
        }
        let x = line.chainage_m[k];
        if taken.iter().all(|h| (h.chainage_m - x).abs() >= spacing_m) {
            taken.push(HotSpot {
                rank: taken.len() + 1,
                chainage_m: x,
                value: v,
                t_s: times.and_then(|t| t[k]),
            });
        }
    }
    taken
}

/// A stretch of consecutive bins above a threshold.
#[derive(Clone, Debug, PartialEq)]
pub struct Exceedance {
    /// Chainage of its first bin (m).
    pub from_m: f64,
    /// Chainage of its last bin (m).
    pub to_m: f64,
    /// Bins in it.
    pub bins: usize,
    /// Its highest value.
    pub peak: f64,
    /// Where (m).
    pub peak_chainage_m: f64,
}

/// Every stretch of consecutive bins where `t.column` is above `t.value`.
pub fn exceedances(line: &Line, t: &Threshold) -> Vec<Exceedance> {
    let Some(values) = line.column(&t.column) else {
        return Vec::new();
    };
    let mut out: Vec<Exceedance> = Vec::new();
    let mut open = false;
    for (k, v) in values.iter().enumerate() {
        let x = line.chainage_m[k];
        match v.filter(|v| *v > t.value) {
            Some(v) => {
                if open && let Some(e) = out.last_mut() {
                    e.to_m = x;
                    e.bins += 1;
                    if v > e.peak {
                        (e.peak, e.peak_chainage_m) = (v, x);
                    }
                } else {
                    out.push(Exceedance {
                        from_m: x,
                        to_m: x,
                        bins: 1,
                        peak: v,
                        peak_chainage_m: x,
                    });
                }
                open = true;
            }
            None => open = false,
        }
    }
    out
}

/// The hot spots of every line and quantity as a table: `file`, `quantity`,
/// `rank`, `chainage_m`, `value`, `t_s`.
pub fn hot_spot_table(
    lines: &[Line],
    columns: &[&str],
    top: usize,
    spacing_m: f64,
) -> Result<DataFrame, AnalyzeError> {
    let mut t = TableBuilder::new();
    for l in lines {
        for &c in columns {
            for h in hot_spots(l, c, top, spacing_m) {
                t.push_row([
                    (FILE_COLUMN, Cell::Str(l.file.as_str().into())),
                    ("quantity", Cell::Str(c.into())),
                    ("rank", Cell::Int(h.rank as i64)),
                    (CHAINAGE, Cell::Float(h.chainage_m)),
                    ("value", Cell::Float(h.value)),
                    ("t_s", h.t_s.map_or(Cell::Null, Cell::Float)),
                ]);
            }
        }
    }
    t.finish_frame("the hot spots")
}

/// The exceedances of every line and threshold as a table: `file`,
/// `quantity`, `threshold`, `from_m`, `to_m`, `bins`, `peak`, `peak_chainage_m`.
pub fn exceedance_table(
    lines: &[Line],
    thresholds: &[Threshold],
) -> Result<DataFrame, AnalyzeError> {
    let mut t = TableBuilder::new();
    for l in lines {
        for th in thresholds {
            for e in exceedances(l, th) {
                t.push_row([
                    (FILE_COLUMN, Cell::Str(l.file.as_str().into())),
                    ("quantity", Cell::Str(th.column.as_str().into())),
                    ("threshold", Cell::Float(th.value)),
                    ("from_m", Cell::Float(e.from_m)),
                    ("to_m", Cell::Float(e.to_m)),
                    ("bins", Cell::Int(e.bins as i64)),
                    ("peak", Cell::Float(e.peak)),
                    ("peak_chainage_m", Cell::Float(e.peak_chainage_m)),
                ]);
            }
        }
    }
    t.finish_frame("the threshold exceedances")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(values: &[Option<f64>]) -> Line {
        let mut all = vec![vec![None; values.len()]; QUANTITIES.len()];
        let force = QUANTITIES.iter().position(|q| q.0 == MAX_FORCE).unwrap();
        all[force] = values.to_vec();
        Line {
            file: "f.mcap".into(),
            name: Some("n".into()),
            status: Some("complete".into()),
            scenario: BTreeMap::new(),
            step_m: 1.0,
            chainage_m: (0..values.len()).map(|k| k as f64).collect(),
            values: all,
        }
    }

    #[test]
    fn hot_spots_keep_their_distance() {
        let v: Vec<Option<f64>> = [1.0, 5.0, 4.9, 4.8, 1.0, 1.0, 3.0, 1.0, 2.0, 1.0]
            .into_iter()
            .map(Some)
            .collect();
        let l = line(&v);
        let h = hot_spots(&l, MAX_FORCE, 3, 3.0);
        let at: Vec<(f64, f64)> = h.iter().map(|h| (h.chainage_m, h.value)).collect();
        // 4.9 and 4.8 are the same peak as 5.0; 2.0 at 8 is 2 m from 3.0 at 6
        assert_eq!(at, [(1.0, 5.0), (6.0, 3.0), (9.0, 1.0)]);
        assert_eq!(h[0].rank, 1);
        let h = hot_spots(&l, MAX_FORCE, 10, 0.0);
        assert_eq!(h.len(), 10);
        assert!(hot_spots(&line(&[None, None]), MAX_FORCE, 3, 1.0).is_empty());
    }

    #[test]
    fn exceedances_are_stretches_above_the_threshold() {
        let v = [
            Some(1.0),
            Some(3.0),
            Some(4.0),
            None,
            Some(5.0),
            Some(2.0),
            Some(2.5),
        ];
        let t: Threshold = "max_contact_force_kn=2".parse().unwrap();
        let e = exceedances(&line(&v), &t);
        let got: Vec<(f64, f64, usize, f64, f64)> = e
            .iter()
            .map(|e| (e.from_m, e.to_m, e.bins, e.peak, e.peak_chainage_m))
            .collect();
        assert_eq!(
            got,
            [
                (1.0, 2.0, 2, 4.0, 2.0),
                (4.0, 4.0, 1, 5.0, 4.0),
                (6.0, 6.0, 1, 2.5, 6.0)
            ]
        );
    }

    #[test]
    fn thresholds_name_the_argument_and_the_valid_columns() {
        let e = "max_force=200".parse::<Threshold>().unwrap_err();
        let text = e.to_string();
        assert!(text.contains("--threshold max_force=200"), "{text}");
        assert!(text.contains("max_contact_force_kn") && text.contains("max_rail_deflection_mm"));
        assert!(e.is_bad_input());
        assert!("max_contact_force_kn".parse::<Threshold>().is_err());
        assert!("max_contact_force_kn=x".parse::<Threshold>().is_err());
        assert!("max_contact_force_kn.t_s=1".parse::<Threshold>().is_err());
    }
}
