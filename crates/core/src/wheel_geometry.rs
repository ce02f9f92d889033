//! The wheel's circle: what the wheel-flat paths and their validation share
//! (no dependency on the scenario or the model, so both can use it).

/// The sagitta of a chord of length `length_m` on a circle of radius
/// `radius_m`, `R - sqrt(R^2 - L^2/4)`, written without the cancellation:
/// `(L/2)^2 / (R + sqrt(R^2 - L^2/4))`. NaN for a chord longer than the
/// diameter.
pub(crate) fn sagitta_m(length_m: f64, radius_m: f64) -> f64 {
    let half = 0.5 * length_m;
    half * half / (radius_m + (radius_m * radius_m - half * half).sqrt())
}

/// Wu and Thompson's (2002) depth of a rounded flat of length `L` on a wheel
/// of radius `R`: `L^2 / (16 R)`.
pub(crate) fn rounded_flat_depth_m(length_m: f64, radius_m: f64) -> f64 {
    length_m * length_m / (16.0 * radius_m)
}
