//! Envelopes along the line (issue 13, item 4): their maxima are the
//! summary's peaks to the bit, on a whole track and on a moving window, and a
//! dip shows where it is.

use railvti_core::model::Model;
use railvti_core::scenario::{Irregularity, Scenario, SupportKind, Window};
use railvti_core::solver::{RunStatus, simulate};
use railvti_core::{EnvelopeObserver, LineEnvelope, bin_count};
use railvti_core::{Summary, SummaryObserver, to_kn, to_mm};

fn run(s: &Scenario) -> (Summary, LineEnvelope) {
    let model = Model::build(s).unwrap();
    let mut summary = SummaryObserver::new();
    let mut envelope = EnvelopeObserver::new(&model, s.support_step_m());
    let outcome = simulate(&model, &mut [&mut summary, &mut envelope], None).unwrap();
    assert_eq!(outcome.status, RunStatus::Complete);
    (summary.summary, envelope.envelope)
}

/// The summary's peaks from the envelope, converted as the summary converts.
fn assert_bitwise_peaks(case: &str, summary: &Summary, e: &LineEnvelope) {
    let w_mm = to_mm(e.max_rail_w_m());
    let f_kn = to_kn(e.max_contact_force_n());
    // the conversions are the plain ones
    assert_eq!(w_mm.to_bits(), (e.max_rail_w_m() * 1e3).to_bits());
    assert_eq!(f_kn.to_bits(), (e.max_contact_force_n() / 1e3).to_bits());
    assert_eq!(
        w_mm.to_bits(),
        summary.max_rail_deflection_mm.to_bits(),
        "{case}: envelope {w_mm} mm, summary {} mm",
        summary.max_rail_deflection_mm
    );
    assert_eq!(
        f_kn.to_bits(),
        summary.max_contact_force_kn.to_bits(),
        "{case}: envelope {f_kn} kN, summary {} kN",
        summary.max_contact_force_kn
    );
}

fn dip(x_m: f64) -> Irregularity {
    Irregularity::VDip {
        x_m,
        depth_mm: 2.0,
        length_m: 1.0,
    }
}

/// The chainage of the bin holding the largest contact force.
fn peak_force_x_m(e: &LineEnvelope) -> f64 {
    let k = (0..e.bins())
        .max_by(|&a, &b| e.max_contact_force_n[a].total_cmp(&e.max_contact_force_n[b]))
        .unwrap();
    e.bin_x_m(k)
}

#[test]
fn the_envelope_maxima_are_the_summary_peaks_on_a_whole_track() {
    let mut s = Scenario::default();
    s.irregularity.push(dip(30.0));
    let (summary, e) = run(&s);
    assert_eq!(e.bins(), bin_count(39.0, 0.1));
    assert_eq!(e.bins(), 391);
    assert_bitwise_peaks("whole track", &summary, &e);
    // every node of the whole track was simulated from step 0, but the
    // pinned ends have no deflection DOF (as in the summary)
    assert!(e.max_rail_w_m[1..390].iter().all(|w| w.is_finite()));
    assert_eq!(e.max_rail_w_m[0], f64::NEG_INFINITY);
    assert!(
        e.min_rail_w_m[1..390]
            .iter()
            .zip(&e.max_rail_w_m[1..390])
            .all(|(a, b)| a <= b)
    );
    // contact forces only where wheels passed: the rear bogie's wheels from
    // 4.0 to 16.0 m, the front bogie's from 23.0 to 35.0 m
    let never = |r: std::ops::Range<usize>| {
        e.max_contact_force_n[r]
            .iter()
            .all(|f| *f == f64::NEG_INFINITY)
    };
    let all_passed =
        |r: std::ops::Range<usize>| e.max_contact_force_n[r].iter().all(|f| f.is_finite());
    assert!(never(0..35) && never(165..225));
    assert!(all_passed(40..160) && all_passed(230..350));
    assert!(
        e.max_contact_force_n[355..]
            .iter()
            .all(|f| *f == f64::NEG_INFINITY)
    );
    assert!(e.sleeper_x_m.is_empty() && e.max_pad_force_n.is_empty());
}

/// A 600 m line simulated through a 120 m window, the car over 70 m of it.
fn windowed_line() -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = 600.0;
    s.track.element_length_m = 0.3;
    s.probes.clear();
    s.solver.window = Window::LengthM(120.0);
    s.vehicle.start_m = 250.0;
    s.vehicle.end_m = 320.0;
    s
}

#[test]
fn the_envelope_maxima_are_the_summary_peaks_on_a_moving_window() {
    let mut s = windowed_line();
    s.irregularity.push(dip(300.15));
    let model = Model::build(&s).unwrap();
    assert!(model.window.is_some(), "the run has a moving window");
    let (summary, e) = run(&s);
    assert_eq!(e.bins(), 2001);
    assert_bitwise_peaks("window", &summary, &e);
    // the window covered only part of the line: bins far ahead and far
    // behind were never simulated
    let reached = e.max_rail_w_m.iter().filter(|w| w.is_finite()).count();
    assert!(reached > 400 && reached < 1500, "{reached} bins reached");
    assert!(e.max_rail_w_m[0] == f64::NEG_INFINITY);
    assert!(e.max_rail_w_m[2000] == f64::NEG_INFINITY);
}

/// Where a 2 mm V-dip is, the contact-force envelope peaks. The impact
/// comes where the slope of the dip turns from down to up (its bottom) and
/// the force peaks within a few milliseconds after it: at 160 km/h (44 m/s)
/// a few centimetres. The tolerance is half the dip's length (0.5 m, the
/// rising flank on which the wheel is pushed up) plus half a bin.
#[test]
fn the_contact_force_envelope_peaks_at_a_dip() {
    for (case, mut s, x_dip) in [
        ("whole track", Scenario::default(), 30.0),
        ("window", windowed_line(), 290.05),
    ] {
        s.irregularity.push(dip(x_dip));
        let (summary, e) = run(&s);
        let x = peak_force_x_m(&e);
        let tolerance = 0.5 + e.step_m / 2.0;
        println!(
            "{case}: dip at {x_dip} m, contact-force envelope peaks at {x:.2} m ({:.2} kN)",
            e.max_contact_force_n() / 1e3
        );
        assert!(
            (x - x_dip).abs() <= tolerance,
            "{case}: the peak is at {x} m, the dip at {x_dip} m"
        );
        // well above the static load, and a peak of its own: more than 2 m
        // from the dip the envelope stays below half the dynamic increment
        let static_n = summary.static_wheel_load_kn * 1e3;
        let peak = e.max_contact_force_n();
        assert!(peak > 1.2 * static_n);
        let away = (0..e.bins())
            .filter(|&k| (e.bin_x_m(k) - x_dip).abs() > 2.0)
            .map(|k| e.max_contact_force_n[k])
            .fold(f64::NEG_INFINITY, f64::max);
        println!("  away from the dip: {:.2} kN", away / 1e3);
        assert!(
            away < static_n + 0.5 * (peak - static_n),
            "{case}: {away} N away from the dip"
        );
    }
}

#[test]
fn discrete_support_keeps_the_pad_and_ballast_force_of_every_sleeper() {
    let mut s = windowed_line();
    s.track.support.kind = SupportKind::Discrete;
    s.vehicle.end_m = 270.0;
    let (summary, e) = run(&s);
    assert_bitwise_peaks("discrete window", &summary, &e);
    assert_eq!(e.step_m, 0.6);
    assert_eq!(e.sleeper_x_m.len(), 1000);
    assert_eq!(e.sleeper_x_m[0], 0.3);
    // the sleepers under the car carry about the wheel load, spread over a few
    let mid = e.sleeper_x_m.iter().position(|&x| x >= 260.0).unwrap();
    let static_n = summary.static_wheel_load_kn * 1e3;
    for forces in [&e.max_pad_force_n, &e.max_ballast_force_n] {
        let f = forces[mid];
        assert!(f > 0.2 * static_n && f < 0.8 * static_n, "{f} N");
        // never reached: far ahead of the window
        assert_eq!(forces[999], f64::NEG_INFINITY);
    }
}
