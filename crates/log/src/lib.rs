//! MCAP logging: every channel of a run, with JSON Schemas from `schemas/`,
//! streamed as the run goes and safe against a crash.
//!
//! The logger is an [`Observer`](railvti_core::Observer) like any other; the solver
//! knows nothing of MCAP. Writing a run into memory and reading it back:
//!
//! ```
//! use std::io::Cursor;
//! use railvti_log::{LogOptions, McapObserver, ScenarioSource};
//! use railvti_core::{Model, Scenario, simulate};
//!
//! let mut s = Scenario::default();
//! s.vehicle.end_m = s.vehicle.start_m + 0.2;
//! let model = Model::build(&s).unwrap();
//! let mut log = McapObserver::new(Cursor::new(Vec::new()), "<memory>", &model, &ScenarioSource::default(), &LogOptions::default()).unwrap();
//! simulate(&model, &mut [&mut log], None).unwrap();
//! assert_eq!(log.summary().status, "complete");
//! let bytes = log.into_inner().unwrap().into_inner();
//! let contact = mcap::MessageStream::new(&bytes).unwrap()
//!     .filter_map(Result::ok)
//!     .filter(|m| m.channel.topic == railvti_log::schemas::WHEEL_RAIL)
//!     .count();
//! assert_eq!(contact, model.steps + 1); // step 0 (static) and every step
//! ```
//!
//! On disk, [`run_logged`] writes `run.mcap.partial` and renames it when the
//! run has finished, or leaves it by one policy ([`LoggedError`]); [`recover()`] rescues a killed run's `.partial`; [`read_info`]
//! and [`read_messages`] read logs back.

mod bounds;
mod capture;
pub mod channels;
pub mod degradation;
mod error;
mod file_channel;
mod logged_run;
mod mcap_records;
mod message_parts;
pub mod messages;
pub mod metadata;
mod numbers;
mod output;
mod output_settings;
mod parse;
pub mod peaks;
mod rates;
pub mod read;
pub mod receptance;
mod recover;
mod schedule;
pub mod schemas;
pub mod tables;
mod worker;
mod writer;

pub use channels::scene;
pub use error::{FileError, LogError};
pub use file_channel::FileChannel;
pub use logged_run::{
    BatchItem, LogTarget, LoggedError, LoggedRun, PartialLog, run_logged, run_logged_batch,
};
pub use metadata::ScenarioSource;
pub use output::{OutputFile, PARTIAL_SUFFIX, partial_path};
pub use output_settings::OutputSettings;
pub use rates::{Period, Rate};
pub use read::{LogInfo, LogStatus, read_info, read_messages, read_scenario};
pub use recover::{Recovery, check_input as check_recovery_input, recover};
pub use schedule::{Rates, Schedule};
pub use worker::{Interest, MessageTap};
pub use writer::{Compression, DiscardSink, LogOptions, McapObserver, channel_metadata};
