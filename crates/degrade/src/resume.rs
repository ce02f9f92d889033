//! Reading an interrupted loop back: `DIR/scenario.toml` must be the
//! scenario given now, and `DIR/degradation.jsonl` holds its complete steps
//! (a last line cut by a kill is dropped, and cut from the file).

use std::fs;
use std::path::Path;

use crate::records::read_records;
use crate::run::{DegradeError, LoopStep};

/// The complete steps recorded in `log` (none if there is no loop in the
/// folder yet), after checking that `scenario` is the loop's scenario.
pub(crate) fn read(
    scenario: &Path,
    scenario_toml: &str,
    log: &Path,
    sleepers: usize,
) -> Result<Vec<LoopStep>, DegradeError> {
    if !log.exists() {
        return Ok(Vec::new());
    }
    let recorded = railvti_core::read_text(scenario, railvti_core::MAX_TOML_FILE_BYTES).map_err(|e| {
        DegradeError::Resume(format!(
            "{} holds a loop without its scenario ({}: {e}): move the folder away or use another --out",
            log.display(),
            scenario.display()
        ))
    })?;
    if recorded != scenario_toml {
        return Err(DegradeError::Resume(format!(
            "{} is the loop of another scenario than the one given (its resolved parameters differ): move the folder away or use another --out",
            scenario.display()
        )));
    }
    let records = read_records(log, true).map_err(|e| DegradeError::Resume(e.to_string()))?;
    for (n, step) in records.steps.iter().enumerate() {
        if step.sleeper_x_m.len() != sleepers || step.cycles_kn.iter().any(|c| c.len() != sleepers)
        {
            return Err(DegradeError::Resume(format!(
                "{} line {}: step {} with {} points, expected the line's {sleepers}",
                log.display(),
                n + 1,
                step.step,
                step.sleeper_x_m.len()
            )));
        }
    }
    if records.cut.is_some() {
        let f = fs::OpenOptions::new()
            .write(true)
            .open(log)
            .map_err(|e| DegradeError::io(log, e))?;
        f.set_len(records.complete_bytes)
            .map_err(|e| DegradeError::io(log, e))?;
    }
    Ok(records.steps)
}
