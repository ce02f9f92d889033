//! The runs table: one row per file, with a typed column per scenario key
//! (`track.support.modulus_mpa` as f64, `track.support.kind` as text,
//! booleans as booleans), so runs can be grouped and fitted by any key.
//!
//! Columns: `file`, `bytes`, `messages`, `complete` (false for a damaged
//! file), `status` (from `railvti.summary`, null if the run never wrote it),
//! then the scenario keys, then `run.<key>` and `summary.<key>` from the
//! other metadata records.

use super::error::AnalyzeError;
use super::load::RunLog;
use super::table::Cell;
use railvti_log::peaks::fields;

/// The column holding the file's path, the key that joins runs and peaks.
pub const FILE_COLUMN: &str = "file";

/// Reads a metadata value as the narrowest type: bool, number (f64), text.
pub fn typed(value: &str) -> Cell {
    let v = value.trim();
    match v {
        "true" => return Cell::Bool(true),
        "false" => return Cell::Bool(false),
        _ => {}
    }
    // Only plain decimal numbers: `nan`, `inf`, `1_000` or `0x10` stay text.
    let numeric = !v.is_empty()
        && v.chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E'));
    match v.parse::<f64>() {
        Ok(f) if numeric => Cell::Float(f),
        _ => Cell::Str(value.into()),
    }
}

/// The scenario of a log, as (key, value text) pairs, or the error naming the file.
pub fn scenario_of(
    log: &RunLog,
) -> Result<&std::collections::BTreeMap<String, String>, AnalyzeError> {
    log.metadata
        .get(fields::SCENARIO_RECORD)
        .ok_or_else(|| AnalyzeError::MissingScenario {
            path: log.path.clone(),
            record: fields::SCENARIO_RECORD.into(),
        })
}

/// The runs row of one log. Errors if it lacks `railvti.scenario`.
pub fn run_row(log: &RunLog) -> Result<Vec<(String, Cell)>, AnalyzeError> {
    let scenario = scenario_of(log)?;
    let mut row = vec![
        (
            FILE_COLUMN.to_string(),
            Cell::Str(log.path.display().to_string().into()),
        ),
        ("bytes".to_string(), Cell::Int(log.bytes as i64)),
        ("messages".to_string(), Cell::Int(log.messages as i64)),
        ("complete".to_string(), Cell::Bool(log.damage.is_none())),
    ];
    let status = log
        .metadata
        .get(fields::SUMMARY_RECORD)
        .and_then(|s| s.get(fields::SUMMARY_STATUS))
        .map_or(Cell::Null, |s| Cell::Str(s.as_str().into()));
    row.push(("status".to_string(), status));
    for (k, v) in scenario {
        row.push((k.clone(), typed(v)));
    }
    for (record, prefix) in [
        (fields::RUN_RECORD, "run"),
        (fields::SUMMARY_RECORD, "summary"),
    ] {
        if let Some(m) = log.metadata.get(record) {
            for (k, v) in m {
                row.push((format!("{prefix}.{k}"), typed(v)));
            }
        }
    }
    Ok(row)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_typed() {
        assert_eq!(typed("62.3"), Cell::Float(62.3));
        assert_eq!(typed("1"), Cell::Float(1.0));
        assert_eq!(typed("-4e-7"), Cell::Float(-4e-7));
        assert_eq!(typed("true"), Cell::Bool(true));
        assert_eq!(typed("continuous"), Cell::Str("continuous".into()));
        assert_eq!(typed("nan"), Cell::Str("nan".into()));
        assert_eq!(typed(""), Cell::Str("".into()));
    }
}
