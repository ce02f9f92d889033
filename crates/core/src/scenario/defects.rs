//! Defect populations, drawn when the model is built, each from its own
//! `seed`: along the line (`[track.defects]`: hanging sleepers in groups,
//! soft ballast patches, aged pads, dipped welds) and on the wheels
//! (`[[vehicle.out_of_round]]`: polygonal wheels). Every draw is a
//! distribution's quantile of a uniform of the population's seed
//! ([`crate::random`]), so a seed gives the same defects on every machine,
//! whole track or moving window. What they do to the model:
//! `model/support/defects.rs`, `model/excitation/dipped_welds.rs` and
//! `model/excitation/out_of_round.rs`.

use serde::{Deserialize, Serialize};

use crate::random::Distribution;

/// `[track.defects]`: populations of defects along the line, each list in
/// its own array of tables.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Defects {
    /// Groups of consecutive sleepers hanging over voids.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub hanging_sleepers: Vec<HangingSleepers>,
    /// Stretches of soft ballast (or of a soft foundation).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub soft_ballast: Vec<SoftBallast>,
    /// Sleepers whose rail pads have aged.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub aged_pads: Vec<AgedPads>,
    /// Rail welds at a spacing, each with its dip.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub dipped_welds: Vec<DippedWelds>,
}

impl Defects {
    /// Whether no population is given (the table is then left out of the
    /// resolved scenario).
    pub fn is_empty(&self) -> bool {
        self.hanging_sleepers.is_empty()
            && self.soft_ballast.is_empty()
            && self.aged_pads.is_empty()
            && self.dipped_welds.is_empty()
    }
}

/// `[[track.defects.hanging_sleepers]]`: groups of consecutive sleepers over
/// voids, starting at the points of a Poisson process along the line (each
/// group from the sleeper nearest its point on), each group with one void
/// depth for all its sleepers, solved as the unilateral voids of
/// `track.support.sleepers`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HangingSleepers {
    /// Seed of the draws.
    pub seed: u64,
    /// Mean number of groups per 100 m of line.
    pub rate_per_100m: f64,
    /// Sleepers in a group: whole numbers >= 1 (`constant` or `choices`;
    /// default 1).
    #[serde(default = "one_sleeper")]
    pub group_size: Distribution,
    /// Depth of a group's void, mm, in [0, 1000].
    pub void_depth_mm: Distribution,
}

fn one_sleeper() -> Distribution {
    Distribution::Constant { value: 1.0 }
}

/// `[[track.defects.soft_ballast]]`: stretches of soft support starting at
/// the points of a Poisson process along the line: the ballast stiffness of
/// each sleeper in a stretch (and the modulus of a continuous foundation
/// over it) times the stretch's factor.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SoftBallast {
    /// Seed of the draws.
    pub seed: u64,
    /// Mean number of stretches per 100 m of line.
    pub rate_per_100m: f64,
    /// Length of a stretch, m (> 0).
    pub length_m: Distribution,
    /// Factor on the ballast stiffness (or the foundation modulus) over a
    /// stretch, in (0, 100].
    pub stiffness_factor: Distribution,
}

/// `[[track.defects.aged_pads]]`: each sleeper's pad aged with probability
/// `fraction`, its stiffness times a factor of its own.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AgedPads {
    /// Seed of the draws.
    pub seed: u64,
    /// Probability that a sleeper's pad has aged, in [0, 1] (default 1:
    /// every pad).
    #[serde(default = "every_pad")]
    pub fraction: f64,
    /// Factor on an aged pad's stiffness, in (0, 100].
    pub stiffness_factor: Distribution,
}

fn every_pad() -> f64 {
    1.0
}

/// `[[track.defects.dipped_welds]]`: a rail weld every `spacing_m` from
/// `first_m`, each with a dip of its own depth (a `cosine_dip` or `v_dip`
/// irregularity of `length_m`; a depth of 0 is no dip).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DippedWelds {
    /// Seed of the draws.
    pub seed: u64,
    /// Distance between welds, m (at least `length_m`: the dips of one
    /// population do not overlap).
    pub spacing_m: f64,
    /// Chainage of the first weld (default: `spacing_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_m: Option<f64>,
    /// Depth of a weld's dip, mm, in [-100, 100] (negative: a peaked weld).
    pub depth_mm: Distribution,
    /// Total length of a dip, m (default 1).
    #[serde(default = "one_metre")]
    pub length_m: f64,
    /// `cosine_dip` (the default) or `v_dip`: the shapes of `[[irregularity]]`.
    #[serde(default)]
    pub shape: DipShape,
}

fn one_metre() -> f64 {
    1.0
}

/// The shape of a weld's dip: one of the dips of `[[irregularity]]`.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DipShape {
    /// `depth/2 (1 + cos(2 pi (x - x_weld) / length))` over the length.
    #[default]
    CosineDip,
    /// Linear down to the depth at the weld and back up.
    VDip,
}

/// `[[vehicle.out_of_round]]`: polygonal wheels. Under the contact the
/// rolling radius of a wheel that has turned `theta` from its start is
/// `R + sum a_n cos(n theta + phi_n)` over the harmonics, each phase `phi_n`
/// drawn uniform in `[0, 2 pi)` for every wheel.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutOfRound {
    /// Seed of the phases.
    pub seed: u64,
    /// The wheels, by index from the front (default: every wheel).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheels: Option<Vec<usize>>,
    /// Rolling radius `R` of the wheels (default 0.46 m).
    #[serde(default = "wheel_radius")]
    pub wheel_radius_m: f64,
    /// The harmonics of the radius.
    pub harmonics: Vec<Harmonic>,
}

fn wheel_radius() -> f64 {
    0.46
}

/// One harmonic of an out-of-round wheel's radius.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Order `n`: lobes around the wheel (1: an eccentric wheel).
    pub order: u32,
    /// Amplitude `a_n` of the radius, mm.
    pub amplitude_mm: f64,
}
