//! `/track/sleepers` against closed-form statics and the other channels: at
//! rest the support carries the wheels' loads, whatever carries the rail
//! (sleepers or a foundation), and each sleeper's pad and ballast the same
//! force; the sleepers' forces are those the probes report through the same
//! force law; a hanging sleeper's void is open exactly while its ballast
//! carries nothing.

use std::path::Path;

use railvti::log::channels::{deflection, sleepers};
use railvti::log::messages::{TrackProbes, TrackSleepers, WheelRailContact};
use railvti::log::schemas::{TRACK_PROBES, WHEEL_RAIL};
use railvti::log::{OutputSettings, read_messages};
use railvti::{Model, Scenario};

use crate::common::in_process_log::log_run;
use crate::common::run::temp_dir;

fn messages<T: serde::de::DeserializeOwned>(path: &Path, topic: &str) -> Vec<T> {
    read_messages::<T>(path, topic)
        .unwrap()
        .map(|m| m.unwrap().1)
        .collect()
}

fn hanging_sleepers() -> Scenario {
    let text = std::fs::read_to_string("samples/hanging-sleepers.toml").unwrap();
    let mut s = Scenario::from_toml_with_overrides(&text, "hanging-sleepers.toml", &[]).unwrap();
    // the leading wheel from 33 m, past the three hanging sleepers
    // (34.5-35.7 m); the trailing wheel 17.5 m behind is 15 m from the end
    s.vehicle.start_m = 33.0;
    s.vehicle.end_m = 37.0;
    let mut output = OutputSettings::of(&s, "hanging-sleepers.toml").unwrap();
    output.deflection_rate_hz = 2000.0;
    s.output = output.to_table();
    s
}

/// `s` crawling (0.01 km/h) for a few steps: the moving static start is then
/// the static equilibrium (its velocities scale with the speed, its inertia
/// with the speed squared).
fn at_rest(mut s: Scenario) -> Scenario {
    s.vehicle.speed_kmh = 0.01;
    s.vehicle.end_m = s.vehicle.start_m + 1e-6;
    s
}

/// Sum of the wheels' contact forces of the first message (the static start).
fn static_wheel_load_n(path: &Path) -> f64 {
    let contact: Vec<WheelRailContact> = messages(path, WHEEL_RAIL);
    assert_eq!(contact[0].step, 0);
    contact[0].wheels.iter().map(|w| w.force_n).sum()
}

#[test]
fn at_rest_the_sleepers_carry_the_wheels_pad_and_ballast_alike() {
    let dir = temp_dir("sleepers", "discrete-static");
    let path = log_run(&at_rest(hanging_sleepers()), &dir);
    let m0 = &messages::<TrackSleepers>(&path, sleepers::TOPIC)[0];
    assert_eq!(m0.step, 0);
    let n = m0.x_m.len();
    assert!(n > 90, "{n} sleepers on 60 m");
    assert!(m0.bay_x_m.is_empty() && m0.foundation_force_n.is_empty());
    for a in [
        &m0.pad_force_n,
        &m0.ballast_force_n,
        &m0.displacement_m,
        &m0.velocity_m_per_s,
    ] {
        assert_eq!(a.len(), n);
    }
    assert_eq!(m0.void_open.len(), n);
    // the rail's ends, 15 m and more from any wheel, carry nothing left
    let load = static_wheel_load_n(&path);
    let pads: f64 = m0.pad_force_n.iter().sum();
    let ballast: f64 = m0.ballast_force_n.iter().sum();
    println!("at rest: wheels {load:.3} N, pads {pads:.3} N, ballast {ballast:.3} N");
    assert!(((pads - load) / load).abs() < 1e-6, "{pads} vs {load}");
    assert!(
        ((ballast - load) / load).abs() < 1e-6,
        "{ballast} vs {load}"
    );
    for i in 0..n {
        assert!(
            (m0.pad_force_n[i] - m0.ballast_force_n[i]).abs() <= 1e-6 * load,
            "sleeper {i} at {} m: pad {} N, ballast {} N",
            m0.x_m[i],
            m0.pad_force_n[i],
            m0.ballast_force_n[i]
        );
    }
    // the hanging sleepers, away from the wheels, hang: open, carrying nothing
    for x in [34.5, 35.1, 35.7] {
        let i = (0..n).find(|&i| (m0.x_m[i] - x).abs() < 1e-6).unwrap();
        assert!(m0.void_open[i], "{x} m");
        assert_eq!(m0.ballast_force_n[i], 0.0);
    }
}

#[test]
fn a_void_is_open_exactly_while_its_ballast_carries_nothing_and_the_probes_agree() {
    let dir = temp_dir("sleepers", "discrete");
    let path = log_run(&hanging_sleepers(), &dir);
    let all: Vec<TrackSleepers> = messages(&path, sleepers::TOPIC);
    let profiles: Vec<serde_json::Value> = messages(&path, deflection::TOPIC);
    assert_eq!(all.len(), profiles.len(), "at the rail-shape rate");
    let n = all[0].x_m.len();
    let hanging: Vec<usize> = (0..n)
        .filter(|&i| {
            [34.5, 35.1, 35.7]
                .iter()
                .any(|x| (all[0].x_m[i] - x).abs() < 1e-6)
        })
        .collect();
    assert_eq!(hanging.len(), 3, "{:?}", all[0].x_m);
    let mut closed = 0;
    for m in &all {
        for i in 0..n {
            let carries = m.ballast_force_n[i] > 0.0;
            if hanging.contains(&i) {
                assert_eq!(m.void_open[i], !carries, "step {} sleeper {i}", m.step);
                closed += usize::from(carries);
            } else {
                assert!(!m.void_open[i], "a bonded sleeper is never open");
            }
        }
    }
    assert!(closed > 0, "no hanging sleeper ever touched its ballast");

    // the probes over the sleepers report the same forces (one force law)
    let probes: Vec<TrackProbes> = messages(&path, TRACK_PROBES);
    let mut compared = 0;
    for m in &all {
        let Some(p) = probes.iter().find(|p| p.step == m.step) else {
            continue;
        };
        for probe in &p.probes {
            let i = (0..n)
                .find(|&i| Some(m.x_m[i]) == probe.sleeper_x_m)
                .unwrap();
            assert_eq!(probe.pad_force_n, Some(m.pad_force_n[i]));
            assert_eq!(probe.ballast_force_n, Some(m.ballast_force_n[i]));
            assert_eq!(probe.sleeper_displacement_m, Some(m.displacement_m[i]));
            compared += 1;
        }
    }
    assert!(compared > 50, "{compared}");
}

#[test]
fn at_rest_the_foundation_carries_the_wheels_in_the_bays_under_them() {
    let dir = temp_dir("sleepers", "continuous");
    let mut s = Scenario::default();
    // the wheels 15 m and more from the rail's pinned ends, which then carry
    // nothing (the deflection decays over about a metre)
    s.track.length_m = 60.0;
    s.vehicle.start_m = 40.0;
    let s = at_rest(s);
    let path = log_run(&s, &dir);
    let model = Model::build(&s).unwrap();
    let m0 = &messages::<TrackSleepers>(&path, sleepers::TOPIC)[0];
    assert!(m0.x_m.is_empty() && m0.pad_force_n.is_empty());
    let bays = model.layout.elements;
    assert_eq!(m0.bay_x_m.len(), bays);
    assert_eq!(m0.foundation_force_n.len(), bays);
    let l = model.layout.element_length_m;
    assert!((m0.bay_x_m[0] - l / 2.0).abs() < 1e-9);
    // eq. 1 integrated over the rail: the foundation carries the wheels
    let load = static_wheel_load_n(&path);
    let carried: f64 = m0.foundation_force_n.iter().sum();
    println!("at rest: wheels {load:.3} N, foundation {carried:.3} N over {bays} bays");
    assert!(
        ((carried - load) / load).abs() < 1e-6,
        "{carried} vs {load}"
    );
    // the most loaded bay is one a wheel stands on
    let contact: Vec<WheelRailContact> = messages(&path, WHEEL_RAIL);
    let most = (0..bays)
        .max_by(|&a, &b| m0.foundation_force_n[a].total_cmp(&m0.foundation_force_n[b]))
        .unwrap();
    assert!(
        contact[0]
            .wheels
            .iter()
            .any(|w| (w.x_m - m0.bay_x_m[most]).abs() <= l),
        "bay {most} at {} m",
        m0.bay_x_m[most]
    );
}
