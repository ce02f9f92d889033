//! The peaks of a run, as the writer keeps them while it logs ([`LivePeaks`])
//! and stores them (`railvti.peaks`, [`record`]), and as `railvti analyze`
//! computes them from the channel tables: the accumulators, the field names
//! ([`fields`]) and the naming of the peaks live here, once, for both.

mod cell;
mod contact;
mod envelope;
mod extremes;
pub mod fields;
mod labels;
mod live;
pub mod record;

pub use cell::Cell;
pub use contact::{ContactFacts, ContactPeaks};
pub use envelope::EnvelopePeaks;
pub use extremes::{At, ColumnPeaks, Extremes, Kind, Losses, PerElement};
pub use labels::{
    acceleration_label, axial_label, probe_quantity, put_probe_peaks, put_vehicle_peaks,
};
pub use live::LivePeaks;
/// The summary's unit conversions (m to mm, N to kN), for every peak that
/// must equal the summary's to the bit.
pub use railvti_core::{to_kn, to_mm};

use fields::{INDEX_SUFFIX, LOG_TIME_COLUMN, display_unit};

/// The peaks row of one run, and notes on what could not be computed.
#[derive(Debug, Default)]
pub struct PeakRow {
    /// Column name and value, in a stable order.
    pub cells: Vec<(String, Cell)>,
    /// Notes (a missing channel, say), one line each.
    pub notes: Vec<String>,
}

impl PeakRow {
    /// Appends a cell.
    pub fn put(&mut self, name: impl Into<String>, cell: Cell) {
        self.cells.push((name.into(), cell));
    }

    /// Appends a peak, its time, place and (with `label`) element.
    pub fn put_extreme(&mut self, name: &str, at: &Option<At>, label: Option<&str>) {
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
                at.element
                    .as_deref()
                    .map_or(Cell::Null, |e| Cell::Str(e.into())),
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

/// The peaks a run's channels give: everything in its peaks row but the file
/// and the loads, which come from the metadata. Computed from the channel
/// tables (`railvti_analyze::peaks::channel_peaks`) or, as the run goes, from the messages it logs
/// ([`LivePeaks`]), stored in the log as `railvti.peaks` ([`record`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChannelPeaks {
    /// Contact peaks and the rail deflection envelope (the cells before the loads).
    pub head: Vec<(String, Cell)>,
    /// Probe, vehicle and axial force peaks (the cells after the loads).
    pub tail: Vec<(String, Cell)>,
    /// Notes on what could not be computed.
    pub notes: Vec<String>,
    /// What the contact channel says about the loads (`None`: no contact forces).
    pub contact: Option<ContactFacts>,
    /// The largest rail deflection, mm.
    pub max_rail_deflection_mm: Option<f64>,
}

/// The name of a field relative to its array, with the peak's unit.
pub fn field_label(column: &str, array: &str) -> (String, f64) {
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

/// Whether a numeric column's name says it is bookkeeping (time, index, position).
pub fn is_bookkeeping_name(column: &str) -> bool {
    let last = column.rsplit('.').next().unwrap_or(column);
    column == LOG_TIME_COLUMN
        || fields::BOOKKEEPING.contains(&column)
        || last == INDEX_SUFFIX
        || last.ends_with("x_m")
        || fields::TIME.0.iter().any(|(n, _)| *n == last)
        || fields::X_M.0.iter().any(|(n, _)| *n == last)
}
