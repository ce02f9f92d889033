//! The peaks of one run, from its channel tables: one row of the `peaks`
//! table. Each peak `P` comes with `P.t_s` (when) and `P.x_m` (where: the
//! wheel, node or probe position), and the overall ones with the element that
//! holds them (`P.wheel`, `P.probe`).
//!
//! | column | from | meaning |
//! |---|---|---|
//! | `max_rail_deflection_mm` | `/rail/deflection`, `/contact/wheel_rail` | envelope over the logged shape and under the wheels (positive down) |
//! | `max_contact_force_kn`, `min_contact_force_kn` | `/contact/wheel_rail` | over all wheels (`.wheel` says which) |
//! | `wheel.W.max_contact_force_kn`, `wheel.W.min_contact_force_kn`, `wheel.W.max_rail_deflection_mm` | same | per wheel |
//! | `static_wheel_load_kn`, `axle_load_t` (`.source`) | `railvti.summary`, `railvti.run`, else step 0 and the scenario | |
//! | `dynamic_factor` | | max contact force / static wheel load |
//! | `rd_mm_per_t` | | the paper's RD: max rail deflection / axle load |
//! | `contact_loss_count`, `contact_loss_duration_s`, `contact_loss_longest_s` | `/contact/wheel_rail` | losses of contact (all wheels), total and longest time off the rail; also per wheel |
//! | `probe.P.max_rail_deflection_mm`, `probe.P.max_<force>_kn`, `probe.P.max_abs_<velocity, acceleration>` | `/track/probes` | per probe |
//! | `max_<force>_kn` | `/track/probes` | support forces (pad, ballast, foundation) over all probes |
//! | `vehicle.B.max_abs_<acceleration>` | `/vehicle/state` | per body (carbody, bogies, wheels) |
//! | `peak_axial_force_kn` | `/rail/axial_force` | signed value of largest magnitude (tension positive) |
//!
//! A channel the file lacks leaves its peaks empty (null) and adds a note;
//! a peak that was asked for by name must have its channel (see [`channels_for`]).

use std::collections::HashMap;

use super::columns::Channel;
use super::error::AnalyzeError;
use super::fields::{self, axial, contact, deflection, display_unit, probes, vehicle};
use super::flatten::INDEX_SUFFIX;
use super::load::{LOG_TIME_COLUMN, RunLog};
use super::runs::FILE_COLUMN;
use super::table::Cell;

/// Standard gravity, for the axle load when only the wheel load is known.
const GRAVITY_M_PER_S2: f64 = 9.81;

/// The peaks row of one run, and notes on what could not be computed.
#[derive(Debug, Default)]
pub struct PeakRow {
    /// Column name and value, in a stable order.
    pub cells: Vec<(String, Cell)>,
    /// Notes (a missing channel, say), one line each.
    pub notes: Vec<String>,
}

impl PeakRow {
    fn put(&mut self, name: impl Into<String>, cell: Cell) {
        self.cells.push((name.into(), cell));
    }

    fn put_extreme(&mut self, name: &str, at: &Option<At>, label: Option<&str>) {
        let Some(at) = at else { return };
        self.put(name, Cell::Float(at.value));
        self.put(format!("{name}.t_s"), Cell::Float(at.t_s));
        self.put(
            format!("{name}.x_m"),
            at.x_m.map_or(Cell::Null, Cell::Float),
        );
        if let Some(label) = label {
            self.put(
                format!("{name}.{label}"),
                at.element.clone().map_or(Cell::Null, Cell::Str),
            );
        }
    }

    /// The value of a column in this row, if it is a number.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.cells
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, c)| c.as_f64())
    }
}

/// Where and when a peak occurred.
#[derive(Clone, Debug)]
struct At {
    value: f64,
    t_s: f64,
    x_m: Option<f64>,
    element: Option<String>,
}

/// Running maximum and minimum.
#[derive(Clone, Debug, Default)]
struct Extremes {
    max: Option<At>,
    min: Option<At>,
}

impl Extremes {
    fn offer(&mut self, value: f64, t_s: f64, x_m: Option<f64>, element: &str) {
        if !value.is_finite() {
            return;
        }
        let at = || At {
            value,
            t_s,
            x_m,
            element: Some(element.to_string()),
        };
        if self.max.as_ref().is_none_or(|m| value > m.value) {
            self.max = Some(at());
        }
        if self.min.as_ref().is_none_or(|m| value < m.value) {
            self.min = Some(at());
        }
    }

    /// The value of largest magnitude, signed.
    fn peak(&self) -> Option<At> {
        match (&self.max, &self.min) {
            (Some(max), Some(min)) => Some(if min.value.abs() > max.value.abs() {
                min.clone()
            } else {
                max.clone()
            }),
            _ => None,
        }
    }

    /// The largest magnitude, made positive.
    fn max_abs(&self) -> Option<At> {
        self.peak().map(|mut a| {
            a.value = a.value.abs();
            a
        })
    }
}

/// Values kept per element in order of first appearance.
struct PerElement<T> {
    order: Vec<String>,
    index: HashMap<String, usize>,
    values: Vec<T>,
}

impl<T: Default> PerElement<T> {
    fn new() -> Self {
        Self {
            order: Vec::new(),
            index: HashMap::new(),
            values: Vec::new(),
        }
    }

    fn get(&mut self, element: &str) -> &mut T {
        let i = match self.index.get(element) {
            Some(&i) => i,
            None => {
                self.order.push(element.to_string());
                self.values.push(T::default());
                self.index
                    .insert(element.to_string(), self.values.len() - 1);
                self.values.len() - 1
            }
        };
        &mut self.values[i]
    }

    fn iter(&self) -> impl Iterator<Item = (&String, &T)> {
        self.order.iter().zip(&self.values)
    }
}

/// Loss-of-contact bookkeeping of one wheel.
#[derive(Default)]
struct Losses {
    count: usize,
    total_s: f64,
    longest: Option<At>,
    started: Option<(f64, Option<f64>)>,
    last_t_s: f64,
}

impl Losses {
    fn sample(&mut self, in_contact: bool, t_s: f64, x_m: Option<f64>, wheel: &str) {
        match (in_contact, self.started) {
            (false, None) => {
                self.count += 1;
                self.started = Some((t_s, x_m));
            }
            (true, Some(_)) => self.close(t_s, wheel),
            _ => {}
        }
        self.last_t_s = t_s;
    }

    fn close(&mut self, end_s: f64, wheel: &str) {
        if let Some((start, x)) = self.started.take() {
            let d = end_s - start;
            self.total_s += d;
            if self.longest.as_ref().is_none_or(|l| d > l.value) {
                self.longest = Some(At {
                    value: d,
                    t_s: start,
                    x_m: x,
                    element: Some(wheel.to_string()),
                });
            }
        }
    }
}

/// Computes the peaks of one log.
pub fn peaks(log: &RunLog) -> Result<PeakRow, AnalyzeError> {
    let mut row = PeakRow::default();
    row.put(FILE_COLUMN, Cell::Str(log.path.display().to_string()));
    let mut envelope = Extremes::default();
    let contact = contact_peaks(log, &mut row, &mut envelope)?;
    deflection_envelope(log, &mut row, &mut envelope)?;
    let max_defl = envelope.max.clone();
    row.put_extreme("max_rail_deflection_mm", &max_defl, None);
    loads(log, &mut row, contact, max_defl.map(|a| a.value));
    probe_peaks(log, &mut row)?;
    vehicle_peaks(log, &mut row)?;
    axial_peaks(log, &mut row)?;
    Ok(row)
}

/// What the contact channel says about loads.
struct ContactFacts {
    max_force_kn: Option<f64>,
    first_max_force_kn: Option<f64>,
}

fn missing(row: &mut PeakRow, topic: &str, what: &str) {
    row.notes
        .push(format!("no channel `{topic}`: {what} left empty"));
}

fn contact_peaks(
    log: &RunLog,
    row: &mut PeakRow,
    envelope: &mut Extremes,
) -> Result<Option<ContactFacts>, AnalyzeError> {
    let Some(df) = log.frame(contact::TOPIC) else {
        missing(
            row,
            contact::TOPIC,
            "contact forces, dynamic factor and contact loss",
        );
        return Ok(None);
    };
    let ch = Channel::new(df, contact::TOPIC);
    let Some((force_col, scale)) = ch.find(&contact::FORCE_KN) else {
        row.notes.push(format!(
            "channel `{}` has no contact force field (looked for {:?})",
            contact::TOPIC,
            contact::FORCE_KN.0
        ));
        return Ok(None);
    };
    let times = ch.times()?;
    let array = ch.array_of(force_col);
    let elements = ch.elements(&array)?;
    let xs = ch.positions_for(force_col)?;
    let forces = ch.f64s(force_col, scale)?;
    let rail_w = match ch.find(&contact::RAIL_W_MM) {
        Some((c, s)) => Some(ch.f64s(c, s)?),
        None => None,
    };
    let in_contact = match contact::IN_CONTACT
        .iter()
        .map(|n| {
            if array.is_empty() {
                n.to_string()
            } else {
                format!("{array}.{n}")
            }
        })
        .find(|n| ch.names().contains(&n.as_str()))
    {
        Some(c) => Some(ch.bools(&c)?),
        None => None,
    };

    let mut overall = Extremes::default();
    let mut per_wheel: PerElement<(Extremes, Extremes, Losses)> = PerElement::new();
    let t0 = times
        .iter()
        .copied()
        .filter(|t| t.is_finite())
        .fold(f64::INFINITY, f64::min);
    let mut first_max = None::<f64>;
    for i in 0..df.height() {
        let (Some(wheel), Some(f)) = (&elements[i], forces[i]) else {
            continue;
        };
        let (t, x) = (times[i], xs[i]);
        overall.offer(f, t, x, wheel);
        let (fw, ww, losses) = per_wheel.get(wheel);
        fw.offer(f, t, x, wheel);
        if t == t0 {
            first_max = Some(first_max.map_or(f, |m| m.max(f)));
        }
        if let Some(w) = rail_w.as_ref().and_then(|r| r[i]) {
            ww.offer(w, t, x, wheel);
            envelope.offer(w, t, x, wheel);
        }
        if let Some(c) = in_contact.as_ref().and_then(|c| c[i]) {
            losses.sample(c, t, x, wheel);
        }
    }
    row.put_extreme("max_contact_force_kn", &overall.max, Some("wheel"));
    row.put_extreme("min_contact_force_kn", &overall.min, Some("wheel"));
    let (mut count, mut total, mut longest) = (0usize, 0.0, None::<At>);
    for (wheel, (f, w, losses)) in per_wheel.iter() {
        let p = format!("wheel.{wheel}");
        row.put_extreme(&format!("{p}.max_contact_force_kn"), &f.max, None);
        row.put_extreme(&format!("{p}.min_contact_force_kn"), &f.min, None);
        row.put_extreme(&format!("{p}.max_rail_deflection_mm"), &w.max, None);
        if in_contact.is_some() {
            let mut l = Losses {
                count: losses.count,
                total_s: losses.total_s,
                longest: losses.longest.clone(),
                started: losses.started,
                last_t_s: losses.last_t_s,
            };
            let end = l.last_t_s;
            l.close(end, wheel);
            row.put(format!("{p}.contact_loss_count"), Cell::Int(l.count as i64));
            row.put(
                format!("{p}.contact_loss_duration_s"),
                Cell::Float(l.total_s),
            );
            count += l.count;
            total += l.total_s;
            if let Some(lw) = &l.longest
                && longest.as_ref().is_none_or(|lo| lw.value > lo.value)
            {
                longest = Some(lw.clone());
            }
        }
    }
    if in_contact.is_some() {
        row.put("contact_loss_count", Cell::Int(count as i64));
        row.put("contact_loss_duration_s", Cell::Float(total));
        match &longest {
            Some(_) => row.put_extreme("contact_loss_longest_s", &longest, Some("wheel")),
            None => row.put("contact_loss_longest_s", Cell::Float(0.0)),
        }
    } else {
        row.notes.push(format!(
            "channel `{}` has no in-contact field: contact loss left empty",
            contact::TOPIC
        ));
    }
    Ok(Some(ContactFacts {
        max_force_kn: overall.max.map(|a| a.value),
        first_max_force_kn: first_max,
    }))
}

fn deflection_envelope(
    log: &RunLog,
    row: &mut PeakRow,
    envelope: &mut Extremes,
) -> Result<(), AnalyzeError> {
    let Some(df) = log.frame(deflection::TOPIC) else {
        missing(
            row,
            deflection::TOPIC,
            "the rail deflection envelope between the wheels",
        );
        return Ok(());
    };
    let ch = Channel::new(df, deflection::TOPIC);
    let Some((w_col, scale)) = ch.find(&deflection::W_MM).filter(|(c, _)| ch.is_list(c)) else {
        row.notes.push(format!(
            "channel `{}` has no deflection array (looked for {:?})",
            deflection::TOPIC,
            deflection::W_MM.0
        ));
        return Ok(());
    };
    let times = ch.times()?;
    let ws = ch.lists(w_col, scale)?;
    let xs = match ch.find(&deflection::X_M).filter(|(c, _)| ch.is_list(c)) {
        Some((c, s)) => ch.lists(c, s)?,
        None => vec![None; df.height()],
    };
    for (i, w) in ws.iter().enumerate() {
        let Some(w) = w else { continue };
        let x = xs[i].as_deref();
        for (j, &wj) in w.iter().enumerate() {
            envelope.offer(wj, times[i], x.and_then(|x| x.get(j).copied()), "");
        }
    }
    Ok(())
}

/// A metadata value as a number, from the summary, else the run record.
fn metadata_number(log: &RunLog, key: &str) -> Option<(f64, &'static str)> {
    for record in [fields::SUMMARY_RECORD, fields::RUN_RECORD] {
        if let Some(v) = log
            .metadata
            .get(record)
            .and_then(|m| m.get(key))
            .and_then(|v| v.trim().parse::<f64>().ok())
            && v.is_finite()
        {
            return Some((v, record));
        }
    }
    None
}

fn loads(
    log: &RunLog,
    row: &mut PeakRow,
    contact: Option<ContactFacts>,
    max_deflection_mm: Option<f64>,
) {
    let scenario = log.metadata.get(fields::SCENARIO_RECORD);
    let scenario_number = |k: &str| {
        scenario
            .and_then(|s| s.get(k))
            .and_then(|v| v.trim().parse::<f64>().ok())
    };
    let wheel_load = metadata_number(log, fields::STATIC_WHEEL_LOAD_KN).or_else(|| {
        contact
            .as_ref()
            .and_then(|c| c.first_max_force_kn)
            .map(|f| (f, "step 0 contact force"))
    });
    let is_car = scenario
        .and_then(|s| s.get(fields::SCENARIO_VEHICLE_KIND))
        .is_none_or(|k| k == "car");
    let axle_load = metadata_number(log, fields::AXLE_LOAD_T)
        .or_else(|| {
            scenario_number(fields::SCENARIO_TARGET_AXLE_LOAD_T)
                .filter(|_| is_car)
                .map(|t| (t, "scenario target"))
        })
        .or_else(|| {
            let share = scenario_number(fields::SCENARIO_RAIL_SHARE)
                .filter(|s| *s > 0.0 && is_car)
                .unwrap_or(0.5);
            wheel_load.map(|(w, _)| {
                (
                    w * 1e3 / (GRAVITY_M_PER_S2 * share) / 1e3,
                    "static wheel load / rail share",
                )
            })
        });
    if let Some((w, source)) = wheel_load {
        row.put("static_wheel_load_kn", Cell::Float(w));
        row.put("static_wheel_load_kn.source", Cell::Str(source.into()));
        if let Some(f) = contact.as_ref().and_then(|c| c.max_force_kn)
            && w > 0.0
        {
            row.put("dynamic_factor", Cell::Float(f / w));
        }
    }
    if let Some((a, source)) = axle_load {
        row.put("axle_load_t", Cell::Float(a));
        row.put("axle_load_t.source", Cell::Str(source.into()));
        if let Some(d) = max_deflection_mm
            && a > 0.0
        {
            row.put("rd_mm_per_t", Cell::Float(d / a));
        }
    }
}

/// The name of a field relative to its array, with the peak's unit.
fn field_label(column: &str, array: &str) -> (String, f64) {
    let rel = if array.is_empty() {
        column
    } else {
        column
            .strip_prefix(array)
            .and_then(|r| r.strip_prefix('.'))
            .unwrap_or(column)
    };
    let (last, scale) = display_unit(rel);
    match rel.rsplit_once('.') {
        Some((head, _)) => (format!("{head}.{last}"), scale),
        None => (last, scale),
    }
}

/// Whether a column is bookkeeping (time, index, position, name), not a quantity.
fn is_bookkeeping(ch: &Channel<'_>, column: &str) -> bool {
    let last = column.rsplit('.').next().unwrap_or(column);
    column == LOG_TIME_COLUMN
        || fields::BOOKKEEPING.contains(&column)
        || last == INDEX_SUFFIX
        || last.ends_with("x_m")
        || fields::TIME.0.iter().any(|(n, _)| *n == last)
        || fields::X_M.0.iter().any(|(n, _)| *n == last)
        || !ch.is_numeric(column)
}

fn probe_peaks(log: &RunLog, row: &mut PeakRow) -> Result<(), AnalyzeError> {
    let Some(df) = log.frame(probes::TOPIC) else {
        missing(row, probes::TOPIC, "probe and support-force peaks");
        return Ok(());
    };
    let ch = Channel::new(df, probes::TOPIC);
    let times = ch.times()?;
    let deflection_col = ch.find(&probes::RAIL_W_MM).map(|(c, _)| c);
    let mut support: Vec<(String, Extremes)> = Vec::new();
    for &col in ch.names() {
        if is_bookkeeping(&ch, col) {
            continue;
        }
        let array = ch.array_of(col);
        let elements = ch.elements(&array)?;
        let xs = ch.positions_for(col)?;
        let (label, scale) = field_label(col, &array);
        let (peak_name, scale, kind) = if Some(col) == deflection_col {
            let s = probes::RAIL_W_MM
                .0
                .iter()
                .find(|(n, _)| fields::ends_with_part(col, n))
                .map_or(scale, |(_, s)| *s);
            ("max_rail_deflection_mm".to_string(), s, Kind::Max)
        } else if probes::SUPPORT.iter().any(|m| label.contains(m)) {
            (format!("max_{label}"), scale, Kind::Support)
        } else if probes::SIGNED.iter().any(|m| label.contains(m)) {
            (format!("max_abs_{label}"), scale, Kind::MaxAbs)
        } else {
            (format!("max_{label}"), scale, Kind::Max)
        };
        let values = ch.f64s(col, scale)?;
        let mut per: PerElement<Extremes> = PerElement::new();
        let mut all = Extremes::default();
        for i in 0..df.height() {
            let (Some(e), Some(v)) = (&elements[i], values[i]) else {
                continue;
            };
            per.get(e).offer(v, times[i], xs[i], e);
            all.offer(v, times[i], xs[i], e);
        }
        for (e, ex) in per.iter() {
            let scope = if e.is_empty() {
                "probe".to_string()
            } else {
                format!("probe.{e}")
            };
            let at = if kind == Kind::MaxAbs {
                ex.max_abs()
            } else {
                ex.max.clone()
            };
            row.put_extreme(&format!("{scope}.{peak_name}"), &at, None);
        }
        if kind == Kind::Support {
            support.push((peak_name, all));
        }
    }
    for (name, all) in support {
        row.put_extreme(&name, &all.max, Some("probe"));
    }
    Ok(())
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Max,
    MaxAbs,
    Support,
}

fn vehicle_peaks(log: &RunLog, row: &mut PeakRow) -> Result<(), AnalyzeError> {
    let Some(df) = log.frame(vehicle::TOPIC) else {
        missing(row, vehicle::TOPIC, "vehicle accelerations");
        return Ok(());
    };
    let ch = Channel::new(df, vehicle::TOPIC);
    let times = ch.times()?;
    let mut found = false;
    for &col in ch.names() {
        if is_bookkeeping(&ch, col) {
            continue;
        }
        let array = ch.array_of(col);
        let (label, scale) = field_label(col, &array);
        if !vehicle::ACCELERATION.iter().any(|m| label.contains(m)) {
            continue;
        }
        found = true;
        let elements = ch.elements(&array)?;
        let xs = ch.positions_for(col)?;
        let values = ch.f64s(col, scale)?;
        let mut per: PerElement<Extremes> = PerElement::new();
        for i in 0..df.height() {
            let (Some(e), Some(v)) = (&elements[i], values[i]) else {
                continue;
            };
            per.get(e).offer(v, times[i], xs[i], e);
        }
        for (e, ex) in per.iter() {
            let scope = if e.is_empty() {
                "vehicle".to_string()
            } else {
                format!("vehicle.{e}")
            };
            row.put_extreme(&format!("{scope}.max_abs_{label}"), &ex.max_abs(), None);
        }
    }
    if !found && df.height() > 0 {
        row.notes.push(format!(
            "channel `{}` has no acceleration field: vehicle accelerations left empty",
            vehicle::TOPIC
        ));
    }
    Ok(())
}

fn axial_peaks(log: &RunLog, row: &mut PeakRow) -> Result<(), AnalyzeError> {
    let Some(df) = log.frame(axial::TOPIC) else {
        missing(row, axial::TOPIC, "the axial force");
        return Ok(());
    };
    let ch = Channel::new(df, axial::TOPIC);
    let times = ch.times()?;
    for &col in ch.names() {
        if is_bookkeeping(&ch, col) {
            continue;
        }
        let array = ch.array_of(col);
        let (label, scale) = field_label(col, &array);
        if !label.contains(axial::FORCE) {
            continue;
        }
        let label = if label.contains("axial") {
            label
        } else {
            format!("axial_{label}")
        };
        let elements = ch.elements(&array)?;
        let xs = ch.positions_for(col)?;
        let values = ch.f64s(col, scale)?;
        let mut all = Extremes::default();
        for i in 0..df.height() {
            let (Some(e), Some(v)) = (&elements[i], values[i]) else {
                continue;
            };
            all.offer(v, times[i], xs[i], e);
        }
        row.put_extreme(&format!("peak_{label}"), &all.peak(), None);
    }
    Ok(())
}

/// The channels a peak column needs (any one of them), or `None` if the name
/// is not a peak (a runs column, say).
pub fn channels_for(column: &str) -> Option<&'static [&'static str]> {
    const DEFLECTION: &[&str] = &[deflection::TOPIC, contact::TOPIC];
    const CONTACT: &[&str] = &[contact::TOPIC];
    const PROBES: &[&str] = &[probes::TOPIC];
    const VEHICLE: &[&str] = &[vehicle::TOPIC];
    const AXIAL: &[&str] = &[axial::TOPIC];
    let base = column.split(".t_s").next().unwrap_or(column);
    if base.starts_with("probe.") {
        Some(PROBES)
    } else if base.starts_with("vehicle.") {
        Some(VEHICLE)
    } else if base.starts_with("wheel.") || base.contains("contact_") || base == "dynamic_factor" {
        Some(CONTACT)
    } else if base.starts_with("max_rail_deflection_mm") || base == "rd_mm_per_t" {
        Some(DEFLECTION)
    } else if base.starts_with("peak_axial") {
        Some(AXIAL)
    } else if base.starts_with("max_") && (base.contains("force") || base.contains("pressure")) {
        Some(PROBES)
    } else {
        None
    }
}
