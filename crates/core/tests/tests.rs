//! The core crate's integration tests: one binary (`autotests = false`), one
//! module per concern, the shared helpers in `common`. This is the physics
//! validation: closed forms, published results and convergence checks, run by
//! `cargo test --release -p railvti-core` without building the log, the
//! analysis or polars.

mod common;

mod batch;
mod cycle_amplitudes;
mod decay_rate;
mod defects;
mod envelope;
mod flat_impacts;
mod generalized_alpha;
mod hanging_sleeper_literature;
mod nonuniform;
mod random_fields;
mod receptance;
mod seams;
mod settled_track;
mod settlement;
mod subnormals;
mod timoshenko;
mod track_spectra;
mod validation;
mod vehicle_presets;
mod wheel_filter;
mod wheel_flat;
mod window;
