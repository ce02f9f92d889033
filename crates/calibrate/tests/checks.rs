//! The calibration's checks (docs/validation.md, "Calibration"): twin
//! experiments (data railvti makes from a known track, with seeded noise,
//! fitted back from a common start), a closed form for the relative
//! deflection of a Winkler beam, the receptance of discrete track, and an
//! unknown the data cannot see.

use rayon::prelude::*;

use railvti_calibrate::{
    Calibration, CalibrationRequest, FitKey, Measurement, Quantity, Synthetic, calibrate,
    synthesize,
};
use railvti_core::scenario::apply_override;
use railvti_core::{Model, Scenario};

/// Four moving forces at the Table 1 car's wheels and static wheel loads
/// (79 800 kg on 8 wheels): the twins' vehicle, a few times cheaper a run
/// than the car, so that 50 noise seeds of two twins stay a minute.
const FORCES: &str = r#"
[vehicle]
kind = "moving_forces"
speed_kmh = 160.0
start_m = 25.0
end_m = 96.0
forces = [
    { offset_m = 0.0, force_kn = 97.86 },
    { offset_m = 2.5, force_kn = 97.86 },
    { offset_m = 19.0, force_kn = 97.86 },
    { offset_m = 21.5, force_kn = 97.86 },
]
[solver]
dt_s = 2e-3
"#;

/// Continuous track with sections of 20, 60 and 150 MPa.
const SECTIONS: &str = r#"
name = "twin-sections"
[track]
length_m = 120.0
element_length_m = 0.5
[track.support]
kind = "continuous"
modulus_mpa = 60.0
[[track.support.sections]]
from_m = 30.0
to_m = 50.0
modulus_mpa = 20.0
[[track.support.sections]]
from_m = 50.0
to_m = 70.0
modulus_mpa = 60.0
[[track.support.sections]]
from_m = 70.0
to_m = 90.0
modulus_mpa = 150.0
"#;

/// Discrete Table 1 track with three hanging sleepers (0.4, 0.8 and 1.2 mm)
/// under the measured stretch and one (1.0 mm) 25 m beyond it.
const VOIDS: &str = r#"
name = "twin-voids"
[track]
length_m = 81.0
element_length_m = 0.15
[track.support]
kind = "discrete"
[[track.support.sleepers]]
from_m = 32.0
to_m = 32.5
void_mm = 0.4
[[track.support.sleepers]]
from_m = 38.0
to_m = 38.5
void_mm = 0.8
[[track.support.sleepers]]
from_m = 44.0
to_m = 44.5
void_mm = 1.2
[[track.support.sleepers]]
from_m = 76.0
to_m = 76.5
void_mm = 1.0
"#;

fn table(parts: &[&str]) -> toml::Table {
    parts.concat().parse().unwrap()
}

fn scenario(t: &toml::Table) -> Scenario {
    Scenario::parse_table_with_overrides(t.clone(), "twin", &[]).unwrap()
}

fn grid(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step).round() as usize;
    (0..=n).map(|i| from + i as f64 * step).collect()
}

fn set(t: &mut toml::Table, key: &str, v: f64) {
    apply_override(t, key, toml::Value::Float(v)).unwrap();
}

fn synth(
    s: &Scenario,
    quantity: Quantity,
    abscissa: Vec<f64>,
    noise: f64,
    seed: u64,
) -> Measurement {
    synthesize(
        s,
        &Synthetic {
            quantity,
            abscissa,
            noise,
            seed,
            sensor_offset_m: 1.22,
            at_m: None,
            phase: true,
        },
        "twin.csv",
    )
    .unwrap()
}

fn request(m: Measurement, fits: &[&str]) -> CalibrationRequest {
    let mut r = CalibrationRequest::new(m);
    r.fits = fits.iter().map(|f| FitKey::parse(f).unwrap()).collect();
    r
}

/// How many of the fits hold `truth[j]` in parameter `j`'s 95 % interval.
fn covered(fits: &[Calibration], truth: &[f64]) -> Vec<usize> {
    (0..truth.len())
        .map(|j| {
            fits.iter()
                .filter(|c| {
                    let (lo, hi) = c.parameters[j].ci95.unwrap();
                    lo <= truth[j] && truth[j] <= hi
                })
                .count()
        })
        .collect()
}

const SEEDS: u64 = 50;

#[test]
fn twin_sections_are_fitted_back_within_their_intervals() {
    let truth_t = table(&[SECTIONS, FORCES]);
    let truth = scenario(&truth_t);
    let keys = [
        "track.support.sections.0.modulus_mpa",
        "track.support.sections.1.modulus_mpa",
        "track.support.sections.2.modulus_mpa",
    ];
    let values = [20.0, 60.0, 150.0];
    // every fit starts from 50 MPa in each section
    let mut start = truth_t.clone();
    for k in keys {
        set(&mut start, k, 50.0);
    }
    let fits: Vec<Calibration> = (0..SEEDS)
        .into_par_iter()
        .map(|seed| {
            let m = synth(
                &truth,
                Quantity::RelativeDeflection,
                grid(28.0, 95.0, 0.25),
                0.05,
                seed,
            );
            let bounded: Vec<String> = keys.iter().map(|k| format!("{k}=1..1000")).collect();
            let fits: Vec<&str> = bounded.iter().map(String::as_str).collect();
            calibrate(&start, "twin", &request(m, &fits)).unwrap()
        })
        .collect();
    let hits = covered(&fits, &values);
    let worst_rel = (0..3)
        .map(|j| {
            fits.iter()
                .map(|c| ((c.parameters[j].value - values[j]) / values[j]).abs())
                .fold(0.0, f64::max)
        })
        .collect::<Vec<_>>();
    eprintln!(
        "sections: covered {hits:?} of {SEEDS}; largest error {worst_rel:?}; std errors {:?}; runs {}",
        fits[0]
            .parameters
            .iter()
            .map(|p| p.std_error.unwrap())
            .collect::<Vec<_>>(),
        fits.iter().map(|c| c.runs).sum::<usize>() as f64 / SEEDS as f64,
    );
    for c in &fits {
        assert!(c.converged, "{}", c.stop);
        assert!(c.all_identified());
        // the noise's level is recovered (sigma 0.05 mm)
        assert!(
            (c.residual_std / 0.05 - 1.0).abs() < 0.15,
            "{}",
            c.residual_std
        );
    }
    for (j, h) in hits.iter().enumerate() {
        assert!(
            *h >= 45,
            "{}: {h} of {SEEDS} intervals hold the truth",
            keys[j]
        );
    }
}

#[test]
fn twin_voids_are_fitted_back_and_a_far_void_is_unidentified() {
    let truth_t = table(&[VOIDS, &FORCES.replace("end_m = 96.0", "end_m = 51.0")]);
    let truth = scenario(&truth_t);
    let keys = [
        "track.support.sleepers.0.void_mm",
        "track.support.sleepers.1.void_mm",
        "track.support.sleepers.2.void_mm",
        "track.support.sleepers.3.void_mm",
    ];
    let values = [0.4, 0.8, 1.2];
    let mut start = truth_t.clone();
    for k in keys {
        set(&mut start, k, 0.6);
    }
    let fits: Vec<Calibration> = (0..SEEDS)
        .into_par_iter()
        .map(|seed| {
            let m = synth(
                &truth,
                Quantity::RailDeflection,
                grid(28.0, 50.0, 0.05),
                0.02,
                1000 + seed,
            );
            let bounded: Vec<String> = keys.iter().map(|k| format!("{k}=0..3")).collect();
            let fits: Vec<&str> = bounded.iter().map(String::as_str).collect();
            calibrate(&start, "twin", &request(m, &fits)).unwrap()
        })
        .collect();
    let hits = covered(&fits, &values);
    eprintln!(
        "voids: covered {hits:?} of {SEEDS}; std errors {:?}; runs {}",
        fits[0]
            .parameters
            .iter()
            .map(|p| p.std_error)
            .collect::<Vec<_>>(),
        fits.iter().map(|c| c.runs).sum::<usize>() as f64 / SEEDS as f64,
    );
    for c in &fits {
        assert!(c.converged, "{}", c.stop);
        assert!(c.parameters[..3].iter().all(|p| p.identified));
        // the void at 76 m, 26 m beyond the last datum, is not seen
        let far = &c.parameters[3];
        assert!(!far.identified && far.std_error.is_none(), "{far:?}");
        assert_eq!(far.value, 0.6, "an unseen unknown keeps its start");
    }
    for (j, h) in hits.iter().enumerate() {
        assert!(
            *h >= 45,
            "{}: {h} of {SEEDS} intervals hold the truth",
            keys[j]
        );
    }
}

/// The static deflection of an infinite Euler-Bernoulli beam on a Winkler
/// foundation under point loads `P_i` at `x_i` (Hetenyi 1946):
/// `w(x) = sum_i P_i beta / (2 k) exp(-beta |x - x_i|) (cos + sin)(beta |x - x_i|)`,
/// `beta = (k / 4 EI)^(1/4)`.
fn winkler_w(x: f64, loads: &[(f64, f64)], k: f64, ei: f64) -> f64 {
    let beta = (k / (4.0 * ei)).powf(0.25);
    loads
        .iter()
        .map(|(xi, p)| {
            let b = beta * (x - xi).abs();
            p * beta / (2.0 * k) * (-b).exp() * (b.cos() + b.sin())
        })
        .sum()
}

#[test]
fn a_modulus_is_recovered_from_closed_form_relative_deflection_within_one_percent() {
    // the Table 1 car at 36 km/h (quasi-static: (v / c_cr)^2 ~ 2e-4) on
    // uniform 40 MPa track, Euler-Bernoulli, no axial force, undamped as the
    // closed form is (the default Rayleigh damping drags the bowl by 0.3 %)
    let text = r#"
name = "winkler"
[track]
length_m = 70.0
element_length_m = 0.25
[track.support]
kind = "continuous"
modulus_mpa = 80.0
[track.damping]
alpha_per_s = 0.0
beta_s = 0.0
[vehicle]
speed_kmh = 36.0
start_m = 32.0
end_m = 40.0
[solver]
dt_s = 2.5e-4
"#;
    let t: toml::Table = text.parse().unwrap();
    let model = Model::build(&scenario(&t)).unwrap();
    let ei = model.rail.ei_n_m2;
    let k_true = 40e6;
    let d = 1.22;
    let chainage = grid(33.0, 40.0, 0.05);
    let value: Vec<f64> = chainage
        .iter()
        .map(|&x| {
            let loads: Vec<(f64, f64)> = model
                .vehicle
                .wheels
                .iter()
                .map(|w| (x - w.offset_m, w.static_load_n))
                .collect();
            (winkler_w(x, &loads, k_true, ei) - winkler_w(x + d, &loads, k_true, ei)) * 1e3
        })
        .collect();
    let m = Measurement {
        path: "closed-form.csv".into(),
        quantity: Quantity::RelativeDeflection,
        abscissa: chainage,
        value,
        phase_deg: None,
    };
    let c = calibrate(
        &t,
        "winkler",
        &request(m, &["track.support.modulus_mpa=5..500"]),
    )
    .unwrap();
    let k = c.parameters[0].value;
    eprintln!(
        "closed form: 40 MPa recovered as {k} MPa ({:+.3} %), rms {} mm, {} runs",
        (k / 40.0 - 1.0) * 100.0,
        c.rms_residual,
        c.runs
    );
    assert!(c.converged, "{}", c.stop);
    assert!((k / 40.0 - 1.0).abs() < 0.01, "{k} MPa");
}

const RECEPTANCE: &str = r#"
name = "receptance"
[track]
length_m = 30.0
element_length_m = 0.1
[track.support]
kind = "discrete"
pad_stiffness_mn_per_m = 200.0
ballast_stiffness_mn_per_m = 46.0
"#;

#[test]
fn pad_and_ballast_stiffness_are_recovered_from_a_receptance() {
    let truth_t: toml::Table = RECEPTANCE.parse().unwrap();
    let truth = scenario(&truth_t);
    let f = railvti_core::receptance::log_spaced(20.0, 1500.0, 80);
    let keys = [
        "track.support.pad_stiffness_mn_per_m=10..2000",
        "track.support.ballast_stiffness_mn_per_m=5..500",
    ];
    let mut start = truth_t.clone();
    set(&mut start, "track.support.pad_stiffness_mn_per_m", 400.0);
    set(&mut start, "track.support.ballast_stiffness_mn_per_m", 25.0);
    let at = |mut r: CalibrationRequest| {
        r.at_m = Some(15.3);
        r
    };
    // noise-free: within 1 %
    let mut exact = synth(&truth, Quantity::Receptance, f.clone(), 0.0, 0);
    exact.abscissa = f.clone();
    let m = Measurement { ..exact };
    let synth_at = |noise: f64, seed: u64| {
        synthesize(
            &truth,
            &Synthetic {
                quantity: Quantity::Receptance,
                abscissa: f.clone(),
                noise,
                seed,
                sensor_offset_m: 1.22,
                at_m: Some(15.3),
                phase: true,
            },
            "receptance.csv",
        )
        .unwrap()
    };
    let _ = m;
    let exact = synth_at(0.0, 0);
    let c = calibrate(&start, "receptance", &at(request(exact, &keys))).unwrap();
    let (pad, ballast) = (c.parameters[0].value, c.parameters[1].value);
    eprintln!(
        "receptance: pad {pad} MN/m, ballast {ballast} MN/m, {} runs",
        c.runs
    );
    assert!((pad / 200.0 - 1.0).abs() < 0.01 && (ballast / 46.0 - 1.0).abs() < 0.01);
    // 5 % noise: the truth within the intervals, in 20 seeds
    let fits: Vec<Calibration> = (0..20u64)
        .into_par_iter()
        .map(|seed| {
            calibrate(
                &start,
                "receptance",
                &at(request(synth_at(0.05, 500 + seed), &keys)),
            )
            .unwrap()
        })
        .collect();
    let hits = covered(&fits, &[200.0, 46.0]);
    eprintln!(
        "receptance, 5 % noise: covered {hits:?} of 20; std errors {:?}",
        fits[0]
            .parameters
            .iter()
            .map(|p| p.std_error.unwrap())
            .collect::<Vec<_>>()
    );
    assert!(hits.iter().all(|h| *h >= 17), "{hits:?}");
}

#[test]
fn a_field_of_sections_is_fitted_back() {
    // truth: 12 sections of 25 m, log-uniform between 20 and 150 MPa
    let moduli = [
        35.0, 80.0, 60.0, 150.0, 110.0, 25.0, 40.0, 70.0, 130.0, 90.0, 20.0, 55.0,
    ];
    let mut text = String::from(
        "name = \"field\"\n[track]\nlength_m = 360.0\nelement_length_m = 0.5\n[track.support]\nkind = \"continuous\"\nmodulus_mpa = 60.0\n",
    );
    for (j, e) in moduli.iter().enumerate() {
        text.push_str(&format!(
            "[[track.support.sections]]\nfrom_m = {}\nto_m = {}\nmodulus_mpa = {e}\n",
            25.0 + 25.0 * j as f64,
            50.0 + 25.0 * j as f64
        ));
    }
    let forces = FORCES.replace("end_m = 96.0", "end_m = 326.0");
    let truth = scenario(&table(&[&text, &forces]));
    let m = synth(
        &truth,
        Quantity::RelativeDeflection,
        grid(25.0, 323.0, 0.25),
        0.05,
        7,
    );
    let start = table(&[
        "name = \"field\"\n[track]\nlength_m = 360.0\nelement_length_m = 0.5\n[track.support]\nkind = \"continuous\"\nmodulus_mpa = 60.0\n",
        &forces,
    ]);
    let mut r = CalibrationRequest::new(m);
    r.field = Some(
        railvti_calibrate::FieldRequest::parse("track.support.modulus_mpa=5..500", 25.0).unwrap(),
    );
    let c = calibrate(&start, "field", &r).unwrap();
    eprintln!(
        "field: {} iterations, {} runs, weight {:?}, {}",
        c.iterations, c.runs, c.smoothness_weight, c.stop
    );
    assert!(c.converged, "{}", c.stop);
    let fitted: Vec<_> = c.field().collect();
    assert_eq!(fitted.len(), moduli.len());
    let mut inside = 0;
    for (p, truth) in fitted.iter().zip(moduli) {
        let (lo, hi) = p.ci95.unwrap();
        let se = p.std_error.unwrap();
        eprintln!(
            "  {:?}: {:.2} MPa [{lo:.2}, {hi:.2}], truth {truth}",
            p.section_m, p.value
        );
        inside += usize::from(lo <= truth && truth <= hi);
        assert!(
            (p.value - truth).abs() < 4.0 * se,
            "{:?}: {} against {truth}",
            p.section_m,
            p.value
        );
    }
    // 95 % intervals: 10 of 12 or more hold the truth unless the method is off
    // (the binomial probability of fewer is 2 %)
    assert!(inside >= 10, "{inside} of 12");
    eprintln!("field: {inside} of 12 intervals hold the truth");
}

#[test]
fn a_dip_is_recovered_from_the_axle_box_acceleration() {
    // the Table 1 car at 160 km/h over a 1 m V-dip of 0.8 mm at 30 m
    let text = r#"
name = "axle-box"
[track]
length_m = 50.0
element_length_m = 0.25
[track.support]
kind = "continuous"
modulus_mpa = 62.3
[vehicle]
speed_kmh = 160.0
start_m = 25.0
end_m = 36.0
[solver]
dt_s = 2.5e-4
[[irregularity]]
kind = "v_dip"
x_m = 30.0
depth_mm = 0.8
length_m = 1.0
"#;
    let truth_t: toml::Table = text.parse().unwrap();
    let truth = scenario(&truth_t);
    let t_end: f64 = 11.0 / (160.0 / 3.6);
    let times = grid(0.0, (t_end * 1e3).floor() / 1e3, 5e-4);
    let mut start = truth_t.clone();
    set(&mut start, "irregularity.0.depth_mm", 0.5);
    let fit = ["irregularity.0.depth_mm=0.01..5"];
    let exact = synth(&truth, Quantity::AxleBoxAcceleration, times.clone(), 0.0, 0);
    let c = calibrate(&start, "axle-box", &request(exact, &fit)).unwrap();
    let depth = c.parameters[0].value;
    eprintln!("axle box: 0.8 mm recovered as {depth} mm, {} runs", c.runs);
    assert!((depth / 0.8 - 1.0).abs() < 0.01, "{depth}");
    // noise of 2 m/s^2 (the dip's peak is tens of m/s^2): the truth within the interval
    let noisy = synth(&truth, Quantity::AxleBoxAcceleration, times, 2.0, 11);
    let c = calibrate(&start, "axle-box", &request(noisy, &fit)).unwrap();
    let (lo, hi) = c.parameters[0].ci95.unwrap();
    eprintln!(
        "axle box, noise 2 m/s^2: {} mm [{lo}, {hi}]",
        c.parameters[0].value
    );
    assert!(lo <= 0.8 && 0.8 <= hi);
}
