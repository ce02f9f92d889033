//! `railvti recover FILE.partial -o FILE.mcap`: rescue a killed run's log.

use std::path::PathBuf;

use railvti::log::{self, PARTIAL_SUFFIX};

use super::Failure;

/// Arguments of `recover`.
#[derive(clap::Args, Debug)]
pub struct RecoverArgs {
    /// The unfinished log (`run.mcap.partial`) of a killed run; it is left untouched.
    input: PathBuf,
    /// The recovered log to write; default: the input without `.partial`.
    #[arg(short, long, value_name = "FILE.mcap")]
    output: Option<PathBuf>,
    /// Replace an existing output.
    #[arg(long)]
    force: bool,
}

/// Recovers the log; returns the exit code.
pub fn run(args: &RecoverArgs) -> Result<u8, Failure> {
    log::check_recovery_input(&args.input)?;
    let output = match &args.output {
        Some(o) => o.clone(),
        None => {
            let s = args.input.to_string_lossy();
            match s.strip_suffix(PARTIAL_SUFFIX) {
                Some(stem) if !stem.is_empty() => PathBuf::from(stem),
                _ => {
                    return Err(Failure::bad_input(format!(
                        "{} does not end in {PARTIAL_SUFFIX}: give the output with -o FILE.mcap",
                        args.input.display()
                    )));
                }
            }
        }
    };
    let r = log::recover(&args.input, &output, args.force)?;
    let upto = r.last_log_time_ns.map_or_else(
        || "no messages".to_string(),
        |t| format!("up to t = {:.6} s", t as f64 * 1e-9),
    );
    println!(
        "recovered {} messages ({upto}) from {} into {}",
        r.messages,
        args.input.display(),
        r.output.display()
    );
    if let Some(why) = &r.stopped_at {
        println!("  reading stopped at the first incomplete record: {why}");
    }
    Ok(0)
}
