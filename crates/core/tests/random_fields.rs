//! Random fields of the support (`track.support.random_fields`, issue 31):
//! the factors the model carries have the requested mean, CoV and
//! correlation (sample statistics over many seeds against the target, within
//! their sampling error); the static deflection under one load on a random
//! Winkler foundation scatters as the first-order perturbation solution
//! derived below says, from correlation lengths far below the decay length
//! to far above it (where `w ~ k^(-3/4)`); a field of CoV 0 is the
//! deterministic run to the bit; the moving window sees the field of the
//! whole track.

use railvti_core::model::Model;
use railvti_core::random::{Correlation, standard_normal_cdf};
use railvti_core::scenario::{
    DEFAULT_NORMAL_FLOOR, FieldMarginal, FieldProperty, MovingForce, RandomField, Scenario,
    SupportKind, VehicleKind, Window,
};
use railvti_core::solver::statics::static_equilibrium;
use railvti_core::solver::{RunStatus, simulate};
use railvti_core::{Summary, SummaryObserver};

fn field(property: FieldProperty, cov: f64, theta_m: f64, seed: u64) -> RandomField {
    RandomField {
        property,
        distribution: FieldMarginal::Lognormal,
        cov,
        correlation_length_m: theta_m,
        correlation: Correlation::Exponential,
        floor: None,
        seed,
    }
}

/// Mean over the samples and its standard error.
fn mean_and_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// The pad factors of every sleeper of a 300 m discrete line with `f`.
fn pad_factors(f: &RandomField) -> Vec<f64> {
    let mut s = Scenario::default();
    s.track.length_m = 300.0;
    s.track.support.kind = SupportKind::Discrete;
    s.track.support.random_fields = vec![f.clone()];
    let nominal = s.track.support.pad_stiffness_mn_per_m * 1e6;
    let model = Model::build(&s).unwrap();
    let line = model.support.sleepers.as_ref().unwrap();
    line.props
        .iter()
        .filter(|p| p.present)
        .map(|p| p.pad_stiffness_n_per_m / nominal)
        .collect()
}

#[test]
fn sleeper_factors_have_the_requested_mean_cov_and_correlation() {
    let (cov, theta, spacing) = (0.3, 3.0, 0.6);
    let seeds = 200;
    for marginal in [
        FieldMarginal::Lognormal,
        FieldMarginal::Gamma,
        FieldMarginal::Normal,
    ] {
        let (mut means, mut variances, mut lag1, mut lag5) = (vec![], vec![], vec![], vec![]);
        for seed in 0..seeds {
            let mut f = field(FieldProperty::PadStiffness, cov, theta, seed);
            f.distribution = marginal;
            let x = pad_factors(&f);
            let n = x.len() as f64;
            // unbiased with the known mean 1
            means.push(x.iter().sum::<f64>() / n);
            variances.push(x.iter().map(|v| (v - 1.0).powi(2)).sum::<f64>() / n);
            if marginal == FieldMarginal::Lognormal {
                // the Gaussian field back from the factor: z = (ln x + s2/2) / s
                let s2 = (1.0 + cov * cov).ln();
                let z: Vec<f64> = x.iter().map(|v| (v.ln() + 0.5 * s2) / s2.sqrt()).collect();
                let at = |k: usize| {
                    z.iter().zip(&z[k..]).map(|(a, b)| a * b).sum::<f64>() / (z.len() - k) as f64
                };
                lag1.push(at(1));
                lag5.push(at(5));
            }
        }
        let (m, m_se) = mean_and_se(&means);
        let (v, v_se) = mean_and_se(&variances);
        // the normal factor is truncated at 0.05: with a = (0.05 - 1) / cov and
        // lambda = phi(a) / (1 - Phi(a)), its mean is 1 + cov lambda and its
        // variance cov^2 (1 + a lambda - lambda^2)
        let (want_m, want_v) = match marginal {
            FieldMarginal::Normal => {
                let a = (DEFAULT_NORMAL_FLOOR - 1.0) / cov;
                let phi = (-0.5 * a * a).exp() / (2.0 * std::f64::consts::PI).sqrt();
                let lambda = phi / (1.0 - standard_normal_cdf(a));
                let mean = 1.0 + cov * lambda;
                let var = cov * cov * (1.0 + a * lambda - lambda * lambda);
                (mean, var + (mean - 1.0).powi(2))
            }
            _ => (1.0, cov * cov),
        };
        eprintln!(
            "{marginal:?}: mean {m:.5} (se {m_se:.5}), variance {v:.5} against {want_v:.5} (se {v_se:.5})"
        );
        assert!((m - want_m).abs() < 4.0 * m_se, "{marginal:?}: mean {m}");
        assert!(
            (v - want_v).abs() < 4.0 * v_se,
            "{marginal:?}: variance {v}"
        );
        if marginal == FieldMarginal::Lognormal {
            for (got, k) in [(mean_and_se(&lag1), 1.0), (mean_and_se(&lag5), 5.0)] {
                let want = Correlation::Exponential.at(k * spacing, theta);
                eprintln!(
                    "lag {k}: correlation {:.4} (se {:.4}) against {want:.4}",
                    got.0, got.1
                );
                assert!((got.0 - want).abs() < 4.0 * got.1, "lag {k}: {}", got.0);
            }
        }
    }
}

/// A load of `p_n` at rest in the middle of a 40 m continuous track of
/// 0.05 m elements, modulus 62.3 MPa, no axial force, whose modulus carries
/// `fields`; the rail's static deflection under the load (m).
fn static_deflection(p_n: f64, fields: Vec<RandomField>) -> f64 {
    let mut s = Scenario::default();
    s.track.length_m = 40.0;
    s.track.element_length_m = 0.05;
    s.track.axial.temperature_change_c = None;
    s.track.axial.force_kn = Some(0.0);
    s.track.support.random_fields = fields;
    s.probes.clear();
    s.solver.window = Window::Off;
    s.vehicle.kind = VehicleKind::MovingForces;
    s.vehicle.forces = vec![MovingForce {
        offset_m: 0.0,
        force_kn: p_n / 1e3,
    }];
    s.vehicle.start_m = 20.0;
    s.vehicle.end_m = 20.1;
    let model = Model::build(&s).unwrap();
    let st = static_equilibrium(&model, model.start_m).unwrap();
    model.layout.rail_value_at(&st.track.u, 20.0)
}

/// First-order scatter of the deflection under the load, std(w) / w0.
///
/// With `k(x) = k0 (1 + e(x))` and `EI w'''' + k w = P delta(x)`, the first
/// order `w1` solves `EI w1'''' + k0 w1 = -k0 e w0`, so with the infinite
/// beam's Green's function `G(x, s) = w0(x - s) / P`,
/// `w1(0) = -(k0 / P) int w0(s)^2 e(s) ds` and
/// `Var w1(0) = (k0 / P)^2 int int w0(s)^2 w0(t)^2 C(s - t) ds dt`, `C` the
/// covariance of `e`: for the log-normal factor `exp(sigma^2 rho(d)) - 1`.
/// Hetényi's `w0(x) = P b / (2 k0) exp(-b|x|) (cos b|x| + sin b|x|)`, the
/// integrals as sums over the elements (the field is constant on each).
fn first_order_scatter(k0: f64, ei: f64, h: f64, cov: f64, theta: f64, c: Correlation) -> f64 {
    let b = (k0 / (4.0 * ei)).powf(0.25);
    let shape = |x: f64| {
        let r = b * x.abs();
        (-r).exp() * (r.cos() + r.sin())
    };
    let s2 = (1.0 + cov * cov).ln();
    let reach = 12.0 / b;
    let n = (reach / h).ceil() as i64;
    let xs: Vec<f64> = (-n..n).map(|i| (i as f64 + 0.5) * h).collect();
    let g: Vec<f64> = xs.iter().map(|&x| shape(x).powi(2)).collect();
    let mut var = 0.0;
    for (i, xi) in xs.iter().enumerate() {
        for (j, xj) in xs.iter().enumerate() {
            let cov_e = (s2 * c.at(xi - xj, theta)).exp() - 1.0;
            var += g[i] * g[j] * cov_e;
        }
    }
    // (k0/P)^2 (P b / 2 k0)^4 h^2 sum / w0(0)^2, w0(0) = P b / (2 k0)
    (var * h * h).sqrt() * b / 2.0
}

#[test]
fn static_deflection_scatter_matches_the_first_order_perturbation_solution() {
    let s = Scenario::default();
    let ei = s.track.rail.youngs_modulus_pa * s.track.rail.second_moment_m4;
    let k0 = s.track.support.modulus_mpa * 1e6;
    let decay_m = (4.0 * ei / k0).powf(0.25);
    let (p, cov, samples) = (100e3, 0.05, 600);
    let w0 = static_deflection(p, Vec::new());
    eprintln!("decay length 1/beta = {decay_m:.3} m; deterministic w0 = {w0:.6e} m");
    for theta in [0.1, decay_m, 5.0, 100.0, 1e5] {
        let ws: Vec<f64> = (0..samples)
            .map(|seed| static_deflection(p, vec![field(FieldProperty::Modulus, cov, theta, seed)]))
            .collect();
        let (mean, _) = mean_and_se(&ws);
        let var = ws.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / (samples - 1) as f64;
        let got = var.sqrt() / mean;
        // the sample std's relative standard error is about 1 / sqrt(2 (n - 1))
        let se = got / (2.0 * (samples - 1) as f64).sqrt();
        let want = first_order_scatter(k0, ei, 0.05, cov, theta, Correlation::Exponential);
        eprintln!(
            "theta {theta:>8.3} m (theta beta = {:.2}): std/mean {got:.5} against first order {want:.5} ({:+.1} %, se {:.1} %)",
            theta / decay_m,
            100.0 * (got / want - 1.0),
            100.0 * se / want
        );
        assert!(
            (got - want).abs() < 4.0 * se,
            "theta {theta}: {got} against {want}"
        );
        if theta == 1e5 {
            // the limit: one modulus for the whole bowl, w ~ k^(-3/4)
            assert!((want / (0.75 * cov) - 1.0).abs() < 1e-3, "limit {want}");
        }
    }
}

fn summary(s: &Scenario) -> Summary {
    let model = Model::build(s).unwrap();
    let mut obs = SummaryObserver::new();
    let out = simulate(&model, &mut [&mut obs], None).unwrap();
    assert_eq!(out.status, RunStatus::Complete);
    // the timings are the clock's, not the run's
    Summary {
        wall_s: 0.0,
        dof_steps_per_s: 0.0,
        ..obs.summary
    }
}

#[test]
fn a_field_of_cov_0_is_the_deterministic_run_to_the_bit() {
    for kind in [SupportKind::Continuous, SupportKind::Discrete] {
        let mut s = Scenario::default();
        s.track.support.kind = kind;
        let plain = summary(&s);
        let property = match kind {
            SupportKind::Continuous => FieldProperty::Modulus,
            SupportKind::Discrete => FieldProperty::BallastStiffness,
        };
        s.track.support.random_fields = vec![field(property, 0.0, 2.0, 5)];
        let zero = summary(&s);
        assert_eq!(format!("{plain:?}"), format!("{zero:?}"), "{kind:?}");
        s.track.support.random_fields = vec![field(property, 0.2, 2.0, 5)];
        let random = summary(&s);
        assert_ne!(
            plain.max_rail_deflection_mm, random.max_rail_deflection_mm,
            "{kind:?}"
        );
    }
}

#[test]
fn the_moving_window_sees_the_whole_tracks_field() {
    let mut s = Scenario::default();
    s.track.length_m = 501.0;
    s.track.element_length_m = 0.3;
    s.probes.clear();
    s.vehicle.start_m = 230.0;
    s.vehicle.end_m = 270.0;
    s.track.support.random_fields = vec![field(FieldProperty::Modulus, 0.3, 1.0, 3)];
    let mut whole = s.clone();
    whole.solver.window = Window::Off;
    s.solver.window = Window::Auto;
    let (a, b) = (Model::build(&whole).unwrap(), Model::build(&s).unwrap());
    assert!(b.window.is_some());
    assert_eq!(a.support, b.support);
    let (sa, sb) = (summary(&whole), summary(&s));
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    eprintln!(
        "window against whole track: peak deflection {:.2e}, peak force {:.2e} relative",
        rel(sb.max_rail_deflection_mm, sa.max_rail_deflection_mm),
        rel(sb.max_contact_force_kn, sa.max_contact_force_kn)
    );
    // the window's own bound over uniform track (tests/window.rs): 0.5 %
    assert!(rel(sb.max_rail_deflection_mm, sa.max_rail_deflection_mm) < 0.005);
    assert!(rel(sb.max_contact_force_kn, sa.max_contact_force_kn) < 0.005);
}
