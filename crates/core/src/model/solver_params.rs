//! What the solver runs on besides the system, in SI units, built once with
//! the model from the scenario's `[solver]` table
//! ([`SolverParams::from_scenario`]): the Newton tolerance and limit and the
//! penetration that ends a run as diverged. The integration scheme's
//! coefficients are the integrator's, built when it is set up
//! (`solver::generalized_alpha::AlphaScheme`). The step never reads the
//! scenario's user units. The defaults are the scenario's
//! ([`crate::scenario::Solver`]'s `Default`), whose validation gives the
//! ranges below.

use crate::scenario::Solver;

/// The solver's parameters (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverParams {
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
    /// The parameters of a validated `solver` for a vehicle whose heaviest
    /// wheel carries `static_wheel_load_n` (N).
    pub fn from_scenario(solver: &Solver, static_wheel_load_n: f64) -> Self {
        Self {
            contact_tolerance_n: solver.contact_tolerance * static_wheel_load_n.max(1.0),
            max_newton_iterations: solver.max_newton_iterations,
            max_penetration_m: solver.max_penetration_mm * 1e-3,
        }
    }
}
