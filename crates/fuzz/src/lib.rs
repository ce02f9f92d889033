//! A seeded mutation fuzzer on the stable toolchain (no nightly, no
//! cargo-fuzz): real seed files ([`targets::Target::corpus`]) are mutated
//! ([`mutate`]) and handed to the project's readers ([`targets`]), each call
//! under `catch_unwind` ([`runner`]). `crates/fuzz/tests/tests.rs` runs every target for a
//! fixed budget in a child process (an allocation failure aborts, which no
//! `catch_unwind` catches) and replays `tests/fuzz-regressions/`. See
//! docs/fuzzing.md.
//!
//! Twenty mutated scenario files, the same twenty on every machine:
//!
//! ```
//! use railvti_fuzz::{Budget, Limit, fuzz, target};
//! let work = std::env::temp_dir().join(format!("railvti-fuzz-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&work).unwrap();
//! let budget = Budget { limit: Limit::Executions(20), seed: 7 };
//! let report = fuzz(target("scenario").unwrap(), budget, &work);
//! assert_eq!((report.executions, report.crashes.len()), (20, 0));
//! # std::fs::remove_dir_all(&work).ok();
//! ```

pub mod mutate;
pub mod runner;
pub mod targets;

pub use runner::{Budget, Limit, Report, fuzz};
pub use targets::{TARGETS, Target, target};
