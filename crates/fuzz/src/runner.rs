//! The fuzz loop: mutate a seed file, write it where the target (and, after
//! an abort, the parent process) finds it, call the target under
//! `catch_unwind`, save what panics to `tests/fuzz-regressions/<target>/`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::mutate::{Rng, mutate};
use super::targets::{Target, root};

/// How long and from which seed.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// How long to fuzz.
    pub limit: Limit,
    /// Seed of the run: execution `i` mutates with `Rng::new(seed, i)`.
    pub seed: u64,
}

/// How long a fuzz run goes on.
#[derive(Clone, Copy, Debug)]
pub enum Limit {
    /// This many inputs: the same inputs on every machine (what the tests use).
    Executions(u64),
    /// This much wall time: as many inputs as the machine tries (long runs).
    Time(Duration),
}

/// What a run did.
#[derive(Debug, Default)]
pub struct Report {
    /// Inputs tried.
    pub executions: u64,
    /// Inputs that made a reader panic, as saved.
    pub crashes: Vec<PathBuf>,
}

/// Where crashes of `target` are saved.
pub fn regression_dir(target: &Target) -> PathBuf {
    root().join("tests/fuzz-regressions").join(target.name)
}

/// The seed files of `target`. Panics if one is missing: a fuzz run without
/// its corpus would test nothing.
pub fn corpus(target: &Target) -> Vec<Vec<u8>> {
    target
        .corpus
        .iter()
        .map(|p| {
            std::fs::read(root().join(p))
                .unwrap_or_else(|e| panic!("{}: seed file {p} cannot be read: {e}", target.name))
        })
        .collect()
}

/// Runs `target` on one input (written to `input` first); `Err` if it panicked.
pub fn execute(target: &Target, bytes: &[u8], input: &Path, work: &Path) -> Result<(), String> {
    std::fs::write(input, bytes)
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", input.display()));
    catch_unwind(AssertUnwindSafe(|| (target.run)(input, bytes, work))).map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "panic".into())
    })
}

/// Fuzzes `target` for `budget` in `work` (its input file is `work/input`).
pub fn fuzz(target: &Target, budget: Budget, work: &Path) -> Report {
    let seeds = corpus(target);
    let input = work.join("input");
    let start = Instant::now();
    let mut report = Report::default();
    // the small seed (first) most of the time: more executions a second
    let more = |executions: u64| match budget.limit {
        Limit::Executions(n) => executions < n,
        Limit::Time(t) => start.elapsed() < t,
    };
    while more(report.executions) {
        let exec = report.executions;
        let mut rng = Rng::new(budget.seed, exec);
        let pick = if rng.below(4) == 0 {
            rng.below(seeds.len())
        } else {
            0
        };
        let bytes = mutate(&seeds[pick], &mut rng);
        report.executions += 1;
        if let Err(why) = execute(target, &bytes, &input, work) {
            let dir = regression_dir(target);
            std::fs::create_dir_all(&dir).ok();
            let saved = dir.join(format!("seed-{}-exec-{exec}", budget.seed));
            std::fs::write(&saved, &bytes).ok();
            eprintln!(
                "fuzz {}: seed {} execution {exec} panicked ({why}); saved {}",
                target.name,
                budget.seed,
                saved.display()
            );
            report.crashes.push(saved);
            if report.crashes.len() >= 5 {
                break;
            }
        }
    }
    report
}
