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
    let d = 0.05 * 0.05 / (16.0 * 0.46);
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
        assert!((model.excitation.offset_m(2, 0.0, t) - d).abs() < 1e-15);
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
    // step: 4 d / L * 1.1 mm = 0.03 mm)
    let half_step_m = 0.5 * model.speed_m_per_s * model.dt_s + 1e-12;
    for (n, &(depth, t)) in deepest.iter().enumerate() {
        let strike = f.centre_travel_m + n as f64 * c;
        assert!(
            (t - strike).abs() <= half_step_m,
            "pass {n}: {t} vs {strike}"
        );
        assert!(
            d - depth <= 4.0 * d / 0.05 * half_step_m,
            "pass {n}: {depth}"
        );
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
            "finite",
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
    // 34.50, 37.39 and 40.28 m, each raising its force to about 2.7 times the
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
        assert!(peak > 2.5 * p0 && peak < 2.9 * p0, "strike {n}: {peak}");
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
///   due to wheel flats: Part II");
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
            // a multiple of the static load (1.6 to 3.3 here), below the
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
            // the wheel stays on the rail at 40 km/h and leaves it at 120 km/h
            if speed == 40.0 {
                assert_eq!((lost, lost_fine), (0, 0), "{support:?}");
            }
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
    }
}
