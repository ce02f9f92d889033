//! The moving computational window (`solver.window`, issue 13): the simulated
//! rail is a stretch of whole bays of the line that travels with the vehicle.
//!
//! The window holds the vehicle plus a margin of track on each side and an
//! absorbing zone at each end. When the vehicle has advanced one bay (one
//! element on continuous support, one sleeper spacing on discrete support), the
//! window drops the bay behind it and appends the next one ahead, at rest: the
//! track carries no load but the vehicle's (no self-weight, irregularities are
//! offsets of the wheels), so the unloaded line is exactly at rest, and the
//! margin keeps the vehicle's deflection bowl (decaying like `e^(-beta x)`)
//! below round-off at the window's ends. The DOFs are numbered node by node, so
//! a shift by a bay is a shift of the state vectors by the bay's DOFs, and on
//! uniform track the window's matrices, and their factor, do not change.
//!
//! The front end is clamped: it is the line at rest that the window takes in
//! next, so appending a bay adds a bay at rest to a node at rest and no energy
//! (a free front end would meet the appended rest state with a jump, and that
//! energy, fed in at every shift, grows without bound). The rear end is free:
//! dropping a bay only removes energy. Both ends absorb: over the last `absorber_m` the rail has
//! dashpots to ground whose damping grows quadratically from zero to
//! `absorber_damping_ns_per_m2` at the end, so waves leaving the window
//! (the impact of a dip, the vehicle's own field above the cut-off frequency)
//! die in the zone instead of reflecting from the ends. The zone is part of
//! the window, not of the line, and moves with it.

use super::layout::TrackLayout;
use super::rail::RailElement;
use super::rail::RailProperties;
use super::support::SupportModel;
use super::track::{self, TrackMatrices};
use crate::scenario::{Scenario, ScenarioError, Window};

/// Margin between the vehicle and each absorbing zone, in decay lengths
/// `1 / beta` of the softest support on the line; at least [`MIN_MARGIN_M`].
pub const MARGIN_DECAY_LENGTHS: f64 = 12.0;
/// Smallest margin between the vehicle and an absorbing zone.
pub const MIN_MARGIN_M: f64 = 10.0;
/// Length of each absorbing end zone.
pub const ABSORBER_M: f64 = 10.0;
/// Peak damping of the absorbing zones in multiples of the critical damping
/// per metre of rail, `2 sqrt(k m)`, of the softest support.
pub const ABSORBER_CRITICAL_MULTIPLE: f64 = 4.0;
/// `auto` uses a window only on tracks at least this many windows long...
pub const AUTO_MIN_WINDOWS: f64 = 3.0;
/// ...and at least this long: a shorter track runs whole, as before the
/// window existed, with the whole rail in its log.
pub const AUTO_MIN_TRACK_M: f64 = 500.0;

/// The resolved window of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowSpec {
    /// Elements in the window (a whole number of bays).
    pub elements: usize,
    /// Elements per bay: 1 on continuous support, the sleeper spacing over the
    /// element length on discrete support.
    pub bay_elements: usize,
    /// Length of each absorbing end zone.
    pub absorber_m: f64,
    /// Damping per metre of rail at the window's ends (N s/m per m).
    pub absorber_damping_ns_per_m2: f64,
    /// Distance the window keeps ahead of the leading wheel, absorbing zone
    /// included.
    pub ahead_m: f64,
    /// Line node where bays start (the first sleeper's node modulo a bay).
    pub phase_node: usize,
    /// Elements of the whole line.
    pub line_elements: usize,
}

impl WindowSpec {
    /// The window of `scenario` (None: the whole track). `train_length_m` is
    /// the distance from the leading to the last wheel. A window given in
    /// metres shorter than the `auto` window (the train, and on each side the
    /// margin and the absorbing zone) is refused: it cuts the vehicle's
    /// deflection bowl, and the run would go on to a wrong answer.
    pub fn from_scenario(
        scenario: &Scenario,
        support: &SupportModel,
        rail: &RailProperties,
        train_length_m: f64,
    ) -> Result<Option<Self>, ScenarioError> {
        let t = &scenario.track;
        let l = t.element_length_m;
        let line_elements = (t.length_m / l).round() as usize;
        let (bay_elements, phase_node) = match &support.sleepers {
            None => (1, 0),
            Some(line) => (line.step_elements, line.first_node % line.step_elements),
        };
        let k = support.softest_modulus_n_per_m2();
        let beta = (k / (4.0 * rail.ei_n_m2)).powf(0.25);
        let margin_m = (MARGIN_DECAY_LENGTHS / beta).max(MIN_MARGIN_M);
        let absorber_m = ABSORBER_M;
        let auto_m = 2.0 * (absorber_m + margin_m) + train_length_m;
        let wanted_m = match scenario.solver.window {
            Window::Off => return Ok(None),
            Window::Auto if t.length_m < (AUTO_MIN_WINDOWS * auto_m).max(AUTO_MIN_TRACK_M) => {
                return Ok(None);
            }
            Window::Auto => auto_m,
            Window::LengthM(m) if m < auto_m => {
                return Err(ScenarioError::invalid(
                    "solver.window",
                    m,
                    format!(
                        "a window of at least {:.1} m: the train ({train_length_m:.1} m from its first \
                         to its last wheel) and on each side a margin of {MARGIN_DECAY_LENGTHS} decay \
                         lengths of the softest support ({margin_m:.1} m, at least {MIN_MARGIN_M} m) and an \
                         absorbing zone of {absorber_m} m; \"auto\" picks that window",
                        (auto_m * 10.0).ceil() / 10.0
                    ),
                ));
            }
            Window::LengthM(m) => m,
        };
        let bay_m = bay_elements as f64 * l;
        // whole bays, one more than wanted so the vehicle's place in the
        // window can move by up to a bay between shifts
        let bays = (wanted_m / bay_m).ceil() as usize + 1;
        let elements = (bays * bay_elements).min(line_elements - phase_node);
        let window_m = elements as f64 * l;
        let absorber_m = absorber_m.min(window_m / 4.0);
        // the rest of the window beyond the train, shared equally ahead and behind
        let spare_m = (window_m - train_length_m - bay_m).max(0.0);
        Ok(Some(Self {
            elements,
            bay_elements,
            absorber_m,
            absorber_damping_ns_per_m2: ABSORBER_CRITICAL_MULTIPLE
                * 2.0
                * (k * rail.mass_kg_per_m).sqrt(),
            ahead_m: spare_m / 2.0 + bay_m,
            phase_node,
            line_elements,
        }))
    }

    /// Length of the window.
    pub fn length_m(&self, element_length_m: f64) -> f64 {
        self.elements as f64 * element_length_m
    }

    /// The line node where the window starts when the leading wheel is at
    /// `front_x_m`: the last bay start that keeps `ahead_m` ahead of the
    /// wheel, within the line.
    pub fn first_node_for(&self, front_x_m: f64, element_length_m: f64) -> usize {
        let bay = self.bay_elements as f64;
        let wanted = (front_x_m + self.ahead_m) / element_length_m - self.elements as f64;
        let bays = ((wanted - self.phase_node as f64) / bay).ceil().max(0.0) as usize;
        let last = (self.line_elements - self.phase_node - self.elements) / self.bay_elements;
        self.phase_node + bays.min(last) * self.bay_elements
    }

    /// The window's layout with its first node at line node `first_node`: the
    /// rear end free, the front end clamped (it is the line at rest that the
    /// window is about to take in), sleepers at the start of every bay on
    /// discrete support (none under the clamped front node).
    pub fn layout(
        &self,
        element: super::rail::RailBeam,
        l: f64,
        first_node: usize,
        discrete: bool,
    ) -> TrackLayout {
        let sleeper_nodes: Vec<usize> = if discrete {
            (0..self.elements).step_by(self.bay_elements).collect()
        } else {
            Vec::new()
        };
        let mut layout = TrackLayout::with_ends(
            element,
            self.elements as f64 * l,
            l,
            [false, false],
            [true, true],
            &sleeper_nodes,
        );
        layout.advance(first_node);
        layout
    }

    /// DOFs per bay (the shift of the state vectors when the window advances a bay).
    pub fn bay_dofs(&self, layout: &TrackLayout) -> usize {
        let rail = 2 * self.bay_elements;
        let sleepers = usize::from(!layout.sleepers.is_empty());
        rail + sleepers
    }

    /// The window's matrices: the track's (support by chainage) plus the
    /// absorbing dashpots at both ends.
    pub fn assemble(
        &self,
        layout: &TrackLayout,
        rail: &RailProperties,
        support: &SupportModel,
    ) -> TrackMatrices {
        let mut m = track::assemble(layout, rail, support);
        let l = layout.element_length_m;
        let window_m = layout.length_m();
        for e in 0..layout.elements {
            let middle = (e as f64 + 0.5) * l;
            let into = self.absorber_m - middle.min(window_m - middle);
            if into <= 0.0 {
                continue;
            }
            let c = self.absorber_damping_ns_per_m2 * (into / self.absorber_m).powi(2);
            let ce = layout.element.foundation(c, l);
            track::add_element(&mut m.damping, &layout.element_dofs(e), &ce);
        }
        m
    }

    /// The track under `layout` as numbers into `out` (cleared first, its
    /// allocation reused): the support ([`SupportModel::signature`]) and the
    /// rail's bending factor under each element, to tell whether a shifted
    /// window needs new matrices.
    pub fn support_signature(
        layout: &TrackLayout,
        support: &SupportModel,
        rail: &RailProperties,
        out: &mut Vec<f64>,
    ) {
        support.signature(layout, out);
        let l = layout.element_length_m;
        out.extend((0..layout.elements).map(|e| {
            rail.joints
                .bending_factor_at(layout.origin_m() + (e as f64 + 0.5) * l)
        }));
    }
}
