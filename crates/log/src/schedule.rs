//! When each channel of the registry is due in one run: the [`Schedule`]
//! of periods read from the scenario's `[output]` through each channel's
//! `Rate`, and the built-in periodic channels' periods by name ([`Rates`]).

use crate::output_settings::OutputSettings;

use crate::channels::CHANNELS;
use crate::rates::Period;

/// The period of every channel of [`CHANNELS`] for one run, in that order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// Per channel.
    pub periods: [Period; CHANNELS.len()],
}

impl Schedule {
    /// The periods for `output` and time step `dt_s`; a channel whose rate
    /// key `output` lacks is written every step (a test keeps every key present).
    pub fn new(output: &OutputSettings, dt_s: f64) -> Self {
        let mut periods = [Period::Every(1); CHANNELS.len()];
        for (p, c) in periods.iter_mut().zip(&CHANNELS) {
            *p = c.rate.period(output, dt_s).unwrap_or(Period::Every(1));
        }
        Self { periods }
    }

    /// `(topic, period in steps)` of every periodic channel, for the metadata.
    pub fn by_topic(&self) -> impl Iterator<Item = (&'static str, usize)> + '_ {
        CHANNELS
            .iter()
            .zip(&self.periods)
            .filter_map(|(c, p)| Some((c.topic, p.every_n_steps()?)))
    }

    /// The period of `topic`, if it is one of ours.
    pub fn of(&self, topic: &str) -> Option<Period> {
        let i = CHANNELS.iter().position(|c| c.topic == topic)?;
        Some(self.periods[i])
    }
}

/// Steps between two messages of the built-in periodic channels by name (1 =
/// every step): a convenience for tests and tools, read off the [`Schedule`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rates {
    /// `/vehicle/state`.
    pub vehicle: usize,
    /// `/contact/wheel_rail`.
    pub contact: usize,
    /// `/track/probes`.
    pub probes: usize,
    /// `/solver/step`.
    pub solver: usize,
    /// `/rail/deflection`.
    pub deflection: usize,
    /// `/foxglove/scene`.
    pub scene: usize,
}

impl Rates {
    /// The periods for time step `dt_s`.
    pub fn new(output: &OutputSettings, dt_s: f64) -> Self {
        use crate::channels::{contact, deflection, probes, scene, solver, vehicle};
        let s = Schedule::new(output, dt_s);
        let every = |topic| s.of(topic).and_then(Period::every_n_steps).unwrap_or(1);
        Self {
            vehicle: every(vehicle::TOPIC),
            contact: every(contact::TOPIC),
            probes: every(probes::TOPIC),
            solver: every(solver::TOPIC),
            deflection: every(deflection::TOPIC),
            scene: every(scene::TOPIC),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_round_to_whole_steps() {
        let o = OutputSettings::default();
        let r = Rates::new(&o, 5e-5);
        assert_eq!(r.deflection, 40); // 500 Hz
        assert_eq!(r.scene, 200); // 100 Hz
        assert_eq!(r.vehicle, 1);
    }

    #[test]
    fn every_rate_key_is_an_output_setting() {
        let o = OutputSettings::default();
        for c in &CHANNELS {
            assert!(
                c.rate.period(&o, 5e-5).is_some(),
                "{}: {:?}",
                c.topic,
                c.rate
            );
        }
        let o = OutputSettings {
            probes_every_n_steps: 3,
            deflection_rate_hz: 1000.0,
            ..OutputSettings::default()
        };
        let s = Schedule::new(&o, 5e-5);
        assert_eq!(s.of(crate::channels::probes::TOPIC), Some(Period::Every(3)));
        assert_eq!(
            s.of(crate::channels::deflection::TOPIC),
            Some(Period::Every(20))
        );
        assert_eq!(s.of(crate::channels::axial::TOPIC), Some(Period::OnChange));
        assert_eq!(s.of(crate::channels::envelope::TOPIC), Some(Period::AtEnd));
        assert_eq!(
            s.of(crate::channels::flat_impacts::TOPIC),
            Some(Period::PerEvent)
        );
    }
}
