//! Parallel efficiency of `railvti sweep`: wall time of a paper-like study
//! with -j 1 and with -j N (default 2), repeated (alternating) and reported as
//! medians, with the load average before each repetition so interference from
//! other processes shows.
//!
//!   cargo bench --bench sweep                       # 24 runs, -j 1 vs -j 2, 3 repeats
//!   SWEEP_BENCH_REPEATS=5 SWEEP_BENCH_JOBS=4 cargo bench --bench sweep
//!
//! The study is a representative subset of the paper's Fig. 7 study: support
//! modulus 10, 30, 62.3, 200 MPa x V-dip depth 0, 1, 2 mm x axle load 4, 20 t
//! = 24 full baseline passages (4275 steps each), every run logged to MCAP.

use std::path::Path;
use std::time::Instant;

use railvti::sweep::{Study, SweepOptions, run_sweep};

const STUDY: &str = r#"
name = "paper-subset-24"
[[scenario.irregularity]]
kind = "v_dip"
x_m = 30.0
depth_mm = 0.0
length_m = 1.0
[[axis]]
key = "track.support.modulus_mpa"
values = [10, 30, 62.3, 200]
[[axis]]
key = "irregularity.0.depth_mm"
values = [0, 1, 2]
[[axis]]
key = "vehicle.car.target_axle_load_t"
name = "load_t"
values = [4, 20]
"#;

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

fn main() {
    let repeats = env_usize("SWEEP_BENCH_REPEATS", 3).max(1);
    let jobs = env_usize("SWEEP_BENCH_JOBS", 2).max(2);
    let study = Study::from_toml(STUDY, Path::new("<bench>"), Path::new("."))
        .expect("the bench study is valid");
    let dir = std::env::temp_dir().join(format!("railvti-bench-sweep-{}", std::process::id()));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("sweep bench: 24 runs, -j 1 vs -j {jobs}, {repeats} repeat(s), {cores} core(s)");
    let (mut one, mut many) = (Vec::new(), Vec::new());
    for rep in 0..repeats {
        for j in [1, jobs] {
            let _ = std::fs::remove_dir_all(&dir);
            let load = load_average();
            let options = SweepOptions {
                jobs: j,
                force: true,
                ..SweepOptions::new(&dir)
            };
            let t = Instant::now();
            let r = run_sweep(&study, &options).expect("the bench sweep runs");
            let wall = t.elapsed().as_secs_f64();
            assert_eq!(r.ok, 24, "every bench run completes: {r:?}");
            println!(
                "  repeat {rep}: -j {j}: {wall:7.3} s  ({:.3} s/run; load average before: {load})",
                wall / 24.0
            );
            if j == 1 {
                one.push(wall)
            } else {
                many.push(wall)
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (m1, mj) = (median(&mut one), median(&mut many));
    println!(
        "median: -j 1 {m1:.3} s, -j {jobs} {mj:.3} s: speed-up {:.2} (efficiency {:.0} %); load average after: {}",
        m1 / mj,
        100.0 * m1 / mj / jobs as f64,
        load_average()
    );
}
