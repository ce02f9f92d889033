//! The moving computational window (issue 13, item 1) against the whole track,
//! the infinite beam and Hetényi's beam on piecewise support.

use railvti_core::SummaryObserver;
use railvti_core::model::Model;
use railvti_core::scenario::{
    Irregularity, MovingForce, Scenario, SupportKind, SupportSection, VehicleKind, Window,
};
use railvti_core::solver::statics::static_equilibrium;
use railvti_core::solver::{RunStatus, simulate};
use railvti_core::{Observer, ObserverError, StepView};

/// Each wheel's contact force and the rail deflection under it, every step.
#[derive(Default)]
struct History {
    force_n: Vec<Vec<f64>>,
    rail_w_m: Vec<Vec<f64>>,
    origins_m: Vec<f64>,
}

impl Observer for History {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        if self.force_n.is_empty() {
            self.force_n = vec![Vec::new(); v.wheels.len()];
            self.rail_w_m = vec![Vec::new(); v.wheels.len()];
        }
        for (i, w) in v.wheels.iter().enumerate() {
            self.force_n[i].push(w.force_n);
            self.rail_w_m[i].push(w.rail_w_m);
        }
        self.origins_m.push(v.layout.origin_m());
        Ok(())
    }
}

struct Run {
    max_deflection_mm: f64,
    max_force_kn: f64,
    history: History,
    static_load_n: f64,
    bays: usize,
}

fn run(s: &Scenario) -> Run {
    let model = Model::build(s).unwrap();
    let mut summary = SummaryObserver::new();
    let mut history = History::default();
    let outcome = simulate(&model, &mut [&mut summary, &mut history], None).unwrap();
    assert_eq!(outcome.status, RunStatus::Complete);
    let first = history.origins_m[0];
    let last = *history.origins_m.last().unwrap();
    Run {
        max_deflection_mm: summary.summary.max_rail_deflection_mm,
        max_force_kn: summary.summary.max_contact_force_kn,
        history,
        static_load_n: model.static_wheel_load_n(),
        bays: ((last - first) / model.layout.element_length_m).round() as usize,
    }
}

/// The baseline car over 40 m in the middle of a 501 m track (the shortest
/// on which `auto` uses a window), 0.3 m elements.
fn line_501m(discrete: bool, dip: bool, speed_kmh: f64) -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = 501.0;
    s.track.element_length_m = 0.3;
    s.probes.clear();
    if discrete {
        s.track.support.kind = SupportKind::Discrete;
    }
    s.vehicle.speed_kmh = speed_kmh;
    s.vehicle.start_m = 230.0;
    s.vehicle.end_m = 270.0;
    if dip {
        s.irregularity.push(Irregularity::VDip {
            x_m: 250.15,
            depth_mm: 2.0,
            length_m: 1.0,
        });
    }
    s
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn window_matches_the_whole_track_within_half_a_percent() {
    for discrete in [false, true] {
        for dip in [false, true] {
            for speed in [80.0, 250.0] {
                let case = format!("discrete {discrete}, dip {dip}, {speed} km/h");
                let mut whole = line_501m(discrete, dip, speed);
                whole.solver.window = Window::Off;
                let mut windowed = whole.clone();
                windowed.solver.window = Window::Auto;
                let model = Model::build(&windowed).unwrap();
                let w = model.window.as_ref().expect("auto gives a window on 501 m");
                assert!(
                    w.length_m(0.3) < 100.0,
                    "{case}: auto window {} m",
                    w.length_m(0.3)
                );
                let (a, b) = (run(&whole), run(&windowed));
                assert!(
                    b.bays >= 60,
                    "{case}: the window moved only {} elements",
                    b.bays
                );
                let (dw, df) = (
                    rel(b.max_deflection_mm, a.max_deflection_mm),
                    rel(b.max_force_kn, a.max_force_kn),
                );
                eprintln!("{case}: peak deflection {dw:.2e}, peak force {df:.2e} relative");
                assert!(dw < 0.005, "{case}: peak deflection differs by {dw:.2e}");
                assert!(df < 0.005, "{case}: peak contact force differs by {df:.2e}");
                for (wheel, (fa, fb)) in
                    a.history.force_n.iter().zip(&b.history.force_n).enumerate()
                {
                    let ms = fa.iter().zip(fb).map(|(x, y)| (x - y).powi(2)).sum::<f64>()
                        / fa.len() as f64;
                    let rms = ms.sqrt() / a.static_load_n;
                    eprintln!(
                        "{case}: wheel {wheel} force RMS difference {rms:.2e} of the static load"
                    );
                    assert!(
                        rms < 0.005,
                        "{case}: wheel {wheel} force history RMS difference {rms:.2e} of the static load"
                    );
                }
            }
        }
    }
}

/// Critical speed `(4 k EI / m^2)^(1/4)` of the rail on the Winkler foundation.
fn critical_speed_m_per_s(s: &Scenario) -> f64 {
    let r = &s.track.rail;
    let ei = r.youngs_modulus_pa * r.second_moment_m4;
    let m = r.density_kg_m3 * r.area_m2;
    let k = s.track.support.modulus_mpa * 1e6;
    (4.0 * k * ei / (m * m)).powf(0.25)
}

#[test]
fn a_moving_load_at_half_the_critical_speed_keeps_the_infinite_beam_deflection() {
    let mut s = Scenario::default();
    s.track.length_m = 1600.0;
    s.track.element_length_m = 0.1;
    s.track.damping.alpha_per_s = 0.0;
    s.track.damping.beta_s = 0.0;
    s.track.axial.temperature_change_c = None;
    s.track.axial.force_kn = Some(0.0);
    s.probes.clear();
    s.vehicle.kind = VehicleKind::MovingForces;
    s.vehicle.forces = vec![MovingForce {
        offset_m: 0.0,
        force_kn: 100.0,
    }];
    let v_cr = critical_speed_m_per_s(&s);
    let v = 0.5 * v_cr;
    s.vehicle.speed_kmh = v * 3.6;
    s.vehicle.start_m = 200.0;
    s.vehicle.end_m = 1400.0;
    s.solver.window = Window::LengthM(120.0);
    let r = &s.track.rail;
    let ei = r.youngs_modulus_pa * r.second_moment_m4;
    let k = s.track.support.modulus_mpa * 1e6;
    let beta = (k / (4.0 * ei)).powf(0.25);
    let w_static = 100e3 * beta / (2.0 * k);
    let expected = w_static / (1.0 - 0.25f64).sqrt();
    let run = run(&s);
    assert!(run.bays > 10_000, "the window moved {} elements", run.bays);
    let w = &run.history.rail_w_m[0];
    // the run starts from the static bowl, not from the steady state at
    // speed; the free vibration this starts (at the foundation's cut-off
    // frequency, undamped, so it leaves only by radiating into the absorbing
    // zones) is within 2 % after the first 100 m. From there on, over 1.1 km,
    // the deflection under the load holds.
    let dx = v * s.solver.dt_s;
    let settle = (100.0 / dx) as usize;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &x in &w[settle..] {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    assert!(
        rel(lo, expected) < 0.02 && rel(hi, expected) < 0.02,
        "deflection under the load {lo:.6e}..{hi:.6e} m, infinite beam {expected:.6e} m"
    );
    // no growing reflection: the last 200 m hold as tightly as the 200 m after
    // settling (the free vibration dies away, a reflection would grow)
    let span = (200.0 / dx) as usize;
    let spread = |x: &[f64]| {
        x.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - x.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let early = spread(&w[settle..settle + span]);
    let late = spread(&w[w.len() - span..]);
    eprintln!(
        "under the load {:.4}..{:.4} of the infinite beam; spread {:.2e} m early, {:.2e} m late",
        lo / expected,
        hi / expected,
        early,
        late
    );
    assert!(
        late <= early,
        "spread of the deflection: {early:.3e} m early, {late:.3e} m late"
    );
}

#[test]
fn a_static_load_far_from_a_section_change_gives_its_sections_hetenyi_value() {
    let mut s = Scenario::default();
    s.track.length_m = 600.0;
    s.track.element_length_m = 0.1;
    s.track.axial.temperature_change_c = None;
    s.track.axial.force_kn = Some(0.0);
    s.probes.clear();
    s.track.support.modulus_mpa = 62.3;
    s.track.support.sections = vec![
        SupportSection {
            from_m: 200.0,
            to_m: 400.0,
            modulus_mpa: 30.0,
            damping_kns_per_m2: None,
            kind: None,
        },
        SupportSection {
            from_m: 400.0,
            to_m: 600.0,
            modulus_mpa: 150.0,
            damping_kns_per_m2: None,
            kind: None,
        },
    ];
    s.vehicle.kind = VehicleKind::MovingForces;
    s.vehicle.forces = vec![MovingForce {
        offset_m: 0.0,
        force_kn: 100.0,
    }];
    let r = &s.track.rail;
    let ei = r.youngs_modulus_pa * r.second_moment_m4;
    for window in [Window::Off, Window::LengthM(120.0)] {
        for (x, k_mpa) in [(100.0, 62.3), (300.0, 30.0), (500.0, 150.0)] {
            s.solver.window = window;
            s.vehicle.start_m = x;
            s.vehicle.end_m = x + 1.0;
            let model = Model::build(&s).unwrap();
            let st = static_equilibrium(&model, x).unwrap();
            let k = k_mpa * 1e6;
            let beta = (k / (4.0 * ei)).powf(0.25);
            let hetenyi = 100e3 * beta / (2.0 * k);
            let w = st.wheels[0].rail_w_m;
            eprintln!("{window:?} at {x} m: {:.2e} from Hetenyi", rel(w, hetenyi));
            assert!(
                rel(w, hetenyi) < 0.01,
                "{window:?} at {x} m: {w:.6e} m, Hetényi {hetenyi:.6e} m"
            );
        }
    }
}
