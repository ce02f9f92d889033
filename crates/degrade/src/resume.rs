//! Reading an interrupted loop back: `DIR/scenario.toml` must be the
//! scenario given now, and `DIR/degradation.jsonl` holds its complete steps
//! (a last line cut by a kill is dropped, and cut from the file).

use std::fs;
use std::io::Read;
use std::path::Path;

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
    let recorded = fs::read_to_string(scenario).map_err(|e| {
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
    let size = fs::metadata(log)
        .map_err(|e| DegradeError::io(log, e))?
        .len();
    if size > super::run::MAX_RECORD_FILE_BYTES {
        return Err(DegradeError::Resume(format!(
            "{}: {size} bytes, more than the {} a loop's record is read back with",
            log.display(),
            super::run::MAX_RECORD_FILE_BYTES
        )));
    }
    let mut text = String::new();
    fs::File::open(log)
        .and_then(|f| {
            f.take(super::run::MAX_RECORD_FILE_BYTES)
                .read_to_string(&mut text)
        })
        .map_err(|e| DegradeError::Resume(format!("{}: {e}", log.display())))?;
    // a kill cuts at most the last line: what follows the last newline
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let mut steps = Vec::new();
    for (n, line) in text[..complete].lines().enumerate() {
        let step: LoopStep = serde_json::from_str(line).map_err(|e| {
            DegradeError::Resume(format!(
                "{} line {}: not a loop step ({e})",
                log.display(),
                n + 1
            ))
        })?;
        let lengths = [
            step.sleeper_x_m.len(),
            step.settlement_mm.len(),
            step.void_mm.len(),
            step.largest_cycle_kn.len(),
        ];
        if step.step != n
            || lengths.iter().any(|&l| l != sleepers)
            || step.cycles_kn.iter().any(|c| c.len() != sleepers)
            || !(step.axle_passes.is_finite() && step.axle_passes >= 0.0)
        {
            return Err(DegradeError::Resume(format!(
                "{} line {}: step {} with {} sleepers, expected step {n} of the line's {sleepers} sleepers",
                log.display(),
                n + 1,
                step.step,
                step.sleeper_x_m.len()
            )));
        }
        if steps
            .last()
            .is_some_and(|l: &LoopStep| l.axle_passes == 0.0)
        {
            return Err(DegradeError::Resume(format!(
                "{} line {}: a step after the loop's last",
                log.display(),
                n + 1
            )));
        }
        steps.push(step);
    }
    if complete < text.len() {
        let f = fs::OpenOptions::new()
            .write(true)
            .open(log)
            .map_err(|e| DegradeError::io(log, e))?;
        f.set_len(complete as u64)
            .map_err(|e| DegradeError::io(log, e))?;
    }
    Ok(steps)
}
