//! Peaks of `/vehicle/state`: the largest acceleration of each body.

use super::extremes::{Extremes, PerElement};
use super::{PeakRow, channel, field_label, is_bookkeeping};
use crate::analyze::error::AnalyzeError;
use crate::analyze::fields::vehicle;
use crate::analyze::load::RunLog;

pub(super) fn vehicle_peaks(log: &RunLog, row: &mut PeakRow) -> Result<(), AnalyzeError> {
    let Some(ch) = channel(log, row, vehicle::TOPIC, "vehicle accelerations") else {
        return Ok(());
    };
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
        let located = ch.locate(col)?;
        let (elements, xs) = (&located.elements, &located.x_m);
        let values = ch.f64s(col, scale)?;
        let mut per: PerElement<Extremes> = PerElement::new();
        for i in 0..ch.df.height() {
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
    if !found && ch.df.height() > 0 {
        row.notes.push(format!(
            "channel `{}` has no acceleration field: vehicle accelerations left empty",
            vehicle::TOPIC
        ));
    }
    Ok(())
}
