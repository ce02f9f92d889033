//! One dynamic passage of one vehicle of the traffic over the settled
//! track: the scenario it runs (the settled sleepers' voids as a
//! `track.support.voids_csv`, the settled level as a measured
//! irregularity), and the load cycles it gives every sleeper.

use std::fs;
use std::path::Path;

use railvti_core::scenario::{Irregularity, Scenario};
use railvti_core::solver::{GRAVITY_M_PER_S2, RunStatus, SettledTrack, simulate, simulate_batch};
use railvti_core::{CycleAmplitudeObserver, Model, Observer, RunOutcome, SummaryObserver};

use railvti_log::{LogOptions, LogTarget, ScenarioSource, run_logged};

use crate::run::DegradeError;

/// What a passage gave.
#[derive(Clone, Debug)]
pub struct Passage {
    /// Per line sleeper, the cycles of one pass (kN, one per axle, the front
    /// axle first); a sleeper outside the stretch every wheel passed has the
    /// cycles of the nearest one inside it.
    pub cycles_kn: Vec<Vec<f64>>,
    /// The passage's peak contact force (kN).
    pub max_contact_force_kn: f64,
}

/// The margin (m) by which every wheel must have run on before and after a
/// sleeper for its cycles to count: the bowl's reach (about 3 decay lengths
/// of Table 1 track).
const PASSED_MARGIN_M: f64 = 2.5;

/// The settled track as the scenario data every passage of a step adds:
/// the sleepers' voids and the level, each a file written once per step
/// into the step's folder, when it differs from the initial track's.
pub(crate) struct StepTrack {
    voids: Option<String>,
    level: Option<String>,
}

impl StepTrack {
    /// `settled` as scenario data, its level written to `dir/level.csv`.
    pub(crate) fn write(settled: &SettledTrack, dir: &Path) -> Result<Self, DegradeError> {
        let mut level = None;
        if settled.rail_w_m.iter().any(|w| *w != 0.0) {
            let path = dir.join("level.csv");
            let mut csv = String::from("x_m,r_mm\n");
            for (x, r) in settled.level_rows_mm() {
                csv.push_str(&format!("{x},{r}\n"));
            }
            fs::write(&path, csv).map_err(|e| DegradeError::io(&path, e))?;
            level = Some(path.to_string_lossy().into_owned());
        }
        let mut voids = None;
        if settled.voids_changed() {
            let path = dir.join("voids.csv");
            let mut csv = String::from("chainage_m,void_mm\n");
            for (x, v) in settled.void_rows_mm() {
                match v {
                    Some(v) => csv.push_str(&format!("{x},{v}\n")),
                    None => csv.push_str(&format!("{x},none\n")),
                }
            }
            fs::write(&path, csv).map_err(|e| DegradeError::io(&path, e))?;
            voids = Some(path.to_string_lossy().into_owned());
        }
        Ok(Self { voids, level })
    }

    /// The scenario `traffic` runs on this track, written to `path`.
    pub(crate) fn scenario_for(
        &self,
        traffic: &Scenario,
        path: &Path,
    ) -> Result<Scenario, DegradeError> {
        let mut s = traffic.clone();
        if let Some(voids) = &self.voids {
            s.track.support.voids_csv = Some(voids.clone());
        }
        if let Some(level) = &self.level {
            s.irregularity.push(Irregularity::Measured {
                path: level.clone(),
                offset_m: 0.0,
            });
        }
        fs::write(path, s.to_toml()).map_err(|e| DegradeError::io(path, e))?;
        Ok(s)
    }
}

/// A traffic vehicle's axles and weight.
#[derive(Clone, Copy, Debug)]
pub(crate) struct VehicleLoad {
    /// Axles of the vehicle.
    pub axles: usize,
    /// The vehicle's gross weight (t): its wheels' static loads on this
    /// rail, twice (both rails), over g.
    pub gross_t: f64,
}

/// The axles and weight of `s`'s vehicle.
pub(crate) fn vehicle_load(s: &Scenario) -> Result<VehicleLoad, DegradeError> {
    let model = Model::build(s).map_err(DegradeError::Scenario)?;
    let wheels = &model.vehicle.wheels;
    Ok(VehicleLoad {
        axles: wheels.len(),
        gross_t: wheels.iter().map(|w| 2.0 * w.static_load_n).sum::<f64>() / GRAVITY_M_PER_S2 / 1e3,
    })
}

/// Runs `s` and takes its cycles; with `log`, the passage is also logged
/// there in full (a run log, replacing an earlier one).
pub(crate) fn run(
    s: &Scenario,
    log: Option<&Path>,
    source: &ScenarioSource,
) -> Result<Passage, DegradeError> {
    let model = Model::build(s).map_err(DegradeError::Scenario)?;
    let mut cycles = CycleAmplitudeObserver::new(&model);
    let mut summary = SummaryObserver::new();
    let outcome = match log {
        None => simulate(&model, &mut [&mut cycles, &mut summary], None)
            .map_err(|e| DegradeError::Run(e.to_string()))?,
        Some(path) => {
            let source = ScenarioSource {
                text: s.to_toml(),
                source: format!(
                    "{} (a degradation step of {})",
                    path.display(),
                    source.source
                ),
                overrides: source.overrides.clone(),
            };
            let target = LogTarget {
                path,
                force: true,
                options: LogOptions::default(),
                tap: None,
            };
            run_logged(
                &model,
                &source,
                target,
                &mut [&mut cycles, &mut summary],
                None,
            )
            .map_err(|e| DegradeError::Run(e.to_string()))?
            .outcome
        }
    };
    passage(s, &model, &outcome, cycles, &summary)
}

/// Runs the unlogged passages `scenarios`, those of one mesh stepped
/// together ([`railvti_core::solver::simulate_batch`]), each what [`run`]
/// gives for it without a log.
pub(crate) fn run_many(scenarios: &[Scenario]) -> Vec<Result<Passage, DegradeError>> {
    let mut prepared: Vec<Result<(Model, CycleAmplitudeObserver, SummaryObserver), DegradeError>> =
        scenarios
            .iter()
            .map(|s| {
                let model = Model::build(s).map_err(DegradeError::Scenario)?;
                let cycles = CycleAmplitudeObserver::new(&model);
                Ok((model, cycles, SummaryObserver::new()))
            })
            .collect();
    let mut models = Vec::new();
    let mut lists: Vec<[&mut dyn Observer; 2]> = Vec::new();
    for (model, cycles, summary) in prepared.iter_mut().flatten() {
        models.push(&*model);
        lists.push([cycles, summary]);
    }
    let outcomes = simulate_batch(&models, &mut lists, None);
    drop(lists);
    let mut outcomes = outcomes.into_iter();
    prepared
        .into_iter()
        .zip(scenarios)
        .map(|(p, s)| {
            let (model, cycles, summary) = p?;
            let outcome = outcomes
                .next()
                .expect("a run for every model")
                .map_err(|e| DegradeError::Run(e.to_string()))?;
            passage(s, &model, &outcome, cycles, &summary)
        })
        .collect()
}

/// The passage of `s` on `model` from its run's `outcome`, `cycles` and
/// `summary`.
fn passage(
    s: &Scenario,
    model: &Model,
    outcome: &RunOutcome,
    cycles: CycleAmplitudeObserver,
    summary: &SummaryObserver,
) -> Result<Passage, DegradeError> {
    if outcome.status != RunStatus::Complete {
        return Err(DegradeError::Run(format!(
            "the passage ended {:?}",
            outcome.status
        )));
    }
    let wheels = &model.vehicle.wheels;
    let last_offset_m = wheels.iter().map(|w| w.offset_m).fold(0.0, f64::max);
    let (from_m, to_m) = (
        s.vehicle.start_m + PASSED_MARGIN_M,
        s.vehicle.end_m - last_offset_m - PASSED_MARGIN_M,
    );
    let a = cycles.into_amplitudes();
    let passed: Vec<usize> = (0..a.x_m.len())
        .filter(|&i| (from_m..=to_m).contains(&a.x_m[i]))
        .collect();
    if passed.is_empty() {
        return Err(DegradeError::Unsupported(format!(
            "no sleeper lies between {from_m} and {to_m} m, where every wheel of the passage has run on for {PASSED_MARGIN_M} m before and after it: lengthen the vehicle's run (vehicle.start_m, vehicle.end_m)"
        )));
    }
    // a sleeper outside the stretch every wheel passed takes the cycles of
    // the nearest one inside it: the line beyond carries the same traffic.
    // On continuous support an element's force is taken over a bay of one
    // sleeper spacing, the force a law's rail seat carries (its F0)
    let to_kn = if model.support.is_discrete() {
        1e-3
    } else {
        1e-3 * s.track.support.sleeper_spacing_m / s.track.element_length_m
    };
    let cycles_kn = (0..a.x_m.len())
        .map(|i| {
            let j = i.clamp(passed[0], passed[passed.len() - 1]);
            a.force_n[j].iter().map(|n| n * to_kn).collect()
        })
        .collect();
    Ok(Passage {
        cycles_kn,
        max_contact_force_kn: summary.summary.max_contact_force_kn,
    })
}
