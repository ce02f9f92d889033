//! The rail's properties in SI units: what the beam elements are built from
//! (eq. 2-7, 22) and where its joints reduce the bending stiffness.

use crate::model::joints::RailJoints;

/// Rail beam properties in SI units.
#[derive(Clone, Debug)]
pub struct RailProperties {
    /// Bending stiffness EI.
    pub ei_n_m2: f64,
    /// Mass per length rho*A.
    pub mass_kg_per_m: f64,
    /// Axial force N, tension positive.
    pub axial_force_n: f64,
    /// Rayleigh alpha.
    pub rayleigh_alpha_per_s: f64,
    /// Rayleigh beta.
    pub rayleigh_beta_s: f64,
    /// Joints: where the bending stiffness is reduced.
    pub joints: RailJoints,
}
