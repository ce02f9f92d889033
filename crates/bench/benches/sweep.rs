//! Parallel efficiency of `railvti sweep`: wall time of a paper-like study
//! with -j 1 and with -j N (default 2), repeated (alternating) and reported as
//! medians, with the load average before each repetition so interference from
//! other processes shows.
//!
//!   cargo bench -p railvti-bench --bench sweep                       # 24 runs, -j 1 vs -j 2, 3 repeats
//!   SWEEP_BENCH_STUDY=samples/paper/fig7-table2-dips.toml cargo bench -p railvti-bench --bench sweep   # the paper's 72 runs
//!   SWEEP_BENCH_REPEATS=5 SWEEP_BENCH_JOBS=4 cargo bench -p railvti-bench --bench sweep
//!
//! The study is a representative subset of the paper's Fig. 7 study: support
//! modulus 10, 30, 62.3, 200 MPa x V-dip depth 0, 1, 2 mm x axle load 4, 20 t
//! = 24 full baseline passages (4275 steps each), every run logged to MCAP.
//!
//! Before the sweep, the bench measures the machine's own two-core ceiling: a
//! trivial loop (a dependent sum over 128 KiB, so it lives in each core's L2)
//! timed on one thread, then on two threads at once doing the same work each.
//! Twice the one-thread time over the two-thread time is the speed-up that
//! perfectly independent work gets from two cores here; on shared virtual
//! machines it is below 2 because two busy vCPUs each run slower.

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

/// CPU time (user + system, all threads) of this process so far, s (Linux).
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // fields after the command name in parentheses: state is field 3, utime 14, stime 15
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let f: Vec<f64> = after
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    // `after` starts at field 3 (state, not a number, dropped); utime/stime are fields 14/15
    match (f.get(10), f.get(11)) {
        (Some(u), Some(s)) => (u + s) / 100.0, // USER_HZ is 100 on Linux
        _ => f64::NAN,
    }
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

/// A dependent floating-point sum over a 128 KiB buffer, `passes` times.
fn reference_work(passes: usize) -> f64 {
    let mut a: Vec<f64> = (0..16 * 1024).map(|i| i as f64).collect();
    let mut s = 0.0;
    for _ in 0..passes {
        for x in a.iter_mut() {
            s += *x;
            *x = s * 1e-9;
        }
    }
    s
}

/// Two-core ceiling of this machine: 2 x (one thread's time) / (time of two
/// threads doing the same work each); median of `repeats`.
fn two_core_ceiling(repeats: usize) -> f64 {
    const PASSES: usize = 20_000;
    let mut ratios = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        std::hint::black_box(reference_work(PASSES));
        let one = t.elapsed().as_secs_f64();
        let t = Instant::now();
        std::thread::scope(|s| {
            let h = s.spawn(|| std::hint::black_box(reference_work(PASSES)));
            std::hint::black_box(reference_work(PASSES));
            let _ = h.join();
        });
        let two = t.elapsed().as_secs_f64();
        ratios.push(2.0 * one / two);
    }
    median(&mut ratios)
}

fn main() {
    let repeats = env_usize("SWEEP_BENCH_REPEATS", 3).max(1);
    let jobs = env_usize("SWEEP_BENCH_JOBS", 2).max(2);
    let study = match std::env::var_os("SWEEP_BENCH_STUDY") {
        // cargo runs a bench in its package folder: a relative path is taken
        // from the workspace root, where the README's commands run
        Some(path) => Study::from_path(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../..")
                .join(path),
        )
        .expect("SWEEP_BENCH_STUDY is a valid study"),
        None => Study::from_toml(STUDY, Path::new("<bench>"), Path::new("."))
            .expect("the bench study is valid"),
    };
    let runs = railvti::sweep::Plan::new(&study).runs.len();
    let dir = std::env::temp_dir().join(format!("railvti-bench-sweep-{}", std::process::id()));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "sweep bench: study `{}`, {runs} runs, -j 1 vs -j {jobs}, {repeats} repeat(s), {cores} core(s)",
        study.name
    );
    let ceiling = two_core_ceiling(repeats);
    println!(
        "  two-core ceiling of this machine (independent 128 KiB loops, 1 vs 2 threads): {ceiling:.2}; load average: {}",
        load_average()
    );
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
            let (t, cpu0) = (Instant::now(), cpu_s());
            let r = run_sweep(&study, &options).expect("the bench sweep runs");
            let wall = t.elapsed().as_secs_f64();
            let cpu = cpu_s() - cpu0;
            assert_eq!(r.ok, runs, "every bench run completes: {r:?}");
            println!(
                "  repeat {rep}: -j {j}: {wall:7.3} s wall, {cpu:6.2} s CPU ({:.2} cores busy); load average before: {load}",
                cpu / wall
            );
            if j == 1 {
                one.push((wall, cpu))
            } else {
                many.push((wall, cpu))
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let wall = |v: &[(f64, f64)]| median(&mut v.iter().map(|x| x.0).collect::<Vec<_>>());
    let cpu = |v: &[(f64, f64)]| median(&mut v.iter().map(|x| x.1).collect::<Vec<_>>());
    let (m1, mj) = (wall(&one), wall(&many));
    let used = jobs.min(cores) as f64;
    println!(
        "median: -j 1 {m1:.3} s, -j {jobs} {mj:.3} s: speed-up {:.2}; -j 1 keeps {:.2} cores busy; \
         -j {jobs} reaches {:.0} % of the CPU-bound limit (CPU time / {used} cores); {:.0} % of the machine's two-core ceiling {ceiling:.2}; \
         load average after: {}",
        m1 / mj,
        cpu(&one) / m1,
        100.0 * (cpu(&many) / used) / mj,
        100.0 * (m1 / mj) / ceiling,
        load_average()
    );
}
