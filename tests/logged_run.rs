//! The one logged run's policy (`crates/log/src/logged_run.rs`) through the
//! commands that write a run's log: a run that finishes leaves its log under
//! its name and no `.partial`; a run stopped by a write error after it wrote
//! (here a 1 MiB file size limit, `RLIMIT_FSIZE`, as in
//! `crash_disk_full.rs`) keeps its `.partial` and says so, naming it:
//! `simulate` on stderr (exit 1), a sweep in its manifest's row. (The
//! diverged run's finished log: `no_nonfinite_logged.rs`; Python's:
//! `python/tests`; the receptance log's: its unit tests.)

use std::fs;
use std::os::unix::process::CommandExt;
use std::process::Output;

use railvti::log::{LogStatus, read_info};
use railvti::sweep::{Manifest, RunState};

use crate::common::run;
use run::{s, temp_dir, text};

/// The file size limit: the baseline's log is about 3.8 MB.
const LIMIT_BYTES: u64 = 1 << 20;

/// `railvti ARGS...` with every file it writes limited to [`LIMIT_BYTES`].
fn limited(args: &[&str]) -> Output {
    let mut cmd = run::command();
    cmd.args(args);
    // SAFETY: only async-signal-safe calls (setrlimit, signal) between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: LIMIT_BYTES,
                rlim_max: LIMIT_BYTES,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            // A write past the limit then fails with EFBIG instead of killing the process.
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            Ok(())
        });
    }
    cmd.output().expect("the railvti binary runs")
}

/// The note of a kept `.partial`, as the one logged run words it.
fn kept_note(partial: &std::path::Path) -> String {
    format!("what was written is kept in {}", partial.display())
}

#[test]
fn simulate_renames_a_finished_log_and_keeps_and_names_a_stopped_ones_partial() {
    let dir = temp_dir("logged-run", "simulate");
    let path = dir.join("run.mcap");
    let partial = dir.join("run.mcap.partial");
    let o = run::railvti(&[
        "simulate",
        "-q",
        "-o",
        s(&path),
        "--set",
        "vehicle.end_m=26",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(path.exists() && !partial.exists());
    assert_eq!(read_info(&path).unwrap().status, LogStatus::Complete);

    let o = limited(&["simulate", "-q", "--force", "-o", s(&path)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = run::stderr(&o);
    assert!(err.contains(&kept_note(&partial)), "{err}");
    assert!(err.contains("`railvti recover"), "{err}");
    assert!(partial.exists(), "the .partial is kept");
    assert_eq!(
        read_info(&path).unwrap().status,
        LogStatus::Complete,
        "the earlier log is untouched"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sweep_run_stopped_after_writing_keeps_its_partial_and_its_row_names_it() {
    let dir = temp_dir("logged-run", "sweep");
    let study = dir.join("study.toml");
    fs::write(
        &study,
        "name = \"one\"\n[[axis]]\nkey = \"track.support.modulus_mpa\"\nvalues = [62.3]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let log = out.join("modulus_mpa=62.3.mcap");
    let partial = out.join("modulus_mpa=62.3.mcap.partial");
    let o = limited(&["sweep", "-q", s(&study), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let m = Manifest::read(&out.join("manifest.csv")).unwrap();
    assert_eq!(m.rows.len(), 1);
    let row = &m.rows[0];
    assert_eq!(row.status, RunState::Failed, "{row:?}");
    assert!(row.error.contains(&kept_note(&partial)), "{row:?}");
    assert!(partial.exists() && !log.exists());
    // resumed, the run is redone over its stale .partial
    let o = run::railvti(&["sweep", "-q", s(&study), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(log.exists() && !partial.exists());
    let m = Manifest::read(&out.join("manifest.csv")).unwrap();
    assert_eq!(m.rows[0].status, RunState::Ok, "{:?}", m.rows[0]);
    fs::remove_dir_all(&dir).unwrap();
}
