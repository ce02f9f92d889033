//! The fuzz targets of `railvti_fuzz`, each for a fixed budget, and the
//! replay of every saved crash (`tests/fuzz-regressions/<target>/`).
//!
//! Each target runs in a child process (this test binary again, with
//! `RAILVTI_FUZZ_CHILD` set): an allocation failure aborts the process, which
//! no `catch_unwind` survives, and the parent then saves the input the child
//! was reading. Each target tries `RAILVTI_FUZZ_EXECUTIONS` inputs (default
//! 200), the same on every machine whatever its speed; `RAILVTI_FUZZ_SECONDS`
//! fuzzes for that wall time instead (long runs), and `RAILVTI_FUZZ_SEED`
//! (default 0x5EED) elsewhere; the seed is printed so that a failure
//! reproduces.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use railvti_fuzz::runner::{execute, regression_dir};
use railvti_fuzz::{Budget, Limit, TARGETS, fuzz, target};

const CHILD: &str = "RAILVTI_FUZZ_CHILD";

fn env_number(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Err(_) => default,
        Ok(v) => {
            let v = v.trim();
            let parsed = match v.strip_prefix("0x") {
                Some(hex) => u64::from_str_radix(hex, 16),
                None => v.parse(),
            };
            parsed.unwrap_or_else(|e| panic!("{name}={v}: not a number ({e})"))
        }
    }
}

fn work_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("railvti-fuzz-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// In the child: fuzz `name`. In the parent: run the child and judge it.
fn run_target(name: &str) {
    let t = target(name).expect("a known target");
    let seed = env_number("RAILVTI_FUZZ_SEED", 0x5EED);
    let limit = match std::env::var_os("RAILVTI_FUZZ_SECONDS") {
        Some(_) => Limit::Time(Duration::from_secs(env_number("RAILVTI_FUZZ_SECONDS", 0))),
        None => Limit::Executions(env_number("RAILVTI_FUZZ_EXECUTIONS", 200)),
    };
    if std::env::var(CHILD).as_deref() == Ok(name) {
        let work = PathBuf::from(std::env::var("RAILVTI_FUZZ_WORK").unwrap());
        let budget = Budget { limit, seed };
        // Reported, never asserted on: the rate is the machine's.
        let started = Instant::now();
        let report = fuzz(t, budget, &work);
        let wall_s = started.elapsed().as_secs_f64();
        println!(
            "FUZZ {name}: seed {seed}, {} executions in {wall_s:.1} s ({:.0}/s), {} crashes",
            report.executions,
            report.executions as f64 / wall_s.max(1e-9),
            report.crashes.len()
        );
        assert!(report.executions > 0, "{name}: no input was tried");
        assert!(
            report.crashes.is_empty(),
            "{name} (seed {seed}): crashes saved as {:?}",
            report.crashes
        );
        return;
    }
    let work = work_dir(name);
    let out = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            &format!("fuzz_{name}"),
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(CHILD, name)
        .env("RAILVTI_FUZZ_WORK", &work)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    for line in stdout
        .lines()
        .filter_map(|l| l.find("FUZZ ").map(|at| &l[at..]))
    {
        println!("{line}");
    }
    if out.status.code().is_none() {
        // killed by a signal (an abort): save what it was reading
        let dir = regression_dir(t);
        std::fs::create_dir_all(&dir).unwrap();
        let saved = dir.join(format!("seed-{seed}-abort-{}", std::process::id()));
        std::fs::copy(work.join("input"), &saved).unwrap();
        panic!(
            "{name} (seed {seed}) aborted ({}); input saved as {}\n{stderr}",
            out.status,
            saved.display()
        );
    }
    assert!(
        out.status.success() && stdout.contains(&format!("FUZZ {name}:")),
        "{name} (seed {seed}) failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
    std::fs::remove_dir_all(&work).ok();
}

#[test]
fn fuzz_analyze_records() {
    run_target("analyze_records");
}

#[test]
fn fuzz_analyze_channels() {
    run_target("analyze_channels");
}

#[test]
fn fuzz_recover() {
    run_target("recover");
}

#[test]
fn fuzz_scenario() {
    run_target("scenario");
}

#[test]
fn fuzz_study() {
    run_target("study");
}

#[test]
fn fuzz_line_data() {
    run_target("line_data");
}

/// Every saved crash, read again by its target: none may panic. The crashes
/// found before the readers were bounded are among them, so this cannot pass
/// on an empty folder.
#[test]
fn fuzz_regressions_replay() {
    let work = work_dir("replay");
    let mut replayed = 0;
    for t in TARGETS {
        let Ok(dir) = std::fs::read_dir(regression_dir(t)) else {
            continue;
        };
        for entry in dir {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            if let Err(why) = execute(t, &bytes, &work.join("input"), &work) {
                panic!("{}: {} panics again: {why}", t.name, path.display());
            }
            replayed += 1;
        }
    }
    std::fs::remove_dir_all(&work).ok();
    assert!(replayed >= 3, "only {replayed} regression files found");
}
