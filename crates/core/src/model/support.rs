//! Rail support: a continuous Winkler foundation (eq. 1, 3) or discrete
//! pad - sleeper - ballast supports at the sleeper spacing (Table 1).

use crate::scenario::{Support, SupportKind};

/// Support in SI units.
#[derive(Clone, Debug, PartialEq)]
pub enum SupportModel {
    /// Winkler foundation: modulus k (N/m per m of rail = Pa) and damping per m.
    Continuous {
        /// Support modulus k = b K_f (eq. 3).
        modulus_n_per_m2: f64,
        /// Viscous damping per m of rail.
        damping_ns_per_m2: f64,
    },
    /// Sleepers at a spacing, each on a pad above and ballast below.
    Discrete {
        /// Sleeper spacing.
        spacing_m: f64,
        /// Position of the first sleeper.
        first_m: f64,
        /// Pad stiffness per rail seat.
        pad_stiffness_n_per_m: f64,
        /// Pad damping per rail seat.
        pad_damping_ns_per_m: f64,
        /// Sleeper mass per rail seat.
        sleeper_mass_kg: f64,
        /// Ballast stiffness per rail seat.
        ballast_stiffness_n_per_m: f64,
        /// Ballast damping per rail seat.
        ballast_damping_ns_per_m: f64,
    },
}

impl SupportModel {
    /// Converts the scenario's support to SI.
    pub fn from_scenario(s: &Support) -> Self {
        match s.kind {
            SupportKind::Continuous => Self::Continuous {
                modulus_n_per_m2: s.modulus_mpa * 1e6,
                damping_ns_per_m2: s.damping_kns_per_m2 * 1e3,
            },
            SupportKind::Discrete => Self::Discrete {
                spacing_m: s.sleeper_spacing_m,
                first_m: s.first_sleeper_m,
                pad_stiffness_n_per_m: s.pad_stiffness_mn_per_m * 1e6,
                pad_damping_ns_per_m: s.pad_damping_kns_per_m * 1e3,
                sleeper_mass_kg: s.sleeper_mass_kg,
                ballast_stiffness_n_per_m: s.ballast_stiffness_mn_per_m * 1e6,
                ballast_damping_ns_per_m: s.ballast_damping_kns_per_m * 1e3,
            },
        }
    }

    /// The support modulus a continuous foundation would need to match: the
    /// series stiffness of pad and ballast per sleeper spacing for discrete support
    /// ((200*46/246)/0.6 = 62.3 MPa with Table 1).
    pub fn equivalent_modulus_n_per_m2(&self) -> f64 {
        match self {
            Self::Continuous {
                modulus_n_per_m2, ..
            } => *modulus_n_per_m2,
            Self::Discrete {
                spacing_m,
                pad_stiffness_n_per_m: kp,
                ballast_stiffness_n_per_m: kb,
                ..
            } => kp * kb / (kp + kb) / spacing_m,
        }
    }

    /// Rail nodes carrying a sleeper, for a track of `elements` elements of length `l`.
    pub fn sleeper_nodes(&self, elements: usize, l: f64) -> Vec<usize> {
        match self {
            Self::Continuous { .. } => Vec::new(),
            Self::Discrete {
                spacing_m, first_m, ..
            } => {
                let step = (spacing_m / l).round() as usize;
                let first = (first_m / l).round() as usize;
                (first..=elements).step_by(step.max(1)).collect()
            }
        }
    }
}
