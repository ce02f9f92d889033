//! The wheel's filter on rail-fixed defects (`contact.filter =
//! "wheel_curvature"`) against the geometric construction: the circle of the
//! wheel's radius resting on the rail profile, computed from the profile's
//! straight pieces (a circle tangent to a piece where the tangent point lies
//! on it, else resting on a piece's end), independently of the filter's grid
//! and search; a long smooth wave, which must pass almost unchanged; and the
//! filter in a run.

use std::sync::Arc;

use railvti_core::model::excitation::rail_profile::Profile;
use railvti_core::model::excitation::wheel_filter::FILTER_STEP_M;
use railvti_core::model::excitation::{FilteredRailProfile, RailProfile};
use railvti_core::scenario::{ContactFilter, Irregularity};
use railvti_core::{Model, Scenario};

use crate::common;

const R: f64 = 0.46;

/// The wheel centre's drop (from `R` over a straight rail) when it stands over
/// `xc` on the polyline rail profile `r` (vertices `(x, r)`, `r` positive
/// lowering the rail top; the rail top is `-r`): the highest of the centres of
/// the circles of radius `R` that touch a piece or a vertex.
fn construction(vertices: &[(f64, f64)], xc: f64) -> f64 {
    let mut height = f64::NEG_INFINITY;
    for w in vertices.windows(2) {
        let ((xa, ra), (xb, rb)) = (w[0], w[1]);
        let (ya, yb) = (-ra, -rb);
        // tangent to the piece: the centre lies R from the line, along its normal
        let g = (yb - ya) / (xb - xa);
        let norm = (1.0 + g * g).sqrt();
        let touch_x = xc + g * R / norm;
        if (xa..=xb).contains(&touch_x) {
            height = height.max(ya + g * (xc - xa) + R * norm);
        }
    }
    for &(x, rv) in vertices {
        let s = x - xc;
        if s.abs() <= R {
            height = height.max(-rv + (R * R - s * s).sqrt());
        }
    }
    R - height
}

/// The filter of `parts` over `from..=to`, and the largest difference from the
/// construction on the polyline `vertices` at the filter's grid points and
/// between them (at a third of a grid step, and at the kinks' chainages).
fn compare(parts: Vec<Profile>, vertices: &[(f64, f64)], from: f64, to: f64) -> (f64, f64) {
    let raw = Arc::new(RailProfile::new(parts));
    let filtered = FilteredRailProfile::new(raw, R, from, to);
    let (mut at_nodes, mut between): (f64, f64) = (0.0, 0.0);
    let n = ((to - from) / FILTER_STEP_M).round() as usize;
    for i in 0..n {
        let x = from + i as f64 * FILTER_STEP_M;
        at_nodes = at_nodes.max((filtered.at(x) - construction(vertices, x)).abs());
        let third = x + FILTER_STEP_M / 3.0;
        between = between.max((filtered.at(third) - construction(vertices, third)).abs());
    }
    for &(x, _) in vertices {
        if (from..to).contains(&x) {
            between = between.max((filtered.at(x) - construction(vertices, x)).abs());
        }
    }
    (at_nodes, between)
}

#[test]
fn a_v_dip_and_a_step_are_met_as_the_wheel_meets_them() {
    // the paper's V dip, 2 mm over 1 m, and a short deep one, 3 mm over 20 mm
    // (a joint gap's dip), which the wheel bridges
    for (depth, length) in [(2e-3, 1.0), (3e-3, 0.02)] {
        let x0 = 10.0;
        let parts = vec![Profile::VDip {
            x_m: x0,
            depth_m: depth,
            half_length_m: 0.5 * length,
        }];
        let vertices = [
            (x0 - 2.0, 0.0),
            (x0 - 0.5 * length, 0.0),
            (x0, depth),
            (x0 + 0.5 * length, 0.0),
            (x0 + 2.0, 0.0),
        ];
        let (at_nodes, between) = compare(parts.clone(), &vertices, x0 - 1.00037, x0 + 1.0);
        let bottom = construction(&vertices, x0);
        eprintln!(
            "V dip {:.0} mm over {length} m: filter - construction {at_nodes:.2e} m at the grid \
             points, {between:.2e} m between them; the wheel centre drops {:.4} mm at the bottom",
            depth * 1e3,
            bottom * 1e3
        );
        assert!(at_nodes <= 1e-9, "{at_nodes}");
        assert!(between <= 1e-9, "{between}");
        assert!(bottom < depth);
    }
    // the short dip is bridged: the wheel touches both edges, its centre
    // drops by the rise of its circle at 10 mm, 0.109 mm instead of 3
    let short = construction(
        &[
            (9.0, 0.0),
            (9.99, 0.0),
            (10.0, 3e-3),
            (10.01, 0.0),
            (11.0, 0.0),
        ],
        10.0,
    );
    assert!(
        (short - (R - (R * R - 1e-4).sqrt())).abs() < 1e-12,
        "{short}"
    );
    // a step up of 1 mm at 10 m (a measured profile: the rail top rises over
    // 10 um, then stays up beyond the table)
    let step = vec![(0.0, 0.0), (10.0, 0.0), (10.00001, -1e-3), (30.0, -1e-3)];
    let parts = vec![Profile::Measured {
        x_m: step.iter().map(|p| p.0).collect(),
        r_m: step.iter().map(|p| p.1).collect(),
    }];
    let (at_nodes, between) = compare(parts, &step, 9.0, 11.0);
    eprintln!(
        "step of 1 mm: filter - construction {at_nodes:.2e} m at the grid points, {between:.2e} m between them"
    );
    assert!(at_nodes <= 1e-9, "{at_nodes}");
    assert!(between <= 1e-9, "{between}");
    // the wheel starts to climb 30 mm before the step (sqrt(2 R e - e^2))
    let climb = (2.0 * R * 1e-3 - 1e-6f64).sqrt();
    assert!(construction(&step, 10.0 - climb + 1e-4) < 0.0);
    assert_eq!(construction(&step, 10.0 - climb - 1e-4), 0.0);
}

#[test]
fn a_long_smooth_wave_passes_the_filter_almost_unchanged() {
    // a cosine dip of 2 mm over 20 m: its curvature is far below the wheel's
    let (depth, length, x0) = (2e-3, 20.0, 30.0);
    let raw = Arc::new(RailProfile::new(vec![Profile::CosineDip {
        x_m: x0,
        depth_m: depth,
        length_m: length,
    }]));
    let filtered = FilteredRailProfile::new(Arc::clone(&raw), R, x0 - 12.0, x0 + 12.0);
    // the contact point moves off the vertical, lifting the centre by about
    // R r'^2 / 2, at most R (pi d / L)^2 / 2
    let lift = R * (std::f64::consts::PI * depth / length).powi(2) / 2.0;
    let mut worst: f64 = 0.0;
    for i in 0..24_000 {
        let x = x0 - 12.0 + i as f64 * 1e-3;
        let (f, r) = (filtered.at(x), raw.at(x));
        assert!(f <= r + 1e-15, "{x}: the filter never deepens the profile");
        worst = worst.max(r - f);
    }
    eprintln!(
        "cosine dip of 2 mm over 20 m: largest change {worst:.3e} m ({:.2e} of its depth; R r'^2/2 at most {lift:.3e} m)",
        worst / depth
    );
    assert!(worst <= 1.05 * lift, "{worst} vs {lift}");
    assert!(worst < 2e-5 * depth);
}

#[test]
fn the_filter_is_what_the_wheels_meet_in_a_run_and_raw_is_the_default() {
    let mut s = Scenario::default();
    assert_eq!(s.contact.filter, ContactFilter::Raw);
    s.vehicle.end_m = s.vehicle.start_m + 4.0;
    s.irregularity = vec![Irregularity::VDip {
        x_m: 27.5,
        depth_mm: 2.0,
        length_m: 0.04,
    }];
    let raw = common::wheel_history(&Model::build(&s).unwrap());
    s.contact.filter = ContactFilter::WheelCurvature;
    let model = Model::build(&s).unwrap();
    let filtered = common::wheel_history(&model);
    let profile = FilteredRailProfile::new(
        Arc::new(RailProfile::new(vec![Profile::VDip {
            x_m: 27.5,
            depth_m: 2e-3,
            half_length_m: 0.02,
        }])),
        R,
        0.0,
        60.0,
    );
    let mut deepest: (f64, f64) = (0.0, 0.0);
    for (a, b) in raw.iter().zip(&filtered) {
        for (wa, wb) in a.iter().zip(b) {
            assert!((wb.irregularity_m - profile.at(wb.x_m)).abs() < 1e-12);
            deepest = (
                deepest.0.max(wa.irregularity_m),
                deepest.1.max(wb.irregularity_m),
            );
        }
    }
    eprintln!(
        "a 2 mm V dip over 40 mm: the wheels meet {:.3} mm of it raw, {:.3} mm through the filter",
        deepest.0 * 1e3,
        deepest.1 * 1e3
    );
    // bridged: the circle touches both edges 20 mm apart
    assert!(deepest.1 < 0.5e-3 && deepest.0 > 1.9e-3, "{deepest:?}");
    // validated with the rest of the scenario
    let e = Scenario::from_toml("[contact]\nwheel_radius_m = 0.1\n", "f.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("contact.wheel_radius_m = 0.1") && e.contains("(0.2, 1.0] m"),
        "{e}"
    );
    let e = Scenario::from_toml("[contact]\nfilter = \"smooth\"\n", "f.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("raw") && e.contains("wheel_curvature"), "{e}");
}

#[test]
fn on_a_random_profile_the_filter_is_the_construction_on_its_samples() {
    // FRA class 4 over 20 m, wavelengths from 0.1 m: the filter's search,
    // which passes over groups of samples that cannot hold the contact point,
    // against the construction over every 1 mm sample within R
    let mut raw = RailProfile::from_scenario(&[Irregularity::Random {
        spectrum: railvti_core::scenario::Spectrum::FraClass4,
        seed: 3,
        min_wavelength_m: 0.1,
        max_wavelength_m: 20.0,
        harmonics: 200,
    }])
    .unwrap();
    raw.tabulate(0.0, 20.0);
    let raw = Arc::new(raw);
    let (from, to) = (5.0, 7.0);
    let filtered = FilteredRailProfile::new(Arc::clone(&raw), R, from, to);
    let h = FILTER_STEP_M;
    let mut worst: f64 = 0.0;
    let mut lifted: f64 = 0.0;
    for i in (0..2000).step_by(7) {
        let xc = from + i as f64 * h;
        let k0 = ((xc - R - from) / h).floor() as i64 - 1;
        let k1 = ((xc + R - from) / h).ceil() as i64 + 1;
        let vertices: Vec<(f64, f64)> = (k0..=k1)
            .map(|k| {
                let x = from + k as f64 * h;
                (x, raw.at(x))
            })
            .collect();
        let f = filtered.at(xc);
        worst = worst.max((f - construction(&vertices, xc)).abs());
        lifted = lifted.max(raw.at(xc) - f);
    }
    eprintln!(
        "random FRA class 4: filter - construction at most {worst:.2e} m; the filter lifts the profile by up to {:.3} mm",
        lifted * 1e3
    );
    assert!(worst <= 1e-12, "{worst}");
}
