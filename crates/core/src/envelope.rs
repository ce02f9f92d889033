//! Envelopes along the line: for every chainage bin of the whole line, the
//! extremes of the rail deflection and of the contact force over the whole
//! run, and on discrete support the largest pad and ballast force of every
//! sleeper of the line, kept by an observer at every step at full resolution.
//!
//! Bins are centred at `k * step_m` for `k = 0..=round(length_m / step_m)`
//! (the log's `output.envelope_step_m`, by default
//! [`crate::scenario::Scenario::support_step_m`]); a value at chainage `x` goes
//! to bin `round(x / step_m)`, clamped to the line. The deflection takes
//! exactly the values the summary takes (every rail node of the simulated
//! rail with a `w` DOF, and every wheel's `rail_w_m` at the wheel's `x_m`), and
//! the contact force every wheel's `force_n`, so the maximum over the bins is
//! the summary's peak: [`to_mm`]`(max(bins))` is `max_rail_deflection_mm` and
//! [`to_kn`]`(max(bins))` is `max_contact_force_kn`, to the bit (both are
//! monotonic roundings, so they commute with the maximum).
//!
//! [`to_mm`]: crate::summary::to_mm
//! [`to_kn`]: crate::summary::to_kn
//!
//! Memory is O(bins + sleepers of the line), never O(steps); a step touches
//! only the bins the simulated rail covers (on a moving window, O(window)).
//! A bin never reached holds `-inf` as its maximum and `+inf` as its minimum.

use crate::model::Model;
use crate::model::support::{SleeperProps, SupportForces, void_closed};
use crate::observer::{Observer, ObserverError, StepView};

/// Number of chainage bins of a line of `length_m` at `step_m`.
pub fn bin_count(length_m: f64, step_m: f64) -> usize {
    (length_m / step_m).round() as usize + 1
}

/// The envelopes of one run along the whole line.
#[derive(Clone, Debug, PartialEq)]
pub struct LineEnvelope {
    /// Chainage step between bin centres (m).
    pub step_m: f64,
    /// Per bin: largest rail deflection, positive downward (m).
    pub max_rail_w_m: Vec<f64>,
    /// Per bin: when the largest deflection first occurred (s).
    pub max_rail_w_t_s: Vec<f64>,
    /// Per bin: smallest rail deflection (most upward) (m).
    pub min_rail_w_m: Vec<f64>,
    /// Per bin: largest contact force of any wheel passing it (N).
    pub max_contact_force_n: Vec<f64>,
    /// Per bin: when the largest contact force first occurred (s).
    pub max_contact_force_t_s: Vec<f64>,
    /// Per bin: smallest contact force of any wheel passing it (N).
    pub min_contact_force_n: Vec<f64>,
    /// Chainage of every sleeper of the line (discrete support; else empty) (m).
    pub sleeper_x_m: Vec<f64>,
    /// Per sleeper: largest pad force, compression positive (N).
    pub max_pad_force_n: Vec<f64>,
    /// Per sleeper: largest ballast force, compression positive (N).
    pub max_ballast_force_n: Vec<f64>,
    /// Per sleeper: times its void closed (0 for a sleeper without a void).
    pub void_closings: Vec<u32>,
    /// Per sleeper: times its void opened.
    pub void_openings: Vec<u32>,
    /// Per sleeper: whether its void is closed now.
    void_closed: Vec<bool>,
}

impl LineEnvelope {
    /// Number of chainage bins.
    pub fn bins(&self) -> usize {
        self.max_rail_w_m.len()
    }

    /// Chainage of the centre of bin `k` (m).
    pub fn bin_x_m(&self, k: usize) -> f64 {
        k as f64 * self.step_m
    }

    /// Takes the deflection `w` (m) in bin `k` at time `t_s`.
    #[inline]
    fn take_deflection(&mut self, k: usize, w: f64, t_s: f64) {
        if w > self.max_rail_w_m[k] {
            self.max_rail_w_m[k] = w;
            self.max_rail_w_t_s[k] = t_s;
        }
        if w < self.min_rail_w_m[k] {
            self.min_rail_w_m[k] = w;
        }
    }
    /// The largest rail deflection of all bins (m), `-inf` before any step.
    pub fn max_rail_w_m(&self) -> f64 {
        self.max_rail_w_m
            .iter()
            .fold(f64::NEG_INFINITY, |a, &b| if b > a { b } else { a })
    }

    /// The largest contact force of all bins (N), `-inf` if no wheel passed.
    pub fn max_contact_force_n(&self) -> f64 {
        self.max_contact_force_n
            .iter()
            .fold(f64::NEG_INFINITY, |a, &b| if b > a { b } else { a })
    }
}

/// Observer that keeps the [`LineEnvelope`] of a run.
pub struct EnvelopeObserver {
    /// The envelopes so far.
    pub envelope: LineEnvelope,
    /// `1 / step_m`, for the bin of a chainage.
    per_m: f64,
    /// Line node of every sleeper of the line, ascending (discrete support).
    sleeper_nodes: Vec<usize>,
    /// The (deflection DOF, bin) of every rail node with a `w` DOF in the
    /// layout last seen, and that layout's (origin, element length, node
    /// count) as bits: the pairs change only when the window moves, so they
    /// are not looked up at every step, and a step is one pass over them.
    node_bins: ((u64, u64, usize), Vec<(usize, usize)>),
    /// The (layout sleeper, line sleeper, its support) of every sleeper of
    /// the layout last seen that is a sleeper of the line (the same key as
    /// `node_bins`).
    sleeper_slots: Vec<(usize, usize, SleeperProps)>,
}

impl EnvelopeObserver {
    /// Empty envelopes over the whole line of `model` (`track.length_m`), in
    /// bins `step_m` apart: a finite step > 0 giving a bounded bin count (the
    /// log checks `output.envelope_step_m`; [`Scenario::support_step_m`] is the
    /// natural one).
    ///
    /// [`Scenario::support_step_m`]: crate::scenario::Scenario::support_step_m
    pub fn new(model: &Model, step_m: f64) -> Self {
        debug_assert!(step_m.is_finite() && step_m > 0.0, "envelope step {step_m}");
        let s = &model.scenario;
        let step = step_m;
        let n = bin_count(s.track.length_m, step);
        let l = s.track.element_length_m;
        let line_elements = (s.track.length_m / l).round() as usize;
        let sleeper_nodes = model.support.sleeper_nodes(line_elements);
        let sleepers = sleeper_nodes.len();
        Self {
            envelope: LineEnvelope {
                step_m: step,
                max_rail_w_m: vec![f64::NEG_INFINITY; n],
                max_rail_w_t_s: vec![f64::NAN; n],
                min_rail_w_m: vec![f64::INFINITY; n],
                max_contact_force_n: vec![f64::NEG_INFINITY; n],
                max_contact_force_t_s: vec![f64::NAN; n],
                min_contact_force_n: vec![f64::INFINITY; n],
                sleeper_x_m: sleeper_nodes.iter().map(|&i| i as f64 * l).collect(),
                max_pad_force_n: vec![f64::NEG_INFINITY; sleepers],
                max_ballast_force_n: vec![f64::NEG_INFINITY; sleepers],
                void_closings: vec![0; sleepers],
                void_openings: vec![0; sleepers],
                void_closed: vec![false; sleepers],
            },
            per_m: 1.0 / step,
            sleeper_nodes,
            node_bins: ((0, 0, usize::MAX), Vec::new()),
            sleeper_slots: Vec::new(),
        }
    }

    /// The bin of chainage `x_m` (clamped to the line; None if not finite).
    #[inline]
    fn bin(&self, x_m: f64) -> Option<usize> {
        let k = (x_m * self.per_m).round();
        if !k.is_finite() {
            return None;
        }
        let last = self.envelope.bins() - 1;
        Some((k.max(0.0) as usize).min(last))
    }

    /// Takes the deflection `w` at chainage `x_m` at time `t_s`.
    #[inline]
    fn deflection(&mut self, x_m: f64, w: f64, t_s: f64) {
        if let Some(k) = self.bin(x_m) {
            self.envelope.take_deflection(k, w, t_s);
        }
    }

    /// Takes step `v` (infallible; [`Observer::observe`] calls it).
    pub fn observe_step(&mut self, v: &StepView<'_>) {
        let layout = v.layout;
        let u = &v.track.u;
        let key = (
            layout.origin_m().to_bits(),
            layout.element_length_m.to_bits(),
            layout.node_dofs.len(),
        );
        if self.node_bins.0 != key {
            let pairs = (0..key.2)
                .filter_map(|i| Some((layout.node_dofs[i][0]?, self.bin(layout.node_x_m(i))?)))
                .collect();
            self.node_bins = (key, pairs);
            let nodes = &self.sleeper_nodes;
            self.sleeper_slots = (layout.sleepers.iter().enumerate())
                .filter_map(|(index, s)| {
                    let j = nodes.binary_search(&(layout.first_node + s.node)).ok()?;
                    Some((index, j, *v.model.support.sleeper(layout, index)?))
                })
                .collect();
        }
        for &(d, k) in &self.node_bins.1 {
            self.envelope.take_deflection(k, u[d], v.t_s);
        }
        for w in v.wheels {
            self.deflection(w.x_m, w.rail_w_m, v.t_s);
            let Some(k) = self.bin(w.x_m) else { continue };
            let e = &mut self.envelope;
            if w.force_n > e.max_contact_force_n[k] {
                e.max_contact_force_n[k] = w.force_n;
                e.max_contact_force_t_s[k] = v.t_s;
            }
            if w.force_n < e.min_contact_force_n[k] {
                e.min_contact_force_n[k] = w.force_n;
            }
        }
        for &(index, j, props) in &self.sleeper_slots {
            if let SupportForces::Sleeper {
                pad_force_n,
                ballast_force_n,
                ..
            } = props.forces(layout, v.track, index)
            {
                let e = &mut self.envelope;
                if let Some(&f) = v.track.constraint_force_n.get(index) {
                    let (was, now) = (e.void_closed[j], void_closed(f));
                    // a step of a sleeper that just entered a moving window
                    // continues the line at rest: open
                    // (the static start sets the state, counting nothing)
                    if v.step > 0 {
                        e.void_closings[j] += u32::from(!was && now);
                        e.void_openings[j] += u32::from(was && !now);
                    }
                    e.void_closed[j] = now;
                }
                if pad_force_n > e.max_pad_force_n[j] {
                    e.max_pad_force_n[j] = pad_force_n;
                }
                if ballast_force_n > e.max_ballast_force_n[j] {
                    e.max_ballast_force_n[j] = ballast_force_n;
                }
            }
        }
    }
}

impl Observer for EnvelopeObserver {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        self.observe_step(v);
        Ok(())
    }
}
