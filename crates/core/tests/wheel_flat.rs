//! Wheel flats (issue 15 item 3): the wheel-fixed excitation of
//! `vehicle.wheel_flats` against a rail-fixed irregularity of the same
//! profile, its period and its wheel, its validation, the sample, and the
//! impact peaks of a 50 mm flat on the Table 1 car against what the
//! literature reports independently of the exact parameters.

use std::f64::consts::PI;

use railvti_core::model::excitation::{Excitation, WheelFlat};
use railvti_core::scenario::{FlatProfile, SupportKind, VehicleKind, WheelFlat as FlatSpec};
use railvti_core::{Model, Scenario};

use crate::common;
use common::wheel_history as run;

fn flat(wheel: usize, length_mm: f64, profile: FlatProfile, start_angle_deg: f64) -> FlatSpec {
    FlatSpec {
        wheel,
        length_mm,
        wheel_radius_m: 0.46,
        profile,
        start_angle_deg,
        depth_mm: None,
    }
}

/// A rail-fixed dip with the shape of one pass of a flat, centred at a chainage.
#[derive(Debug)]
struct RailFixed {
    flat: WheelFlat,
    centre_x_m: f64,
}

impl Excitation for RailFixed {
    fn offset_m(&self, _wheel: usize, x_m: f64, _travelled_m: f64) -> f64 {
        self.flat.shape_m(x_m - self.centre_x_m)
    }
}

#[test]
fn a_flat_on_a_quarter_car_is_the_rail_fixed_dip_of_its_shape_where_it_strikes() {
    for profile in [FlatProfile::New, FlatProfile::Worn] {
        let mut s = Scenario::default();
        s.vehicle.kind = VehicleKind::QuarterCar;
        s.vehicle.speed_kmh = 80.0;
        s.vehicle.end_m = s.vehicle.start_m + 1.2;
        s.solver.dt_s = 2e-5;
        // the flat meets the rail after a quarter revolution (0.7226 m); the
        // run passes it once (the previous and next strikes are 2.89 m away)
        s.vehicle.wheel_flats = vec![flat(0, 50.0, profile, 90.0)];
        let with_flat = Model::build(&s).unwrap();
        assert_eq!(with_flat.excitation.len(), 2);
        let spec = WheelFlat::from_scenario(&s.vehicle.wheel_flats[0]);
        let centre_x_m = s.vehicle.start_m + 0.46 * PI / 2.0;
        s.vehicle.wheel_flats.clear();
        let mut rail_fixed = Model::build(&s).unwrap();
        rail_fixed.excitation.push(std::sync::Arc::new(RailFixed {
            flat: spec.clone(),
            centre_x_m,
        }));
        let (a, b) = (run(&with_flat), run(&rail_fixed));
        assert_eq!(a.len(), b.len());
        let p0 = with_flat.vehicle.wheels[0].static_load_n;
        let (mut max_df, mut max_dr, mut peak) = (0.0f64, 0.0f64, 0.0f64);
        for (wa, wb) in a.iter().zip(&b) {
            let (wa, wb) = (&wa[0], &wb[0]);
            assert_eq!(wa.x_m, wb.x_m);
            max_dr = max_dr.max((wa.irregularity_m - wb.irregularity_m).abs());
            max_df = max_df.max((wa.force_n - wb.force_n).abs());
            peak = peak.max(wa.force_n);
        }
        eprintln!(
            "{profile:?}: peak {:.1} kN = {:.3} static; |offset difference| <= {max_dr:.1e} m, |force difference| <= {max_df:.1e} N = {:.1e} of the static load",
            peak / 1e3,
            peak / p0,
            max_df / p0
        );
        // the flat did strike (a new 50 mm flat at 80 km/h more than doubles
        // the static load here, the worn one adds a fifth) ...
        assert!(peak > 1.2 * p0, "{profile:?}: peak {peak}");
        // ... and the two runs differ only by the rounding of the travelled
        // distance (x - x0 - R theta against x - (x0 + R theta), an ulp of the
        // chainage times a slope of at most 4 d / L = 0.027): offsets within
        // 1e-15 m, forces within 1e-9 of the static load
        assert!(
            max_dr <= 1e-15,
            "{profile:?}: offsets differ by {max_dr:e} m"
        );
        assert!(
            max_df <= 1e-9 * p0,
            "{profile:?}: forces differ by {max_df:e} N"
        );
    }
}

#[test]
fn a_flat_repeats_every_revolution_on_its_own_wheel_only() {
    let mut s = Scenario::default();
    s.vehicle.end_m = s.vehicle.start_m + 6.5;
    s.vehicle.wheel_flats = vec![flat(2, 50.0, FlatProfile::New, 30.0)];
    let model = Model::build(&s).unwrap();
    assert_eq!(model.excitation.len(), 2);
    let f = WheelFlat::from_scenario(&s.vehicle.wheel_flats[0]);
    let c = 2.0 * PI * 0.46;
    // the chord's sagitta
    let d = 0.46 - (0.46f64 * 0.46 - 0.025 * 0.025).sqrt();
    // the V's slope either side of the strike
    let v = 0.025 / (0.46f64 * 0.46 - 0.025 * 0.025).sqrt();
    // the model's summed excitation, for every wheel: equal at travelled and
    // travelled + 2 pi R (within 1e-15 m: the rounding of the travelled
    // distance times the slope), d at the strikes, 0 off wheel 2
    for k in 0..2000 {
        let t = -4.0 + 0.00731 * k as f64;
        for wheel in 0..4 {
            let x = model.wheel_start_x_m(wheel) + t;
            let here = model.excitation.offset_m(wheel, x, t);
            if wheel == 2 {
                assert_eq!(here, f.offset_m(2, x, t));
                for n in [1.0, 2.0, -1.0] {
                    let there = model.excitation.offset_m(wheel, x + n * c, t + n * c);
                    assert!((there - here).abs() <= 1e-15, "{t} {n}: {here} {there}");
                }
            } else {
                assert_eq!(here, 0.0, "wheel {wheel} at {t}");
            }
        }
    }
    for n in 0..3 {
        let t = 0.46 * 30f64.to_radians() + n as f64 * c;
        assert!((model.excitation.offset_m(2, 0.0, t) - d).abs() < 1e-14);
    }
    // what the solver used, at every step of a run over 2.25 revolutions:
    // strikes at 0.24 m, 3.13 m and 6.02 m of travel of wheel 2, nothing under
    // the other wheels
    let steps = run(&model);
    let x0 = model.wheel_start_x_m(2);
    let mut deepest = [(0.0f64, 0.0f64); 3];
    for w in &steps {
        for (j, wj) in w.iter().enumerate() {
            if j != 2 {
                assert_eq!(wj.irregularity_m, 0.0);
            }
        }
        let t = w[2].x_m - x0;
        assert_eq!(w[2].irregularity_m, f.shape_m(f.from_centre_m(t)));
        let n = ((t - f.centre_travel_m) / c).round() as usize;
        if w[2].irregularity_m > deepest[n].0 {
            deepest[n] = (w[2].irregularity_m, t);
        }
    }
    // the deepest point of each pass is the step nearest its strike, within
    // half a step's travel (44.4 m/s * 5e-5 s / 2 = 1.1 mm), the strikes one
    // circumference apart, at the depth (within the V's slope times half a
    // step: 0.054 * 1.1 mm = 0.06 mm)
    let half_step_m = 0.5 * model.speed_m_per_s * model.dt_s + 1e-12;
    for (n, &(depth, t)) in deepest.iter().enumerate() {
        let strike = f.centre_travel_m + n as f64 * c;
        assert!(
            (t - strike).abs() <= half_step_m,
            "pass {n}: {t} vs {strike}"
        );
        assert!(d - depth <= v * half_step_m, "pass {n}: {depth}");
    }
}

#[test]
fn flats_add_on_one_wheel_and_on_several() {
    let mut s = Scenario::default();
    s.vehicle.wheel_flats = vec![
        flat(0, 50.0, FlatProfile::New, 0.0),
        flat(0, 30.0, FlatProfile::Worn, 3.0),
        flat(3, 80.0, FlatProfile::New, -45.0),
    ];
    let model = Model::build(&s).unwrap();
    // the rail profile first, then one excitation per flat in list order
    assert_eq!(model.excitation.len(), 4);
    let flats: Vec<WheelFlat> = s
        .vehicle
        .wheel_flats
        .iter()
        .map(WheelFlat::from_scenario)
        .collect();
    let mut overlap = 0;
    for k in 0..4000 {
        let t = -1.0 + 0.001 * k as f64;
        for wheel in 0..4 {
            let sum: f64 = flats.iter().map(|f| f.offset_m(wheel, 0.0, t)).sum();
            let total = model.excitation.offset_m(wheel, 0.0, t);
            // the list sums in order from the (zero) rail profile: within an ulp
            assert!((total - sum).abs() <= 1e-18, "{wheel} {t}");
            if wheel == 0
                && flats[0].offset_m(0, 0.0, t) > 0.0
                && flats[1].offset_m(0, 0.0, t) > 0.0
            {
                overlap += 1;
            }
        }
    }
    // the two flats of wheel 0 overlap (3 degrees = 24 mm apart), and add there
    assert!(overlap > 10, "{overlap}");
    assert_eq!(model.excitation.offset_m(1, 0.0, 0.0), 0.0);
    assert_eq!(model.excitation.offset_m(2, 0.0, 0.0), 0.0);
}

#[test]
fn wheel_flats_are_validated_naming_the_field_value_and_range() {
    let parse = |flats: &str, kind: &str| {
        Scenario::from_toml(
            &format!("[vehicle]\nkind = \"{kind}\"\n{flats}"),
            "flat.toml",
        )
    };
    // defaults: radius 0.46 m, new, at the start
    let s = parse(
        "[[vehicle.wheel_flats]]\nwheel = 3\nlength_mm = 50\n",
        "car",
    )
    .unwrap();
    assert_eq!(
        s.vehicle.wheel_flats,
        vec![flat(3, 50.0, FlatProfile::New, 0.0)]
    );
    let s = parse(
        "[[vehicle.wheel_flats]]\nwheel = 0\nlength_mm = 40\nwheel_radius_m = 0.3\nprofile = \"worn\"\nstart_angle_deg = -90\n",
        "quarter_car",
    )
    .unwrap();
    assert_eq!(s.vehicle.wheel_flats[0].profile, FlatProfile::Worn);
    for (flats, kind, field, value, expected) in [
        (
            "wheel = 4\nlength_mm = 50",
            "car",
            "vehicle.wheel_flats.0.wheel",
            "4",
            "0 to 3",
        ),
        (
            "wheel = 1\nlength_mm = 50",
            "quarter_car",
            "vehicle.wheel_flats.0.wheel",
            "1",
            "0 to 0",
        ),
        (
            "wheel = 0\nlength_mm = 50",
            "moving_forces",
            "vehicle.wheel_flats.0.wheel",
            "0",
            "moving_forces has none",
        ),
        (
            "wheel = 0\nlength_mm = 0",
            "car",
            "vehicle.wheel_flats.0.length_mm",
            "0",
            "(0, 200] mm",
        ),
        (
            "wheel = 0\nlength_mm = 201",
            "car",
            "vehicle.wheel_flats.0.length_mm",
            "201",
            "(0, 200] mm",
        ),
        (
            "wheel = 0\nlength_mm = nan",
            "car",
            "vehicle.wheel_flats.0.length_mm",
            "NaN",
            "(0, 200] mm",
        ),
        (
            "wheel = 0\nlength_mm = 50\nwheel_radius_m = 0.2",
            "car",
            "vehicle.wheel_flats.0.wheel_radius_m",
            "0.2",
            "(0.2, 1.0] m",
        ),
        (
            "wheel = 0\nlength_mm = 50\nwheel_radius_m = 1.5",
            "car",
            "vehicle.wheel_flats.0.wheel_radius_m",
            "1.5",
            "(0.2, 1.0] m",
        ),
        (
            "wheel = 0\nlength_mm = 50\nstart_angle_deg = inf",
            "car",
            "vehicle.wheel_flats.0.start_angle_deg",
            "inf",
            "-360000 to 360000 degrees",
        ),
        (
            "wheel = 0\nlength_mm = 50\nstart_angle_deg = 1e50",
            "car",
            "vehicle.wheel_flats.0.start_angle_deg",
            "100000000000000000000000000000000000000000000000000",
            "taken modulo 360",
        ),
        (
            "wheel = 0\nlength_mm = 50\ndepth_mm = 0.3",
            "car",
            "vehicle.wheel_flats.0.depth_mm",
            "0.3",
            "no depth for profile = \"new\"",
        ),
        (
            "wheel = 0\nlength_mm = 50\nprofile = \"worn\"\ndepth_mm = 0.7",
            "car",
            "vehicle.wheel_flats.0.depth_mm",
            "0.7",
            "(0, 0.6799] mm",
        ),
        (
            "wheel = 0\nlength_mm = 50\nprofile = \"worn\"\ndepth_mm = 0",
            "car",
            "vehicle.wheel_flats.0.depth_mm",
            "0",
            "lies within its chord",
        ),
    ] {
        let e = parse(
            &format!(
                "[[vehicle.wheel_flats]]\nwheel = 0\nlength_mm = 50\n[[vehicle.wheel_flats]]\n{flats}\n"
            ),
            kind,
        );
        // the first flat is valid (except on moving forces): the error names the second
        let e = e.unwrap_err().to_string();
        let field = if kind == "moving_forces" {
            field.to_string()
        } else {
            field.replace(".0.", ".1.")
        };
        assert!(
            e.contains(&format!("{field} = {value}")) && e.contains(expected),
            "{flats}: {e}"
        );
    }
    // two cars: 8 wheels
    let s = Scenario::from_toml(
        "[vehicle]\ncars = 2\n[track]\nlength_m = 60\n[[vehicle.wheel_flats]]\nwheel = 7\nlength_mm = 50\n",
        "flat.toml",
    );
    let e = s.unwrap_err().to_string();
    // (the default start puts the second car off the track: move it)
    assert!(e.contains("vehicle.start_m"), "{e}");
    let s = Scenario::from_toml(
        "[vehicle]\ncars = 2\nstart_m = 50\nend_m = 55\n[track]\nlength_m = 60\n[[vehicle.wheel_flats]]\nwheel = 7\nlength_mm = 50\n",
        "flat.toml",
    )
    .unwrap();
    assert_eq!(Model::build(&s).unwrap().excitation.len(), 2);
    let e = Scenario::from_toml(
        "[vehicle]\ncars = 2\nstart_m = 50\nend_m = 55\n[track]\nlength_m = 60\n[[vehicle.wheel_flats]]\nwheel = 8\nlength_mm = 50\n",
        "flat.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("vehicle.wheel_flats.0.wheel = 8") && e.contains("0 to 7"),
        "{e}"
    );
    // an unknown profile is a parse error naming the known ones
    let e = parse(
        "[[vehicle.wheel_flats]]\nwheel = 0\nlength_mm = 50\nprofile = \"square\"\n",
        "car",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("square") && e.contains("new") && e.contains("worn"),
        "{e}"
    );
}

#[test]
fn the_wheel_flat_sample_is_the_table_1_car_with_a_new_50_mm_flat_on_its_leading_wheel() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../samples/wheel-flat.toml");
    let s = Scenario::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    assert_eq!(s.vehicle.kind, VehicleKind::Car);
    assert_eq!(s.vehicle.car, Scenario::default().vehicle.car);
    assert_eq!(s.vehicle.speed_kmh, 80.0);
    assert_eq!(s.vehicle.wheel_flats.len(), 1);
    let f = &s.vehicle.wheel_flats[0];
    assert_eq!(
        (f.wheel, f.length_mm, f.wheel_radius_m, f.profile),
        (0, 50.0, 0.46, FlatProfile::New)
    );
    let model = Model::build(&s).unwrap();
    // several strikes of the leading wheel on the run
    let revolutions = (s.vehicle.end_m - s.vehicle.start_m) / (2.0 * PI * 0.46);
    assert!(revolutions > 4.0, "{revolutions}");
    assert_eq!(model.excitation.len(), 2);
    // what its comments say: strikes of the leading wheel at 28.72, 31.61,
    // 34.50, 37.39 and 40.28 m, each raising its force to about 4.3 times the
    // static load (the peak within the flat's half length after its centre)
    let steps = run(&model);
    let p0 = model.vehicle.wheels[0].static_load_n;
    let c = 2.0 * PI * 0.46;
    for (n, x) in [28.72, 31.61, 34.50, 37.39, 40.28].into_iter().enumerate() {
        let centre = s.vehicle.start_m + 0.46 * PI / 2.0 + n as f64 * c;
        assert!((centre - x).abs() < 0.005, "{centre} vs {x}");
        let (peak, at) = steps
            .iter()
            .filter(|w| (w[0].x_m - centre).abs() < 0.5)
            .map(|w| (w[0].force_n, w[0].x_m))
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        eprintln!(
            "sample strike {n} at {centre:.3} m: {:.1} kN = {:.2} static at +{:.1} mm",
            peak / 1e3,
            peak / p0,
            (at - centre) * 1e3
        );
        assert!(peak > 4.1 * p0 && peak < 4.4 * p0, "strike {n}: {peak}");
        assert!((0.0..0.025).contains(&(at - centre)), "strike {n} at {at}");
    }
    // the probes sit on the rail at the third strike and midway to the fourth
    assert_eq!(s.probes[0].x_m, 34.5);
    assert!((s.probes[1].x_m - (34.503 + 0.5 * c)).abs() < 0.1);
}

/// The Table 1 car at `speed_kmh`, its leading wheel from 25.5 m over 3 m (a
/// revolution of a 0.46 m wheel is 2.89 m), with a 50 mm flat on the leading
/// wheel that strikes after half a revolution (1.445 m, at 26.945 m: 0.245 m
/// past the sleeper at 26.7 m on discrete support).
fn impact_scenario(
    speed_kmh: f64,
    support: SupportKind,
    profile: FlatProfile,
    dt_s: f64,
) -> Scenario {
    let mut s = Scenario::default();
    s.vehicle.speed_kmh = speed_kmh;
    s.vehicle.end_m = s.vehicle.start_m + 3.0;
    s.track.support.kind = support;
    s.solver.dt_s = dt_s;
    s.vehicle.wheel_flats = vec![flat(0, 50.0, profile, 180.0)];
    s
}

/// Peak force of wheel 0, where, and the steps it spent out of contact.
fn impact(s: &Scenario) -> (f64, f64, usize) {
    let steps = run(&Model::build(s).unwrap());
    let mut peak = (f64::NEG_INFINITY, 0.0);
    let mut lost = 0;
    for w in &steps {
        if w[0].force_n > peak.0 {
            peak = (w[0].force_n, w[0].x_m);
        }
        if !w[0].in_contact {
            lost += 1;
        }
    }
    (peak.0, peak.1, lost)
}

/// The impact of a 50 mm flat (R = 0.46 m, depth 0.34 mm) on the Table 1 car.
/// What the literature says that does not hinge on the parameters:
/// - the impact force is a multiple of the static load ("wheel-rail dynamic
///   forces have very large magnitudes, even for low speeds"; "in extreme
///   cases, the wheel-rail force can even reach 10-20 times the normal
///   value");
/// - over a speed range above the low-speed resonance it rises with speed
///   ("over a certain speed, the maximum wheel-rail force is increasing with
///   the vehicle speed"; "as the locomotive speed increases, the impact of the
///   flat on the wheel-rail contact performance intensifies");
/// - at low speed the wheel stays on the rail (the subcritical regime), at
///   higher speed it loses contact over the flat (the transcritical regime)
///   (Steenbergen 2008, "The role of the contact geometry in wheel-rail impact
///   due to wheel flats: Part II"). Below `sqrt(R (P0 / M + g))` (24 km/h for
///   this car: 97.85 kN on 1100 kg of wheel) the wheel can follow its centre's
///   arc about the flat's edge, `v^2 / R`, even on a rigid rail, so it must
///   stay on the rail at 20 km/h;
/// - a new flat strikes harder than a worn one of the same depth (the impact
///   grows with the trajectory's curvature, Steenbergen; Wu and Thompson 2002).
#[test]
fn impact_peaks_of_a_50_mm_flat_on_the_table_1_car() {
    let p0 = Model::build(&Scenario::default()).unwrap().vehicle.wheels[0].static_load_n;
    let centre_x = 25.5 + 0.46 * PI;
    for support in [SupportKind::Continuous, SupportKind::Discrete] {
        let mut last = 0.0;
        for speed in [40.0, 80.0, 120.0] {
            let (peak, x, lost) = impact(&impact_scenario(speed, support, FlatProfile::New, 2e-5));
            let (fine, _, lost_fine) =
                impact(&impact_scenario(speed, support, FlatProfile::New, 1e-5));
            let (worn, _, _) = impact(&impact_scenario(speed, support, FlatProfile::Worn, 2e-5));
            let mut plain = impact_scenario(speed, support, FlatProfile::New, 2e-5);
            plain.vehicle.wheel_flats.clear();
            let (none, _, _) = impact(&plain);
            eprintln!(
                "{support:?} {speed:>5} km/h: new {:.1} kN = {:.2} static at {:.1} mm past the flat's centre, out of contact {:.2} ms; dt 1e-5: {:.1} kN ({:+.2} %), out of contact {:.2} ms; worn {:.1} kN = {:.2} static; no flat {:.2} kN",
                peak / 1e3,
                peak / p0,
                (x - centre_x) * 1e3,
                lost as f64 * 2e-5 * 1e3,
                fine / 1e3,
                (fine / peak - 1.0) * 100.0,
                lost_fine as f64 * 1e-5 * 1e3,
                worn / 1e3,
                worn / p0,
                none / 1e3,
            );
            // a multiple of the static load (2 to 4.8 here), below the
            // extreme 10x
            assert!(
                peak > 1.5 * p0 && peak < 10.0 * p0,
                "{support:?} {speed}: {peak}"
            );
            // rising with speed: by at least 10 % from one speed to the next
            // (measured: 20 to 50 %)
            assert!(
                peak > 1.1 * last,
                "{support:?} {speed}: {peak} after {last}"
            );
            last = peak;
            // the strike of the trailing edge: after the flat's centre, before its end
            let after = x - centre_x;
            assert!(
                (0.0..0.025).contains(&after),
                "{support:?} {speed}: peak at {x}"
            );
            // the wheel leaves the rail at 120 km/h (the transcritical regime)
            if speed == 120.0 {
                assert!(lost > 0 && lost_fine > 0, "{support:?}");
            }
            // the time step resolves the impact: halving it moves the peak by
            // less than 1 % (measured: at most 0.2 %)
            assert!(
                (fine / peak - 1.0).abs() < 0.01,
                "{support:?} {speed}: {peak} vs {fine}"
            );
            // the worn flat of the same depth strikes less hard
            assert!(worn < peak, "{support:?} {speed}: worn {worn} new {peak}");
            // without the flat the wheel load stays within 1 % of the static one
            assert!(none < 1.01 * p0, "{support:?} {speed}: {none}");
        }
        // subcritical: v^2 / R below what the static load and gravity can
        // give the wheel, so it stays on the rail
        let m = 1100.0;
        let critical_kmh = (0.46 * (p0 / m + 9.81)).sqrt() * 3.6;
        let (peak, _, lost) = impact(&impact_scenario(20.0, support, FlatProfile::New, 2e-5));
        eprintln!(
            "{support:?}    20 km/h: new {:.1} kN = {:.2} static, out of contact {:.2} ms (rigid-rail critical speed {critical_kmh:.1} km/h)",
            peak / 1e3,
            peak / p0,
            lost as f64 * 2e-5 * 1e3
        );
        assert!(critical_kmh > 20.0, "{critical_kmh}");
        assert_eq!(lost, 0, "{support:?} at 20 km/h");
    }
}

/// The new flat's path against the rolling construction computed directly:
/// the wheel's outline as a polygon (the chord's two ends and 2^17 points on
/// the arc) rolled without slip on a straight line. Each vertex then touches
/// the line at its distance along the outline, and at a rotation `phi` the
/// centre stands above the lowest vertex, at its height over the line and its
/// horizontal offset from it. Against that, within 1e-9 m, and the small-angle
/// limit `L^2 / (8R)` of the depth.
#[test]
fn the_new_flats_path_is_its_wheels_outline_rolled_on_a_line() {
    let (r, l) = (0.46f64, 0.05f64);
    let theta0 = (0.5 * l / r).asin();
    // vertices by angle from the flat's centre, counterclockwise: the chord's
    // ends at -theta0 (A) and +theta0 (B), the arc from B round to A
    let n = 1usize << 17;
    let arc = 2.0 * PI - 2.0 * theta0;
    let mut angles = vec![-theta0];
    angles.extend((0..n).map(|k| theta0 + arc * k as f64 / n as f64));
    // ground position of each vertex: its distance along the outline from A
    let point = |a: f64| (r * a.sin(), -r * a.cos());
    let mut ground = vec![0.0];
    for k in 1..angles.len() {
        let (p, q) = (point(angles[k - 1]), point(angles[k]));
        ground.push(ground[k - 1] + (q.0 - p.0).hypot(q.1 - p.1));
    }
    // the arc before A (angles just below -theta0, i.e. the end of the list)
    // lies at negative ground positions
    let before: Vec<(f64, f64)> = (1..200)
        .map(|j| {
            let a = -theta0 - arc * j as f64 / n as f64;
            let chord = 2.0 * r * (0.5 * arc / n as f64).sin();
            (a, -(j as f64) * chord)
        })
        .collect();
    let vertices: Vec<(f64, f64)> = angles
        .iter()
        .cloned()
        .zip(ground.iter().cloned())
        .take(400)
        .chain(before)
        .collect();
    let flat = WheelFlat::new(0, l, r, FlatProfile::New, 0.0, None);
    // rotations from 100 vertex spacings before A to 100 after B
    let spacing = arc / n as f64;
    let (from, to) = (-theta0 - 100.0 * spacing, theta0 + 100.0 * spacing);
    let mut worst: f64 = 0.0;
    let samples = 20_001;
    for k in 0..samples {
        let phi = from + (to - from) * k as f64 / (samples - 1) as f64;
        // the lowest vertex after turning the wheel by phi (clockwise rolling
        // brings angle phi to the bottom)
        let &(a, g) = vertices
            .iter()
            .max_by(|x, y| (x.0 - phi).cos().total_cmp(&(y.0 - phi).cos()))
            .unwrap();
        let height = r * (a - phi).cos();
        let centre_x = g - r * (a - phi).sin();
        // the flat's centre rolls over the line at L/2 (A at 0, B at L)
        let u = centre_x - 0.5 * l;
        worst = worst.max((flat.shape_m(u) - (r - height)).abs());
    }
    eprintln!(
        "new flat vs the rolled outline: largest difference {worst:.3e} m over {samples} rotations \
         (the polygon's own sag between arc vertices is {:.1e} m)",
        r * (1.0 - (0.5 * spacing).cos())
    );
    assert!(worst <= 1e-9, "{worst}");
    // the small-angle limit: depth / (L^2 / 8R) -> 1 as L -> 0, as 1 + L^2 / (16 R^2)
    for l in [0.005, 0.02, 0.05, 0.1] {
        let f = WheelFlat::new(0, l, r, FlatProfile::New, 0.0, None);
        let ratio = f.depth_m() / (l * l / (8.0 * r));
        let expected = l * l / (16.0 * r * r);
        eprintln!(
            "L = {l} m: depth / (L^2/8R) - 1 = {:.4e} (L^2/16R^2 = {expected:.4e})",
            ratio - 1.0
        );
        assert!(
            ((ratio - 1.0) / expected - 1.0).abs() < 0.01,
            "{l}: {ratio}"
        );
    }
}
