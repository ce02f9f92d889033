//! Timoshenko beam element with interdependent interpolation (Friedman and
//! Kosmatka 1993, "An improved two-node Timoshenko beam finite element",
//! Computers & Structures 47(3)), the `track.rail.beam = "timoshenko"`
//! implementation of [`RailElement`]: shear deformation and rotary inertia,
//! two DOFs per node `[w1, theta1, w2, theta2]` as for Euler-Bernoulli, but
//! `theta` is the rotation of the cross-section, not `dw/dx`.
//!
//! The deflection and rotation interpolations are the exact static solution
//! of the element under end loads (cubic `w`, quadratic `theta`, coupled by
//! `phi = 12 EI / (kappa G A l^2)`), so the stiffness is exact in statics and
//! the element reduces to the Hermite element as `phi -> 0`. The consistent
//! mass (translation `rho A` and rotary inertia `rho I`), the geometric
//! stiffness of the axial force (on `dw/dx`) and the foundation matrix are
//! integrated from these shape functions by 4-point Gauss quadrature, exact
//! for their polynomial degree (at most 6).

use super::{ElementMatrix, RailElement};
use crate::model::rail::RailProperties;

/// The Timoshenko rail: bending and shear stiffness, mass and rotary inertia
/// per length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timoshenko {
    /// Bending stiffness EI.
    pub ei_n_m2: f64,
    /// Shear stiffness kappa G A.
    pub shear_stiffness_n: f64,
    /// Mass per length rho A.
    pub mass_kg_per_m: f64,
    /// Rotary inertia per length rho I.
    pub rotary_inertia_kg_m: f64,
}

impl Timoshenko {
    /// The element of the rail `rail` with shear stiffness `kappa G A` and
    /// rotary inertia `rho I` per length.
    pub fn new(rail: &RailProperties, shear_stiffness_n: f64, rotary_inertia_kg_m: f64) -> Self {
        Self {
            ei_n_m2: rail.ei_n_m2,
            shear_stiffness_n,
            mass_kg_per_m: rail.mass_kg_per_m,
            rotary_inertia_kg_m,
        }
    }

    /// `phi = 12 EI / (kappa G A l^2)`, the ratio of bending to shear flexibility.
    #[inline]
    fn phi(&self, l: f64) -> f64 {
        12.0 * self.ei_n_m2 / (self.shear_stiffness_n * l * l)
    }

    /// Deflection weights `N_w` at `x` (`w = N_w . u_e`).
    #[inline]
    fn n_w(&self, x: f64, l: f64) -> [f64; 4] {
        let p = self.phi(l);
        let s = x / l;
        let (s2, s3) = (s * s, s * s * s);
        let d = 1.0 / (1.0 + p);
        [
            d * (2.0 * s3 - 3.0 * s2 - p * s + 1.0 + p),
            d * l * (s3 - (2.0 + 0.5 * p) * s2 + (1.0 + 0.5 * p) * s),
            d * (-2.0 * s3 + 3.0 * s2 + p * s),
            d * l * (s3 - (1.0 - 0.5 * p) * s2 - 0.5 * p * s),
        ]
    }

    /// `dN_w/dx` at `x`.
    #[inline]
    fn n_w_x(&self, x: f64, l: f64) -> [f64; 4] {
        let p = self.phi(l);
        let s = x / l;
        let s2 = s * s;
        let d = 1.0 / (1.0 + p);
        [
            d * (6.0 * s2 - 6.0 * s - p) / l,
            d * (3.0 * s2 - (4.0 + p) * s + 1.0 + 0.5 * p),
            d * (-6.0 * s2 + 6.0 * s + p) / l,
            d * (3.0 * s2 - (2.0 - p) * s - 0.5 * p),
        ]
    }

    /// Rotation weights `N_theta` at `x` (`theta = N_theta . u_e`).
    #[inline]
    fn n_theta(&self, x: f64, l: f64) -> [f64; 4] {
        let p = self.phi(l);
        let s = x / l;
        let s2 = s * s;
        let d = 1.0 / (1.0 + p);
        [
            d * 6.0 * (s2 - s) / l,
            d * (3.0 * s2 - (4.0 + p) * s + 1.0 + p),
            -d * 6.0 * (s2 - s) / l,
            d * (3.0 * s2 - (2.0 - p) * s),
        ]
    }

    /// `dN_theta/dx` at `x` (the bending curvature's weights).
    #[inline]
    fn n_theta_x(&self, x: f64, l: f64) -> [f64; 4] {
        let p = self.phi(l);
        let s = x / l;
        let d = 1.0 / (1.0 + p);
        [
            d * 6.0 * (2.0 * s - 1.0) / (l * l),
            d * (6.0 * s - (4.0 + p)) / l,
            -d * 6.0 * (2.0 * s - 1.0) / (l * l),
            d * (6.0 * s - (2.0 - p)) / l,
        ]
    }
}

/// 4-point Gauss-Legendre points and weights on [0, 1] (exact to degree 7).
const GAUSS: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// Weights of a field at a local coordinate.
type Weights<'a> = &'a dyn Fn(f64) -> [f64; 4];

/// `sum_g q_g int_0^l a_g(x)^T a_g(x) dx` for weight functions `a_g`.
fn integrate(l: f64, terms: &[(f64, Weights<'_>)]) -> ElementMatrix {
    let mut m = [[0.0; 4]; 4];
    for &(s, w) in &GAUSS {
        let x = s * l;
        for (q, f) in terms {
            let n = f(x);
            for a in 0..4 {
                for b in 0..4 {
                    m[a][b] += w * l * q * n[a] * n[b];
                }
            }
        }
    }
    m
}

impl RailElement for Timoshenko {
    /// `int rho A N_w^T N_w + rho I N_theta^T N_theta dx`.
    fn mass(&self, l: f64) -> ElementMatrix {
        integrate(
            l,
            &[
                (self.mass_kg_per_m, &|x| self.n_w(x, l)),
                (self.rotary_inertia_kg_m, &|x| self.n_theta(x, l)),
            ],
        )
    }

    /// The closed form of Friedman and Kosmatka (1993), exact in statics.
    fn bending_stiffness(&self, l: f64) -> ElementMatrix {
        let p = self.phi(l);
        let c = self.ei_n_m2 / ((1.0 + p) * l * l * l);
        let l2 = l * l;
        [
            [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
            [
                6.0 * l * c,
                (4.0 + p) * l2 * c,
                -6.0 * l * c,
                (2.0 - p) * l2 * c,
            ],
            [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
            [
                6.0 * l * c,
                (2.0 - p) * l2 * c,
                -6.0 * l * c,
                (4.0 + p) * l2 * c,
            ],
        ]
    }

    /// The closed form with `EI` times `factor` and `kappa G A` as it is:
    /// `phi` drops with `EI`, so the matrix is not `factor K_B` (that would
    /// scale the shear stiffness too).
    fn bending_stiffness_with_factor(&self, factor: f64, l: f64) -> ElementMatrix {
        Self {
            ei_n_m2: self.ei_n_m2 * factor,
            ..*self
        }
        .bending_stiffness(l)
    }

    /// `n int N_w'^T N_w' dx` (the axial force acts on the slope `dw/dx`).
    fn geometric_stiffness(&self, n: f64, l: f64) -> ElementMatrix {
        integrate(l, &[(n, &|x| self.n_w_x(x, l))])
    }

    /// `q int N_w^T N_w dx`.
    fn foundation(&self, q: f64, l: f64) -> ElementMatrix {
        integrate(l, &[(q, &|x| self.n_w(x, l))])
    }

    #[inline]
    fn shape(&self, x: f64, l: f64) -> [f64; 4] {
        self.n_w(x, l)
    }

    #[inline]
    fn slope(&self, x: f64, l: f64) -> [f64; 4] {
        self.n_w_x(x, l)
    }

    #[inline]
    fn curvature(&self, x: f64, l: f64) -> [f64; 4] {
        self.n_theta_x(x, l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rail::EulerBernoulli;

    fn rail(shear: f64) -> Timoshenko {
        Timoshenko {
            ei_n_m2: 6.4155e6,
            shear_stiffness_n: shear,
            mass_kg_per_m: 60.37,
            rotary_inertia_kg_m: 7850.0 * 3055e-8,
        }
    }

    #[test]
    fn a_stiff_shear_is_the_hermite_element() {
        let (t, e) = (
            Timoshenko {
                rotary_inertia_kg_m: 0.0,
                ..rail(1e22)
            },
            EulerBernoulli {
                ei_n_m2: 6.4155e6,
                mass_kg_per_m: 60.37,
            },
        );
        let l = 0.3;
        let close = |a: ElementMatrix, b: ElementMatrix| {
            let scale = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            a.iter()
                .flatten()
                .zip(b.iter().flatten())
                .all(|(x, y)| (x - y).abs() <= 1e-9 * scale)
        };
        assert!(close(t.bending_stiffness(l), e.bending_stiffness(l)));
        assert!(close(t.mass(l), e.mass(l)));
        assert!(close(
            t.geometric_stiffness(-5e5, l),
            e.geometric_stiffness(-5e5, l)
        ));
        assert!(close(t.foundation(6e7, l), e.foundation(6e7, l)));
        for x in [0.0, 0.07, 0.15, 0.3] {
            for (a, b) in t.shape(x, l).iter().zip(e.shape(x, l)) {
                assert!((a - b).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn a_joint_reduces_ei_and_keeps_the_shear_stiffness() {
        let t = rail(0.4 * 80.77e9 * 76.9e-4);
        let (f, l) = (0.25, 0.1);
        let reduced = t.bending_stiffness_with_factor(f, l);
        // the element built with EI f and the same kappa G A, to the bit
        let fresh = Timoshenko {
            ei_n_m2: t.ei_n_m2 * f,
            ..t
        };
        assert_eq!(reduced, fresh.bending_stiffness(l));
        assert_eq!(fresh.shear_stiffness_n, t.shear_stiffness_n);
        // scaling the whole matrix is the element with EI f and kappa G A f
        // (same phi): a different, softer-in-shear joint
        let mut scaled = t.bending_stiffness(l);
        scaled.iter_mut().flatten().for_each(|k| *k *= f);
        let soft_shear = Timoshenko {
            shear_stiffness_n: t.shear_stiffness_n * f,
            ..fresh
        }
        .bending_stiffness(l);
        for (a, b) in scaled.iter().flatten().zip(soft_shear.iter().flatten()) {
            assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0));
        }
        // the translational term 12 EI / ((1 + phi) l^3): kept shear makes
        // the reduced joint stiffer than the scaled one (phi smaller)
        assert!(reduced[0][0] > scaled[0][0] * (1.0 + 1e-3));
        // the shear force of the reduced element is its kappa G A times its
        // (constant) shear strain, as for the element's own EI
        for (dof, end) in reduced[0].iter().enumerate() {
            let gamma = fresh.n_w_x(0.3 * l, l)[dof] - fresh.n_theta(0.3 * l, l)[dof];
            let shear = -end;
            assert!((gamma * t.shear_stiffness_n - shear).abs() <= 1e-9 * shear.abs().max(1.0));
        }
        // no joint: the element's own matrix
        assert_eq!(
            t.bending_stiffness_with_factor(1.0, l),
            t.bending_stiffness(l)
        );
    }

    #[test]
    fn the_shapes_interpolate_the_nodes_and_the_rotation_is_the_slope_less_the_shear() {
        let t = rail(0.4 * 80.77e9 * 76.9e-4);
        let l = 0.6;
        let (n0, n1) = (t.shape(0.0, l), t.shape(l, l));
        let (r0, r1) = (t.n_theta(0.0, l), t.n_theta(l, l));
        for k in 0..4 {
            let unit = |i| if k == i { 1.0 } else { 0.0 };
            assert!((n0[k] - unit(0)).abs() < 1e-14 && (n1[k] - unit(2)).abs() < 1e-14);
            assert!((r0[k] - unit(1)).abs() < 1e-14 && (r1[k] - unit(3)).abs() < 1e-14);
        }
        // the shear strain w' - theta is constant along the element (no
        // distributed load), and equals the shear force / kappa G A, the
        // shear force being -EI theta'' ... = the stiffness's end shear
        let k = t.bending_stiffness(l);
        for (dof, end) in k[0].iter().enumerate() {
            let gamma = |x: f64| t.n_w_x(x, l)[dof] - t.n_theta(x, l)[dof];
            assert!((gamma(0.1) - gamma(0.5)).abs() < 1e-12);
            // the shear force at node 1 is -K[0][dof] (the end load on w1)
            let shear = -end;
            assert!(
                (gamma(0.3) * t.shear_stiffness_n - shear).abs() <= 1e-9 * shear.abs().max(1.0),
                "dof {dof}"
            );
        }
    }
}
