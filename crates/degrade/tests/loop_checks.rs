//! The loop's checks (issue 32): convergence in the adaptive step, a
//! dipped weld and a transition, resuming to the bit. Each loop is short (a
//! few 1e5 axle passes of the Table 1 car over 80 to 100 m of discrete
//! track) so the suite stays quick; the samples run the full 1e6.

use std::fs;
use std::path::PathBuf;

use railvti_core::scenario::Scenario;
use railvti_degrade::{DegradeOptions, LoopStep, degrade};

/// The Table 1 discrete track with free ends, `length_m` long, the car
/// running from 24 m to 10 m before the end, and `[degradation]` `table`.
fn line(length_m: f64, extra: &str, table: &str) -> Scenario {
    let text = format!(
        "[track]\nlength_m = {length_m}\nboundary = \"free\"\n[track.support]\nkind = \"discrete\"\n{extra}\n\
         [vehicle]\nspeed_kmh = 160.0\nstart_m = 24.0\nend_m = {}\n[degradation]\n{table}\n",
        length_m - 5.0
    );
    let s = Scenario::from_toml(&text, "loop.toml").unwrap();
    assert!(s.degradation.is_some());
    s
}

const WELD: &str = "[[irregularity]]\nkind = \"v_dip\"\nx_m = 40.0\ndepth_mm = 0.5\nlength_m = 1.0";

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railvti-loop-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    d
}

fn run(s: &Scenario, name: &str) -> (Vec<LoopStep>, String) {
    let dir = out(name);
    let steps = degrade(s, &dir, &DegradeOptions::default(), &mut |_| {})
        .unwrap()
        .steps;
    let record = fs::read_to_string(dir.join("degradation.jsonl")).unwrap();
    fs::remove_dir_all(&dir).unwrap();
    (steps, record)
}

/// The weld's loop at `max_increment_mm = 0.4` (2e5 axle passes), run once
/// for the two tests that read it (the convergence and the weld's checks).
fn coarse_weld() -> &'static (Vec<LoopStep>, String) {
    static LOOP: std::sync::OnceLock<(Vec<LoopStep>, String)> = std::sync::OnceLock::new();
    LOOP.get_or_init(|| run(&line(80.0, WELD, COARSE_WELD), "coarse-weld"))
}

/// The `[degradation]` of [`coarse_weld`].
const COARSE_WELD: &str = "axle_passes = 2e5\nmax_increment_mm = 0.4";

/// The largest settlement (mm) of the sleepers in `from..to` m.
fn largest(step: &LoopStep, from: f64, to: f64) -> (f64, f64) {
    step.sleeper_x_m
        .iter()
        .zip(&step.settlement_mm)
        .filter(|(x, _)| (from..to).contains(*x))
        .fold(
            (0.0, f64::NAN),
            |(m, at), (&x, &s)| if s > m { (s, x) } else { (m, at) },
        )
}

#[test]
fn halving_the_largest_increment_changes_the_final_profile_by_less_than_2_percent() {
    let mut fine = line(80.0, WELD, COARSE_WELD);
    fine.degradation.as_mut().unwrap().max_increment_mm = 0.2;
    let (c, _) = coarse_weld();
    let (f, _) = run(&fine, "fine");
    let (lc, lf) = (c.last().unwrap(), f.last().unwrap());
    assert_eq!(lc.axle_passes_before, 2e5);
    assert_eq!(lf.axle_passes_before, 2e5);
    let peak = lf.settlement_mm.iter().copied().fold(0.0, f64::max);
    let change = lc
        .settlement_mm
        .iter()
        .zip(&lf.settlement_mm)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / peak;
    eprintln!(
        "convergence: {} steps at 0.4 mm, {} at 0.2 mm; largest settlement {peak:.4} mm; largest change {:.3} %",
        c.len(),
        f.len(),
        100.0 * change
    );
    assert!(f.len() > c.len());
    assert!(change < 0.02, "{change}");
}

#[test]
fn a_dipped_weld_deepens_and_the_settlement_concentrates_around_it() {
    let (steps, _) = coarse_weld();
    let (first, last) = (&steps[0], steps.last().unwrap());
    let (near, at) = largest(last, 38.0, 42.0);
    let away: Vec<f64> = last
        .sleeper_x_m
        .iter()
        .zip(&last.settlement_mm)
        .filter(|(x, _)| (30.0..36.0).contains(*x) || (45.0..50.0).contains(*x))
        .map(|(_, s)| *s)
        .collect();
    let away_mean = away.iter().sum::<f64>() / away.len() as f64;
    // the dip deepens: the differential settlement at the weld, against
    // the track around it, adds to the 0.5 mm of the weld
    let deeper_mm = near - away_mean;
    let force = |r: &LoopStep| r.max_contact_force_kn[0];
    eprintln!(
        "weld: largest settlement {near:.3} mm at {at} m, {away_mean:.3} mm around; the dip {deeper_mm:.3} mm deeper; peak force {:.2} -> {:.2} kN",
        force(first),
        force(last)
    );
    assert!((39.0..=41.5).contains(&at), "{at}");
    assert!(deeper_mm > 0.1 * away_mean, "{deeper_mm}");
    assert!(force(last) > force(first));
}

#[test]
fn a_transition_settles_most_on_the_soft_side_next_to_the_junction() {
    // soft embankment before 50 m, ballast on a deck after it (stiffer, and
    // settling by a tenth of the law)
    let stiff = "[[track.support.sleepers]]\nfrom_m = 50.0\nto_m = 100.0\nballast_stiffness_mn_per_m = 150.0";
    let zone = "axle_passes = 2e5\nmax_increment_mm = 0.4\n[[degradation.zones]]\nfrom_m = 50.0\nto_m = 100.0\nsettlement = { law = \"varandas\", gamma_mm = 1.0 }";
    let s = line(100.0, stiff, zone);
    let (steps, _) = run(&s, "transition");
    let last = steps.last().unwrap();
    let (soft_peak, at) = largest(last, 30.0, 50.0);
    let (stiff_peak, _) = largest(last, 50.0, 80.0);
    let soft_far: Vec<f64> = last
        .sleeper_x_m
        .iter()
        .zip(&last.settlement_mm)
        .filter(|(x, _)| (30.0..40.0).contains(*x))
        .map(|(_, s)| *s)
        .collect();
    let far_mean = soft_far.iter().sum::<f64>() / soft_far.len() as f64;
    eprintln!(
        "transition: soft side peak {soft_peak:.3} mm at {at} m, {far_mean:.3} mm 10-20 m before the junction, stiff side peak {stiff_peak:.3} mm"
    );
    assert!((44.0..50.0).contains(&at), "{at}");
    assert!(soft_peak > 1.05 * far_mean, "{soft_peak} {far_mean}");
    assert!(stiff_peak < 0.5 * far_mean);
}

#[test]
fn a_continuous_transition_settles_most_on_the_soft_side_and_lowers_the_rail_there() {
    // 40 MPa before 50 m, 250 MPa after it (a tenth of the law)
    let mut s = line(
        100.0,
        "[[track.support.sections]]\nfrom_m = 50.0\nto_m = 100.0\nmodulus_mpa = 250.0",
        "axle_passes = 2e5\nmax_increment_mm = 0.4\n[[degradation.zones]]\nfrom_m = 50.0\nto_m = 100.0\nsettlement = { law = \"varandas\", gamma_mm = 1.0 }",
    );
    s.track.support.kind = railvti_core::scenario::SupportKind::Continuous;
    s.track.support.modulus_mpa = 40.0;
    let dir = out("continuous");
    let steps = degrade(&s, &dir, &DegradeOptions::default(), &mut |_| {})
        .unwrap()
        .steps;
    let last = steps.last().unwrap();
    // one point per element, no voids on a bilateral foundation
    assert_eq!(last.sleeper_x_m.len(), 1000);
    assert!(last.void_mm.iter().all(Option::is_none));
    let (soft_peak, at) = largest(last, 30.0, 50.0);
    // the deck's first metre carries the rail bent over the junction
    let (edge_peak, edge_at) = largest(last, 50.0, 51.0);
    let (stiff_peak, _) = largest(last, 51.0, 80.0);
    let mean = |from: f64, to: f64| {
        let v: Vec<f64> = last
            .sleeper_x_m
            .iter()
            .zip(&last.settlement_mm)
            .filter(|(x, _)| (from..to).contains(*x))
            .map(|(_, s)| *s)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let far_mean = mean(30.0, 40.0);
    // the settled level the last passage ran on: the rail follows the ground
    let level = fs::read_to_string(dir.join(format!("steps/{:04}/level.csv", last.step))).unwrap();
    let rail_at = |x: f64| -> f64 {
        level
            .lines()
            .skip(1)
            .map(|l| l.split_once(',').unwrap())
            .map(|(a, b)| (a.parse::<f64>().unwrap(), b.parse::<f64>().unwrap()))
            .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()))
            .unwrap()
            .1
    };
    let force = |r: &LoopStep| r.max_contact_force_kn[0];
    eprintln!(
        "continuous transition: soft side peak {soft_peak:.3} mm at {at} m, {far_mean:.3} mm 10-20 m before, stiff side peak {stiff_peak:.3} mm beyond its first metre ({edge_peak:.3} mm at {edge_at} m); rail lowered {:.3} mm at 35 m, {:.3} mm at {at} m; peak force {:.2} -> {:.2} kN",
        rail_at(35.0),
        rail_at(at),
        force(&steps[0]),
        force(last)
    );
    assert!((44.0..50.0).contains(&at), "{at}");
    assert!(soft_peak > 1.05 * far_mean, "{soft_peak} {far_mean}");
    assert!(stiff_peak < 0.5 * far_mean);
    // over the embankment the rail lies on its settled ground, within 2 %
    assert!((rail_at(35.0) / mean(34.5, 35.5) - 1.0).abs() < 0.02);
    assert!(force(last) > force(&steps[0]));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_loop_cut_after_two_steps_resumes_to_the_uninterrupted_loop_to_the_bit() {
    let s = line(80.0, WELD, "axle_passes = 1e5\nmax_increment_mm = 0.5");
    let (whole, record) = run(&s, "whole");
    assert!(whole.len() >= 4, "{}", whole.len());
    let dir = out("cut");
    fs::create_dir_all(&dir).unwrap();
    fs::write(dir.join("scenario.toml"), s.to_toml()).unwrap();
    // two complete steps and the start of a third, as a kill leaves them
    let lines: Vec<&str> = record.lines().collect();
    let cut = format!(
        "{}\n{}\n{}",
        lines[0],
        lines[1],
        &lines[2][..lines[2].len() / 2]
    );
    fs::write(dir.join("degradation.jsonl"), cut).unwrap();
    let resumed = degrade(&s, &dir, &DegradeOptions::default(), &mut |_| {}).unwrap();
    assert_eq!(resumed.resumed_steps, 2);
    assert_eq!(
        fs::read_to_string(dir.join("degradation.jsonl")).unwrap(),
        record
    );
    assert_eq!(resumed.steps, whole);
    // resuming a finished loop runs nothing and changes nothing
    let mut ran = 0;
    let again = degrade(&s, &dir, &DegradeOptions::default(), &mut |_| ran += 1).unwrap();
    assert_eq!((ran, again.resumed_steps), (0, whole.len()));
    assert_eq!(
        fs::read_to_string(dir.join("degradation.jsonl")).unwrap(),
        record
    );
    // another scenario in the folder is refused, naming it
    let mut other = s.clone();
    other.degradation.as_mut().unwrap().max_increment_mm = 0.25;
    let e = degrade(&other, &dir, &DegradeOptions::default(), &mut |_| {}).unwrap_err();
    assert!(
        e.is_bad_input() && e.to_string().contains("scenario.toml"),
        "{e}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_zone_without_a_sleeper_is_refused_naming_it() {
    let s = line(
        80.0,
        "",
        "axle_passes = 1e5\n[[degradation.zones]]\nfrom_m = 90.0\nto_m = 95.0\nsettlement = { law = \"varandas\" }",
    );
    let e = degrade(&s, &out("zone"), &DegradeOptions::default(), &mut |_| {}).unwrap_err();
    assert!(
        e.is_bad_input() && e.to_string().contains("degradation.zones.0"),
        "{e}"
    );
}
