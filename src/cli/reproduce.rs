//! `railvti reproduce`: the paper's figures and tables in one command.

use std::path::PathBuf;

use super::sweep_progress::ProgressMode;
use railvti::reproduce::{ReproduceOptions, reproduce};

use super::Failure;

/// Arguments of `reproduce`.
#[derive(clap::Args, Debug)]
pub struct ReproduceArgs {
    /// Output folder (studies/, runs/, plots/, REPORT.md); existing complete runs are reused.
    #[arg(long, default_value = "reproduction")]
    out: PathBuf,
    /// Runs at a time (default: all cores).
    #[arg(allow_negative_numbers = true, long, short = 'j')]
    jobs: Option<usize>,
    /// Three support moduli instead of twelve (a quick check of the pipeline).
    #[arg(long)]
    quick: bool,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
}

/// Runs the reproduction and prints where the report is.
pub fn run(args: &ReproduceArgs) -> Result<u8, Failure> {
    let options = ReproduceOptions {
        out: args.out.clone(),
        jobs: args
            .jobs
            .unwrap_or_else(railvti::sweep::runner::default_jobs)
            .max(1),
        quick: args.quick,
        progress: ProgressMode::detect(args.quiet).sink(),
    };
    let r = reproduce(&options).map_err(|e| Failure {
        code: if e.is_bad_input() {
            super::EXIT_BAD_INPUT
        } else {
            super::EXIT_RUN_FAILED
        },
        message: e.to_string(),
    })?;
    println!(
        "{} runs in {:.1} s; report: {}; plots: {}",
        r.runs,
        r.wall_s,
        r.report.display(),
        options.out.join("plots").display()
    );
    Ok(0)
}
