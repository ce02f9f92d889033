//! `railvti reproduce`: the paper's three experiments end to end. Runs the
//! studies of `samples/paper/` with [`railvti_sweep`], analyzes their logs with
//! [`railvti_analyze`], draws the figures and writes `REPORT.md` with the
//! published coefficients beside the computed ones.
//!
//! The quick reproduction (three moduli instead of twelve, a few minutes on
//! two cores), into `reproduction/`:
//!
//! ```no_run
//! use railvti_reproduce::{ReproduceOptions, reproduce};
//! let r = reproduce(&ReproduceOptions {
//!     out: "reproduction".into(),
//!     jobs: 2,
//!     quick: true,
//!     progress: Default::default(),
//! })
//! .unwrap();
//! println!("{} runs; the report: {}", r.runs, r.report.display());
//! ```

pub mod fig5;
pub mod plot;
pub mod published;
pub mod report;
pub mod studies;

use std::path::{Path, PathBuf};
use std::time::Instant;

use railvti_analyze::AnalyzeError;
use railvti_analyze::batch::{BatchOptions, analyze_files};
use railvti_analyze::files::discover;
use railvti_analyze::fit::{FitModel, FitResult, FitSpec, fit_groups, join_runs_peaks};
use railvti_analyze::plot::plot_fit;
use railvti_log::LogError;
use railvti_sweep::plan::resolve;
use railvti_sweep::{Plan, ProgressSink, Study, SweepError, SweepOptions, run_sweep};

/// Why the reproduction stopped.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// A study could not be read or run.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// The logs could not be analyzed.
    #[error(transparent)]
    Analyze(#[from] AnalyzeError),
    /// A log could not be read.
    #[error(transparent)]
    Log(#[from] LogError),
    /// Runs of a study failed.
    #[error("study `{study}`: {failed} of {total} runs failed (see {manifest})")]
    RunsFailed {
        /// Study name.
        study: String,
        /// Failed runs.
        failed: usize,
        /// All runs.
        total: usize,
        /// Its manifest.
        manifest: String,
    },
    /// Something expected in the logs is not there.
    #[error("{0}")]
    Missing(String),
    /// A plot could not be drawn.
    #[error("cannot draw {0}")]
    Plot(String),
    /// The report could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

impl ReproduceError {
    /// Whether the input is at fault (a bad study or analysis request), not
    /// a run, a plot or a file.
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::Sweep(e) => e.is_bad_input(),
            Self::Analyze(e) => e.is_bad_input(),
            _ => false,
        }
    }
}

/// How to reproduce.
#[derive(Clone, Debug)]
pub struct ReproduceOptions {
    /// Output folder: `studies/`, `runs/`, `plots/`, `REPORT.md`.
    pub out: PathBuf,
    /// Runs at a time.
    pub jobs: usize,
    /// Three moduli instead of twelve (the CI check).
    pub quick: bool,
    /// Where the sweeps report their progress.
    pub progress: ProgressSink,
}

/// What was computed.
pub struct Reproduction {
    /// Fig. 5 comparison.
    pub fig5: fig5::Fig5,
    /// Table 2 fits: RD against the modulus per (depth, axle load).
    pub table2: FitResult,
    /// Tables 3-4 fits: deflection against the modulus per temperature change.
    pub tables34: FitResult,
    /// Plots of the fits.
    pub fit_plots: Vec<PathBuf>,
    /// The resolved scenario of the first Fig. 7 run (for the choices table).
    pub scenario: railvti_core::Scenario,
    /// Runs in all studies.
    pub runs: usize,
    /// Wall time of the whole reproduction.
    pub wall_s: f64,
    /// The report.
    pub report: PathBuf,
}

fn run_study(
    study: &Study,
    dir: &Path,
    options: &ReproduceOptions,
) -> Result<usize, ReproduceError> {
    let mut sweep = SweepOptions::new(dir);
    sweep.jobs = options.jobs.max(1);
    sweep.progress = options.progress.clone();
    let r = run_sweep(study, &sweep)?;
    if r.failed > 0 || r.interrupted > 0 {
        return Err(ReproduceError::RunsFailed {
            study: study.name.clone(),
            failed: r.failed + r.interrupted,
            total: r.planned,
            manifest: r.manifest.display().to_string(),
        });
    }
    Ok(r.planned)
}

/// Analyzes every log in `dir` and fits `y` against the modulus per `by`.
fn fit_dir(dir: &Path, y: &str, by: &[&str], jobs: usize) -> Result<FitResult, ReproduceError> {
    let files = discover(&[dir.to_path_buf()])?;
    let batch = analyze_files(
        &files,
        &BatchOptions {
            required_peaks: vec![y.to_string()],
            threads: jobs,
            from_channels: false,
        },
        false,
    )?;
    let table = join_runs_peaks(&batch.runs, &batch.peaks)?;
    let spec = FitSpec {
        y: y.into(),
        x: "track.support.modulus_mpa".into(),
    };
    let by: Vec<String> = by.iter().map(|s| s.to_string()).collect();
    Ok(fit_groups(&table, &spec, &by, FitModel::Power)?)
}

/// Runs the three experiments into `options.out` and writes the report.
pub fn reproduce(options: &ReproduceOptions) -> Result<Reproduction, ReproduceError> {
    let started = Instant::now();
    let out = &options.out;
    let (studies_dir, runs_dir, plots_dir) =
        (out.join("studies"), out.join("runs"), out.join("plots"));
    for d in [&studies_dir, &runs_dir, &plots_dir] {
        std::fs::create_dir_all(d).map_err(|source| ReproduceError::Write {
            path: d.clone(),
            source,
        })?;
    }
    let mut runs = 0;
    let mut dirs = Vec::new();
    let mut fig5_files = Vec::new();
    let mut scenario = None;
    for spec in [studies::FIG5, studies::FIG7, studies::FIG8] {
        let study = studies::load(spec, &studies_dir, options.quick)?;
        let dir = runs_dir.join(spec.0);
        runs += run_study(&study, &dir, options)?;
        let plan = Plan::new(&study);
        if spec.0 == studies::FIG5.0 {
            fig5_files = plan.runs.iter().map(|r| dir.join(r.file_name())).collect();
        }
        if spec.0 == studies::FIG7.0 {
            scenario = plan.runs.first().and_then(|r| resolve(&study, r).ok());
        }
        dirs.push(dir);
    }
    let scenario = scenario
        .ok_or_else(|| ReproduceError::Missing("the Fig. 7 study plans no valid run".into()))?;
    let [continuous, discrete] = fig5_files.as_slice() else {
        return Err(ReproduceError::Missing(
            "the Fig. 5 study should plan two runs".into(),
        ));
    };
    let fig5 = fig5::Fig5::build(continuous, discrete, &plots_dir)?;
    let table2 = fit_dir(
        &dirs[1],
        "rd_mm_per_t",
        &["vehicle.car.target_axle_load_t", "irregularity.0.depth_mm"],
        options.jobs,
    )?;
    let tables34 = fit_dir(
        &dirs[2],
        "max_rail_deflection_mm",
        &["track.axial.temperature_change_c"],
        options.jobs,
    )?;
    let mut fit_plots = plot_fit(&table2, &plots_dir)?;
    fit_plots.extend(plot_fit(&tables34, &plots_dir)?);
    let mut r = Reproduction {
        fig5,
        table2,
        tables34,
        fit_plots,
        scenario,
        runs,
        wall_s: 0.0,
        report: out.join("REPORT.md"),
    };
    r.wall_s = started.elapsed().as_secs_f64();
    let text = report::render(&r, options);
    std::fs::write(&r.report, text).map_err(|source| ReproduceError::Write {
        path: r.report.clone(),
        source,
    })?;
    Ok(r)
}
