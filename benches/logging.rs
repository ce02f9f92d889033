//! Logging overhead: the paper baseline (790 DOFs, ~4300 steps, 4 wheels)
//! with every channel at its default rate (vehicle, contact, probes and solver
//! at every step) written to an MCAP file, against the same run with logging
//! off (only the summary). Each run is timed whole (statics, time loop, closing
//! the file; no fsync). After the criterion groups, a table prints the ratio to
//! the run without logging in wall time and in CPU time of the whole process
//! (simulation thread + log writer thread), best of a few runs each.
//!
//! `cargo bench --bench logging`

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use railvti::log::{Compression, LogOptions, McapObserver, ScenarioSource};
use railvti::{Model, Scenario, SummaryObserver, simulate};

fn model() -> Model {
    Model::build(&Scenario::default()).expect("the paper baseline is valid")
}

fn out_path(label: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "railvti-bench-logging-{}-{label}.mcap",
        std::process::id()
    ))
}

/// One run; returns the log size in bytes (0 without logging).
fn run(model: &Model, options: Option<LogOptions>) -> u64 {
    match options {
        None => {
            let mut peaks = SummaryObserver::new();
            simulate(model, &mut [&mut peaks], None).expect("baseline run");
            0
        }
        Some(opts) => {
            let path = out_path(opts.compression.label());
            let sink =
                BufWriter::with_capacity(256 * 1024, File::create(&path).expect("temp file"));
            let mut log = McapObserver::new(sink, &path, model, &ScenarioSource::default(), &opts)
                .expect("log");
            simulate(model, &mut [&mut log], None).expect("logged run");
            let sink = log.into_inner().expect("finished log");
            drop(sink.into_inner().expect("flushed"));
            let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            let _ = std::fs::remove_file(&path);
            bytes
        }
    }
}

/// The cases: label and log options (None: logging off).
fn cases() -> Vec<(&'static str, Option<LogOptions>)> {
    let zstd3 = LogOptions {
        compression_level: 3,
        ..LogOptions::default()
    };
    vec![
        ("off", None),
        ("zstd", Some(LogOptions::default())),
        ("zstd-3", Some(zstd3)),
        ("lz4", Some(LogOptions::with_compression(Compression::Lz4))),
        (
            "none",
            Some(LogOptions::with_compression(Compression::None)),
        ),
    ]
}

fn bench_logging(c: &mut Criterion) {
    let model = model();
    let mut group = c.benchmark_group("logging");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for (label, options) in cases() {
        group.bench_function(label, |b| b.iter(|| run(&model, options.clone())));
    }
    group.finish();
}

/// CPU time (user + system) of the whole process so far.
fn cpu_time() -> Duration {
    // SAFETY: getrusage only writes into the struct we pass.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let tv = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
    tv(u.ru_utime) + tv(u.ru_stime)
}

fn ratio_table() {
    let model = model();
    let repeats = 7;
    let mut rows = Vec::new();
    for (label, options) in cases() {
        let (mut wall, mut cpu, mut bytes) = (Duration::MAX, Duration::MAX, 0);
        for _ in 0..repeats {
            let (t0, c0) = (Instant::now(), cpu_time());
            bytes = run(&model, options.clone());
            wall = wall.min(t0.elapsed());
            cpu = cpu.min(cpu_time() - c0);
        }
        rows.push((label, wall, cpu, bytes));
    }
    let (w0, c0) = (rows[0].1.as_secs_f64(), rows[0].2.as_secs_f64());
    println!(
        "\nlogging overhead, paper baseline ({} DOFs x {} steps), best of {repeats}:",
        model.dofs(),
        model.steps
    );
    println!(
        "  {:<6} {:>9} {:>7} {:>9} {:>7} {:>10}",
        "log", "wall ms", "ratio", "CPU ms", "ratio", "file MB"
    );
    for (label, wall, cpu, bytes) in rows {
        println!(
            "  {:<6} {:>9.1} {:>7.2} {:>9.1} {:>7.2} {:>10.2}",
            label,
            wall.as_secs_f64() * 1e3,
            wall.as_secs_f64() / w0,
            cpu.as_secs_f64() * 1e3,
            cpu.as_secs_f64() / c0,
            bytes as f64 / 1e6
        );
    }
}

criterion_group!(benches, bench_logging);

fn main() {
    benches();
    ratio_table();
    Criterion::default().configure_from_args().final_summary();
}
