//! The last stage of a step, its events: the wheels' separations (a wheel
//! going from contact to none) counted so far, and the wheel flats'
//! strikes during the step (see [`crate::model::excitation::strike`]).

use crate::model::Model;
use crate::model::excitation::{Strike, Strikes};
use crate::state::WheelState;

/// The events of a run so far.
pub(super) struct StepEvents {
    /// Whether each wheel touched the rail after the last step.
    in_contact: Vec<bool>,
    /// Loss-of-contact events so far.
    pub(super) separations: usize,
    strikes: Strikes,
}

impl StepEvents {
    /// No events yet, the wheels as the static start left them.
    pub(super) fn new(model: &Model, wheels: &[WheelState]) -> Self {
        Self {
            in_contact: wheels.iter().map(|w| w.in_contact).collect(),
            separations: 0,
            strikes: Strikes::new(model, wheels),
        }
    }

    /// Collects the events of the step that ended at `t_s` with `wheels`.
    pub(super) fn collect(&mut self, model: &Model, wheels: &[WheelState], t_s: f64) {
        for (was, w) in self.in_contact.iter_mut().zip(wheels) {
            if *was && !w.in_contact {
                self.separations += 1;
            }
            *was = w.in_contact;
        }
        self.strikes.step(model, wheels, t_s);
    }

    /// The strikes of the last step.
    pub(super) fn strikes(&self) -> &[Strike] {
        self.strikes.as_slice()
    }
}
