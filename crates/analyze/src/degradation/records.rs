//! A degradation loop's records, read by `railvti_degrade::read_records`
//! (the one reader of `DIR/degradation.jsonl`: bounded, a cut last line
//! skipped with a note, a bad line refused naming its number), without
//! their per-vehicle cycles (`cycles_kn`, the bulk of a record), which the
//! analysis does not use.

use std::path::{Path, PathBuf};

use railvti_degrade::LoopStep;
pub use railvti_degrade::{MAX_RECORD_LINE_BYTES, MAX_RECORDS_BYTES, RECORDS_FILE};

use crate::error::AnalyzeError;

/// A degradation loop as its records show it.
#[derive(Clone, Debug)]
pub struct DegradationLoop {
    /// The loop's folder.
    pub dir: PathBuf,
    /// The records in step order (`cycles_kn` emptied).
    pub records: Vec<LoopStep>,
    /// What was skipped, and why (for stderr).
    pub notes: Vec<String>,
}

impl DegradationLoop {
    /// The last record.
    pub fn last(&self) -> &LoopStep {
        self.records.last().expect("a loop has a record")
    }

    /// Million gross tonnes the loop applied: the last record's.
    pub fn last_mgt(&self) -> f64 {
        self.last().mgt_before
    }

    /// Whether the loop ended with the final track's record (no axle passes
    /// after it), rather than stopping short.
    pub fn finished(&self) -> bool {
        self.last().axle_passes == 0.0
    }

    /// Sleepers per record.
    pub fn sleepers(&self) -> usize {
        self.records[0].sleeper_x_m.len()
    }

    /// The folder of `step` (`DIR/steps/NNNN`).
    pub fn step_dir(&self, step: usize) -> PathBuf {
        self.dir.join("steps").join(format!("{step:04}"))
    }
}

/// Reads the loop in `dir`.
pub fn read_loop(dir: &Path) -> Result<DegradationLoop, AnalyzeError> {
    let path = dir.join(RECORDS_FILE);
    if !path.is_file() {
        return Err(AnalyzeError::BadFile {
            message: format!(
                "no such file: {} is not a degradation loop's folder (`railvti degrade SCENARIO --out DIR` writes {RECORDS_FILE})",
                dir.display()
            ),
            path,
        });
    }
    let r = railvti_degrade::read_records(&path, false).map_err(|e| AnalyzeError::BadFile {
        path: e.path,
        message: e.message,
    })?;
    if r.steps.is_empty() {
        return Err(AnalyzeError::BadFile {
            path,
            message: "no complete loop record".into(),
        });
    }
    Ok(DegradationLoop {
        dir: dir.to_path_buf(),
        records: r.steps,
        notes: r.cut.into_iter().collect(),
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A record of `step` at `mgt` with these settlements (a void on odd sleepers after step 0).
    pub(crate) fn record(step: usize, mgt: f64, settlement_mm: &[f64]) -> LoopStep {
        let n = settlement_mm.len();
        LoopStep {
            step,
            axle_passes_before: mgt * 1e5,
            axle_passes: 1e4,
            mgt_before: mgt,
            sleeper_x_m: (0..n).map(|i| 10.0 + 0.6 * i as f64).collect(),
            settlement_mm: settlement_mm.to_vec(),
            void_mm: (0..n)
                .map(|i| (step > 0 && i % 2 == 1).then_some(0.1 * step as f64))
                .collect(),
            largest_cycle_kn: vec![50.0 + step as f64; n],
            max_contact_force_kn: vec![100.0 + step as f64, 90.0],
            cycles_kn: vec![vec![vec![40.0, 50.0]; n]; 2],
        }
    }

    #[test]
    fn a_folder_without_records_is_named() {
        let dir = std::env::temp_dir().join(format!("railvti-no-loop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_loop(&dir).unwrap_err();
        assert!(e.is_bad_input());
        let e = e.to_string();
        assert!(
            e.starts_with(&format!("{}", dir.join(RECORDS_FILE).display())),
            "{e}"
        );
        assert!(e.contains("not a degradation loop's folder"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
