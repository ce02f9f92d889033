//! [`LiveTap`]: the log writer's [`MessageTap`] for the live view. It gets
//! each message as the file gets it, sends it to the clients subscribed to its
//! channel, keeps it as the channel's latest, and broadcasts the simulated time (the server has
//! the `time` capability, so the Foxglove app's clock follows the run).

use std::sync::Arc;
use std::time::{Duration, Instant};

use foxglove::{PartialMetadata, RawChannel, WebSocketServerHandle};
use railvti_log::Interest;
use railvti_log::MessageTap;

use crate::server::{Latest, LiveServer};

/// Shortest wall time between two broadcasts of the simulated time.
const TIME_BROADCAST_EVERY: Duration = Duration::from_millis(20);

/// The live view's end of the log writer.
pub struct LiveTap {
    handle: Arc<WebSocketServerHandle>,
    channels: Arc<[Arc<RawChannel>]>,
    latest: Latest,
    /// Wall time of the last time broadcast, and the time broadcast.
    last_broadcast: Option<(Instant, u64)>,
}

impl std::fmt::Debug for LiveTap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveTap").finish_non_exhaustive()
    }
}

impl LiveTap {
    /// The tap of `server`.
    pub fn new(server: &LiveServer) -> Self {
        Self {
            handle: Arc::clone(&server.handle),
            channels: Arc::clone(&server.channels),
            latest: Arc::clone(&server.latest),
            last_broadcast: None,
        }
    }

    fn keep_latest(&self, channel: usize, log_time_ns: u64, json: &[u8]) {
        if let Ok(mut latest) = self.latest.lock() {
            match &mut latest[channel] {
                Some((t, bytes)) => {
                    *t = log_time_ns;
                    bytes.clear();
                    bytes.extend_from_slice(json);
                }
                slot => *slot = Some((log_time_ns, json.to_vec())),
            }
        }
    }

    fn broadcast_time(&mut self, log_time_ns: u64, force: bool) {
        let due = match self.last_broadcast {
            None => true,
            Some((at, t)) => t != log_time_ns && (force || at.elapsed() >= TIME_BROADCAST_EVERY),
        };
        if due {
            self.handle.broadcast_time(log_time_ns);
            self.last_broadcast = Some((Instant::now(), log_time_ns));
        }
    }
}

impl MessageTap for LiveTap {
    fn message(&mut self, channel: usize, log_time_ns: u64, json: &[u8]) {
        self.keep_latest(channel, log_time_ns, json);
        if let Some(c) = self.channels.get(channel) {
            c.log_with_meta(json, PartialMetadata::with_log_time(log_time_ns));
        }
        self.broadcast_time(log_time_ns, false);
    }

    fn latest(&mut self, channel: usize, log_time_ns: u64, json: &[u8]) {
        self.keep_latest(channel, log_time_ns, json);
        self.broadcast_time(log_time_ns, true);
    }

    fn interest(&self) -> Arc<Interest> {
        let channels = Arc::clone(&self.channels);
        Arc::new(move |i| channels.get(i).is_some_and(|c| c.has_sinks()))
    }
}
