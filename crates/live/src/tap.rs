//! [`LiveTap`]: the log writer's [`MessageTap`] for the live view. It gets
//! each message as the file gets it, keeps it as the channel's latest, moves
//! the live clock forward at each new log time and sends the message to the
//! clients subscribed to its channel.
//!
//! The Foxglove app stamps each message with the last time it received (its
//! clock), so a message must reach a client after the time of its log time.
//! The SDK's server queues times and messages apart (a control and a data
//! queue per client) and sends from whichever is ready, so the messages of
//! one log time are held until the first message of the next: the time of a
//! step goes out a step before its messages, and one of the next step can at
//! most pass them (then they are stamped a step late, never early).

use std::sync::Arc;

use foxglove::{PartialMetadata, RawChannel};
use railvti_log::Interest;
use railvti_log::MessageTap;

use crate::clock::LiveClock;
use crate::server::{Latest, LiveServer};

/// A message held until the time after its own has been broadcast.
struct Held {
    channel: usize,
    log_time_ns: u64,
    json: Vec<u8>,
}

/// The live view's end of the log writer.
pub struct LiveTap {
    channels: Arc<[Arc<RawChannel>]>,
    latest: Latest,
    clock: Arc<LiveClock>,
    /// The messages of the clock's time, for the subscribed channels.
    held: Vec<Held>,
    /// Buffers of messages sent, for reuse.
    spare: Vec<Vec<u8>>,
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
            channels: Arc::clone(&server.channels),
            latest: Arc::clone(&server.latest),
            clock: Arc::clone(&server.clock),
            held: Vec::new(),
            spare: Vec::new(),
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

    /// Sends the held messages to their subscribers.
    fn send_held(&mut self) {
        for held in self.held.drain(..) {
            if let Some(c) = self.channels.get(held.channel) {
                c.log_with_meta(&held.json, PartialMetadata::with_log_time(held.log_time_ns));
            }
            self.spare.push(held.json);
        }
    }
}

impl MessageTap for LiveTap {
    fn message(&mut self, channel: usize, log_time_ns: u64, json: &[u8]) {
        self.keep_latest(channel, log_time_ns, json);
        if self.clock.is_before(log_time_ns) {
            // the held messages' time went out a log time ago; theirs first,
            // then the new time
            self.send_held();
            self.clock.advance(log_time_ns);
        }
        if self.channels.get(channel).is_some_and(|c| c.has_sinks()) {
            let mut bytes = self.spare.pop().unwrap_or_default();
            bytes.clear();
            bytes.extend_from_slice(json);
            self.held.push(Held {
                channel,
                log_time_ns,
                json: bytes,
            });
        }
    }

    /// Keeps the message for late subscribers; the clock stays where it is
    /// (the run's last log time), never moved back to the channel's.
    fn latest(&mut self, channel: usize, log_time_ns: u64, json: &[u8]) {
        self.send_held();
        self.keep_latest(channel, log_time_ns, json);
    }

    fn interest(&self) -> Arc<Interest> {
        let channels = Arc::clone(&self.channels);
        Arc::new(move |i| channels.get(i).is_some_and(|c| c.has_sinks()))
    }
}

impl Drop for LiveTap {
    /// A run that ends without `latest` (an error) still sends what it holds.
    fn drop(&mut self) {
        self.send_held();
    }
}
