//! The wheel flats' strikes on the step view and their impact peaks (issue
//! 15: "the log marks each impact (time, chainage, wheel)"): every strike
//! once, where and when the flat's centre is under its wheel, none without
//! flats; each impact's peak the largest force of its wheel over its window.

use std::f64::consts::PI;

use railvti_core::WheelState;
use railvti_core::model::excitation::Strike;
use railvti_core::scenario::{BeamTheory, FlatProfile, SupportKind, WheelFlat as FlatSpec};
use railvti_core::{Impact, ImpactWindows, WINDOW_PERIODS};
use railvti_core::{Model, Scenario, simulate};
use railvti_core::{Observer, ObserverError, StepView};

/// Every step's strikes, wheels and time; the impacts as they close.
#[derive(Default)]
struct Record {
    strikes: Vec<(usize, Strike)>,
    wheels: Vec<(f64, Vec<WheelState>)>,
    impacts: Vec<Impact>,
    windows: Option<ImpactWindows>,
}

impl Observer for Record {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        let windows = self
            .windows
            .get_or_insert_with(|| ImpactWindows::new(v.model));
        self.impacts.extend_from_slice(windows.observe(v));
        self.strikes.extend(v.strikes.iter().map(|s| (v.step, *s)));
        self.wheels.push((v.t_s, v.wheels.to_vec()));
        Ok(())
    }
    fn finish(&mut self, _m: &Model, _o: &railvti_core::RunOutcome) -> Result<(), ObserverError> {
        if let Some(w) = &mut self.windows {
            self.impacts.extend_from_slice(w.finish());
        }
        Ok(())
    }
}

fn record(s: &Scenario) -> (Model, Record) {
    let model = Model::build(s).unwrap();
    let mut r = Record::default();
    let out = simulate(&model, &mut [&mut r], None).unwrap();
    assert_eq!(out.status.label(), "complete");
    (model, r)
}

fn sample() -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../samples/wheel-flat.toml");
    Scenario::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap()
}

#[test]
fn the_sample_strikes_five_times_at_the_flat_centre_passings_once_each() {
    let s = sample();
    let (model, r) = record(&s);
    let c = 2.0 * PI * 0.46;
    let dt = model.dt_s;
    assert_eq!(r.strikes.len(), 5, "{:?}", r.strikes);
    for (n, (step, st)) in r.strikes.iter().enumerate() {
        let travelled = 0.46 * PI / 2.0 + n as f64 * c;
        let x = s.vehicle.start_m + travelled;
        assert_eq!((st.wheel, st.excitation, st.flat), (0, 1, Some(0)));
        assert!((st.travelled_m - travelled).abs() < 1e-12, "{st:?}");
        assert!((st.x_m - x).abs() < 1e-12, "{st:?}");
        assert_eq!(st.period_m, c);
        // the leading wheel at constant speed: t = travelled / v, inside its step
        let t = travelled / model.speed_m_per_s;
        assert!((st.t_s - t).abs() < 1e-9, "{} vs {t}", st.t_s);
        assert!(st.t_s > (*step as f64 - 1.0) * dt && st.t_s <= *step as f64 * dt + 1e-15);
        // the wheel passed the strike in this step, not before
        let (x0, x1) = (r.wheels[step - 1].1[0].x_m, r.wheels[*step].1[0].x_m);
        assert!(x0 < st.x_m && st.x_m <= x1, "{x0} {} {x1}", st.x_m);
    }
    // the first strike's chainage: the sample's comment, 28.72 m
    assert!((r.strikes[0].1.x_m - 28.72).abs() < 0.005);
}

#[test]
fn impact_peaks_are_the_largest_force_of_the_wheel_in_each_window() {
    let s = sample();
    let (model, r) = record(&s);
    let p0 = model.vehicle.wheels[0].static_load_n;
    assert_eq!(r.impacts.len(), 5);
    let window_m = WINDOW_PERIODS * 2.0 * PI * 0.46;
    for (i, st) in r.impacts.iter().zip(&r.strikes) {
        assert_eq!(i.strike, st.1);
        assert!(i.complete, "{i:?}");
        assert_eq!(i.static_load_n, p0);
        // independently: the max over the steps from the strike's to the
        // window's end (the first step at or past the strike)
        let (peak, at_t, at_x) = r
            .wheels
            .iter()
            .skip(st.0)
            .take_while(|(_, w)| w[0].x_m - i.strike.x_m <= window_m)
            .map(|(t, w)| (w[0].force_n, *t, w[0].x_m))
            .fold(
                (f64::NEG_INFINITY, 0.0, 0.0),
                |a, b| if b.0 > a.0 { b } else { a },
            );
        assert_eq!((i.peak_force_n, i.peak_t_s, i.peak_x_m), (peak, at_t, at_x));
        // the trailing edge's strike: 4.1-4.4 static (417 kN, as an
        // independent model of the same car and track gives), within the
        // flat's half length after its centre (crates/core/tests/wheel_flat.rs)
        assert!(peak > 4.1 * p0 && peak < 4.4 * p0, "{peak}");
        assert!((0.0..0.025).contains(&(at_x - i.strike.x_m)), "{at_x}");
        assert!(i.window_end_t_s > i.peak_t_s);
    }
}

#[test]
fn a_window_open_at_the_end_is_handed_on_incomplete_and_no_flat_no_strike() {
    let mut s = sample();
    // the run ends 0.1 m after the first strike (28.72 m)
    s.vehicle.end_m = 28.82;
    let (_, r) = record(&s);
    assert_eq!(r.strikes.len(), 1);
    assert_eq!(r.impacts.len(), 1);
    assert!(!r.impacts[0].complete);
    assert_eq!(r.impacts[0].window_end_t_s, r.wheels.last().unwrap().0);
    // two flats 3 degrees apart on one wheel: the second strike closes the
    // first one's window, the wheels without a flat are never struck
    let mut s = sample();
    s.vehicle.wheel_flats.push(FlatSpec {
        start_angle_deg: 93.0,
        profile: FlatProfile::Worn,
        ..s.vehicle.wheel_flats[0].clone()
    });
    let (_, r) = record(&s);
    assert_eq!(r.strikes.len(), 10);
    assert!(r.strikes.iter().all(|(_, st)| st.wheel == 0));
    assert_eq!(r.impacts.len(), 10);
    for pair in r.impacts.chunks(2) {
        assert_eq!(
            (pair[0].strike.flat, pair[1].strike.flat),
            (Some(0), Some(1))
        );
        assert!(pair[0].window_end_t_s < pair[1].strike.t_s);
    }
    // without flats: no strike at any step
    s.vehicle.wheel_flats.clear();
    let (_, r) = record(&s);
    assert!(r.strikes.is_empty() && r.impacts.is_empty());
}

/// The impact peak of the sample's first strike (28.72 m) at `speed_kmh`,
/// as the log's `peak_force_n` has it, over the static load.
fn first_impact_factor(
    speed_kmh: f64,
    beam: BeamTheory,
    support: SupportKind,
    profile: FlatProfile,
) -> f64 {
    let mut s = sample();
    s.vehicle.speed_kmh = speed_kmh;
    s.vehicle.end_m = 29.6; // the first window closes at 29.45 m
    s.track.rail.beam = beam;
    s.track.support.kind = support;
    s.vehicle.wheel_flats[0].profile = profile;
    let (_, r) = record(&s);
    assert_eq!(r.impacts.len(), 1);
    assert!(r.impacts[0].complete);
    r.impacts[0].peak_force_n / r.impacts[0].static_load_n
}

/// The trends the literature reports for a flat's impact, which do not hinge
/// on the exact parameters: over a speed range above the low-speed regime
/// the peak rises with speed ("over a certain speed, the maximum wheel-rail
/// force is increasing with the vehicle speed"; Steenbergen 2008, "The role
/// of the contact geometry in wheel-rail impact due to wheel flats: Part
/// II": approximately linear in speed where inertia governs), and the worn
/// (rounded) flat strikes less hard than the new one of its length (the
/// impact grows with the wheel-centre trajectory's curvature, Steenbergen;
/// Wu and Thompson 2002). For 50 mm on the Table 1 car, 40-120 km/h, both
/// beam theories, continuous and discrete support.
#[test]
fn impact_peaks_rise_with_speed_and_the_worn_flat_strikes_less_hard() {
    for support in [SupportKind::Continuous, SupportKind::Discrete] {
        for beam in [BeamTheory::EulerBernoulli, BeamTheory::Timoshenko] {
            let mut last = 0.0;
            for speed in [40.0, 80.0, 120.0] {
                let new = first_impact_factor(speed, beam, support, FlatProfile::New);
                let worn = first_impact_factor(speed, beam, support, FlatProfile::Worn);
                eprintln!(
                    "{support:?} {beam:?} {speed} km/h: new {new:.3}, worn {worn:.3} x static"
                );
                // rising by at least 10 % a step (measured 14 to 50 %)
                assert!(
                    new > 1.1 * last,
                    "{support:?} {beam:?} {speed}: {new} after {last}"
                );
                assert!(
                    worn < new,
                    "{support:?} {beam:?} {speed}: worn {worn} new {new}"
                );
                last = new;
            }
        }
    }
}

/// The impact grows with the flat's depth (the trajectory's curvature grows
/// with it; Wu and Thompson 2002 model the rounded flat's impact as rising
/// with its depth): rounded flats of 50 mm, 0.1 to 0.68 mm deep (the
/// sagitta), at 80 km/h on both supports.
#[test]
fn impact_peaks_rise_with_the_flats_depth() {
    for support in [SupportKind::Continuous, SupportKind::Discrete] {
        let mut last = 0.0;
        for depth_mm in [0.1, 0.2, 0.34, 0.5, 0.6798] {
            let mut s = sample();
            s.vehicle.end_m = 29.6;
            s.track.support.kind = support;
            s.vehicle.wheel_flats[0].profile = FlatProfile::Worn;
            s.vehicle.wheel_flats[0].depth_mm = Some(depth_mm);
            let (_, r) = record(&s);
            let factor = r.impacts[0].peak_force_n / r.impacts[0].static_load_n;
            eprintln!("{support:?}: worn flat {depth_mm} mm deep: {factor:.3} x static");
            assert!(
                factor > last,
                "{support:?} {depth_mm}: {factor} after {last}"
            );
            last = factor;
        }
    }
}
