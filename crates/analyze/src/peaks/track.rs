//! Peaks of the track: the rail deflection envelope (`/rail/deflection`), the
//! probes and support forces (`/track/probes`), the axial force
//! (`/rail/axial_force`).

use super::{channel, is_bookkeeping};
use crate::error::AnalyzeError;
use crate::load::RunLog;
use railvti_log::peaks::fields::{axial, deflection, probes};
use railvti_log::peaks::{
    ColumnPeaks, Extremes, PeakRow, axial_label, probe_quantity, put_probe_peaks,
};

pub(super) fn deflection_envelope(
    log: &RunLog,
    row: &mut PeakRow,
    envelope: &mut Extremes,
) -> Result<(), AnalyzeError> {
    let Some(ch) = channel(
        log,
        row,
        deflection::TOPIC,
        "the rail deflection envelope between the wheels",
    ) else {
        return Ok(());
    };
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
        None => vec![None; ch.df.height()],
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

pub(super) fn probe_peaks(log: &RunLog, row: &mut PeakRow) -> Result<(), AnalyzeError> {
    let Some(ch) = channel(log, row, probes::TOPIC, "probe and support-force peaks") else {
        return Ok(());
    };
    let times = ch.times()?;
    let deflection_col = ch.find(&probes::RAIL_W_MM).map(|(c, _)| c);
    let mut columns = Vec::new();
    for &col in ch.names() {
        if is_bookkeeping(&ch, col) {
            continue;
        }
        let array = ch.array_of(col);
        let located = ch.locate(col)?;
        let (elements, xs) = (&located.elements, &located.x_m);
        let (name, scale, kind) = probe_quantity(col, &array, Some(col) == deflection_col);
        let values = ch.f64s(col, scale)?;
        let mut peaks = ColumnPeaks::new(name, kind);
        for i in 0..ch.df.height() {
            if let (Some(e), Some(v)) = (&elements[i], values[i]) {
                peaks.offer(e, v, times[i], xs[i]);
            }
        }
        columns.push(peaks);
    }
    put_probe_peaks(row, &columns);
    Ok(())
}

pub(super) fn axial_peaks(log: &RunLog, row: &mut PeakRow) -> Result<(), AnalyzeError> {
    let Some(ch) = channel(log, row, axial::TOPIC, "the axial force") else {
        return Ok(());
    };
    let times = ch.times()?;
    for &col in ch.names() {
        if is_bookkeeping(&ch, col) {
            continue;
        }
        let array = ch.array_of(col);
        let Some((label, scale)) = axial_label(col, &array) else {
            continue;
        };
        let located = ch.locate(col)?;
        let (elements, xs) = (&located.elements, &located.x_m);
        let values = ch.f64s(col, scale)?;
        let mut all = Extremes::default();
        for i in 0..ch.df.height() {
            let (Some(e), Some(v)) = (&elements[i], values[i]) else {
                continue;
            };
            all.offer(v, times[i], xs[i], e);
        }
        row.put_extreme(&format!("peak_{label}"), &all.peak(), None);
    }
    Ok(())
}
