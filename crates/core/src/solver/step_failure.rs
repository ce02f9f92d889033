//! Why a time step failed: the run then ends as diverged, naming it.

/// Why a step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// Newton on the contact forces did not converge.
    Newton {
        /// Iterations used.
        iterations: usize,
        /// Remaining force residual.
        residual_n: f64,
    },
    /// A value became NaN or infinite.
    NonFinite(&'static str),
    /// A wheel penetrated the rail beyond the limit.
    Penetration {
        /// Wheel name.
        wheel: String,
        /// Penetration reached.
        penetration_m: f64,
    },
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Newton {
                iterations,
                residual_n,
            } => write!(
                f,
                "the contact Newton iteration did not converge in {iterations} iterations (residual {residual_n:.3e} N)"
            ),
            Self::NonFinite(what) => write!(f, "{what} became NaN or infinite"),
            Self::Penetration {
                wheel,
                penetration_m,
            } => write!(
                f,
                "runaway penetration: {wheel} penetrates the rail by {:.3} mm (limit solver.max_penetration_mm)",
                penetration_m * 1e3
            ),
        }
    }
}
