//! The live view of a run (`railvti simulate --live`): the log's channels,
//! served over the Foxglove WebSocket protocol while the run computes them.
//!
//! [`LiveServer`] starts the official Foxglove SDK's WebSocket server before
//! the first step and advertises every channel of the log's registry
//! ([`railvti_log::channels::CHANNELS`]) with the same topic, JSON schema,
//! encoding and channel metadata as the MCAP file; the run's metadata (the
//! `railvti.scenario` and `railvti.run` records and the resolved scenario)
//! travels in the server info. [`LiveTap`] is the log writer's
//! [`MessageTap`](railvti_log::MessageTap): it gets the very bytes the file
//! gets, forwards them to the subscribed clients, keeps each channel's latest
//! message for a client that subscribes later and moves the live clock (the
//! simulated time the server broadcasts, only ever forward) at each new log
//! time. [`Pacer`], an observer, paces the run when asked (`--live-rate`).
//!
//! Serving a short run on any free port (a Foxglove client would connect to
//! `ws://` and [`LiveServer::addr`] and subscribe to the log's topics):
//!
//! ```
//! use railvti_core::{Model, Scenario, simulate};
//! use railvti_live::{LiveServer, LiveTap};
//! use railvti_log::{DiscardSink, LogOptions, McapObserver, ScenarioSource};
//!
//! let mut s = Scenario::default();
//! s.vehicle.end_m = s.vehicle.start_m + 0.05;
//! let model = Model::build(&s).unwrap();
//! let source = ScenarioSource::default();
//! let server = LiveServer::start("127.0.0.1:0".parse().unwrap(), &model, &source).unwrap();
//! assert_ne!(server.addr().port(), 0);
//! let tap = Box::new(LiveTap::new(&server));
//! let mut log = McapObserver::with_tap(
//!     DiscardSink::default(), "<live view>", &model, &source, &LogOptions::default(), tap, false,
//! )
//! .unwrap();
//! simulate(&model, &mut [&mut log], None).unwrap();
//! assert_eq!(log.summary().status, "complete");
//! assert_eq!(server.clients(), 0);
//! server.stop();
//! ```

mod clock;
pub mod pacing;
pub mod server;
pub mod tap;

pub use pacing::Pacer;
pub use server::{DEFAULT_ADDR, LiveError, LiveServer};
pub use tap::LiveTap;
