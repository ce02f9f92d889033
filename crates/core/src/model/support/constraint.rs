//! The support's unilateral constraints: forces that push one DOF of the
//! track up and never pull, acting only once that DOF has moved down past a
//! gap (unilateral like the wheel-rail contact). The solver knows a
//! support's constraints only as this: the DOF, the gap, the law, the slot
//! of its force in the track state, and whether it is closed; which
//! supports have them and where is the support's own business (a sleeper
//! hanging over a void, today: [`SupportModel::constraints`]).

use super::SupportModel;
use crate::linalg::banded::SymBanded;
use crate::model::layout::TrackLayout;

/// The force law of a unilateral constraint: with the closure
/// `d = w - gap` (the DOF's displacement, down positive, past the gap) it
/// carries `F = max(0, k d + c dw/dt)` while `d > 0` and nothing while open:
/// no tension (Lundqvist and Dahlberg 2005 model a hanging sleeper so).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnilateralLaw {
    /// Stiffness once closed (N/m).
    pub stiffness_n_per_m: f64,
    /// Damping once closed (N s/m).
    pub damping_ns_per_m: f64,
    /// The gap before it closes (m).
    pub gap_m: f64,
}

/// The law within one implicit step: with the DOF's new velocity
/// `v = v0 + a1 w` (Newmark), `F = max(0, k' d + b0)` while `d > 0`, where
/// `k' = k + a1 c` and `b0 = c (v0 + a1 gap)`. Where `b0 > 0` (the DOF
/// arrives moving down) the force jumps at `d = 0`; the step's solution is
/// then the one of the monotone inclusion, written as the complementarity
/// `min(F, max(0, F - b0) - k' d) = 0` (see [`StepUnilateralLaw::residual`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepUnilateralLaw {
    /// `k + a1 c` (N/m).
    pub stiffness_n_per_m: f64,
    /// `c (v0 + a1 gap)` (N).
    pub offset_n: f64,
}

impl UnilateralLaw {
    /// The force law: force for closure `closure_m` and velocity
    /// `velocity_m_per_s`.
    pub fn force_n(&self, closure_m: f64, velocity_m_per_s: f64) -> f64 {
        if closure_m > 0.0 {
            (self.stiffness_n_per_m * closure_m + self.damping_ns_per_m * velocity_m_per_s).max(0.0)
        } else {
            0.0
        }
    }

    /// The law within a step whose velocity is `v0 + a1 w`.
    pub fn in_step(&self, a1: f64, v0_m_per_s: f64) -> StepUnilateralLaw {
        StepUnilateralLaw {
            stiffness_n_per_m: self.stiffness_n_per_m + a1 * self.damping_ns_per_m,
            offset_n: self.damping_ns_per_m * (v0_m_per_s + a1 * self.gap_m),
        }
    }

    /// The static law (no velocity): `k max(0, d)`.
    pub fn in_statics(&self) -> StepUnilateralLaw {
        StepUnilateralLaw {
            stiffness_n_per_m: self.stiffness_n_per_m,
            offset_n: 0.0,
        }
    }
}

impl StepUnilateralLaw {
    /// The complementarity residual `phi(F, d) = min(F, max(0, F - b0) - k' d)`
    /// (N), zero exactly where `F` is the law's force for closure `d` (or,
    /// at a jump, between its two sides), with its derivatives by `F` and by
    /// `d` on the branch taken (the semismooth Newton's Jacobian).
    pub fn residual(&self, force_n: f64, closure_m: f64) -> (f64, f64, f64) {
        let (k, b0) = (self.stiffness_n_per_m, self.offset_n);
        let closed = (force_n - b0).max(0.0) - k * closure_m;
        if force_n <= closed {
            (force_n, 1.0, 0.0)
        } else {
            let slope = if force_n > b0 { 1.0 } else { 0.0 };
            (closed, slope, -k)
        }
    }
}

/// Whether a constraint carrying `force_n` is closed. Closings and
/// openings are counted by it.
pub fn is_closed(force_n: f64) -> bool {
    force_n > 0.0
}

/// One unilateral constraint of the simulated rail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnilateralConstraint {
    /// The slot of its force in `TrackState::constraint_force_n`, as the
    /// support numbers them.
    pub slot: usize,
    /// The track DOF it acts on: its force pushes that DOF up (its load
    /// vector is `-e_dof`).
    pub dof: usize,
    /// Its force law.
    pub law: UnilateralLaw,
}

impl UnilateralConstraint {
    /// The closure `u[dof] - gap` of the displacements `u` (m; closed > 0).
    pub fn closure_m(&self, u: &[f64]) -> f64 {
        u[self.dof] - self.law.gap_m
    }

    /// Adds the closed constraint as a linear spring, `k (w - gap)`: `k` on
    /// its diagonal of `stiffness`, `k gap` to `load`.
    pub fn add_closed_spring(&self, stiffness: &mut SymBanded, load: &mut [f64]) {
        let k = self.law.stiffness_n_per_m;
        stiffness.add(self.dof, self.dof, k);
        load[self.dof] += k * self.law.gap_m;
    }
}

/// The unilateral constraints of the simulated rail now, with the times
/// they closed and opened over the run so far.
#[derive(Clone, Debug, Default)]
pub struct Constraints {
    items: Vec<UnilateralConstraint>,
    closings: usize,
    openings: usize,
}

impl Constraints {
    /// Lists the constraints of `support` under `layout` anew (the counts
    /// of closings and openings go on; the allocation is reused).
    pub fn find(&mut self, support: &SupportModel, layout: &TrackLayout) {
        self.items.clear();
        self.items.extend(support.constraints(layout));
    }

    /// The constraints.
    pub fn as_slice(&self) -> &[UnilateralConstraint] {
        &self.items
    }

    /// Their number.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Counts a constraint's force going from `was_n` to `now_n` as a
    /// closing or an opening, if it is one.
    pub fn record(&mut self, was_n: f64, now_n: f64) {
        match (is_closed(was_n), is_closed(now_n)) {
            (false, true) => self.closings += 1,
            (true, false) => self.openings += 1,
            _ => {}
        }
    }

    /// The closings and the openings so far.
    pub fn events(&self) -> (usize, usize) {
        (self.closings, self.openings)
    }
}

impl SupportModel {
    /// The unilateral constraints of this support under `layout`: one per
    /// sleeper hanging over a void, on the sleeper's DOF, in the slot of
    /// its index in `layout.sleepers`.
    pub fn constraints<'a>(
        &'a self,
        layout: &'a TrackLayout,
    ) -> impl Iterator<Item = UnilateralConstraint> + 'a {
        (0..layout.sleepers.len()).filter_map(move |i| {
            Some(UnilateralConstraint {
                slot: i,
                dof: layout.sleepers[i].dof,
                law: self.sleeper(layout, i)?.void_law()?,
            })
        })
    }

    /// The slots of the constraints' forces under `layout` (every sleeper's).
    pub fn constraint_slots(&self, layout: &TrackLayout) -> usize {
        layout.sleepers.len()
    }

    /// How many slots a moving window's bay holds (one sleeper per bay on a
    /// line with sleepers, none on continuous support): the forces shift by
    /// that many slots per bay.
    pub fn constraint_slots_per_bay(&self, layout: &TrackLayout) -> usize {
        usize::from(!layout.sleepers.is_empty())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_residual_vanishes_on_the_law() {
        let law = UnilateralLaw {
            stiffness_n_per_m: 46e6,
            damping_ns_per_m: 60e3,
            gap_m: 1e-3,
        };
        // static: k max(0, d)
        let st = law.in_statics();
        for d in [-1e-3, 0.0, 1e-5, 3e-4] {
            let f = 46e6 * f64::max(d, 0.0);
            assert!(st.residual(f, d).0.abs() <= 1e-9 * f.max(1.0), "d = {d}");
            assert!(st.residual(f + 1.0, d).0.abs() > 0.5);
        }
        // in a step: F = max(0, k d + c v) with v = v0 + a1 (d + gap)
        let (a1, v0) = (2e4, -25.0);
        let step = law.in_step(a1, v0);
        for d in [-2e-4, 1e-6, 5e-5, 2e-4] {
            let v = v0 + a1 * (d + law.gap_m);
            let f = law.force_n(d, v);
            let (phi, _, _) = step.residual(f, d);
            assert!(
                phi.abs() <= 1e-6 * f.max(1.0),
                "d = {d}: F = {f}, phi = {phi}"
            );
        }
        // arriving downward (b0 > 0): at d = 0 any F in [0, b0] solves it
        let arriving = law.in_step(a1, 0.1 - a1 * law.gap_m);
        assert!(arriving.offset_n > 0.0);
        assert_eq!(arriving.residual(0.5 * arriving.offset_n, 0.0).0, 0.0);
        assert!(arriving.residual(0.5 * arriving.offset_n, 1e-6).0 < 0.0);
    }

    #[test]
    fn closings_and_openings_are_counted_by_the_force() {
        let mut c = Constraints::default();
        for (was, now) in [(0.0, 5.0), (5.0, 3.0), (3.0, 0.0), (0.0, 0.0), (0.0, 1e-9)] {
            c.record(was, now);
        }
        assert_eq!(c.events(), (2, 1));
        assert!(c.is_empty());
    }

    #[test]
    fn a_closed_spring_is_k_on_the_diagonal_and_k_gap_as_a_load() {
        let con = UnilateralConstraint {
            slot: 0,
            dof: 1,
            law: UnilateralLaw {
                stiffness_n_per_m: 4e7,
                damping_ns_per_m: 1e4,
                gap_m: 2e-3,
            },
        };
        let mut k = SymBanded::zeros(3, 1);
        let mut load = vec![0.0; 3];
        con.add_closed_spring(&mut k, &mut load);
        assert_eq!((k.get(1, 1), k.get(0, 0)), (4e7, 0.0));
        assert_eq!(load, vec![0.0, 8e4, 0.0]);
        assert_eq!(con.closure_m(&[0.0, 3e-3, 0.0]), 3e-3 - 2e-3);
    }
}
