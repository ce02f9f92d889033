//! Hermite cubic Euler-Bernoulli beam element (eq. 2, 3, 5, 6, 22), the
//! `track.rail.beam = "euler_bernoulli"` implementation of [`RailElement`].
//! Element DOFs: `[w1, theta1, w2, theta2]`, `w` positive downward, `theta = dw/dx`.

use super::{ElementMatrix, RailElement};
use crate::model::rail::RailProperties;

/// The Euler-Bernoulli rail: bending stiffness and mass per length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerBernoulli {
    /// Bending stiffness EI.
    pub ei_n_m2: f64,
    /// Mass per length rho*A.
    pub mass_kg_per_m: f64,
}

impl EulerBernoulli {
    /// The element of the rail `rail`.
    pub fn new(rail: &RailProperties) -> Self {
        Self {
            ei_n_m2: rail.ei_n_m2,
            mass_kg_per_m: rail.mass_kg_per_m,
        }
    }
}

impl RailElement for EulerBernoulli {
    /// Consistent mass of eq. 6.
    #[inline]
    fn mass(&self, l: f64) -> ElementMatrix {
        consistent(self.mass_kg_per_m, l)
    }
    /// Eq. 5.
    #[inline]
    fn bending_stiffness(&self, l: f64) -> ElementMatrix {
        bending_stiffness(self.ei_n_m2, l)
    }
    /// `factor` times eq. 5: the matrix is linear in `EI`.
    #[inline]
    fn bending_stiffness_with_factor(&self, factor: f64, l: f64) -> ElementMatrix {
        let mut k = bending_stiffness(self.ei_n_m2, l);
        k.iter_mut().flatten().for_each(|x| *x *= factor);
        k
    }
    /// Eq. 22.
    #[inline]
    fn geometric_stiffness(&self, n: f64, l: f64) -> ElementMatrix {
        geometric_stiffness(n, l)
    }
    /// Eq. 3: the consistent matrix of `q`.
    #[inline]
    fn foundation(&self, q: f64, l: f64) -> ElementMatrix {
        consistent(q, l)
    }
    /// Eq. 2.
    #[inline]
    fn shape(&self, x: f64, l: f64) -> [f64; 4] {
        shape(x, l)
    }
    #[inline]
    fn slope(&self, x: f64, l: f64) -> [f64; 4] {
        shape_slope(x, l)
    }
    #[inline]
    fn curvature(&self, x: f64, l: f64) -> [f64; 4] {
        shape_curvature(x, l)
    }
}

/// Hermite shape functions of eq. 2 at local coordinate `x` in `[0, l]`.
fn shape(x: f64, l: f64) -> [f64; 4] {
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
fn shape_slope(x: f64, l: f64) -> [f64; 4] {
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
fn shape_curvature(x: f64, l: f64) -> [f64; 4] {
    let s = x / l;
    [
        (-6.0 + 12.0 * s) / (l * l),
        (-4.0 + 6.0 * s) / l,
        (6.0 - 12.0 * s) / (l * l),
        (6.0 * s - 2.0) / l,
    ]
}

/// Bending stiffness of eq. 5: `EI/L^3 [...]`.
fn bending_stiffness(ei: f64, l: f64) -> ElementMatrix {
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
fn consistent(q: f64, l: f64) -> ElementMatrix {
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
fn geometric_stiffness(n: f64, l: f64) -> ElementMatrix {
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
    use crate::model::rail::RailBeam;

    /// The element as a model holds it (through the enum's dispatch).
    fn element(ei: f64, m: f64) -> RailBeam {
        RailBeam::EulerBernoulli(EulerBernoulli {
            ei_n_m2: ei,
            mass_kg_per_m: m,
        })
    }

    #[test]
    fn a_joint_scales_the_bending_stiffness() {
        let (el, l) = (element(6.4e6, 60.4), 0.1);
        let k = el.bending_stiffness(l);
        let reduced = el.bending_stiffness_with_factor(0.25, l);
        for (a, b) in reduced.iter().flatten().zip(k.iter().flatten()) {
            assert_eq!(*a, 0.25 * b);
        }
        assert_eq!(el.bending_stiffness_with_factor(1.0, l), k);
    }

    #[test]
    fn shape_functions_interpolate_nodes() {
        let l = 0.6;
        let el = element(6.4e6, 60.4);
        assert_eq!(el.shape(0.0, l), [1.0, 0.0, 0.0, 0.0]);
        let e = el.shape(l, l);
        assert!(
            (e[2] - 1.0).abs() < 1e-15
                && e[0].abs() < 1e-15
                && e[1].abs() < 1e-15
                && e[3].abs() < 1e-15
        );
        // rigid translation and rotation are reproduced
        for x in [0.1, 0.3, 0.55] {
            let n = el.shape(x, l);
            assert!((n[0] + n[2] - 1.0).abs() < 1e-14);
            // w = x (slope 1 at both nodes, w1 = 0, w2 = l)
            assert!((n[1] + n[2] * l + n[3] - x).abs() < 1e-14);
        }
        // the slope at the nodes is the nodal rotation, exactly
        assert_eq!(el.slope(0.0, l), [0.0, 1.0, 0.0, 0.0]);
        assert_eq!(el.slope(l, l), [0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn consistent_matrix_integrates_total() {
        // sum over the translational DOFs of a rigid translation = q L
        let el = element(6.4e6, 60.0);
        for m in [el.foundation(60.0, 0.5), el.mass(0.5)] {
            let total = m[0][0] + m[0][2] + m[2][0] + m[2][2];
            assert!((total - 30.0).abs() < 1e-12);
        }
    }

    /// The free functions of `model/beam.rs` before the element became a trait,
    /// verbatim: the trait must reproduce them bit for bit.
    mod before {
        pub(super) fn shape(x: f64, l: f64) -> [f64; 4] {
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
        pub(super) fn shape_slope(x: f64, l: f64) -> [f64; 4] {
            let s = x / l;
            let s2 = s * s;
            [
                (-6.0 * s + 6.0 * s2) / l,
                1.0 - 4.0 * s + 3.0 * s2,
                (6.0 * s - 6.0 * s2) / l,
                3.0 * s2 - 2.0 * s,
            ]
        }
        pub(super) fn shape_curvature(x: f64, l: f64) -> [f64; 4] {
            let s = x / l;
            [
                (-6.0 + 12.0 * s) / (l * l),
                (-4.0 + 6.0 * s) / l,
                (6.0 - 12.0 * s) / (l * l),
                (6.0 * s - 2.0) / l,
            ]
        }
        pub(super) fn bending_stiffness(ei: f64, l: f64) -> [[f64; 4]; 4] {
            let c = ei / (l * l * l);
            let l2 = l * l;
            [
                [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
                [6.0 * l * c, 4.0 * l2 * c, -6.0 * l * c, 2.0 * l2 * c],
                [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
                [6.0 * l * c, 2.0 * l2 * c, -6.0 * l * c, 4.0 * l2 * c],
            ]
        }
        pub(super) fn consistent(q: f64, l: f64) -> [[f64; 4]; 4] {
            let c = q * l / 420.0;
            let l2 = l * l;
            [
                [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
                [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
                [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
                [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
            ]
        }
        pub(super) fn geometric_stiffness(n: f64, l: f64) -> [[f64; 4]; 4] {
            let c = n / (30.0 * l);
            let l2 = l * l;
            [
                [36.0 * c, 3.0 * l * c, -36.0 * c, 3.0 * l * c],
                [3.0 * l * c, 4.0 * l2 * c, -3.0 * l * c, -l2 * c],
                [-36.0 * c, -3.0 * l * c, 36.0 * c, -3.0 * l * c],
                [3.0 * l * c, -l2 * c, -3.0 * l * c, 4.0 * l2 * c],
            ]
        }
    }

    /// Bit patterns, so that -0.0 vs 0.0 and NaN payloads count too.
    fn bits<const N: usize>(v: [f64; N]) -> [u64; N] {
        v.map(f64::to_bits)
    }

    fn bits4(m: [[f64; 4]; 4]) -> [[u64; 4]; 4] {
        m.map(bits)
    }

    #[test]
    fn reproduces_the_old_free_functions_bit_for_bit() {
        // Table 1's rail (EI = 210e9 * 3055e-8, rho A = 7850 * 76.9e-4) and others
        for (ei, m) in [
            (210e9 * 3055e-8, 7850.0 * 76.9e-4),
            (1.0, 1.0),
            (3.3e5, 0.7),
        ] {
            let el = element(ei, m);
            for l in [0.1, 0.13, 0.25, 0.6, 1.0, 2.5] {
                assert_eq!(bits4(el.mass(l)), bits4(before::consistent(m, l)));
                assert_eq!(
                    bits4(el.bending_stiffness(l)),
                    bits4(before::bending_stiffness(ei, l))
                );
                for n in [0.0, -508.7e3, 250e3, -1.0] {
                    assert_eq!(
                        bits4(el.geometric_stiffness(n, l)),
                        bits4(before::geometric_stiffness(n, l))
                    );
                }
                for q in [62.3e6, 0.0, 1.5e4] {
                    assert_eq!(bits4(el.foundation(q, l)), bits4(before::consistent(q, l)));
                }
                for k in 0..=16 {
                    let x = l * k as f64 / 16.0;
                    for x in [x, x + 1e-3 * l, (x - 1e-7).max(0.0)] {
                        assert_eq!(bits(el.shape(x, l)), bits(before::shape(x, l)));
                        assert_eq!(bits(el.slope(x, l)), bits(before::shape_slope(x, l)));
                        assert_eq!(
                            bits(el.curvature(x, l)),
                            bits(before::shape_curvature(x, l))
                        );
                    }
                }
            }
        }
    }
}
