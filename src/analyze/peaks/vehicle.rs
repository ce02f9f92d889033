//! Peaks of `/vehicle/state`: the largest acceleration of each body.

use super::extremes::{ColumnPeaks, Kind};
use super::{PeakRow, channel, field_label, is_bookkeeping};
use crate::analyze::error::AnalyzeError;
use crate::analyze::fields::vehicle;
use crate::analyze::load::RunLog;

/// The label and unit factor of an acceleration column of array `array`
/// (`bounce_m_per_s2`), `None` for any other quantity.
pub(super) fn acceleration_label(column: &str, array: &str) -> Option<(String, f64)> {
    let (label, scale) = field_label(column, array);
    vehicle::ACCELERATION
        .iter()
        .any(|m| label.contains(m))
        .then_some((label, scale))
}

pub(super) fn vehicle_peaks(log: &RunLog, row: &mut PeakRow) -> Result<(), AnalyzeError> {
    let Some(ch) = channel(log, row, vehicle::TOPIC, "vehicle accelerations") else {
        return Ok(());
    };
    let times = ch.times()?;
    let mut columns = Vec::new();
    for &col in ch.names() {
        if is_bookkeeping(&ch, col) {
            continue;
        }
        let array = ch.array_of(col);
        let Some((label, scale)) = acceleration_label(col, &array) else {
            continue;
        };
        let located = ch.locate(col)?;
        let (elements, xs) = (&located.elements, &located.x_m);
        let values = ch.f64s(col, scale)?;
        let mut peaks = ColumnPeaks::new(label, Kind::MaxAbs);
        for i in 0..ch.df.height() {
            if let (Some(e), Some(v)) = (&elements[i], values[i]) {
                peaks.offer(e, v, times[i], xs[i]);
            }
        }
        columns.push(peaks);
    }
    put_vehicle_peaks(row, &columns, ch.df.height() > 0);
    Ok(())
}

/// Puts each body's largest acceleration into `row` (a note if the channel
/// `has_rows` but no acceleration field).
pub(super) fn put_vehicle_peaks(row: &mut PeakRow, columns: &[ColumnPeaks], has_rows: bool) {
    for c in columns {
        for (e, ex) in c.per.iter() {
            let scope = if e.is_empty() {
                "vehicle".to_string()
            } else {
                format!("vehicle.{e}")
            };
            row.put_extreme(&format!("{scope}.max_abs_{}", c.name), &c.peak_of(ex), None);
        }
    }
    if columns.is_empty() && has_rows {
        row.notes.push(format!(
            "channel `{}` has no acceleration field: vehicle accelerations left empty",
            vehicle::TOPIC
        ));
    }
}
