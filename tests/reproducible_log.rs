//! `simulate --reproducible`: the same scenario and binary give the same log,
//! byte for byte, whatever the machine's speed; the start time is
//! `SOURCE_DATE_EPOCH`'s and the summary has no machine timings.

use std::path::Path;

use railvti::log::metadata::{RUN, SUMMARY};
use railvti::log::{LogStatus, read_info};

use crate::common::run::{command, s, temp_dir, text};

/// `simulate --reproducible` of 0.3 m of the baseline into `out`, flushing by
/// wall time every millisecond if that were not switched off.
fn simulate(out: &Path, epoch: Option<&str>) -> std::process::Output {
    let mut c = command();
    c.args([
        "simulate",
        "-q",
        "--reproducible",
        "-o",
        s(out),
        "--set",
        "vehicle.end_m=25.8",
        "--set",
        "output.flush_interval_s=0.001",
    ]);
    match epoch {
        Some(e) => c.env("SOURCE_DATE_EPOCH", e),
        None => c.env_remove("SOURCE_DATE_EPOCH"),
    };
    c.output().unwrap()
}

#[test]
fn two_reproducible_runs_write_the_same_bytes() {
    let dir = temp_dir("reproducible", "same");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    for p in [&a, &b] {
        let o = simulate(p, None);
        assert!(o.status.success(), "{}", text(&o));
    }
    let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(x.len() > 100_000, "{} bytes", x.len());
    assert!(
        x == y,
        "the two logs differ ({} and {} bytes)",
        x.len(),
        y.len()
    );
    let info = read_info(&a).unwrap();
    assert_eq!(info.status, LogStatus::Complete);
    let run = &info.metadata[RUN];
    assert_eq!(run["start_time_utc"], "1970-01-01T00:00:00Z");
    assert_eq!(run["reproducible"], "true");
    assert!(!run.contains_key("flush_interval_s"), "{run:?}");
    let summary = &info.metadata[SUMMARY];
    assert!(!summary.contains_key("wall_s") && !summary.contains_key("dof_steps_per_s"));
    let peaks = info.summary.unwrap();
    assert!(peaks.wall_s.is_nan() && peaks.max_contact_force_kn > 90.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_start_time_is_source_date_epoch_and_a_bad_one_is_refused() {
    let dir = temp_dir("reproducible", "epoch");
    let p = dir.join("run.mcap");
    let o = simulate(&p, Some("1700000000"));
    assert!(o.status.success(), "{}", text(&o));
    let info = read_info(&p).unwrap();
    assert_eq!(info.metadata[RUN]["start_time_utc"], "2023-11-14T22:13:20Z");
    let bad = dir.join("bad.mcap");
    let o = simulate(&bad, Some("yesterday"));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("SOURCE_DATE_EPOCH = `yesterday`"),
        "{}",
        text(&o)
    );
    assert!(!bad.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
