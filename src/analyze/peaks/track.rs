//! Peaks of the track: the rail deflection envelope (`/rail/deflection`), the
//! probes and support forces (`/track/probes`), the axial force
//! (`/rail/axial_force`).

use super::extremes::{Extremes, PerElement};
use super::{PeakRow, channel, field_label, is_bookkeeping};
use crate::analyze::error::AnalyzeError;
use crate::analyze::fields::{self, axial, deflection, probes};
use crate::analyze::load::RunLog;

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
    let mut support: Vec<(String, Extremes)> = Vec::new();
    for &col in ch.names() {
        if is_bookkeeping(&ch, col) {
            continue;
        }
        let array = ch.array_of(col);
        let located = ch.locate(col)?;
        let (elements, xs) = (&located.elements, &located.x_m);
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
        for i in 0..ch.df.height() {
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
        let (label, scale) = field_label(col, &array);
        if !label.contains(axial::FORCE) {
            continue;
        }
        let label = if label.contains("axial") {
            label
        } else {
            format!("axial_{label}")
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
