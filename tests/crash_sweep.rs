//! Crash safety of a sweep: `railvti sweep` killed with SIGKILL mid-way and
//! started again loses and duplicates no run: its final manifest lists the
//! same runs as an uninterrupted sweep's, each once, with the same results,
//! and every log is there, finished, with no `.partial` or half-written
//! manifest temporary left.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};

use railvti::sweep::manifest::parse_csv;

use crate::common::run;
use run::{railvti, s, temp_dir, text};

/// 5 x 3 = 15 runs of 5 m of travel (about 2 300 steps each).
const STUDY: &str = r#"
name = "crash"
[scenario.vehicle]
start_m = 25.5
end_m = 30.5

[[scenario.irregularity]]
kind = "v_dip"
x_m = 27.0
depth_mm = 0.0
length_m = 1.0

[[axis]]
key = "track.support.modulus_mpa"
values = [10, 30, 62.3, 100, 200]

[[axis]]
key = "irregularity.0.depth_mm"
values = [0, 1, 2]
"#;
const RUNS: usize = 15;

/// The manifest's rows by run name: every column but the wall time, and how
/// many rows carry that name.
fn manifest(dir: &Path) -> (BTreeMap<String, BTreeMap<String, String>>, usize) {
    let path = dir.join("manifest.csv");
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows = parse_csv(&text).unwrap();
    let (header, rows) = rows.split_first().expect("a header");
    let mut by_run = BTreeMap::new();
    for r in rows {
        assert_eq!(r.len(), header.len(), "{}: {r:?}", path.display());
        let row: BTreeMap<String, String> = header
            .iter()
            .cloned()
            .zip(r.iter().cloned())
            .filter(|(k, _)| k != "wall_s")
            .collect();
        by_run.insert(row["run"].clone(), row);
    }
    (by_run, rows.len())
}

/// Rows of the manifest with status `ok` (0 if there is no manifest yet).
fn ok_rows(dir: &Path) -> usize {
    fs::read_to_string(dir.join("manifest.csv"))
        .ok()
        .and_then(|t| parse_csv(&t).ok())
        .map_or(0, |rows| {
            let Some(col) = rows[0].iter().position(|c| c == "status") else {
                return 0;
            };
            rows[1..]
                .iter()
                .filter(|r| r.get(col).is_some_and(|v| v == "ok"))
                .count()
        })
}

fn sweep(study: &Path, out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_railvti"));
    c.args(["sweep", s(study), "--out", s(out), "-j", "2", "--quiet"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

#[test]
fn a_sweep_killed_mid_way_and_restarted_loses_and_duplicates_no_run() {
    let dir = temp_dir("crash", "sweep");
    let study = dir.join("study.toml");
    fs::write(&study, STUDY).unwrap();

    let whole = dir.join("whole");
    let o = railvti(&["sweep", s(&study), "--out", s(&whole), "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (expected, rows) = manifest(&whole);
    assert_eq!((expected.len(), rows), (RUNS, RUNS));
    assert!(expected.values().all(|r| r["status"] == "ok"));

    // Killed once some runs have finished and before all have.
    let killed = dir.join("killed");
    let mut child = sweep(&study, &killed).spawn().unwrap();
    let three_done = || (ok_rows(&killed) >= 3).then_some(());
    if let Err(status) = run::wait_for_event(&mut child, three_done) {
        panic!("the sweep ended ({status:?}) before 3 runs were in its manifest");
    }
    run::signal(&child, libc::SIGKILL);
    let status = child.wait().unwrap();
    assert_eq!(
        std::os::unix::process::ExitStatusExt::signal(&status),
        Some(libc::SIGKILL),
        "the sweep had already ended ({status:?})"
    );
    let done_at_kill = ok_rows(&killed);
    assert!(
        (3..RUNS).contains(&done_at_kill),
        "killed mid-way: {done_at_kill} of {RUNS} runs done"
    );
    let partials_at_kill = fs::read_dir(&killed)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".partial")
        })
        .count();
    eprintln!(
        "killed: {done_at_kill} of {RUNS} runs in the manifest, {partials_at_kill} .partial logs left"
    );

    // A kill while the manifest was being rewritten leaves its temporary
    // (`.manifest.csv.tmp-<pid>`, half written) beside it: as if so.
    let stale = killed.join(format!(".manifest.csv.tmp-{}", child.id()));
    fs::write(&stale, "index,run,fi").unwrap();

    // Started again: it finishes the rest.
    let o = sweep(&study, &killed)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (got, rows) = manifest(&killed);
    assert_eq!(rows, RUNS, "each run once");
    assert_eq!(
        got.keys().collect::<Vec<_>>(),
        expected.keys().collect::<Vec<_>>(),
        "the same runs"
    );
    for (run, want) in &expected {
        assert_eq!(&got[run], want, "run {run}: the same results");
    }
    // Every log finished, none left half-written.
    for (run, row) in &got {
        let log = killed.join(&row["file"]);
        let info = railvti::log::read_info(&log).unwrap_or_else(|e| panic!("{run}: {e}"));
        assert_eq!(info.status, railvti::log::LogStatus::Complete, "{run}");
    }
    for e in fs::read_dir(&killed).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            !name.ends_with(".partial") && !name.contains(".tmp-"),
            "left over: {name}"
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}
