//! A degradation loop's records (`DIR/degradation.jsonl`, one
//! [`LoopStep`] per line, line `n` holding step `n - 1`), read line by line
//! with bounds: the file at most [`MAX_RECORDS_BYTES`], a line at most
//! [`MAX_RECORD_LINE_BYTES`]. A kill cuts at most the last line: as the
//! loop's resume does, what follows the last newline is not a complete step
//! and is skipped, with a note; any other line that is not a record, or
//! does not fit the records before it, is refused naming its number. Each
//! record's per-vehicle cycles (`cycles_kn`, the bulk of a record) are
//! dropped once read: the analysis does not use them.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use railvti_degrade::LoopStep;

use crate::error::AnalyzeError;

/// The records' file in a loop's folder.
pub const RECORDS_FILE: &str = "degradation.jsonl";
/// The largest records file read (bytes): the bound the loop reads its own
/// records back with to resume.
pub const MAX_RECORDS_BYTES: u64 = 1 << 30;
/// The longest record line read (bytes).
pub const MAX_RECORD_LINE_BYTES: u64 = 256 << 20;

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
    let bad = |message: String| AnalyzeError::BadFile {
        path: path.clone(),
        message,
    };
    let file = File::open(&path).map_err(|e| {
        bad(format!(
            "{e}: {} is not a degradation loop's folder (`railvti degrade SCENARIO --out DIR` writes {RECORDS_FILE})",
            dir.display()
        ))
    })?;
    let size = file.metadata().map_err(|e| bad(e.to_string()))?.len();
    if size > MAX_RECORDS_BYTES {
        return Err(bad(format!(
            "{size} bytes: at most {MAX_RECORDS_BYTES} are read"
        )));
    }
    let (records, notes) = parse_records(&path, BufReader::new(file.take(MAX_RECORDS_BYTES)))?;
    Ok(DegradationLoop {
        dir: dir.to_path_buf(),
        records,
        notes,
    })
}

/// The records of `reader` (the text of `path`, named in errors), and notes.
pub fn parse_records(
    path: &Path,
    mut reader: impl BufRead,
) -> Result<(Vec<LoopStep>, Vec<String>), AnalyzeError> {
    let bad = |message: String| AnalyzeError::BadFile {
        path: path.to_path_buf(),
        message,
    };
    let mut records: Vec<LoopStep> = Vec::new();
    let mut notes = Vec::new();
    let mut line = Vec::new();
    for number in 1.. {
        line.clear();
        let got = (&mut reader)
            .take(MAX_RECORD_LINE_BYTES + 1)
            .read_until(b'\n', &mut line)
            .map_err(|e| bad(format!("line {number}: {e}")))?;
        if got == 0 {
            break;
        }
        if !line.ends_with(b"\n") {
            if got as u64 > MAX_RECORD_LINE_BYTES {
                return Err(bad(format!(
                    "line {number}: longer than {MAX_RECORD_LINE_BYTES} bytes"
                )));
            }
            // without its newline, the line was the file's last: cut by a kill
            notes.push(format!(
                "{}: line {number} is cut ({} bytes without a newline): skipped, the loop was stopped while writing it",
                path.display(),
                line.len()
            ));
            break;
        }
        let record = serde_json::from_slice::<LoopStep>(&line)
            .map_err(|e| bad(format!("line {number}: not a loop record ({e})")))?;
        check(&record, records.first(), records.last())
            .map_err(|m| bad(format!("line {number} (step {}): {m}", record.step)))?;
        records.push(LoopStep {
            cycles_kn: Vec::new(),
            ..record
        });
    }
    if records.is_empty() {
        return Err(bad("no complete loop record".into()));
    }
    Ok((records, notes))
}

/// Whether `r` fits the records before it (`first`, `previous`).
fn check(
    r: &LoopStep,
    first: Option<&LoopStep>,
    previous: Option<&LoopStep>,
) -> Result<(), String> {
    let n = r.sleeper_x_m.len();
    for (name, len) in [
        ("settlement_mm", r.settlement_mm.len()),
        ("void_mm", r.void_mm.len()),
        ("largest_cycle_kn", r.largest_cycle_kn.len()),
    ] {
        if len != n {
            return Err(format!(
                "{len} values of {name} for {n} sleepers (sleeper_x_m)"
            ));
        }
    }
    if n == 0 {
        return Err("no sleeper".into());
    }
    if r.max_contact_force_kn.is_empty() {
        return Err("no vehicle's max_contact_force_kn".into());
    }
    if !(r.mgt_before.is_finite() && r.mgt_before >= 0.0) {
        return Err(format!("mgt_before = {}: expected >= 0", r.mgt_before));
    }
    if !(r.axle_passes.is_finite() && r.axle_passes >= 0.0) {
        return Err(format!("axle_passes = {}: expected >= 0", r.axle_passes));
    }
    let expected = previous.map_or(0, |p| p.step + 1);
    if r.step != expected {
        return Err(format!(
            "expected step {expected}: the records are the steps from 0, one per line"
        ));
    }
    if let Some(f) = first {
        if n != f.sleeper_x_m.len() {
            return Err(format!(
                "{n} sleepers, step {} has {}: the records are of different tracks",
                f.step,
                f.sleeper_x_m.len()
            ));
        }
        if r.max_contact_force_kn.len() != f.max_contact_force_kn.len() {
            return Err(format!(
                "{} vehicles' max_contact_force_kn, step {} has {}: the records are of different traffic",
                r.max_contact_force_kn.len(),
                f.step,
                f.max_contact_force_kn.len()
            ));
        }
    }
    if let Some(p) = previous {
        if p.axle_passes == 0.0 {
            return Err(format!(
                "a record after step {}, the final track's (axle_passes = 0)",
                p.step
            ));
        }
        if r.mgt_before < p.mgt_before {
            return Err(format!(
                "mgt_before = {} after {} at step {}: the tonnage decreases",
                r.mgt_before, p.mgt_before, p.step
            ));
        }
    }
    Ok(())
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

    pub(crate) fn jsonl(records: &[LoopStep]) -> String {
        records
            .iter()
            .map(|r| serde_json::to_string(r).unwrap() + "\n")
            .collect()
    }

    fn parse(text: &str) -> Result<(Vec<LoopStep>, Vec<String>), AnalyzeError> {
        parse_records(Path::new("d/degradation.jsonl"), text.as_bytes())
    }

    #[test]
    fn records_are_read_in_order_without_their_cycles() {
        let rs = [record(0, 0.0, &[0.0, 0.0]), record(1, 0.5, &[0.2, 0.4])];
        let (got, notes) = parse(&jsonl(&rs)).unwrap();
        assert!(notes.is_empty());
        assert_eq!(got.len(), 2);
        assert_eq!(got[1].settlement_mm, [0.2, 0.4]);
        assert_eq!(got[1].void_mm, [None, Some(0.1)]);
        assert!(got[1].cycles_kn.is_empty());
    }

    #[test]
    fn unknown_fields_are_ignored() {
        let mut v = serde_json::to_value(record(0, 0.0, &[0.0])).unwrap();
        v["added_later"] = serde_json::json!({"x": 1});
        let (got, _) = parse(&format!("{v}\n")).unwrap();
        assert_eq!(got.len(), 1);
    }

    #[test]
    fn a_cut_last_line_is_skipped_with_a_note_a_corrupt_middle_line_refused() {
        let rs = [record(0, 0.0, &[0.0, 0.0]), record(1, 0.5, &[0.2, 0.4])];
        let text = jsonl(&rs);
        let cut = &text[..text.len() - 30];
        let (got, notes) = parse(cut).unwrap();
        assert_eq!(got.len(), 1);
        assert!(notes[0].contains("line 2 is cut"), "{notes:?}");
        // a last record without its newline is cut too (as the loop's resume has it)
        let (got, notes) = parse(&text[..text.len() - 1]).unwrap();
        assert_eq!((got.len(), notes.len()), (1, 1));
        // the cut line followed by more: corrupt in the middle
        let resumed = format!("{cut}\n{}", jsonl(&rs[1..]));
        let e = parse(&resumed).unwrap_err().to_string();
        assert!(
            e.starts_with("d/degradation.jsonl: line 2: not a loop record"),
            "{e}"
        );
        // a corrupt last line with its newline is no cut
        let e = parse(&format!("{}{{\"step\": 1}}\n", jsonl(&rs[..1])))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2: not a loop record"), "{e}");
        let e = parse("").unwrap_err().to_string();
        assert!(e.contains("no complete loop record"), "{e}");
        let e = parse(&text[..20]).unwrap_err().to_string();
        assert!(e.contains("no complete loop record"), "{e}");
    }

    #[test]
    fn records_of_different_tracks_or_out_of_order_are_refused() {
        let e = parse(&jsonl(&[
            record(0, 0.0, &[0.0, 0.0]),
            record(1, 0.5, &[0.2]),
        ]))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("line 2 (step 1): 1 sleepers, step 0 has 2"),
            "{e}"
        );
        let mut r = record(0, 0.0, &[0.0, 0.0]);
        r.void_mm.pop();
        let e = parse(&jsonl(&[r])).unwrap_err().to_string();
        assert!(e.contains("1 values of void_mm for 2 sleepers"), "{e}");
        let e = parse(&jsonl(&[record(1, 0.5, &[0.0])]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 1 (step 1): expected step 0"), "{e}");
        let e = parse(&jsonl(&[record(0, 0.5, &[0.0]), record(2, 0.6, &[0.0])]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2 (step 2): expected step 1"), "{e}");
        let mut last = record(0, 0.0, &[0.0]);
        last.axle_passes = 0.0;
        let e = parse(&jsonl(&[last, record(1, 0.5, &[0.0])]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("a record after step 0, the final track's"),
            "{e}"
        );
        let e = parse(&jsonl(&[record(0, 0.5, &[0.0]), record(1, 0.4, &[0.0])]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("the tonnage decreases"), "{e}");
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
