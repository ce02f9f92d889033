//! The vehicle's matrices as a step multiplies them: by their spans of
//! entries ([`SpanMatrix`]), so a train's block-diagonal `M_v`, `C_v`, `K_v`
//! and `K^_v^-1` cost a car's blocks, not `n^2`, with the same bits.

use nalgebra::DMatrix;

use crate::linalg::spans::SpanMatrix;
use crate::model::vehicle::VehicleModel;

/// `M_v`, `C_v`, `K_v` (generalized-alpha's `K_v u_n` only) and the
/// effective flexibility `K^_v^-1` of a vehicle.
pub(super) struct VehicleMatrices {
    pub(super) mass: SpanMatrix,
    pub(super) damping: SpanMatrix,
    /// `Some` where the scheme takes the last step's stiffness.
    pub(super) stiffness: Option<SpanMatrix>,
    /// `K^_v^-1`.
    pub(super) flexibility: SpanMatrix,
}

impl VehicleMatrices {
    /// Those of `veh` with its `K^_v^-1` `hv` (the stiffness if
    /// `with_stiffness`).
    pub(super) fn new(veh: &VehicleModel, hv: &DMatrix<f64>, with_stiffness: bool) -> Self {
        Self {
            mass: SpanMatrix::new(&veh.mass),
            damping: SpanMatrix::new(&veh.damping),
            stiffness: with_stiffness.then(|| SpanMatrix::new(&veh.stiffness)),
            flexibility: SpanMatrix::new(hv),
        }
    }
}
