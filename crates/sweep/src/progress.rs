//! Progress of a sweep: an indicatif bar (runs done/total, failures, elapsed
//! time, ETA) when stdout is a terminal; otherwise one plain line per finished
//! run, which reads well in a Slurm or CI log. `--quiet` prints only failures
//! and the final line.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::manifest::{Row, RunState};

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressMode {
    /// A progress bar on stdout.
    Bar,
    /// One line per finished run on stdout.
    Lines,
    /// Only failed runs and the final line.
    Quiet,
    /// Nothing (library use, tests).
    Silent,
}

impl ProgressMode {
    /// `Quiet` if asked, `Lines` if stdout is not a terminal, `Bar` otherwise.
    pub fn detect(quiet: bool) -> Self {
        if quiet {
            Self::Quiet
        } else if std::io::stdout().is_terminal() {
            Self::Bar
        } else {
            Self::Lines
        }
    }
}

/// Shows the runs of one sweep finishing.
pub struct Progress {
    mode: ProgressMode,
    bar: Option<ProgressBar>,
    total: usize,
    done: usize,
    failed: usize,
}

impl Progress {
    /// Progress of `total` runs to do (runs skipped as already done are not counted).
    pub fn new(mode: ProgressMode, total: usize) -> Self {
        let bar = (mode == ProgressMode::Bar).then(|| {
            let bar =
                ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stdout());
            let style = ProgressStyle::with_template(
                "{elapsed_precise} [{bar:32.cyan/blue}] {pos}/{len} runs  {msg}  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            bar.set_style(style);
            bar.set_message("0 failed");
            bar.enable_steady_tick(Duration::from_millis(250));
            bar
        });
        Self {
            mode,
            bar,
            total,
            done: 0,
            failed: 0,
        }
    }

    /// Prints a line above the bar (or plainly), unless silent.
    pub fn println(&self, line: &str) {
        match (&self.bar, self.mode) {
            (_, ProgressMode::Silent) => {}
            (Some(bar), _) => bar.println(line),
            (None, _) => println!("{line}"),
        }
    }

    /// One run has finished with `row`.
    pub fn finished(&mut self, row: &Row) {
        self.done += 1;
        let failed = row.status == RunState::Failed;
        if failed {
            self.failed += 1;
        }
        let width = self.total.to_string().len();
        let line = format!(
            "[{:>width$}/{}] {:<11} {}  {} s{}",
            self.done,
            self.total,
            row.status.label(),
            row.run,
            if row.wall_s.is_empty() {
                "-"
            } else {
                &row.wall_s
            },
            if row.error.is_empty() {
                String::new()
            } else {
                format!("  {}", row.error.replace('\n', " "))
            }
        );
        match self.mode {
            ProgressMode::Bar => {
                if let Some(bar) = &self.bar {
                    if failed {
                        bar.println(&line);
                    }
                    bar.set_message(format!("{} failed", self.failed));
                    bar.inc(1);
                }
            }
            ProgressMode::Lines => println!("{line}"),
            ProgressMode::Quiet if failed => println!("{line}"),
            ProgressMode::Quiet | ProgressMode::Silent => {}
        }
    }

    /// Ends the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
