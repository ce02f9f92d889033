//! # railvti-core
//!
//! Vertical dynamic interaction of a rail vehicle and a continuous welded rail:
//! Hermite beam elements on continuous or discrete supports, a 10-DOF car (or
//! moving forces, a quarter car, a train), nonlinear Hertz contact, rail
//! irregularities and the thermal axial force through geometric stiffness,
//! integrated with Newmark's method.
//!
//! The layers, each depending only on those before it: [`scenario`] (the
//! TOML model, defaults and validation) -> [`model`] (the system in SI) ->
//! [`linalg`] and [`solver`] (statics, the coupled Newmark step, the time
//! loop) -> [`observer`] (the seam to whatever watches a run) and
//! [`summary`] (the peaks every run reports), [`envelope`] (the extremes
//! along the line) and [`impact`] (the wheel flats' impact peaks). Nothing here logs or analyzes.
//!
//! ```
//! use railvti_core::{Model, Scenario, SummaryObserver, simulate};
//! let mut s = Scenario::default();          // the paper baseline (Table 1, 160 km/h)
//! s.vehicle.end_m = s.vehicle.start_m + 0.5; // a short run for the example
//! let model = Model::build(&s).unwrap();
//! let mut peaks = SummaryObserver::new();
//! simulate(&model, &mut [&mut peaks], None).unwrap();
//! assert!(peaks.summary.max_rail_deflection_mm > 0.5);
//! ```

pub mod envelope;
pub mod impact;
pub mod linalg;
pub mod model;
pub mod observer;
pub mod outcome;
pub mod receptance;
pub mod scenario;
pub mod solver;
pub mod state;
pub mod summary;
pub mod text_file;
pub mod wheel_geometry;

pub use envelope::{EnvelopeObserver, LineEnvelope};
pub use impact::{Impact, ImpactWindows};
pub use model::Model;
pub use observer::{Observer, StepView};
pub use outcome::{RunOutcome, RunStatus};
pub use scenario::Scenario;
pub use solver::simulate;
pub use summary::{Summary, SummaryObserver};
