//! Parameter studies: one study file, many runs, each into its own MCAP log,
//! in parallel, resumable and shardable across a cluster scheduler.
//!
//! A [`Study`] is a base scenario and axes (dotted scenario keys with lists or
//! ranges of values); its [`Plan`] is the cartesian product of the axes (zip
//! groups vary together), each run named after its values; with `[sample]`
//! ([`Sample`]) it is also `n` samples drawn from distributions of keys (random,
//! Latin hypercube or Sobol), each with its own seeds. [`run_sweep`] runs
//! a [`Shard`] of the plan into a folder and keeps a [`Manifest`] of what
//! finished; [`merge_dirs`] joins the manifests of the shards.
//!
//! ```
//! use std::path::Path;
//! use railvti_sweep::{Plan, Shard, Study};
//!
//! let study = Study::from_toml(
//!     "[[axis]]\nkey = 'track.support.modulus_mpa'\nvalues = [10, 62.3, 200]\n\
//!      [[axis]]\nkey = 'vehicle.car.target_axle_load_t'\nvalues = [4, 20]\n",
//!     Path::new("study.toml"),
//!     Path::new("."),
//! )
//! .unwrap();
//! let plan = Plan::new(&study);
//! assert_eq!(plan.runs.len(), 6);
//! assert_eq!(plan.runs[3].name, "modulus_mpa=62.3__target_axle_load_t=20");
//! assert_eq!(plan.shard(Shard::new(1, 4).unwrap()).len(), 2); // runs 1 and 5
//! ```
//!
//! Running it (each run writes `runs/<name>.mcap`; `runs/manifest.csv` lists them):
//!
//! ```no_run
//! # use std::path::Path;
//! use railvti_sweep::{Study, SweepOptions, run_sweep};
//! let study = Study::from_path(Path::new("samples/studies/small.toml")).unwrap();
//! let report = run_sweep(&study, &SweepOptions::new("runs")).unwrap();
//! println!("{} ok, {} failed", report.ok, report.failed);
//! ```

pub mod batching;
pub mod error;
pub mod execute;
pub mod manifest;
pub mod merge;
pub mod plan;
pub mod progress;
pub mod range;
pub mod resume;
pub mod runner;
pub mod sample;
pub mod study;

pub use batching::Batching;
pub use error::SweepError;
pub use execute::execute;
pub use manifest::{Manifest, Row, RunState};
pub use merge::{MergeReport, merge_dirs};
pub use plan::{Plan, PlannedRun, Shard, shard_indices};
pub use progress::{ProgressSink, SweepProgress};
pub use runner::{SweepOptions, SweepReport, run_sweep};
pub use sample::{Method, Sample};
pub use study::{Axis, Study};
