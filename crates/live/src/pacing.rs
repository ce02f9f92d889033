//! `--live-rate R`: the simulated clock runs at R times real time, so that a
//! person can watch (1.0 = real time). Without it the run goes as fast as the
//! solver does. The [`Pacer`] is an observer on the simulation's thread, so
//! the run is paced whether a client is connected or not, and the log writer
//! gets (and serves) each step's messages when the step is due.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use railvti_core::{Observer, ObserverError, StepView};
use railvti_log::messages::time_ns;

/// Where a [`Pacer`] reads the time and waits: the wall clock, or a test's.
pub trait Clock: std::fmt::Debug + Send {
    /// Now.
    fn now(&mut self) -> Instant;
    /// Waits for `d`.
    fn sleep(&mut self, d: Duration);
}

/// The wall clock: [`Instant::now`] and [`std::thread::sleep`].
#[derive(Debug, Default)]
pub struct WallClock;

impl Clock for WallClock {
    fn now(&mut self) -> Instant {
        Instant::now()
    }
    fn sleep(&mut self, d: Duration) {
        std::thread::sleep(d);
    }
}

/// Holds each step back until its simulated time is due in wall time.
#[derive(Debug)]
pub struct Pacer<C: Clock = WallClock> {
    /// Simulated seconds per wall second.
    rate: f64,
    /// Wall time and log time (ns) of the first message.
    start: Option<(Instant, u64)>,
    /// Set by SIGINT/SIGTERM: stop holding back, the run is ending.
    stop: Arc<AtomicBool>,
    clock: C,
}

/// Longest single sleep, so that a stop request is seen quickly.
const SLEEP_SLICE: Duration = Duration::from_millis(50);

impl Pacer {
    /// A pacer at `rate` (finite, > 0) times real time, given up once `stop` is set.
    pub fn new(rate: f64, stop: Arc<AtomicBool>) -> Self {
        Self::with_clock(rate, stop, WallClock)
    }
}

impl<C: Clock> Pacer<C> {
    /// A pacer on `clock`.
    pub fn with_clock(rate: f64, stop: Arc<AtomicBool>, clock: C) -> Self {
        Self {
            rate,
            start: None,
            stop,
            clock,
        }
    }

    /// The wall time after the first message at which `log_time_ns` is due.
    pub fn due_after(&self, first_ns: u64, log_time_ns: u64) -> Duration {
        let sim_s = log_time_ns.saturating_sub(first_ns) as f64 * 1e-9;
        Duration::try_from_secs_f64(sim_s / self.rate).unwrap_or(Duration::MAX)
    }

    /// Sleeps until the step at `log_time_ns` is due (at once for the first).
    pub fn wait_for(&mut self, log_time_ns: u64) {
        let now = self.clock.now();
        let (wall0, first) = *self.start.get_or_insert((now, log_time_ns));
        let due = wall0.checked_add(self.due_after(first, log_time_ns));
        loop {
            if self.stop.load(Ordering::Relaxed) {
                return;
            }
            let now = self.clock.now();
            let left = due.map_or(SLEEP_SLICE, |due| due.saturating_duration_since(now));
            if left.is_zero() {
                return;
            }
            self.clock.sleep(left.min(SLEEP_SLICE));
        }
    }
}

impl<C: Clock> Observer for Pacer<C> {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        self.wait_for(time_ns(view.t_s));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clock that only moves when slept on, and counts the sleeps; it can
    /// set a stop flag after a number of sleeps.
    #[derive(Debug)]
    struct TestClock {
        now: Instant,
        slept: Vec<Duration>,
        stop_after: Option<(usize, Arc<AtomicBool>)>,
    }

    impl Clock for TestClock {
        fn now(&mut self) -> Instant {
            self.now
        }
        fn sleep(&mut self, d: Duration) {
            self.now += d;
            self.slept.push(d);
            if let Some((n, stop)) = &self.stop_after
                && self.slept.len() >= *n
            {
                stop.store(true, Ordering::Relaxed);
            }
        }
    }

    fn clock(stop_after: Option<(usize, Arc<AtomicBool>)>) -> TestClock {
        TestClock {
            now: Instant::now(),
            slept: Vec::new(),
            stop_after,
        }
    }

    #[test]
    fn messages_are_held_until_their_simulated_time_is_due() {
        let mut p = Pacer::with_clock(0.5, Arc::new(AtomicBool::new(false)), clock(None));
        assert_eq!(
            p.due_after(10, 10 + 100_000_000),
            Duration::from_millis(200)
        );
        p.wait_for(1_000);
        assert!(p.clock.slept.is_empty(), "the first message goes at once");
        p.wait_for(1_000 + 30_000_000); // 30 ms simulated = 60 ms wall
        assert_eq!(
            p.clock.slept,
            [Duration::from_millis(50), Duration::from_millis(10)],
            "in slices of at most 50 ms"
        );
        p.wait_for(1_000 + 30_000_000); // due already
        assert_eq!(p.clock.slept.len(), 2);
    }

    #[test]
    fn a_stop_request_ends_the_wait() {
        let stop = Arc::new(AtomicBool::new(false));
        let mut p = Pacer::with_clock(1e-6, Arc::clone(&stop), clock(Some((3, stop.clone()))));
        p.wait_for(0);
        p.wait_for(1_000_000_000); // 1 s simulated = 11.6 days wall
        assert_eq!(
            p.clock.slept.len(),
            3,
            "the wait ends at the slice after the stop"
        );
        assert!(stop.load(Ordering::Relaxed));
    }
}
