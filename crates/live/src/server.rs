//! The Foxglove WebSocket server of a live run: one channel per channel of the
//! log's registry, with the log's topic, schema, encoding and metadata, and
//! the run's metadata in the server info.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

use foxglove::websocket::{ChannelView, Client, ClientId, ServerListener};
use foxglove::{
    ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer,
    WebSocketServerHandle,
};
use railvti_core::Scenario;
use railvti_core::model::Model;
use railvti_log::OutputSettings;
use railvti_log::Schedule;
use railvti_log::channels::{CHANNELS, MESSAGE_ENCODING, SCHEMA_ENCODING};
use railvti_log::metadata::{self, ScenarioSource};

use crate::clock::LiveClock;

/// Where `--live` serves when given no address.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Messages a client may have waiting before the oldest are dropped (the SDK
/// drops, never blocks the run): about a second of the paper baseline's
/// channels at full rate.
pub const CLIENT_BACKLOG_MESSAGES: usize = 16_384;

/// Why the live view did not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// The server could not listen on the address.
    #[error("cannot serve the live view on {addr}: {message}")]
    Serve {
        /// The address asked for.
        addr: SocketAddr,
        /// What the server said.
        message: String,
    },
    /// A channel could not be registered.
    #[error("cannot advertise live channel {topic}: {message}")]
    Channel {
        /// Its topic.
        topic: &'static str,
        /// What the SDK said.
        message: String,
    },
    /// The scenario's `[output]` settings are not valid.
    #[error("invalid scenario: {0}")]
    Settings(#[from] railvti_core::scenario::ScenarioError),
}

/// Each channel's latest message (log time, JSON), for late subscribers.
pub(crate) type Latest = Arc<Mutex<Vec<Option<(u64, Vec<u8>)>>>>;

/// The clients that have subscribed to a channel, and a signal for each new one.
#[derive(Default)]
struct Subscribers {
    clients: Mutex<HashSet<ClientId>>,
    changed: Condvar,
}

/// A running live view.
pub struct LiveServer {
    handle: Arc<WebSocketServerHandle>,
    pub(crate) channels: Arc<[Arc<RawChannel>]>,
    pub(crate) latest: Latest,
    pub(crate) clock: Arc<LiveClock>,
    subscribers: Arc<Subscribers>,
    addr: SocketAddr,
    /// The channels' context: the server and the channels hold it weakly.
    _context: Arc<Context>,
    /// Keeps the server's tasks (one worker thread) alive.
    _runtime: tokio::runtime::Runtime,
}

impl std::fmt::Debug for LiveServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveServer")
            .field("addr", &self.addr)
            .finish_non_exhaustive()
    }
}

/// Sends a client that connects the clock's time (before the channels'
/// advertisements, so before anything it subscribes to), and a channel's
/// latest message as it subscribes, so that a client connecting late (or
/// after the last step) sees the current state at the current time.
struct SendLatest {
    channels: Arc<[Arc<RawChannel>]>,
    latest: Latest,
    clock: Arc<LiveClock>,
    subscribers: Arc<Subscribers>,
}

impl ServerListener for SendLatest {
    fn on_client_connect(&self) {
        // The SDK tells not which client: all get the time, the others again.
        self.clock.rebroadcast();
    }

    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        if let Ok(mut clients) = self.subscribers.clients.lock()
            && clients.insert(client.id())
        {
            self.subscribers.changed.notify_all();
        }
        let Some(i) = self.channels.iter().position(|c| c.id() == channel.id()) else {
            return;
        };
        let latest = self.latest.lock().ok().and_then(|l| l[i].clone());
        if let Some((log_time, json)) = latest {
            self.channels[i].log_with_meta_to_sink(
                &json,
                PartialMetadata::with_log_time(log_time),
                client.sink_id(),
            );
        }
    }
}

/// The run's metadata as the server info: every resolved parameter
/// (`railvti.scenario.<key>`, as the log's `railvti.scenario` record), the
/// resolved scenario (`scenario.resolved.toml`, as the log's attachment) and
/// what the run is (`railvti.run.*`). `scenario` is the model's with its
/// `[output]` resolved ([`OutputSettings::resolve`]).
pub fn server_info(
    model: &Model,
    scenario: &Scenario,
    source: &ScenarioSource,
) -> HashMap<String, String> {
    let mut info: HashMap<String, String> = metadata::scenario_metadata(scenario)
        .into_iter()
        .map(|(k, v)| (format!("{}.{k}", metadata::SCENARIO), v))
        .collect();
    info.insert(metadata::SCENARIO_RESOLVED.into(), scenario.to_toml());
    let run = |k: &str| format!("{}.{k}", metadata::RUN);
    info.insert(run("program"), "railvti".into());
    info.insert(run("version"), env!("CARGO_PKG_VERSION").into());
    info.insert(run("scenario_source"), source.source.clone());
    info.insert(run("scenario_overrides"), source.overrides.join(" "));
    info.insert(run("dofs"), model.dofs().to_string());
    info.insert(run("steps_planned"), model.steps.to_string());
    info.insert(run("solver.dt_s"), model.dt_s.to_string());
    info
}

impl LiveServer {
    /// Starts serving `model`'s channels on `addr` (port 0: any free port,
    /// see [`Self::addr`]).
    pub fn start(
        addr: SocketAddr,
        model: &Model,
        source: &ScenarioSource,
    ) -> Result<Self, LiveError> {
        let serve_err = |message: String| LiveError::Serve { addr, message };
        let mut scenario = model.scenario.clone();
        let output = OutputSettings::resolve(&mut scenario, &source.source)?;
        let info = server_info(model, &scenario, source);
        // One worker thread: the run keeps the other cores.
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("railvti-live")
            .enable_all()
            .build()
            .map_err(|e| serve_err(e.to_string()))?;
        let context = Context::new();
        let schedule = Schedule::new(&output, model.dt_s);
        let channels: Arc<[Arc<RawChannel>]> = CHANNELS
            .iter()
            .zip(&schedule.periods)
            .map(|(c, period)| {
                ChannelBuilder::new(c.topic)
                    .context(&context)
                    .schema(Schema::new(
                        c.schema_name,
                        SCHEMA_ENCODING,
                        c.schema_text().into_bytes(),
                    ))
                    .message_encoding(MESSAGE_ENCODING)
                    .metadata(railvti_log::channel_metadata(*period, model.dt_s))
                    .build_raw()
                    .map_err(|e| LiveError::Channel {
                        topic: c.topic,
                        message: e.to_string(),
                    })
            })
            .collect::<Result<_, _>>()?;
        let latest: Latest = Arc::new(Mutex::new(vec![None; CHANNELS.len()]));
        let subscribers = Arc::new(Subscribers::default());
        let clock = Arc::new(LiveClock::default());
        let handle = WebSocketServer::new()
            .context(&context)
            .tokio_runtime(runtime.handle())
            .name("railvti")
            .bind(addr.ip().to_string(), addr.port())
            .capabilities([foxglove::websocket::Capability::Time])
            .server_info(info)
            .message_backlog_size(CLIENT_BACKLOG_MESSAGES)
            .listener(Arc::new(SendLatest {
                channels: Arc::clone(&channels),
                latest: Arc::clone(&latest),
                clock: Arc::clone(&clock),
                subscribers: Arc::clone(&subscribers),
            }))
            .start_blocking()
            .map_err(|e| serve_err(e.to_string()))?;
        let bound = SocketAddr::new(addr.ip(), handle.port());
        let handle = Arc::new(handle);
        clock.serve(Arc::downgrade(&handle));
        Ok(Self {
            handle,
            channels,
            latest,
            clock,
            subscribers,
            addr: bound,
            _context: context,
            _runtime: runtime,
        })
    }

    /// The address served (with the port chosen when asked for port 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.handle.client_count()
    }

    /// Waits until `clients` clients have subscribed to a channel (those that
    /// subscribed to any channel since the start count, connected or not), or
    /// until `stop` is set; returns whether they did. `--live-wait N` calls it
    /// before the first step, so that a viewer opened first sees the run from
    /// its start (what it subscribes to later gets the channel's latest
    /// message on subscription).
    pub fn wait_for_subscribers(&self, clients: usize, stop: &AtomicBool) -> bool {
        let Ok(mut seen) = self.subscribers.clients.lock() else {
            return false;
        };
        while seen.len() < clients {
            if stop.load(Ordering::Relaxed) {
                return false;
            }
            // Slices of 50 ms so that a stop request is seen quickly.
            match self
                .subscribers
                .changed
                .wait_timeout(seen, Duration::from_millis(50))
            {
                Ok((guard, _)) => seen = guard,
                Err(_) => return false,
            }
        }
        true
    }

    /// The run's channel metadata as served (topic, then key -> value).
    pub fn channel_metadata(&self) -> BTreeMap<String, BTreeMap<String, String>> {
        self.channels
            .iter()
            .map(|c| (c.topic().to_string(), c.metadata().clone()))
            .collect()
    }

    /// Stops serving: clients are disconnected.
    pub fn stop(self) {
        let Self { handle, .. } = self;
        if let Ok(handle) = Arc::try_unwrap(handle) {
            handle.stop().detach_all();
        }
    }
}
