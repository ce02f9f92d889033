//! The rail element: what one beam theory contributes to the track model. Every
//! theory has two DOFs per node, `[w1, theta1, w2, theta2]` per element (`w`
//! positive downward, `theta` the rotation of the cross-section; for
//! Euler-Bernoulli `theta = dw/dx`), so the DOF numbering of
//! [`TrackLayout`](super::layout::TrackLayout) does not depend on it.
//!
//! [`RailElement`] is the seam: element matrices for the assembly, the
//! load/interpolation vector for the wheels, probes and statics, and the slope and
//! curvature used by the moving static start and by output. [`RailBeam`] is the
//! element a model holds, one variant per theory, each in its own file
//! ([`euler_bernoulli`], [`timoshenko`]). Adding a theory is a new file, one variant here (with
//! its arm in `dispatch!` and in [`RailBeam::from_scenario`]) and its value of
//! `track.rail.beam` in [`crate::scenario::BeamTheory`].
//!
//! An enum rather than a `Box<dyn RailElement>`: the interpolation runs for every
//! wheel in every time step, and a `match` on the variant is a static, inlinable
//! call; the enum is `Copy`,
//! `Debug` and `PartialEq` without any boxing or clone plumbing, so [`Model`]
//! stays `Clone + Debug`; and a new variant that misses an arm does not compile.
//!
//! [`Model`]: super::Model

pub mod euler_bernoulli;
mod properties;
pub mod timoshenko;

pub use euler_bernoulli::EulerBernoulli;
pub use properties::RailProperties;
pub use timoshenko::Timoshenko;

use crate::scenario::{self, BeamTheory, ScenarioError};

/// A 4x4 element matrix in the element DOF order `[w1, theta1, w2, theta2]`.
pub type ElementMatrix = [[f64; 4]; 4];

/// One beam element of the rail, of length `l`, local coordinate `x` in `[0, l]`.
/// The section properties live in the implementing type; the length is the
/// mesh's, passed in.
pub trait RailElement {
    /// Mass matrix (consistent: eq. 6 for Euler-Bernoulli).
    fn mass(&self, l: f64) -> ElementMatrix;
    /// Bending stiffness `K_B` (eq. 5 for Euler-Bernoulli).
    fn bending_stiffness(&self, l: f64) -> ElementMatrix;
    /// `K_B` of the element with its bending stiffness `EI` reduced to
    /// `factor` times its own (a rail joint, [`crate::model::joints`]): each
    /// theory decides what a reduced `EI` does to its matrix
    /// (Euler-Bernoulli: `factor K_B`; Timoshenko: `EI` reduced inside its
    /// formula, the shear stiffness `kappa G A` kept).
    fn bending_stiffness_with_factor(&self, factor: f64, l: f64) -> ElementMatrix;
    /// Geometric stiffness `K_G` of the axial force `n` (eq. 22), **tension
    /// positive**: tension stiffens, compression softens.
    fn geometric_stiffness(&self, n: f64, l: f64) -> ElementMatrix;
    /// Foundation matrix of a Winkler support with `q` per length of rail, through
    /// the element's own interpolation: `int N^T q N dx` (eq. 3 with `q = b K_f = k`
    /// in N/m per m; also its damping with `q = c`).
    fn foundation(&self, q: f64, l: f64) -> ElementMatrix;
    /// Load/interpolation vector at `x`: `w(x) = N(x) . u_e`, and a unit downward
    /// force at `x` loads the element DOFs with the same weights.
    fn shape(&self, x: f64, l: f64) -> [f64; 4];
    /// Weights of the rail slope `dw/dx` at `x`.
    fn slope(&self, x: f64, l: f64) -> [f64; 4];
    /// Weights of the bending curvature `dtheta/dx` at `x` (the bending moment is
    /// `EI` times it); for Euler-Bernoulli `d2w/dx2`.
    fn curvature(&self, x: f64, l: f64) -> [f64; 4];
}

/// The rail element of a model: one variant per beam theory (`track.rail.beam`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RailBeam {
    /// Hermite cubic Euler-Bernoulli element (eq. 2-6, 22).
    EulerBernoulli(EulerBernoulli),
    /// Timoshenko element with interdependent interpolation (Friedman and
    /// Kosmatka 1993).
    Timoshenko(Timoshenko),
}

impl RailBeam {
    /// The beam theory's name, as `track.rail.beam` spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::EulerBernoulli(_) => "euler_bernoulli",
            Self::Timoshenko(_) => "timoshenko",
        }
    }

    /// The element of the scenario's beam theory for the rail `props` (SI, from
    /// `rail`); a theory that needs more of the section reads it from `rail` and
    /// may reject it (the error names the field).
    pub fn from_scenario(
        rail: &scenario::Rail,
        props: &RailProperties,
    ) -> Result<Self, ScenarioError> {
        Ok(match rail.beam {
            BeamTheory::EulerBernoulli => Self::EulerBernoulli(EulerBernoulli::new(props)),
            BeamTheory::Timoshenko => {
                let kappa = rail.shear_coefficient;
                if !(kappa.is_finite() && kappa > 0.0 && kappa <= 1.0) {
                    return Err(ScenarioError::invalid(
                        "track.rail.shear_coefficient",
                        kappa,
                        "a shear coefficient in (0, 1]",
                    ));
                }
                let nu = rail.poissons_ratio;
                if !(nu.is_finite() && (0.0..0.5).contains(&nu)) {
                    return Err(ScenarioError::invalid(
                        "track.rail.poissons_ratio",
                        nu,
                        "a Poisson's ratio in [0, 0.5)",
                    ));
                }
                let shear_modulus_pa = match rail.shear_modulus_pa {
                    Some(g) if g.is_finite() && g > 0.0 => g,
                    Some(g) => {
                        return Err(ScenarioError::invalid(
                            "track.rail.shear_modulus_pa",
                            g,
                            "a finite shear modulus > 0",
                        ));
                    }
                    None => rail.youngs_modulus_pa / (2.0 * (1.0 + nu)),
                };
                Self::Timoshenko(Timoshenko::new(
                    props,
                    kappa * shear_modulus_pa * rail.area_m2,
                    if rail.rotary_inertia {
                        rail.density_kg_m3 * rail.second_moment_m4
                    } else {
                        0.0
                    },
                ))
            }
        })
    }
}

/// Forwards a call to the variant's implementation (static dispatch).
macro_rules! dispatch {
    ($self:ident, $e:ident => $call:expr) => {
        match $self {
            RailBeam::EulerBernoulli($e) => $call,
            RailBeam::Timoshenko($e) => $call,
        }
    };
}

impl RailElement for RailBeam {
    #[inline]
    fn mass(&self, l: f64) -> ElementMatrix {
        dispatch!(self, e => e.mass(l))
    }
    #[inline]
    fn bending_stiffness(&self, l: f64) -> ElementMatrix {
        dispatch!(self, e => e.bending_stiffness(l))
    }
    #[inline]
    fn bending_stiffness_with_factor(&self, factor: f64, l: f64) -> ElementMatrix {
        dispatch!(self, e => e.bending_stiffness_with_factor(factor, l))
    }
    #[inline]
    fn geometric_stiffness(&self, n: f64, l: f64) -> ElementMatrix {
        dispatch!(self, e => e.geometric_stiffness(n, l))
    }
    #[inline]
    fn foundation(&self, q: f64, l: f64) -> ElementMatrix {
        dispatch!(self, e => e.foundation(q, l))
    }
    #[inline]
    fn shape(&self, x: f64, l: f64) -> [f64; 4] {
        dispatch!(self, e => e.shape(x, l))
    }
    #[inline]
    fn slope(&self, x: f64, l: f64) -> [f64; 4] {
        dispatch!(self, e => e.slope(x, l))
    }
    #[inline]
    fn curvature(&self, x: f64, l: f64) -> [f64; 4] {
        dispatch!(self, e => e.curvature(x, l))
    }
}
