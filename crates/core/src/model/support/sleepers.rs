//! The sleepers of a line: a grid at the sleeper spacing, each sleeper with
//! its own pad, mass and ballast (Table 1 by default), possibly missing or
//! hanging over a void.

use super::SupportForces;
use super::constraint::{UnilateralLaw, is_closed};
use crate::model::layout::TrackLayout;
use crate::state::TrackState;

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
    /// What this sleeper, sleeper `index` of `layout`, carries in the track
    /// state `track`: the pad between rail seat and sleeper, and the ballast
    /// in series below it (over a void, the force of its unilateral
    /// constraint as the step solved it).
    #[inline]
    pub fn forces(&self, layout: &TrackLayout, track: &TrackState, index: usize) -> SupportForces {
        let (u, v) = (&track.u, &track.v);
        let s = &layout.sleepers[index];
        let (ws, vs) = (u[s.dof], v[s.dof]);
        let (wr, vr) = (layout.node_w(u, s.node), layout.node_w(v, s.node));
        let (kp, cp) = self.pad();
        let ballast_force_n = match self.void_law() {
            Some(_) => track.constraint_force_n.get(index).copied().unwrap_or(0.0),
            None if self.present => {
                self.ballast_stiffness_n_per_m * ws + self.ballast_damping_ns_per_m * vs
            }
            None => 0.0,
        };
        SupportForces::Sleeper {
            sleeper_w_m: ws,
            pad_force_n: kp * (wr - ws) + cp * (vr - vs),
            ballast_force_n,
        }
    }

    /// The law of the ballast under a present sleeper hanging over a void
    /// (a unilateral constraint closing after the void's depth), None
    /// otherwise.
    pub fn void_law(&self) -> Option<UnilateralLaw> {
        match (self.present, self.void_m) {
            (true, Some(gap_m)) => Some(UnilateralLaw {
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
    /// under a void (the unilateral law carries it, see [`Self::void_law`]); a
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

/// Whether a void is closed: its ballast carries force (the unilateral
/// constraint's rule, [`is_closed`]).
pub fn void_closed(force_n: f64) -> bool {
    is_closed(force_n)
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
