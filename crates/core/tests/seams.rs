//! The two extension seams: the rail element (`track.rail.beam`) and the
//! per-wheel excitation `(wheel, x, travelled) -> offset`.

use std::sync::{Arc, Mutex};

use railvti_core::Model;
use railvti_core::model::excitation::{Excitation, RailProfile};
use railvti_core::model::rail::{RailBeam, RailElement};
use railvti_core::scenario::{BeamTheory, Irregularity, Scenario};
use railvti_core::solver::statics::static_equilibrium;

use crate::common;
use common::wheel_history as run;

/// The baseline car, run over `length_m` from its usual start.
fn short_baseline(length_m: f64) -> Scenario {
    let mut s = Scenario::default();
    s.vehicle.end_m = s.vehicle.start_m + length_m;
    s
}

#[test]
fn the_model_stays_clone_debug_send_sync() {
    fn check<T: Clone + std::fmt::Debug + Send + Sync>() {}
    check::<Model>();
    check::<RailBeam>();
    check::<railvti_core::model::excitation::Excitations>();
}

#[test]
fn the_default_rail_is_the_euler_bernoulli_element_of_the_rail_properties() {
    let model = Model::build(&Scenario::default()).unwrap();
    assert_eq!(model.scenario.track.rail.beam, BeamTheory::EulerBernoulli);
    let RailBeam::EulerBernoulli(eb) = model.layout.element else {
        panic!("the default rail is Euler-Bernoulli");
    };
    assert_eq!(eb.ei_n_m2, model.rail.ei_n_m2);
    assert_eq!(eb.mass_kg_per_m, model.rail.mass_kg_per_m);
    // the layout interpolates with the element
    let l = model.layout.element_length_m;
    for x in [0.0, 10.03, 19.5, 27.77, 39.0] {
        let (e, local) = model.layout.locate(x);
        let (dofs, n) = model.layout.interpolation(x);
        assert_eq!(dofs, model.layout.element_dofs(e));
        assert_eq!(n, model.layout.element.shape(local, l));
    }
}

#[test]
fn static_slope_is_the_nodal_rotation_for_euler_bernoulli() {
    // the moving static start used theta as dw/dx; through the element's slope it
    // is the same number, bit for bit
    let model = Model::build(&Scenario::default()).unwrap();
    let st = static_equilibrium(&model, model.start_m).unwrap();
    let u = &st.track.u;
    for i in 0..model.layout.node_dofs.len() {
        assert_eq!(
            model.layout.node_slope(u, i),
            model.layout.node_theta(u, i),
            "node {i}"
        );
    }
}

#[test]
fn unknown_beam_theory_is_rejected_naming_the_field() {
    let e = Scenario::from_toml("[track.rail]\nbeam = \"rayleigh\"\n", "s.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("track.rail.beam") && e.contains("rayleigh") && e.contains("timoshenko"),
        "{e}"
    );
    let set = [(
        "track.rail.beam".to_string(),
        toml::Value::String("shear".into()),
    )];
    let e = Scenario::from_toml_with_overrides("", "s.toml", &set)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("track.rail.beam") && e.contains("shear") && e.contains("euler_bernoulli"),
        "{e}"
    );
    // the one known value, written or defaulted
    let s = Scenario::from_toml("[track.rail]\nbeam = \"euler_bernoulli\"\n", "s.toml").unwrap();
    assert_eq!(s, Scenario::default());
    assert!(
        Scenario::default()
            .to_toml()
            .contains("beam = \"euler_bernoulli\"")
    );
}

fn dips() -> Vec<Irregularity> {
    vec![
        Irregularity::VDip {
            x_m: 25.8,
            depth_mm: 2.0,
            length_m: 1.0,
        },
        Irregularity::CosineDip {
            x_m: 23.3,
            depth_mm: 1.0,
            length_m: 0.6,
        },
    ]
}

#[test]
fn rail_fixed_excitation_is_the_profile_under_every_wheel() {
    let mut s = short_baseline(0.5);
    s.irregularity = dips();
    let model = Model::build(&s).unwrap();
    let profile = RailProfile::from_scenario(&s.irregularity).unwrap();
    assert_eq!(model.excitation.len(), 1);
    for wheel in 0..model.vehicle.wheels.len() {
        for k in 0..=400 {
            let x = 22.5 + k as f64 * 0.01;
            let expected = profile.at(x).to_bits();
            assert_eq!(model.wheel_excitation_m(wheel, x).to_bits(), expected);
            for travelled in [0.0, 0.37, 5.0] {
                assert_eq!(
                    model.excitation.offset_m(wheel, x, travelled).to_bits(),
                    expected
                );
            }
        }
    }
    // and what the solver used, at every step of a run over both dips
    let steps = run(&model);
    let mut nonzero = [0usize; 4];
    for wheels in &steps {
        for (j, w) in wheels.iter().enumerate() {
            assert_eq!(w.irregularity_m.to_bits(), profile.at(w.x_m).to_bits());
            if w.irregularity_m != 0.0 {
                nonzero[j] += 1;
            }
        }
    }
    // the leading wheel crosses the V dip, the second the cosine dip
    assert!(nonzero[0] > 100 && nonzero[1] > 100, "{nonzero:?}");
}

/// A toy wheel-fixed excitation: `offset(travelled)` under one wheel only. It
/// records what it was asked.
#[derive(Debug)]
struct OneWheel {
    wheel: usize,
    offset: fn(f64) -> f64,
    calls: Mutex<Vec<(usize, f64, f64)>>,
}

impl OneWheel {
    fn new(wheel: usize, offset: fn(f64) -> f64) -> Arc<Self> {
        Arc::new(Self {
            wheel,
            offset,
            calls: Mutex::new(Vec::new()),
        })
    }
}

impl Excitation for OneWheel {
    fn offset_m(&self, wheel: usize, x_m: f64, travelled_m: f64) -> f64 {
        self.calls.lock().unwrap().push((wheel, x_m, travelled_m));
        if wheel == self.wheel {
            (self.offset)(travelled_m)
        } else {
            0.0
        }
    }
}

#[test]
fn a_wheel_fixed_excitation_moves_only_its_wheel_statically() {
    let base = Model::build(&Scenario::default()).unwrap();
    let toy = OneWheel::new(2, |_| 0.4e-3);
    let mut model = base.clone();
    model.excitation.push(toy.clone());
    assert_eq!(model.excitation.len(), 2);
    let (a, b) = (
        static_equilibrium(&base, base.start_m).unwrap(),
        static_equilibrium(&model, model.start_m).unwrap(),
    );
    // asked once per wheel, at its own position, having travelled nothing yet
    let calls = toy.calls.lock().unwrap().clone();
    assert_eq!(calls.len(), 4);
    for (j, &(wheel, x, travelled)) in calls.iter().enumerate() {
        assert_eq!((wheel, x, travelled), (j, a.wheels[j].x_m, 0.0));
    }
    for j in 0..4 {
        let (wa, wb) = (&a.wheels[j], &b.wheels[j]);
        if j == 2 {
            assert_eq!(wb.irregularity_m, 0.4e-3);
            // the wheel rests 0.4 mm lower on the same contact
            let dz = wb.wheel_z_m - wa.wheel_z_m;
            assert!((dz - 0.4e-3).abs() < 1e-9, "wheel 2 moved {dz}");
        } else {
            assert_eq!(wb.irregularity_m, 0.0);
            assert!(
                (wb.wheel_z_m - wa.wheel_z_m).abs() < 1e-12,
                "wheel {j} moved {}",
                wb.wheel_z_m - wa.wheel_z_m
            );
        }
        // the half car is statically determinate (a carbody on two bogies, each on
        // two wheelsets): an offset under one wheel changes no static load, hence no
        // penetration
        assert!((wb.force_n - wa.force_n).abs() < 1e-3, "wheel {j}");
        assert!(
            (wb.penetration_m - wa.penetration_m).abs() < 1e-12,
            "wheel {j}"
        );
    }
}

/// A 0.5 mm, 0.3 m long V bump that the wheel meets 0.1 m after its start.
fn bump(travelled: f64) -> f64 {
    let s = (travelled - 0.25).abs() / 0.15;
    if s < 1.0 { 0.5e-3 * (1.0 - s) } else { 0.0 }
}

#[test]
fn a_wheel_fixed_excitation_excites_its_wheel_in_a_run() {
    let base = Model::build(&short_baseline(0.6)).unwrap();
    let plain = run(&base);
    for wheel in [1, 3] {
        let toy = OneWheel::new(wheel, bump);
        let mut model = base.clone();
        model.excitation.push(toy.clone());
        let excited = run(&model);
        assert_eq!(excited.len(), plain.len());
        // every call: travelled = x - x at the start, for that wheel
        for &(j, x, travelled) in toy.calls.lock().unwrap().iter() {
            assert_eq!(travelled, x - model.wheel_start_x_m(j));
        }
        let mut max_df = [0.0f64; 4];
        let mut max_dd = [0.0f64; 4];
        for (p, e) in plain.iter().zip(&excited) {
            for j in 0..4 {
                let expected = if j == wheel {
                    bump(e[j].x_m - model.wheel_start_x_m(j))
                } else {
                    0.0
                };
                assert_eq!(e[j].irregularity_m, expected);
                max_df[j] = max_df[j].max((e[j].force_n - p[j].force_n).abs());
                max_dd[j] = max_dd[j].max((e[j].penetration_m - p[j].penetration_m).abs());
            }
        }
        // its own force and penetration change most (by kilonewtons and
        // micrometres); the wheel 2.5 m away on the same bogie feels it through the
        // rail's bending waves and the bogie, the other bogie's wheels hardly
        let bogie = |j: usize| j / 2;
        assert!(max_df[wheel] > 5e3, "wheel {wheel}: {max_df:?}");
        for j in (0..4).filter(|&j| j != wheel) {
            let share = if bogie(j) == bogie(wheel) { 0.8 } else { 0.2 };
            assert!(
                max_df[j] < share * max_df[wheel],
                "wheel {wheel}: {max_df:?}"
            );
            assert!(
                max_dd[j] < share * max_dd[wheel],
                "wheel {wheel}: {max_dd:?}"
            );
        }
    }
}
