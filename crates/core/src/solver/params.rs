//! What the solver runs on, in SI units, built once from the scenario's
//! `[solver]` table ([`SolverParams::from_scenario`]): the integration
//! scheme's coefficients for the time step, the Newton tolerance and limit, the
//! penetration that ends a run as diverged. The solver never reads the
//! scenario's user units. The defaults are the scenario's
//! ([`crate::scenario::Solver`]'s `Default`), whose validation gives the
//! ranges below.

use super::generalized_alpha::AlphaScheme;
use crate::scenario::{ScenarioError, Solver};

/// The solver's parameters (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverParams {
    /// The time integration (Newmark with `solver.newmark_gamma` >= 0.5 and
    /// `newmark_beta` >= (gamma + 1/2)^2 / 4, default 0.5 and 0.25;
    /// generalized-alpha or HHT from `solver.spectral_radius` in [0, 1] or
    /// [0.5, 1], default 0.8), its coefficients for the time step
    /// `solver.dt_s` ([`crate::Model::dt_s`]: > 0 and at most a twentieth of
    /// the wheel's period on its contact spring, default 5e-5 s).
    pub scheme: AlphaScheme,
    /// Newton tolerance on the contact forces (N): `solver.contact_tolerance`
    /// (in (0, 0.01)) times the static load of the heaviest wheel (at least
    /// 1 N).
    pub contact_tolerance_n: f64,
    /// Newton iterations per step at most: `solver.max_newton_iterations`,
    /// 1 to 10 000.
    pub max_newton_iterations: usize,
    /// A wheel penetrating the rail by more than this (m) ends the run as
    /// diverged: `solver.max_penetration_mm` (> 0) in metres.
    pub max_penetration_m: f64,
}

impl SolverParams {
    /// The parameters of `solver` for a vehicle whose heaviest wheel carries
    /// `static_wheel_load_n` (N); the error names the field.
    pub fn from_scenario(solver: &Solver, static_wheel_load_n: f64) -> Result<Self, ScenarioError> {
        Ok(Self {
            scheme: AlphaScheme::from_solver(solver, solver.dt_s)?,
            contact_tolerance_n: solver.contact_tolerance * static_wheel_load_n.max(1.0),
            max_newton_iterations: solver.max_newton_iterations,
            max_penetration_m: solver.max_penetration_mm * 1e-3,
        })
    }
}
