//! Peaks of `/vehicle/state`: the largest acceleration of each body.

use super::{channel, is_bookkeeping};
use crate::error::AnalyzeError;
use crate::load::RunLog;
use railvti_log::peaks::fields::vehicle;
use railvti_log::peaks::{ColumnPeaks, Kind, PeakRow, acceleration_label, put_vehicle_peaks};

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
