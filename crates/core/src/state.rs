//! The state of a run after a step, as the solver keeps it and every
//! observer reads it: plain data, no behaviour.

use nalgebra::DVector;

/// Track displacement, velocity and acceleration (track DOF order of `TrackLayout`).
#[derive(Clone, Debug)]
pub struct TrackState {
    /// Displacements.
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
    /// Force of each unilateral constraint of the support, in the slot the
    /// support gives it (`UnilateralConstraint::slot`; 0 in the other slots
    /// and while open), as the step solved it (N, compression positive).
    pub constraint_force_n: Vec<f64>,
}

/// Vehicle displacement, velocity and acceleration (order of `dof_names`).
#[derive(Clone, Debug)]
pub struct VehicleMotion {
    /// Displacements.
    pub u: DVector<f64>,
    /// Velocities.
    pub v: DVector<f64>,
    /// Accelerations.
    pub a: DVector<f64>,
}

/// One wheel at the end of a step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WheelState {
    /// Position along the track.
    pub x_m: f64,
    /// Contact force (prescribed force for a moving force).
    pub force_n: f64,
    /// Penetration `z_w - w_r - r` (0 for a moving force).
    pub penetration_m: f64,
    /// Rail deflection under the wheel.
    pub rail_w_m: f64,
    /// Irregularity under the wheel.
    pub irregularity_m: f64,
    /// Wheel displacement (rail + irregularity for a moving force).
    pub wheel_z_m: f64,
    /// Whether the wheel touches the rail.
    pub in_contact: bool,
}
