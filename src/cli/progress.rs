//! Progress of one long `simulate` run: an indicatif bar on stderr (chainage
//! reached, simulated time of the total, speed against real time, time left).
//!
//! It is drawn only when stderr is a terminal and `--quiet` is not given, and
//! only once the run has lasted [`SHOW_AFTER`] of wall time, so short runs and
//! runs whose stderr is a file or a pipe print exactly what they printed
//! before. The observer is called every time step: it reads the clock only
//! every [`CHECK_EVERY`] steps and redraws at most every [`REDRAW_EVERY`]. The
//! bar is cleared when the run ends, whatever the status (complete,
//! interrupted by SIGINT, diverged) and also when it is dropped (an observer
//! error), so the summary and the messages that follow print cleanly.
//!
//! The decisions and the text are in [`Tracker`], which takes the time as an
//! argument, so the unit tests run it on a fixed clock without a terminal.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressFinish, ProgressStyle};
use railvti::{Model, RunOutcome};
use railvti::{Observer, ObserverError, StepView};

/// Wall time after which the bar appears (shorter runs print nothing); the
/// environment variable [`SHOW_AFTER_VAR`] sets another (seconds, 0: at once).
pub const SHOW_AFTER: Duration = Duration::from_secs(2);
/// `RAILVTI_PROGRESS_AFTER_S`: seconds of wall time before the bar appears.
pub const SHOW_AFTER_VAR: &str = "RAILVTI_PROGRESS_AFTER_S";
/// The clock is read only at every this many steps.
pub const CHECK_EVERY: usize = 32;
/// The bar is redrawn at most this often.
pub const REDRAW_EVERY: Duration = Duration::from_millis(100);

/// The bar to draw after a step.
#[derive(Debug, PartialEq)]
pub struct Update {
    /// Steps done (the bar's position; its length is the run's steps).
    pub step: usize,
    /// The text beside the bar.
    pub text: String,
}

/// When to draw and what: the progress of a run, on a clock it is given.
#[derive(Debug)]
pub struct Tracker {
    end_m: f64,
    total_t_s: f64,
    /// Clock reading at step 0 (after the static start): the time loop's start.
    loop_start: Option<Duration>,
    last_draw: Option<Duration>,
    show_after: Duration,
}

impl Tracker {
    /// The progress of `model`'s run.
    pub fn new(model: &Model) -> Self {
        Self::with_totals(model.end_m, model.steps as f64 * model.dt_s)
    }

    /// A run whose leading wheel ends at `end_m` after `total_t_s` simulated.
    pub fn with_totals(end_m: f64, total_t_s: f64) -> Self {
        Self {
            end_m,
            total_t_s,
            loop_start: None,
            last_draw: None,
            show_after: SHOW_AFTER,
        }
    }

    /// After `step` (simulated time `t_s`, leading wheel at `front_x_m`):
    /// what to draw, if anything. `now` is the wall time since the run began;
    /// it is called at step 0 and at every [`CHECK_EVERY`]th step only.
    pub fn on_step(
        &mut self,
        step: usize,
        t_s: f64,
        front_x_m: f64,
        now: impl FnOnce() -> Duration,
    ) -> Option<Update> {
        if step == 0 {
            self.loop_start = Some(now());
            return None;
        }
        if !step.is_multiple_of(CHECK_EVERY) {
            return None;
        }
        let now = now();
        if now < self.show_after {
            return None;
        }
        if self
            .last_draw
            .is_some_and(|last| now.saturating_sub(last) < REDRAW_EVERY)
        {
            return None;
        }
        self.last_draw = Some(now);
        let loop_wall = now.saturating_sub(self.loop_start.unwrap_or_default());
        Some(Update {
            step,
            text: self.text(front_x_m, t_s, loop_wall),
        })
    }

    /// `1.234/10.000 km  12.40/225.00 s  12.3x real time  3m 05s left`: the
    /// chainage reached of the last (in km when the run ends at or beyond 1 km),
    /// the simulated time of the total, simulated seconds per wall second of
    /// the time loop, and the time left at that speed.
    pub fn text(&self, front_x_m: f64, t_s: f64, loop_wall: Duration) -> String {
        let chainage = if self.end_m.abs() >= 1000.0 {
            format!("{:.3}/{:.3} km", front_x_m / 1e3, self.end_m / 1e3)
        } else {
            format!("{:.1}/{:.1} m", front_x_m, self.end_m)
        };
        let wall = loop_wall.as_secs_f64();
        let (speed, left) = if wall > 0.0 && t_s > 0.0 {
            let rate = t_s / wall;
            let left = (self.total_t_s - t_s).max(0.0) / rate;
            (
                format!("{}x real time", three_digits(rate)),
                format!("{} left", duration(left)),
            )
        } else {
            ("-x real time".to_string(), "- left".to_string())
        };
        format!(
            "{chainage}  {t_s:.2}/{:.2} s  {speed}  {left}",
            self.total_t_s
        )
    }
}

/// A speed with about three significant digits (`0.123`, `1.23`, `12.3`, `123`).
fn three_digits(x: f64) -> String {
    if x >= 99.95 {
        format!("{x:.0}")
    } else if x >= 9.995 {
        format!("{x:.1}")
    } else if x >= 0.9995 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    }
}

/// `45s`, `3m 05s`, `1h 02m 03s` (rounded to the second).
fn duration(s: f64) -> String {
    let s = s.round() as u64;
    let (h, m, s) = (s / 3600, s / 60 % 60, s % 60);
    if h > 0 {
        format!("{h}h {m:02}m {s:02}s")
    } else if m > 0 {
        format!("{m}m {s:02}s")
    } else {
        format!("{s}s")
    }
}

/// [`SHOW_AFTER`], or the seconds [`SHOW_AFTER_VAR`] gives (a value that is
/// not a finite number >= 0 is ignored).
fn show_after() -> Duration {
    std::env::var(SHOW_AFTER_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
        .unwrap_or(SHOW_AFTER)
}

/// The observer drawing the bar of one run on stderr.
pub struct ProgressObserver {
    tracker: Tracker,
    started: Instant,
    steps: usize,
    bar: Option<ProgressBar>,
}

impl ProgressObserver {
    /// The observer for `model`'s run if stderr is a terminal and not `quiet`;
    /// `None` otherwise (then nothing is added to the run at all).
    pub fn detect(model: &Model, quiet: bool) -> Option<Self> {
        (!quiet && std::io::stderr().is_terminal()).then(|| Self {
            tracker: Tracker {
                show_after: show_after(),
                ..Tracker::new(model)
            },
            started: Instant::now(),
            steps: model.steps,
            bar: None,
        })
    }

    fn draw(&mut self, update: Update) {
        let steps = self.steps as u64;
        let bar = self.bar.get_or_insert_with(|| {
            let style = ProgressStyle::with_template("[{bar:16.cyan/blue}] {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> ");
            ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr())
                .with_style(style)
                .with_finish(ProgressFinish::AndClear)
        });
        bar.set_message(update.text);
        bar.set_position(update.step as u64);
    }
}

impl Observer for ProgressObserver {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        let started = self.started;
        if let Some(update) = self
            .tracker
            .on_step(view.step, view.t_s, view.front_x_m, || started.elapsed())
        {
            self.draw(update);
        }
        Ok(())
    }

    fn finish(&mut self, _model: &Model, _outcome: &RunOutcome) -> Result<(), ObserverError> {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(ms: u64) -> Duration {
        Duration::from_millis(ms)
    }

    #[test]
    fn text_shows_chainage_simulated_time_speed_and_time_left() {
        // A 10 km line: 225 s simulated; 12 s of it in 1 s of wall time.
        let t = Tracker::with_totals(10_000.0, 225.0);
        assert_eq!(
            t.text(1234.4, 12.0, ms(1000)),
            "1.234/10.000 km  12.00/225.00 s  12.0x real time  18s left"
        );
        // 10 s simulated in 80 s: 0.125x, 215 s left at that speed is 28m 40s.
        assert_eq!(
            t.text(500.0, 10.0, ms(80_000)),
            "0.500/10.000 km  10.00/225.00 s  0.125x real time  28m 40s left"
        );
        // Hours, and a short track in metres.
        let short = Tracker::with_totals(64.5, 100.0);
        assert_eq!(
            short.text(30.26, 1.0, ms(40_000)),
            "30.3/64.5 m  1.00/100.00 s  0.025x real time  1h 06m 00s left"
        );
        assert_eq!(
            short.text(30.0, 50.0, ms(400)),
            "30.0/64.5 m  50.00/100.00 s  125x real time  0s left"
        );
        // Nothing simulated yet: no speed, no estimate.
        assert_eq!(
            short.text(25.0, 0.0, ms(0)),
            "25.0/64.5 m  0.00/100.00 s  -x real time  - left"
        );
    }

    #[test]
    fn shows_only_after_two_seconds_and_reads_the_clock_every_n_steps() {
        let mut t = Tracker::with_totals(10_000.0, 225.0);
        // The time loop starts 0.5 s after the run (the static start).
        assert_eq!(t.on_step(0, 0.0, 0.0, || ms(500)), None);
        // Between checks the clock is not read at all.
        for step in 1..CHECK_EVERY {
            let none = t.on_step(step, 0.0, 0.0, || panic!("clock read at step {step}"));
            assert_eq!(none, None);
        }
        // Before 2 s of wall time: nothing.
        assert_eq!(t.on_step(CHECK_EVERY, 1.0, 44.4, || ms(1999)), None);
        // At 2.5 s: 15 s simulated in 2 s of time loop, 7.5x, 28 s left.
        let u = t
            .on_step(2 * CHECK_EVERY, 15.0, 666.7, || ms(2500))
            .unwrap();
        assert_eq!(u.step, 2 * CHECK_EVERY);
        assert_eq!(
            u.text,
            "0.667/10.000 km  15.00/225.00 s  7.50x real time  28s left"
        );
        // Redrawn at most every 100 ms.
        assert_eq!(t.on_step(3 * CHECK_EVERY, 15.1, 671.1, || ms(2599)), None);
        assert!(
            t.on_step(4 * CHECK_EVERY, 15.1, 671.1, || ms(2600))
                .is_some()
        );
    }
}
