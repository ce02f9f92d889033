//! `railvti analyze degradation DIR`: a degradation loop's folder (written
//! by `railvti degrade`, see `railvti_degrade`) as tables and plots.
//!
//! - [`read_loop`]: the records of `DIR/degradation.jsonl` (a cut last line
//!   skipped, anything else malformed refused naming the line);
//! - [`profile_table`]: `settlement_profile`, the settlement along the line
//!   at chosen tonnages, interpolated linearly in MGT between records;
//! - [`growth_table`] and [`steps_table`]: `growth` per record and sleeper,
//!   `steps` per record;
//! - [`level_std`]: `level_std`, the settled level's standard deviation per
//!   window and step, from `DIR/steps/NNNN/level.csv`;
//! - [`summary`], [`plot_profiles`] and [`plot_growth`].

mod growth;
mod level;
mod plot;
mod profile;
mod records;
mod summary;

pub use growth::{
    growth_table, hanging_sleepers, max_settlement, mean_settlement, peak_force_kn, steps_table,
};
pub use level::{
    DEFAULT_WINDOW_M, LEVEL_FILE, Level, LevelStd, MAX_LEVEL_BYTES, level_std, parse_level,
    read_level, window_stds, windows,
};
pub use plot::{GROWTH_SLEEPERS, most_settled, plot_growth, plot_profiles};
pub use profile::{DEFAULT_PROFILES, Profile, default_mgts, profile_at, profile_table};
pub use records::{
    DegradationLoop, MAX_RECORD_LINE_BYTES, MAX_RECORDS_BYTES, RECORDS_FILE, read_loop,
};
pub use summary::{Summary, summary};
