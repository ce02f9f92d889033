//! The batch engine's lanes against the same runs alone (issue 35): every
//! lane's every step (the whole track, vehicle and wheel state, the Newton
//! iterations and residual, the events), its summary and its outcome are the
//! run's alone to the bit, with lanes that separate, lanes whose voids close
//! at different times, a lane that diverges while the others finish, lanes of
//! different lengths, speeds and integration schemes, and batches that fill
//! their vector lanes exactly or leave some empty.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use railvti_core::scenario::parse_override;
use railvti_core::solver::{
    BatchKey, MAX_LANES, RunOutcome, RunStatus, batch_groups, simulate_batch,
};
use railvti_core::{Model, Observer, ObserverError, Scenario, StepView, SummaryObserver, simulate};

/// A digest of everything a step shows its observers, bit for bit.
#[derive(Default)]
struct Steps {
    digests: Vec<u64>,
    separations: usize,
    void_closings: usize,
}

impl Observer for Steps {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        let mut h = DefaultHasher::new();
        let mut bits = |x: f64| x.to_bits().hash(&mut h);
        bits(v.t_s);
        bits(v.front_x_m);
        for x in v.track.u.iter().chain(&v.track.v).chain(&v.track.a) {
            bits(*x);
        }
        for x in &v.track.constraint_force_n {
            bits(*x);
        }
        for x in v
            .vehicle
            .u
            .iter()
            .chain(v.vehicle.v.iter())
            .chain(v.vehicle.a.iter())
        {
            bits(*x);
        }
        for w in v.wheels {
            for x in [
                w.x_m,
                w.force_n,
                w.penetration_m,
                w.rail_w_m,
                w.irregularity_m,
                w.wheel_z_m,
            ] {
                bits(x);
            }
            bits(if w.in_contact { 1.0 } else { 0.0 });
        }
        bits(v.newton_residual_n);
        (
            v.step,
            v.newton_iterations,
            v.separations,
            v.void_closings,
            v.void_openings,
            v.layout.first_node,
            v.strikes.len(),
        )
            .hash(&mut h);
        self.digests.push(h.finish());
        self.separations = v.separations;
        self.void_closings = v.void_closings;
        Ok(())
    }
}

/// A scenario from `--set` overrides of the default.
fn scenario(sets: &[&str]) -> Scenario {
    let overrides: Vec<_> = sets.iter().map(|s| parse_override(s).unwrap()).collect();
    Scenario::from_toml_with_overrides("", "batch test", &overrides).unwrap()
}

/// A run's record: its steps, its summary and how it ended.
struct Record {
    steps: Steps,
    summary: railvti_core::Summary,
    status: RunStatus,
    done: usize,
    window_moves: (usize, usize),
}

impl Record {
    /// The record of a run that ended as `out`, its summary without its
    /// wall times (which differ between any two runs).
    fn of(steps: Steps, mut summary: railvti_core::Summary, out: RunOutcome) -> Self {
        summary.wall_s = 0.0;
        summary.dof_steps_per_s = 0.0;
        Self {
            steps,
            summary,
            status: out.status,
            done: out.steps,
            window_moves: out.window_moves,
        }
    }
}

fn alone(model: &Model) -> Record {
    let (mut steps, mut summary) = (Steps::default(), SummaryObserver::new());
    let out = simulate(model, &mut [&mut steps, &mut summary], None).unwrap();
    Record::of(steps, summary.summary, out)
}

fn batched(models: &[Model]) -> Vec<Record> {
    let mut observers: Vec<(Steps, SummaryObserver)> = models
        .iter()
        .map(|_| (Steps::default(), SummaryObserver::new()))
        .collect();
    let mut lists: Vec<[&mut dyn Observer; 2]> = observers
        .iter_mut()
        .map(|(s, p)| [s as &mut dyn Observer, p as &mut dyn Observer])
        .collect();
    let refs: Vec<&Model> = models.iter().collect();
    let outcomes = simulate_batch(&refs, &mut lists, None);
    drop(lists);
    outcomes
        .into_iter()
        .zip(observers)
        .map(|(out, (steps, summary))| Record::of(steps, summary.summary, out.unwrap()))
        .collect()
}

/// Runs `sets` (one scenario each) alone and as one batch and asserts each
/// lane is its run alone to the bit; returns the records.
fn lanes_are_runs_alone(sets: &[&[&str]]) -> Vec<Record> {
    let models: Vec<Model> = sets
        .iter()
        .map(|s| Model::build(&scenario(s)).unwrap())
        .collect();
    let keys: Vec<_> = models.iter().map(BatchKey::of).collect();
    assert_eq!(
        batch_groups(&keys, MAX_LANES),
        vec![(0..models.len()).collect::<Vec<_>>()],
        "the test's runs share one batch"
    );
    let batch = batched(&models);
    for (i, (model, lane)) in models.iter().zip(&batch).enumerate() {
        let one = alone(model);
        assert_eq!(lane.status, one.status, "run {i}: status");
        assert_eq!(lane.done, one.done, "run {i}: steps");
        assert_eq!(lane.window_moves, one.window_moves, "run {i}: window");
        assert_eq!(
            lane.steps.digests.len(),
            one.steps.digests.len(),
            "run {i}: steps shown"
        );
        if let Some(k) =
            (0..one.steps.digests.len()).find(|&k| lane.steps.digests[k] != one.steps.digests[k])
        {
            panic!(
                "run {i} ({:?}): step {k} differs from the run alone",
                sets[i]
            );
        }
        assert_eq!(lane.summary, one.summary, "run {i}: summary");
    }
    batch
}

/// The windowed discrete line (0.1 m elements) all lanes share, the car
/// 12 m from 60 m.
const LINE: &[&str] = &[
    "track.length_m=200.0",
    "track.support.kind=\"discrete\"",
    "solver.window=65.0",
    "vehicle.start_m=60.0",
    "vehicle.end_m=72.0",
];

fn line(extra: &[&'static str]) -> Vec<&'static str> {
    LINE.iter().copied().chain(extra.iter().copied()).collect()
}

#[test]
fn eight_lanes_of_a_moving_window_are_their_runs_alone() {
    let uniform = line(&[]);
    // sleepers at 0.3 + 0.6 k m: voids that close under different wheels
    let voids_a = line(&[
        "track.support.sleepers=[{from_m=63.9, to_m=63.9, void_mm=1.0}, {from_m=66.9, to_m=66.9, void_mm=0.5}]",
    ]);
    let voids_b = line(&[
        "track.support.sleepers=[{from_m=68.1, to_m=68.1, void_mm=0.4}]",
        "irregularity=[{kind=\"v_dip\", x_m=66.0, depth_mm=2.0}]",
    ]);
    // a short deep dip at speed: the wheels leave the rail
    let separating = line(&[
        "vehicle.speed_kmh=250.0",
        "irregularity=[{kind=\"v_dip\", x_m=64.0, depth_mm=6.0, length_m=0.3}]",
    ]);
    // a penetration limit the dip exceeds: the run diverges there
    let diverging = line(&[
        "solver.max_penetration_mm=0.3",
        "irregularity=[{kind=\"v_dip\", x_m=64.0, depth_mm=6.0, length_m=0.3}]",
    ]);
    let alpha = line(&[
        "solver.integrator=\"generalized_alpha\"",
        "solver.spectral_radius=0.8",
        "irregularity=[{kind=\"v_dip\", x_m=66.0, depth_mm=1.0}]",
    ]);
    let shorter = line(&["vehicle.end_m=65.0"]);
    // a longer window: a lane padded to the batch's largest
    let longer_window = line(&["solver.window=75.0"]);
    let sets: Vec<&[&str]> = vec![
        &uniform,
        &voids_a,
        &voids_b,
        &separating,
        &diverging,
        &alpha,
        &shorter,
        &longer_window,
    ];
    let records = lanes_are_runs_alone(&sets);
    // the lanes did what the test needs them to do
    assert!(
        records[1].steps.void_closings > 0,
        "lane 1 closes its voids"
    );
    assert!(records[2].steps.void_closings > 0, "lane 2 closes its void");
    assert!(records[3].steps.separations > 0, "lane 3 separates");
    assert_eq!(records[0].steps.separations, 0);
    assert!(
        matches!(records[4].status, RunStatus::Diverged { t_s, .. } if t_s > 0.0),
        "lane 4 diverges mid-run: {:?}",
        records[4].status
    );
    for r in [0, 1, 2, 3, 5, 6] {
        assert_eq!(records[r].status, RunStatus::Complete, "lane {r}");
    }
    assert!(records[6].done < records[0].done, "lane 6 is shorter");
    assert!(records[0].window_moves.0 > 0, "the window moves");
}

#[test]
fn three_lanes_of_a_whole_track_are_their_runs_alone() {
    let base: &[&str] = &["vehicle.end_m=28.5"];
    let dip: &[&str] = &[
        "vehicle.end_m=28.5",
        "irregularity=[{kind=\"v_dip\", x_m=27.0, depth_mm=2.0}]",
    ];
    let softer: &[&str] = &[
        "vehicle.end_m=28.5",
        "track.support.modulus_mpa=40.0",
        "vehicle.speed_kmh=120.0",
    ];
    lanes_are_runs_alone(&[base, dip, softer]);
}

#[test]
fn runs_of_tracks_of_different_lengths_are_each_their_run_alone() {
    // whole tracks of 39 and 45 m share a batch (the shorter padded), one of
    // 100 m runs alone; every run is its run alone
    let sets: Vec<Vec<&str>> = vec![
        vec!["vehicle.end_m=27.5"],
        vec!["vehicle.end_m=27.5", "track.length_m=45.0"],
        vec!["vehicle.end_m=27.5", "track.length_m=100.0"],
        vec!["vehicle.end_m=27.5", "vehicle.speed_kmh=100.0"],
    ];
    let models: Vec<Model> = sets
        .iter()
        .map(|s| Model::build(&scenario(s)).unwrap())
        .collect();
    let keys: Vec<_> = models.iter().map(BatchKey::of).collect();
    assert_eq!(batch_groups(&keys, MAX_LANES), vec![vec![0, 1, 3], vec![2]]);
    let batch = batched(&models);
    for (i, (model, lane)) in models.iter().zip(&batch).enumerate() {
        let one = alone(model);
        assert_eq!(lane.steps.digests, one.steps.digests, "run {i}");
        assert_eq!(lane.summary, one.summary, "run {i}");
    }
}

#[test]
fn lanes_on_one_track_are_their_runs_alone_when_their_leader_diverges() {
    // every lane on the default track, whose factor is the same bits in
    // each: lanes 1 to 3 take lane 0's load vectors where their wheels
    // stand where its wheels stand (lane 3 at its speed never does) until
    // lane 0 diverges, then lane 2 takes lane 1's
    let deep: &str = "irregularity=[{kind=\"v_dip\", x_m=27.0, depth_mm=6.0, length_m=0.3}]";
    let end: &str = "vehicle.end_m=29.0";
    let diverging: &[&str] = &[end, "solver.max_penetration_mm=0.15", deep];
    let dip: &[&str] = &[
        end,
        "irregularity=[{kind=\"v_dip\", x_m=27.0, depth_mm=2.0}]",
    ];
    let lighter: &[&str] = &[end, "vehicle.car.target_axle_load_t=10.0", deep];
    let faster: &[&str] = &[end, "vehicle.speed_kmh=200.0"];
    let records = lanes_are_runs_alone(&[diverging, dip, lighter, faster]);
    assert!(
        matches!(records[0].status, RunStatus::Diverged { t_s, .. } if t_s > 0.0),
        "lane 0 diverges mid-run: {:?}",
        records[0].status
    );
    assert!(records[2].steps.separations > 0, "lane 2 separates");
    for (r, record) in records.iter().enumerate().skip(1) {
        assert_eq!(record.status, RunStatus::Complete, "lane {r}");
    }
}

#[test]
fn lanes_on_one_track_with_other_vehicles_and_voids_are_their_runs_alone() {
    // one 100 m track: a car, a two-car train (more wheels: it shares
    // nothing with the car), another car whose leading wheel alone stands
    // where the first car's does (one wheel of four taken), and the car
    // over a dip
    let track: &[&str] = &[
        "track.length_m=100.0",
        "vehicle.start_m=55.0",
        "vehicle.end_m=58.0",
    ];
    let with =
        |extra: &[&'static str]| -> Vec<&str> { track.iter().chain(extra).copied().collect() };
    let car = with(&[]);
    let train = with(&["vehicle.cars=2"]);
    let coach = with(&["vehicle.preset=\"ice3_coach\""]);
    let dip = with(&["irregularity=[{kind=\"v_dip\", x_m=56.5, depth_mm=2.0}]"]);
    lanes_are_runs_alone(&[&car, &train, &coach, &dip]);
    // two lanes over the same voids (the same factor, their own
    // constraints), one over a dip too: both close their voids
    let voids = "track.support.sleepers=[{from_m=63.9, to_m=63.9, void_mm=1.0}, {from_m=66.9, to_m=66.9, void_mm=0.5}]";
    let plain = line(&[voids]);
    let dipped = line(&[
        voids,
        "irregularity=[{kind=\"v_dip\", x_m=65.0, depth_mm=2.0}]",
    ]);
    let records = lanes_are_runs_alone(&[&plain, &dipped]);
    for (r, record) in records.iter().enumerate() {
        assert!(record.steps.void_closings > 0, "lane {r} closes its voids");
    }
}
