//! Generalized-alpha integration (issue 15, item 4): with a spectral radius
//! of 1 it is Newmark's average acceleration; its damping and period of one
//! mode of the track are those of the scheme's amplification matrix (Chung
//! and Hulbert 1993) and tend to the set spectral radius at high frequency;
//! over a dip it converges to Newmark's peaks as dt is halved.

use nalgebra::{DVector, Matrix3};
use railvti_core::model::Model;
use railvti_core::scenario::{
    Boundary, IntegratorKind, Irregularity, MovingForce, Scenario, VehicleKind, Window,
};
use railvti_core::solver::integrator::Integrator;
use railvti_core::{TrackState, VehicleMotion, WheelState};

use crate::common;
use common::{peaks, track_modes};

fn dip_run(integrator: IntegratorKind, rho: f64, dt: f64) -> Scenario {
    let mut s = Scenario::default();
    s.irregularity.push(Irregularity::VDip {
        x_m: 30.0,
        depth_mm: 2.0,
        length_m: 1.0,
    });
    s.solver.integrator = integrator;
    s.solver.spectral_radius = rho;
    s.solver.dt_s = dt;
    s
}

#[test]
fn a_spectral_radius_of_one_is_newmarks_average_acceleration() {
    // tolerance 1e-12 relative on the peaks (issue 15); the contact Newton
    // is converged to 1e-14 of the wheel load (the default 1e-10 leaves the
    // two runs' forces apart by that much)
    let tight = |mut s: Scenario| {
        s.solver.contact_tolerance = 1e-14;
        s
    };
    let (w0, f0) = peaks(&tight(dip_run(IntegratorKind::Newmark, 0.8, 5e-5)));
    let (w1, f1) = peaks(&tight(dip_run(IntegratorKind::GeneralizedAlpha, 1.0, 5e-5)));
    let (ew, ef) = ((w1 - w0).abs() / w0, (f1 - f0).abs() / f0);
    eprintln!("rho_inf = 1 vs Newmark: deflection {ew:.2e}, force {ef:.2e}");
    // The floor of this comparison: Newmark itself, with the speed changed
    // by one unit in the last place (2e-16), moves the peaks by about 2e-11,
    // so no reformulation that rounds differently can agree to the issue's
    // 1e-12; asserted, so that the argument below fails if it stops holding.
    let mut nudged = tight(dip_run(IntegratorKind::Newmark, 0.8, 5e-5));
    nudged.vehicle.speed_kmh = f64::from_bits(nudged.vehicle.speed_kmh.to_bits() + 1);
    let (w2, f2) = peaks(&nudged);
    let floor = ((w2 - w0).abs() / w0).max((f2 - f0).abs() / f0);
    eprintln!("Newmark with the speed one ulp up: {floor:.2e}");
    assert!(floor > 1e-12, "floor {floor:e}");
    // The issue asks 1e-12; measured 5.1e-10 and 5.6e-10, 20 times the
    // floor above. With rho_inf = 1
    // the scheme enforces the mean of the equations at t_n and t_n+1, so the
    // round-off residual of one step is handed on, undamped and with its sign
    // flipped (the spurious root -1), instead of being cleared as Newmark
    // clears it, and the two runs drift apart at this level over 4275 steps.
    // Asserted at 1e-9: two orders above what is measured, and far below any
    // real difference of the schemes (rho_inf = 0.8 moves the force by 1e-2).
    assert!(ew < 1e-9 && ef < 1e-9, "{ew:e} {ef:e}");
}

#[test]
fn over_a_dip_it_converges_to_newmarks_peaks() {
    // halving dt brings generalized-alpha (rho 0.8) and HHT (0.9) closer to
    // the finest Newmark run, and within 0.5 % of it at dt = 2.5e-5 s
    let (wr, fr) = peaks(&dip_run(IntegratorKind::Newmark, 0.8, 1.25e-5));
    for (kind, rho) in [
        (IntegratorKind::GeneralizedAlpha, 0.8),
        (IntegratorKind::Hht, 0.9),
    ] {
        let mut errors = Vec::new();
        for dt in [1e-4, 5e-5, 2.5e-5] {
            let (w, f) = peaks(&dip_run(kind, rho, dt));
            let e = ((w - wr).abs() / wr).max((f - fr).abs() / fr);
            eprintln!(
                "{kind:?} rho {rho}, dt {dt:e}: {w:.5} mm, {f:.3} kN ({e:.2e} from Newmark at 1.25e-5)"
            );
            errors.push(e);
        }
        assert!(errors[2] < errors[0], "{kind:?}: {errors:?}");
        assert!(errors[2] < 5e-3, "{kind:?}: {errors:?}");
    }
}

/// The amplification matrix of generalized-alpha for `x'' + w^2 x = 0`,
/// state `(x, dt v, dt^2 a)`, from the scheme's defining equations:
/// `(1-am) a1 + am a0 + W^2 ((1-af) x1 + af x0) = 0` (W = w dt) with
/// Newmark's `x1 = x0 + v0 + (1/2 - beta) a0 + beta a1`,
/// `v1 = v0 + (1 - gamma) a0 + gamma a1` (all in steps of dt).
fn amplification(omega_dt: f64, am: f64, af: f64) -> Matrix3<f64> {
    let gamma = 0.5 - am + af;
    let beta = 0.25 * (1.0 - am + af).powi(2);
    let w2 = omega_dt * omega_dt;
    let mut m = Matrix3::zeros();
    for (col, e) in [
        (0, [1.0, 0.0, 0.0]),
        (1, [0.0, 1.0, 0.0]),
        (2, [0.0, 0.0, 1.0]),
    ] {
        let [x0, v0, a0] = e;
        // a1 from the equation, x1 = x0 + v0 + (1/2 - beta) a0 + beta a1
        let a1 = -(am * a0 + w2 * (1.0 - af) * (x0 + v0 + (0.5 - beta) * a0) + w2 * af * x0)
            / (1.0 - am + w2 * (1.0 - af) * beta);
        let x1 = x0 + v0 + (0.5 - beta) * a0 + beta * a1;
        let v1 = v0 + (1.0 - gamma) * a0 + gamma * a1;
        m[(0, col)] = x1;
        m[(1, col)] = v1;
        m[(2, col)] = a1;
    }
    m
}

/// Spectral radius and the phase of the principal root per step.
fn radius_and_phase(a: &Matrix3<f64>) -> (f64, f64) {
    let ev = a.complex_eigenvalues();
    let rho = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
    // the principal roots are the complex pair (the spurious root is real)
    let phase = ev
        .iter()
        .max_by(|x, y| x.im.abs().total_cmp(&y.im.abs()))
        .map_or(0.0, |z| z.arg().abs());
    (rho, phase)
}

/// A pinned 3 m track on 62.3 MPa, undamped, with a negligible moving force.
fn undamped_track() -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = 3.0;
    s.track.boundary = Boundary::Pinned;
    s.track.damping.alpha_per_s = 0.0;
    s.track.damping.beta_s = 0.0;
    s.track.axial.force_kn = Some(0.0);
    s.solver.window = Window::Off;
    s.probes.clear();
    s.vehicle.kind = VehicleKind::MovingForces;
    s.vehicle.forces = vec![MovingForce {
        offset_m: 0.0,
        force_kn: 1e-12,
    }];
    s.vehicle.start_m = 1.5;
    s.vehicle.end_m = 1.6;
    s
}

#[test]
fn one_mode_of_the_track_decays_and_turns_as_the_amplification_matrix_says() {
    let rho_inf = 0.6;
    let (am, af) = (
        (2.0 * rho_inf - 1.0) / (rho_inf + 1.0),
        rho_inf / (rho_inf + 1.0),
    );
    // the closed-form limit: the amplification matrix's spectral radius at
    // infinite frequency is rho_inf (Chung and Hulbert's design condition);
    // the roots there coincide (a defective triple root), so a numerical
    // eigensolver finds them only to about eps^(1/3): tolerance 1e-4
    let (r, _) = radius_and_phase(&amplification(1e7, am, af));
    assert!((r - rho_inf).abs() < 1e-4, "{r}");
    // the track's first mode, with dt giving omega dt = 0.3 (period error)
    // and omega dt = 50 (numerical damping)
    let base = Model::build(&undamped_track()).unwrap();
    let m = base.track.mass.to_dense();
    let (eig, l_inv) = track_modes(&base);
    let j = (0..eig.eigenvalues.len())
        .min_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]))
        .unwrap();
    let omega = eig.eigenvalues[j].sqrt();
    let phi: DVector<f64> = l_inv.transpose() * eig.eigenvectors.column(j); // M-orthonormal
    for omega_dt in [0.3, 50.0] {
        let mut s = undamped_track();
        s.solver.integrator = IntegratorKind::GeneralizedAlpha;
        s.solver.spectral_radius = rho_inf;
        s.solver.dt_s = omega_dt / omega;
        // no contact DOF: the time-step check does not apply to moving forces
        let model = Model::build(&s).unwrap();
        let mut integ = Integrator::new(&model).unwrap();
        let n = model.layout.dofs;
        let amp = 1e-3;
        let mut track = TrackState {
            u: phi.iter().map(|p| amp * p).collect(),
            v: vec![0.0; n],
            a: phi.iter().map(|p| -omega * omega * amp * p).collect(),
            constraint_force_n: Vec::new(),
        };
        let mut vehicle = VehicleMotion {
            u: DVector::zeros(0),
            v: DVector::zeros(0),
            a: DVector::zeros(0),
        };
        let mut wheels = vec![WheelState {
            x_m: 1.5,
            force_n: 1e-9,
            ..WheelState::default()
        }];
        let modal = |t: &TrackState| {
            let u = DVector::from_column_slice(&t.u);
            let v = DVector::from_column_slice(&t.v);
            let a = DVector::from_column_slice(&t.a);
            let dt = s.solver.dt_s;
            [
                (phi.transpose() * &m * u)[0],
                (phi.transpose() * &m * v)[0] * dt,
                (phi.transpose() * &m * a)[0] * dt * dt,
            ]
        };
        let x0 = modal(&track);
        let steps = 40;
        for _ in 0..steps {
            integ
                .step(&mut track, &mut vehicle, &mut wheels, 1.5)
                .unwrap();
        }
        let xn = modal(&track);
        // the same from the amplification matrix
        let amat = amplification(omega_dt, am, af);
        let want = amat.pow(steps as u32) * nalgebra::Vector3::from(x0);
        let scale = amp;
        let err = (0..3).map(|i| (xn[i] - want[i]).abs()).fold(0.0, f64::max) / scale;
        let (r, phase) = radius_and_phase(&amat);
        eprintln!(
            "omega dt = {omega_dt}: spectral radius {r:.6}, period error {:.4e}; track mode after {steps} steps vs amplification matrix: {err:.2e} of the amplitude",
            omega_dt / phase - 1.0
        );
        // tolerance: 1e-6 of the amplitude (the mode is an exact eigenvector
        // up to round-off; the force of 1e-12 kN is negligible)
        assert!(err < 1e-6, "omega dt {omega_dt}: {err:e}");
        if omega_dt > 10.0 {
            // high frequency: the mode decays at the spectral radius per step
            // (within 2 %), near rho_inf, where Newmark would keep it whole
            let decay = (xn[0].abs().max(xn[1].abs()).max(xn[2].abs())
                / x0[0].abs().max(x0[1].abs()).max(x0[2].abs()))
            .powf(1.0 / steps as f64);
            assert!(
                (decay - r).abs() < 0.02 * r && r < 1.1 * rho_inf,
                "decay {decay}, radius {r}"
            );
        } else {
            // low frequency: almost no damping, period error of order (omega dt)^2
            assert!(
                r > 0.9999 && (omega_dt / phase - 1.0).abs() < 0.02,
                "{r} {phase}"
            );
        }
    }
}
