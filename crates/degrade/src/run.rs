//! The loop: passages, the adaptive step, the laws, the settled track.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use railvti_core::model::WholeTrack;
use railvti_core::scenario::{Scenario, ScenarioError, Traffic, traffic_scenario};
use railvti_core::settlement::{SleeperHistory, TrafficCycles, advance, step_axle_passes};
use railvti_core::solver::{PreloadedTrack, Settlement};
use serde::{Deserialize, Serialize};

use railvti_log::ScenarioSource;
use railvti_log::degradation::{LoopState, write_degradation_log};

use crate::passage::{self, Passage, StepTrack};
use crate::resume;

/// Why the loop stopped short.
#[derive(Debug, thiserror::Error)]
pub enum DegradeError {
    /// The scenario, its `[degradation]` or a traffic vehicle is invalid.
    #[error("invalid scenario: {0}")]
    Scenario(ScenarioError),
    /// What the loop needs is not there.
    #[error("{0}")]
    Unsupported(String),
    /// A passage failed.
    #[error("a dynamic passage failed: {0}")]
    Run(String),
    /// The settled track has no equilibrium.
    #[error("the settled track: {0}")]
    Settle(String),
    /// The output folder holds a loop this one cannot resume.
    #[error("{0}")]
    Resume(String),
    /// A file of the output folder could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
}

impl DegradeError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Whether the input was at fault (exit code 2) rather than the run.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Self::Scenario(_) | Self::Unsupported(_) | Self::Resume(_)
        )
    }
}

/// One step of the loop, as `degradation.jsonl` holds it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct LoopStep {
    /// Step number (0: the initial track).
    pub step: usize,
    /// Axle passes before this step.
    pub axle_passes_before: f64,
    /// Axle passes this step added (0 for the last record: the final track).
    pub axle_passes: f64,
    /// Million gross tonnes before this step.
    pub mgt_before: f64,
    /// Chainage of each line sleeper (m); on continuous support, of each
    /// line element's middle: what settles is then the ground under each
    /// element, and every per-sleeper list below is per element.
    pub sleeper_x_m: Vec<f64>,
    /// Each sleeper's settlement before this step (mm).
    pub settlement_mm: Vec<f64>,
    /// Each sleeper's void on the track this step's passages ran on (mm;
    /// null: its ballast is in contact).
    pub void_mm: Vec<Option<f64>>,
    /// Each sleeper's largest cycle in this step's passages (kN; a sleeper
    /// outside the stretch every wheel passed has the nearest one's inside).
    pub largest_cycle_kn: Vec<f64>,
    /// Each vehicle's peak contact force in this step's passage (kN).
    pub max_contact_force_kn: Vec<f64>,
    /// Per vehicle of the traffic, per sleeper, the cycles of one pass (kN,
    /// one per axle, as `largest_cycle_kn` takes them): what
    /// the law advanced by, so that a resumed loop replays it exactly.
    pub cycles_kn: Vec<Vec<Vec<f64>>>,
}

/// How a loop is run, beside its scenario.
#[derive(Clone, Debug, Default)]
pub struct DegradeOptions {
    /// The steps whose passages are logged in full, each as
    /// `DIR/steps/NNNN/TRAFFIC.mcap` (a run log like `railvti simulate -o`).
    pub logged_steps: LoggedSteps,
    /// Where the scenario came from, for the logs' metadata.
    pub source: ScenarioSource,
}

/// Which steps' passages are logged.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoggedSteps {
    /// These step numbers.
    pub steps: Vec<usize>,
    /// And the last step (the final track).
    pub last: bool,
}

impl LoggedSteps {
    fn contains(&self, step: usize, last: bool) -> bool {
        (last && self.last) || self.steps.contains(&step)
    }
}

/// What a loop gave.
#[derive(Clone, Debug)]
pub struct Degraded {
    /// Every step, from the first (a resumed loop's earlier steps as read
    /// back from `degradation.jsonl`).
    pub steps: Vec<LoopStep>,
    /// Steps read back from an earlier, interrupted run into `DIR` (0: a
    /// new loop).
    pub resumed_steps: usize,
    /// The passages' logs written (`DIR/steps/NNNN/TRAFFIC.mcap`).
    pub logs: Vec<PathBuf>,
    /// The loop's log, `DIR/degradation.mcap`.
    pub log: PathBuf,
}

/// Runs the loop of `base`'s `[degradation]`, writing into `out_dir`; calls
/// `on_step` after each step it runs. If `out_dir` holds an earlier,
/// interrupted loop of the same scenario (its `scenario.toml` and
/// `degradation.jsonl`), the loop resumes after its last complete step,
/// replaying the laws with the cycles recorded, so the result is the
/// uninterrupted loop's to the bit.
pub fn degrade(
    base: &Scenario,
    out_dir: &Path,
    options: &DegradeOptions,
    on_step: &mut dyn FnMut(&LoopStep),
) -> Result<Degraded, DegradeError> {
    railvti_core::scenario::validate(base).map_err(DegradeError::Scenario)?;
    let Some(d) = &base.degradation else {
        return Err(DegradeError::Unsupported(
            "the scenario has no [degradation] table: nothing to degrade".into(),
        ));
    };
    let whole = WholeTrack::build(base).map_err(DegradeError::Scenario)?;
    let l = base.track.element_length_m;
    let on_elements = !whole.support.is_discrete();
    if !on_elements
        && (0..whole.layout.elements)
            .any(|e| whole.support.foundation_at((e as f64 + 0.5) * l).is_some())
    {
        return Err(DegradeError::Unsupported(
            "track.support: a line with both sleepers and a continuous foundation; the loop settles either the sleepers' ballast (discrete support) or the foundation's ground (continuous support), not both".into(),
        ));
    }
    let preloaded = PreloadedTrack::new(&whole).map_err(|e| DegradeError::Settle(e.to_string()))?;
    let mut settlement = Settlement::zero(&whole);
    // what settles: each sleeper's ballast, or the ground under each element
    let points_x_m: Vec<f64> = if on_elements {
        (0..whole.layout.elements)
            .map(|e| (e as f64 + 0.5) * l)
            .collect()
    } else {
        whole.layout.sleepers.iter().map(|s| s.x_m).collect()
    };
    let sleepers = points_x_m.len();
    let traffic = d.traffic_or_own();
    let scenarios: Vec<Scenario> = traffic
        .iter()
        .enumerate()
        .map(|(i, t)| traffic_scenario(base, i, t))
        .collect::<Result<_, _>>()
        .map_err(DegradeError::Scenario)?;
    let loads: Vec<passage::VehicleLoad> = scenarios
        .iter()
        .map(passage::vehicle_load)
        .collect::<Result<_, _>>()?;
    let mgt_per_axle_pass = traffic
        .iter()
        .zip(&loads)
        .map(|(t, l)| t.share * l.gross_t / l.axles as f64)
        .sum::<f64>()
        / 1e6;
    let total = d
        .axle_passes
        .or(d.mgt.map(|m| (m / mgt_per_axle_pass).round()))
        .unwrap_or(0.0);
    for (i, z) in d.zones.iter().enumerate() {
        if !points_x_m.iter().any(|x| (z.from_m..=z.to_m).contains(x)) {
            return Err(DegradeError::Scenario(ScenarioError::invalid(
                format!("degradation.zones.{i}"),
                format!("from {} m to {} m", z.from_m, z.to_m),
                if on_elements {
                    "a zone holding an element's middle"
                } else {
                    "a zone holding a sleeper's chainage"
                },
            )));
        }
    }
    let mut histories: Vec<SleeperHistory> = points_x_m
        .iter()
        .map(|&x| SleeperHistory::new(d.law_at(x)))
        .collect::<Result<_, _>>()
        .map_err(|b| {
            DegradeError::Scenario(ScenarioError::invalid(
                format!("degradation.settlement.{}", b.parameter),
                b.value,
                b.expected,
            ))
        })?;
    fs::create_dir_all(out_dir).map_err(|e| DegradeError::io(out_dir, e))?;
    // absolute, so that the steps' scenarios run from any folder
    let out_dir = &fs::canonicalize(out_dir).map_err(|e| DegradeError::io(out_dir, e))?;
    let steps_dir = out_dir.join("steps");
    fs::create_dir_all(&steps_dir).map_err(|e| DegradeError::io(&steps_dir, e))?;
    let scenario_path = out_dir.join("scenario.toml");
    let log_path = out_dir.join(crate::records::RECORDS_FILE);
    let scenario_toml = base.to_toml();
    let mut records = resume::read(&scenario_path, &scenario_toml, &log_path, sleepers)?;
    let resumed_steps = records.len();
    if records.is_empty() {
        fs::write(&scenario_path, &scenario_toml)
            .map_err(|e| DegradeError::io(&scenario_path, e))?;
    }
    // replay the recorded steps: the laws advanced exactly as they were
    let mut done = 0.0;
    for (n, r) in records.iter().enumerate() {
        let expected: Vec<u64> = settlement
            .sleeper_m
            .iter()
            .map(|s| (s * 1e3).to_bits())
            .collect();
        let recorded: Vec<u64> = r.settlement_mm.iter().map(|s| s.to_bits()).collect();
        if r.axle_passes_before.to_bits() != f64::to_bits(done)
            || recorded != expected
            || r.cycles_kn.len() != traffic.len()
        {
            return Err(DegradeError::Resume(format!(
                "{}: step {n} does not follow from the steps before it under this scenario: move the folder away or use another --out",
                log_path.display()
            )));
        }
        if r.axle_passes > 0.0 {
            let cycles = traffic_cycles(&traffic, &loads, &r.cycles_kn);
            advance_settlement(
                &mut histories,
                settled_points(&mut settlement, on_elements),
                &cycles,
                r.axle_passes,
            );
            done += r.axle_passes;
        }
    }
    let mut logs = Vec::new();
    let mcap = out_dir.join("degradation.mcap");
    if records.last().is_some_and(|r| r.axle_passes == 0.0) {
        if !mcap.exists() {
            write_log(&mcap, base, &options.source, &records)?;
        }
        return Ok(Degraded {
            steps: records,
            resumed_steps,
            logs,
            log: mcap,
        });
    }
    let mut log = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .map_err(|e| DegradeError::io(&log_path, e))?;
    for step in resumed_steps..=d.max_steps {
        let settled = preloaded
            .settle(&settlement)
            .map_err(|e| DegradeError::Settle(e.to_string()))?;
        let dir = steps_dir.join(format!("{step:04}"));
        fs::create_dir_all(&dir).map_err(|e| DegradeError::io(&dir, e))?;
        let track = StepTrack::write(&settled, &dir)?;
        let remaining = (total - done).max(0.0);
        let last = step == d.max_steps || remaining <= 0.0;
        let logged = options.logged_steps.contains(step, last);
        let step_scenarios: Vec<Scenario> = scenarios
            .iter()
            .zip(&traffic)
            .map(|(s, t)| {
                let stem = file_name(&t.name);
                track.scenario_for(s, &dir.join(format!("{stem}.toml")))
            })
            .collect::<Result<_, DegradeError>>()?;
        // a logged step runs its passages one by one into their logs; the
        // others step the traffic's vehicles together in one batch
        let passages: Vec<Passage> = if logged {
            step_scenarios
                .iter()
                .zip(&traffic)
                .map(|(scenario, t)| {
                    let log = dir.join(format!("{}.mcap", file_name(&t.name)));
                    let p = passage::run(scenario, Some(&log), &options.source)?;
                    logs.push(log);
                    Ok(p)
                })
                .collect::<Result<_, DegradeError>>()?
        } else {
            passage::run_many(&step_scenarios)
                .into_iter()
                .collect::<Result<_, DegradeError>>()?
        };
        if passages.iter().any(|p| p.cycles_kn.len() != sleepers) {
            return Err(DegradeError::Unsupported(format!(
                "the passages' sleepers differ from the line's {sleepers}"
            )));
        }
        let cycles_kn: Vec<Vec<Vec<f64>>> = passages.iter().map(|p| p.cycles_kn.clone()).collect();
        let cycles = traffic_cycles(&traffic, &loads, &cycles_kn);
        let passes = if last {
            0.0
        } else {
            step_axle_passes(&histories, &cycles, d.max_increment_mm, remaining)
        };
        let record = LoopStep {
            step,
            axle_passes_before: done,
            axle_passes: passes,
            mgt_before: done * mgt_per_axle_pass,
            sleeper_x_m: points_x_m.clone(),
            settlement_mm: settled_points(&mut settlement, on_elements)
                .iter()
                .map(|s| s * 1e3)
                .collect(),
            void_mm: if on_elements {
                vec![None; sleepers]
            } else {
                settled.void_m.iter().map(|v| v.map(|v| v * 1e3)).collect()
            },
            largest_cycle_kn: (0..sleepers)
                .map(|i| {
                    cycles_kn
                        .iter()
                        .flat_map(|c| c[i].iter().copied())
                        .fold(0.0, f64::max)
                })
                .collect(),
            max_contact_force_kn: passages.iter().map(|p| p.max_contact_force_kn).collect(),
            cycles_kn: cycles_kn.clone(),
        };
        let line = serde_json::to_string(&record).expect("a step record serializes");
        writeln!(log, "{line}")
            .and_then(|()| log.flush())
            .map_err(|e| DegradeError::io(&log_path, e))?;
        on_step(&record);
        if passes > 0.0 {
            advance_settlement(
                &mut histories,
                settled_points(&mut settlement, on_elements),
                &cycles,
                passes,
            );
            done += passes;
        }
        records.push(record);
        if passes <= 0.0 {
            break;
        }
    }
    write_log(&mcap, base, &options.source, &records)?;
    Ok(Degraded {
        steps: records,
        resumed_steps,
        logs,
        log: mcap,
    })
}

/// Writes the loop's log `path` from its records.
fn write_log(
    path: &Path,
    base: &Scenario,
    source: &ScenarioSource,
    records: &[LoopStep],
) -> Result<(), DegradeError> {
    let states: Vec<LoopState<'_>> = records
        .iter()
        .map(|r| LoopState {
            step: r.step,
            axle_passes_before: r.axle_passes_before,
            axle_passes: r.axle_passes,
            mgt_before: r.mgt_before,
            sleeper_x_m: &r.sleeper_x_m,
            settlement_mm: &r.settlement_mm,
            void_mm: &r.void_mm,
            largest_cycle_kn: &r.largest_cycle_kn,
            max_contact_force_kn: &r.max_contact_force_kn,
        })
        .collect();
    write_degradation_log(path, base, &source.source, &states)
        .map(|_| ())
        .map_err(|e| DegradeError::Run(e.to_string()))
}

/// The traffic's cycles of one step, as the laws take them.
fn traffic_cycles<'a>(
    traffic: &[Traffic],
    loads: &[passage::VehicleLoad],
    cycles_kn: &'a [Vec<Vec<f64>>],
) -> Vec<TrafficCycles<'a>> {
    traffic
        .iter()
        .zip(loads)
        .zip(cycles_kn)
        .map(|((t, l), c)| TrafficCycles {
            share: t.share,
            axles: l.axles,
            cycles_kn: c,
        })
        .collect()
}

/// The settlement of what settles: the sleepers', or the elements'.
fn settled_points(settlement: &mut Settlement, on_elements: bool) -> &mut Vec<f64> {
    if on_elements {
        &mut settlement.element_m
    } else {
        &mut settlement.sleeper_m
    }
}

/// Advances every point's law by `passes` axle passes of `cycles`.
fn advance_settlement(
    histories: &mut [SleeperHistory],
    settlement_m: &mut [f64],
    cycles: &[TrafficCycles<'_>],
    passes: f64,
) {
    let increments_mm = advance(histories, cycles, passes);
    for (s, inc) in settlement_m.iter_mut().zip(increments_mm) {
        *s += inc / 1e3;
    }
}

/// A traffic name as a file name: letters, digits and `._-`, others `_`.
fn file_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use railvti_core::scenario::{Boundary, Degradation, Irregularity, SupportKind};
    use railvti_core::{Model, SummaryObserver};

    /// Table 1 discrete track, 80 m, the car (21.5 m from its first to its
    /// last wheel) from 24 to 75 m: the sleepers from 26.5 to 51 m are
    /// passed by every wheel.
    fn line(axle_passes: f64, max_steps: usize) -> Scenario {
        let mut s = Scenario::default();
        s.track.length_m = 80.0;
        s.track.boundary = Boundary::Free;
        s.track.support.kind = SupportKind::Discrete;
        s.vehicle.start_m = 24.0;
        s.vehicle.end_m = 75.0;
        s.probes.clear();
        s.degradation = Some(
            toml::from_str::<Degradation>(&format!(
                "axle_passes = {axle_passes}\nmax_increment_mm = 0.5\nmax_steps = {max_steps}"
            ))
            .unwrap(),
        );
        s
    }

    fn out(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("railvti-degrade-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn the_first_passage_is_the_initial_track_to_the_bit() {
        let s = line(1e5, 1);
        let dir = out("initial");
        let steps = degrade(&s, &dir, &DegradeOptions::default(), &mut |_| {})
            .unwrap()
            .steps;
        let model = Model::build(&s).unwrap();
        let mut summary = SummaryObserver::new();
        railvti_core::simulate(&model, &mut [&mut summary], None).unwrap();
        assert_eq!(
            steps[0].max_contact_force_kn[0].to_bits(),
            summary.summary.max_contact_force_kn.to_bits()
        );
        assert!(steps[0].settlement_mm.iter().all(|s| *s == 0.0));
        assert_eq!(steps[0].void_mm, vec![None; steps[0].void_mm.len()]);
        // the step's file reruns the passage: no settlement, no level file
        assert!(dir.join("steps/0000/traffic.0.toml").is_file());
        assert!(!dir.join("steps/0000/level.csv").exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn uniform_traffic_settles_a_uniform_track_uniformly_without_voids() {
        let s = line(2e5, 4);
        let dir = out("uniform");
        let steps = degrade(&s, &dir, &DegradeOptions::default(), &mut |_| {})
            .unwrap()
            .steps;
        let last = steps.last().unwrap();
        // every sleeper of the line: those the car passes whole, and those
        // beyond, which take the nearest one's cycles
        let settled = &last.settlement_mm;
        let mean = settled.iter().sum::<f64>() / settled.len() as f64;
        let spread = settled.iter().map(|s| (s - mean).abs()).fold(0.0, f64::max) / mean;
        eprintln!(
            "uniform track: {} steps, {} axle passes, {} sleepers, mean settlement {mean:.3} mm, spread {spread:.2e}, {} voids",
            steps.len(),
            last.axle_passes_before,
            settled.len(),
            last.void_mm.iter().filter(|v| v.is_some()).count()
        );
        assert!(mean > 0.5, "{mean}");
        assert!(spread < 0.02, "{spread}");
        assert!(last.void_mm.iter().all(Option::is_none));
        // the adaptive step: no step settled any sleeper more than the bound
        for w in steps.windows(2) {
            let most = w[1]
                .settlement_mm
                .iter()
                .zip(&w[0].settlement_mm)
                .map(|(a, b)| a - b)
                .fold(0.0, f64::max);
            assert!(most <= 0.5 + 1e-12, "{most}");
        }
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_dip_concentrates_the_settlement_around_it() {
        let mut s = line(2e5, 4);
        s.irregularity.push(Irregularity::CosineDip {
            x_m: 38.0,
            depth_mm: 1.0,
            length_m: 1.0,
        });
        let dir = out("dip");
        let steps = degrade(&s, &dir, &DegradeOptions::default(), &mut |_| {})
            .unwrap()
            .steps;
        let last = steps.last().unwrap();
        let at = |from: f64, to: f64| {
            let v: Vec<f64> = (0..last.sleeper_x_m.len())
                .filter(|&i| (from..to).contains(&last.sleeper_x_m[i]))
                .map(|i| last.settlement_mm[i])
                .collect();
            v.iter().copied().fold(0.0, f64::max)
        };
        let (near, away) = (at(37.0, 40.0), at(44.0, 50.0));
        eprintln!("dip: settlement {near:.3} mm near it, {away:.3} mm away");
        assert!(near > 1.1 * away, "{near} against {away}");
        fs::remove_dir_all(&dir).unwrap();
    }
}
