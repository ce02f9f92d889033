//! Many runs of one mesh stepped together: a batch's lanes share the DOF
//! layout of the simulated rail (the same number of track DOFs and the same
//! half-bandwidth, [`BatchKey`]) but not their values (support, defects,
//! vehicle, speed, length of run, integration scheme).
//!
//! A step runs the O(n) parts of every lane at once on state interleaved
//! by lane ([`crate::linalg::lanes`]): the product with `M` and `C`, the
//! forward solve of the predictor and the backward solve of the corrector,
//! each lane with its own factor. Each lane's O(1) parts stay its own
//! (its [`Integrator`](super::integrator::Integrator)'s): the moving window, the wheels' local load
//! vectors, the condensed Newton on its contact and constraint forces, the
//! vehicle, the Newmark update and its events, so a lane that separates,
//! closes a void or diverges changes nothing in another. Lanes whose factors
//! are the same to the bit (runs on one track that differ in their defects,
//! vehicle or loads) share their wheels' load vectors where the wheels stand
//! at the same places: each such vector is solved once, by the first of
//! them (a copy of the same operations on the same bits). Every lane's
//! numbers come from the floating-point operations of the same run alone,
//! in the same order: its log and summary are that run's to the bit (wall
//! times aside).

use std::sync::atomic::{AtomicBool, Ordering};

use super::integrator::{StepFailure, StepReport};
use super::run::{RunError, RunState};
use crate::linalg::lanes::{LaneBandPair, LaneCholesky, MAX_LANE_BAND};
use crate::model::Model;
use crate::observer::Observer;
use crate::outcome::{RunOutcome, RunStatus};

/// The most lanes stepped together; a longer batch is stepped in groups.
pub const MAX_LANES: usize = 8;

/// The batch size a study takes by itself (`railvti sweep --batch auto`, a
/// calibration's Jacobian): four runs fill the four f64 lanes of AVX2
/// (docs/performance.md, "Batches", has the figures of 4 against 8).
pub const AUTO_LANES: usize = 4;

/// The most a batch's largest simulated rail may exceed its smallest, in
/// track DOFs: a shorter lane is padded with rows that carry nothing (an
/// identity factor, zero loads), which cost what real rows cost.
pub const MAX_SIZE_RATIO: f64 = 1.25;

/// What decides whether runs can share a batch: the half-bandwidth of the
/// simulated rail's matrices (the same in every lane) and its track DOFs
/// (the lanes' sizes within [`MAX_SIZE_RATIO`]). Runs on windows of
/// different lengths, as `solver.window = "auto"` gives draws of a random
/// support, share a batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BatchKey {
    /// Track DOFs of the simulated rail (the whole track or the window).
    pub track_dofs: usize,
    /// Half-bandwidth of the track's matrices.
    pub half_bandwidth: usize,
}

impl BatchKey {
    /// The key of `model`, or None if its bandwidth is wider than the lane
    /// kernels take (it runs alone).
    pub fn of(model: &Model) -> Option<Self> {
        let half_bandwidth = model.track.mass.half_bandwidth();
        (half_bandwidth < MAX_LANE_BAND).then_some(Self {
            track_dofs: model.layout.dofs,
            half_bandwidth,
        })
    }
}

/// Groups runs with keys `keys` (in their order) into batches of at most
/// `max_lanes`: each run joins the first open batch it fits (the same
/// half-bandwidth, sizes within [`MAX_SIZE_RATIO`]), else starts one; a
/// run without a key is a batch of its own. Each batch lists indices into
/// `keys`, in order.
pub fn batch_groups(keys: &[Option<BatchKey>], max_lanes: usize) -> Vec<Vec<usize>> {
    struct Open {
        half_bandwidth: usize,
        smallest: usize,
        largest: usize,
        runs: Vec<usize>,
    }
    let fits = |g: &Open, k: &BatchKey| {
        let (lo, hi) = (g.smallest.min(k.track_dofs), g.largest.max(k.track_dofs));
        g.half_bandwidth == k.half_bandwidth
            && g.runs.len() < max_lanes
            && hi as f64 <= MAX_SIZE_RATIO * lo as f64
    };
    let mut groups: Vec<Open> = Vec::new();
    let mut alone: Vec<(usize, Vec<usize>)> = Vec::new();
    for (i, key) in keys.iter().enumerate() {
        let Some(k) = key else {
            alone.push((i, vec![i]));
            continue;
        };
        match groups.iter_mut().find(|g| fits(g, k)) {
            Some(g) => {
                g.smallest = g.smallest.min(k.track_dofs);
                g.largest = g.largest.max(k.track_dofs);
                g.runs.push(i);
            }
            None => groups.push(Open {
                half_bandwidth: k.half_bandwidth,
                smallest: k.track_dofs,
                largest: k.track_dofs,
                runs: vec![i],
            }),
        }
    }
    let mut out: Vec<Vec<usize>> = groups.into_iter().map(|g| g.runs).collect();
    out.extend(alone.into_iter().map(|(_, g)| g));
    out.sort_by_key(|g| g[0]);
    out
}

/// One run of a batch: its model and its observers.
struct BatchRun<'a, 'o> {
    model: &'a Model,
    observers: &'a mut [&'o mut dyn Observer],
}

/// Runs `models[k]`, each showing its steps to `observers[k]` (an array or
/// a `Vec` of observers per run, as [`super::simulate`] takes them); those
/// that can share a batch ([`batch_groups`]) stepped together in groups of
/// up to [`MAX_LANES`], the others alone. Each result is what
/// [`super::simulate`] gives for that run alone. `stop` ends every run at
/// the current step.
///
/// # Panics
/// If `models` and `observers` differ in length (a bug of the caller).
pub fn simulate_batch<'o, O: AsMut<[&'o mut dyn Observer]>>(
    models: &[&Model],
    observers: &mut [O],
    stop: Option<&AtomicBool>,
) -> Vec<Result<RunOutcome, RunError>> {
    assert_eq!(models.len(), observers.len(), "one observer list per model");
    let mut runs: Vec<BatchRun<'_, 'o>> = models
        .iter()
        .zip(observers.iter_mut())
        .map(|(model, list)| BatchRun {
            model,
            observers: list.as_mut(),
        })
        .collect();
    let keys: Vec<Option<BatchKey>> = runs.iter().map(|r| BatchKey::of(r.model)).collect();
    let mut results: Vec<Option<Result<RunOutcome, RunError>>> =
        (0..runs.len()).map(|_| None).collect();
    for group in batch_groups(&keys, MAX_LANES) {
        // the lanes take the largest size
        let key = group.iter().filter_map(|&i| keys[i]).max();
        // the group's runs, lent to it and given back
        let mut lanes: Vec<BatchRun<'_, '_>> = group
            .iter()
            .map(|&i| BatchRun {
                model: runs[i].model,
                observers: std::mem::take(&mut runs[i].observers),
            })
            .collect();
        let outcomes = match (key, lanes.len()) {
            (None, _) | (_, 1) => vec![super::simulate(lanes[0].model, lanes[0].observers, stop)],
            (Some(key), 2) => step_lanes::<2>(key, &mut lanes, stop),
            (Some(key), 3..=4) => step_lanes::<4>(key, &mut lanes, stop),
            (Some(key), _) => step_lanes::<8>(key, &mut lanes, stop),
        };
        for ((&i, lane), outcome) in group.iter().zip(lanes).zip(outcomes) {
            runs[i].observers = lane.observers;
            results[i] = Some(outcome);
        }
    }
    results
        .into_iter()
        .map(|r| r.expect("every run ran"))
        .collect()
}

/// The interleaved buffers and factors of `L` lanes of `n` track DOFs.
struct Lanes<const L: usize> {
    chol: LaneCholesky<L>,
    pair: LaneBandPair<L>,
    /// The one `M` and `C` of every running lane, when they are the same
    /// bits in all (the product then reads each entry once for all lanes).
    one_pair: Option<LaneBandPair<1>>,
    p: Vec<f64>,
    q: Vec<f64>,
    /// The predictor's right-hand side, then `y*`, then (each lane's
    /// forces' loads added once its closures have read its `y*`) the
    /// corrector's right-hand side, then the new displacements.
    y: Vec<f64>,
}

impl<const L: usize> Lanes<L> {
    fn new(key: BatchKey) -> Self {
        let n = key.track_dofs;
        Self {
            chol: LaneCholesky::zeros(n, key.half_bandwidth),
            pair: LaneBandPair::zeros(n, key.half_bandwidth),
            one_pair: None,
            p: vec![0.0; n * L],
            q: vec![0.0; n * L],
            y: vec![0.0; n * L],
        }
    }

    /// Lane `lane` takes `run`'s matrices.
    fn set(&mut self, lane: usize, run: &RunState<'_>) {
        let (chol, pair) = run.integrator.track_matrices();
        self.chol.set_lane(lane, chol);
        self.pair.set_lane(lane, pair);
    }

    /// Holds the running lanes' `M` and `C` once if they are the same bits
    /// in every one of them (a lane that carries nothing takes any), else
    /// none.
    fn share_pair(&mut self, lanes: &[Lane<'_>], key: BatchKey) {
        let mut running = lanes.iter().filter_map(|l| match l {
            Lane::Running(run) => Some(run),
            Lane::Done => None,
        });
        self.one_pair = None;
        let Some(first) = running.next() else {
            return;
        };
        let first = &first.integrator;
        if running.all(|run| run.integrator.same_mass_damping(first)) {
            let mut one = LaneBandPair::zeros(key.track_dofs, key.half_bandwidth);
            one.set_lane(0, first.track_matrices().1);
            self.one_pair = Some(one);
        }
    }

    /// `y = M p + C q` in every lane.
    fn mul2(&mut self) {
        match &self.one_pair {
            Some(one) => one.mul2_in_lanes::<L>(&self.p, &self.q, &mut self.y),
            None => self.pair.mul2(&self.p, &self.q, &mut self.y),
        }
    }

    /// Lane `lane` carries nothing (its run has ended): zero loads.
    fn clear(&mut self, lane: usize) {
        for x in [&mut self.p, &mut self.q] {
            for v in x.iter_mut().skip(lane).step_by(L) {
                *v = 0.0;
            }
        }
    }
}

/// Each running lane's leader: the first running lane before it, itself
/// without a leader, whose track factor is its own to the bit (the lane
/// takes the load vectors it solved, [`super::condensed`]).
fn leaders(lanes: &[Lane<'_>]) -> Vec<Option<usize>> {
    let mut out: Vec<Option<usize>> = vec![None; lanes.len()];
    for l in 0..lanes.len() {
        let Lane::Running(run) = &lanes[l] else {
            continue;
        };
        out[l] = (0..l).find(|&m| match &lanes[m] {
            Lane::Running(other) => {
                out[m].is_none() && run.integrator.same_factor(&other.integrator)
            }
            Lane::Done => false,
        });
    }
    out
}

/// A lane's run and what it still has to do.
enum Lane<'m> {
    Running(Box<RunState<'m>>),
    Done,
}

/// Steps the (at most `L`) runs of `group` together.
fn step_lanes<const L: usize>(
    key: BatchKey,
    group: &mut [BatchRun<'_, '_>],
    stop: Option<&AtomicBool>,
) -> Vec<Result<RunOutcome, RunError>> {
    let count = group.len();
    let mut results: Vec<Option<Result<RunOutcome, RunError>>> = (0..count).map(|_| None).collect();
    let mut lanes: Vec<Lane<'_>> = Vec::with_capacity(count);
    for (l, r) in group.iter_mut().enumerate() {
        lanes.push(match RunState::start(r.model, r.observers) {
            Ok(run) => Lane::Running(Box::new(run)),
            Err(e) => {
                results[l] = Some(Err(e));
                Lane::Done
            }
        });
    }
    let mut buffers = Lanes::<L>::new(key);
    let mut refactors = vec![0; count];
    let filler = lanes.iter().find_map(|l| match l {
        Lane::Running(run) => Some(run.as_ref()),
        Lane::Done => None,
    });
    // lanes past the batch's runs (and runs that did not start) carry zero
    // loads through a valid factor
    if let Some(run) = filler {
        for lane in 0..L {
            buffers.set(lane, run);
        }
    }
    for (l, lane) in lanes.iter().enumerate() {
        if let Lane::Running(run) = lane {
            buffers.set(l, run);
            refactors[l] = run.integrator.window_moves().1;
        }
    }
    let steps = group.iter().map(|r| r.model.steps).max().unwrap_or(0);
    let mut reports = vec![StepReport::default(); count];
    let mut leader = leaders(&lanes);
    buffers.share_pair(&lanes, key);
    let mut running_before = lanes
        .iter()
        .filter(|l| matches!(l, Lane::Running(_)))
        .count();
    for step in 1..=steps {
        let stopped = stop.is_some_and(|s| s.load(Ordering::Relaxed));
        // whether a lane's factor changed (the leaders then change)
        let mut regroup = false;
        // each lane's stage before the step: end it or move its window
        for l in 0..count {
            let Lane::Running(run) = &mut lanes[l] else {
                continue;
            };
            if stopped {
                run.status = RunStatus::Interrupted;
            }
            let ended = stopped || step > group[l].model.steps;
            let moved = if ended { Ok(()) } else { run.follow(step) };
            if ended || moved.is_err() {
                let Lane::Running(run) = std::mem::replace(&mut lanes[l], Lane::Done) else {
                    unreachable!("the lane was running");
                };
                results[l] = Some(moved.and_then(|()| run.finish(group[l].observers)));
                buffers.clear(l);
                continue;
            }
            let now = run.integrator.window_moves().1;
            if now != refactors[l] {
                refactors[l] = now;
                buffers.set(l, run);
                regroup = true;
            }
        }
        if lanes.iter().all(|l| matches!(l, Lane::Done)) {
            break;
        }
        // (or a lane diverged or its observer failed in the last step)
        let running = lanes
            .iter()
            .filter(|l| matches!(l, Lane::Running(_)))
            .count();
        if regroup || running != running_before {
            leader = leaders(&lanes);
            buffers.share_pair(&lanes, key);
        }
        running_before = running;
        // (1) predict: p and q of each lane, then the lanes' product and solve
        for (l, lane) in lanes.iter().enumerate() {
            if let Lane::Running(run) = lane {
                let Lanes { p, q, .. } = &mut buffers;
                let (p, q) = (p.as_chunks_mut::<L>().0, q.as_chunks_mut::<L>().0);
                run.integrator.lane_pq(&run.track, p, q, l);
            }
        }
        buffers.mul2();
        for (l, lane) in lanes.iter_mut().enumerate() {
            if let Lane::Running(run) = lane {
                let RunState {
                    integrator,
                    track,
                    wheels,
                    ..
                } = run.as_mut();
                integrator.lane_previous_step(track, wheels, &mut buffers.y, L, l);
            }
        }
        buffers.chol.forward(&mut buffers.y);
        // (2) each lane's forces, their loads then added to its lane of `y`
        // in place (only the lane itself reads its `y*`)
        // (a lane's leader is set up before it, unless it ended in this step)
        for l in 0..count {
            let (before, after) = lanes.split_at_mut(l);
            let Lane::Running(run) = &mut after[0] else {
                continue;
            };
            let shared = match leader[l].map(|m| &before[m]) {
                Some(Lane::Running(other)) => Some(&other.integrator),
                _ => None,
            };
            let front_x_m = group[l].model.front_x_m(run.t_s(step));
            let RunState {
                integrator,
                track,
                vehicle,
                wheels,
                ..
            } = run.as_mut();
            let y_star = Some((buffers.y.as_chunks::<L>().0, l));
            match integrator.solve_forces(track, vehicle, wheels, front_x_m, y_star, shared) {
                Ok(report) => {
                    reports[l] = report;
                    integrator.lane_add_forces(&mut buffers.y, L, l);
                }
                Err(failure) => {
                    diverge_lane(
                        &mut lanes[l],
                        step,
                        &failure,
                        &mut results[l],
                        group[l].observers,
                    );
                    buffers.clear(l);
                }
            }
        }
        // (3) correct: the lanes' backward solve, then each lane's update
        buffers.chol.backward(&mut buffers.y);
        for l in 0..count {
            let Lane::Running(run) = &mut lanes[l] else {
                continue;
            };
            let RunState {
                integrator,
                track,
                vehicle,
                wheels,
                ..
            } = run.as_mut();
            let u = buffers.y.as_chunks::<L>().0;
            let shown = match integrator.lane_finish(u, l, track, vehicle, wheels) {
                Ok(()) => run.show_step(step, reports[l], group[l].observers),
                Err(failure) => {
                    diverge_lane(
                        &mut lanes[l],
                        step,
                        &failure,
                        &mut results[l],
                        group[l].observers,
                    );
                    buffers.clear(l);
                    continue;
                }
            };
            if let Err(e) = shown {
                // an observer failed: the run stops without finishing, as alone
                lanes[l] = Lane::Done;
                results[l] = Some(Err(e));
                buffers.clear(l);
            }
        }
    }
    for l in 0..count {
        if matches!(lanes[l], Lane::Running(_)) {
            end_lane(&mut lanes[l], &mut results[l], group[l].observers);
        }
    }
    results
        .into_iter()
        .map(|r| r.expect("every lane ended"))
        .collect()
}

/// Ends a running lane: its outcome, shown to its observers.
fn end_lane(
    lane: &mut Lane<'_>,
    result: &mut Option<Result<RunOutcome, RunError>>,
    observers: &mut [&mut dyn Observer],
) {
    if let Lane::Running(run) = std::mem::replace(lane, Lane::Done) {
        *result = Some(run.finish(observers));
    }
}

/// Ends a lane whose step `step` failed: its run diverged, as alone.
fn diverge_lane(
    lane: &mut Lane<'_>,
    step: usize,
    failure: &StepFailure,
    result: &mut Option<Result<RunOutcome, RunError>>,
    observers: &mut [&mut dyn Observer],
) {
    if let Lane::Running(run) = lane {
        run.diverge(step, failure);
    }
    end_lane(lane, result, observers);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;
    use crate::scenario::parse_override;

    fn model(sets: &[&str]) -> Model {
        let overrides: Vec<_> = sets.iter().map(|s| parse_override(s).unwrap()).collect();
        let scenario = Scenario::from_toml_with_overrides("", "leaders test", &overrides).unwrap();
        Model::build(&scenario).unwrap()
    }

    /// Lanes on one track lead by the first of them whatever their defects,
    /// vehicle or speed; a lane on another track leads its own; a lane
    /// whose leader ended takes the next.
    #[test]
    fn lanes_with_the_same_factor_follow_the_first_of_them() {
        let models = [
            model(&[]),
            model(&["track.support.modulus_mpa=40.0"]),
            model(&["irregularity=[{kind=\"v_dip\", x_m=27.0, depth_mm=2.0}]"]),
            model(&["vehicle.speed_kmh=120.0"]),
            model(&[
                "track.support.modulus_mpa=40.0",
                "vehicle.car.target_axle_load_t=10.0",
            ]),
        ];
        let mut lanes: Vec<Lane<'_>> = models
            .iter()
            .map(|m| Lane::Running(Box::new(RunState::start(m, &mut []).unwrap())))
            .collect();
        assert_eq!(leaders(&lanes), [None, None, Some(0), Some(0), Some(1)]);
        lanes[0] = Lane::Done;
        assert_eq!(leaders(&lanes), [None, None, None, Some(2), Some(1)]);
    }
}
