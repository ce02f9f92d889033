//! Rail joints along the line (`track.joints`): short stretches where the
//! rail's bending stiffness is a fraction of its own (a fishplated or
//! insulated joint). The element assembly asks the element for its bending
//! stiffness matrix with `EI` times [`RailJoints::bending_factor_at`] its
//! middle ([`RailElement::bending_stiffness_with_factor`]: each beam theory
//! decides what a reduced `EI` means; a Timoshenko rail keeps its shear
//! stiffness `kappa G A`); the joint's dip is a rail-top irregularity
//! ([`crate::model::excitation`]).
//!
//! [`RailElement::bending_stiffness_with_factor`]: crate::model::rail::RailElement::bending_stiffness_with_factor

use crate::scenario::RailJoint;

/// One joint's stretch of reduced bending stiffness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSpan {
    /// Start chainage.
    pub from_m: f64,
    /// End chainage.
    pub to_m: f64,
    /// Bending stiffness over the rail's own EI.
    pub bending_factor: f64,
}

/// The joints of a line, in chainage order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RailJoints {
    /// Their stretches, not overlapping.
    pub spans: Vec<JointSpan>,
}

impl RailJoints {
    /// The scenario's joints (validated: in order, not overlapping).
    pub fn from_scenario(joints: &[RailJoint]) -> Self {
        Self {
            spans: joints
                .iter()
                .map(|j| JointSpan {
                    from_m: j.x_m - 0.5 * j.length_m,
                    to_m: j.x_m + 0.5 * j.length_m,
                    bending_factor: j.bending_stiffness_factor,
                })
                .collect(),
        }
    }

    /// The rail's bending stiffness at chainage `x_m` over its own EI: a
    /// joint's factor inside its stretch (`from_m <= x < to_m`), else 1.
    pub fn bending_factor_at(&self, x_m: f64) -> f64 {
        let after = self.spans.partition_point(|s| s.from_m <= x_m);
        match after.checked_sub(1).map(|i| &self.spans[i]) {
            Some(s) if x_m < s.to_m => s.bending_factor,
            _ => 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_factor_holds_inside_each_joint() {
        let joints = RailJoints::from_scenario(&[
            RailJoint {
                x_m: 10.0,
                length_m: 0.2,
                bending_stiffness_factor: 0.25,
                dip_mm: 0.0,
                dip_length_m: 1.0,
            },
            RailJoint {
                x_m: 20.0,
                length_m: 0.4,
                bending_stiffness_factor: 0.5,
                dip_mm: 1.0,
                dip_length_m: 1.0,
            },
        ]);
        let f = |x| joints.bending_factor_at(x);
        assert_eq!(
            (f(9.85), f(9.95), f(10.05), f(10.15)),
            (1.0, 0.25, 0.25, 1.0)
        );
        assert_eq!(
            (f(19.75), f(19.85), f(20.15), f(20.25)),
            (1.0, 0.5, 0.5, 1.0)
        );
        assert_eq!(f(0.0), 1.0);
    }
}
