//! Turns a [`StepView`] into batched messages: for every channel of
//! [`CHANNELS`] that is due at the step (its [`Schedule`]), its message is
//! refilled (no allocation), its numbers are appended to the batch and it is
//! offered to the live peaks. Each message is built once for the model
//! (names, positions, array lengths) by its channel's source.
//!
//! Within a step, the channels counted in steps (and on change) are written
//! first and those sampled in Hz of simulated time (the deflection profile,
//! the scene) last, each group in registry order. The channels written at the
//! end of the run watch every step and are written by [`Capture::end_message`];
//! those written per event watch every step too, write the events each step
//! completes after it, and those still open by [`Capture::end_message`].

use crate::channels::{CHANNELS, NotFinite, Recorder};
use crate::messages::time_ns;
use crate::output_settings::OutputSettings;
use crate::peaks::LivePeaks;
use crate::rates::{Period, Rate};
use crate::schedule::Schedule;
use crate::worker::{Interest, MessageBatch, Template};
use railvti_core::StepView;
use railvti_core::model::Model;

/// The messages of every channel of a run, ready to be refilled.
pub(crate) struct Capture {
    /// Per channel of [`CHANNELS`]: its source.
    recorders: Vec<Box<dyn Recorder>>,
    /// Per channel: when it is due.
    schedule: Schedule,
    /// Per channel: the sequence number of its last message.
    sequence: [u32; CHANNELS.len()],
    /// The channels in the order their messages of one step are written.
    order: [usize; CHANNELS.len()],
    /// The channels that watch every step and write at the end of the run
    /// (end-of-run and per-event ones), in registry order.
    at_end: Vec<usize>,
    /// The end-of-run channel and message next written by [`Self::end_message`].
    next_end: (usize, usize),
}

/// A message whose values are not all finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct NonFinite {
    /// Its channel's topic.
    pub topic: &'static str,
}

impl Capture {
    /// Messages shaped for `model` and `output`, written at the rates of
    /// `schedule`.
    pub(crate) fn new(model: &Model, output: &OutputSettings, schedule: Schedule) -> Self {
        let mut order: [usize; CHANNELS.len()] = std::array::from_fn(|i| i);
        // stable: each group keeps the registry order
        order.sort_by_key(|&i| matches!(CHANNELS[i].rate, Rate::Hz(_)));
        let at_end = (0..CHANNELS.len())
            .filter(|&i| schedule.periods[i].watches())
            .collect();
        Self {
            recorders: CHANNELS
                .iter()
                .map(|c| (c.recorder)(model, output))
                .collect(),
            schedule,
            sequence: [0; CHANNELS.len()],
            order,
            at_end,
            next_end: (0, 0),
        }
    }

    /// After the last step: appends the next message of the channels written
    /// at the end of the run to `batch` (at `log_time_ns`), counts it and
    /// offers it to `live`; false when they have all been written.
    pub(crate) fn end_message(
        &mut self,
        batch: &mut MessageBatch,
        messages: &mut u64,
        live: &mut LivePeaks,
        log_time_ns: u64,
    ) -> bool {
        while let Some(&i) = self.at_end.get(self.next_end.0) {
            let recorder = &mut self.recorders[i];
            if !recorder.fill_end(self.next_end.1) {
                self.next_end = (self.next_end.0 + 1, 0);
                continue;
            }
            self.next_end.1 += 1;
            self.sequence[i] += 1;
            recorder.push(batch, i as u8, self.sequence[i], log_time_ns);
            *messages += 1;
            live.offer(recorder.message_any());
            return true;
        }
        false
    }

    /// The writer's copy of every channel's message, in the order of [`CHANNELS`].
    pub(crate) fn templates(&self) -> Vec<Box<dyn Template>> {
        self.recorders.iter().map(|r| r.template()).collect()
    }

    /// Appends every message due at step `v` to `batch`, counts it in
    /// `messages` and offers it to `live`; stops at the first channel whose
    /// message has a value that is not finite. With `only`, the channels
    /// written every n steps that it refuses are skipped at this step: a live
    /// view without a file captures only what a client takes.
    pub(crate) fn capture(
        &mut self,
        v: &StepView<'_>,
        batch: &mut MessageBatch,
        messages: &mut u64,
        live: &mut LivePeaks,
        only: Option<&Interest>,
    ) -> Result<(), NonFinite> {
        let log_time = time_ns(v.t_s);
        for &i in &self.order {
            let period = self.schedule.periods[i];
            // only the channels written every n steps are skipped: those on
            // change and per event stay the file's, and cost next to nothing
            if matches!(period, Period::Every(_)) && only.is_some_and(|wants| !wants(i)) {
                continue;
            }
            let sequence = &mut self.sequence[i];
            let mut emit = |r: &mut dyn Recorder| {
                *sequence += 1;
                r.push(batch, i as u8, *sequence, log_time);
                *messages += 1;
                live.offer(r.message_any());
            };
            self.recorders[i]
                .step(v, period, &mut emit)
                .map_err(|NotFinite| NonFinite {
                    topic: CHANNELS[i].topic,
                })?;
        }
        Ok(())
    }
}
