//! How the peaks of probes, vehicle bodies and the axial force are named and
//! put into a row: shared by the writer's running peaks ([`super::LivePeaks`])
//! and the analysis of channel tables, so both name a peak alike.

use super::extremes::{ColumnPeaks, Kind};
use super::fields::{self, axial, probes, vehicle};
use super::{PeakRow, field_label};

/// The peak name, unit factor and kind of probe column `column` of array
/// `array`; `is_deflection` if it is the probe's rail deflection.
pub fn probe_quantity(column: &str, array: &str, is_deflection: bool) -> (String, f64, Kind) {
    let (label, scale) = field_label(column, array);
    if is_deflection {
        let s = probes::RAIL_W_MM
            .0
            .iter()
            .find(|(n, _)| fields::ends_with_part(column, n))
            .map_or(scale, |(_, s)| *s);
        ("max_rail_deflection_mm".to_string(), s, Kind::Max)
    } else if probes::SUPPORT.iter().any(|m| label.contains(m)) {
        (format!("max_{label}"), scale, Kind::Support)
    } else if probes::SIGNED.iter().any(|m| label.contains(m)) {
        (format!("max_abs_{label}"), scale, Kind::MaxAbs)
    } else {
        (format!("max_{label}"), scale, Kind::Max)
    }
}

/// Puts each probe's peaks into `row`, then the support forces over all probes.
pub fn put_probe_peaks(row: &mut PeakRow, columns: &[ColumnPeaks]) {
    for c in columns {
        for (e, ex) in c.per.iter() {
            let scope = if e.is_empty() {
                "probe".to_string()
            } else {
                format!("probe.{e}")
            };
            row.put_extreme(&format!("{scope}.{}", c.name), &c.peak_of(ex), None);
        }
    }
    for c in columns.iter().filter(|c| c.kind == Kind::Support) {
        row.put_extreme(&c.name, &c.all.max, Some("probe"));
    }
}

/// The label and unit factor of an axial force column (`axial_force_kn`),
/// `None` for any other field.
pub fn axial_label(column: &str, array: &str) -> Option<(String, f64)> {
    let (label, scale) = field_label(column, array);
    if !label.contains(axial::FORCE) {
        return None;
    }
    let label = if label.contains("axial") {
        label
    } else {
        format!("axial_{label}")
    };
    Some((label, scale))
}

/// The label and unit factor of an acceleration column of array `array`
/// (`bounce_m_per_s2`), `None` for any other quantity.
pub fn acceleration_label(column: &str, array: &str) -> Option<(String, f64)> {
    let (label, scale) = field_label(column, array);
    vehicle::ACCELERATION
        .iter()
        .any(|m| label.contains(m))
        .then_some((label, scale))
}

/// Puts each body's largest acceleration into `row` (a note if the channel
/// `has_rows` but no acceleration field).
pub fn put_vehicle_peaks(row: &mut PeakRow, columns: &[ColumnPeaks], has_rows: bool) {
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
