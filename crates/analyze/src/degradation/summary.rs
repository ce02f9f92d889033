//! What a degradation loop came to, in a few numbers: the stdout summary of
//! `analyze degradation` and its `--json` object, whose keys are those of
//! `railvti degrade --json` where they say the same.

use super::growth::{hanging_sleepers, max_settlement, mean_settlement, peak_force_kn};
use super::level::LevelStd;
use super::records::DegradationLoop;
use crate::report::significant;

/// The loop's outcome, from its first and last records.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Records (steps) read.
    pub steps: usize,
    /// Whether the last record is the final track's (the loop finished).
    pub finished: bool,
    /// The tonnage applied (MGT): the last record's.
    pub mgt: f64,
    /// The axle passes applied: the last record's.
    pub axle_passes: f64,
    /// The largest settlement of the last record (mm).
    pub max_settlement_mm: f64,
    /// Where it is (m).
    pub max_settlement_at_m: f64,
    /// The mean settlement of the last record (mm).
    pub mean_settlement_mm: f64,
    /// Hanging sleepers (with a void) of the first record.
    pub first_hanging_sleepers: usize,
    /// Hanging sleepers of the last record.
    pub hanging_sleepers: usize,
    /// The traffic's peak contact force in the first record's passages (kN).
    pub first_max_contact_force_kn: f64,
    /// And in the last record's.
    pub last_max_contact_force_kn: f64,
    /// The window of the level's standard deviation (m).
    pub window_m: f64,
    /// The last record's level: its largest standard deviation of a window
    /// (mm; None: no whole window, or the step's level unknown).
    pub max_level_std_mm: Option<f64>,
}

/// The summary of `l`, whose level is `level` in windows of `window_m`.
pub fn summary(l: &DegradationLoop, level: &LevelStd, window_m: f64) -> Summary {
    let (first, last) = (&l.records[0], l.last());
    let (at, max) = max_settlement(last);
    Summary {
        steps: l.records.len(),
        finished: l.finished(),
        mgt: last.mgt_before,
        axle_passes: last.axle_passes_before,
        max_settlement_mm: max,
        max_settlement_at_m: last.sleeper_x_m[at],
        mean_settlement_mm: mean_settlement(last),
        first_hanging_sleepers: hanging_sleepers(first),
        hanging_sleepers: hanging_sleepers(last),
        first_max_contact_force_kn: peak_force_kn(first),
        last_max_contact_force_kn: peak_force_kn(last),
        window_m,
        max_level_std_mm: level.last_max_mm,
    }
}

impl Summary {
    /// As one JSON object (the field names above).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "steps": self.steps,
            "finished": self.finished,
            "mgt": self.mgt,
            "axle_passes": self.axle_passes,
            "max_settlement_mm": self.max_settlement_mm,
            "max_settlement_at_m": self.max_settlement_at_m,
            "mean_settlement_mm": self.mean_settlement_mm,
            "first_hanging_sleepers": self.first_hanging_sleepers,
            "hanging_sleepers": self.hanging_sleepers,
            "first_max_contact_force_kn": self.first_max_contact_force_kn,
            "last_max_contact_force_kn": self.last_max_contact_force_kn,
            "window_m": self.window_m,
            "max_level_std_mm": self.max_level_std_mm,
        })
    }

    /// As readable lines.
    pub fn lines(&self) -> Vec<String> {
        let g = |v: f64| significant(v, 4);
        vec![
            format!(
                "degradation: {} steps{}, {} MGT, {} axle passes",
                self.steps,
                if self.finished {
                    ""
                } else {
                    " (stopped before the final track)"
                },
                g(self.mgt),
                g(self.axle_passes)
            ),
            format!(
                "  settlement: max {} mm at {} m, mean {} mm",
                g(self.max_settlement_mm),
                g(self.max_settlement_at_m),
                g(self.mean_settlement_mm)
            ),
            format!(
                "  hanging sleepers: {} -> {}",
                self.first_hanging_sleepers, self.hanging_sleepers
            ),
            format!(
                "  peak contact force (the traffic's largest): {} -> {} kN",
                g(self.first_max_contact_force_kn),
                g(self.last_max_contact_force_kn)
            ),
            format!(
                "  settled level (last step): largest standard deviation in a {} m window: {}",
                g(self.window_m),
                self.max_level_std_mm
                    .map_or("none (no whole window)".into(), |s| format!("{} mm", g(s)))
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::super::records::tests::record;
    use super::*;

    #[test]
    fn the_summary_takes_the_first_and_last_records() {
        let mut last = record(3, 1.5, &[0.5, 2.5, 1.0]);
        last.axle_passes = 0.0;
        let l = DegradationLoop {
            dir: "d".into(),
            records: vec![record(0, 0.0, &[0.0; 3]), last],
            notes: Vec::new(),
        };
        let level = LevelStd {
            table: polars::prelude::DataFrame::empty(),
            windows: Vec::new(),
            last_max_mm: Some(0.25),
            notes: Vec::new(),
        };
        let s = summary(&l, &level, 200.0);
        assert_eq!(
            (s.steps, s.finished, s.mgt, s.axle_passes),
            (2, true, 1.5, 1.5e5)
        );
        assert_eq!((s.max_settlement_mm, s.max_settlement_at_m), (2.5, 10.6));
        assert_eq!((s.first_hanging_sleepers, s.hanging_sleepers), (0, 1));
        assert_eq!(
            (s.first_max_contact_force_kn, s.last_max_contact_force_kn),
            (100.0, 103.0)
        );
        assert_eq!(s.to_json()["max_settlement_at_m"], 10.6);
        assert_eq!(s.to_json()["max_level_std_mm"], 0.25);
        assert_eq!(
            s.lines()[0],
            "degradation: 2 steps, 1.5 MGT, 150000 axle passes"
        );
    }
}
