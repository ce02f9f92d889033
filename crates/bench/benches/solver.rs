//! Cost of the time loop in nanoseconds per DOF-step, for the paper baseline
//! (39 m track, 0.1 m elements) and a 2 km track with the same car.
//! DOF-steps = (DOFs of the coupled system) x (time steps); the time measured
//! is that of the time loop only (`RunOutcome::loop_wall_s`), without observers.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use railvti::{Model, Scenario, simulate};

/// The baseline car on a 2 km track, `steps` steps from mid-track.
fn scenario_2km(steps: usize) -> Scenario {
    let length_m = 2000.0;
    let mut s = Scenario::default();
    s.track.length_m = length_m;
    s.probes.clear();
    let v = s.vehicle.speed_kmh / 3.6;
    s.vehicle.start_m = length_m / 2.0;
    s.vehicle.end_m = s.vehicle.start_m + v * s.solver.dt_s * steps as f64;
    s
}

fn bench_loop(c: &mut Criterion, label: &str, s: Scenario) {
    let model = Model::build(&s).expect("benchmark scenario is valid");
    let per_run = (model.dofs() * model.steps) as f64;
    let mut group = c.benchmark_group("time_loop");
    group.sample_size(10);
    group.bench_function(label, |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let out = simulate(&model, &mut [], None).expect("benchmark run");
                total += Duration::from_secs_f64(out.loop_wall_s);
            }
            total
        })
    });
    group.finish();
    // one more run to print the figure the README quotes
    let out = simulate(&model, &mut [], None).expect("benchmark run");
    println!(
        "{label}: {} DOFs x {} steps: {:.2} ns per DOF-step, {:.1} M DOF-steps/s",
        model.dofs(),
        model.steps,
        out.loop_wall_s * 1e9 / per_run,
        per_run / out.loop_wall_s / 1e6
    );
}

fn time_loop(c: &mut Criterion) {
    // the paper baseline as it is: 39 m, 0.1 m elements, 4275 steps
    bench_loop(c, "track_39m_dx0.1m", Scenario::default());
    bench_loop(c, "track_2km_dx0.1m", scenario_2km(400));
}

criterion_group!(benches, time_loop);
criterion_main!(benches);
