//! Why the track uses its own banded Cholesky: factor + one solve of the
//! effective Newmark matrix `K + a0 M + a1 C` of the 2 km track, with the
//! banded `L L^T` of `railvti::linalg::banded` against `nalgebra-sparse`'s
//! `CscCholesky` on the same matrix. The time loop does one forward and one
//! backward solve per step, so the solve time is what counts.
//!
//! `window_refactor`: what a moving window pays where the support under it
//! changes: assembling the window's matrices at the new chainage, the
//! effective matrix and its factor, and the fused M/C product's rows, for the
//! window of `samples/long-line.toml`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use nalgebra_sparse::{CooMatrix, CscMatrix, factorization::CscCholesky};
use railvti::linalg::banded::{BandedCholesky, SymBanded};
use railvti::solver::newmark::Newmark;
use railvti::{Model, Scenario};

fn effective_matrix(length_m: f64) -> SymBanded {
    let mut s = Scenario::default();
    s.track.length_m = length_m;
    s.vehicle.start_m = length_m / 2.0;
    s.vehicle.end_m = length_m / 2.0 + 1.0;
    s.probes.clear();
    let model = Model::build(&s).expect("valid scenario");
    let nm = Newmark::new(model.dt_s, 0.5, 0.25);
    let mut k = model.track.stiffness.clone();
    k.add_scaled(nm.a0, &model.track.mass);
    k.add_scaled(nm.a1, &model.track.damping);
    k
}

fn window_refactor(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../samples/long-line.toml");
    let text = std::fs::read_to_string(path).expect("samples/long-line.toml is readable");
    let s = Scenario::from_toml(&text, path).expect("valid sample");
    let model = Model::build(&s).expect("valid scenario");
    let spec = model.window.clone().expect("the sample runs on a window");
    let nm = Newmark::new(model.dt_s, 0.5, 0.25);
    let mut group = c.benchmark_group("window_refactor");
    group.sample_size(20);
    group.bench_function(format!("long_line_{}_dofs", model.layout.dofs), |b| {
        b.iter(|| {
            let m = spec.assemble(&model.layout, &model.rail, &model.support);
            let mut k = m.stiffness.clone();
            k.add_scaled(nm.a0, &m.mass);
            k.add_scaled(nm.a1, &m.damping);
            let chol = BandedCholesky::factor(&k).expect("SPD");
            let pair = railvti::linalg::banded::BandPair::new(&m.mass, &m.damping);
            (chol, pair)
        })
    });
    group.finish();
}

fn to_csc(a: &SymBanded) -> CscMatrix<f64> {
    let n = a.size();
    let b = a.half_bandwidth();
    let mut coo = CooMatrix::new(n, n);
    for i in 0..n {
        for j in i.saturating_sub(b)..=(i + b).min(n - 1) {
            let v = a.get(i, j);
            if v != 0.0 {
                coo.push(i, j, v);
            }
        }
    }
    CscMatrix::from(&coo)
}

fn factorization(c: &mut Criterion) {
    let a = effective_matrix(2000.0);
    let n = a.size();
    let csc = to_csc(&a);
    let rhs: Vec<f64> = (0..n).map(|i| ((i % 17) as f64 - 8.0) * 1e-3).collect();
    let mut group = c.benchmark_group("track_2km");
    group.sample_size(20);
    group.bench_function("banded_factor", |b| {
        b.iter(|| BandedCholesky::factor(&a).expect("SPD"))
    });
    group.bench_function("sparse_factor", |b| {
        b.iter(|| CscCholesky::factor(&csc).expect("SPD"))
    });
    let banded = BandedCholesky::factor(&a).expect("SPD");
    let sparse = CscCholesky::factor(&csc).expect("SPD");
    group.bench_function("banded_solve", |b| {
        let mut x = rhs.clone();
        b.iter(|| {
            x.copy_from_slice(&rhs);
            banded.solve(&mut x);
        })
    });
    group.bench_function("sparse_solve", |b| {
        let mut x = DMatrix::from_column_slice(n, 1, &rhs);
        b.iter(|| {
            x.copy_from_slice(&rhs);
            sparse.solve_mut(&mut x);
        })
    });
    group.finish();
    // both factorizations solve the same system
    let mut x = rhs.clone();
    banded.solve(&mut x);
    let y = sparse.solve(&DMatrix::from_column_slice(n, 1, &rhs));
    let diff = x
        .iter()
        .zip(y.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let scale = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(
        diff <= 1e-9 * scale,
        "banded and sparse solutions differ by {diff}"
    );
}

criterion_group!(benches, factorization, window_refactor);
criterion_main!(benches);
