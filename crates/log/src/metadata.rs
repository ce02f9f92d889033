//! The file-level records that make a log explain itself: the resolved
//! scenario, the run (program, start time, solver, size), the summary written
//! at the end, and the scenario files attached as given and as resolved.
//! Metadata values are strings; keys carry their units.

use std::collections::BTreeMap;
use std::time::{SystemTime, UNIX_EPOCH};

use super::schedule::Schedule;
use railvti_core::Summary;
use railvti_core::model::Model;
use railvti_core::scenario::Scenario;

/// Metadata record holding every resolved scenario parameter (dotted keys).
pub const SCENARIO: &str = "railvti.scenario";
/// Metadata record describing the run.
pub const RUN: &str = "railvti.run";
/// Metadata record with the run's peaks and status, written at the end.
pub const SUMMARY: &str = "railvti.summary";
/// Metadata record added by `railvti recover`.
pub const RECOVERY: &str = "railvti.recovery";
/// Attachment: the scenario file as given (empty for the built-in baseline).
pub const SCENARIO_GIVEN: &str = "scenario.given.toml";
/// Attachment: the fully resolved scenario.
pub const SCENARIO_RESOLVED: &str = "scenario.resolved.toml";
/// Media type of both scenario attachments.
pub const TOML_MEDIA_TYPE: &str = "application/toml";
/// Version of the log layout (channels, schemas, metadata), for readers.
pub const LOG_FORMAT: &str = "railvti-mcap/1";

/// Where the scenario of a run came from, for the metadata and attachments.
#[derive(Clone, Debug, Default)]
pub struct ScenarioSource {
    /// The scenario file as given (empty: the built-in baseline).
    pub text: String,
    /// Its path, or a description such as `<built-in paper baseline>`.
    pub source: String,
    /// The `--set KEY=VALUE` overrides, in order.
    pub overrides: Vec<String>,
}

/// `railvti.scenario`: every resolved parameter as `dotted.key_unit = value`.
pub fn scenario_metadata(scenario: &Scenario) -> BTreeMap<String, String> {
    scenario.flatten().into_iter().collect()
}

/// Wall-clock time now, as (nanoseconds since the Unix epoch, RFC 3339 UTC text).
pub fn now_utc() -> (u64, String) {
    let d = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    (d.as_nanos() as u64, rfc3339_utc(d.as_secs()))
}

/// `YYYY-MM-DDThh:mm:ssZ` of Unix time `secs` (civil-from-days, H. Hinnant).
pub fn rfc3339_utc(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

/// Settings of the log itself, recorded in `railvti.run`.
#[derive(Clone, Debug)]
pub struct LogSettings {
    /// `none`, `lz4` or `zstd`.
    pub compression: String,
    /// Target uncompressed chunk size.
    pub chunk_size_bytes: u64,
    /// Longest wall time between flushed chunks; None: chunks close by size
    /// only (a reproducible log).
    pub flush_interval_s: Option<f64>,
}

/// `railvti.run`: program, start time, solver settings, size of the run, log settings.
pub fn run_metadata(
    model: &Model,
    source: &ScenarioSource,
    start: &str,
    schedule: &Schedule,
    log: &LogSettings,
) -> BTreeMap<String, String> {
    let s = &model.scenario.solver;
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_string(), v);
    };
    put("program", "railvti".into());
    put("version", env!("CARGO_PKG_VERSION").into());
    put("log_format", LOG_FORMAT.into());
    put("mcap_library", format!("mcap-rust/{}", mcap::VERSION));
    put("start_time_utc", start.into());
    put("scenario_name", model.scenario.name.clone());
    put("scenario_source", source.source.clone());
    put("scenario_overrides", source.overrides.join(" "));
    put(
        "solver.method",
        "newmark + exact condensed Hertz contact (Newton)".into(),
    );
    put("solver.dt_s", s.dt_s.to_string());
    put("solver.newmark_gamma", s.newmark_gamma.to_string());
    put("solver.newmark_beta", s.newmark_beta.to_string());
    put("solver.contact_tolerance", s.contact_tolerance.to_string());
    put(
        "solver.max_newton_iterations",
        s.max_newton_iterations.to_string(),
    );
    put("dofs", model.dofs().to_string());
    put("track_dofs", model.layout.dofs.to_string());
    put("vehicle_dofs", model.vehicle.dof_names.len().to_string());
    put("vehicle_dof_names", model.vehicle.dof_names.join(","));
    put("wheels", model.vehicle.wheels.len().to_string());
    put("rail_nodes", model.layout.node_dofs.len().to_string());
    put("sleepers", model.layout.sleepers.len().to_string());
    put("steps_planned", model.steps.to_string());
    put("speed_m_per_s", model.speed_m_per_s.to_string());
    put("start_m", model.start_m.to_string());
    put("end_m", model.end_m.to_string());
    put("axial_force_n", model.rail.axial_force_n.to_string());
    put("compression", log.compression.clone());
    put("chunk_size_bytes", log.chunk_size_bytes.to_string());
    match log.flush_interval_s {
        Some(s) => put("flush_interval_s", s.to_string()),
        None => put("reproducible", "true".into()),
    }
    // as in `railvti.summary`: a JSON array of sentences
    put(
        "notes",
        serde_json::to_string(&model.notes).unwrap_or_default(),
    );
    for (topic, every) in schedule.by_topic() {
        put(&format!("channel{topic}.every_n_steps"), every.to_string());
    }
    m
}

/// `railvti.summary`: every field of the summary as a string (floats in
/// shortest round-trip form), so that [`summary_from_metadata`] gives it back.
pub fn summary_metadata(summary: &Summary) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    if let Ok(serde_json::Value::Object(fields)) = serde_json::to_value(summary) {
        for (k, v) in fields {
            let text = match v {
                serde_json::Value::String(s) => s,
                other => other.to_string(),
            };
            m.insert(k, text);
        }
    }
    m
}

/// The summary's fields that depend on the machine and its load, left out of
/// a reproducible log's `railvti.summary`.
pub const MACHINE_TIMINGS: [&str; 2] = ["wall_s", "dof_steps_per_s"];

/// [`summary_metadata`] without the [`MACHINE_TIMINGS`].
pub fn reproducible_summary_metadata(summary: &Summary) -> BTreeMap<String, String> {
    let mut m = summary_metadata(summary);
    for k in MACHINE_TIMINGS {
        m.remove(k);
    }
    m
}

/// The [`Summary`] of a `railvti.summary` record: each value is parsed with the
/// type of the field of that name; a machine timing a reproducible log left
/// out ([`MACHINE_TIMINGS`]) reads as NaN (not recorded).
pub fn summary_from_metadata(map: &BTreeMap<String, String>) -> Result<Summary, String> {
    let missing: Vec<&str> = MACHINE_TIMINGS
        .into_iter()
        .filter(|k| !map.contains_key(*k))
        .collect();
    if missing.is_empty() {
        return summary_from_complete_metadata(map);
    }
    let mut filled = map.clone();
    for k in &missing {
        filled.insert((*k).to_string(), "0".into());
    }
    let mut s = summary_from_complete_metadata(&filled)?;
    for k in missing {
        match k {
            "wall_s" => s.wall_s = f64::NAN,
            "dof_steps_per_s" => s.dof_steps_per_s = f64::NAN,
            other => return Err(format!("no field {other} to leave unrecorded")),
        }
    }
    Ok(s)
}

fn summary_from_complete_metadata(map: &BTreeMap<String, String>) -> Result<Summary, String> {
    let template = serde_json::to_value(Summary::default()).map_err(|e| e.to_string())?;
    let serde_json::Value::Object(fields) = template else {
        return Err("the summary is not a JSON object".into());
    };
    let mut out = serde_json::Map::new();
    for (k, text) in map {
        let value = match fields.get(k) {
            Some(
                serde_json::Value::Number(_)
                | serde_json::Value::Bool(_)
                | serde_json::Value::Array(_),
            ) => serde_json::from_str(text).map_err(|e| format!("key `{k}` = `{text}`: {e}"))?,
            // strings, and optional strings absent from the default (diverged_reason)
            _ => serde_json::Value::String(text.clone()),
        };
        out.insert(k.clone(), value);
    }
    serde_json::from_value(serde_json::Value::Object(out)).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_utc_civil_dates() {
        assert_eq!(rfc3339_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(rfc3339_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(rfc3339_utc(1_700_000_000), "2023-11-14T22:13:20Z");
    }

    #[test]
    fn a_reproducible_summary_reads_back_without_the_machine_timings() {
        let s = Summary {
            name: "r".into(),
            status: "complete".into(),
            max_contact_force_kn: 97.5,
            wall_s: 1.25,
            dof_steps_per_s: 1.234e7,
            ..Summary::default()
        };
        let m = reproducible_summary_metadata(&s);
        assert!(!m.contains_key("wall_s") && !m.contains_key("dof_steps_per_s"));
        let back = summary_from_metadata(&m).unwrap();
        assert!(back.wall_s.is_nan() && back.dof_steps_per_s.is_nan());
        assert_eq!(
            Summary {
                wall_s: 1.25,
                dof_steps_per_s: 1.234e7,
                ..back
            },
            s
        );
    }

    #[test]
    fn summary_survives_the_string_map() {
        let s = Summary {
            name: "12".into(),
            status: "diverged".into(),
            diverged_reason: Some("at t = 0.1 s: boom".into()),
            max_rail_deflection_mm: 0.941_234_567_890_123,
            max_contact_force_kn: 1e-300,
            separations: 3,
            dof_steps_per_s: 1.234e7,
            notes: vec!["a \"quoted\", note".into(), "another".into()],
            ..Summary::default()
        };
        let back = summary_from_metadata(&summary_metadata(&s)).unwrap();
        assert_eq!(back, s);
        let plain = Summary::default();
        assert_eq!(
            summary_from_metadata(&summary_metadata(&plain)).unwrap(),
            plain
        );
    }
}
