//! railvti's criterion benchmarks (`benches/`), in a package of their own
//! outside the workspace's default members, so that `cargo test --release`
//! builds no criterion and compiles every dependency with the same features
//! as `cargo build --release` (one polars build serves both).
//!
//! Run them from the workspace root: `cargo bench -p railvti-bench --bench solver`
//! (also `factorization`, `sweep`, `logging`, `analyze`, `json`).
