//! The settlement along the line at a chosen tonnage (`--at-mgt`), and the
//! `settlement_profile` table.
//!
//! The loop records the settlement at the start of each step only; between
//! two records the law was advanced over the step's axle passes in one
//! block, so what it did in between is not recorded. The settlement at a
//! tonnage between two records is interpolated linearly in MGT (exact at
//! the records; between them the laws, concave in the cycles, settle a
//! little more early in a step than the line says). The void at that
//! tonnage is the earlier record's: the track the traffic ran on for the
//! whole step.

use polars::prelude::DataFrame;

use super::records::DegradationLoop;
use crate::error::AnalyzeError;
use crate::table::{Cell, FinishFrame, TableBuilder};

/// Tonnages of the default profile: evenly spaced from 0 to the last record.
pub const DEFAULT_PROFILES: usize = 5;

/// The settlement along the line at one tonnage.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Million gross tonnes.
    pub mgt: f64,
    /// The step whose track carried the traffic at that tonnage (the last
    /// record at or before it).
    pub step: usize,
    /// Each sleeper's settlement (mm).
    pub settlement_mm: Vec<f64>,
    /// Each sleeper's void (mm; None: bonded) on that step's track.
    pub void_mm: Vec<Option<f64>>,
}

/// [`DEFAULT_PROFILES`] tonnages from 0 to the loop's last (one if that is 0).
pub fn default_mgts(l: &DegradationLoop) -> Vec<f64> {
    let last = l.last_mgt();
    if last == 0.0 {
        return vec![0.0];
    }
    let k = DEFAULT_PROFILES - 1;
    (0..=k)
        .map(|i| {
            if i == k {
                last
            } else {
                last * i as f64 / k as f64
            }
        })
        .collect()
}

/// The settlement along the line at `mgt` (refused naming `--at-mgt` past
/// the last record or below the first).
pub fn profile_at(l: &DegradationLoop, mgt: f64) -> Result<Profile, AnalyzeError> {
    let rs = &l.records;
    let (first, last) = (rs[0].mgt_before, l.last_mgt());
    let refuse = |why: String| AnalyzeError::Usage {
        option: format!("--at-mgt {mgt}"),
        message: why,
    };
    if !mgt.is_finite() || mgt < first {
        return Err(refuse(format!(
            "expected a tonnage (MGT) from {first} to the last record's {last}"
        )));
    }
    if mgt > last {
        return Err(refuse(format!(
            "beyond the loop's last record: step {} at {last} MGT{}",
            l.last().step,
            if l.finished() {
                ""
            } else {
                " (the loop stopped before its end)"
            }
        )));
    }
    // the last record at or before `mgt`
    let i = rs.partition_point(|r| r.mgt_before <= mgt) - 1;
    let a = &rs[i];
    let settlement_mm = match rs.get(i + 1) {
        Some(b) if a.mgt_before < mgt => {
            let t = (mgt - a.mgt_before) / (b.mgt_before - a.mgt_before);
            a.settlement_mm
                .iter()
                .zip(&b.settlement_mm)
                .map(|(sa, sb)| sa + t * (sb - sa))
                .collect()
        }
        _ => a.settlement_mm.clone(),
    };
    Ok(Profile {
        mgt,
        step: a.step,
        settlement_mm,
        void_mm: a.void_mm.clone(),
    })
}

/// The `settlement_profile` table: one row per tonnage and sleeper,
/// `mgt, step, sleeper_x_m, settlement_mm, void_mm`.
pub fn profile_table(l: &DegradationLoop, profiles: &[Profile]) -> Result<DataFrame, AnalyzeError> {
    let mut t = TableBuilder::new();
    let x = &l.records[0].sleeper_x_m;
    for p in profiles {
        for (k, &x) in x.iter().enumerate() {
            t.set("mgt", Cell::Float(p.mgt));
            t.set("step", Cell::Int(p.step as i64));
            t.set("sleeper_x_m", Cell::Float(x));
            t.set("settlement_mm", Cell::Float(p.settlement_mm[k]));
            t.set("void_mm", p.void_mm[k].map_or(Cell::Null, Cell::Float));
            t.end_row();
        }
    }
    t.finish_frame("settlement_profile")
}

#[cfg(test)]
mod tests {
    use super::super::records::tests::record;
    use super::*;

    fn looped() -> DegradationLoop {
        let mut last = record(2, 2.0, &[1.0, 4.0, 2.0]);
        last.axle_passes = 0.0;
        DegradationLoop {
            dir: "d".into(),
            records: vec![
                record(0, 0.0, &[0.0, 0.0, 0.0]),
                record(1, 0.5, &[0.5, 2.0, 1.0]),
                last,
            ],
            notes: Vec::new(),
        }
    }

    #[test]
    fn between_records_the_settlement_is_linear_in_mgt_at_them_exact() {
        let l = looped();
        // 1.25 MGT: halfway from 0.5 to 2.0
        let p = profile_at(&l, 1.25).unwrap();
        assert_eq!(p.settlement_mm, [0.75, 3.0, 1.5]);
        assert_eq!(p.step, 1);
        assert_eq!(p.void_mm, l.records[1].void_mm);
        // 0.2 MGT: 0.4 of the way to 0.5
        let p = profile_at(&l, 0.2).unwrap();
        let want = [0.2, 0.8, 0.4];
        for (g, w) in p.settlement_mm.iter().zip(want) {
            assert!((g - w).abs() < 1e-15, "{g} {w}");
        }
        assert_eq!(profile_at(&l, 0.5).unwrap().settlement_mm, [0.5, 2.0, 1.0]);
        let end = profile_at(&l, 2.0).unwrap();
        assert_eq!((end.step, end.settlement_mm), (2, vec![1.0, 4.0, 2.0]));
    }

    #[test]
    fn a_tonnage_past_the_last_record_is_refused_naming_it() {
        let l = looped();
        let e = profile_at(&l, 2.5).unwrap_err();
        assert!(e.is_bad_input());
        assert_eq!(
            e.to_string(),
            "--at-mgt 2.5: beyond the loop's last record: step 2 at 2 MGT"
        );
        let e = profile_at(&l, -1.0).unwrap_err().to_string();
        assert!(e.starts_with("--at-mgt -1: expected a tonnage"), "{e}");
        assert!(profile_at(&l, f64::NAN).is_err());
    }

    #[test]
    fn the_default_tonnages_span_the_loop_and_the_table_has_a_row_per_sleeper() {
        let l = looped();
        assert_eq!(default_mgts(&l), [0.0, 0.5, 1.0, 1.5, 2.0]);
        let ps: Vec<Profile> = default_mgts(&l)
            .iter()
            .map(|&m| profile_at(&l, m).unwrap())
            .collect();
        let df = profile_table(&l, &ps).unwrap();
        assert_eq!(df.height(), 15);
        let names: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|c| c.to_string())
            .collect();
        assert_eq!(
            names,
            ["mgt", "step", "sleeper_x_m", "settlement_mm", "void_mm"]
        );
        let one = DegradationLoop {
            records: vec![record(0, 0.0, &[0.0])],
            ..l
        };
        assert_eq!(default_mgts(&one), [0.0]);
    }
}
