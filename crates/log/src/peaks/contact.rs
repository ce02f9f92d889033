//! The contact peaks accumulator (`/contact/wheel_rail`): contact forces per
//! wheel and overall, the rail deflection under the wheels, losses of contact.

use super::extremes::{At, Extremes, Losses, PerElement};
use super::fields::contact;
use super::{Cell, PeakRow};

/// What the contact channel says about loads.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactFacts {
    /// The largest contact force of any wheel, kN.
    pub max_force_kn: Option<f64>,
    /// The largest contact force at the earliest time of a row with a wheel
    /// and a force (step 0: the static load), kN.
    pub first_max_force_kn: Option<f64>,
}

/// The contact peaks so far, one wheel row at a time.
pub struct ContactPeaks {
    overall: Extremes,
    per_wheel: PerElement<(Extremes, Extremes, Losses)>,
    /// The earliest time seen, and the largest force at it.
    first: Option<(f64, f64)>,
    /// Whether the rows say if the wheel touches the rail.
    has_in_contact: bool,
}

impl ContactPeaks {
    /// An empty accumulator; `has_in_contact`: whether the rows say if the wheel touches the rail.
    pub fn new(has_in_contact: bool) -> Self {
        Self {
            overall: Extremes::default(),
            per_wheel: PerElement::new(),
            first: None,
            has_in_contact,
        }
    }

    /// One wheel at one time: force in kN, rail deflection under it in mm.
    #[allow(clippy::too_many_arguments)]
    pub fn row(
        &mut self,
        wheel: &str,
        t: f64,
        x: Option<f64>,
        force_kn: f64,
        rail_w_mm: Option<f64>,
        in_contact: Option<bool>,
        envelope: &mut Extremes,
    ) {
        self.overall.offer(force_kn, t, x, wheel);
        let (fw, ww, losses) = self.per_wheel.get(wheel);
        fw.offer(force_kn, t, x, wheel);
        if t.is_finite() {
            match &mut self.first {
                Some((t0, _)) if t > *t0 => {}
                Some((t0, max)) if t == *t0 => *max = max.max(force_kn),
                _ => self.first = Some((t, force_kn)),
            }
        }
        if let Some(w) = rail_w_mm {
            ww.offer(w, t, x, wheel);
            envelope.offer(w, t, x, wheel);
        }
        if let Some(c) = in_contact {
            losses.sample(c, t, x, wheel);
        }
    }

    /// Puts the peaks into `row`.
    pub fn put(self, row: &mut PeakRow) -> ContactFacts {
        row.put_extreme("max_contact_force_kn", &self.overall.max, Some("wheel"));
        row.put_extreme("min_contact_force_kn", &self.overall.min, Some("wheel"));
        let (mut count, mut total, mut longest) = (0usize, 0.0, None::<At>);
        for (wheel, (f, w, losses)) in self.per_wheel.iter() {
            let p = format!("wheel.{wheel}");
            row.put_extreme(&format!("{p}.max_contact_force_kn"), &f.max, None);
            row.put_extreme(&format!("{p}.min_contact_force_kn"), &f.min, None);
            row.put_extreme(&format!("{p}.max_rail_deflection_mm"), &w.max, None);
            if self.has_in_contact {
                let mut l = Losses {
                    count: losses.count,
                    total_s: losses.total_s,
                    longest: losses.longest.clone(),
                    started: losses.started,
                    last_t_s: losses.last_t_s,
                };
                let end = l.last_t_s;
                l.close(end, wheel);
                row.put(format!("{p}.contact_loss_count"), Cell::Int(l.count as i64));
                row.put(
                    format!("{p}.contact_loss_duration_s"),
                    Cell::Float(l.total_s),
                );
                count += l.count;
                total += l.total_s;
                if let Some(lw) = &l.longest
                    && longest.as_ref().is_none_or(|lo| lw.value > lo.value)
                {
                    longest = Some(lw.clone());
                }
            }
        }
        if self.has_in_contact {
            row.put("contact_loss_count", Cell::Int(count as i64));
            row.put("contact_loss_duration_s", Cell::Float(total));
            match &longest {
                Some(_) => row.put_extreme("contact_loss_longest_s", &longest, Some("wheel")),
                None => row.put("contact_loss_longest_s", Cell::Float(0.0)),
            }
        } else {
            row.notes.push(format!(
                "channel `{}` has no in-contact field: contact loss left empty",
                contact::TOPIC
            ));
        }
        ContactFacts {
            max_force_kn: self.overall.max.map(|a| a.value),
            first_max_force_kn: self.first.map(|(_, f)| f),
        }
    }
}
