//! Hermite cubic Euler-Bernoulli beam element (eq. 2, 3, 5, 6, 22).
//! Element DOFs: `[w1, theta1, w2, theta2]`, `w` positive downward, `theta = dw/dx`.

/// A 4x4 element matrix.
pub type ElementMatrix = [[f64; 4]; 4];

/// Hermite shape functions of eq. 2 at local coordinate `x` in `[0, l]`.
pub fn shape(x: f64, l: f64) -> [f64; 4] {
    let s = x / l;
    let s2 = s * s;
    let s3 = s2 * s;
    [
        1.0 - 3.0 * s2 + 2.0 * s3,
        l * (s - 2.0 * s2 + s3),
        3.0 * s2 - 2.0 * s3,
        l * (s3 - s2),
    ]
}

/// Derivatives `dN/dx` of the shape functions (the rail slope).
pub fn shape_slope(x: f64, l: f64) -> [f64; 4] {
    let s = x / l;
    let s2 = s * s;
    [
        (-6.0 * s + 6.0 * s2) / l,
        1.0 - 4.0 * s + 3.0 * s2,
        (6.0 * s - 6.0 * s2) / l,
        3.0 * s2 - 2.0 * s,
    ]
}

/// Second derivatives `d2N/dx2` of the shape functions (the rail curvature).
pub fn shape_curvature(x: f64, l: f64) -> [f64; 4] {
    let s = x / l;
    [
        (-6.0 + 12.0 * s) / (l * l),
        (-4.0 + 6.0 * s) / l,
        (6.0 - 12.0 * s) / (l * l),
        (6.0 * s - 2.0) / l,
    ]
}

/// Bending stiffness of eq. 5: `EI/L^3 [...]`.
pub fn bending_stiffness(ei: f64, l: f64) -> ElementMatrix {
    let c = ei / (l * l * l);
    let l2 = l * l;
    [
        [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
        [6.0 * l * c, 4.0 * l2 * c, -6.0 * l * c, 2.0 * l2 * c],
        [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
        [6.0 * l * c, 2.0 * l2 * c, -6.0 * l * c, 4.0 * l2 * c],
    ]
}

/// Consistent matrix `q L/420 [156 22L ...]` of a distributed quantity `q` per
/// length: the mass matrix of eq. 6 (`q = m`) and the foundation matrix of eq. 3
/// (`q = b K_f = k`, the support modulus in N/m per m).
pub fn consistent(q: f64, l: f64) -> ElementMatrix {
    let c = q * l / 420.0;
    let l2 = l * l;
    [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
    ]
}

/// Geometric stiffness of eq. 22 for axial force `n` (**tension positive**:
/// tension stiffens, compression softens).
pub fn geometric_stiffness(n: f64, l: f64) -> ElementMatrix {
    let c = n / (30.0 * l);
    let l2 = l * l;
    [
        [36.0 * c, 3.0 * l * c, -36.0 * c, 3.0 * l * c],
        [3.0 * l * c, 4.0 * l2 * c, -3.0 * l * c, -l2 * c],
        [-36.0 * c, -3.0 * l * c, 36.0 * c, -3.0 * l * c],
        [3.0 * l * c, -l2 * c, -3.0 * l * c, 4.0 * l2 * c],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_interpolate_nodes() {
        let l = 0.6;
        assert_eq!(shape(0.0, l), [1.0, 0.0, 0.0, 0.0]);
        let e = shape(l, l);
        assert!(
            (e[2] - 1.0).abs() < 1e-15
                && e[0].abs() < 1e-15
                && e[1].abs() < 1e-15
                && e[3].abs() < 1e-15
        );
        // rigid translation and rotation are reproduced
        for x in [0.1, 0.3, 0.55] {
            let n = shape(x, l);
            assert!((n[0] + n[2] - 1.0).abs() < 1e-14);
            // w = x (slope 1 at both nodes, w1 = 0, w2 = l)
            assert!((n[1] + n[2] * l + n[3] - x).abs() < 1e-14);
        }
    }

    #[test]
    fn consistent_matrix_integrates_total() {
        // sum over the translational DOFs of a rigid translation = q L
        let m = consistent(60.0, 0.5);
        let total = m[0][0] + m[0][2] + m[2][0] + m[2][2];
        assert!((total - 30.0).abs() < 1e-12);
    }
}
