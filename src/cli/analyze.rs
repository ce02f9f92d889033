//! `railvti analyze`: peaks and fits from MCAP logs, and `analyze export`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::Subcommand;

use railvti::analyze::{
    self, AnalyzeError, BatchOptions, FitModel, FitResult, FitSpec, Format, export_log, fit_groups,
    fits_table, join_runs_peaks, plot_fit, report, write_table,
};

use super::Failure;

/// Arguments of `analyze`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct AnalyzeArgs {
    #[command(subcommand)]
    command: Option<AnalyzeCommand>,
    #[command(flatten)]
    batch: BatchArgs,
}

#[derive(Subcommand, Debug)]
enum AnalyzeCommand {
    /// Write every channel of one log as a Parquet file (plus runs.parquet and metadata.json).
    Export {
        /// The log.
        file: PathBuf,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Arguments of a batch analysis.
#[derive(clap::Args, Debug)]
struct BatchArgs {
    /// Log files, and folders searched recursively for `*.mcap`.
    #[arg(required = true, value_name = "PATH")]
    paths: Vec<PathBuf>,
    /// Fit Y against X across runs, e.g. `max_rail_deflection_mm:track.support.modulus_mpa` (repeatable).
    #[arg(long = "fit", value_name = "Y:X")]
    fit: Vec<FitSpec>,
    /// Fit each group of runs sharing these columns separately (comma-separated).
    #[arg(long, value_name = "COLS", value_delimiter = ',')]
    by: Vec<String>,
    /// Form of the fits.
    #[arg(long, value_enum, default_value_t = FitModel::Power)]
    model: FitModel,
    /// Output format; csv, json and parquet need --out (default with --out: parquet).
    #[arg(long, value_enum)]
    format: Option<Format>,
    /// Folder for the runs, peaks and fits files.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Folder for plots of the fits (PNG and SVG).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Skip files that cannot be analyzed, report them at the end, analyze the rest.
    #[arg(long)]
    keep_going: bool,
    /// Files read in parallel (0: one per core).
    #[arg(long, short = 'j', default_value_t = 0)]
    jobs: usize,
    /// Compute the peaks from every log's channels, also for finished logs
    /// whose `railvti.peaks` record holds them.
    #[arg(long)]
    from_channels: bool,
}

/// `FILE: truncated (reason); recovered N messages up to the last complete chunk`.
fn damage_line(file: &std::path::Path, d: &analyze::Damage) -> String {
    let what = if d.truncated { "truncated" } else { "damaged" };
    format!(
        "{}: {what} ({}); recovered {} messages up to the last complete chunk",
        file.display(),
        d.reason,
        d.recovered_messages
    )
}

fn fail(e: AnalyzeError) -> Failure {
    if e.is_bad_input() {
        Failure::bad_input(e.to_string())
    } else {
        Failure::run_failed(e.to_string())
    }
}

/// Runs `analyze`; returns the exit code.
pub fn run(args: &AnalyzeArgs) -> Result<u8, Failure> {
    match &args.command {
        Some(AnalyzeCommand::Export { file, out }) => export(file, out),
        None => batch(&args.batch),
    }
}

fn export(file: &std::path::Path, out: &std::path::Path) -> Result<u8, Failure> {
    let done = export_log(file, out).map_err(fail)?;
    if let Some(d) = &done.damage {
        eprintln!("warning: {}", damage_line(file, d));
    }
    for (path, rows) in &done.files {
        println!("wrote {} ({rows} rows)", path.display());
    }
    for (topic, n) in &done.skipped {
        eprintln!("note: channel `{topic}` ({n} messages) is not JSON and was not exported");
    }
    Ok(0)
}

fn batch(a: &BatchArgs) -> Result<u8, Failure> {
    let format = match (a.format, &a.out) {
        (Some(Format::Table), Some(_)) => {
            return Err(Failure::bad_input(
                "--format table prints to stdout; drop --out or choose csv, json or parquet",
            ));
        }
        (Some(f), None) if f != Format::Table => {
            return Err(Failure::bad_input(format!(
                "--format {} needs --out DIR",
                f.extension()
            )));
        }
        (Some(f), _) => f,
        (None, Some(_)) => Format::Parquet,
        (None, None) => Format::Table,
    };
    let files = analyze::discover(&a.paths).map_err(fail)?;
    let mut required: Vec<String> = Vec::new();
    for s in &a.fit {
        for c in [&s.y, &s.x] {
            if analyze::peaks::channels_for(c).is_some() && !required.contains(c) {
                required.push(c.clone());
            }
        }
    }
    let options = BatchOptions {
        required_peaks: required,
        threads: a.jobs,
        from_channels: a.from_channels,
    };
    let b = analyze::analyze_files(&files, &options, a.keep_going).map_err(fail)?;

    for f in &b.files {
        if let Some(d) = &f.damage {
            eprintln!("warning: {}", damage_line(&f.path, d));
        }
    }
    let mut notes: BTreeMap<&str, usize> = BTreeMap::new();
    for f in &b.files {
        for n in &f.notes {
            *notes.entry(n.as_str()).or_default() += 1;
        }
    }
    for (n, count) in &notes {
        eprintln!("note: {count} of {} files: {n}", b.files.len());
    }
    let mb = b.bytes as f64 / 1e6;
    let recorded = b.files.iter().filter(|f| f.from_record).count();
    eprintln!(
        "analyzed {} files ({mb:.1} MB) in {:.3} s: {:.1} files/s, {:.1} MB/s; \
         peaks of {recorded} from their railvti.peaks record, of {} from their channels",
        b.files.len(),
        b.wall_s,
        b.files.len() as f64 / b.wall_s.max(1e-9),
        mb / b.wall_s.max(1e-9),
        b.files.len() - recorded
    );
    let report_failed = || {
        if !b.failed.is_empty() {
            eprintln!("skipped {} of {} files:", b.failed.len(), files.len());
            for (_, e) in &b.failed {
                eprintln!("  {e}");
            }
        }
    };
    if b.files.is_empty() {
        report_failed();
        return Err(Failure::bad_input("no file could be analyzed"));
    }

    let table = join_runs_peaks(&b.runs, &b.peaks).map_err(fail)?;
    let mut results: Vec<FitResult> = Vec::new();
    for s in &a.fit {
        results.push(fit_groups(&table, s, &a.by, a.model).map_err(fail)?);
    }
    let fits = fits_table(&results).map_err(fail)?;

    match format {
        Format::Table => {
            println!("runs ({}):", b.runs.height());
            print!("{}", report::runs(&report::short_files(&b.runs)));
            println!(
                "\npeaks (main columns; all {} with --format csv|json|parquet --out DIR):",
                b.peaks.width()
            );
            print!("{}", report::peaks(&report::short_files(&b.peaks)));
            if !results.is_empty() {
                println!("\nfits ({}):", a.model.formula());
                print!("{}", report::fits(&fits));
            }
        }
        f => {
            let out = a
                .out
                .as_ref()
                .ok_or_else(|| Failure::bad_input("--out DIR is required"))?;
            std::fs::create_dir_all(out).map_err(|e| {
                Failure::run_failed(format!("cannot create {}: {e}", out.display()))
            })?;
            let mut tables = vec![("runs", &b.runs), ("peaks", &b.peaks)];
            if !results.is_empty() {
                tables.push(("fits", &fits));
            }
            for (name, df) in tables {
                let path = out.join(format!("{name}.{}", f.extension()));
                write_table(df, &path, f).map_err(fail)?;
                println!(
                    "wrote {} ({} rows, {} columns)",
                    path.display(),
                    df.height(),
                    df.width()
                );
            }
        }
    }
    if let Some(dir) = &a.plot {
        for r in &results {
            let written = plot_fit(r, dir).map_err(fail)?;
            if written.is_empty() {
                eprintln!(
                    "note: nothing to plot for --fit {}: no group has a drawable point",
                    r.spec
                );
            }
            for p in written {
                println!("plotted {}", p.display());
            }
        }
    }
    report_failed();
    Ok(0)
}
