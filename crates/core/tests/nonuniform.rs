//! Non-uniform track against closed forms and independent computations: two
//! foundations meeting at a junction (the beam on two Winkler foundations),
//! a ramp of the modulus (the local Hetényi value), voids under sleepers (the
//! bonded and the missing ballast, global equilibrium, a dense static system
//! assembled here, the moving window), a rail joint (the same dense system
//! with a reduced EI), the line data files (against the equivalent tables)
//! and a line of mixed kinds (against the uniform tracks).
//!
//! Nothing here compares railvti with its own earlier output: every expected
//! value is a closed form, a system assembled and solved in this file with
//! nalgebra, or a second railvti model that must be identical by construction.

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector, Matrix4, Vector4};
use railvti_core::model::Model;
use railvti_core::model::support::{SupportForces, SupportPoint};
use railvti_core::scenario::{
    Boundary, Irregularity, MovingForce, RailJoint, Scenario, SleeperRange, SupportKind,
    SupportRamp, SupportSection, VehicleKind, Window,
};
use railvti_core::solver::statics::{StaticState, static_equilibrium};
use railvti_core::solver::{RunStatus, simulate};
use railvti_core::{Observer, ObserverError, StepView};
use railvti_core::{Summary, SummaryObserver};

// ---------------------------------------------------------------- helpers

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn ei_of(s: &Scenario) -> f64 {
    s.track.rail.youngs_modulus_pa * s.track.rail.second_moment_m4
}

/// Hetényi's decay number `beta = (k / (4 EI))^(1/4)`.
fn beta(k: f64, ei: f64) -> f64 {
    (k / (4.0 * ei)).powf(0.25)
}

/// Hetényi's deflection under a point load `P` on an infinite beam: `P beta / (2 k)`.
fn hetenyi(p: f64, k: f64, ei: f64) -> f64 {
    p * beta(k, ei) / (2.0 * k)
}

/// A track of `length_m` with `element_m` elements, no axial force, no
/// probes, the whole track simulated, carrying moving forces `(offset_m,
/// force_kn)` with the leading one at `front_m`.
fn moving_forces(length_m: f64, element_m: f64, forces: &[(f64, f64)], front_m: f64) -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = length_m;
    s.track.element_length_m = element_m;
    s.track.axial.temperature_change_c = None;
    s.track.axial.force_kn = Some(0.0);
    s.probes.clear();
    s.solver.window = Window::Off;
    s.vehicle.kind = VehicleKind::MovingForces;
    s.vehicle.forces = forces
        .iter()
        .map(|&(offset_m, force_kn)| MovingForce { offset_m, force_kn })
        .collect();
    s.vehicle.start_m = front_m;
    s.vehicle.end_m = front_m + 0.1;
    s
}

/// Discrete support (Table 1 values) without support damping, so the
/// support forces of a static state are the springs' alone (the static state
/// carries the deflection bowl's convected velocities, which a damper would
/// turn into forces).
fn discrete_undamped(s: &mut Scenario) {
    s.track.support.kind = SupportKind::Discrete;
    s.track.support.pad_damping_kns_per_m = 0.0;
    s.track.support.ballast_damping_kns_per_m = 0.0;
}

fn statics(s: &Scenario) -> (Model, StaticState) {
    let model = Model::build(s).unwrap();
    let st = static_equilibrium(&model, model.start_m).unwrap();
    (model, st)
}

fn void_at(x_m: f64, void_mm: f64) -> SleeperRange {
    SleeperRange {
        from_m: x_m,
        to_m: x_m,
        void_mm: Some(void_mm),
        ..SleeperRange::default()
    }
}

/// Index in the layout of the sleeper at chainage `x_m`.
fn sleeper_index(model: &Model, x_m: f64) -> usize {
    model
        .layout
        .sleepers
        .iter()
        .position(|s| (s.x_m - x_m).abs() < 1e-6)
        .unwrap_or_else(|| panic!("no sleeper at {x_m} m"))
}

fn ballast_force(model: &Model, st: &StaticState, index: usize) -> f64 {
    match model
        .support
        .forces_at(&model.layout, &st.track, SupportPoint::Sleeper { index })
    {
        Some(SupportForces::Sleeper {
            ballast_force_n, ..
        }) => ballast_force_n,
        other => panic!("sleeper {index}: {other:?}"),
    }
}

/// Nodal rail deflections of a whole-track layout.
fn nodal_w(model: &Model, st: &StaticState) -> Vec<f64> {
    (0..model.layout.node_dofs.len())
        .map(|i| model.layout.node_w(&st.track.u, i))
        .collect()
}

/// Each wheel's position, contact force and rail deflection every step, and
/// (optionally) the ballast force of the void under one sleeper.
#[derive(Default)]
struct History {
    x_m: Vec<Vec<f64>>,
    force_n: Vec<Vec<f64>>,
    rail_w_m: Vec<Vec<f64>>,
    watch_sleeper_m: Option<f64>,
    constraint_force_n: Vec<f64>,
}

impl Observer for History {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        if self.force_n.is_empty() {
            self.x_m = vec![Vec::new(); v.wheels.len()];
            self.force_n = vec![Vec::new(); v.wheels.len()];
            self.rail_w_m = vec![Vec::new(); v.wheels.len()];
        }
        for (i, w) in v.wheels.iter().enumerate() {
            self.x_m[i].push(w.x_m);
            self.force_n[i].push(w.force_n);
            self.rail_w_m[i].push(w.rail_w_m);
        }
        if let Some(x) = self.watch_sleeper_m {
            let i = v
                .layout
                .sleepers
                .iter()
                .position(|s| (s.x_m - x).abs() < 1e-6)
                .ok_or("watched sleeper not on the simulated rail")?;
            self.constraint_force_n.push(v.track.constraint_force_n[i]);
        }
        Ok(())
    }
}

fn run(s: &Scenario, watch_sleeper_m: Option<f64>) -> (Model, Summary, History) {
    let model = Model::build(s).unwrap();
    let mut summary = SummaryObserver::new();
    let mut history = History {
        watch_sleeper_m,
        ..History::default()
    };
    let outcome = simulate(&model, &mut [&mut summary, &mut history], None).unwrap();
    assert_eq!(outcome.status, RunStatus::Complete);
    (model, summary.summary, history)
}

// ------------------------------------------- an independent dense assembly

/// Euler-Bernoulli beam element stiffness `EI/l^3 [12 6l -12 6l; ...]`,
/// DOFs `[w1, theta1, w2, theta2]`.
fn beam_element(ei: f64, l: f64) -> [[f64; 4]; 4] {
    let c = ei / l.powi(3);
    let (a, b, d, e) = (12.0 * c, 6.0 * l * c, 4.0 * l * l * c, 2.0 * l * l * c);
    [[a, b, -a, b], [b, d, -b, e], [-a, -b, a, -b], [b, e, -b, d]]
}

/// Consistent Winkler foundation matrix `k l/420 [156 22l 54 -13l; ...]`.
fn foundation_element(k: f64, l: f64) -> [[f64; 4]; 4] {
    let c = k * l / 420.0;
    let l2 = l * l;
    [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
    ]
}

/// Hermite cubic shape functions at `xi = x/l` in `[0, 1]`.
fn hermite(xi: f64, l: f64) -> [f64; 4] {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    [
        1.0 - 3.0 * x2 + 2.0 * x3,
        l * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        l * (x3 - x2),
    ]
}

#[derive(Clone, Copy, Debug)]
struct DenseSleeper {
    node: usize,
    kp: f64,
    kb: f64,
    /// A void of this depth under the sleeper (None: bonded ballast).
    gap_m: Option<f64>,
}

/// A rail with free ends on nodes `0..=elements`: DOFs `2 i` (w) and `2 i + 1`
/// (theta) per node, then one per sleeper; a foundation per element; pads
/// from rail node to sleeper, ballast from sleeper to ground.
struct DenseTrack {
    l: f64,
    elements: usize,
    ei: Vec<f64>,
    kf: Vec<f64>,
    sleepers: Vec<DenseSleeper>,
}

impl DenseTrack {
    fn new(length_m: f64, l: f64, ei: f64) -> Self {
        let elements = (length_m / l).round() as usize;
        Self {
            l,
            elements,
            ei: vec![ei; elements],
            kf: vec![0.0; elements],
            sleepers: Vec::new(),
        }
    }

    /// Table 1 sleepers every `step` nodes from node `first`.
    fn with_sleepers(mut self, first: usize, step: usize, kp: f64, kb: f64) -> Self {
        let mut node = first;
        while node <= self.elements {
            self.sleepers.push(DenseSleeper {
                node,
                kp,
                kb,
                gap_m: None,
            });
            node += step;
        }
        self
    }

    fn sleeper_dof(&self, j: usize) -> usize {
        2 * (self.elements + 1) + j
    }

    /// Solves `K u = f` for point loads `(x_m, P)`, the voids closed where
    /// `closed[j]` (the ballast `k_b (u_s - gap)`: `k_b` on the diagonal,
    /// `k_b gap` on the load) and open elsewhere.
    fn solve(&self, loads: &[(f64, f64)], closed: &[bool]) -> DVector<f64> {
        let n = self.sleeper_dof(self.sleepers.len());
        let mut k = DMatrix::<f64>::zeros(n, n);
        let mut f = DVector::<f64>::zeros(n);
        for e in 0..self.elements {
            let kb = beam_element(self.ei[e], self.l);
            let kf = foundation_element(self.kf[e], self.l);
            for a in 0..4 {
                for b in 0..4 {
                    k[(2 * e + a, 2 * e + b)] += kb[a][b] + kf[a][b];
                }
            }
        }
        for (j, s) in self.sleepers.iter().enumerate() {
            let (w, d) = (2 * s.node, self.sleeper_dof(j));
            k[(w, w)] += s.kp;
            k[(d, d)] += s.kp;
            k[(w, d)] -= s.kp;
            k[(d, w)] -= s.kp;
            match s.gap_m {
                None => k[(d, d)] += s.kb,
                Some(g) if closed[j] => {
                    k[(d, d)] += s.kb;
                    f[d] += s.kb * g;
                }
                Some(_) => {}
            }
        }
        for &(x, p) in loads {
            let (e, xi) = self.locate(x);
            for (a, nv) in hermite(xi, self.l).iter().enumerate() {
                f[2 * e + a] += p * nv;
            }
        }
        k.lu().solve(&f).expect("dense track system is singular")
    }

    fn locate(&self, x: f64) -> (usize, f64) {
        let e = ((x / self.l).floor() as usize).min(self.elements - 1);
        (e, ((x - e as f64 * self.l) / self.l).clamp(0.0, 1.0))
    }

    fn deflection_at(&self, u: &DVector<f64>, x: f64) -> f64 {
        let (e, xi) = self.locate(x);
        hermite(xi, self.l)
            .iter()
            .enumerate()
            .map(|(a, nv)| nv * u[2 * e + a])
            .sum()
    }

    fn ballast_force(&self, u: &DVector<f64>, j: usize, closed: &[bool]) -> f64 {
        let s = &self.sleepers[j];
        let us = u[self.sleeper_dof(j)];
        match s.gap_m {
            None => s.kb * us,
            Some(g) if closed[j] => s.kb * (us - g),
            Some(_) => 0.0,
        }
    }
}

// ------------------------------------------------- 1. two foundations

/// The beam on two Winkler foundations, `k1` for `s < 0` and `k2` for
/// `s > 0`, with a downward point load `P` at the junction `s = 0` (`w`
/// positive downward): `EI w'''' + k w = P delta(s)`. Decaying solutions
/// `w1 = e^{b1 s} (A1 cos b1 s + B1 sin b1 s)` (s < 0) and
/// `w2 = e^{-b2 s} (A2 cos b2 s + B2 sin b2 s)` (s > 0). Writing
/// `w = Re[(A - iB) e^{lambda s}]` with `lambda1 = b1 (1 + i)`,
/// `lambda2 = b2 (-1 + i)`, the n-th derivative at 0 is `Re[(A - iB) lambda^n]`:
///   w1: A1, b1 (A1 + B1), 2 b1^2 B1, b1^3 (-2 A1 + 2 B1)
///   w2: A2, b2 (-A2 + B2), -2 b2^2 B2, b2^3 (2 A2 + 2 B2).
/// Matching: w, w', EI w'' continuous; integrating the equation across 0,
/// `EI (w2''' - w1''') = P`. Returns `[A1, B1, A2, B2]` and `(b1, b2)`.
fn two_foundations(p: f64, ei: f64, k1: f64, k2: f64) -> ([f64; 4], (f64, f64)) {
    let (b1, b2) = (beta(k1, ei), beta(k2, ei));
    #[rustfmt::skip]
    let m = Matrix4::new(
        1.0,               0.0,               -1.0,             0.0,
        b1,                b1,                b2,               -b2,
        0.0,               2.0 * b1 * b1,     0.0,              2.0 * b2 * b2,
        2.0 * b1.powi(3),  -2.0 * b1.powi(3), 2.0 * b2.powi(3), 2.0 * b2.powi(3),
    );
    let rhs = Vector4::new(0.0, 0.0, 0.0, p / ei);
    let c = m
        .lu()
        .solve(&rhs)
        .expect("the matching conditions are regular");
    ([c[0], c[1], c[2], c[3]], (b1, b2))
}

fn two_foundations_w(c: &[f64; 4], (b1, b2): (f64, f64), s: f64) -> f64 {
    if s < 0.0 {
        (b1 * s).exp() * (c[0] * (b1 * s).cos() + c[1] * (b1 * s).sin())
    } else {
        (-b2 * s).exp() * (c[2] * (b2 * s).cos() + c[3] * (b2 * s).sin())
    }
}

#[test]
fn a_load_at_the_junction_of_two_foundations_matches_the_closed_form() {
    let (p, k1, k2, x0) = (100e3, 20e6, 200e6, 60.0);
    let mut s = moving_forces(120.0, 0.1, &[(0.0, p / 1e3)], x0);
    s.track.support.modulus_mpa = k1 / 1e6;
    s.track.support.sections = vec![SupportSection {
        from_m: x0,
        to_m: 120.0,
        modulus_mpa: k2 / 1e6,
        damping_kns_per_m2: None,
        kind: None,
    }];
    let ei = ei_of(&s);

    // the closed form reduces to Hetényi's beam for k1 = k2: A1 = A2 = P b/(2k),
    // B2 = -B1 = A (w = A e^{-b|s|}(cos bs + sin b|s|)); to 1e-12 relative
    let k = 62.3e6;
    let (c, _) = two_foundations(p, ei, k, k);
    let h = hetenyi(p, k, ei);
    for (got, want) in [(c[0], h), (c[2], h), (c[1], -h), (c[3], h)] {
        assert!(rel(got, want) < 1e-12, "uniform case: {c:?}, Hetényi {h:e}");
    }

    let (c, b) = two_foundations(p, ei, k1, k2);
    let (model, st) = statics(&s);
    let w = nodal_w(&model, &st);
    let peak = two_foundations_w(&c, b, 0.0);
    // sanity: between the two foundations' own Hetényi values
    assert!(peak < hetenyi(p, k1, ei) && peak > hetenyi(p, k2, ei));
    // tolerance: 1 % of the peak closed-form deflection at every node within ±8 m
    let mut worst = 0.0f64;
    let j0 = (x0 / 0.1).round() as usize;
    for (j, wj) in w.iter().enumerate().take(j0 + 81).skip(j0 - 80) {
        let sx = j as f64 * 0.1 - x0;
        let want = two_foundations_w(&c, b, sx);
        worst = worst.max((wj - want).abs() / peak);
    }
    eprintln!(
        "two foundations: peak {:.6e} m (FE {:.6e} m); worst nodal error {worst:.2e} of the peak",
        peak, w[j0]
    );
    assert!(worst <= 0.01, "worst nodal error {worst:.3e} of the peak");
}

// ------------------------------------------------------------- 2. ramp

/// The deflection under the wheel, each step, as it passes.
#[derive(Default)]
struct UnderWheel(Vec<(f64, f64)>);

impl Observer for UnderWheel {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        self.0.push((v.wheels[0].x_m, v.wheels[0].rail_w_m));
        Ok(())
    }
}

#[test]
fn a_slow_load_over_a_ramp_follows_the_local_hetenyi_value() {
    // 40 MPa up to 80 m, a linear ramp to 250 MPa at 180 m, 250 MPa beyond
    let (p, ka, kb, from, to) = (100e3, 40e6, 250e6, 80.0, 180.0);
    let mut s = moving_forces(280.0, 0.1, &[(0.0, p / 1e3)], from + 2.0);
    s.vehicle.end_m = to - 2.0;
    s.vehicle.speed_kmh = 15.0;
    s.solver.dt_s = 1e-3;
    s.track.support.modulus_mpa = ka / 1e6;
    s.track.support.ramps = vec![SupportRamp {
        from_m: from,
        to_m: to,
        from_modulus_mpa: ka / 1e6,
        to_modulus_mpa: kb / 1e6,
        damping_kns_per_m2: None,
    }];
    s.track.support.sections = vec![SupportSection {
        from_m: to,
        to_m: 280.0,
        modulus_mpa: kb / 1e6,
        damping_kns_per_m2: None,
        kind: None,
    }];
    let ei = ei_of(&s);
    let model = Model::build(&s).unwrap();
    let mut under = UnderWheel::default();
    let outcome = simulate(&model, &mut [&mut under], None).unwrap();
    assert_eq!(outcome.status, RunStatus::Complete);
    // compare 6 m inside the ramp's ends (6.7 decay lengths 1/beta at 40 MPa)
    let (mut worst, mut at, mut n) = (0.0f64, 0.0, 0);
    for &(x, w) in &under.0 {
        if !(from + 6.0..=to - 6.0).contains(&x) {
            continue;
        }
        let k = ka + (kb - ka) * (x - from) / (to - from);
        let e = rel(w, hetenyi(p, k, ei));
        n += 1;
        if e > worst {
            (worst, at) = (e, x);
        }
    }
    eprintln!(
        "ramp: {n} steps compared, worst {worst:.2e} of the local Hetényi value at {at:.2} m"
    );
    assert!(n > 10_000, "only {n} steps inside the ramp");
    // tolerance: 2 % of the local Hetényi value P b(x)/(2 k(x))
    assert!(worst <= 0.02, "worst {worst:.3e} at {at} m");
}

// ------------------------------------------------------------- 3. voids

/// A quarter car over a 30 m discrete track, its wheel from `start_m` to
/// `end_m`, a 0.5 mm V dip at `dip_m` to shake it.
fn quarter_car_discrete(start_m: f64, end_m: f64, dip_m: f64) -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = 30.0;
    s.track.element_length_m = 0.1;
    s.track.support.kind = SupportKind::Discrete;
    s.track.axial.temperature_change_c = None;
    s.track.axial.force_kn = Some(0.0);
    s.probes.clear();
    s.solver.window = Window::Off;
    s.vehicle.kind = VehicleKind::QuarterCar;
    s.vehicle.speed_kmh = 100.0;
    s.vehicle.start_m = start_m;
    s.vehicle.end_m = end_m;
    s.irregularity = vec![Irregularity::VDip {
        x_m: dip_m,
        depth_mm: 0.5,
        length_m: 1.0,
    }];
    s
}

#[test]
fn a_void_of_zero_depth_under_a_compressed_sleeper_is_the_bonded_sleeper() {
    // The wheel starts 0.45 m before the sleeper at 15.3 m and ends 0.45 m
    // after it: the sleeper is never more than 0.45 m from the load, well
    // inside the compressed part of the bowl (uplift starts near 3 pi/(4 beta)
    // = 1.9 m), so the zero-depth void stays closed (asserted below: no
    // opening, its force positive at every step) and its law equals the
    // bonded ballast.
    let xs = 15.3;
    let bonded = quarter_car_discrete(xs - 0.45, xs + 0.45, xs);
    let mut void0 = bonded.clone();
    void0.track.support.sleepers = vec![void_at(xs, 0.0)];
    let (_, a, _) = run(&bonded, None);
    let (_, b, hb) = run(&void0, Some(xs));
    assert_eq!(b.void_openings, 0, "the zero-depth void opened");
    let min_void = hb
        .constraint_force_n
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    assert!(min_void > 0.0, "void force went down to {min_void} N");
    let dw = rel(b.max_rail_deflection_mm, a.max_rail_deflection_mm);
    let df = rel(b.max_contact_force_kn, a.max_contact_force_kn);
    eprintln!(
        "void 0 vs bonded: peak deflection {dw:.2e}, peak force {df:.2e} relative; void force >= {min_void:.0} N; {} steps",
        a.steps
    );
    // tolerance: the peaks equal to 1e-9 relative
    assert!(
        dw <= 1e-9 && df <= 1e-9,
        "deflection {dw:.3e}, force {df:.3e}"
    );
    assert!(
        a.max_contact_force_kn > 1.02 * a.static_wheel_load_kn,
        "the dip should shake the wheel"
    );
}

#[test]
fn a_void_deeper_than_any_displacement_is_a_sleeper_without_ballast() {
    let xs = 15.3;
    let mut deep = quarter_car_discrete(xs - 3.0, xs + 3.0, xs);
    deep.track.support.sleepers = vec![void_at(xs, 50.0)];
    let mut none = quarter_car_discrete(xs - 3.0, xs + 3.0, xs);
    none.track.support.sleepers = vec![SleeperRange {
        from_m: xs,
        to_m: xs,
        ballast_stiffness_mn_per_m: Some(0.0),
        ballast_damping_kns_per_m: Some(0.0),
        ..SleeperRange::default()
    }];
    let (model, a, ha) = run(&none, None);
    let (_, b, hb) = run(&deep, Some(xs));
    // the comparison can tell: the hanging sleeper deflects the rail more than
    // the bonded one does
    let (_, bonded, _) = run(&quarter_car_discrete(xs - 3.0, xs + 3.0, xs), None);
    assert!(
        b.max_rail_deflection_mm > 1.05 * bonded.max_rail_deflection_mm,
        "hanging {} mm, bonded {} mm",
        b.max_rail_deflection_mm,
        bonded.max_rail_deflection_mm
    );
    assert_eq!(b.void_closings, 0);
    assert!(hb.constraint_force_n.iter().all(|&f| f == 0.0));
    let dw = rel(b.max_rail_deflection_mm, a.max_rail_deflection_mm);
    let df = rel(b.max_contact_force_kn, a.max_contact_force_kn);
    let p0 = model.static_wheel_load_n();
    let dh = ha.force_n[0]
        .iter()
        .zip(&hb.force_n[0])
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / p0;
    eprintln!(
        "void 50 mm vs no ballast: peaks {dw:.2e} / {df:.2e} relative, force history {dh:.2e} of the static load"
    );
    // tolerances: peaks to 1e-9 relative, the force history to 1e-9 of the static load
    assert_eq!(ha.force_n[0].len(), hb.force_n[0].len());
    assert!(
        dw <= 1e-9 && df <= 1e-9,
        "deflection {dw:.3e}, force {df:.3e}"
    );
    assert!(
        dh <= 1e-9,
        "force history differs by {dh:.3e} of the static load"
    );
}

#[test]
fn the_sleepers_and_a_closed_void_carry_the_wheel_loads() {
    // a bogie's two loads, the leading one over a sleeper with a 0.2 mm void;
    // free ends 30 m from the loads, so only the ballast carries them
    let xs = 30.3;
    let mut s = moving_forces(60.0, 0.1, &[(0.0, 100.0), (2.5, 90.0)], xs);
    discrete_undamped(&mut s);
    s.track.boundary = Boundary::Free;
    s.track.support.sleepers = vec![void_at(xs, 0.2)];
    let (model, st) = statics(&s);
    let iv = sleeper_index(&model, xs);
    let loads: f64 = st.wheels.iter().map(|w| w.force_n).sum();
    let carried: f64 = (0..model.layout.sleepers.len())
        .map(|i| ballast_force(&model, &st, i))
        .sum();
    let fv = ballast_force(&model, &st, iv);
    let ws = st.track.u[model.layout.sleepers[iv].dof];
    let e = rel(carried, loads);
    eprintln!(
        "sum of ballast forces {carried:.6} N, wheel loads {loads:.6} N: {e:.2e}; void force {fv:.1} N at w_s {:.4} mm",
        ws * 1e3
    );
    assert!((loads - 190e3).abs() < 1e-6);
    assert!(fv > 0.0 && ws > 0.2e-3, "the void should be closed");
    // the closed void's force is its spring k_b (w_s - gap)
    assert!(rel(fv, 46e6 * (ws - 0.2e-3)) < 1e-9);
    // tolerance: the sum of the support reactions equals the loads to 1e-9 relative
    assert!(
        e <= 1e-9,
        "support reactions {carried} N vs loads {loads} N"
    );
}

#[test]
fn static_redistribution_around_a_void_matches_a_dense_assembly() {
    // loads: 100 kN on the node of the sleeper at 15.3 m, 80 kN between nodes
    // (13.47 m, xi = 0.7); a void under the 15.3 m sleeper deep enough to stay
    // open (50 mm) or shallow enough to close (0.2 mm)
    let xs = 15.3;
    let forces = [(0.0, 100.0), (1.83, 80.0)];
    let loads: Vec<(f64, f64)> = forces.iter().map(|&(o, f)| (xs - o, f * 1e3)).collect();
    let mut worst = (0.0f64, 0.0f64);
    for (gap_mm, closes) in [(50.0, false), (0.2, true)] {
        let mut s = moving_forces(30.0, 0.1, &forces, xs);
        discrete_undamped(&mut s);
        s.track.boundary = Boundary::Free;
        s.track.support.sleepers = vec![void_at(xs, gap_mm)];
        let (model, st) = statics(&s);

        let mut dense = DenseTrack::new(30.0, 0.1, ei_of(&s)).with_sleepers(3, 6, 200e6, 46e6);
        let jv = dense.sleepers.iter().position(|d| d.node == 153).unwrap();
        dense.sleepers[jv].gap_m = Some(gap_mm * 1e-3);
        let mut closed = vec![false; dense.sleepers.len()];
        closed[jv] = closes;
        let u = dense.solve(&loads, &closed);
        let us = u[dense.sleeper_dof(jv)];
        // the assumed state of the void is the solved one
        assert_eq!(
            us > gap_mm * 1e-3,
            closes,
            "gap {gap_mm} mm: u_s = {us:e} m"
        );

        assert_eq!(model.layout.sleepers.len(), dense.sleepers.len());
        let fd: Vec<f64> = (0..dense.sleepers.len())
            .map(|j| dense.ballast_force(&u, j, &closed))
            .collect();
        let peak = fd.iter().cloned().fold(0.0, f64::max);
        let mut wf = 0.0f64;
        for (j, want) in fd.iter().enumerate() {
            assert_eq!(model.layout.sleepers[j].node, dense.sleepers[j].node);
            wf = wf.max((ballast_force(&model, &st, j) - want).abs() / peak);
        }
        let mut ww = 0.0f64;
        for (i, &(x, _)) in loads.iter().enumerate() {
            ww = ww.max(rel(st.wheels[i].rail_w_m, dense.deflection_at(&u, x)));
        }
        eprintln!(
            "void {gap_mm} mm ({}): ballast forces {wf:.2e} of the peak {peak:.0} N, deflection under the loads {ww:.2e}",
            if closes { "closed" } else { "open" }
        );
        worst = (worst.0.max(wf), worst.1.max(ww));
        // tolerance: 0.1 % (each sleeper's ballast force against the largest one;
        // the deflection under each load relative)
        assert!(
            wf <= 1e-3,
            "gap {gap_mm} mm: ballast forces differ by {wf:.3e}"
        );
        assert!(
            ww <= 1e-3,
            "gap {gap_mm} mm: deflections differ by {ww:.3e}"
        );
    }
    eprintln!(
        "dense assembly: worst {:.2e} (forces), {:.2e} (deflections)",
        worst.0, worst.1
    );
}

#[test]
fn a_moving_window_over_voids_matches_the_whole_track() {
    // the baseline car at 80 km/h over 40 m of a 501 m discrete line (0.3 m
    // elements) with voids of 0.3, 0.6 and 1 mm (closing under the wheels) and
    // 3 mm (never closing)
    let mut whole = Scenario::default();
    whole.track.length_m = 501.0;
    whole.track.element_length_m = 0.3;
    whole.track.support.kind = SupportKind::Discrete;
    whole.track.support.sleepers = vec![
        void_at(240.3, 0.3),
        void_at(245.1, 0.6),
        void_at(250.5, 1.0),
        void_at(255.3, 3.0),
    ];
    whole.probes.clear();
    whole.vehicle.speed_kmh = 80.0;
    whole.vehicle.start_m = 230.0;
    whole.vehicle.end_m = 270.0;
    whole.solver.window = Window::Off;
    let mut windowed = whole.clone();
    windowed.solver.window = Window::Auto;
    assert!(Model::build(&windowed).unwrap().window.is_some());
    let (_, a, _) = run(&whole, None);
    let (_, b, _) = run(&windowed, None);
    let dw = rel(b.max_rail_deflection_mm, a.max_rail_deflection_mm);
    let df = rel(b.max_contact_force_kn, a.max_contact_force_kn);
    eprintln!(
        "window vs whole over voids: deflection {dw:.2e}, force {df:.2e}; closings {} / {}, openings {} / {}",
        a.void_closings, b.void_closings, a.void_openings, b.void_openings
    );
    assert!(a.void_closings > 0, "no void closed");
    // tolerance: peaks within 0.5 %, the same number of void closings
    assert!(
        dw < 0.005 && df < 0.005,
        "deflection {dw:.3e}, force {df:.3e}"
    );
    assert_eq!(a.void_closings, b.void_closings);
}

// ------------------------------------------------------------- 4. joints

#[test]
fn a_joint_of_full_stiffness_without_dip_changes_nothing() {
    let plain = quarter_car_discrete(13.0, 17.0, 15.3);
    let mut joint = plain.clone();
    joint.track.joints = vec![RailJoint {
        x_m: 15.0,
        length_m: 0.2,
        bending_stiffness_factor: 1.0,
        dip_mm: 0.0,
        dip_length_m: 1.0,
    }];
    let (_, a, ha) = run(&plain, None);
    let (_, b, hb) = run(&joint, None);
    // tolerance: none, bit-identical
    assert_eq!(ha.force_n, hb.force_n);
    assert_eq!(ha.rail_w_m, hb.rail_w_m);
    assert_eq!(a.max_rail_deflection_mm, b.max_rail_deflection_mm);
    assert_eq!(a.max_contact_force_kn, b.max_contact_force_kn);
}

#[test]
fn the_static_deflection_at_a_soft_joint_matches_a_dense_assembly() {
    // a joint of a quarter of the rail's EI over 0.2 m at 15.0 m (elements
    // 149 and 150, whose middles lie in 14.9..15.1), loaded there; on
    // sleepers (the joint between two) and on a 62.3 MPa foundation
    let (x, p) = (15.0, 100e3);
    let mut worst = 0.0f64;
    for discrete in [true, false] {
        let mut s = moving_forces(30.0, 0.1, &[(0.0, p / 1e3)], x);
        if discrete {
            discrete_undamped(&mut s);
        }
        s.track.boundary = Boundary::Free;
        let ei = ei_of(&s);
        let mut dense = DenseTrack::new(30.0, 0.1, ei);
        dense = if discrete {
            dense.with_sleepers(3, 6, 200e6, 46e6)
        } else {
            dense.kf = vec![62.3e6; dense.elements];
            dense
        };
        let plain = dense.deflection_at(&dense.solve(&[(x, p)], &[]), x);
        dense.ei[149] *= 0.25;
        dense.ei[150] *= 0.25;
        let want = dense.deflection_at(&dense.solve(&[(x, p)], &[]), x);
        s.track.joints = vec![RailJoint {
            x_m: x,
            length_m: 0.2,
            bending_stiffness_factor: 0.25,
            dip_mm: 0.0,
            dip_length_m: 1.0,
        }];
        let (_, st) = statics(&s);
        let got = st.wheels[0].rail_w_m;
        let e = rel(got, want);
        eprintln!(
            "joint ({}): {got:.6e} m, dense {want:.6e} m ({:.2} % over the plain rail): {e:.2e}",
            if discrete { "sleepers" } else { "foundation" },
            100.0 * (want / plain - 1.0)
        );
        assert!(want > 1.01 * plain, "the soft joint should deflect more");
        worst = worst.max(e);
        // tolerance: 0.1 %
        assert!(e <= 1e-3, "joint deflection {got:e} m vs dense {want:e} m");
    }
    eprintln!("joint: worst {worst:.2e}");
}

// ------------------------------------------------------- 5. line data files

fn temp_file(name: &str, text: &str) -> String {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("railvti-nonuniform-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn a_modulus_file_is_the_same_line_as_its_ramps() {
    // 40 MPa, then ramps 40 -> 80 -> 100 -> 250 MPa through 100, 120, 150,
    // 200 m and 250 MPa to the end; the file gives the same points
    let forces = [(0.0, 100.0), (45.0, 100.0), (82.0, 100.0), (95.0, 100.0)];
    let mut ramps = moving_forces(300.0, 0.1, &forces, 199.95);
    ramps.track.support.modulus_mpa = 40.0;
    let points = [(100.0, 40.0), (120.0, 80.0), (150.0, 100.0), (200.0, 250.0)];
    ramps.track.support.ramps = points
        .windows(2)
        .map(|w| SupportRamp {
            from_m: w[0].0,
            to_m: w[1].0,
            from_modulus_mpa: w[0].1,
            to_modulus_mpa: w[1].1,
            damping_kns_per_m2: None,
        })
        .collect();
    ramps.track.support.sections = vec![SupportSection {
        from_m: 200.0,
        to_m: 300.0,
        modulus_mpa: 250.0,
        damping_kns_per_m2: None,
        kind: None,
    }];
    let mut text = String::from("# the ramps' points\nchainage_m,modulus_mpa\n");
    for (x, k) in points.iter().chain(&[(300.0, 250.0)]) {
        text.push_str(&format!("{x}, {k}\n"));
    }
    let mut file = ramps.clone();
    file.track.support.ramps.clear();
    file.track.support.sections.clear();
    file.track.support.modulus_csv = Some(temp_file("modulus.csv", &text));
    let (ma, a) = statics(&ramps);
    let (mb, b) = statics(&file);
    let (wa, wb) = (nodal_w(&ma, &a), nodal_w(&mb, &b));
    let peak = wa.iter().cloned().fold(0.0, f64::max);
    let worst = wa
        .iter()
        .zip(&wb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / peak;
    eprintln!("modulus file vs ramps: worst nodal difference {worst:.2e} of the peak");
    // the foundation under every element is the same
    for e in 0..ma.layout.elements {
        let x = (e as f64 + 0.5) * 0.1;
        assert_eq!(
            ma.support.foundation_at(x),
            mb.support.foundation_at(x),
            "at {x} m"
        );
    }
    // tolerance: the static deflection equal to 1e-12 relative to its peak
    assert!(worst <= 1e-12, "worst {worst:.3e}");
}

#[test]
fn a_sleeper_file_is_the_same_line_as_its_sleeper_ranges() {
    let xs = [15.3, 15.9, 16.5, 17.1, 17.7];
    // (void_mm, ballast MN/m); a negative void here is no void: `none` in the file
    let rows = [
        (0.5, 46.0),
        (-1.0, 20.0),
        (2.0, 30.0),
        (-1.0, 0.0),
        (0.1, 60.0),
    ];
    let forces = [(0.0, 100.0), (1.3, 100.0)];
    let mut ranges = moving_forces(30.0, 0.1, &forces, 16.5);
    discrete_undamped(&mut ranges);
    ranges.track.support.sleepers = xs
        .iter()
        .zip(rows)
        .map(|(&x, (void, kb))| SleeperRange {
            from_m: x,
            to_m: x,
            void_mm: (void >= 0.0).then_some(void),
            ballast_stiffness_mn_per_m: Some(kb),
            ..SleeperRange::default()
        })
        .collect();
    let mut text = String::from("chainage_m,void_mm,ballast_stiffness_mn_per_m\n");
    for (&x, (void, kb)) in xs.iter().zip(rows) {
        // a little off the sleepers, within half an element (the rule of the
        // ranges); no void: `none`
        let void = if void >= 0.0 {
            void.to_string()
        } else {
            "none".into()
        };
        text.push_str(&format!("{},{void},{kb}\n", x + 0.02));
    }
    let mut file = ranges.clone();
    file.track.support.sleepers.clear();
    file.track.support.sleepers_csv = Some(temp_file("sleepers.csv", &text));
    let (ma, a) = statics(&ranges);
    let (mb, b) = statics(&file);
    // the same sleepers, value by value; the file's rows off the sleepers said
    assert_eq!(ma.support.foundation, mb.support.foundation);
    assert_eq!(ma.support.sleepers, mb.support.sleepers);
    assert!(ma.support.notes.is_empty(), "{:?}", ma.support.notes);
    assert_eq!(mb.support.notes.len(), 1, "{:?}", mb.support.notes);
    assert!(
        mb.support.notes[0].contains("5 of its rows are off a sleeper's chainage"),
        "{:?}",
        mb.support.notes
    );
    let line = ma.support.sleepers.as_ref().unwrap();
    let p = &line.props[25];
    assert_eq!(
        (p.void_m, p.ballast_stiffness_n_per_m),
        (Some(0.5e-3), 46e6)
    );
    let p = &line.props[28];
    assert_eq!((p.void_m, p.ballast_stiffness_n_per_m), (None, 0.0));
    // and the same static state (tolerance: bit-identical)
    assert_eq!(a.track.u, b.track.u);
    assert_eq!(a.track.constraint_force_n, b.track.constraint_force_n);
    assert!(
        a.track.constraint_force_n.iter().any(|&f| f > 0.0),
        "some void should close"
    );
}

// ------------------------------------------------------------ 6. mixed kinds

#[test]
fn a_discrete_line_with_a_continuous_section_is_each_kind_deep_inside() {
    // sleepers, a 250 MPa foundation from 60 to 120 m, sleepers; a load deep
    // inside each part (30, 90, 150 m: 30 m from any change)
    let forces = [(0.0, 100.0), (60.0, 100.0), (120.0, 100.0)];
    let mut mixed = moving_forces(180.0, 0.1, &forces, 150.0);
    discrete_undamped(&mut mixed);
    mixed.track.support.sections = vec![SupportSection {
        from_m: 60.0,
        to_m: 120.0,
        modulus_mpa: 250.0,
        damping_kns_per_m2: None,
        kind: None,
    }];
    let mut sleepers = mixed.clone();
    sleepers.track.support.sections.clear();
    let mut slab = moving_forces(180.0, 0.1, &forces, 150.0);
    slab.track.support.modulus_mpa = 250.0;
    let (mm, m) = statics(&mixed);
    let (ms, s) = statics(&sleepers);
    let (mc, c) = statics(&slab);
    // no sleeper carries the rail in the continuous section
    let line = mm.support.sleepers.as_ref().unwrap();
    for (node, p) in line.nodes().zip(&line.props) {
        let x = node as f64 * 0.1;
        assert_eq!(p.present, !(60.0..120.0).contains(&x), "sleeper at {x} m");
    }
    let (wm, ws, wc) = (nodal_w(&mm, &m), nodal_w(&ms, &s), nodal_w(&mc, &c));
    let mut worst = 0.0f64;
    for (wheel, reference) in [(0, &ws), (1, &wc), (2, &ws)] {
        let x = m.wheels[wheel].x_m;
        let want = if wheel == 1 { &c } else { &s };
        let e = rel(m.wheels[wheel].rail_w_m, want.wheels[wheel].rail_w_m);
        let j0 = (x / 0.1).round() as usize;
        let peak = reference[j0];
        let profile = (j0 - 100..=j0 + 100)
            .map(|j| (wm[j] - reference[j]).abs() / peak)
            .fold(0.0, f64::max);
        eprintln!("mixed line at {x} m: under the load {e:.2e}, ±10 m profile {profile:.2e}");
        worst = worst.max(e).max(profile);
    }
    // tolerance: 1e-6 relative (the profile against its peak)
    assert!(worst <= 1e-6, "worst {worst:.3e}");
}

/// A line whose first sleeper lies several spacings in (or a discrete
/// section far along a continuous line): the moving window's bays start
/// before it, and every bay's sleeper slot must exist (empty before the first
/// sleeper), or the window's matrices are singular. The window's static start
/// equals the whole track's under every wheel (1e-9 relative).
#[test]
fn a_window_starts_on_a_line_whose_first_sleeper_is_far_in() {
    use railvti_core::scenario::{SupportKind, SupportSection, Window};
    let mut cases = Vec::new();
    let mut late = Scenario::default();
    late.track.length_m = 1200.0;
    late.track.support.kind = SupportKind::Discrete;
    late.track.support.first_sleeper_m = 5.1;
    late.vehicle.start_m = 40.0;
    late.vehicle.end_m = 40.1;
    late.probes.clear();
    cases.push(late);
    let mut section = Scenario::default();
    section.track.length_m = 1200.0;
    section.track.support.first_sleeper_m = 600.3;
    section.track.support.sections = vec![SupportSection {
        from_m: 600.0,
        to_m: 700.0,
        modulus_mpa: 0.0,
        damping_kns_per_m2: None,
        kind: Some(SupportKind::Discrete),
    }];
    section.vehicle.start_m = 650.0;
    section.vehicle.end_m = 650.1;
    section.probes.clear();
    cases.push(section);
    for (i, mut s) in cases.into_iter().enumerate() {
        s.solver.window = Window::Auto;
        let windowed = Model::build(&s).unwrap();
        assert!(windowed.window.is_some(), "case {i}: a window");
        let a = railvti_core::solver::statics::static_equilibrium(&windowed, windowed.start_m)
            .unwrap_or_else(|e| panic!("case {i}: {e}"));
        railvti_core::solver::integrator::Integrator::new(&windowed)
            .unwrap_or_else(|e| panic!("case {i}: {e}"));
        s.solver.window = Window::Off;
        let whole = Model::build(&s).unwrap();
        let b = railvti_core::solver::statics::static_equilibrium(&whole, whole.start_m).unwrap();
        for (wa, wb) in a.wheels.iter().zip(&b.wheels) {
            let err = (wa.rail_w_m - wb.rail_w_m).abs() / wb.rail_w_m.abs();
            assert!(err < 1e-9, "case {i}: {} vs {} m", wa.rail_w_m, wb.rail_w_m);
        }
    }
}

/// The static active set settles over a 110 m stretch of 0.5 mm voids under
/// the car (where starting from open voids left the rail afloat), and with
/// voids of depth 0 under every sleeper: there the sleepers lifted between
/// and beside the wheels let go (no tension), so the rail deflects more than
/// on the bonded track, never less, and every void is on the side of its gap
/// that its state says (the complementarity the active set solves).
#[test]
fn the_static_start_settles_over_long_stretches_of_voids() {
    use railvti_core::scenario::{SleeperRange, SupportKind, Window};
    let base = || {
        let mut s = Scenario::default();
        s.track.length_m = 120.0;
        s.track.support.kind = SupportKind::Discrete;
        s.solver.window = Window::Off;
        s.vehicle.start_m = 70.0;
        s.vehicle.end_m = 70.1;
        s.probes.clear();
        s
    };
    let mut long = base();
    long.track.support.sleepers = vec![SleeperRange {
        from_m: 5.0,
        to_m: 115.0,
        void_mm: Some(0.5),
        ..SleeperRange::default()
    }];
    let model = Model::build(&long).unwrap();
    let st = railvti_core::solver::statics::static_equilibrium(&model, model.start_m)
        .expect("the active set settles");
    assert!(st.track.constraint_force_n.iter().any(|&f| f > 0.0));
    assert!(st.track.constraint_force_n.contains(&0.0));
    let mut zero = base();
    zero.track.support.sleepers = vec![SleeperRange {
        from_m: 0.0,
        to_m: 120.0,
        void_mm: Some(0.0),
        ..SleeperRange::default()
    }];
    let bonded = base();
    let statics = |s: &Scenario| {
        let m = Model::build(s).unwrap();
        let st = railvti_core::solver::statics::static_equilibrium(&m, m.start_m).expect("settles");
        (m, st)
    };
    let (mz, sz) = statics(&zero);
    let (_, sb) = statics(&bonded);
    for (x, y) in sz.wheels.iter().zip(&sb.wheels) {
        assert!(
            x.rail_w_m >= y.rail_w_m * (1.0 - 1e-12),
            "{} vs {}",
            x.rail_w_m,
            y.rail_w_m
        );
        assert!(
            x.rail_w_m <= 1.2 * y.rail_w_m,
            "{} vs {}",
            x.rail_w_m,
            y.rail_w_m
        );
    }
    let mut open = 0;
    for (i, s) in mz.layout.sleepers.iter().enumerate() {
        let (w, f) = (sz.track.u[s.dof], sz.track.constraint_force_n[i]);
        if f > 0.0 {
            assert!(w > 0.0, "sleeper {i}: closed at w = {w}");
        } else {
            open += 1;
            assert!(w <= 0.0, "sleeper {i}: open at w = {w}");
        }
    }
    assert!(open > 0);
}
