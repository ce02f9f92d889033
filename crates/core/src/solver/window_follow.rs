//! The stage between steps on a moving window: when the leading wheel has
//! advanced a bay, the window drops the bays behind, appends bays ahead at
//! rest and shifts the state with it; its matrices are assembled again only
//! if the support under it changed (see [`crate::model::window`]).

use crate::model::Model;
use crate::model::layout::TrackLayout;
use crate::model::track::TrackMatrices;
use crate::model::window::WindowSpec;
use crate::state::TrackState;

/// The moving window as the integrator keeps it.
pub(super) struct MovingWindow {
    spec: WindowSpec,
    /// DOFs per bay: how far the state vectors shift per bay.
    bay_dofs: usize,
    /// The track under the window, to tell when it changes.
    signature: Vec<f64>,
    /// The same after a shift (kept so a shift allocates nothing).
    shifted: Vec<f64>,
    /// Times the window was refactored because the track under it changed.
    pub(super) refactors: usize,
    /// Bays the window has advanced.
    pub(super) bays: usize,
}

/// What a move of the window did.
pub(super) struct Moved {
    /// Bays moved.
    pub(super) bays: usize,
    /// The window's new matrices, if the track under it changed.
    pub(super) matrices: Option<TrackMatrices>,
}

impl MovingWindow {
    /// The window `spec` of `model`, where the model's layout starts.
    pub(super) fn new(spec: &WindowSpec, model: &Model) -> Self {
        let mut signature = Vec::new();
        WindowSpec::support_signature(&model.layout, &model.support, &model.rail, &mut signature);
        Self {
            spec: spec.clone(),
            bay_dofs: spec.bay_dofs(&model.layout),
            shifted: Vec::with_capacity(signature.len()),
            signature,
            refactors: 0,
            bays: 0,
        }
    }

    /// Moves `layout` (the window now) with the leading wheel at
    /// `front_x_m`, shifting `track` with it; None if it stays.
    pub(super) fn follow(
        &mut self,
        model: &Model,
        layout: &mut TrackLayout,
        front_x_m: f64,
        track: &mut TrackState,
    ) -> Option<Moved> {
        let l = layout.element_length_m;
        let first = self.spec.first_node_for(front_x_m, l);
        if first <= layout.first_node {
            return None;
        }
        let bays = (first - layout.first_node) / self.spec.bay_elements;
        let shift = bays * self.bay_dofs;
        let slot_shift = bays * model.support.constraint_slots_per_bay(layout);
        for (x, shift) in [
            (&mut track.u, shift),
            (&mut track.v, shift),
            (&mut track.a, shift),
            (&mut track.constraint_force_n, slot_shift),
        ] {
            let n = x.len();
            if shift < n {
                x.copy_within(shift.., 0);
                x[n - shift..].fill(0.0);
            } else {
                x.fill(0.0);
            }
        }
        layout.advance(bays * self.spec.bay_elements);
        self.bays += bays;
        WindowSpec::support_signature(layout, &model.support, &model.rail, &mut self.shifted);
        let matrices = (self.shifted != self.signature).then(|| {
            std::mem::swap(&mut self.signature, &mut self.shifted);
            self.refactors += 1;
            self.spec.assemble(layout, &model.rail, &model.support)
        });
        Some(Moved { bays, matrices })
    }
}
