//! The run's peaks, kept by an observer: what `simulate` prints and `--json`
//! writes, and what the log stores as `railvti.summary`.

use serde::{Deserialize, Serialize};

use crate::model::Model;
use crate::observer::{Observer, ObserverError, StepView};
use crate::outcome::{RunOutcome, RunStatus};

/// A deflection in m as the summary states it, in mm (`w * 1e3`): the one
/// conversion of every `max_rail_deflection_mm`.
#[inline]
pub fn to_mm(w_m: f64) -> f64 {
    w_m * 1e3
}

/// A force in N as the summary states it, in kN (`f / 1e3`): the one
/// conversion of every `max_contact_force_kn`.
#[inline]
pub fn to_kn(f_n: f64) -> f64 {
    f_n / 1e3
}

/// Peaks of one run.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    /// Scenario name.
    pub name: String,
    /// `complete`, `interrupted` or `diverged` (empty while running).
    pub status: String,
    /// Why it diverged, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diverged_reason: Option<String>,
    /// Largest downward rail deflection anywhere on the track (nodes and under wheels).
    pub max_rail_deflection_mm: f64,
    /// Where it occurred.
    pub max_rail_deflection_x_m: f64,
    /// When it occurred.
    pub max_rail_deflection_t_s: f64,
    /// Largest contact force of any wheel.
    pub max_contact_force_kn: f64,
    /// Which wheel.
    pub max_contact_force_wheel: String,
    /// When.
    pub max_contact_force_t_s: f64,
    /// Smallest contact force of any wheel.
    pub min_contact_force_kn: f64,
    /// When.
    pub min_contact_force_t_s: f64,
    /// Static load of the heaviest wheel.
    pub static_wheel_load_kn: f64,
    /// `max_contact_force / static_wheel_load`.
    pub dynamic_factor: f64,
    /// Axle load of the whole car (both rails), tonnes.
    pub axle_load_t: f64,
    /// The paper's RD: max rail deflection / axle load (mm/t).
    pub rd_mm_per_t: f64,
    /// Loss-of-contact events.
    pub separations: usize,
    /// Times a void under a hanging sleeper closed (its ballast took load).
    #[serde(default)]
    pub void_closings: usize,
    /// Times a void opened again.
    #[serde(default)]
    pub void_openings: usize,
    /// Strikes of the wheel flats (`vehicle.wheel_flats`), as `/vehicle/flat_impacts` logs them.
    #[serde(default)]
    pub flat_strikes: usize,
    /// Largest impact peak of those strikes: the struck wheel's largest
    /// contact force over the quarter revolution after a strike
    /// ([`crate::ImpactWindows`]), in kN; 0 without strikes.
    #[serde(default)]
    pub max_impact_force_kn: f64,
    /// Rail axial force, tension positive.
    pub axial_force_kn: f64,
    /// DOFs of the coupled system.
    pub dofs: usize,
    /// Time steps completed.
    pub steps: usize,
    /// Wall time of the run.
    pub wall_s: f64,
    /// Coupled DOFs x steps / loop wall time.
    pub dof_steps_per_s: f64,
    /// What railvti chose for the user in building the run ([`Model::notes`]):
    /// a chainage taken to the nearest sleeper, data the wheels reach only in
    /// part. Empty when it chose nothing.
    #[serde(default)]
    pub notes: Vec<String>,
}

/// Observer that keeps a [`Summary`].
#[derive(Default)]
pub struct SummaryObserver {
    /// The peaks so far.
    pub summary: Summary,
    started: bool,
    /// The impact windows, in a run with wheel flats.
    impacts: Option<crate::impact::ImpactWindows>,
}

impl Summary {
    /// Counts the impacts of the scenario's flats among `impacts`.
    fn take_impacts(&mut self, impacts: &[crate::impact::Impact]) {
        for i in impacts.iter().filter(|i| i.strike.flat.is_some()) {
            let peak = to_kn(i.peak_force_n);
            if self.flat_strikes == 0 || peak > self.max_impact_force_kn {
                self.max_impact_force_kn = peak;
            }
            self.flat_strikes += 1;
        }
    }
}

impl SummaryObserver {
    /// A fresh summary.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Observer for SummaryObserver {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        let s = &mut self.summary;
        if !self.started {
            self.started = true;
            s.name = v.model.scenario.name.clone();
            s.max_rail_deflection_mm = f64::NEG_INFINITY;
            s.max_contact_force_kn = f64::NEG_INFINITY;
            s.min_contact_force_kn = f64::INFINITY;
            s.static_wheel_load_kn = v.model.static_wheel_load_n() / 1e3;
            s.axle_load_t = v.model.vehicle.axle_load_t;
            s.axial_force_kn = v.model.rail.axial_force_n / 1e3;
            s.notes = v.model.notes.clone();
            if v.model.excitation.strikes_wheels() {
                self.impacts = Some(crate::impact::ImpactWindows::new(v.model));
            }
        }
        if let Some(w) = &mut self.impacts {
            s.take_impacts(w.observe(v));
        }
        let layout = v.layout;
        let (mut wmax, mut xmax) = (f64::NEG_INFINITY, 0.0);
        for (i, dofs) in layout.node_dofs.iter().enumerate() {
            if let Some(d) = dofs[0] {
                let w = v.track.u[d];
                if w > wmax {
                    wmax = w;
                    xmax = layout.node_x_m(i);
                }
            }
        }
        for w in v.wheels {
            if w.rail_w_m > wmax {
                wmax = w.rail_w_m;
                xmax = w.x_m;
            }
        }
        if to_mm(wmax) > s.max_rail_deflection_mm {
            s.max_rail_deflection_mm = to_mm(wmax);
            s.max_rail_deflection_x_m = xmax;
            s.max_rail_deflection_t_s = v.t_s;
        }
        for (i, w) in v.wheels.iter().enumerate() {
            let f = to_kn(w.force_n);
            if f > s.max_contact_force_kn {
                s.max_contact_force_kn = f;
                s.max_contact_force_t_s = v.t_s;
                s.max_contact_force_wheel = v.model.vehicle.wheels[i].name.clone();
            }
            if f < s.min_contact_force_kn {
                s.min_contact_force_kn = f;
                s.min_contact_force_t_s = v.t_s;
            }
        }
        s.separations = v.separations;
        (s.void_closings, s.void_openings) = (v.void_closings, v.void_openings);
        Ok(())
    }

    fn finish(&mut self, _model: &Model, outcome: &RunOutcome) -> Result<(), ObserverError> {
        let s = &mut self.summary;
        if let Some(w) = &mut self.impacts {
            s.take_impacts(w.finish());
        }
        s.status = outcome.status.label().into();
        if let RunStatus::Diverged { t_s, reason } = &outcome.status {
            s.diverged_reason = Some(format!("at t = {t_s:.6} s: {reason}"));
        }
        s.dynamic_factor = s.max_contact_force_kn / s.static_wheel_load_kn.max(1e-12);
        s.rd_mm_per_t = s.max_rail_deflection_mm / s.axle_load_t.max(1e-12);
        s.dofs = outcome.dofs;
        s.steps = outcome.steps;
        s.wall_s = outcome.wall_s;
        s.dof_steps_per_s = outcome.dof_steps_per_s();
        Ok(())
    }
}
