//! Cost of a calibration (`railvti calibrate`, issue 33) on the sample
//! `samples/calibration/`: 40 section moduli (50 m sections) fitted to 2 km
//! of relative deflection (7993 rows, the Table 1 car at 160 km/h, the
//! moving window) from a uniform 60 MPa start, exactly as
//!
//!   railvti calibrate samples/calibration/track.toml --measured samples/calibration/relative-deflection.csv --fit-field track.support.modulus_mpa=5..500 --section-m 50
//!
//! runs it (Jacobians by coloured finite differences, the runs on every
//! core). Issue 33 asks for at most 2 minutes on the 2-core machine.
//!
//!   cargo bench -p railvti-bench --bench calibrate

use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use railvti::calibrate::{CalibrationRequest, FieldRequest, Measurement, calibrate};

fn sample(file: &str) -> String {
    format!(
        "{}/../../samples/calibration/{file}",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn bench(c: &mut Criterion) {
    let path = sample("track.toml");
    let table: toml::Table = std::fs::read_to_string(&path)
        .expect("the sample")
        .parse()
        .expect("TOML");
    let mut request = CalibrationRequest::new(
        Measurement::read(&sample("relative-deflection.csv")).expect("the measurement"),
    );
    request.field =
        Some(FieldRequest::parse("track.support.modulus_mpa=5..500", 50.0).expect("the field"));
    let mut g = c.benchmark_group("calibrate");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .measurement_time(Duration::from_secs(600));
    g.bench_function("field_40_sections_2km", |b| {
        b.iter(|| {
            let result = calibrate(&table, &path, &request).expect("the fit runs");
            assert!(result.converged);
            assert_eq!(result.field().count(), 40);
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
