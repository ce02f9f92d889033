//! The growth of the settlement over the loop's records: the `growth` table
//! (one row per record and sleeper) and the `steps` table (one row per
//! record). `mgt` and `axle_passes` are the tonnage and the axle passes
//! applied before the record (the record's `mgt_before` and
//! `axle_passes_before`): where its settlement stands.

use polars::prelude::DataFrame;
use railvti_degrade::LoopStep;

use super::records::DegradationLoop;
use crate::error::AnalyzeError;
use crate::table::{Cell, FinishFrame, TableBuilder};

/// A record's sleepers with a void (not bonded to their ballast).
pub fn hanging_sleepers(r: &LoopStep) -> usize {
    r.void_mm.iter().filter(|v| v.is_some()).count()
}

/// The largest peak contact force of the traffic's vehicles (kN).
pub fn peak_force_kn(r: &LoopStep) -> f64 {
    r.max_contact_force_kn
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The largest settlement of a record and its sleeper's index.
pub fn max_settlement(r: &LoopStep) -> (usize, f64) {
    r.settlement_mm
        .iter()
        .copied()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |best, (i, s)| {
            if s > best.1 { (i, s) } else { best }
        })
}

/// The mean settlement of a record (mm).
pub fn mean_settlement(r: &LoopStep) -> f64 {
    r.settlement_mm.iter().sum::<f64>() / r.settlement_mm.len() as f64
}

/// The `growth` table: `step, mgt, axle_passes, sleeper_x_m, settlement_mm,
/// void_mm, largest_cycle_kn`.
pub fn growth_table(l: &DegradationLoop) -> Result<DataFrame, AnalyzeError> {
    let mut t = TableBuilder::new();
    for r in &l.records {
        for k in 0..r.sleeper_x_m.len() {
            t.set("step", Cell::Int(r.step as i64));
            t.set("mgt", Cell::Float(r.mgt_before));
            t.set("axle_passes", Cell::Float(r.axle_passes_before));
            t.set("sleeper_x_m", Cell::Float(r.sleeper_x_m[k]));
            t.set("settlement_mm", Cell::Float(r.settlement_mm[k]));
            t.set("void_mm", r.void_mm[k].map_or(Cell::Null, Cell::Float));
            t.set("largest_cycle_kn", Cell::Float(r.largest_cycle_kn[k]));
            t.end_row();
        }
    }
    t.finish_frame("growth")
}

/// The `steps` table: `step, mgt, axle_passes, max_settlement_mm,
/// mean_settlement_mm, hanging_sleepers, max_contact_force_kn` (the largest
/// of the traffic's vehicles).
pub fn steps_table(l: &DegradationLoop) -> Result<DataFrame, AnalyzeError> {
    let mut t = TableBuilder::new();
    for r in &l.records {
        t.set("step", Cell::Int(r.step as i64));
        t.set("mgt", Cell::Float(r.mgt_before));
        t.set("axle_passes", Cell::Float(r.axle_passes_before));
        t.set("max_settlement_mm", Cell::Float(max_settlement(r).1));
        t.set("mean_settlement_mm", Cell::Float(mean_settlement(r)));
        t.set("hanging_sleepers", Cell::Int(hanging_sleepers(r) as i64));
        t.set("max_contact_force_kn", Cell::Float(peak_force_kn(r)));
        t.end_row();
    }
    t.finish_frame("steps")
}

#[cfg(test)]
mod tests {
    use super::super::records::tests::record;
    use super::*;

    #[test]
    fn the_tables_hold_every_record_and_sleeper() {
        let l = DegradationLoop {
            dir: "d".into(),
            records: vec![
                record(0, 0.0, &[0.0, 0.0, 0.0]),
                record(1, 0.5, &[0.5, 2.0, 1.0]),
            ],
            notes: Vec::new(),
        };
        let g = growth_table(&l).unwrap();
        assert_eq!(g.height(), 6);
        let void: Vec<Option<f64>> = g.column("void_mm").unwrap().f64().unwrap().iter().collect();
        assert_eq!(void, [None, None, None, None, Some(0.1), None]);
        let s = steps_table(&l).unwrap();
        let col = |c: &str| -> Vec<f64> {
            s.column(c)
                .unwrap()
                .cast(&polars::prelude::DataType::Float64)
                .unwrap()
                .f64()
                .unwrap()
                .iter()
                .flatten()
                .collect()
        };
        assert_eq!(col("max_settlement_mm"), [0.0, 2.0]);
        assert_eq!(col("mean_settlement_mm"), [0.0, 3.5 / 3.0]);
        assert_eq!(col("hanging_sleepers"), [0.0, 1.0]);
        assert_eq!(col("max_contact_force_kn"), [100.0, 101.0]);
        assert_eq!(col("axle_passes"), [0.0, 0.5e5]);
    }
}
