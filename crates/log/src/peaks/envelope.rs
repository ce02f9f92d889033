//! The peaks of the envelopes along the line (`/line/envelope`): the largest
//! rail deflection and contact force of all bins, which are the run summary's
//! `max_rail_deflection_mm` and `max_contact_force_kn` to the bit (the bins
//! hold every step at full resolution, converted by the summary's own
//! [`to_mm`] and [`to_kn`]). Where a log has them, they replace the peaks
//! of the other channels (which see the rail shape only at its logged rate),
//! in the live peaks of the writer and in the tables of `railvti analyze`
//! alike ([`EnvelopePeaks::apply`]).

use super::extremes::{At, Extremes};
use super::{Cell, ChannelPeaks, ContactFacts};
use railvti_core::{to_kn, to_mm};

/// The envelope's peaks, offered bin by bin in chainage order.
#[derive(Clone, Debug, Default)]
pub struct EnvelopePeaks {
    deflection: Extremes,
    force: Extremes,
    bins: usize,
}

impl EnvelopePeaks {
    /// Nothing offered yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// One bin at chainage `x_m`: its largest deflection (m) and contact
    /// force (N), each with the time it occurred (None where not reached).
    pub fn bin(
        &mut self,
        x_m: f64,
        max_rail_w_m: Option<f64>,
        max_rail_w_t_s: Option<f64>,
        max_force_n: Option<f64>,
        max_force_t_s: Option<f64>,
    ) {
        self.bins += 1;
        if let Some(w) = max_rail_w_m {
            let t = max_rail_w_t_s.unwrap_or(f64::NAN);
            self.deflection.offer(to_mm(w), t, Some(x_m), "");
        }
        if let Some(f) = max_force_n {
            let t = max_force_t_s.unwrap_or(f64::NAN);
            self.force.offer(to_kn(f), t, Some(x_m), "");
        }
    }

    /// Bins offered.
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// The largest deflection of all bins (mm).
    pub fn max_rail_deflection(&self) -> Option<&At> {
        self.deflection.max.as_ref()
    }

    /// The largest contact force of all bins (kN).
    pub fn max_contact_force(&self) -> Option<&At> {
        self.force.max.as_ref()
    }

    /// Puts the envelope's `max_rail_deflection_mm` and `max_contact_force_kn`
    /// (value, `.t_s`, `.x_m`: the bin's chainage) into `peaks` in place of
    /// the channels' (and so into `rd_mm_per_t` and `dynamic_factor`).
    /// `max_contact_force_kn.wheel` is kept from the contact channel when its
    /// peak is the same force (within 1e-12: the channel converts with
    /// `* 1e-3`), else it is left empty. Nothing changes without bins.
    pub fn apply(&self, peaks: &mut ChannelPeaks) {
        if self.bins == 0 {
            return;
        }
        if let Some(at) = &self.deflection.max {
            put_at(&mut peaks.head, "max_rail_deflection_mm", at);
            peaks.max_rail_deflection_mm = Some(at.value);
        }
        if let Some(at) = &self.force.max {
            const NAME: &str = "max_contact_force_kn";
            let same = cell(&peaks.head, NAME)
                .and_then(Cell::as_f64)
                .is_some_and(|v| (v - at.value).abs() <= 1e-12 * at.value.abs());
            put_at(&mut peaks.head, NAME, at);
            let wheel = format!("{NAME}.wheel");
            if !same {
                put(&mut peaks.head, &wheel, Cell::Null);
            }
            peaks
                .contact
                .get_or_insert_with(ContactFacts::default)
                .max_force_kn = Some(at.value);
        }
    }
}

fn cell<'a>(cells: &'a [(String, Cell)], name: &str) -> Option<&'a Cell> {
    cells.iter().find(|(n, _)| n == name).map(|(_, c)| c)
}

/// Sets cell `name`, in place if present, else at the end.
fn put(cells: &mut Vec<(String, Cell)>, name: &str, value: Cell) {
    match cells.iter_mut().find(|(n, _)| n == name) {
        Some((_, c)) => *c = value,
        None => cells.push((name.to_string(), value)),
    }
}

fn put_at(cells: &mut Vec<(String, Cell)>, name: &str, at: &At) {
    put(cells, name, Cell::Float(at.value));
    put(cells, &format!("{name}.t_s"), Cell::Float(at.t_s));
    put(
        cells,
        &format!("{name}.x_m"),
        at.x_m.map_or(Cell::Null, Cell::Float),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_replaces_the_channel_peaks() {
        let mut peaks = ChannelPeaks {
            head: vec![
                ("max_contact_force_kn".into(), Cell::Float(100.0)),
                ("max_contact_force_kn.t_s".into(), Cell::Float(0.1)),
                ("max_contact_force_kn.x_m".into(), Cell::Float(30.0)),
                ("max_contact_force_kn.wheel".into(), Cell::Str("w1".into())),
                ("max_rail_deflection_mm".into(), Cell::Float(0.9)),
            ],
            max_rail_deflection_mm: Some(0.9),
            ..ChannelPeaks::default()
        };
        let before = peaks.clone();
        EnvelopePeaks::new().apply(&mut peaks);
        assert_eq!(peaks, before);
        let mut e = EnvelopePeaks::new();
        e.bin(0.0, None, None, None, None);
        e.bin(30.0, Some(0.95e-3), Some(0.2), Some(100.0e3), Some(0.1));
        e.bin(30.1, Some(0.95e-3), Some(0.3), Some(99.0e3), Some(0.1));
        e.apply(&mut peaks);
        let get = |n: &str| cell(&peaks.head, n).cloned();
        assert_eq!(
            get("max_rail_deflection_mm"),
            Some(Cell::Float(0.95e-3 * 1e3))
        );
        assert_eq!(get("max_rail_deflection_mm.x_m"), Some(Cell::Float(30.0)));
        assert_eq!(get("max_rail_deflection_mm.t_s"), Some(Cell::Float(0.2)));
        assert_eq!(
            get("max_contact_force_kn.wheel"),
            Some(Cell::Str("w1".into()))
        );
        assert_eq!(peaks.contact.unwrap().max_force_kn, Some(100.0));
        assert_eq!(peaks.max_rail_deflection_mm, Some(0.95e-3 * 1e3));
    }
}
