//! Progress of a sweep on the command line: an indicatif bar (runs done/total,
//! failures, elapsed time, ETA) when stdout is a terminal; otherwise one plain
//! line per finished run, which reads well in a Slurm or CI log. `--quiet`
//! prints only failures and the final line.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use railvti::sweep::{ProgressSink, Row, RunState, SweepProgress};

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressMode {
    /// A progress bar on stdout.
    Bar,
    /// One line per finished run on stdout.
    Lines,
    /// Only failed runs and the final line.
    Quiet,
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

    /// The sweep's progress, shown this way.
    pub fn sink(self) -> ProgressSink {
        ProgressSink::new(SweepBar {
            mode: self,
            bar: None,
            failed: 0,
        })
    }
}

/// Shows the runs of one sweep finishing.
struct SweepBar {
    mode: ProgressMode,
    bar: Option<ProgressBar>,
    failed: usize,
}

impl SweepProgress for SweepBar {
    fn planned(&mut self, line: &str, to_run: usize) {
        if self.mode == ProgressMode::Bar {
            let bar =
                ProgressBar::with_draw_target(Some(to_run as u64), ProgressDrawTarget::stdout());
            let style = ProgressStyle::with_template(
                "{elapsed_precise} [{bar:32.cyan/blue}] {pos}/{len} runs  {msg}  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            bar.set_style(style);
            bar.set_message("0 failed");
            bar.enable_steady_tick(Duration::from_millis(250));
            bar.println(line);
            self.bar = Some(bar);
        } else {
            println!("{line}");
        }
    }

    fn finished(&mut self, row: &Row, done: usize, to_run: usize) {
        let failed = row.status == RunState::Failed;
        if failed {
            self.failed += 1;
        }
        let width = to_run.to_string().len();
        let line = format!(
            "[{done:>width$}/{to_run}] {:<11} {}  {} s{}",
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
        match (&self.bar, self.mode) {
            (Some(bar), _) => {
                if failed {
                    bar.println(&line);
                }
                bar.set_message(format!("{} failed", self.failed));
                bar.inc(1);
            }
            (None, ProgressMode::Quiet) if !failed => {}
            (None, _) => println!("{line}"),
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
