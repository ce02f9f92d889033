//! Cost of the degradation loop (`railvti degrade`, issue 32) on
//! `samples/degradation-transition.toml` (100 m of discrete track, a
//! soft-stiff transition, the Table 1 car at 160 km/h over 71 m):
//!
//! - `degrade/transition_loop_step`: one loop step as the loop runs it,
//!   measured as a loop of one step plus its final passage (`max_steps =
//!   1`: two passages, the settled track once, the law advanced once, the
//!   record and the loop's log written), halved. The whole sample
//!   (1e6 axle passes) takes as many steps as its adaptive step needs (74
//!   at `max_increment_mm = 0.1`), so its time is about 74 steps; issue 32
//!   asks for at most 5 minutes on one core.
//!
//!   cargo bench -p railvti-bench --bench degrade

use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use railvti::Scenario;
use railvti::degrade::{DegradeOptions, degrade};

fn transition() -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../samples/degradation-transition.toml"
    );
    let text = std::fs::read_to_string(path).expect("the sample");
    Scenario::from_toml(&text, path).expect("a valid sample")
}

fn bench(c: &mut Criterion) {
    let mut s = transition();
    s.degradation.as_mut().expect("[degradation]").max_steps = 1;
    let dir: PathBuf =
        std::env::temp_dir().join(format!("railvti-bench-degrade-{}", std::process::id()));
    let mut g = c.benchmark_group("degrade");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .measurement_time(Duration::from_secs(60));
    g.bench_function("transition_loop_step", |b| {
        b.iter(|| {
            let _ = std::fs::remove_dir_all(&dir);
            let out =
                degrade(&s, &dir, &DegradeOptions::default(), &mut |_| {}).expect("the loop runs");
            assert_eq!(out.steps.len(), 2);
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
