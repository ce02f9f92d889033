//! A small driver for profiling a step (perf, callgrind): the bench's
//! `window` cases without the CLI. `cargo run --release -p railvti-core
//! --example step_cost -- CARS METRES [hash]` runs CARS baseline cars at 160 km/h
//! over METRES of a 1 km line on the auto window (dt 1e-4 s, 0.5 m
//! elements) and prints the run's peaks in full, a hash of the bits of
//! every step's state (track, vehicle, wheels: two builds that print the
//! same hash computed the same numbers) and the wall time.

use railvti_core::scenario::Window;
use railvti_core::{Model, Observer, ObserverError, Scenario, StepView, SummaryObserver, simulate};

/// FNV-1a over the bits of every value of every step.
struct BitHash(u64);

impl BitHash {
    fn add(&mut self, values: &[f64]) {
        for x in values {
            for byte in x.to_bits().to_le_bytes() {
                self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x100_0000_01b3);
            }
        }
    }
}

impl Observer for BitHash {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        for x in [
            &v.track.u,
            &v.track.v,
            &v.track.a,
            &v.track.constraint_force_n,
        ] {
            self.add(x);
        }
        for x in [&v.vehicle.u, &v.vehicle.v, &v.vehicle.a] {
            self.add(x.as_slice());
        }
        for w in v.wheels {
            self.add(&[w.force_n, w.rail_w_m, w.wheel_z_m, w.penetration_m]);
        }
        self.add(&[v.newton_residual_n, v.newton_iterations as f64]);
        Ok(())
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cars: usize = args.get(1).map_or(1, |a| a.parse().expect("CARS"));
    let metres: f64 = args.get(2).map_or(900.0, |a| a.parse().expect("METRES"));
    let mut s = Scenario::default();
    s.track.length_m = 1000.0;
    s.track.element_length_m = 0.5;
    s.solver.dt_s = 1e-4;
    s.solver.window = Window::Auto;
    s.probes.clear();
    s.vehicle.cars = cars;
    // the bench's start: 75 m for a car, 260 m for a train
    s.vehicle.start_m = if cars == 1 { 75.0 } else { 260.0 };
    s.vehicle.end_m = s.vehicle.start_m + metres;
    let model = Model::build(&s).expect("a valid scenario");
    let mut peaks = SummaryObserver::new();
    let mut hash = BitHash(0xcbf2_9ce4_8422_2325);
    let hashing = args.get(3).is_some_and(|a| a == "hash");
    let out = if hashing {
        simulate(&model, &mut [&mut peaks, &mut hash], None)
    } else {
        simulate(&model, &mut [&mut peaks], None)
    }
    .expect("a run");
    println!("{:?}", peaks.summary);
    if hashing {
        println!("state hash {:016x}", hash.0);
    }
    println!(
        "{} DOFs x {} steps: {:.3} s wall, {:.3} us per step",
        model.dofs(),
        model.steps,
        out.wall_s,
        out.wall_s * 1e6 / model.steps as f64
    );
}
