//! The sleepers of a line: a grid at the sleeper spacing, each sleeper with
//! its own pad, mass and ballast (Table 1 by default), possibly missing or
//! hanging over a void.

/// One sleeper's support per rail seat, SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SleeperProps {
    /// Pad stiffness (N/m).
    pub pad_stiffness_n_per_m: f64,
    /// Pad damping (N s/m).
    pub pad_damping_ns_per_m: f64,
    /// Sleeper mass (kg).
    pub mass_kg: f64,
    /// Ballast stiffness (N/m).
    pub ballast_stiffness_n_per_m: f64,
    /// Ballast damping (N s/m).
    pub ballast_damping_ns_per_m: f64,
    /// Depth of the void between sleeper and ballast (m); None: the ballast
    /// is bonded to the sleeper (linear, as in the paper).
    pub void_m: Option<f64>,
    /// False where there is no sleeper under the rail: removed or broken, or
    /// a continuous stretch of a line with sleepers elsewhere. The rail seat
    /// then carries nothing; the sleeper's DOF stays (so a moving window keeps
    /// one numbering) on its ballast, apart from the rail.
    pub present: bool,
}

impl SleeperProps {
    /// The void law of a present sleeper hanging over a void, None otherwise.
    pub fn void_law(&self) -> Option<VoidLaw> {
        match (self.present, self.void_m) {
            (true, Some(gap_m)) => Some(VoidLaw {
                stiffness_n_per_m: self.ballast_stiffness_n_per_m,
                damping_ns_per_m: self.ballast_damping_ns_per_m,
                gap_m,
            }),
            _ => None,
        }
    }

    /// The pad as it acts on the rail: its stiffness and damping, 0 where
    /// there is no sleeper.
    pub fn pad(&self) -> (f64, f64) {
        if self.present {
            (self.pad_stiffness_n_per_m, self.pad_damping_ns_per_m)
        } else {
            (0.0, 0.0)
        }
    }

    /// The ballast's linear spring and damper in the track matrices: none
    /// under a void (the unilateral law carries it, see [`VoidLaw`]); a
    /// sleeper apart from the rail with no ballast keeps 1 N/m so its DOF
    /// stays determined.
    pub fn linear_ballast(&self) -> (f64, f64) {
        match self.void_law() {
            Some(_) => (0.0, 0.0),
            None if !self.present && self.ballast_stiffness_n_per_m == 0.0 => (1.0, 0.0),
            None => (
                self.ballast_stiffness_n_per_m,
                self.ballast_damping_ns_per_m,
            ),
        }
    }

    /// The support modulus a continuous foundation would need to match: the
    /// series stiffness of pad and ballast per spacing ((200*46/246)/0.6 =
    /// 62.3 MPa with Table 1); 0 without a sleeper or over a void.
    pub fn equivalent_modulus_n_per_m2(&self, spacing_m: f64) -> f64 {
        let (kp, kb) = (self.pad_stiffness_n_per_m, self.ballast_stiffness_n_per_m);
        if !self.present || self.void_m.is_some() || kp + kb <= 0.0 {
            0.0
        } else {
            kp * kb / (kp + kb) / spacing_m
        }
    }
}

/// The ballast under a sleeper hanging over a void of `gap_m`: with the
/// closure `d = w_s - gap` (the sleeper's displacement, down positive, past
/// the gap) it carries `F = max(0, k d + c dw_s/dt)` while `d > 0` and
/// nothing while the void is open: unilateral like the wheel-rail contact,
/// no tension (Lundqvist and Dahlberg 2005 model a hanging sleeper so).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoidLaw {
    /// Ballast stiffness once closed (N/m).
    pub stiffness_n_per_m: f64,
    /// Ballast damping once closed (N s/m).
    pub damping_ns_per_m: f64,
    /// Depth of the void (m).
    pub gap_m: f64,
}

/// The void law within one implicit step: with the sleeper's new velocity
/// `v = v0 + a1 w_s` (Newmark), `F = max(0, k' d + b0)` while `d > 0`, where
/// `k' = k + a1 c` and `b0 = c (v0 + a1 gap)`. Where `b0 > 0` (the sleeper
/// arrives moving down) the force jumps at `d = 0`; the step's solution is
/// then the one of the monotone inclusion, written as the complementarity
/// `min(F, max(0, F - b0) - k' d) = 0` (see [`StepVoidLaw::residual`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepVoidLaw {
    /// `k + a1 c` (N/m).
    pub stiffness_n_per_m: f64,
    /// `c (v0 + a1 gap)` (N).
    pub offset_n: f64,
}

impl VoidLaw {
    /// The force law: ballast force for closure `closure_m` and sleeper
    /// velocity `velocity_m_per_s`.
    pub fn force_n(&self, closure_m: f64, velocity_m_per_s: f64) -> f64 {
        if closure_m > 0.0 {
            (self.stiffness_n_per_m * closure_m + self.damping_ns_per_m * velocity_m_per_s).max(0.0)
        } else {
            0.0
        }
    }

    /// The law within a step whose sleeper velocity is `v0 + a1 w_s`.
    pub fn in_step(&self, a1: f64, v0_m_per_s: f64) -> StepVoidLaw {
        StepVoidLaw {
            stiffness_n_per_m: self.stiffness_n_per_m + a1 * self.damping_ns_per_m,
            offset_n: self.damping_ns_per_m * (v0_m_per_s + a1 * self.gap_m),
        }
    }

    /// The static law (no velocity): `k max(0, d)`.
    pub fn in_statics(&self) -> StepVoidLaw {
        StepVoidLaw {
            stiffness_n_per_m: self.stiffness_n_per_m,
            offset_n: 0.0,
        }
    }
}

impl StepVoidLaw {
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

/// Whether a void is closed: its ballast carries force. Closings and
/// openings are counted by it.
pub fn void_closed(force_n: f64) -> bool {
    force_n > 0.0
}

/// The sleepers of the line: a grid from `first_m` at `spacing_m` (on the
/// nodes of elements `element_length_m` long), each with its own values.
#[derive(Clone, Debug, PartialEq)]
pub struct SleeperLine {
    /// Sleeper spacing (m).
    pub spacing_m: f64,
    /// Chainage of the first sleeper (m).
    pub first_m: f64,
    /// Line node of the first sleeper.
    pub first_node: usize,
    /// Elements between two sleepers.
    pub step_elements: usize,
    /// Every sleeper of the line, in chainage order.
    pub props: Vec<SleeperProps>,
}

impl SleeperLine {
    /// The grid on a line of `line_elements` elements of `l`, every sleeper
    /// from `first_m` on with `props`. The grid itself starts a whole number
    /// of spacings before `first_m`, at the first node of the line it can
    /// (the node of `first_m` modulo a spacing), with the slots before
    /// `first_m` holding no sleeper, so a moving window, whose bays start
    /// there, finds a slot under every bay of the line.
    pub fn uniform(
        spacing_m: f64,
        first_m: f64,
        l: f64,
        line_elements: usize,
        props: SleeperProps,
    ) -> Self {
        let step_elements = ((spacing_m / l).round() as usize).max(1);
        let first_sleeper_node = (first_m / l).round() as usize;
        let first_node = first_sleeper_node % step_elements;
        let count = if first_node > line_elements {
            0
        } else {
            (line_elements - first_node) / step_elements + 1
        };
        let before = (first_sleeper_node - first_node) / step_elements;
        let props = (0..count)
            .map(|i| SleeperProps {
                present: props.present && i >= before,
                ..props
            })
            .collect();
        Self {
            spacing_m,
            first_m,
            first_node,
            step_elements,
            props,
        }
    }

    /// Line nodes carrying a sleeper.
    pub fn nodes(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.props.len()).map(|i| self.first_node + i * self.step_elements)
    }

    /// The chainage of sleeper `i` on elements of `l`.
    pub fn x_m(&self, i: usize, l: f64) -> f64 {
        (self.first_node + i * self.step_elements) as f64 * l
    }

    /// The sleeper on line node `node`, if one is.
    pub fn index_of_node(&self, node: usize) -> Option<usize> {
        let from_first = node.checked_sub(self.first_node)?;
        (from_first % self.step_elements == 0)
            .then_some(from_first / self.step_elements)
            .filter(|&i| i < self.props.len())
    }

    /// The sleeper nearest chainage `x_m` on elements of `l` and its
    /// distance, None on a line without sleepers.
    pub fn nearest(&self, x_m: f64, l: f64) -> Option<(usize, f64)> {
        let last = self.props.len().checked_sub(1)?;
        let step_m = self.step_elements as f64 * l;
        let first_x = self.first_node as f64 * l;
        let i = ((x_m - first_x) / step_m).round().clamp(0.0, last as f64) as usize;
        Some((i, (first_x + i as f64 * step_m - x_m).abs()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_void_residual_vanishes_on_the_law() {
        let law = VoidLaw {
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
    fn the_grid_numbers_sleepers_by_node() {
        let props = SleeperProps {
            pad_stiffness_n_per_m: 200e6,
            pad_damping_ns_per_m: 50e3,
            mass_kg: 150.0,
            ballast_stiffness_n_per_m: 46e6,
            ballast_damping_ns_per_m: 60e3,
            void_m: None,
            present: true,
        };
        // a first sleeper at 1.5 m: slots from node 3 on, none before 1.5 m
        let late = SleeperLine::uniform(0.6, 1.5, 0.1, 30, props);
        assert_eq!(late.nodes().collect::<Vec<_>>(), vec![3, 9, 15, 21, 27]);
        let present: Vec<bool> = late.props.iter().map(|p| p.present).collect();
        assert_eq!(present, vec![false, false, true, true, true]);
        let line = SleeperLine::uniform(0.6, 0.3, 0.1, 30, props);
        assert_eq!(line.nodes().collect::<Vec<_>>(), vec![3, 9, 15, 21, 27]);
        assert_eq!(line.index_of_node(15), Some(2));
        assert_eq!(line.index_of_node(16), None);
        assert_eq!(line.index_of_node(33), None);
        assert_eq!(line.nearest(1.6, 0.1).map(|n| n.0), Some(2));
        assert!((props.equivalent_modulus_n_per_m2(0.6) - 62.33e6).abs() < 0.01e6);
        let hanging = SleeperProps {
            void_m: Some(1e-3),
            ..props
        };
        assert_eq!(hanging.linear_ballast(), (0.0, 0.0));
        assert_eq!(hanging.void_law().map(|v| v.gap_m), Some(1e-3));
        let missing = SleeperProps {
            present: false,
            ..hanging
        };
        assert_eq!(missing.void_law(), None);
        assert_eq!(missing.pad(), (0.0, 0.0));
    }
}
