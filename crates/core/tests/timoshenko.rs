//! The Timoshenko rail element (issue 15, item 1) against closed forms: the
//! natural frequencies of a simply supported Timoshenko beam on a Winkler
//! foundation, bending plus shear deflection in statics (exact), and the
//! Euler-Bernoulli results when the shear stiffness is very large.

use nalgebra::{DMatrix, DVector};
use railvti_core::model::Model;
use railvti_core::model::rail::{RailBeam, RailElement};
use railvti_core::scenario::{
    BeamTheory, Boundary, Irregularity, MovingForce, Scenario, VehicleKind, Window,
};

use crate::common;
use common::{lowest_omegas, peaks};

/// The default rail's section: E, I, A, rho, kappa, nu.
const E: f64 = 210e9;
const I: f64 = 3055e-8;
const A: f64 = 76.9e-4;
const RHO: f64 = 7850.0;
const KAPPA: f64 = 0.4;
const NU: f64 = 0.3;

fn shear_stiffness() -> f64 {
    KAPPA * E / (2.0 * (1.0 + NU)) * A
}

/// A pinned track of `length_m` on `modulus_mpa`, one small moving force.
fn track(beam: BeamTheory, length_m: f64, element_m: f64, modulus_mpa: f64) -> Scenario {
    let mut s = Scenario::default();
    s.track.rail.beam = beam;
    s.track.length_m = length_m;
    s.track.element_length_m = element_m;
    s.track.boundary = Boundary::Pinned;
    s.track.support.modulus_mpa = modulus_mpa;
    s.track.axial.force_kn = Some(0.0);
    s.track.damping.alpha_per_s = 0.0;
    s.track.damping.beta_s = 0.0;
    s.solver.window = Window::Off;
    s.probes.clear();
    s.vehicle.kind = VehicleKind::MovingForces;
    s.vehicle.forces = vec![MovingForce {
        offset_m: 0.0,
        force_kn: 10.0,
    }];
    s.vehicle.start_m = 0.5 * length_m;
    s.vehicle.end_m = 0.5 * length_m + 0.01;
    s
}

/// The bending (lower) root of the Timoshenko beam on a Winkler foundation
/// `k_f` for the simply supported mode of wavenumber `q`: with
/// `w = W sin(qx)`, `theta = T cos(qx)`, the equations
/// `rho A w'' .. = kappa G A (w'' - theta') - k_f w` and
/// `rho I theta'' .. = EI theta'' + kappa G A (w' - theta)` give
/// `(kGA q^2 + k_f - rho A w^2)(EI q^2 + kGA - rho I w^2) = (kGA q)^2`.
fn timoshenko_omega(q: f64, k_f: f64, kga: f64) -> f64 {
    let (ra, ri) = (RHO * A, RHO * I);
    let (aa, bb, cc) = (kga * q * q + k_f, E * I * q * q + kga, kga * q);
    // ra ri W^2 - (ra bb + ri aa) W + (aa bb - cc^2) = 0, W = w^2
    let (a2, a1, a0) = (ra * ri, -(ra * bb + ri * aa), aa * bb - cc * cc);
    let disc = (a1 * a1 - 4.0 * a2 * a0).sqrt();
    // the smaller root, in the cancellation-free form
    let w2 = 2.0 * a0 / (-a1 + disc);
    w2.sqrt()
}

#[test]
fn the_first_five_frequencies_of_a_simply_supported_timoshenko_beam() {
    // a 3 m pinned beam on 10 MPa: modes 1-5 have wavelengths 6 m down to
    // 1.2 m, where shear and rotary inertia lower the frequency by several %
    let (length, k_f) = (3.0, 10e6);
    let model = Model::build(&track(BeamTheory::Timoshenko, length, 0.02, 10.0)).unwrap();
    let omegas = lowest_omegas(&model, 5);
    for (i, w) in omegas.iter().enumerate() {
        let q = (i + 1) as f64 * std::f64::consts::PI / length;
        let exact = timoshenko_omega(q, k_f, shear_stiffness());
        let euler = ((E * I * q.powi(4) + k_f) / (RHO * A)).sqrt();
        let err = (w - exact).abs() / exact;
        eprintln!(
            "mode {}: {:.3} Hz vs {:.3} Hz closed form ({:.4} %); Euler-Bernoulli {:.3} Hz",
            i + 1,
            w / std::f64::consts::TAU,
            exact / std::f64::consts::TAU,
            100.0 * err,
            euler / std::f64::consts::TAU
        );
        // tolerance: 0.5 % (issue 15)
        assert!(err < 0.005, "mode {}: {w} vs {exact} rad/s", i + 1);
        // and the shear really matters from mode 3 on (more than 1 % below)
        if i >= 2 {
            assert!(exact < 0.99 * euler, "mode {}", i + 1);
        }
    }
}

/// Assembles the elements' bending stiffness of `n` elements of `l` into a
/// dense matrix (two DOFs per node) and solves it with the DOFs `fixed` removed
/// under `load` (DOF, force): the displacements.
fn solve_beam(
    beam: &RailBeam,
    n: usize,
    l: f64,
    fixed: &[usize],
    load: (usize, f64),
) -> DVector<f64> {
    let dofs = 2 * (n + 1);
    let mut k = DMatrix::zeros(dofs, dofs);
    let ke = beam.bending_stiffness(l);
    for e in 0..n {
        for a in 0..4 {
            for b in 0..4 {
                k[(2 * e + a, 2 * e + b)] += ke[a][b];
            }
        }
    }
    let free: Vec<usize> = (0..dofs).filter(|d| !fixed.contains(d)).collect();
    let kf = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let mut f = DVector::zeros(free.len());
    f[free.iter().position(|&d| d == load.0).unwrap()] = load.1;
    let uf = kf.lu().solve(&f).unwrap();
    let mut u = DVector::zeros(dofs);
    for (i, &d) in free.iter().enumerate() {
        u[d] = uf[i];
    }
    u
}

#[test]
fn a_point_load_deflects_by_bending_plus_shear_exactly() {
    let s = track(BeamTheory::Timoshenko, 3.0, 0.1, 10.0);
    let model = Model::build(&s).unwrap();
    let beam = model.layout.element;
    assert!(matches!(beam, RailBeam::Timoshenko(_)));
    let (ei, kga, p) = (E * I, shear_stiffness(), 1e5);
    for n in [1usize, 3, 10] {
        // cantilever of length L, clamped at node 0, tip load P
        let len = 1.2;
        let u = solve_beam(&beam, n, len / n as f64, &[0, 1], (2 * n, p));
        let exact = p * len.powi(3) / (3.0 * ei) + p * len / kga;
        let err = (u[2 * n] - exact).abs() / exact;
        eprintln!(
            "cantilever, {n} elements: {:.12e} vs {exact:.12e} m ({err:.1e})",
            u[2 * n]
        );
        // tolerance: 1e-9 (the element is exact in statics)
        assert!(err < 1e-9, "cantilever with {n} elements: {err:e}");
        // simply supported span of 2 L with the load in the middle (node n of 2n)
        let span = 2.0 * len;
        let u = solve_beam(&beam, 2 * n, len / n as f64, &[0, 4 * n], (2 * n, p));
        let exact = p * span.powi(3) / (48.0 * ei) + p * span / (4.0 * kga);
        let err = (u[2 * n] - exact).abs() / exact;
        assert!(err < 1e-9, "simply supported, {} elements: {err:e}", 2 * n);
    }
}

#[test]
fn a_very_stiff_shear_gives_the_euler_bernoulli_results() {
    // tolerance 0.1 % (issue 15): the paper baseline car over a 2 mm dip, on
    // continuous and on discrete support, and a static load on 10 and 200 MPa
    let stiff = |mut s: Scenario| {
        s.track.rail.beam = BeamTheory::Timoshenko;
        s.track.rail.shear_modulus_pa = Some(1e18);
        s.track.rail.rotary_inertia = false;
        s
    };
    for discrete in [false, true] {
        let mut s = Scenario::default();
        if discrete {
            s.track.support.kind = railvti_core::scenario::SupportKind::Discrete;
        }
        s.irregularity.push(Irregularity::VDip {
            x_m: 30.0,
            depth_mm: 2.0,
            length_m: 1.0,
        });
        let (w0, f0) = peaks(&s);
        let (w1, f1) = peaks(&stiff(s));
        let (ew, ef) = ((w1 - w0).abs() / w0, (f1 - f0).abs() / f0);
        eprintln!(
            "discrete {discrete}: deflection {w0:.6} -> {w1:.6} mm ({ew:.2e}), force {f0:.4} -> {f1:.4} kN ({ef:.2e})"
        );
        assert!(
            ew < 1e-3 && ef < 1e-3,
            "discrete {discrete}: {ew:e}, {ef:e}"
        );
    }
    for modulus in [10.0, 200.0] {
        let s = track(BeamTheory::EulerBernoulli, 60.0, 0.1, modulus);
        let eb =
            railvti_core::solver::statics::static_equilibrium(&Model::build(&s).unwrap(), 30.0)
                .unwrap()
                .wheels[0]
                .rail_w_m;
        let t = stiff(s);
        let ti =
            railvti_core::solver::statics::static_equilibrium(&Model::build(&t).unwrap(), 30.0)
                .unwrap()
                .wheels[0]
                .rail_w_m;
        let err = (ti - eb).abs() / eb;
        eprintln!("static on {modulus} MPa: {eb:.9e} vs {ti:.9e} m ({err:.2e})");
        assert!(err < 1e-3, "{modulus} MPa: {err:e}");
    }
}

#[test]
fn a_static_load_on_a_winkler_foundation_matches_the_timoshenko_fourier_integral() {
    // w(0) = (P / pi) int_0^inf dq / (k + EI q^4 / (1 + EI q^2 / kGA)): the
    // transform of the Timoshenko beam on a Winkler foundation under a point
    // load; split as [f - 1/(k + kGA q^2)] (decays like q^-4, Simpson to
    // q = 400 /m) plus int dq / (k + kGA q^2) = pi / (2 sqrt(k kGA)).
    // Tolerance 0.5 %; shear adds about 10 % on 200 MPa, which the test
    // also shows against Hetényi's Euler-Bernoulli value.
    let (ei, kga, p) = (E * I, shear_stiffness(), 10e3);
    for modulus in [20.0, 200.0] {
        let k = modulus * 1e6;
        let f = |q: f64| {
            1.0 / (k + ei * q.powi(4) / (1.0 + ei * q * q / kga)) - 1.0 / (k + kga * q * q)
        };
        let (top, n) = (400.0, 400_000);
        let h = top / n as f64;
        let mut sum = f(0.0) + f(top);
        for i in 1..n {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
        }
        let integral = sum * h / 3.0 + std::f64::consts::PI / (2.0 * (k * kga).sqrt());
        let exact = p / std::f64::consts::PI * integral;
        let hetenyi = p * (k / (4.0 * ei)).powf(0.25) / (2.0 * k);
        let s = track(BeamTheory::Timoshenko, 60.0, 0.05, modulus);
        let model = Model::build(&s).unwrap();
        let w = railvti_core::solver::statics::static_equilibrium(&model, 30.0)
            .unwrap()
            .wheels[0]
            .rail_w_m;
        let err = (w - exact).abs() / exact;
        eprintln!(
            "{modulus} MPa: FE {w:.6e} m, Fourier {exact:.6e} m ({:.3} %), Euler-Bernoulli (Hetényi) {hetenyi:.6e} m",
            100.0 * err
        );
        assert!(err < 0.005, "{modulus} MPa: {err:e}");
        assert!(w > 1.01 * hetenyi);
    }
}
