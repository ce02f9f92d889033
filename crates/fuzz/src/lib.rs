//! A seeded mutation fuzzer on the stable toolchain (no nightly, no
//! cargo-fuzz): real seed files ([`targets::Target::corpus`]) are mutated
//! ([`mutate`]) and handed to the project's readers ([`targets`]), each call
//! under `catch_unwind` ([`runner`]). `crates/fuzz/tests/tests.rs` runs every target for a
//! fixed budget in a child process (an allocation failure aborts, which no
//! `catch_unwind` catches) and replays `tests/fuzz-regressions/`. See
//! docs/fuzzing.md.

pub mod mutate;
pub mod runner;
pub mod targets;

pub use runner::{Budget, Limit, Report, fuzz};
pub use targets::{TARGETS, Target, target};
