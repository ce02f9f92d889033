//! The settled track (`railvti_core::solver::PreloadedTrack`): a settlement
//! profile turned into the track's new static state. Against exact
//! statements (zero settlement is the initial track to the bit; a uniform
//! settlement moves a free track rigidly), a dense system assembled and
//! solved in this file (one settled sleeper on Table 1 track), the closed
//! form of a beam on a Winkler foundation over a sinusoidal ground, and the
//! equilibrium of every sleeper on a random profile of 1000 sleepers.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use railvti_core::Scenario;
use railvti_core::model::{Model, WholeTrack};
use railvti_core::random::Uniforms;
use railvti_core::scenario::{Boundary, SleeperRange, SupportKind, SupportSection};
use railvti_core::scenario::{Irregularity, Window};
use railvti_core::solver::statics::static_equilibrium;
use railvti_core::solver::{GRAVITY_M_PER_S2, PreloadedTrack, SettledTrack, Settlement};

/// Table 1 track of `length_m`, `kind` support, no axial force.
fn track(length_m: f64, kind: SupportKind, boundary: Boundary) -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = length_m;
    s.track.boundary = boundary;
    s.track.axial.temperature_change_c = None;
    s.track.axial.force_kn = Some(0.0);
    s.track.support.kind = kind;
    s
}

fn void_at(x_m: f64, void_mm: f64) -> SleeperRange {
    SleeperRange {
        from_m: x_m,
        to_m: x_m,
        void_mm: Some(void_mm),
        ..SleeperRange::default()
    }
}

fn settle(
    s: &Scenario,
    settlement: impl Fn(&WholeTrack) -> Settlement,
) -> (PreloadedTrack, SettledTrack) {
    let t = WholeTrack::build(s).unwrap();
    let pre = PreloadedTrack::new(&t).unwrap();
    let st = pre.settle(&settlement(&t)).unwrap();
    (pre, st)
}

fn bits(v: &[Option<f64>]) -> Vec<Option<u64>> {
    v.iter().map(|x| x.map(f64::to_bits)).collect()
}

#[test]
fn zero_settlement_is_the_initial_track_to_the_bit() {
    // voids of 1, 0 and 2 mm, a missing sleeper, one without ballast and a
    // continuous stretch on a discrete line
    let mut s = track(39.0, SupportKind::Discrete, Boundary::Pinned);
    s.track.support.sleepers = vec![
        void_at(15.3, 1.0),
        void_at(18.3, 0.0),
        void_at(21.3, 2.0),
        SleeperRange {
            missing: Some(true),
            void_mm: None,
            ..void_at(24.3, 0.0)
        },
        SleeperRange {
            ballast_stiffness_mn_per_m: Some(0.0),
            void_mm: None,
            ..void_at(27.3, 0.0)
        },
    ];
    s.track.support.sections = vec![SupportSection {
        from_m: 30.0,
        to_m: 36.0,
        modulus_mpa: 62.3,
        damping_kns_per_m2: None,
        kind: Some(SupportKind::Continuous),
    }];
    let t = WholeTrack::build(&s).unwrap();
    let pre = PreloadedTrack::new(&t).unwrap();
    let st = pre.settle(&Settlement::zero(&t)).unwrap();
    assert_eq!(st.rounds, 1);
    assert!(st.rail_w_m.iter().chain(&st.sleeper_w_m).all(|&w| w == 0.0));
    let initial: Vec<Option<f64>> = (0..t.layout.sleepers.len())
        .map(|i| t.support.sleeper(&t.layout, i).unwrap().void_m)
        .collect();
    assert_eq!(initial.iter().filter(|v| v.is_some()).count(), 3);
    assert_eq!(bits(&st.void_m), bits(&initial));
    assert_eq!(bits(&st.initial_void_m), bits(&initial));
    let to_bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(to_bits(&st.ballast_force_n), to_bits(pre.preload_n()));
    assert!(!st.voids_changed());
    assert!(st.level_rows_mm().iter().all(|&(_, r)| r == 0.0));
    // empty lists are no settlement too
    assert_eq!(pre.settle(&Settlement::default()).unwrap(), st);
    // the preloads: the hanging, missing and unballasted sleepers carry nothing
    for x in [15.3, 18.3, 21.3, 24.3, 27.3, 33.3] {
        let i = st
            .sleeper_x_m
            .iter()
            .position(|&s| (s - x).abs() < 1e-9)
            .unwrap();
        assert_eq!(pre.preload_n()[i], 0.0, "{x} m");
    }
    assert!(pre.preload_n().iter().filter(|&&p| p > 1e3).count() > 40);
}

#[test]
fn uniform_settlement_moves_the_track_down_uniformly() {
    let s_m = 1e-3;
    for kind in [SupportKind::Discrete, SupportKind::Continuous] {
        for boundary in [Boundary::Free, Boundary::Pinned] {
            let sc = track(60.0, kind, boundary);
            let (_, st) = settle(&sc, |t| Settlement {
                sleeper_m: vec![s_m; t.layout.sleepers.len()],
                element_m: vec![s_m; t.layout.elements],
            });
            // free ends: everywhere; pinned (the rail held at 0 at its ends):
            // 10 m (12 decay lengths) from the ends on
            let margin = if boundary == Boundary::Free {
                0.0
            } else {
                10.0
            };
            let inside = |x: f64| x >= margin && x <= 60.0 - margin;
            let err = st
                .node_x_m
                .iter()
                .zip(&st.rail_w_m)
                .filter(|(x, _)| inside(**x))
                .map(|(_, w)| (w - s_m).abs() / s_m)
                .fold(0.0, f64::max);
            let hanging: Vec<f64> = st
                .sleeper_x_m
                .iter()
                .zip(&st.void_m)
                .filter(|(_, v)| v.is_some())
                .map(|(x, _)| *x)
                .collect();
            eprintln!(
                "uniform 1 mm, {kind:?}, {boundary:?}: rail displacement off by {err:.2e} of it (from {margin} m of the ends), {} sleepers hang (at {hanging:?} m), {} rounds",
                hanging.len(),
                st.rounds
            );
            // tolerance: 1e-9 with free ends (a rigid translation, rounding only);
            // 1e-5 from 10 m of pinned ends (e^(-beta x) = 4e-6)
            let tol = if boundary == Boundary::Free {
                1e-9
            } else {
                1e-5
            };
            assert!(err <= tol, "{kind:?} {boundary:?}: {err:e}");
            assert!(hanging.iter().all(|&x| !inside(x)), "{hanging:?}");
        }
    }
}

// ------------------------------------------- an independent dense assembly

/// Euler-Bernoulli beam element stiffness, DOFs `[w1, theta1, w2, theta2]`.
fn beam_element(ei: f64, l: f64) -> [[f64; 4]; 4] {
    let c = ei / l.powi(3);
    let (a, b, d, e) = (12.0 * c, 6.0 * l * c, 4.0 * l * l * c, 2.0 * l * l * c);
    [[a, b, -a, b], [b, d, -b, e], [-a, -b, a, -b], [b, e, -b, d]]
}

/// The free-ended discrete track of `s` assembled here: DOFs `2 i` (w) and
/// `2 i + 1` (theta) per node, then one per sleeper (nodes `3 + 6 j`); its
/// stiffness with every ballast, its weight as consistent loads, the sleeper
/// nodes and the sleeper DOFs.
fn dense_track(s: &Scenario) -> (DMatrix<f64>, DVector<f64>, Vec<usize>, Vec<usize>) {
    let t = &s.track;
    let l = t.element_length_m;
    let elements = (t.length_m / l).round() as usize;
    let ei = t.rail.youngs_modulus_pa * t.rail.second_moment_m4;
    let q = t.rail.density_kg_m3 * t.rail.area_m2 * GRAVITY_M_PER_S2;
    let nodes: Vec<usize> = (3..=elements).step_by(6).collect();
    let n = 2 * (elements + 1) + nodes.len();
    let mut k = DMatrix::<f64>::zeros(n, n);
    let mut f = DVector::<f64>::zeros(n);
    let ke = beam_element(ei, l);
    let fe = [
        q * l / 2.0,
        q * l * l / 12.0,
        q * l / 2.0,
        -q * l * l / 12.0,
    ];
    for e in 0..elements {
        for a in 0..4 {
            f[2 * e + a] += fe[a];
            for b in 0..4 {
                k[(2 * e + a, 2 * e + b)] += ke[a][b];
            }
        }
    }
    let (kp, kb) = (
        t.support.pad_stiffness_mn_per_m * 1e6,
        t.support.ballast_stiffness_mn_per_m * 1e6,
    );
    let dofs: Vec<usize> = (0..nodes.len()).map(|j| 2 * (elements + 1) + j).collect();
    for (&node, &d) in nodes.iter().zip(&dofs) {
        let w = 2 * node;
        k[(w, w)] += kp;
        k[(d, d)] += kp + kb;
        k[(w, d)] -= kp;
        k[(d, w)] -= kp;
        f[d] += t.support.sleeper_mass_kg * GRAVITY_M_PER_S2;
    }
    (k, f, nodes, dofs)
}

#[test]
fn one_settled_sleeper_hangs_and_its_neighbours_take_its_load() {
    // Table 1 discrete track, free ends; the sleeper at 19.5 m settles 1 mm
    let s = track(39.0, SupportKind::Discrete, Boundary::Free);
    let kb = s.track.support.ballast_stiffness_mn_per_m * 1e6;
    let t = WholeTrack::build(&s).unwrap();
    let j = t
        .layout
        .sleepers
        .iter()
        .position(|sl| (sl.x_m - 19.5).abs() < 1e-9)
        .unwrap();
    let pre = PreloadedTrack::new(&t).unwrap();
    let mut settlement = Settlement::zero(&t);
    settlement.sleeper_m[j] = 1e-3;
    let st = pre.settle(&settlement).unwrap();

    // the dense reference: the weight on the bonded track gives the
    // preloads; the settled sleeper's ballast let go (its gap stays open,
    // checked below) is its ballast removed and its preload P_j released
    // onto it, `(K - k_b e_j e_j^T) du = P_j e_j`
    let (k, weight, nodes, dofs) = dense_track(&s);
    let u0 = k.clone().lu().solve(&weight).unwrap();
    let p: Vec<f64> = dofs.iter().map(|&d| kb * u0[d]).collect();
    let mut k1 = k;
    k1[(dofs[j], dofs[j])] -= kb;
    let mut load = DVector::<f64>::zeros(weight.len());
    load[dofs[j]] = p[j];
    let du = k1.lu().solve(&load).unwrap();
    let f: Vec<f64> = (0..dofs.len())
        .map(|c| if c == j { 0.0 } else { p[c] + kb * du[dofs[c]] })
        .collect();
    let gap = 1e-3 - du[dofs[j]] - p[j] / kb;
    assert!(gap > 0.0 && f.iter().enumerate().all(|(c, &f)| c == j || f > 0.0));

    assert_eq!(st.sleeper_x_m.len(), nodes.len());
    let peak = p.iter().cloned().fold(0.0, f64::max);
    let worst = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let e_pre = worst(pre.preload_n(), &p) / peak;
    let e_force = worst(&st.ballast_force_n, &f) / peak;
    let w_dense: Vec<f64> = (0..st.rail_w_m.len()).map(|i| du[2 * i]).collect();
    let w_peak = w_dense.iter().cloned().fold(0.0, f64::max);
    let e_w = worst(&st.rail_w_m, &w_dense) / w_peak;
    let void = st.void_m[j].unwrap();
    let e_void = (void - gap).abs();
    let total = (s.track.rail.density_kg_m3 * s.track.rail.area_m2 * s.track.length_m
        + nodes.len() as f64 * s.track.support.sleeper_mass_kg)
        * GRAVITY_M_PER_S2;
    let carried: f64 = st.ballast_force_n.iter().sum();
    let rise = |c: usize| st.ballast_force_n[c] / pre.preload_n()[c] - 1.0;
    eprintln!(
        "one sleeper settled 1 mm: void {:.4} mm (sag into it {:.4} mm, preload released {:.4} mm), neighbours' preloads +{:.1} % / +{:.1} % (P_j = {:.0} N); against the dense solve: preloads {e_pre:.1e}, forces {e_force:.1e} of the peak, rail {e_w:.1e} of its peak, void {e_void:.1e} m; weight carried {:.2e}; {} rounds",
        void * 1e3,
        st.sleeper_w_m[j] * 1e3,
        p[j] / kb * 1e3,
        100.0 * rise(j - 1),
        100.0 * rise(j + 1),
        p[j],
        (carried / total - 1.0).abs(),
        st.rounds
    );
    // it hangs, short of the settlement by the sag and the released preload
    assert!(void > 0.0 && void < 1e-3);
    assert!(st.ballast_force_n[j] == 0.0 && rise(j - 1) > 0.0 && rise(j + 1) > 0.0);
    // tolerance: 1e-9 (two solvers of one system, banded Cholesky and dense LU)
    for (what, e) in [
        ("preloads", e_pre),
        ("forces", e_force),
        ("rail", e_w),
        ("void (m)", e_void),
    ] {
        assert!(e <= 1e-9, "{what}: {e:e}");
    }
    // free ends: the ballast carries the whole weight, before and after
    assert!((carried / total - 1.0).abs() <= 1e-9);
    assert!((pre.preload_n().iter().sum::<f64>() / total - 1.0).abs() <= 1e-9);

    // as scenario data: a voids file, read back as the same void
    assert!(st.voids_changed());
    let mut s2 = s.clone();
    let csv = write_voids_csv(&st, "one");
    s2.track.support.voids_csv = Some(csv.to_string_lossy().into_owned());
    let t2 = WholeTrack::build(&s2).unwrap();
    std::fs::remove_file(&csv).unwrap();
    for i in 0..t2.layout.sleepers.len() {
        let v = t2.support.sleeper(&t2.layout, i).unwrap().void_m;
        match i == j {
            true => assert!((v.unwrap() - void).abs() <= 1e-18, "{v:?}"),
            false => assert_eq!(v, None),
        }
    }
    // the level rows: the rail at each node, in mm
    let rows = st.level_rows_mm();
    assert_eq!(rows.len(), 391);
    assert_eq!(rows[195], (19.5, st.rail_w_m[195] * 1e3));
}

/// Least-squares amplitude of `c0 + a sin(qx) + b cos(qx)` through `(x, w)`.
fn harmonic_amplitude(points: &[(f64, f64)], q: f64) -> f64 {
    let mut m = Matrix3::<f64>::zeros();
    let mut r = Vector3::<f64>::zeros();
    for &(x, w) in points {
        let b = Vector3::new(1.0, (q * x).sin(), (q * x).cos());
        m += b * b.transpose();
        r += b * w;
    }
    let c = m.lu().solve(&r).unwrap();
    c[1].hypot(c[2])
}

#[test]
fn a_sinusoidal_ground_is_followed_as_a_beam_on_winkler_foundation_follows_it() {
    // 200 m on 62.3 MPa, free ends; the ground under each element lowered by
    // a (1 + sin(2 pi x / L)) at its middle; the rail fitted over 50-150 m
    let s = track(200.0, SupportKind::Continuous, Boundary::Free);
    let ei = s.track.rail.youngs_modulus_pa * s.track.rail.second_moment_m4;
    let k = s.track.support.modulus_mpa * 1e6;
    let l = s.track.element_length_m;
    let a = 1e-3;
    let (mut worst, mut worst_held) = (0.0f64, 0.0f64);
    for wavelength in [2.0, 3.0, 5.0, 10.0, 20.0, 40.0] {
        let q = 2.0 * std::f64::consts::PI / wavelength;
        let (_, st) = settle(&s, |t| Settlement {
            sleeper_m: Vec::new(),
            element_m: (0..t.layout.elements)
                .map(|e| a * (1.0 + (q * (e as f64 + 0.5) * l).sin()))
                .collect(),
        });
        let points: Vec<(f64, f64)> = st
            .node_x_m
            .iter()
            .zip(&st.rail_w_m)
            .filter(|(x, _)| (50.0..=150.0).contains(*x))
            .map(|(&x, &w)| (x, w))
            .collect();
        let ratio = harmonic_amplitude(&points, q) / a;
        let closed = 1.0 / (1.0 + ei * q.powi(4) / k);
        // the ground is held constant over each element: its harmonic is
        // sinc(q l / 2) of the sinusoid's
        let hold = (q * l / 2.0).sin() / (q * l / 2.0);
        let (e, e_held) = (ratio / closed - 1.0, ratio / (hold * closed) - 1.0);
        eprintln!(
            "ground wavelength {wavelength} m: rail/ground {ratio:.6}, closed form {closed:.6} (off by {e:.2e}), with the element hold {:.6} (off by {e_held:.2e})",
            hold * closed
        );
        worst = worst.max(e.abs());
        worst_held = worst_held.max(e_held.abs());
    }
    eprintln!("worst: {worst:.2e} against the closed form, {worst_held:.2e} with the hold");
    // tolerance: 0.5 % against the closed form (the element hold alone is
    // 0.41 % at 2 m); 1e-5 with the hold
    assert!(worst <= 5e-3, "{worst:e}");
    assert!(worst_held <= 1e-5, "{worst_held:e}");
}

#[test]
fn the_active_set_converges_on_a_random_profile_of_1000_sleepers() {
    // 600 m of Table 1 discrete track (1000 sleepers), free ends, every 37th
    // sleeper over a 0.3 mm void; each sleeper settled by a smooth trend
    // plus an independent uniform share
    let mut s = track(600.0, SupportKind::Discrete, Boundary::Free);
    s.track.support.sleepers = (0..1000)
        .step_by(37)
        .map(|i| void_at(0.3 + 0.6 * i as f64, 0.3))
        .collect();
    let kp = s.track.support.pad_stiffness_mn_per_m * 1e6;
    let kb = s.track.support.ballast_stiffness_mn_per_m * 1e6;
    let t = WholeTrack::build(&s).unwrap();
    assert_eq!(t.layout.sleepers.len(), 1000);
    let pre = PreloadedTrack::new(&t).unwrap();
    let mut rng = Uniforms::new(32);
    let settlement = Settlement {
        sleeper_m: t
            .layout
            .sleepers
            .iter()
            .map(|sl| 1e-3 * (1.0 + (sl.x_m / 8.0).sin()) + 0.5e-3 * rng.next_open01())
            .collect(),
        element_m: Vec::new(),
    };
    let st = pre
        .settle(&settlement)
        .expect("the active set converges within its bound");
    let hanging = st.void_m.iter().filter(|v| v.is_some()).count();
    assert_eq!(st.initial_void_m.iter().filter(|v| v.is_some()).count(), 28);
    // each sleeper in equilibrium: its ballast force is its preload plus
    // the pad's force increment, and the state its law gives
    let mut e_sleeper = 0.0f64;
    let mut closed_initial = 0;
    for (i, sl) in t.layout.sleepers.iter().enumerate() {
        let (ws, wr) = (st.sleeper_w_m[i], st.rail_w_m[sl.node]);
        let f = st.ballast_force_n[i];
        e_sleeper = e_sleeper.max((f - (pre.preload_n()[i] + kp * (wr - ws))).abs());
        let v0 = st.initial_void_m[i].unwrap_or(0.0);
        let gap_m = v0 + settlement.sleeper_m[i] - ws - pre.preload_n()[i] / kb;
        match st.void_m[i] {
            None => {
                assert!(f > 0.0 && gap_m < 1e-12, "{i}: {f} N, gap {gap_m:e} m");
                closed_initial += usize::from(st.initial_void_m[i].is_some());
            }
            Some(v) => assert!(f == 0.0 && (v - gap_m).abs() < 1e-15 && v >= 0.0, "{i}"),
        }
    }
    let total: f64 = pre.preload_n().iter().sum();
    let carried: f64 = st.ballast_force_n.iter().sum();
    eprintln!(
        "1000 sleepers, random settlement: {} rounds (bound {}), {hanging} hang, {closed_initial} initial voids closed; sleeper equilibrium within {e_sleeper:.1e} N, weight carried {:.1e}",
        st.rounds,
        100 + 10 * 1000,
        (carried / total - 1.0).abs()
    );
    // tolerance: 1e-6 N on each sleeper (forces of kN, rounding of 1e-12 m
    // by 200 MN/m), 1e-9 on the weight
    assert!(e_sleeper <= 1e-6, "{e_sleeper:e}");
    assert!((carried / total - 1.0).abs() <= 1e-9);
    assert!(hanging > 100 && st.rounds > 1);
    // as scenario data: the voids file sets every sleeper's void after the
    // drawn and written ones, closed initial voids bonded again; each depth
    // back within the rounding of its mm conversion (x 1e3, x 1e-3: 1e-15)
    assert!(closed_initial > 0);
    let csv = write_voids_csv(&st, "random");
    let mut s2 = s.clone();
    s2.track.support.voids_csv = Some(csv.to_string_lossy().into_owned());
    let t2 = WholeTrack::build(&s2).unwrap();
    std::fs::remove_file(&csv).unwrap();
    for (i, want) in st.void_m.iter().enumerate() {
        let got = t2.support.sleeper(&t2.layout, i).unwrap().void_m;
        match (got, want) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-15 * b, "{i}: {a:e} {b:e}"),
            (a, b) => assert_eq!(a, *b, "{i}"),
        }
    }
}

/// `st`'s voids as a `track.support.voids_csv` file in the temporary folder.
fn write_voids_csv(st: &SettledTrack, name: &str) -> std::path::PathBuf {
    let path =
        std::env::temp_dir().join(format!("railvti-voids-{name}-{}.csv", std::process::id()));
    let mut text = String::from("chainage_m,void_mm\n");
    for (x, v) in st.void_rows_mm() {
        match v {
            Some(v) => text.push_str(&format!("{x:?},{v:?}\n")),
            None => text.push_str(&format!("{x:?},none\n")),
        }
    }
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_settled_track_as_scenario_data_is_the_next_passage() {
    // one Table 1 sleeper settled 1 mm; its void as a voids file, the level as a
    // measured irregularity's CSV, read back by the model of the next passage
    let mut s = track(39.0, SupportKind::Discrete, Boundary::Pinned);
    s.solver.window = Window::Off;
    let (_, st) = settle(&s, |t| {
        let mut z = Settlement::zero(t);
        z.sleeper_m[32] = 1e-3;
        z
    });
    let dir = std::env::temp_dir().join(format!("railvti-settled-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("level.csv");
    let mut text = String::from("x_m,r_mm\n");
    for (x, r) in st.level_rows_mm() {
        text.push_str(&format!("{x:?},{r:?}\n"));
    }
    std::fs::write(&csv, text).unwrap();
    let voids = write_voids_csv(&st, "passage");
    s.track.support.voids_csv = Some(voids.to_string_lossy().into_owned());
    s.irregularity = vec![Irregularity::Measured {
        path: csv.to_string_lossy().into_owned(),
        offset_m: 0.0,
    }];
    let model = Model::build(&s).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_file(&voids).unwrap();
    let worst = st
        .node_x_m
        .iter()
        .zip(&st.rail_w_m)
        .map(|(&x, &w)| (model.wheel_excitation_m(0, x) - w).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-18, "{worst:e}");
    // the rail sags over the settled sleeper (the sleeper 0.038 mm less the
    // pad's 0.009 mm, as the free track has it)
    assert!(
        st.rail_w_m[195] > 2e-5 && st.rail_w_m[195] < st.sleeper_w_m[32],
        "{:e} m",
        st.rail_w_m[195]
    );
    let voids: Vec<(usize, f64)> = model
        .support
        .constraints(&model.layout)
        .map(|c| (c.slot, c.law.gap_m))
        .collect();
    assert_eq!(voids.len(), 1);
    assert_eq!(voids[0].0, 32);
    assert!((voids[0].1 - st.void_m[32].unwrap()).abs() <= 1e-18);
    static_equilibrium(&model, model.start_m).unwrap();
}

#[test]
fn bad_settlements_are_refused_naming_the_list() {
    let s = track(39.0, SupportKind::Discrete, Boundary::Pinned);
    let t = WholeTrack::build(&s).unwrap();
    let pre = PreloadedTrack::new(&t).unwrap();
    let mut bad = Settlement::zero(&t);
    bad.sleeper_m[3] = -1e-3;
    let e = pre.settle(&bad).unwrap_err().to_string();
    assert!(e.contains("settlement.sleeper_m[3] = -0.001"), "{e}");
    bad.sleeper_m.pop();
    let e = pre.settle(&bad).unwrap_err().to_string();
    assert!(
        e.contains("settlement.sleeper_m has 64 values: expected 65"),
        "{e}"
    );
    let nan = Settlement {
        element_m: vec![f64::NAN; t.layout.elements],
        ..Settlement::default()
    };
    let e = pre.settle(&nan).unwrap_err().to_string();
    assert!(e.contains("settlement.element_m[0] = NaN"), "{e}");
}
