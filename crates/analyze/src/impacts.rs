//! `railvti analyze impacts`: the wheel flats' impact peaks per wheel, from
//! `/vehicle/flat_impacts` (one message per strike; the peak is the struck
//! wheel's largest contact force over the quarter revolution after the
//! strike, [`railvti_log::channels::flat_impacts`]). Reads that channel only.
//!
//! Per log and struck wheel, the `impacts` table has: `strikes`,
//! `max_impact_force_kn` (the largest peak), `max_impact_force_kn.t_s` (when
//! it occurred) and `max_impact_force_kn.chainage_m` (where that strike
//! was), `mean_impact_force_kn`, `static_wheel_load_kn`, `max_impact_factor`
//! (the largest peak over the static load) and `incomplete` (strikes whose
//! window the end of the run cut short). Forces go through the summary's
//! `to_kn`, so `max_impact_force_kn` is the log's largest `peak_force_n` in kN
//! to the bit.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use polars::prelude::DataFrame;

use super::error::AnalyzeError;
use super::load::{ChannelFilter, RunLog, read_log};
use super::runs::FILE_COLUMN;
use super::table::{Cell, FinishFrame, TableBuilder};
use railvti_log::peaks::fields::{self, flat_impacts as f};
use railvti_log::peaks::to_kn;

/// Column: the largest impact peak of a wheel (kN).
pub const MAX_IMPACT: &str = "max_impact_force_kn";
/// Column: the mean impact peak of a wheel (kN).
pub const MEAN_IMPACT: &str = "mean_impact_force_kn";
/// Column: the largest impact peak over the wheel's static load.
pub const MAX_FACTOR: &str = "max_impact_factor";

/// The impacts of one wheel in one log.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelImpacts {
    /// The wheel's index, from the front.
    pub wheel: u64,
    /// Strikes logged.
    pub strikes: usize,
    /// Largest impact peak (kN).
    pub max_impact_force_kn: f64,
    /// When it occurred (s).
    pub max_t_s: f64,
    /// Chainage of the strike that gave it (m).
    pub max_chainage_m: f64,
    /// Mean impact peak (kN).
    pub mean_impact_force_kn: f64,
    /// Static load of the wheel (kN).
    pub static_wheel_load_kn: f64,
    /// Strikes whose window the end of the run cut short.
    pub incomplete: usize,
}

impl WheelImpacts {
    /// Largest impact peak over the static load.
    pub fn max_impact_factor(&self) -> f64 {
        self.max_impact_force_kn / self.static_wheel_load_kn
    }
}

/// The impacts of one log, by wheel.
#[derive(Clone, Debug, PartialEq)]
pub struct Impacts {
    /// The log file.
    pub file: String,
    /// Scenario name.
    pub name: Option<String>,
    /// Run status.
    pub status: Option<String>,
    /// The struck wheels, in wheel order (empty: no strike logged).
    pub wheels: Vec<WheelImpacts>,
}

/// Reads the impacts of the log at `path` (its `/vehicle/flat_impacts` only).
pub fn read_impacts(path: &Path) -> Result<Impacts, AnalyzeError> {
    let filter = ChannelFilter::Only(BTreeSet::from([f::TOPIC.to_string()]));
    impacts_of(&read_log(path, &filter)?)
}

/// The impacts of `log`; no wheels if the channel has no messages (a run
/// without flats, or one that ended before the first strike's window).
pub fn impacts_of(log: &RunLog) -> Result<Impacts, AnalyzeError> {
    let summary = log.metadata.get(fields::SUMMARY_RECORD);
    let scenario = log.metadata.get(fields::SCENARIO_RECORD);
    let mut out = Impacts {
        file: log.path.display().to_string(),
        name: scenario.and_then(|s| s.get("name")).cloned(),
        status: summary.and_then(|s| s.get(fields::SUMMARY_STATUS)).cloned(),
        wheels: Vec::new(),
    };
    let Some(df) = log.table(f::TOPIC) else {
        return Ok(out);
    };
    let ch = super::columns::Channel::new(df, f::TOPIC);
    let missing = |name: &str| AnalyzeError::MissingChannel {
        path: log.path.clone(),
        peak: format!("the impacts table (field `{name}`)"),
        channel: f::TOPIC.into(),
        present: log.topics(),
    };
    let column = |name: &str| -> Result<Vec<Option<f64>>, AnalyzeError> {
        if ch.names().contains(&name) {
            ch.f64s(name, 1.0)
        } else {
            Err(missing(name))
        }
    };
    let wheel = column(f::WHEEL)?;
    let peak = column(f::PEAK_FORCE_N)?;
    let peak_t = column(f::PEAK_T_S)?;
    let chainage = column(f::CHAINAGE_M)?;
    let load = column(f::STATIC_LOAD_N)?;
    let complete = if ch.names().contains(&f::COMPLETE) {
        ch.bools(f::COMPLETE)?
    } else {
        return Err(missing(f::COMPLETE));
    };
    // per wheel: count, sum, the largest (value, t, x), static load, incomplete
    type Acc = (usize, f64, (f64, f64, f64), f64, usize);
    let mut by_wheel: BTreeMap<u64, Acc> = BTreeMap::new();
    for i in 0..df.height() {
        let (Some(w), Some(p)) = (wheel[i], peak[i]) else {
            continue;
        };
        if !(w.is_finite() && w >= 0.0 && p.is_finite()) {
            continue;
        }
        let a = by_wheel.entry(w as u64).or_insert((
            0,
            0.0,
            (f64::NEG_INFINITY, f64::NAN, f64::NAN),
            f64::NAN,
            0,
        ));
        a.0 += 1;
        a.1 += p;
        if p > a.2.0 {
            a.2 = (
                p,
                peak_t[i].unwrap_or(f64::NAN),
                chainage[i].unwrap_or(f64::NAN),
            );
        }
        if let Some(l) = load[i] {
            a.3 = l;
        }
        if complete[i] == Some(false) {
            a.4 += 1;
        }
    }
    out.wheels = by_wheel
        .into_iter()
        .map(
            |(wheel, (n, sum, (max, t, x), load, incomplete))| WheelImpacts {
                wheel,
                strikes: n,
                max_impact_force_kn: to_kn(max),
                max_t_s: t,
                max_chainage_m: x,
                mean_impact_force_kn: to_kn(sum / n as f64),
                static_wheel_load_kn: to_kn(load),
                incomplete,
            },
        )
        .collect();
    Ok(out)
}

/// The `impacts` table of `logs` (see the module docs for the columns).
pub fn impacts_table(logs: &[Impacts]) -> Result<DataFrame, AnalyzeError> {
    let mut t = TableBuilder::new();
    let text = |s: &Option<String>| s.as_deref().map_or(Cell::Null, |s| Cell::Str(s.into()));
    let num = |x: f64| {
        if x.is_finite() {
            Cell::Float(x)
        } else {
            Cell::Null
        }
    };
    for l in logs {
        for w in &l.wheels {
            t.set(FILE_COLUMN, Cell::Str(l.file.as_str().into()));
            t.set("name", text(&l.name));
            t.set("status", text(&l.status));
            t.set("wheel", Cell::Int(w.wheel as i64));
            t.set("strikes", Cell::Int(w.strikes as i64));
            t.set(MAX_IMPACT, num(w.max_impact_force_kn));
            t.set("max_impact_force_kn.t_s", num(w.max_t_s));
            t.set("max_impact_force_kn.chainage_m", num(w.max_chainage_m));
            t.set(MEAN_IMPACT, num(w.mean_impact_force_kn));
            t.set("static_wheel_load_kn", num(w.static_wheel_load_kn));
            t.set(MAX_FACTOR, num(w.max_impact_factor()));
            t.set("incomplete", Cell::Int(w.incomplete as i64));
            t.end_row();
        }
    }
    t.finish_frame("the impacts table")
}
