//! Many logs at once: each file is read, reduced to its runs row and peaks row
//! and dropped, in parallel across files (rayon), so memory is bounded by the
//! few files being read at a time (one per thread), never by their number.

use std::path::{Path, PathBuf};
use std::time::Instant;

use polars::prelude::DataFrame;
use rayon::prelude::*;

use super::error::AnalyzeError;
use super::load::{ChannelFilter, Damage, RunLog, read_log};
use super::peaks::{channels_for, peak_row, peaks, record};
use super::runs::run_row;
use super::table::{Cell, FinishFrame, TableBuilder};
use railvti_log::read::read_finished;

/// How to run a batch.
#[derive(Clone, Debug, Default)]
pub struct BatchOptions {
    /// Peak columns that must be computable in every file (from `--fit`):
    /// a file lacking their channel is an error.
    pub required_peaks: Vec<String>,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Compute every file's peaks from its channels, even where the log holds
    /// them (`railvti.peaks`).
    pub from_channels: bool,
}

/// What one file gave.
#[derive(Debug)]
pub struct FileResult {
    /// The file.
    pub path: PathBuf,
    /// Its size.
    pub bytes: u64,
    /// Its runs row.
    pub run: Vec<(String, Cell)>,
    /// Its peaks row.
    pub peaks: Vec<(String, Cell)>,
    /// Notes on peaks that could not be computed.
    pub notes: Vec<String>,
    /// Set if the file was damaged (and read up to its last complete chunk).
    pub damage: Option<Damage>,
    /// Whether the peaks came from the log's `railvti.peaks` record (not its channels).
    pub from_record: bool,
}

/// The outcome of a batch.
#[derive(Debug)]
pub struct Batch {
    /// One row per file read.
    pub runs: DataFrame,
    /// One row per file read.
    pub peaks: DataFrame,
    /// Files read, with their damage and notes.
    pub files: Vec<FileResult>,
    /// Files that could not be analyzed.
    pub failed: Vec<(PathBuf, AnalyzeError)>,
    /// Bytes of the files read.
    pub bytes: u64,
    /// Wall time of reading and reducing, s.
    pub wall_s: f64,
}

/// The channels and fields the peaks read (the others, e.g. `/foxglove/scene`,
/// are skipped undecoded).
pub fn peak_topics() -> ChannelFilter {
    ChannelFilter::Peaks
}

/// Reads one file and reduces it to its rows: from the summary section and
/// `railvti.peaks` record of a finished log that has one (unless
/// [`BatchOptions::from_channels`]), else from its channels.
pub fn analyze_file(path: &Path, options: &BatchOptions) -> Result<FileResult, AnalyzeError> {
    if !options.from_channels
        && let Some(done) = from_record(path)
    {
        return Ok(done);
    }
    let log = read_log(path, &peak_topics())?;
    let run = run_row(&log)?;
    for peak in &options.required_peaks {
        if let Some(needs) = channels_for(peak)
            && !needs.iter().any(|t| log.table(t).is_some())
        {
            return Err(AnalyzeError::MissingChannel {
                path: log.path.clone(),
                peak: peak.clone(),
                channel: needs.join("` or `"),
                present: log.topics(),
            });
        }
    }
    let p = peaks(&log)?;
    Ok(FileResult {
        path: log.path.clone(),
        bytes: log.bytes,
        run,
        peaks: p.cells,
        notes: p.notes,
        damage: log.damage,
        from_record: false,
    })
}

/// The rows of a finished log from its summary section and its
/// `railvti.peaks` record, or `None` if it has no such record of this
/// version, or it does not parse (the channels then decide, and report what
/// is wrong). A log with a record has messages on every peak channel, so the
/// peaks a `--fit` asks for are as computable as from its channels.
fn from_record(path: &Path) -> Option<FileResult> {
    let finished = read_finished(path)?;
    let channels = record::from_metadata(finished.metadata.get(record::PEAKS_RECORD)?).ok()??;
    let log = RunLog {
        path: path.to_path_buf(),
        bytes: finished.bytes,
        metadata: finished.metadata,
        channels: Default::default(),
        skipped: Default::default(),
        messages: usize::try_from(finished.messages).ok()?,
        damage: None,
    };
    let run = run_row(&log).ok()?;
    let p = peak_row(&log, channels);
    Some(FileResult {
        path: log.path,
        bytes: log.bytes,
        run,
        peaks: p.cells,
        notes: p.notes,
        damage: None,
        from_record: true,
    })
}

/// Analyzes `files`. With `keep_going`, a file that fails is recorded in
/// [`Batch::failed`]; without, the first failure (in file order) is returned.
pub fn analyze_files(
    files: &[PathBuf],
    options: &BatchOptions,
    keep_going: bool,
) -> Result<Batch, AnalyzeError> {
    let started = Instant::now();
    let work = || -> Vec<Result<FileResult, AnalyzeError>> {
        files.par_iter().map(|p| analyze_file(p, options)).collect()
    };
    let results = if options.threads > 0 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.threads)
            .build()
            .map_err(|e| AnalyzeError::Usage {
                option: "--jobs".into(),
                message: e.to_string(),
            })?;
        pool.install(work)
    } else {
        work()
    };
    let mut ok = Vec::new();
    let mut failed = Vec::new();
    for (path, r) in files.iter().zip(results) {
        match r {
            Ok(f) => ok.push(f),
            Err(e) if keep_going && e.is_per_file() => failed.push((path.clone(), e)),
            Err(e) => return Err(e),
        }
    }
    let mut runs = TableBuilder::new();
    let mut peaks = TableBuilder::new();
    for f in &ok {
        runs.push_row(f.run.iter().map(|(n, c)| (n.as_str(), c.clone())));
        peaks.push_row(f.peaks.iter().map(|(n, c)| (n.as_str(), c.clone())));
    }
    let bytes = ok.iter().map(|f| f.bytes).sum();
    Ok(Batch {
        runs: runs.finish_frame("runs")?,
        peaks: peaks.finish_frame("peaks")?,
        files: ok,
        failed,
        bytes,
        wall_s: started.elapsed().as_secs_f64(),
    })
}
