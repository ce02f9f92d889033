//! Defect populations (`[track.defects]`, `[[vehicle.out_of_round]]`): a
//! population that draws nothing is the deterministic run to the bit; the
//! drawn counts, sizes and depths follow their distributions within their
//! sampling error; a seed gives one set of defects, which the whole track
//! and the moving window both meet; a drawn hanging sleeper is the same
//! void written by hand; a polygonal wheel excites at `n v / (pi D)`.

use std::f64::consts::PI;

use railvti_core::model::drawn_defects::{DefectKind, DefectPlace, DrawnDefect};
use railvti_core::model::support::SupportModel;
use railvti_core::scenario::{SleeperRange, Window};
use railvti_core::{Model, Observer, ObserverError, Scenario, StepView, Summary, SummaryObserver};
use railvti_core::{RunStatus, simulate};

use crate::common::wheel_history;

/// The Table 1 car at 160 km/h over 14 m of a 60 m discrete track (the
/// hanging-sleepers sample's run), with `extra` TOML after it.
fn discrete_60m(extra: &str) -> Scenario {
    let text = format!(
        "name = \"defects\"\nprobes = []\n[track]\nlength_m = 60.0\n[track.support]\nkind = \"discrete\"\n\
         [vehicle]\nstart_m = 28.0\nend_m = 42.0\n{extra}"
    );
    Scenario::from_toml(&text, "defects test").unwrap()
}

/// The summary of a complete run, its wall times zeroed.
fn summary(s: &Scenario) -> Summary {
    let model = Model::build(s).unwrap();
    let mut peaks = SummaryObserver::new();
    let out = simulate(&model, &mut [&mut peaks], None).unwrap();
    assert_eq!(out.status, RunStatus::Complete);
    let mut summary = peaks.summary;
    (summary.wall_s, summary.dof_steps_per_s) = (0.0, 0.0);
    summary
}

fn drawn(s: &Scenario) -> Vec<DrawnDefect> {
    Model::build(s).unwrap().defects().copied().collect()
}

fn line_place(d: &DrawnDefect) -> (f64, f64) {
    match d.place {
        DefectPlace::Line { from_m, to_m } => (from_m, to_m),
        DefectPlace::Wheel { .. } => panic!("{d:?} is on a wheel"),
    }
}

const NOTHING_DRAWN: &str = r#"
[[track.defects.hanging_sleepers]]
seed = 1
rate_per_100m = 0.0
void_depth_mm = { distribution = "lognormal", mean = 2.0, cov = 0.5 }

[[track.defects.soft_ballast]]
seed = 2
rate_per_100m = 0.0
length_m = { distribution = "constant", value = 5.0 }
stiffness_factor = { distribution = "uniform", low = 0.3, high = 0.6 }

[[track.defects.aged_pads]]
seed = 3
fraction = 0.0
stiffness_factor = { distribution = "constant", value = 2.0 }

[[track.defects.dipped_welds]]
seed = 4
spacing_m = 10.0
depth_mm = { distribution = "constant", value = 0.0 }

[[vehicle.out_of_round]]
seed = 5
harmonics = [{ order = 3, amplitude_mm = 0.0 }]
"#;

#[test]
fn populations_that_draw_nothing_give_the_deterministic_run_to_the_bit() {
    let plain = discrete_60m("");
    let empty = discrete_60m(NOTHING_DRAWN);
    assert!(drawn(&empty).is_empty());
    let (a, b) = (summary(&plain), summary(&empty));
    assert_eq!(a, b);
    println!(
        "nothing drawn: max contact force {} kN, max deflection {} mm in both",
        b.max_contact_force_kn, b.max_rail_deflection_mm
    );
    // the comparison can fail: dipped welds change the run
    let dipped = discrete_60m(&NOTHING_DRAWN.replace(
        "depth_mm = { distribution = \"constant\", value = 0.0 }",
        "depth_mm = { distribution = \"constant\", value = 1.0 }",
    ));
    assert_eq!(drawn(&dipped).len(), 6, "welds at 10, 20, ... 60 m");
    assert_ne!(
        summary(&dipped).max_contact_force_kn,
        a.max_contact_force_kn
    );
}

/// A 10 km discrete line with groups of hanging sleepers seeded `seed`.
fn hanging_10km(seed: u64) -> Scenario {
    let text = format!(
        r#"
[track]
length_m = 10000.0
[track.support]
kind = "discrete"
[[track.defects.hanging_sleepers]]
seed = {seed}
rate_per_100m = 2.0
group_size = {{ distribution = "choices", values = [1, 2, 3], weights = [0.6, 0.3, 0.1] }}
void_depth_mm = {{ distribution = "lognormal", mean = 2.0, cov = 0.5 }}
"#
    );
    let mut s: Scenario = Scenario::parse_with_overrides(&text, "10 km", &[]).unwrap();
    railvti_core::scenario::validate_track(&s).unwrap();
    s.name = format!("seed {seed}");
    s
}

#[test]
fn hanging_groups_are_a_poisson_process_with_their_sizes_and_depths() {
    let (seeds, length_m, rate) = (50, 10_000.0, 2.0);
    let mut counts = Vec::new();
    let (mut sizes, mut depths) = (Vec::new(), Vec::new());
    for seed in 0..seeds {
        let s = hanging_10km(seed);
        let support = SupportModel::from_scenario(&s.track).unwrap();
        let line = support.sleepers.as_ref().unwrap();
        let last_x = line.x_m(line.props.len() - 1, 0.1);
        counts.push(support.defects.len() as f64);
        for d in &support.defects {
            assert_eq!(d.kind, DefectKind::HangingSleepers);
            let (from, to) = line_place(d);
            depths.push(d.value);
            // groups cut at the line's end do not have their drawn size
            if to < last_x {
                sizes.push(d.sleepers as f64);
                assert_eq!(d.sleepers, ((to - from) / 0.6).round() as usize + 1);
            }
        }
    }
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let var = |x: &[f64]| {
        let m = mean(x);
        x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64
    };
    // the count of one line: Poisson of mean rate L / 100 = 200
    let mu = rate * length_m / 100.0;
    let total: f64 = counts.iter().sum();
    let se_total = (mu * seeds as f64).sqrt();
    println!(
        "groups on {seeds} lines of 10 km: {total} drawn, expected {} +- {se_total:.1} (one line: mean {:.2}, variance {:.1}, Poisson {mu} and {mu})",
        mu * seeds as f64,
        mean(&counts),
        var(&counts)
    );
    assert!((total - mu * seeds as f64).abs() < 4.0 * se_total);
    // the variance of 50 counts: standard error about mu sqrt(2 / 49)
    let se_var = mu * (2.0 / (seeds as f64 - 1.0)).sqrt();
    assert!((var(&counts) - mu).abs() < 4.0 * se_var, "{}", var(&counts));
    // sizes 1, 2, 3 with 0.6, 0.3, 0.1: each share within its binomial error
    let n = sizes.len() as f64;
    for (size, p) in [(1.0, 0.6), (2.0, 0.3), (3.0, 0.1)] {
        let share = sizes.iter().filter(|&&s| s == size).count() as f64 / n;
        let se = (p * (1.0 - p) / n).sqrt();
        println!("groups of {size}: share {share:.4}, expected {p} +- {se:.4}");
        assert!((share - p).abs() < 4.0 * se);
    }
    // depths: lognormal of mean 2 mm, std 1 mm
    let se_depth = 1.0 / (depths.len() as f64).sqrt();
    println!(
        "void depths: mean {:.4} mm over {} groups, expected 2 +- {se_depth:.4}",
        mean(&depths),
        depths.len()
    );
    assert!((mean(&depths) - 2.0).abs() < 4.0 * se_depth);
    assert!(depths.iter().all(|&d| d > 0.0));
}

/// A 600 m discrete line with every support population and welds, the car
/// crossing 5 m of it in the middle.
fn every_population(seed: u64) -> Scenario {
    let text = format!(
        r#"
probes = []
[track]
length_m = 600.0
element_length_m = 0.3
[track.support]
kind = "discrete"
[[track.defects.hanging_sleepers]]
seed = {seed}
rate_per_100m = 10.0
group_size = {{ distribution = "choices", values = [1, 2, 3] }}
void_depth_mm = {{ distribution = "uniform", low = 0.5, high = 3.0 }}
[[track.defects.soft_ballast]]
seed = {seed}
rate_per_100m = 5.0
length_m = {{ distribution = "triangular", low = 1.0, mode = 3.0, high = 6.0 }}
stiffness_factor = {{ distribution = "uniform", low = 0.3, high = 0.7 }}
[[track.defects.aged_pads]]
seed = {seed}
fraction = 0.3
stiffness_factor = {{ distribution = "lognormal", mean = 2.0, cov = 0.2 }}
[[track.defects.dipped_welds]]
seed = {seed}
spacing_m = 25.0
depth_mm = {{ distribution = "normal", mean = 0.5, std = 0.2, floor = 0.0 }}
[vehicle]
start_m = 300.0
end_m = 305.0
"#
    );
    Scenario::from_toml(&text, "every population").unwrap()
}

/// Checks at every step that the support of each sleeper in the simulated
/// rail is the whole line's sleeper at its chainage.
struct SameSleepers<'a> {
    whole: &'a Model,
    checked: usize,
}

impl Observer for SameSleepers<'_> {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        let line = self.whole.support.sleepers.as_ref().unwrap();
        let l = self.whole.layout.element_length_m;
        for (i, s) in v.layout.sleepers.iter().enumerate() {
            let (index, off) = line.nearest(s.x_m, l).unwrap();
            assert!(off < 1e-9, "a window sleeper at {} m", s.x_m);
            assert_eq!(
                v.model.support.sleeper(v.layout, i),
                Some(&line.props[index])
            );
            self.checked += 1;
        }
        Ok(())
    }
}

#[test]
fn a_seed_gives_one_set_of_defects_met_alike_by_the_whole_track_and_the_window() {
    let mut whole = every_population(21);
    whole.solver.window = Window::Off;
    let mut windowed = whole.clone();
    windowed.solver.window = Window::Auto;
    let (a, b) = (
        Model::build(&whole).unwrap(),
        Model::build(&windowed).unwrap(),
    );
    assert!(a.window.is_none());
    let w = b.window.as_ref().expect("auto gives a window on 600 m");
    let window_m = w.elements as f64 * 0.3;
    println!("window of {window_m} m on the 600 m line");
    assert!(window_m < 300.0);
    let defects: Vec<DrawnDefect> = a.defects().copied().collect();
    assert_eq!(defects, b.defects().copied().collect::<Vec<_>>());
    assert_eq!(a.support, b.support);
    for kind in [
        DefectKind::HangingSleepers,
        DefectKind::SoftBallast,
        DefectKind::AgedPads,
        DefectKind::DippedWelds,
    ] {
        let n = defects.iter().filter(|d| d.kind == kind).count();
        println!("{}: {n} drawn", kind.key());
        assert!(n > 3, "{kind:?}");
    }
    // the same seed again gives the same; another seed other defects
    assert_eq!(drawn(&every_population(21)), defects);
    assert_ne!(drawn(&every_population(22)), defects);
    // every sleeper the window carries is the line's at its chainage
    let mut same = SameSleepers {
        whole: &a,
        checked: 0,
    };
    let out = simulate(&b, &mut [&mut same], None).unwrap();
    assert_eq!(out.status, RunStatus::Complete);
    assert!(same.checked > 100_000, "{} sleepers checked", same.checked);
}

#[test]
fn a_drawn_hanging_sleeper_is_the_void_written_by_hand() {
    let population = r#"
[[track.defects.hanging_sleepers]]
seed = 0
rate_per_100m = 6.0
group_size = { distribution = "choices", values = [1, 2, 3] }
void_depth_mm = { distribution = "lognormal", mean = 1.5, cov = 0.4 }
"#;
    let drawn_run = discrete_60m(population);
    let groups = drawn(&drawn_run);
    let spans: Vec<(f64, f64)> = groups.iter().map(line_place).collect();
    println!("drawn groups: {groups:?}");
    assert!(
        spans.windows(2).all(|w| w[0].1 < w[1].0),
        "the groups do not overlap"
    );
    // the wheels pass 5.5 to 42 m: some group lies there
    assert!(spans.iter().any(|&(a, b)| a > 6.0 && b < 41.0));
    let mut by_hand = discrete_60m("");
    by_hand.track.support.sleepers = groups
        .iter()
        .map(|d| {
            let (from_m, to_m) = line_place(d);
            SleeperRange {
                from_m,
                to_m,
                void_mm: Some(d.value),
                ..SleeperRange::default()
            }
        })
        .collect();
    let (a, b) = (summary(&drawn_run), summary(&by_hand));
    println!(
        "drawn and by hand: {} void closings, max contact force {} kN",
        a.void_closings, a.max_contact_force_kn
    );
    assert!(a.void_closings > 0);
    assert_eq!(a, b);
    assert_ne!(a, summary(&discrete_60m("")));
}

#[test]
fn a_polygonal_wheel_of_order_n_excites_at_n_v_over_pi_d() {
    let (order, radius_m, speed_kmh) = (12u32, 0.46, 100.0);
    let text = format!(
        r#"
probes = []
[vehicle]
kind = "quarter_car"
speed_kmh = {speed_kmh}
start_m = 10.0
end_m = 21.0
[[vehicle.out_of_round]]
seed = 3
wheel_radius_m = {radius_m}
harmonics = [{{ order = {order}, amplitude_mm = 0.05 }}]
"#
    );
    let s = Scenario::from_toml(&text, "polygonal wheel").unwrap();
    let model = Model::build(&s).unwrap();
    let phase = match model.defects().next().map(|d| d.place) {
        Some(DefectPlace::Wheel {
            wheel: 0,
            order: 12,
            phase_rad,
        }) => phase_rad,
        other => panic!("{other:?}"),
    };
    // the offset is the closed form -a cos(n theta + phi), theta = s / R
    for travelled in [0.0, 0.1, 1.234, 7.5] {
        let x = model.wheel_start_x_m(0) + travelled;
        let closed = -0.05e-3 * (f64::from(order) * travelled / radius_m + phase).cos();
        assert!((model.wheel_excitation_m(0, x) - closed).abs() < 1e-15);
    }
    let history = wheel_history(&model);
    let force: Vec<f64> = history.iter().map(|w| w[0].force_n).collect();
    let mean = force.iter().sum::<f64>() / force.len() as f64;
    let n = force.len();
    // the Hann-windowed spectrum of the contact force, scanned finely
    let amplitude = |f_hz: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for (k, &x) in force.iter().enumerate() {
            let hann = 0.5 - 0.5 * (2.0 * PI * k as f64 / (n - 1) as f64).cos();
            let a = 2.0 * PI * f_hz * k as f64 * model.dt_s;
            re += hann * (x - mean) * a.cos();
            im += hann * (x - mean) * a.sin();
        }
        re.hypot(im)
    };
    let mut peak = (0.0, 0.0);
    for i in 0..=3700 {
        let f = 30.0 + 0.1 * i as f64;
        let a = amplitude(f);
        if a > peak.1 {
            peak = (f, a);
        }
    }
    let v = speed_kmh / 3.6;
    let expected_hz = f64::from(order) * v / (PI * 2.0 * radius_m);
    println!(
        "order {order} at {speed_kmh} km/h on a {radius_m} m wheel: peak at {:.2} Hz, n v / (pi D) = {expected_hz:.2} Hz",
        peak.0
    );
    assert!((peak.0 - expected_hz).abs() < 0.005 * expected_hz);
}
