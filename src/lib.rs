//! # railvti
//!
//! The facade over railvti's crates, for the command line, the top-level
//! tests and the benchmarks: the physics ([`railvti_core`], re-exported at
//! the top), [`log`] (MCAP), [`analyze`] (polars), [`sweep`],
//! [`degrade`] (the degradation loop), [`calibrate`] (fitting the track to a measurement) and [`reproduce`]. See docs/architecture.md ("Design") for what each crate owns.
//!
//! ```
//! use railvti::{Model, Scenario, SummaryObserver, simulate};
//! let mut s = Scenario::default();          // the paper baseline (Table 1, 160 km/h)
//! s.vehicle.end_m = s.vehicle.start_m + 0.5; // a short run for the example
//! let model = Model::build(&s).unwrap();
//! let mut peaks = SummaryObserver::new();
//! simulate(&model, &mut [&mut peaks], None).unwrap();
//! assert!(peaks.summary.max_rail_deflection_mm > 0.5);
//! ```

pub use railvti_analyze as analyze;
pub use railvti_calibrate as calibrate;
pub use railvti_core::*;
pub use railvti_degrade as degrade;
pub use railvti_live as live;
pub use railvti_log as log;
pub use railvti_reproduce as reproduce;
pub use railvti_sweep as sweep;
