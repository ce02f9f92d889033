//! The static wheel load and the axle load of a run (from the summary, else
//! step 0 and the scenario), and the ratios built on them: the dynamic
//! factor and the paper's RD.

use super::PeakRow;
use crate::load::RunLog;
use railvti_log::peaks::Cell;
use railvti_log::peaks::ContactFacts;
use railvti_log::peaks::fields;

/// Standard gravity, for the axle load when only the wheel load is known.
const GRAVITY_M_PER_S2: f64 = 9.81;

/// A metadata value as a number, from the summary, else the run record.
pub(super) fn metadata_number(log: &RunLog, key: &str) -> Option<(f64, &'static str)> {
    for record in [fields::SUMMARY_RECORD, fields::RUN_RECORD] {
        if let Some(v) = log
            .metadata
            .get(record)
            .and_then(|m| m.get(key))
            .and_then(|v| v.trim().parse::<f64>().ok())
            && v.is_finite()
        {
            return Some((v, record));
        }
    }
    None
}

pub(super) fn loads(
    log: &RunLog,
    row: &mut PeakRow,
    contact: Option<ContactFacts>,
    max_deflection_mm: Option<f64>,
) {
    let scenario = log.metadata.get(fields::SCENARIO_RECORD);
    let scenario_number = |k: &str| {
        scenario
            .and_then(|s| s.get(k))
            .and_then(|v| v.trim().parse::<f64>().ok())
    };
    let wheel_load = metadata_number(log, fields::STATIC_WHEEL_LOAD_KN).or_else(|| {
        contact
            .as_ref()
            .and_then(|c| c.first_max_force_kn)
            .map(|f| (f, "step 0 contact force"))
    });
    let is_car = scenario
        .and_then(|s| s.get(fields::SCENARIO_VEHICLE_KIND))
        .is_none_or(|k| k == "car");
    let axle_load = metadata_number(log, fields::AXLE_LOAD_T)
        .or_else(|| {
            scenario_number(fields::SCENARIO_TARGET_AXLE_LOAD_T)
                .filter(|_| is_car)
                .map(|t| (t, "scenario target"))
        })
        .or_else(|| {
            let share = scenario_number(fields::SCENARIO_RAIL_SHARE)
                .filter(|s| *s > 0.0 && is_car)
                .unwrap_or(0.5);
            wheel_load.map(|(w, _)| {
                (
                    w * 1e3 / (GRAVITY_M_PER_S2 * share) / 1e3,
                    "static wheel load / rail share",
                )
            })
        });
    if let Some((w, source)) = wheel_load {
        row.put("static_wheel_load_kn", Cell::Float(w));
        row.put("static_wheel_load_kn.source", Cell::Str(source.into()));
        if let Some(f) = contact.as_ref().and_then(|c| c.max_force_kn)
            && w > 0.0
        {
            row.put("dynamic_factor", Cell::Float(f / w));
        }
    }
    if let Some((a, source)) = axle_load {
        row.put("axle_load_t", Cell::Float(a));
        row.put("axle_load_t.source", Cell::Str(source.into()));
        if let Some(d) = max_deflection_mm
            && a > 0.0
        {
            row.put("rd_mm_per_t", Cell::Float(d / a));
        }
    }
}
