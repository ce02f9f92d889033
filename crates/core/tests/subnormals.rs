//! No subnormal numbers on a long whole track (issue 13, item 3).
//!
//! The static bowl decays like `e^(-beta x)`, so far from the car a long
//! track's state would pass below the smallest normal double into subnormal
//! numbers, which Intel CPUs compute about 100 times slower. The solves and the
//! time step flush values below `linalg::banded::FLUSH_BELOW` (1e-200) to zero,
//! in software, so the result is the same on every CPU. The slowdown depends
//! on the CPU; these counts do not.

use railvti_core::linalg::banded::FLUSH_BELOW;
use railvti_core::model::Model;
use railvti_core::scenario::{Scenario, Window};
use railvti_core::solver::integrator::Integrator;
use railvti_core::solver::statics::static_equilibrium;
use railvti_core::{TrackState, VehicleMotion, WheelState};

/// Time steps of the run (0.1 s, 4.4 m at 160 km/h and 5e-5 s).
const STEPS: usize = 2000;

/// The baseline car mid-way along a 3 km whole track.
fn whole_track_3km() -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = 3000.0;
    s.solver.window = Window::Off;
    s.probes.clear();
    s.vehicle.start_m = 1500.0;
    let v = s.vehicle.speed_kmh / 3.6;
    s.vehicle.end_m = s.vehicle.start_m + v * s.solver.dt_s * STEPS as f64;
    s
}

fn subnormals(values: &[f64]) -> usize {
    values.iter().filter(|x| x.is_subnormal()).count()
}

/// Per step: subnormals in the state, in the solver's work vectors, and the
/// track displacements that are exactly zero (the flushed far field).
#[derive(Default)]
struct Count {
    state: Vec<usize>,
    work: Vec<usize>,
    zero_u: Vec<usize>,
    tiny_nonzero: usize,
}

impl Count {
    fn add(&mut self, t: &TrackState, veh: &VehicleMotion, wheels: &[WheelState], work: usize) {
        let mut state = subnormals(&t.u) + subnormals(&t.v) + subnormals(&t.a);
        state += subnormals(veh.u.as_slice())
            + subnormals(veh.v.as_slice())
            + subnormals(veh.a.as_slice());
        for w in wheels {
            state += subnormals(&[w.force_n, w.penetration_m, w.rail_w_m, w.wheel_z_m]);
        }
        self.state.push(state);
        self.work.push(work);
        self.zero_u.push(t.u.iter().filter(|x| **x == 0.0).count());
        self.tiny_nonzero += [&t.u, &t.v, &t.a]
            .iter()
            .flat_map(|x| x.iter())
            .filter(|x| **x != 0.0 && x.abs() < FLUSH_BELOW)
            .count();
    }
}

/// The solver's work vectors hold no subnormal: the time loop of
/// `railvti_core::simulate`, driven here step by step, since an observer
/// sees the state and never the integrator.
#[test]
fn a_3km_whole_track_holds_no_subnormal_after_any_step() {
    let model = Model::build(&whole_track_3km()).unwrap();
    assert!(model.window.is_none());
    let mut count = Count::default();
    let st = static_equilibrium(&model, model.start_m).unwrap();
    let mut integrator = Integrator::new(&model).unwrap();
    let (mut track, mut vehicle, mut wheels) = (st.track, st.vehicle, st.wheels);
    let work = |i: &Integrator<'_>| i.work_vectors().iter().map(|w| subnormals(w)).sum();
    count.add(&track, &vehicle, &wheels, work(&integrator));
    for step in 1..=model.steps {
        let x = model.front_x_m(step as f64 * model.dt_s);
        integrator.follow(x, &mut track).unwrap();
        integrator
            .step(&mut track, &mut vehicle, &mut wheels, x)
            .unwrap();
        count.add(&track, &vehicle, &wheels, work(&integrator));
    }
    assert_eq!(count.state.len(), STEPS + 1);
    let (state, work): (usize, usize) = (count.state.iter().sum(), count.work.iter().sum());
    assert_eq!(state, 0, "subnormals in the state over the run");
    assert_eq!(work, 0, "subnormals in the work vectors over the run");
    assert_eq!(count.tiny_nonzero, 0, "stored values below FLUSH_BELOW");
    // the test means something: the bowl reaches the flush threshold well
    // inside the track, so most of the far field is exactly zero (1.5 km each
    // side of the car; e^(-beta x) < 1e-200 beyond ~370 m at 62.3 MPa)
    let n = model.layout.dofs;
    for (step, zeros) in count.zero_u.iter().enumerate() {
        assert!(
            *zeros > n / 2,
            "step {step}: only {zeros} of {n} DOFs are exactly zero"
        );
    }
}
