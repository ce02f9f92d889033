//! Validation of the model against closed-form solutions and convergence
//! checks. Every tolerance is stated where it is asserted.

use nalgebra::{DMatrix, SymmetricEigen};
use railvti_core::model::Model;
use railvti_core::scenario::{
    Boundary, Irregularity, MovingForce, Scenario, SupportKind, VehicleKind,
};
use railvti_core::solver::statics::static_equilibrium;
use railvti_core::{Observer, StepView, SummaryObserver, simulate};

const EI: f64 = 210e9 * 3055e-8;
const MASS_PER_M: f64 = 7850.0 * 76.9e-4;

/// Hetényi's infinite beam on Winkler foundation under a point load `p` at 0:
/// `w(x) = P beta / (2k) exp(-beta|x|) (cos beta|x| + sin beta|x|)`, `beta = (k / 4EI)^(1/4)`.
fn hetenyi(p: f64, k: f64, x: f64) -> f64 {
    let beta = (k / (4.0 * EI)).powf(0.25);
    let bx = beta * x.abs();
    p * beta / (2.0 * k) * (-bx).exp() * (bx.cos() + bx.sin())
}

/// Moving forces on a long continuous-support track.
fn moving_force_scenario(length_m: f64, modulus_mpa: f64, forces: &[(f64, f64)]) -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = length_m;
    s.track.support.modulus_mpa = modulus_mpa;
    s.vehicle.kind = VehicleKind::MovingForces;
    s.vehicle.forces = forces
        .iter()
        .map(|&(offset_m, force_kn)| MovingForce { offset_m, force_kn })
        .collect();
    let span = forces.iter().map(|f| f.0).fold(0.0, f64::max);
    s.vehicle.start_m = (length_m + span) / 2.0;
    s.vehicle.end_m = s.vehicle.start_m + 0.1;
    s.probes.clear();
    s
}

/// Largest deviation of the FE static deflection from the superposed Hetényi
/// solution over the middle of the track, relative to the peak deflection.
fn static_error_vs_hetenyi(modulus_mpa: f64, forces: &[(f64, f64)]) -> f64 {
    let s = moving_force_scenario(120.0, modulus_mpa, forces);
    let model = Model::build(&s).unwrap();
    let st = static_equilibrium(&model, s.vehicle.start_m).unwrap();
    let k = modulus_mpa * 1e6;
    let exact = |x: f64| -> f64 {
        forces
            .iter()
            .map(|&(off, f_kn)| hetenyi(f_kn * 1e3, k, x - (s.vehicle.start_m - off)))
            .sum()
    };
    let peak = (0..=1200)
        .map(|i| exact(i as f64 * 0.1))
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for i in 300..=900 {
        let x = i as f64 * 0.1;
        let fe = model.layout.node_w(&st.track.u, i);
        worst = worst.max((fe - exact(x)).abs() / peak);
    }
    // also under each load, between nodes where it falls
    for w in &st.wheels {
        worst = worst.max((w.rail_w_m - exact(w.x_m)).abs() / peak);
    }
    worst
}

#[test]
fn static_single_load_matches_hetenyi_within_1_percent() {
    for m in [10.0, 200.0] {
        let e = static_error_vs_hetenyi(m, &[(0.0, 100.0)]);
        println!(
            "single load, {m} MPa: max error {:.4} % of the peak",
            e * 100.0
        );
        assert!(e < 0.01, "single load at {m} MPa: error {:.4} %", e * 100.0);
    }
}

#[test]
fn static_four_wheel_group_matches_hetenyi_within_1_percent() {
    let group = [(0.0, 97.85), (2.5, 97.85), (19.0, 97.85), (21.5, 97.85)];
    for m in [10.0, 200.0] {
        let e = static_error_vs_hetenyi(m, &group);
        println!(
            "4-wheel group, {m} MPa: max error {:.4} % of the peak",
            e * 100.0
        );
        assert!(
            e < 0.01,
            "4-wheel group at {m} MPa: error {:.4} %",
            e * 100.0
        );
    }
}

/// Records the rail deflection under the first wheel after a given time.
struct UnderLoad {
    after_s: f64,
    samples: Vec<f64>,
}

impl Observer for UnderLoad {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), railvti_core::ObserverError> {
        if v.t_s >= self.after_s {
            self.samples.push(v.wheels[0].rail_w_m);
        }
        Ok(())
    }
}

#[test]
fn moving_load_at_half_critical_speed_matches_steady_state_within_2_percent() {
    // undamped beam on Winkler foundation, v = v_cr / 2:
    // w = w_static / sqrt(1 - (v / v_cr)^2), v_cr = sqrt(2 sqrt(EI k) / m)
    let k = 62.3e6;
    let v_cr = (2.0 * (EI * k).sqrt() / MASS_PER_M).sqrt();
    let v = 0.5 * v_cr;
    let mut s = moving_force_scenario(240.0, 62.3, &[(0.0, 100.0)]);
    s.track.damping.alpha_per_s = 0.0;
    s.track.damping.beta_s = 0.0;
    s.vehicle.speed_kmh = v * 3.6;
    s.vehicle.start_m = 40.0;
    s.vehicle.end_m = 200.0;
    s.solver.dt_s = 1e-4;
    let model = Model::build(&s).unwrap();
    // the start-up transient oscillates about the steady state at the cut-off
    // frequency sqrt(k/m); average it out over the second half of the run
    let duration = (s.vehicle.end_m - s.vehicle.start_m) / v;
    let mut obs = UnderLoad {
        after_s: duration / 2.0,
        samples: Vec::new(),
    };
    let out = simulate(&model, &mut [&mut obs], None).unwrap();
    assert_eq!(out.status, railvti_core::RunStatus::Complete);
    let mean = obs.samples.iter().sum::<f64>() / obs.samples.len() as f64;
    let expected = hetenyi(100e3, k, 0.0) / (1.0f64 - 0.25).sqrt();
    let err = (mean - expected).abs() / expected;
    println!(
        "moving load at v_cr/2: {mean:.6e} m vs {expected:.6e} m, error {:.3} %",
        err * 100.0
    );
    assert!(
        err < 0.02,
        "mean {mean:.6e} vs steady state {expected:.6e}: {:.3} %",
        err * 100.0
    );
    // and the amplification is really seen (not the static value)
    assert!(mean > 1.1 * hetenyi(100e3, k, 0.0));
}

/// Lowest generalized eigenvalues of the assembled track `K x = w^2 M x`.
fn lowest_omegas(model: &Model, count: usize) -> Vec<f64> {
    let m = model.track.mass.to_dense();
    let k = model.track.stiffness.to_dense();
    let l = m.cholesky().unwrap().l();
    let l_inv = l.clone().try_inverse().unwrap();
    let a: DMatrix<f64> = &l_inv * k * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut ev: Vec<f64> = SymmetricEigen::new(a)
        .eigenvalues
        .iter()
        .map(|x| x.sqrt())
        .collect();
    ev.sort_by(|a, b| a.partial_cmp(b).unwrap());
    ev.truncate(count);
    ev
}

#[test]
fn pinned_beam_on_foundation_natural_frequencies_within_half_percent() {
    // omega_n^2 = (EI (n pi/L)^4 + N (n pi/L)^2 + k) / m, N tension positive
    let (length, k) = (6.0, 10e6);
    for axial_kn in [0.0, 500.0, -500.0] {
        let mut s = moving_force_scenario(length, 10.0, &[(0.0, 10.0)]);
        s.track.boundary = Boundary::Pinned;
        s.track.axial.force_kn = Some(axial_kn);
        s.vehicle.start_m = 3.0;
        s.vehicle.end_m = 3.1;
        let model = Model::build(&s).unwrap();
        let omegas = lowest_omegas(&model, 3);
        for (i, w) in omegas.iter().enumerate() {
            let q = (i + 1) as f64 * std::f64::consts::PI / length;
            let exact = ((EI * q.powi(4) + axial_kn * 1e3 * q * q + k) / MASS_PER_M).sqrt();
            let err = (w - exact).abs() / exact;
            println!(
                "mode {} N = {axial_kn} kN: {w:.4} vs {exact:.4} rad/s, error {:.4} %",
                i + 1,
                err * 100.0
            );
            assert!(
                err < 0.005,
                "mode {} with N = {axial_kn} kN: {w:.3} vs {exact:.3} rad/s ({:.3} %)",
                i + 1,
                err * 100.0
            );
        }
    }
}

#[test]
fn car_matrices_static_loads_and_rigid_body_modes() {
    let s = Scenario::default();
    let model = Model::build(&s).unwrap();
    let v = &model.vehicle;
    assert_eq!(v.dof_names.len(), 10);
    let scale = v.stiffness.amax();
    assert!((&v.stiffness - v.stiffness.transpose()).amax() <= 1e-12 * scale);
    assert!((&v.mass - v.mass.transpose()).amax() == 0.0);
    assert!((&v.damping - v.damping.transpose()).amax() <= 1e-12 * v.damping.amax());
    // rigid bounce: every body moves down by 1
    let mut bounce = nalgebra::DVector::zeros(10);
    // rigid pitch about the car centre: a point at forward position s moves by s*theta
    let mut pitch = nalgebra::DVector::zeros(10);
    let centre = v.bodies[0].offset_m;
    for b in &v.bodies {
        bounce[b.bounce_dof] = 1.0;
        pitch[b.bounce_dof] = centre - b.offset_m;
        if let Some(p) = b.pitch_dof {
            pitch[p] = 1.0;
        }
    }
    assert!(
        (&v.stiffness * &bounce).amax() <= 1e-9 * scale,
        "bounce is not a rigid-body mode"
    );
    assert!(
        (&v.stiffness * &pitch).amax() <= 1e-9 * scale,
        "pitch is not a rigid-body mode"
    );
    // off the rail, each bogie can also pitch freely with its two wheels following
    // (z_w = +-L_t theta_b): four rigid-body modes in all, so K has rank 6
    for bogie in v.bodies.iter().filter(|b| b.name.contains("bogie")) {
        let mut m = nalgebra::DVector::zeros(10);
        m[bogie.pitch_dof.unwrap()] = 1.0;
        for w in v.bodies.iter().filter(|b| b.name.contains("wheel")) {
            if (w.offset_m - bogie.offset_m).abs() < 2.0 {
                m[w.bounce_dof] = bogie.offset_m - w.offset_m;
            }
        }
        assert!(
            (&v.stiffness * &m).amax() <= 1e-9 * scale,
            "{} pitch is not a rigid-body mode",
            bogie.name
        );
    }
    let ev = SymmetricEigen::new(v.stiffness.clone()).eigenvalues;
    let zero = ev.iter().filter(|e| e.abs() < 1e-9 * scale).count();
    assert_eq!(zero, 4, "eigenvalues of K: {ev}");
    // static wheel loads: a quarter of the half-car weight, (49500 + 2*10750 + 4*2200)/2 * 9.81 / 4
    let st = static_equilibrium(&model, s.vehicle.start_m).unwrap();
    let expected: f64 = (49500.0 + 2.0 * 10750.0 + 4.0 * 2200.0) / 2.0 * 9.81 / 4.0;
    assert!((expected - 97_850.0).abs() < 10.0);
    for w in &st.wheels {
        assert!(
            (w.force_n - expected).abs() < 1e-6 * expected,
            "wheel load {} vs {expected}",
            w.force_n
        );
    }
}

fn peaks(s: &Scenario) -> railvti_core::Summary {
    let model = Model::build(s).unwrap();
    let mut p = SummaryObserver::new();
    let out = simulate(&model, &mut [&mut p], None).unwrap();
    assert_eq!(
        out.status,
        railvti_core::RunStatus::Complete,
        "{:?}",
        out.status
    );
    p.summary
}

/// The baseline car on a 60 m track, all wheels at least 10 m from the ends.
fn car_on_long_track() -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = 60.0;
    s.vehicle.start_m = 32.0;
    s.vehicle.end_m = 50.0;
    s.probes.clear();
    s
}

#[test]
fn discrete_supports_match_equivalent_continuous_support_within_2_percent() {
    // pads 200 MN/m and ballast 46 MN/m at 0.6 m = 62.3 MPa continuous
    let cont = peaks(&car_on_long_track());
    let mut s = car_on_long_track();
    s.track.support.kind = SupportKind::Discrete;
    let disc = peaks(&s);
    let diff = (disc.max_rail_deflection_mm - cont.max_rail_deflection_mm).abs()
        / cont.max_rail_deflection_mm;
    println!(
        "discrete {:.4} mm vs continuous {:.4} mm: {:.3} %",
        disc.max_rail_deflection_mm,
        cont.max_rail_deflection_mm,
        diff * 100.0
    );
    assert!(
        diff < 0.02,
        "discrete {:.4} mm vs continuous {:.4} mm: {:.2} %",
        disc.max_rail_deflection_mm,
        cont.max_rail_deflection_mm,
        diff * 100.0
    );
}

#[test]
fn halving_dt_and_element_length_changes_peaks_over_a_2mm_dip_by_less_than_1_percent() {
    let mut base = car_on_long_track();
    base.irregularity = vec![Irregularity::VDip {
        x_m: 45.0,
        depth_mm: 2.0,
        length_m: 1.0,
    }];
    let reference = peaks(&base);
    let mut half_dt = base.clone();
    half_dt.solver.dt_s /= 2.0;
    let mut half_dx = base.clone();
    half_dx.track.element_length_m /= 2.0;
    for (label, s) in [("dt/2", half_dt), ("dx/2", half_dx)] {
        let p = peaks(&s);
        let dw = (p.max_rail_deflection_mm - reference.max_rail_deflection_mm).abs()
            / reference.max_rail_deflection_mm;
        let df = (p.max_contact_force_kn - reference.max_contact_force_kn).abs()
            / reference.max_contact_force_kn;
        println!(
            "{label}: peak deflection {:.4} -> {:.4} mm ({:.3} %), peak force {:.2} -> {:.2} kN ({:.3} %)",
            reference.max_rail_deflection_mm,
            p.max_rail_deflection_mm,
            dw * 100.0,
            reference.max_contact_force_kn,
            p.max_contact_force_kn,
            df * 100.0
        );
        assert!(
            dw < 0.01,
            "{label}: peak deflection changes by {:.3} %",
            dw * 100.0
        );
        assert!(
            df < 0.01,
            "{label}: peak contact force changes by {:.3} %",
            df * 100.0
        );
    }
    // the dip really excites the contact force
    assert!(
        reference.dynamic_factor > 1.3,
        "dynamic factor {}",
        reference.dynamic_factor
    );
}

/// Beam-column on elastic foundation under a point load (tension `n` positive):
/// `EI w'''' - N w'' + k w = P delta(x)`, so
/// `w(x) = (P / pi) int_0^inf cos(xi x) / (EI xi^4 + N xi^2 + k) dxi`, by Simpson's rule.
fn beam_column_fourier(p: f64, k: f64, n: f64, x: f64) -> f64 {
    let (xi_max, steps) = (60.0, 600_000);
    let h = xi_max / steps as f64;
    let f = |xi: f64| (xi * x).cos() / (EI * xi.powi(4) + n * xi * xi + k);
    let mut sum = f(0.0) + f(xi_max);
    for i in 1..steps {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    // tail beyond xi_max ~ int cos/(EI xi^4) is below 1/(3 EI xi_max^3): negligible here
    p / std::f64::consts::PI * sum * h / 3.0
}

#[test]
fn axial_force_changes_static_deflection_as_the_beam_column_solution() {
    let k_mpa = 10.0;
    let k = k_mpa * 1e6;
    let mut by_force = Vec::new();
    for force_kn in [-1020.0, 0.0, 1020.0] {
        let mut s = moving_force_scenario(120.0, k_mpa, &[(0.0, 100.0)]);
        s.track.axial.force_kn = Some(force_kn);
        let model = Model::build(&s).unwrap();
        let st = static_equilibrium(&model, s.vehicle.start_m).unwrap();
        let w0 = st.wheels[0].rail_w_m;
        let peak = beam_column_fourier(100e3, k, force_kn * 1e3, 0.0);
        for dx in [0.0, 1.0, 2.5] {
            let exact = beam_column_fourier(100e3, k, force_kn * 1e3, dx);
            let fe = model
                .layout
                .rail_value_at(&st.track.u, st.wheels[0].x_m + dx);
            let err = (fe - exact).abs() / peak;
            println!(
                "beam-column N = {force_kn} kN, x = {dx} m: {fe:.6e} vs {exact:.6e} m, error {:.4} %",
                err * 100.0
            );
            assert!(
                err < 0.01,
                "N = {force_kn} kN, x = {dx} m: {fe:.6e} vs {exact:.6e} ({:.3} %)",
                err * 100.0
            );
        }
        by_force.push(w0);
    }
    // compression increases, tension decreases the deflection
    assert!(
        by_force[0] > by_force[1] * 1.01,
        "compression: {by_force:?}"
    );
    assert!(by_force[2] < by_force[1] * 0.99, "tension: {by_force:?}");
}

#[test]
fn temperature_rise_compresses_the_restrained_rail() {
    let mut s = Scenario::default();
    s.track.axial.temperature_change_c = Some(30.0);
    let model = Model::build(&s).unwrap();
    // N = -E A alpha dT = -508.7 kN (the paper's 509 kN, in compression)
    let expected = -210e9 * 76.9e-4 * 1.05e-5 * 30.0;
    assert!((model.rail.axial_force_n - expected).abs() < 1e-6 * expected.abs());
    assert!(model.rail.axial_force_n < -508e3 && model.rail.axial_force_n > -509e3);
    s.track.axial.temperature_change_c = Some(-30.0);
    assert!(Model::build(&s).unwrap().rail.axial_force_n > 0.0);
}

#[test]
fn other_vehicles_carry_their_weight() {
    // quarter car: the wheel carries sprung + unsprung weight
    let mut s = Scenario::default();
    s.vehicle.kind = VehicleKind::QuarterCar;
    s.vehicle.start_m = 20.0;
    s.vehicle.end_m = 20.5;
    let model = Model::build(&s).unwrap();
    let st = static_equilibrium(&model, 20.0).unwrap();
    let q = &s.vehicle.quarter_car;
    let w = (q.sprung_mass_kg + q.wheel_mass_kg) * 9.81;
    assert!((st.wheels[0].force_n - w).abs() < 1e-6 * w);
    // a quarter car on the rail: static deflection = Hetényi's under its weight
    let exact = hetenyi(w, 62.3e6, 0.0);
    assert!(
        (st.wheels[0].rail_w_m - exact).abs() < 0.01 * exact,
        "{} vs {exact}",
        st.wheels[0].rail_w_m
    );
    assert_eq!(peaks(&s).status, "complete");

    // a train of two cars: 8 wheels of 97.85 kN, 20 DOFs
    let mut s = Scenario::default();
    s.track.length_m = 80.0;
    s.vehicle.cars = 2;
    s.vehicle.car_spacing_m = 24.0;
    s.vehicle.start_m = 60.0;
    s.vehicle.end_m = 61.0;
    let model = Model::build(&s).unwrap();
    assert_eq!(model.vehicle.wheels.len(), 8);
    assert_eq!(model.vehicle.dof_names.len(), 20);
    let st = static_equilibrium(&model, 60.0).unwrap();
    let wheel_load = 79_800.0 / 2.0 / 4.0 * 9.81;
    for w in &st.wheels {
        assert!(
            (w.force_n - wheel_load).abs() < 1e-6 * wheel_load,
            "{}",
            w.force_n
        );
    }
    assert_eq!(peaks(&s).status, "complete");
}

#[test]
fn target_axle_load_scales_the_car() {
    // the light car: every mass and inertia scaled to a 4 t axle load
    let mut s = Scenario::default();
    s.vehicle.car.target_axle_load_t = Some(4.0);
    let model = Model::build(&s).unwrap();
    let st = static_equilibrium(&model, s.vehicle.start_m).unwrap();
    let expected = 4000.0 * 9.81 / 2.0; // per wheel of the half car
    for w in &st.wheels {
        assert!(
            (w.force_n - expected).abs() < 1e-6 * expected,
            "{}",
            w.force_n
        );
    }
    assert!((model.vehicle.axle_load_t - 4.0).abs() < 1e-12);
    let p = peaks(&s);
    // same support: the ratio of deflection to axle load is that of the heavy car
    let heavy = peaks(&Scenario::default());
    assert!((p.rd_mm_per_t - heavy.rd_mm_per_t).abs() < 0.01 * heavy.rd_mm_per_t);
}

#[test]
fn linear_contact_uses_the_hertz_tangent_at_static_load() {
    let mut s = Scenario::default();
    s.contact.model = railvti_core::scenario::ContactModel::Linear;
    let model = Model::build(&s).unwrap();
    let st = static_equilibrium(&model, s.vehicle.start_m).unwrap();
    let f = st.wheels[0].force_n;
    let k = 1.5 * 1e11f64.powf(2.0 / 3.0) * f.powf(1.0 / 3.0);
    assert!((st.wheels[0].penetration_m - f / k).abs() < 1e-9 * f / k);
    assert_eq!(peaks(&s).status, "complete");
}

#[test]
fn measured_and_random_profiles_drive_the_contact() {
    let dir = std::env::temp_dir().join(format!("railvti-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("weld.csv");
    // a measured 1 mm dip, 0.5 m long, as x_m, r_mm rows
    std::fs::write(&csv, "x_m,r_mm\n29.75,0\n30.0,1.0\n30.25,0\n").unwrap();
    let mut s = Scenario {
        irregularity: vec![Irregularity::Measured {
            path: csv.to_string_lossy().into_owned(),
            offset_m: 0.0,
        }],
        ..Scenario::default()
    };
    let measured = peaks(&s);
    s.irregularity = vec![Irregularity::VDip {
        x_m: 30.0,
        depth_mm: 1.0,
        length_m: 0.5,
    }];
    let v_dip = peaks(&s);
    // the same geometry given two ways gives the same run
    assert!(
        (measured.max_contact_force_kn - v_dip.max_contact_force_kn).abs()
            < 1e-9 * v_dip.max_contact_force_kn
    );
    assert!(v_dip.dynamic_factor > 1.2);
    s.irregularity = vec![Irregularity::Random {
        spectrum: railvti_core::scenario::Spectrum::GermanHigh,
        seed: 3,
        min_wavelength_m: 1.0,
        max_wavelength_m: 30.0,
        harmonics: 200,
    }];
    let random = peaks(&s);
    assert!(
        random.dynamic_factor > 1.01 && random.dynamic_factor < 3.0,
        "{}",
        random.dynamic_factor
    );
}
