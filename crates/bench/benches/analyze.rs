//! `railvti analyze` throughput: a folder of 100 logs the size of a
//! paper-baseline run (4275 steps; every channel of issue 3), read, reduced to
//! peaks and fitted. Reports MB/s and files/s.
//!
//! `cargo bench -p railvti-bench --bench analyze`; with `RAILVTI_BENCH_RUNS=DIR` it analyzes
//! the `*.mcap` files of DIR instead (real logs of a sweep). Two ways: as
//! `railvti analyze` does (a finished log's peaks from its `railvti.peaks`
//! record; the synthetic logs have none, so they are read whole) and as
//! `railvti analyze --from-channels` does (every log read whole).

#[path = "../../../tests/common/analyze_fixture.rs"]
mod fixture;

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fixture::FixtureRun;
use railvti::analyze::{self, BatchOptions, FitModel, FitSpec};

fn logs() -> (Vec<PathBuf>, u64) {
    let dir = match std::env::var_os("RAILVTI_BENCH_RUNS") {
        Some(d) => PathBuf::from(d),
        None => {
            let dir = std::env::temp_dir().join("railvti-bench-analyze");
            let _ = std::fs::create_dir_all(&dir);
            for i in 0..100 {
                let path = dir.join(format!("run-{i:03}.mcap"));
                if !path.exists() {
                    let m = 10.0 * 1.03_f64.powi(i);
                    let run = FixtureRun {
                        modulus_mpa: m,
                        peak_w_mm: 10.0 * m.powf(-0.6),
                        ..FixtureRun::paper_baseline_size()
                    };
                    std::fs::write(&path, run.write()).expect("write a bench log");
                }
            }
            dir
        }
    };
    let files = analyze::discover(&[dir]).expect("bench logs");
    let bytes = files
        .iter()
        .map(|f| std::fs::metadata(f).map_or(0, |m| m.len()))
        .sum();
    (files, bytes)
}

fn bench(c: &mut Criterion) {
    let (files, bytes) = logs();
    let spec: FitSpec = "max_rail_deflection_mm:track.support.modulus_mpa"
        .parse()
        .expect("spec");
    let run = |files: &[PathBuf], from_channels: bool| {
        let options = BatchOptions {
            from_channels,
            ..Default::default()
        };
        let b = analyze::analyze_files(files, &options, false).expect("analyze");
        let t = analyze::join_runs_peaks(&b.runs, &b.peaks).expect("join");
        analyze::fit_groups(&t, &spec, &[], FitModel::Power).expect("fit")
    };
    let mut g = c.benchmark_group("analyze");
    g.sample_size(10);
    // MB/s from criterion; files/s = MB/s x files / MB (printed below).
    g.throughput(Throughput::Bytes(bytes));
    let n = files.len();
    g.bench_function(format!("{n} files"), |b| b.iter(|| run(&files, false)));
    g.bench_function(format!("{n} files, from their channels"), |b| {
        b.iter(|| run(&files, true))
    });
    g.finish();
}

fn report(_: &mut Criterion) {
    let (files, bytes) = logs();
    eprintln!(
        "analyze bench: {} files, {:.1} MB ({:.2} MB per file): files/s = (MB/s) / {:.2}",
        files.len(),
        bytes as f64 / 1e6,
        bytes as f64 / 1e6 / files.len() as f64,
        bytes as f64 / 1e6 / files.len() as f64
    );
}

criterion_group!(benches, bench, report);
criterion_main!(benches);
