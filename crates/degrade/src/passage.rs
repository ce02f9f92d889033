//! One dynamic passage of one vehicle of the traffic over the settled
//! track: the scenario it runs (the settled sleepers' voids as a
//! `track.support.voids_csv`, the settled level as a measured
//! irregularity), and the load cycles it gives every sleeper.

use std::fs;
use std::path::Path;

use railvti_core::scenario::{Irregularity, Scenario};
use railvti_core::solver::{GRAVITY_M_PER_S2, RunStatus, SettledTrack, simulate};
use railvti_core::{CycleAmplitudeObserver, Model, SummaryObserver};

use crate::run::DegradeError;

/// What a passage gave.
#[derive(Clone, Debug)]
pub struct Passage {
    /// Per line sleeper, the cycles of one pass (kN, one per axle, the front
    /// axle first); empty for a sleeper not every wheel passed.
    pub cycles_kn: Vec<Vec<f64>>,
    /// Axles of the vehicle.
    pub axles: usize,
    /// The vehicle's gross weight (t): its wheels' static loads on this rail,
    /// twice (both rails), over g.
    pub gross_t: f64,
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

/// Runs `s` and takes its cycles.
pub(crate) fn run(s: &Scenario) -> Result<Passage, DegradeError> {
    let model = Model::build(s).map_err(DegradeError::Scenario)?;
    let mut cycles = CycleAmplitudeObserver::new(&model);
    let mut summary = SummaryObserver::new();
    let outcome = simulate(&model, &mut [&mut cycles, &mut summary], None)
        .map_err(|e| DegradeError::Run(e.to_string()))?;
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
    let cycles_kn = a
        .force_n
        .iter()
        .zip(&a.x_m)
        .map(|(f, x)| {
            if (from_m..=to_m).contains(x) {
                f.iter().map(|n| n / 1e3).collect()
            } else {
                Vec::new()
            }
        })
        .collect();
    let gross_t =
        wheels.iter().map(|w| 2.0 * w.static_load_n).sum::<f64>() / GRAVITY_M_PER_S2 / 1e3;
    Ok(Passage {
        cycles_kn,
        axles: wheels.len(),
        gross_t,
        max_contact_force_kn: summary.summary.max_contact_force_kn,
    })
}
