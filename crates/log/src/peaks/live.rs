//! The same peaks as [`super::channel_peaks`], kept while the run logs its
//! messages: the writer offers each message it logs, and at the end the log
//! stores the result as `railvti.peaks` ([`super::record`]), so that
//! `railvti analyze` can read a finished log's peaks without decoding its
//! channels.
//!
//! Each message is taken apart as the channel tables would hold it (one row
//! per wheel, probe or body; columns named as `crate::tables::flatten` names
//! them) and the rows go through the same accumulators and the same naming as
//! the tables do, with the same unit factors applied to the same numbers, so
//! the result is the same to the bit. A test compares the two on varied runs.

use std::any::Any;

use super::contact::ContactPeaks;
use super::envelope::EnvelopePeaks;
use super::extremes::{ColumnPeaks, Extremes};
use super::fields::{Field, contact, deflection, probes};
use super::labels::{
    acceleration_label, axial_label, probe_quantity, put_probe_peaks, put_vehicle_peaks,
};
use super::{ChannelPeaks, PeakRow, is_bookkeeping_name};
use crate::messages::{
    AxialForce, BodyState, LineEnvelope, ProbeSample, RailDeflection, TrackProbes, VehicleState,
    WheelRailContact,
};

/// The array the probe rows belong to, as the tables name it.
const PROBES_ARRAY: &str = "probes";
/// The array the vehicle body rows belong to.
const BODIES_ARRAY: &str = "cars.bodies";

/// The quantity columns of one channel, in the order they first appear.
#[derive(Default)]
struct Columns {
    /// Per column: its field and unit factor.
    keys: Vec<(&'static str, f64)>,
    peaks: Vec<ColumnPeaks>,
    /// Fields found not to be peaks (positions, say).
    others: Vec<&'static str>,
}

impl Columns {
    /// The column of `field`, made at its first value by `make` (from the
    /// columns so far: unit factor, peaks), or `None` if it is not a peak.
    fn get(
        &mut self,
        field: &'static str,
        make: impl FnOnce(&[ColumnPeaks]) -> Option<(f64, ColumnPeaks)>,
    ) -> Option<(f64, &mut ColumnPeaks)> {
        let i = match self.keys.iter().position(|(f, _)| *f == field) {
            Some(i) => i,
            None if self.others.contains(&field) => return None,
            None => {
                let Some((scale, c)) = make(&self.peaks) else {
                    self.others.push(field);
                    return None;
                };
                self.keys.push((field, scale));
                self.peaks.push(c);
                self.peaks.len() - 1
            }
        };
        Some((self.keys[i].1, &mut self.peaks[i]))
    }
}

/// Running peaks of the messages a run logs.
pub struct LivePeaks {
    contact: ContactPeaks,
    /// The rail deflection under the wheels (from the contact rows).
    under_wheels: Extremes,
    /// The rail deflection along the track (from the deflection shapes).
    along_track: Extremes,
    probes: Columns,
    vehicle: Columns,
    axial: Extremes,
    /// The envelopes along the line (written at the end of the run).
    envelope: EnvelopePeaks,
    /// `None` if the tables would not find a fixed field (nothing is kept then).
    factors: Option<Factors>,
    /// Messages offered per channel.
    counts: Counts,
}

/// The unit factors of the fields every message of a channel has, and the
/// axial force's peak label, found as the tables find them.
struct Factors {
    force: f64,
    rail_w: f64,
    deflection_w: f64,
    deflection_x: f64,
    axial_label: String,
    axial: f64,
}

impl Factors {
    fn new() -> Option<Self> {
        let factor = |field: &Field, column: &str| field.find(&[column]).map(|(_, s)| s);
        let (axial_label, axial) = axial_label("force_n", "")?;
        Some(Self {
            force: factor(&contact::FORCE_KN, "wheels.force_n")?,
            rail_w: factor(&contact::RAIL_W_MM, "wheels.rail_w_m")?,
            deflection_w: factor(&deflection::W_MM, "w_m")?,
            deflection_x: factor(&deflection::X_M, "x_m")?,
            axial_label,
            axial,
        })
    }
}

/// Messages offered per channel, and wheel rows of the contact messages.
#[derive(Default)]
struct Counts {
    contact: usize,
    deflection: usize,
    probes: usize,
    vehicle: usize,
    axial: usize,
    wheel_rows: usize,
}

impl Default for LivePeaks {
    fn default() -> Self {
        Self::new()
    }
}

impl LivePeaks {
    /// Nothing offered yet.
    pub fn new() -> Self {
        Self {
            // Every railvti contact row says whether the wheel touches the rail.
            contact: ContactPeaks::new(true),
            under_wheels: Extremes::default(),
            along_track: Extremes::default(),
            probes: Columns::default(),
            vehicle: Columns::default(),
            axial: Extremes::default(),
            envelope: EnvelopePeaks::new(),
            factors: Factors::new(),
            counts: Counts::default(),
        }
    }

    /// Takes a message the log writes: those of the channels with peaks
    /// (contact, deflection, probes, vehicle, axial force, envelopes) go to
    /// their accumulators, any other is ignored.
    pub fn offer(&mut self, message: &dyn Any) {
        if let Some(m) = message.downcast_ref::<WheelRailContact>() {
            self.contact(m);
        } else if let Some(m) = message.downcast_ref::<RailDeflection>() {
            self.deflection(m);
        } else if let Some(m) = message.downcast_ref::<TrackProbes>() {
            self.probes(m);
        } else if let Some(m) = message.downcast_ref::<VehicleState>() {
            self.vehicle(m);
        } else if let Some(m) = message.downcast_ref::<AxialForce>() {
            self.axial(m);
        } else if let Some(m) = message.downcast_ref::<LineEnvelope>() {
            self.envelope(m);
        }
    }

    /// A `/contact/wheel_rail` message.
    pub fn contact(&mut self, m: &WheelRailContact) {
        let Some(f) = &self.factors else { return };
        self.counts.contact += 1;
        for w in &m.wheels {
            self.counts.wheel_rows += 1;
            self.contact.row(
                &w.wheel,
                m.t_s,
                Some(w.x_m),
                w.force_n * f.force,
                Some(w.rail_w_m * f.rail_w),
                Some(w.in_contact),
                &mut self.under_wheels,
            );
        }
    }

    /// A `/rail/deflection` message.
    pub fn deflection(&mut self, m: &RailDeflection) {
        let Some(f) = &self.factors else { return };
        self.counts.deflection += 1;
        for (j, &w) in m.w_m.iter().enumerate() {
            let x = m.x_m.get(j).map(|x| x * f.deflection_x);
            self.along_track.offer(w * f.deflection_w, m.t_s, x, "");
        }
    }

    /// A `/track/probes` message.
    pub fn probes(&mut self, m: &TrackProbes) {
        self.counts.probes += 1;
        for p in &m.probes {
            for (field, value) in probe_fields(p) {
                let Some(v) = value else { continue };
                let Some((scale, c)) = self.probes.get(field, |earlier| {
                    if is_bookkeeping_name(field) {
                        return None;
                    }
                    let column = format!("{PROBES_ARRAY}.{field}");
                    // The tables take the column the deflection candidates find
                    // (by candidate priority); of the probe fields only
                    // `displacement_m` is one (a test checks), so the first is it.
                    let taken = earlier.iter().any(|c| c.name == "max_rail_deflection_mm");
                    let is_deflection = !taken && probes::RAIL_W_MM.find(&[&column]).is_some();
                    let (name, scale, kind) = probe_quantity(&column, PROBES_ARRAY, is_deflection);
                    Some((scale, ColumnPeaks::new(name, kind)))
                }) else {
                    continue;
                };
                c.offer(&p.name, v * scale, m.t_s, Some(p.x_m));
            }
        }
    }

    /// A `/vehicle/state` message.
    pub fn vehicle(&mut self, m: &VehicleState) {
        self.counts.vehicle += 1;
        for car in &m.cars {
            for b in &car.bodies {
                for (field, value) in body_accelerations(b) {
                    let Some(v) = value else { continue };
                    let Some((scale, c)) = self.vehicle.get(field, |_| {
                        let column = format!("{BODIES_ARRAY}.{field}");
                        let (label, scale) = acceleration_label(&column, BODIES_ARRAY)?;
                        Some((
                            scale,
                            ColumnPeaks::new(label, super::extremes::Kind::MaxAbs),
                        ))
                    }) else {
                        continue;
                    };
                    c.offer(&b.name, v * scale, m.t_s, Some(b.x_m));
                }
            }
        }
    }

    /// A `/rail/axial_force` message.
    pub fn axial(&mut self, m: &AxialForce) {
        let Some(f) = &self.factors else { return };
        self.counts.axial += 1;
        self.axial.offer(m.force_n * f.axial, m.t_s, None, "");
    }

    /// A `/line/envelope` message (one part of the envelopes).
    pub fn envelope(&mut self, m: &LineEnvelope) {
        for b in &m.bins {
            self.envelope.bin(
                b.x_m,
                b.max_rail_w_m,
                b.max_rail_w_t_s,
                b.max_force_n,
                b.max_force_t_s,
            );
        }
    }

    /// The peaks of everything offered, or `None` where the tables would have
    /// left whole groups of peaks empty (a channel without messages, contact
    /// messages without wheels): such a log is analyzed from its channels.
    pub fn finish(self) -> Option<ChannelPeaks> {
        let factors = self.factors?;
        let c = &self.counts;
        if [
            c.contact,
            c.deflection,
            c.probes,
            c.vehicle,
            c.axial,
            c.wheel_rows,
        ]
        .contains(&0)
        {
            return None;
        }
        let mut head = PeakRow::default();
        let contact = self.contact.put(&mut head);
        let mut envelope = self.under_wheels;
        if let Some(m) = self.along_track.max
            && envelope.max.as_ref().is_none_or(|e| m.value > e.value)
        {
            envelope.max = Some(m);
        }
        head.put_extreme("max_rail_deflection_mm", &envelope.max, None);
        let mut tail = PeakRow::default();
        put_probe_peaks(&mut tail, &self.probes.peaks);
        put_vehicle_peaks(&mut tail, &self.vehicle.peaks, true);
        let axial = format!("peak_{}", factors.axial_label);
        tail.put_extreme(&axial, &self.axial.peak(), None);
        head.notes.append(&mut tail.notes);
        let mut peaks = ChannelPeaks {
            head: head.cells,
            tail: tail.cells,
            notes: head.notes,
            contact: Some(contact),
            max_rail_deflection_mm: envelope.max.map(|a| a.value),
        };
        self.envelope.apply(&mut peaks);
        Some(peaks)
    }
}

/// The accelerations of a body row in the order the schema writes them
/// (`None`: left out of the message).
fn body_accelerations(b: &BodyState) -> [(&'static str, Option<f64>); 2] {
    [
        ("bounce_m_per_s2", Some(b.bounce_m_per_s2)),
        ("pitch_rad_per_s2", b.pitch_rad_per_s2),
    ]
}

/// The numeric fields of a probe row in the order the schema writes them
/// (`None`: left out of the message).
fn probe_fields(p: &ProbeSample) -> [(&'static str, Option<f64>); 9] {
    [
        ("x_m", Some(p.x_m)),
        ("displacement_m", Some(p.displacement_m)),
        ("velocity_m_per_s", Some(p.velocity_m_per_s)),
        ("acceleration_m_per_s2", Some(p.acceleration_m_per_s2)),
        ("foundation_pressure_n_per_m", p.foundation_pressure_n_per_m),
        ("sleeper_x_m", p.sleeper_x_m),
        ("sleeper_displacement_m", p.sleeper_displacement_m),
        ("pad_force_n", p.pad_force_n),
        ("ballast_force_n", p.ballast_force_n),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keys of a JSON object in the order they are written.
    fn keys_in_order(json: &str) -> Vec<String> {
        let serde_json::Value::Object(map) = serde_json::from_str(json).unwrap() else {
            panic!("not an object: {json}");
        };
        let mut keys: Vec<(usize, String)> = map
            .keys()
            .map(|k| (json.find(&format!("\"{k}\":")).unwrap(), k.clone()))
            .collect();
        keys.sort();
        keys.into_iter().map(|(_, k)| k).collect()
    }

    #[test]
    fn the_fixed_fields_are_found_as_the_tables_find_them() {
        let f = Factors::new().expect("every fixed field is a candidate");
        assert_eq!(
            (f.force, f.rail_w, f.deflection_w, f.deflection_x),
            (1e-3, 1e3, 1e3, 1.0)
        );
        assert_eq!((f.axial_label.as_str(), f.axial), ("axial_force_kn", 1e-3));
    }

    #[test]
    fn the_field_lists_follow_the_schemas() {
        let p = ProbeSample {
            foundation_pressure_n_per_m: Some(1.0),
            sleeper_x_m: Some(1.0),
            sleeper_displacement_m: Some(1.0),
            pad_force_n: Some(1.0),
            ballast_force_n: Some(1.0),
            ..Default::default()
        };
        let written = keys_in_order(&serde_json::to_string(&p).unwrap());
        let listed: Vec<&str> = probe_fields(&p).iter().map(|(f, _)| *f).collect();
        assert_eq!(written[1..], listed[..], "probe_fields: {written:?}");
        assert_eq!(written[0], "name");
        // Of the probe fields, only one is a deflection candidate.
        let columns: Vec<String> = listed
            .iter()
            .map(|f| format!("{PROBES_ARRAY}.{f}"))
            .collect();
        let deflection: Vec<&String> = columns
            .iter()
            .filter(|c| probes::RAIL_W_MM.find(&[c.as_str()]).is_some())
            .collect();
        assert_eq!(deflection, ["probes.displacement_m"]);

        let b = BodyState {
            pitch_rad: Some(0.0),
            pitch_rad_per_s: Some(0.0),
            pitch_rad_per_s2: Some(0.0),
            ..Default::default()
        };
        let accelerations: Vec<String> = keys_in_order(&serde_json::to_string(&b).unwrap())
            .into_iter()
            .filter(|k| acceleration_label(&format!("{BODIES_ARRAY}.{k}"), BODIES_ARRAY).is_some())
            .collect();
        let listed: Vec<&str> = body_accelerations(&b).iter().map(|(f, _)| *f).collect();
        assert_eq!(accelerations, listed);
    }
}
