//! What a sample of an uncertain track costs against the same deterministic
//! run (issue 31: within 10 %, field generation included): each iteration
//! builds the model (drawing the random fields) and runs it, without
//! observers.
//!
//! - `discrete_1km`: the car at 160 km/h over 300 m of a 1 km discrete line
//!   on a moving window (0.1 m elements, dt 1e-4 s), deterministic and with
//!   log-normal fields of the pad (cov 0.25, 3 m) and ballast stiffness
//!   (cov 0.3, 5 m): the window refactors at every shift.
//! - `continuous_10km`: the car over 900 m of a 10 km line at the long-line
//!   sample's settings (0.5 m elements, dt 1e-4 s), deterministic and with a
//!   log-normal modulus field (cov 0.3, 5 m) over all 10 km (20,000 elements).

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use railvti::random::Correlation;
use railvti::scenario::{FieldMarginal, FieldProperty, RandomField, SupportKind, Window};
use railvti::{Model, Scenario, simulate};

fn field(property: FieldProperty, cov: f64, theta_m: f64, seed: u64) -> RandomField {
    RandomField {
        property,
        distribution: FieldMarginal::Lognormal,
        cov,
        correlation_length_m: theta_m,
        correlation: Correlation::Exponential,
        floor: None,
        seed,
    }
}

fn line(length_m: f64, start_m: f64, end_m: f64) -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = length_m;
    s.track.element_length_m = 0.5;
    s.solver.dt_s = 1e-4;
    s.solver.window = Window::Auto;
    s.probes.clear();
    s.vehicle.start_m = start_m;
    s.vehicle.end_m = end_m;
    s
}

fn discrete_1km(fields: bool) -> Scenario {
    let mut s = line(1000.0, 75.0, 375.0);
    s.track.element_length_m = 0.1;
    s.track.support.kind = SupportKind::Discrete;
    if fields {
        s.track.support.random_fields = vec![
            field(FieldProperty::PadStiffness, 0.25, 3.0, 1),
            field(FieldProperty::BallastStiffness, 0.3, 5.0, 2),
        ];
    }
    s
}

fn continuous_10km(fields: bool) -> Scenario {
    let mut s = line(10_000.0, 4575.0, 5475.0);
    if fields {
        s.track.support.random_fields = vec![field(FieldProperty::Modulus, 0.3, 5.0, 3)];
    }
    s
}

/// Build and run once: the wall time of both.
fn build_and_run(s: &Scenario) -> Duration {
    let t = Instant::now();
    let model = Model::build(s).expect("benchmark scenario is valid");
    simulate(&model, &mut [], None).expect("benchmark run");
    t.elapsed()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("uncertain");
    g.sample_size(10);
    for (name, make) in [
        ("discrete_1km", discrete_1km as fn(bool) -> Scenario),
        ("continuous_10km", continuous_10km),
    ] {
        for fields in [false, true] {
            let s = make(fields);
            let label = format!("{name}_{}", if fields { "random" } else { "deterministic" });
            g.bench_function(&label, |b| {
                b.iter_custom(|iters| (0..iters).map(|_| build_and_run(&s)).sum())
            });
        }
    }
    g.finish();
    // the ratio docs/performance.md quotes: medians of alternating runs
    for (name, make) in [
        ("discrete_1km", discrete_1km as fn(bool) -> Scenario),
        ("continuous_10km", continuous_10km),
    ] {
        let (plain, random) = (make(false), make(true));
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..5 {
            a.push(build_and_run(&plain).as_secs_f64());
            b.push(build_and_run(&random).as_secs_f64());
        }
        a.sort_by(f64::total_cmp);
        b.sort_by(f64::total_cmp);
        let model = Model::build(&random).expect("valid");
        let field_t = Instant::now();
        let _ = Model::build(&random).expect("valid");
        let build_s = field_t.elapsed().as_secs_f64();
        println!(
            "uncertain/{name}: median of 5 alternating runs {:.3} s deterministic, {:.3} s random ({:.3}x); building the random model {build_s:.4} s; {} DOFs",
            a[2],
            b[2],
            b[2] / a[2],
            model.dofs()
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
