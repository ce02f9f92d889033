//! The loop's record, `DIR/degradation.jsonl`: one [`LoopStep`] per line,
//! line `n` holding step `n - 1`, read line by line with bounds (the file at
//! most [`MAX_RECORDS_BYTES`], a line at most [`MAX_RECORD_LINE_BYTES`]).
//! A kill cuts at most the last line: what follows the last newline is not
//! a complete step and is left out (the loop's resume cuts it from the
//! file, the analysis notes it); any other line that is not a record, or
//! does not fit the records before it, is refused naming its number. The
//! one reader of the format: the resume and `railvti analyze degradation`.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use crate::run::LoopStep;

/// The record's file in a loop's folder.
pub const RECORDS_FILE: &str = "degradation.jsonl";
/// The largest record file read (bytes): far above a loop of 500 steps over
/// a few thousand points, and a bound on what a damaged file makes the
/// reader allocate.
pub const MAX_RECORDS_BYTES: u64 = 1 << 30;
/// The longest record line read (bytes).
pub const MAX_RECORD_LINE_BYTES: u64 = 256 << 20;

/// A record file that cannot be read as a loop's: the file and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct RecordsError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong, with the line's number.
    pub message: String,
}

/// The complete records of a file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Records {
    /// The records, in step order.
    pub steps: Vec<LoopStep>,
    /// Bytes of the complete lines (where a cut last line starts).
    pub complete_bytes: u64,
    /// A cut last line, said in a sentence (None: the file ends in a newline).
    pub cut: Option<String>,
}

/// Reads the records of `path`; `keep_cycles` false drops each record's
/// `cycles_kn` (the bulk of a record) once read.
pub fn read_records(path: &Path, keep_cycles: bool) -> Result<Records, RecordsError> {
    let bad = |message: String| RecordsError {
        path: path.to_path_buf(),
        message,
    };
    let file = File::open(path).map_err(|e| bad(e.to_string()))?;
    let size = file.metadata().map_err(|e| bad(e.to_string()))?.len();
    if size > MAX_RECORDS_BYTES {
        return Err(bad(format!(
            "{size} bytes: at most {MAX_RECORDS_BYTES} are read"
        )));
    }
    parse_records(
        path,
        BufReader::new(file.take(MAX_RECORDS_BYTES)),
        keep_cycles,
    )
}

/// The records of `reader` (the text of `path`, named in errors).
pub fn parse_records(
    path: &Path,
    mut reader: impl BufRead,
    keep_cycles: bool,
) -> Result<Records, RecordsError> {
    let bad = |message: String| RecordsError {
        path: path.to_path_buf(),
        message,
    };
    let mut out = Records::default();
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
            out.cut = Some(format!(
                "{}: line {number} is cut ({} bytes without a newline): skipped, the loop was stopped while writing it",
                path.display(),
                line.len()
            ));
            break;
        }
        let record = serde_json::from_slice::<LoopStep>(&line)
            .map_err(|e| bad(format!("line {number}: not a loop record ({e})")))?;
        check(&record, out.steps.first(), out.steps.last())
            .map_err(|m| bad(format!("line {number} (step {}): {m}", record.step)))?;
        out.complete_bytes += got as u64;
        out.steps.push(if keep_cycles {
            record
        } else {
            LoopStep {
                cycles_kn: Vec::new(),
                ..record
            }
        });
    }
    Ok(out)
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
mod tests {
    use super::*;

    /// A record of `step` at `mgt` with these settlements, two vehicles,
    /// odd sleepers hanging after step 0.
    fn record(step: usize, mgt: f64, settlement_mm: &[f64]) -> LoopStep {
        let each = |v: f64| vec![v; settlement_mm.len()];
        let void = |i: usize| (step > 0 && i % 2 == 1).then_some(0.1 * step as f64);
        LoopStep {
            step,
            axle_passes_before: mgt * 1e5,
            axle_passes: 1e4,
            mgt_before: mgt,
            sleeper_x_m: (0..settlement_mm.len()).map(|i| 0.6 * i as f64).collect(),
            settlement_mm: settlement_mm.to_vec(),
            void_mm: (0..settlement_mm.len()).map(void).collect(),
            largest_cycle_kn: each(50.0),
            max_contact_force_kn: vec![100.0, 90.0],
            cycles_kn: vec![vec![vec![40.0, 50.0]; settlement_mm.len()]; 2],
        }
    }

    fn jsonl(records: &[LoopStep]) -> String {
        records
            .iter()
            .map(|r| serde_json::to_string(r).unwrap() + "\n")
            .collect()
    }

    fn parse(text: &str) -> Result<(Vec<LoopStep>, Vec<String>), RecordsError> {
        let r = parse_records(Path::new("d/degradation.jsonl"), text.as_bytes(), false)?;
        if r.steps.is_empty() {
            return Err(RecordsError {
                path: "d/degradation.jsonl".into(),
                message: "no complete loop record".into(),
            });
        }
        Ok((r.steps, r.cut.into_iter().collect()))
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
    fn the_cycles_are_kept_when_asked_and_the_complete_lines_counted() {
        let rs = [record(0, 0.0, &[0.0, 0.0]), record(1, 0.5, &[0.2, 0.4])];
        let text = jsonl(&rs);
        let cut = &text[..text.len() - 30];
        let r = parse_records(Path::new("d.jsonl"), cut.as_bytes(), true).unwrap();
        assert_eq!(r.steps, rs[..1]);
        assert_eq!(r.complete_bytes as usize, text.find('\n').unwrap() + 1);
        assert!(r.cut.is_some());
    }
}
