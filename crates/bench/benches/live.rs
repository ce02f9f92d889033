//! The cost of `--live` with no client connected: the paper baseline (790
//! DOFs, ~4300 steps) logged to a file, with and without the live view (the
//! Foxglove WebSocket server started before the run on a free loopback port,
//! and stopped after it, both inside the timing), and the same without a file
//! (the live view alone against a run with no logging at all). After the
//! criterion groups a table prints the medians of 41 runs of each case, the
//! cases interleaved, and the ratios (target: at most 1.05).
//!
//! `cargo bench -p railvti-bench --bench live`

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use railvti::live::{LiveServer, LiveTap};
use railvti::log::{Compression, DiscardSink, LogOptions, McapObserver, ScenarioSource};
use railvti::{EnvelopeObserver, Model, Scenario, SummaryObserver, simulate};

fn model() -> Model {
    Model::build(&Scenario::default()).expect("the paper baseline is valid")
}

fn out_path() -> PathBuf {
    std::env::temp_dir().join(format!("railvti-bench-live-{}.mcap", std::process::id()))
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Case {
    /// No log, no live view.
    Off,
    /// No log, but the envelopes along the line kept (the live view's share
    /// of per-step work that a run without a file does not do).
    Envelope,
    /// The live view alone (what `simulate --live` does without `-o`).
    LiveOnly,
    /// The log file (`simulate -o`).
    File,
    /// The log file and the live view (`simulate -o --live`).
    FileLive,
}

const CASES: [(&str, Case); 5] = [
    ("off", Case::Off),
    ("envelope", Case::Envelope),
    ("live", Case::LiveOnly),
    ("file", Case::File),
    ("file+live", Case::FileLive),
];

fn run(model: &Model, case: Case) {
    let source = ScenarioSource::default();
    let server = matches!(case, Case::LiveOnly | Case::FileLive).then(|| {
        LiveServer::start("127.0.0.1:0".parse().unwrap(), model, &source).expect("live server")
    });
    let tap = || Box::new(LiveTap::new(server.as_ref().unwrap()));
    match case {
        Case::Off => {
            let mut peaks = SummaryObserver::new();
            simulate(model, &mut [&mut peaks], None).expect("baseline run");
        }
        Case::Envelope => {
            let mut peaks = SummaryObserver::new();
            let mut envelope = EnvelopeObserver::new(model, model.scenario.support_step_m());
            simulate(model, &mut [&mut peaks, &mut envelope], None).expect("baseline run");
        }
        Case::LiveOnly => {
            let opts = LogOptions::with_compression(Compression::None);
            let mut log = McapObserver::with_tap(
                DiscardSink::default(),
                "<live>",
                model,
                &source,
                &opts,
                tap(),
                false,
            )
            .expect("log");
            simulate(model, &mut [&mut log], None).expect("live run");
        }
        Case::File | Case::FileLive => {
            let path = out_path();
            let sink =
                BufWriter::with_capacity(256 * 1024, File::create(&path).expect("temp file"));
            let opts = LogOptions::default();
            let mut log = if case == Case::FileLive {
                McapObserver::with_tap(sink, &path, model, &source, &opts, tap(), true)
            } else {
                McapObserver::new(sink, &path, model, &source, &opts)
            }
            .expect("log");
            simulate(model, &mut [&mut log], None).expect("logged run");
            drop(log.into_inner().expect("finished log").into_inner());
            let _ = std::fs::remove_file(&path);
        }
    }
    if let Some(s) = server {
        s.stop();
    }
}

fn bench_live(c: &mut Criterion) {
    let model = model();
    let mut group = c.benchmark_group("live");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for (label, case) in CASES {
        group.bench_function(label, |b| b.iter(|| run(&model, case)));
    }
    group.finish();
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort_unstable();
    v[v.len() / 2]
}

fn ratio_table() {
    let model = model();
    let repeats = 41;
    let mut times = vec![Vec::new(); CASES.len()];
    for _ in 0..repeats {
        for ((_, case), t) in CASES.iter().zip(times.iter_mut()) {
            let t0 = Instant::now();
            run(&model, *case);
            t.push(t0.elapsed());
        }
    }
    let m: Vec<f64> = times.into_iter().map(|t| median(t).as_secs_f64()).collect();
    println!(
        "\n--live with no client, paper baseline ({} DOFs x {} steps), medians of {repeats} interleaved runs:",
        model.dofs(),
        model.steps
    );
    println!("  {:<10} {:>8}", "case", "wall ms");
    for ((label, _), t) in CASES.iter().zip(&m) {
        println!("  {label:<10} {:>8.1}", t * 1e3);
    }
    println!(
        "  file+live / file = {:.3};  live / off = {:.3};  envelope / off = {:.3}",
        m[4] / m[3],
        m[2] / m[0],
        m[1] / m[0]
    );
    let source = ScenarioSource::default();
    let (mut start, mut stop) = (Vec::new(), Vec::new());
    for _ in 0..repeats {
        let t0 = Instant::now();
        let server = LiveServer::start("127.0.0.1:0".parse().unwrap(), &model, &source)
            .expect("live server");
        start.push(t0.elapsed());
        let t1 = Instant::now();
        server.stop();
        stop.push(t1.elapsed());
    }
    println!(
        "  server start {:.2} ms, stop {:.2} ms (medians of {repeats})",
        median(start).as_secs_f64() * 1e3,
        median(stop).as_secs_f64() * 1e3
    );
}

criterion_group!(benches, bench_live);

fn main() {
    benches();
    ratio_table();
    Criterion::default().configure_from_args().final_summary();
}
