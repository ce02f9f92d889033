//! `/tf`: the frame `car` that a 3D panel follows. Checked against the wheels'
//! contact positions of the same steps (an independent record of where the
//! car is), on the baseline and on a moving window along a 10 km line.

use std::collections::BTreeMap;
use std::path::Path;

use railvti::Scenario;
use railvti::log::channels::tf::{self, FrameTransform};
use railvti::log::messages::WheelRailContact;
use railvti::log::read_messages;
use railvti::log::schemas::WHEEL_RAIL;

use crate::common::in_process_log::log_run;
use crate::common::run::temp_dir;

/// Logs `scenario` into `dir/run.mcap` and returns the `/tf` messages and the
/// contact messages by log time.
fn log(
    scenario: &Scenario,
    dir: &Path,
) -> (Vec<(u64, FrameTransform)>, BTreeMap<u64, WheelRailContact>) {
    let path = log_run(scenario, dir);
    let frames = read_messages::<FrameTransform>(&path, tf::TOPIC)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let contacts = read_messages::<WheelRailContact>(&path, WHEEL_RAIL)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    (frames, contacts)
}

/// The frame is midway between the first car's leading and trailing wheel at
/// every message, moves forward only, and names `track` and `car`.
fn assert_follows_the_car(
    frames: &[(u64, FrameTransform)],
    contacts: &BTreeMap<u64, WheelRailContact>,
) {
    assert!(frames.len() > 2, "{} /tf messages", frames.len());
    let mut last_x = f64::NEG_INFINITY;
    for (t, f) in frames {
        assert_eq!(
            (f.parent_frame_id.as_str(), f.child_frame_id.as_str()),
            ("track", "car")
        );
        let c = &contacts[t];
        let car1: Vec<f64> = c
            .wheels
            .iter()
            .filter(|w| w.wheel.starts_with("car1."))
            .map(|w| w.x_m)
            .collect();
        let lead = car1.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let trail = car1.iter().copied().fold(f64::INFINITY, f64::min);
        let x = f.translation.x;
        assert!(
            (x - 0.5 * (lead + trail)).abs() < 1e-9,
            "t = {t} ns: frame at {x} m, wheels of car 1 from {trail} to {lead} m"
        );
        assert_eq!((f.translation.y, f.translation.z), (0.0, 0.0));
        assert_eq!(
            (f.rotation.x, f.rotation.y, f.rotation.z, f.rotation.w),
            (0.0, 0.0, 0.0, 1.0)
        );
        assert!(x >= last_x, "the frame moved back: {last_x} -> {x} m");
        last_x = x;
    }
}

#[test]
fn the_car_frame_stays_midway_between_the_first_cars_wheels() {
    let dir = temp_dir("tf", "baseline");
    let mut s = Scenario::default();
    s.vehicle.end_m = s.vehicle.start_m + 2.0;
    let (frames, contacts) = log(&s, &dir);
    assert_follows_the_car(&frames, &contacts);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn on_a_long_line_the_car_frame_follows_the_car_past_the_window_moves() {
    let dir = temp_dir("tf", "long-line");
    let text = std::fs::read_to_string("samples/long-line.toml").unwrap();
    let mut s = Scenario::from_toml(&text, "long-line.toml").unwrap();
    // 60 m of travel near the far end: the window moves several times
    s.vehicle.start_m = 9_800.0;
    s.vehicle.end_m = 9_860.0;
    let (frames, contacts) = log(&s, &dir);
    assert_follows_the_car(&frames, &contacts);
    let (first, last) = (
        frames[0].1.translation.x,
        frames[frames.len() - 1].1.translation.x,
    );
    assert!(
        first < 9_800.0 && last > 9_840.0,
        "the frame went from {first} to {last} m"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
