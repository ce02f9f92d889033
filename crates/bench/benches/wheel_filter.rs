//! Cost of the wheel's filter (`contact.filter = "wheel_curvature"`) on a
//! 10 km line, as a user gets it:
//!
//! - `build`: tabulating the contact points once along the line, for a line
//!   of 200 short dips (2 mm over 40 mm, one every 50 m: the table is kept
//!   only near them) and for a random FRA class 4 profile over the whole
//!   line (a table over all of it);
//! - `evaluate`: one evaluation at a wheel, as every step asks it, raw
//!   against filtered, over a dip and on the random profile.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use railvti::model::excitation::rail_profile::Profile;
use railvti::model::excitation::{FilteredRailProfile, RailProfile};
use railvti::scenario::{Irregularity, Spectrum};

const LINE_M: f64 = 10_000.0;
const R: f64 = 0.46;

fn dips() -> RailProfile {
    RailProfile::new(
        (0..200)
            .map(|k| Profile::VDip {
                x_m: 25.0 + 50.0 * k as f64,
                depth_m: 2e-3,
                half_length_m: 0.02,
            })
            .collect(),
    )
}

fn random() -> RailProfile {
    let mut p = RailProfile::from_scenario(&[Irregularity::Random {
        spectrum: Spectrum::FraClass4,
        seed: 7,
        min_wavelength_m: 1.0,
        max_wavelength_m: 100.0,
        harmonics: 400,
    }])
    .expect("a random profile");
    p.tabulate(0.0, LINE_M);
    p
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("wheel_filter");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    let (dips, random) = (Arc::new(dips()), Arc::new(random()));
    g.bench_function("build/10 km, 200 short dips", |b| {
        b.iter(|| FilteredRailProfile::new(Arc::clone(&dips), R, 0.0, LINE_M))
    });
    g.bench_function("build/10 km, random FRA class 4", |b| {
        b.iter(|| FilteredRailProfile::new(Arc::clone(&random), R, 0.0, LINE_M))
    });
    let filtered_dips = FilteredRailProfile::new(Arc::clone(&dips), R, 0.0, LINE_M);
    let filtered_random = FilteredRailProfile::new(Arc::clone(&random), R, 0.0, LINE_M);
    // 1000 evaluations 0.11 mm apart over a dip (a wheel's steps at 80 km/h, dt 5e-6)
    let xs: Vec<f64> = (0..1000).map(|k| 24.95 + 1.1e-4 * k as f64).collect();
    g.bench_function("evaluate x1000/raw, over a dip", |b| {
        b.iter(|| xs.iter().map(|&x| dips.at(black_box(x))).sum::<f64>())
    });
    g.bench_function("evaluate x1000/filtered, over a dip", |b| {
        b.iter(|| {
            xs.iter()
                .map(|&x| filtered_dips.at(black_box(x)))
                .sum::<f64>()
        })
    });
    g.bench_function("evaluate x1000/raw, random", |b| {
        b.iter(|| xs.iter().map(|&x| random.at(black_box(x))).sum::<f64>())
    });
    g.bench_function("evaluate x1000/filtered, random", |b| {
        b.iter(|| {
            xs.iter()
                .map(|&x| filtered_random.at(black_box(x)))
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
