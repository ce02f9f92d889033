//! What the scenario's `[output]` table means: how often each channel group
//! is logged, the scene's exaggeration, the chunking of the file and the
//! envelope bins. Core keeps the table as written
//! ([`ForeignTable`]); this module reads it,
//! refuses unknown keys and impossible values naming the field, and writes
//! the defaults back so that the resolved scenario lists every setting.

use railvti_core::scenario::{ForeignTable, Scenario, ScenarioError, non_negative, positive};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Most chainage bins of the envelopes along the line (memory: about 80 bytes a bin).
const MAX_ENVELOPE_BINS: f64 = 1e7;
/// The largest `output.chunk_size_kib`: 1 GiB.
const MAX_CHUNK_SIZE_KIB: u64 = 1 << 20;

/// The `[output]` settings of a run.
/// Each field's doc comment is its row of the rates table in
/// `schemas/README.md` (generated, see `channels::docs`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSettings {
    /// Every n-th step (an integer >= 1).
    pub vehicle_every_n_steps: usize,
    /// Every n-th step (an integer >= 1).
    pub contact_every_n_steps: usize,
    /// Every n-th step (an integer >= 1).
    pub probes_every_n_steps: usize,
    /// Every n-th step (an integer >= 1).
    pub solver_every_n_steps: usize,
    /// Hz of simulated time, rounded to a whole number of steps.
    pub deflection_rate_hz: f64,
    /// Hz of simulated time, rounded to a whole number of steps.
    pub scene_rate_hz: f64,
    /// Vertical exaggeration of the motions in the 3D scene (no unit).
    pub scene_exaggeration: f64,
    /// Longest wall time between two flushed chunks (s): what a killed run
    /// can lose.
    pub flush_interval_s: f64,
    /// Uncompressed size at which a chunk is closed, 1 to 1048576 KiB: what a
    /// killed run can lose, whatever the machine's speed.
    pub chunk_size_kib: u64,
    /// Chainage step of the bins of `/line/envelope` (m); 0: the element
    /// length (continuous support) or the sleeper spacing (discrete support).
    pub envelope_step_m: f64,
}

impl Default for OutputSettings {
    fn default() -> Self {
        Self {
            vehicle_every_n_steps: 1,
            contact_every_n_steps: 1,
            probes_every_n_steps: 1,
            solver_every_n_steps: 1,
            deflection_rate_hz: 500.0,
            scene_rate_hz: 100.0,
            scene_exaggeration: 500.0,
            flush_interval_s: 1.0,
            chunk_size_kib: 1024,
            envelope_step_m: 0.0,
        }
    }
}

impl OutputSettings {
    /// The settings of `scenario`'s `[output]`, validated (`source` names the
    /// file in errors).
    pub fn of(scenario: &Scenario, source: &str) -> Result<Self, ScenarioError> {
        let settings = Self::deserialize(toml::Value::Table(scenario.output.to_table())).map_err(
            |e: toml::de::Error| ScenarioError::Parse {
                source_name: source.into(),
                message: format!("{}\nin `output`", e.message()),
            },
        )?;
        settings.validate(scenario)?;
        Ok(settings)
    }

    /// As [`Self::of`], and writes every setting, defaults included, back into
    /// `scenario.output`: the resolved scenario ([`Scenario::to_toml`]) then
    /// lists them all (sorted by key, as core keeps the table).
    pub fn resolve(scenario: &mut Scenario, source: &str) -> Result<Self, ScenarioError> {
        let settings = Self::of(scenario, source)?;
        scenario.output = settings.to_table();
        Ok(settings)
    }

    /// The settings as a scenario table (their serialized form: every field,
    /// under its own name).
    pub fn to_table(&self) -> ForeignTable {
        let table = match toml::Table::try_from(self) {
            Ok(t) => t,
            // numbers and no maps: serializing cannot fail
            Err(_) => toml::Table::new(),
        };
        ForeignTable::from_entries(table)
    }

    /// The chainage step of the envelope bins: `envelope_step_m` if set
    /// (> 0), else the track's [`Scenario::support_step_m`].
    pub fn envelope_step_m(&self, scenario: &Scenario) -> f64 {
        if self.envelope_step_m > 0.0 {
            self.envelope_step_m
        } else {
            scenario.support_step_m()
        }
    }

    fn validate(&self, s: &Scenario) -> Result<(), ScenarioError> {
        for (f, n) in [
            ("output.vehicle_every_n_steps", self.vehicle_every_n_steps),
            ("output.contact_every_n_steps", self.contact_every_n_steps),
            ("output.probes_every_n_steps", self.probes_every_n_steps),
            ("output.solver_every_n_steps", self.solver_every_n_steps),
        ] {
            if n == 0 {
                return Err(ScenarioError::invalid(f, n, "an integer >= 1"));
            }
        }
        positive("output.deflection_rate_hz", self.deflection_rate_hz)?;
        positive("output.scene_rate_hz", self.scene_rate_hz)?;
        non_negative("output.scene_exaggeration", self.scene_exaggeration)?;
        positive("output.flush_interval_s", self.flush_interval_s)?;
        if !(1..=MAX_CHUNK_SIZE_KIB).contains(&self.chunk_size_kib) {
            return Err(ScenarioError::invalid(
                "output.chunk_size_kib",
                self.chunk_size_kib,
                format!("an integer from 1 to {MAX_CHUNK_SIZE_KIB} (1 GiB)"),
            ));
        }
        if self.envelope_step_m != 0.0 {
            positive("output.envelope_step_m", self.envelope_step_m)?;
        }
        let bins = s.track.length_m / self.envelope_step_m(s);
        if bins > MAX_ENVELOPE_BINS {
            return Err(ScenarioError::invalid(
                "output.envelope_step_m",
                self.envelope_step_m,
                format!(
                    "a step giving at most {MAX_ENVELOPE_BINS:e} bins over track.length_m = {} m (got {bins:.3e})",
                    s.track.length_m
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use railvti_core::scenario::{SupportKind, parse_override};

    fn with(key: &str, value: &str) -> Scenario {
        let o = parse_override(&format!("output.{key}={value}")).unwrap();
        Scenario::parse_with_overrides("", "<test>", &[o]).unwrap()
    }

    #[test]
    fn the_envelope_step_is_positive_or_the_default() {
        let mut s = Scenario::default();
        let o = OutputSettings::of(&s, "<test>").unwrap();
        assert_eq!(o.envelope_step_m(&s), s.track.element_length_m);
        s.track.support.kind = SupportKind::Discrete;
        assert_eq!(o.envelope_step_m(&s), s.track.support.sleeper_spacing_m);
        let s = with("envelope_step_m", "0.25");
        let o = OutputSettings::of(&s, "<test>").unwrap();
        assert_eq!(o.envelope_step_m(&s), 0.25);
        for bad in ["-1.0", "nan", "inf", "1e-9"] {
            let e = OutputSettings::of(&with("envelope_step_m", bad), "<test>")
                .unwrap_err()
                .to_string();
            assert!(e.contains("output.envelope_step_m"), "{bad}: {e}");
        }
    }

    #[test]
    fn unknown_keys_and_impossible_values_are_refused_by_name() {
        let e = OutputSettings::of(&with("scene_rate", "1.0"), "s.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.toml") && e.contains("scene_rate") && e.contains("output"),
            "{e}"
        );
        for (key, value) in [
            ("vehicle_every_n_steps", "0"),
            ("deflection_rate_hz", "0.0"),
            ("scene_exaggeration", "-1.0"),
            ("flush_interval_s", "-2.0"),
            ("chunk_size_kib", "0"),
            ("chunk_size_kib", "2000000"),
        ] {
            let e = OutputSettings::of(&with(key, value), "<test>")
                .unwrap_err()
                .to_string();
            assert!(e.contains(&format!("output.{key}")), "{key}={value}: {e}");
        }
    }

    #[test]
    fn resolving_lists_every_setting_and_reads_back_the_same() {
        let mut s = with("scene_rate_hz", "50.0");
        let o = OutputSettings::resolve(&mut s, "<test>").unwrap();
        assert_eq!(o.scene_rate_hz, 50.0);
        let text = s.to_toml();
        let section = &text[text.find("[output]").unwrap()..];
        let keys: Vec<&str> = section
            .lines()
            .skip(1)
            .filter_map(|l| l.split(" = ").next())
            .collect();
        let serialized = toml::Value::try_from(&o).unwrap();
        let mut every: Vec<&str> = serialized
            .as_table()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        every.sort_unstable();
        assert_eq!(keys, every);
        let back = Scenario::from_toml(&text, "<resolved>").unwrap();
        assert_eq!(back, s);
        assert_eq!(back.to_toml(), text);
        assert_eq!(OutputSettings::of(&back, "<resolved>").unwrap(), o);
    }
}
