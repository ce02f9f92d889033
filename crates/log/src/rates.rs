//! How often each channel is written, from the scenario's `output` settings:
//! every n-th step for the full-rate groups, a rate in Hz of simulated time
//! (rounded to a whole number of steps) for the deflection profile and the
//! scene, on change for the axial force, once at the end of the run for the
//! envelopes along the line, once per event for the wheel flats' impacts. Each channel's [`Rate`] names its
//! `[output]` key; `crate::schedule` holds the periods of every channel of
//! the registry for one run.

use crate::output_settings::OutputSettings;

/// How often a channel is written; step 0 (the static start) always is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rate {
    /// Every n-th step, n from the `[output]` key (an integer).
    EveryNSteps(&'static str),
    /// At a rate in Hz of simulated time from the `[output]` key, rounded to
    /// a whole number of steps.
    Hz(&'static str),
    /// At step 0 and whenever the channel's value changes.
    OnChange,
    /// Once, at the end of the run, whatever its status (complete,
    /// interrupted, diverged): the channel's source watches every step and
    /// writes what it kept, in as many messages as it needs.
    AtEnd,
    /// One message per event, after the step that completes it (zero or more
    /// a step), and at the end of the run one per event still open; the
    /// channel's source watches every step.
    PerEvent,
}

impl Rate {
    /// The `[output]` key that sets the rate (None: on change).
    pub fn key(&self) -> Option<&'static str> {
        match self {
            Self::EveryNSteps(k) | Self::Hz(k) => Some(k),
            Self::OnChange | Self::AtEnd | Self::PerEvent => None,
        }
    }

    /// The period for the settings `output` and time step `dt_s`; None if
    /// `output` has no number under the rate's key.
    pub fn period(&self, output: &OutputSettings, dt_s: f64) -> Option<Period> {
        match *self {
            Self::EveryNSteps(key) => {
                let n = output_setting(output, key)?.as_integer()?;
                Some(Period::Every(usize::try_from(n).ok()?.max(1)))
            }
            Self::Hz(key) => {
                let hz = output_setting(output, key)?.as_float()?;
                Some(Period::Every(steps_for_rate(hz, dt_s)))
            }
            Self::OnChange => Some(Period::OnChange),
            Self::AtEnd => Some(Period::AtEnd),
            Self::PerEvent => Some(Period::PerEvent),
        }
    }
}

/// The value of `output.<key>`, found through the settings' table (so the
/// registry can name a key without a hand-kept match).
pub(crate) fn output_setting(output: &OutputSettings, key: &str) -> Option<toml::Value> {
    output.to_table().get(key).cloned()
}

/// When a channel is due in a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Period {
    /// Every n-th step (n >= 1), from step 0.
    Every(usize),
    /// At step 0 and whenever the value changes.
    OnChange,
    /// Once, at the end of the run.
    AtEnd,
    /// Once per event.
    PerEvent,
}

impl Period {
    /// Steps between two messages; None for an on-change, end-of-run or
    /// per-event channel.
    pub fn every_n_steps(self) -> Option<usize> {
        match self {
            Self::Every(n) => Some(n),
            Self::OnChange | Self::AtEnd | Self::PerEvent => None,
        }
    }

    /// Whether the channel's source watches every step and writes what it
    /// still holds at the end of the run (end-of-run and per-event channels).
    pub fn watches(self) -> bool {
        matches!(self, Self::AtEnd | Self::PerEvent)
    }

    /// How the channel metadata states the period: the steps between two
    /// messages, `on change`, `at end` or `per event`.
    pub fn label(self) -> String {
        match self {
            Self::Every(n) => n.to_string(),
            Self::OnChange => "on change".into(),
            Self::AtEnd => "at end".into(),
            Self::PerEvent => "per event".into(),
        }
    }
}

/// Whole steps between messages at `rate_hz` (at least 1).
pub(crate) fn steps_for_rate(rate_hz: f64, dt_s: f64) -> usize {
    let n = (1.0 / (rate_hz * dt_s)).round();
    if n.is_finite() && n >= 1.0 {
        n as usize
    } else {
        1
    }
}

/// Whether a channel with period `every` is written at `step`.
#[inline]
pub(crate) fn due(step: usize, every: usize) -> bool {
    step.is_multiple_of(every)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_round_to_whole_steps() {
        assert_eq!(steps_for_rate(500.0, 5e-5), 40);
        assert_eq!(steps_for_rate(100.0, 5e-5), 200);
        assert_eq!(steps_for_rate(1e9, 5e-5), 1);
        assert!(due(0, 40) && due(80, 40) && !due(81, 40));
        assert!(Period::PerEvent.watches() && Period::AtEnd.watches());
        assert!(!Period::OnChange.watches() && !Period::Every(1).watches());
    }
}
