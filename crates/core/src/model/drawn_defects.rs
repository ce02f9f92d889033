//! The defects the populations of a scenario drew (`[track.defects]`,
//! `[[vehicle.out_of_round]]`): what each is, where, and its value, as the
//! model holds them for the log (`/line/defects`) and the tests. The support
//! draws its own (`support/defects.rs`), the excitations the welds and the
//! wheels; [`crate::model::Model::defects`] lists them all.

use crate::random::{Uniforms, stream_seed};

/// The kind of a drawn defect: the key of its population.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefectKind {
    /// A group of hanging sleepers (`track.defects.hanging_sleepers`).
    HangingSleepers,
    /// A stretch of soft ballast (`track.defects.soft_ballast`).
    SoftBallast,
    /// An aged pad (`track.defects.aged_pads`).
    AgedPads,
    /// A dipped weld (`track.defects.dipped_welds`).
    DippedWelds,
    /// One harmonic of an out-of-round wheel (`vehicle.out_of_round`).
    OutOfRound,
}

impl DefectKind {
    /// The population's key in the scenario.
    pub fn key(self) -> &'static str {
        match self {
            Self::HangingSleepers => "hanging_sleepers",
            Self::SoftBallast => "soft_ballast",
            Self::AgedPads => "aged_pads",
            Self::DippedWelds => "dipped_welds",
            Self::OutOfRound => "out_of_round",
        }
    }

    /// What a defect's [`DrawnDefect::value`] is, with its unit.
    pub fn quantity(self) -> &'static str {
        match self {
            Self::HangingSleepers => "void_depth_mm",
            Self::SoftBallast => "stiffness_factor",
            Self::AgedPads => "stiffness_factor",
            Self::DippedWelds => "depth_mm",
            Self::OutOfRound => "amplitude_mm",
        }
    }

    /// The uniforms of draw `what` (0: where, 1: how many, 2: how much, or
    /// a wheel's own stream) of a population of this kind seeded `seed`:
    /// each kind and quantity its own stream, so that changing one
    /// distribution leaves the other draws as they were.
    pub fn uniforms(self, seed: u64, what: u64) -> Uniforms {
        Uniforms::new(stream_seed(seed, (self as u64) << 32 | what))
    }
}

/// Where a drawn defect is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DefectPlace {
    /// On the line from `from_m` to `to_m` (equal for one sleeper).
    Line {
        /// Start chainage (m).
        from_m: f64,
        /// End chainage (m).
        to_m: f64,
    },
    /// On a wheel.
    Wheel {
        /// The wheel's index from the front.
        wheel: usize,
        /// The harmonic's order.
        order: u32,
        /// Its drawn phase (rad, in `[0, 2 pi)`).
        phase_rad: f64,
    },
}

/// One drawn defect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawnDefect {
    /// Its kind.
    pub kind: DefectKind,
    /// The index of its population in the scenario's list of that kind.
    pub population: usize,
    /// Where it is.
    pub place: DefectPlace,
    /// Its drawn value ([`DefectKind::quantity`]).
    pub value: f64,
    /// The sleepers it changes (sleepers under the rail; 0 for a weld, a
    /// wheel or a stretch of foundation).
    pub sleepers: usize,
}
