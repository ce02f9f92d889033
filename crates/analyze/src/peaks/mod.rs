//! The peaks of one run, from its channel tables: one row of the `peaks`
//! table. Each peak `P` comes with `P.t_s` (when) and `P.x_m` (where: the
//! wheel, node or probe position), and the overall ones with the element that
//! holds them (`P.wheel`, `P.probe`).
//!
//! | column | from | meaning |
//! |---|---|---|
//! | `max_rail_deflection_mm` | `/line/envelope`, else `/rail/deflection` and `/contact/wheel_rail` | the largest deflection anywhere on the line at any step (the run summary's value to the bit); without the envelope, over the logged shape and under the wheels (positive down) |
//! | `max_contact_force_kn` | `/line/envelope`, else `/contact/wheel_rail` | over all wheels at every step (the summary's value to the bit; `.x_m` is the bin's chainage; `.wheel` from the contact channel, empty if its peak differs) |
//! | `min_contact_force_kn` | `/contact/wheel_rail` | over all wheels (`.wheel` says which) |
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

mod contact;
mod envelope;
mod loads;
mod track;
mod vehicle;

pub use railvti_log::peaks::{ChannelPeaks, ContactFacts, LivePeaks, PeakRow, record};

use crate::columns::Channel;
use crate::error::AnalyzeError;
use crate::load::RunLog;
use crate::runs::FILE_COLUMN;
use railvti_log::peaks::fields::{
    axial, contact as contact_fields, deflection, probes, vehicle as vehicle_fields,
};
use railvti_log::peaks::{Cell, Extremes, is_bookkeeping_name};

/// Computes the peaks of one log from its channel tables.
pub fn peaks(log: &RunLog) -> Result<PeakRow, AnalyzeError> {
    Ok(peak_row(log, channel_peaks(log)?))
}

/// The peaks of the channels of one log, from its tables.
pub fn channel_peaks(log: &RunLog) -> Result<ChannelPeaks, AnalyzeError> {
    let mut head = PeakRow::default();
    let mut envelope = Extremes::default();
    let contact = contact::contact_peaks(log, &mut head, &mut envelope)?;
    track::deflection_envelope(log, &mut head, &mut envelope)?;
    head.put_extreme("max_rail_deflection_mm", &envelope.max, None);
    let mut tail = PeakRow::default();
    track::probe_peaks(log, &mut tail)?;
    vehicle::vehicle_peaks(log, &mut tail)?;
    track::axial_peaks(log, &mut tail)?;
    head.notes.append(&mut tail.notes);
    let line = envelope::envelope_peaks(log)?;
    let mut peaks = ChannelPeaks {
        head: head.cells,
        tail: tail.cells,
        notes: head.notes,
        contact,
        max_rail_deflection_mm: envelope.max.map(|a| a.value),
    };
    line.apply(&mut peaks);
    Ok(peaks)
}

/// The peaks row of a log: its file, the channels' peaks and the loads.
pub fn peak_row(log: &RunLog, channels: ChannelPeaks) -> PeakRow {
    let mut row = PeakRow::default();
    row.put(
        FILE_COLUMN,
        Cell::Str(log.path.display().to_string().into()),
    );
    row.cells.extend(channels.head);
    loads::loads(
        log,
        &mut row,
        channels.contact,
        channels.max_rail_deflection_mm,
    );
    row.cells.extend(channels.tail);
    row.notes = channels.notes;
    row
}

/// The channel `topic` of the log, or `None` with a note in `row` that the
/// peaks `what` stay empty.
pub(super) fn channel<'a>(
    log: &'a RunLog,
    row: &mut PeakRow,
    topic: &'a str,
    what: &str,
) -> Option<Channel<'a>> {
    let df = log.table(topic);
    if df.is_none() {
        row.notes
            .push(format!("no channel `{topic}`: {what} left empty"));
    }
    df.map(|df| Channel::new(df, topic))
}

/// Whether a column is bookkeeping (time, index, position, name), not a quantity.
pub(super) fn is_bookkeeping(ch: &Channel<'_>, column: &str) -> bool {
    is_bookkeeping_name(column) || !ch.is_numeric(column)
}

/// The channels a peak column needs (any one of them), or `None` if the name
/// is not a peak (a runs column, say).
pub fn channels_for(column: &str) -> Option<&'static [&'static str]> {
    const CONTACT: &[&str] = &[contact_fields::TOPIC];
    const PROBES: &[&str] = &[probes::TOPIC];
    const VEHICLE: &[&str] = &[vehicle_fields::TOPIC];
    const AXIAL: &[&str] = &[axial::TOPIC];
    const DEFLECTION_OR_LINE: &[&str] = &[
        deflection::TOPIC,
        contact_fields::TOPIC,
        railvti_log::peaks::fields::envelope::TOPIC,
    ];
    let base = column.split(".t_s").next().unwrap_or(column);
    if base.starts_with("probe.") {
        Some(PROBES)
    } else if base.starts_with("vehicle.") {
        Some(VEHICLE)
    } else if base.starts_with("wheel.") || base.contains("contact_") || base == "dynamic_factor" {
        Some(CONTACT)
    } else if base.starts_with("max_rail_deflection_mm") || base == "rd_mm_per_t" {
        Some(DEFLECTION_OR_LINE)
    } else if base.starts_with("peak_axial") {
        Some(AXIAL)
    } else if base.starts_with("max_") && (base.contains("force") || base.contains("pressure")) {
        Some(PROBES)
    } else {
        None
    }
}
