//! Generalized-alpha time integration (Chung and Hulbert 1993, "A time
//! integration algorithm for structural dynamics with improved numerical
//! dissipation: the generalized-alpha method", J. Appl. Mech. 60(2):371-375),
//! with HHT-alpha (Hilber, Hughes and Taylor 1977) as its case `alpha_m = 0`
//! and Newmark's method as `alpha_m = alpha_f = 0`.
//!
//! The equations of motion hold at the intermediate times
//! `M a_{n+1-am} + C v_{n+1-af} + K u_{n+1-af} = F_{n+1-af}`, with
//! `x_{n+1-a} = (1 - a) x_{n+1} + a x_n` and Newmark's relations between
//! `u`, `v`, `a`. Divided by `1 - af`, the matrix of `u_{n+1}` is
//! `K + c_m M + a1 C` with `c_m = a0 (1 - am) / (1 - af)`: constant, factored
//! once, so the condensed contact solve stays as it is; the step's right-hand
//! side gains `-af/(1 - af) K u_n` and the last step's forces `af/(1 - af) F_n`.
//! For a spectral radius `rho` at infinite frequency (eq. 25 of the paper):
//! `am = (2 rho - 1)/(rho + 1)`, `af = rho/(rho + 1)`, `gamma = 1/2 - am + af`,
//! `beta = (1 - am + af)^2 / 4`; HHT: `am = 0`, `af = (1 - rho)/(1 + rho)`.

use super::newmark::Newmark;
use crate::scenario::{IntegratorKind, ScenarioError, Solver};

/// The scheme's parameters and the constants of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaScheme {
    /// `alpha_m` (weight of `a_n` in the inertia).
    pub alpha_m: f64,
    /// `alpha_f` (weight of time `n` in damping, stiffness and loads).
    pub alpha_f: f64,
    /// Newmark's constants for the scheme's `gamma` and `beta`.
    pub newmark: Newmark,
}

impl AlphaScheme {
    /// The scheme of `solver` for a step `dt_s`; the error names the field.
    pub fn from_solver(solver: &Solver, dt_s: f64) -> Result<Self, ScenarioError> {
        crate::scenario::check_spectral_radius(solver)?;
        let rho = solver.spectral_radius;
        let (alpha_m, alpha_f, gamma, beta) = match solver.integrator {
            IntegratorKind::Newmark => (0.0, 0.0, solver.newmark_gamma, solver.newmark_beta),
            IntegratorKind::GeneralizedAlpha => {
                let am = (2.0 * rho - 1.0) / (rho + 1.0);
                let af = rho / (rho + 1.0);
                (am, af, 0.5 - am + af, 0.25 * (1.0 - am + af).powi(2))
            }
            IntegratorKind::Hht => {
                let af = (1.0 - rho) / (1.0 + rho);
                (0.0, af, 0.5 + af, 0.25 * (1.0 + af).powi(2))
            }
        };
        Ok(Self {
            alpha_m,
            alpha_f,
            newmark: Newmark::new(dt_s, gamma, beta),
        })
    }

    /// Whether this is plain Newmark (the equations at `t_{n+1}`).
    pub fn is_newmark(&self) -> bool {
        self.alpha_m == 0.0 && self.alpha_f == 0.0
    }

    /// `(1 - am) / (1 - af)`: scales Newmark's inertia terms.
    pub fn inertia_scale(&self) -> f64 {
        (1.0 - self.alpha_m) / (1.0 - self.alpha_f)
    }

    /// `af / (1 - af)`: weight of time `n` in the stiffness and the loads.
    pub fn previous_weight(&self) -> f64 {
        self.alpha_f / (1.0 - self.alpha_f)
    }

    /// `c_m`, the multiple of `M` in the effective matrix.
    pub fn mass_coefficient(&self) -> f64 {
        self.inertia_scale() * self.newmark.a0
    }

    /// The predictor's coefficients: `p = b0 u + b2 v + b3 a` multiplies `M`,
    /// `q = a1 u + b4 v + a5 a` multiplies `C` (Newmark: `a0, a2, a3, a4`).
    pub fn predictor(&self) -> [f64; 4] {
        let nm = &self.newmark;
        let s = self.inertia_scale();
        [
            s * nm.a0,
            s * nm.a2,
            s * nm.a3 - self.alpha_m / (1.0 - self.alpha_f),
            nm.a4 - self.previous_weight(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_of_chung_and_hulbert() {
        let mut s = Solver {
            integrator: IntegratorKind::GeneralizedAlpha,
            spectral_radius: 1.0,
            ..Solver::default()
        };
        let a = AlphaScheme::from_solver(&s, 1e-4).unwrap();
        assert_eq!((a.alpha_m, a.alpha_f), (0.5, 0.5));
        assert_eq!(a.mass_coefficient(), a.newmark.a0);
        s.spectral_radius = 0.0;
        let a = AlphaScheme::from_solver(&s, 1e-4).unwrap();
        assert_eq!((a.alpha_m, a.alpha_f), (-1.0, 0.0));
        s.spectral_radius = 1.5;
        let e = AlphaScheme::from_solver(&s, 1e-4).unwrap_err().to_string();
        assert!(
            e.contains("solver.spectral_radius") && e.contains("1.5"),
            "{e}"
        );
        s.integrator = IntegratorKind::Hht;
        s.spectral_radius = 0.4;
        assert!(AlphaScheme::from_solver(&s, 1e-4).is_err());
        let n = AlphaScheme::from_solver(&Solver::default(), 1e-4).unwrap();
        assert!(n.is_newmark());
        let nm = Newmark::new(1e-4, 0.5, 0.25);
        assert_eq!(n.predictor(), [nm.a0, nm.a2, nm.a3, nm.a4]);
    }
}
