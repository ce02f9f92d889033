//! Peaks of `/contact/wheel_rail` from its channel table, through the
//! accumulator the writer uses too ([`railvti_log::peaks::ContactPeaks`]).

use super::channel;
use crate::error::AnalyzeError;
use crate::load::RunLog;
use railvti_log::peaks::fields::contact;
use railvti_log::peaks::{ContactFacts, ContactPeaks, Extremes, PeakRow};

pub(super) fn contact_peaks(
    log: &RunLog,
    row: &mut PeakRow,
    envelope: &mut Extremes,
) -> Result<Option<ContactFacts>, AnalyzeError> {
    let Some(ch) = channel(
        log,
        row,
        contact::TOPIC,
        "contact forces, dynamic factor and contact loss",
    ) else {
        return Ok(None);
    };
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
    let located = ch.locate(force_col)?;
    let (elements, xs) = (&located.elements, &located.x_m);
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

    let mut peaks = ContactPeaks::new(in_contact.is_some());
    for i in 0..ch.df.height() {
        let (Some(wheel), Some(f)) = (&elements[i], forces[i]) else {
            continue;
        };
        peaks.row(
            wheel,
            times[i],
            xs[i],
            f,
            rail_w.as_ref().and_then(|r| r[i]),
            in_contact.as_ref().and_then(|c| c[i]),
            envelope,
        );
    }
    Ok(Some(peaks.put(row)))
}
