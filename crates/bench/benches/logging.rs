//! Logging overhead: the paper baseline (790 DOFs, ~4300 steps, 4 wheels)
//! with every channel at its default rate (vehicle, contact, probes and solver
//! at every step) written to an MCAP file, against the same run with logging
//! off (only the summary). Each run is timed whole (statics, time loop, closing
//! the file; no fsync). After the criterion groups, a table prints the ratio to
//! the run without logging in wall time, in CPU time of the whole process
//! (simulation thread + log writer thread) and in CPU time of the simulation
//! thread alone, best of 15 runs each, the cases interleaved.
//!
//! `cargo bench -p railvti-bench --bench logging`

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
    let level = |compression_level| LogOptions {
        compression_level,
        ..LogOptions::default()
    };
    vec![
        ("off", None),
        ("zstd", Some(LogOptions::default())),
        (
            "inline",
            Some(LogOptions {
                writer_thread: false,
                ..LogOptions::default()
            }),
        ),
        ("zstd-3", Some(level(3))),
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

/// CPU time (user + system) so far of the whole process (`libc::RUSAGE_SELF`)
/// or of the calling thread only (`libc::RUSAGE_THREAD`).
fn cpu_time(who: libc::c_int) -> Duration {
    // SAFETY: getrusage only writes into the struct we pass.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(who, &mut u) };
    let tv = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
    tv(u.ru_utime) + tv(u.ru_stime)
}

fn ratio_table() {
    let model = model();
    let repeats = 15;
    let cases = cases();
    // best of `repeats`, the cases interleaved so that a burst of load elsewhere
    // on the machine does not fall on one case only
    let mut best = vec![(Duration::MAX, Duration::MAX, Duration::MAX, 0u64); cases.len()];
    for _ in 0..repeats {
        for ((_, options), b) in cases.iter().zip(best.iter_mut()) {
            let (t0, c0) = (Instant::now(), cpu_time(libc::RUSAGE_SELF));
            let m0 = cpu_time(libc::RUSAGE_THREAD);
            let bytes = run(&model, options.clone());
            b.0 = b.0.min(t0.elapsed());
            b.1 = b.1.min(cpu_time(libc::RUSAGE_SELF) - c0);
            b.2 = b.2.min(cpu_time(libc::RUSAGE_THREAD) - m0);
            b.3 = bytes;
        }
    }
    let (w0, c0) = (best[0].0.as_secs_f64(), best[0].1.as_secs_f64());
    println!(
        "\nlogging overhead, paper baseline ({} DOFs x {} steps), best of {repeats}:",
        model.dofs(),
        model.steps
    );
    println!(
        "  {:<6} {:>8} {:>6} {:>8} {:>6} {:>10} {:>6} {:>8}",
        "log", "wall ms", "ratio", "CPU ms", "ratio", "sim-thr ms", "ratio", "file MB"
    );
    for ((label, _), (wall, cpu, sim, bytes)) in cases.iter().zip(best) {
        println!(
            "  {:<6} {:>8.1} {:>6.2} {:>8.1} {:>6.2} {:>10.1} {:>6.2} {:>8.2}",
            label,
            wall.as_secs_f64() * 1e3,
            wall.as_secs_f64() / w0,
            cpu.as_secs_f64() * 1e3,
            cpu.as_secs_f64() / c0,
            sim.as_secs_f64() * 1e3,
            sim.as_secs_f64() / c0,
            bytes as f64 / 1e6
        );
    }
    println!(
        "  wall: elapsed; CPU: whole process (simulation + log writer thread); sim-thr: CPU of the\n  \
         simulation thread alone, which is what the run takes with a core free for the writer"
    );
}

criterion_group!(benches, bench_logging);

fn main() {
    benches();
    ratio_table();
    Criterion::default().configure_from_args().final_summary();
}
