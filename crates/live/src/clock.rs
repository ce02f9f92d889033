//! [`LiveClock`]: the simulated time the live view broadcasts (the server's
//! `time` capability). It only moves forward, and every broadcast goes out
//! under one lock, so that the tap (a new log time) and the server (a client
//! connecting) never send a client an older time after a newer one.

use std::sync::{Mutex, OnceLock, Weak};

use foxglove::WebSocketServerHandle;

/// The live view's clock: the latest log time broadcast, if any.
#[derive(Debug, Default)]
pub(crate) struct LiveClock {
    now_ns: Mutex<Option<u64>>,
    /// The server it broadcasts on, set once the server runs (its listener
    /// holds the clock, so the server is held weakly).
    server: OnceLock<Weak<WebSocketServerHandle>>,
}

impl LiveClock {
    /// Broadcasts on `server` from now on.
    pub(crate) fn serve(&self, server: Weak<WebSocketServerHandle>) {
        let _ = self.server.set(server);
    }

    fn broadcast(&self, t_ns: u64) {
        if let Some(server) = self.server.get().and_then(Weak::upgrade) {
            server.broadcast_time(t_ns);
        }
    }

    /// Whether the clock is not set or reads earlier than `log_time_ns`.
    pub(crate) fn is_before(&self, log_time_ns: u64) -> bool {
        self.now_ns
            .lock()
            .is_ok_and(|now| now.is_none_or(|t| t < log_time_ns))
    }

    /// Moves the clock to `log_time_ns` and broadcasts it if that is later
    /// than the clock (or the first time); returns whether it did. An
    /// earlier or equal time changes nothing.
    pub(crate) fn advance(&self, log_time_ns: u64) -> bool {
        let Ok(mut now) = self.now_ns.lock() else {
            return false;
        };
        if now.is_some_and(|t| t >= log_time_ns) {
            return false;
        }
        *now = Some(log_time_ns);
        self.broadcast(log_time_ns);
        true
    }

    /// Broadcasts the clock's time again (none before the first message):
    /// for a client that has just connected and has no time yet; the others
    /// get the time they already have.
    pub(crate) fn rebroadcast(&self) {
        if let Ok(now) = self.now_ns.lock()
            && let Some(t) = *now
        {
            self.broadcast(t);
        }
    }
}
