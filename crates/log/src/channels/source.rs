//! How a channel's message is filled from a step: a [`Source`] keeps one
//! message for the run (names, positions and array lengths fixed when the run
//! starts) and overwrites only its numbers, so logging a step allocates
//! nothing. The writer holds the sources as [`Recorder`]s, one per entry of
//! [`super::CHANNELS`].

use std::any::Any;

use serde::Serialize;

use crate::numbers::Numbers;
use crate::output_settings::OutputSettings;
use crate::rates::{Period, due};
use crate::worker::{MessageBatch, Template};
use railvti_core::StepView;
use railvti_core::model::Model;

/// The simulation side of one channel: its message, refilled from each due step.
pub(crate) trait Source: Send + 'static {
    /// The message type (the struct of the channel's schema).
    type Message: Numbers + Serialize + Clone + Send + 'static;

    /// The message shaped for `model` and the run's `[output]` settings, its
    /// numbers not yet filled.
    fn new(model: &Model, output: &OutputSettings) -> Self
    where
        Self: Sized;

    /// The message as last filled.
    fn message(&self) -> &Self::Message;

    /// The message, to have its numbers copied out.
    fn message_mut(&mut self) -> &mut Self::Message;

    /// Refills the message from step `v`; false if a value is not finite.
    fn fill(&mut self, v: &StepView<'_>) -> bool;

    /// For a channel written on change: whether step `v` changes its value
    /// (the first call, at step 0, always does).
    fn changed(&mut self, v: &StepView<'_>) -> bool {
        v.step == 0
    }

    /// For a channel written at the end of the run or per event
    /// ([`crate::rates::Rate::AtEnd`], [`crate::rates::Rate::PerEvent`]):
    /// takes step `v`; called at every step, whatever the channel's period.
    fn watch(&mut self, _v: &StepView<'_>) {}

    /// For a channel written per event: fills the message of event `k` (from
    /// 0) completed by the step last watched; None when there are no more,
    /// else whether its values are all finite.
    fn fill_event(&mut self, _k: usize) -> Option<bool> {
        None
    }

    /// For a channel written at the end of the run (or per event, for the
    /// events still open): fills message number `part` (from 0) of what it
    /// kept; false when there are no more.
    fn fill_end(&mut self, _part: usize) -> bool {
        false
    }
}

/// A message of step `v` was not all finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct NotFinite;

/// A [`Source`] as the writer holds it, whatever its message type.
pub(crate) trait Recorder: Send {
    /// Takes step `v` as the channel's `period` says (the schedule is part of
    /// the channel's definition, not of the writer): fills each message due
    /// at `v` and hands it to `emit`, which writes it; every n steps, on
    /// change, watched for the end of the run, or one message per event the
    /// step completes.
    fn step(
        &mut self,
        v: &StepView<'_>,
        period: Period,
        emit: &mut dyn FnMut(&mut dyn Recorder),
    ) -> Result<(), NotFinite>;
    /// Appends the message's numbers to `batch` as entry `index` (its channel).
    fn push(&mut self, batch: &mut MessageBatch, index: u8, sequence: u32, log_time_ns: u64);
    /// The message as last filled, for the analysis peaks the log records
    /// (which take the message types they know).
    fn message_any(&self) -> &dyn Any;
    /// See [`Source::fill_end`].
    fn fill_end(&mut self, part: usize) -> bool;
    /// The writer thread's copy of the message, into which it puts the numbers back.
    fn template(&self) -> Box<dyn Template>;
}

impl<S: Source> Recorder for S {
    fn step(
        &mut self,
        v: &StepView<'_>,
        period: Period,
        emit: &mut dyn FnMut(&mut dyn Recorder),
    ) -> Result<(), NotFinite> {
        let due_now = match period {
            Period::Every(n) => due(v.step, n),
            Period::OnChange => Source::changed(self, v),
            Period::AtEnd => {
                Source::watch(self, v);
                false
            }
            Period::PerEvent => {
                Source::watch(self, v);
                let mut k = 0;
                while let Some(finite) = Source::fill_event(self, k) {
                    if !finite {
                        return Err(NotFinite);
                    }
                    emit(self);
                    k += 1;
                }
                false
            }
        };
        if due_now {
            if !Source::fill(self, v) {
                return Err(NotFinite);
            }
            emit(self);
        }
        Ok(())
    }

    #[inline]
    fn push(&mut self, batch: &mut MessageBatch, index: u8, sequence: u32, log_time_ns: u64) {
        batch.push(index, sequence, log_time_ns, self.message_mut());
    }

    #[inline]
    fn message_any(&self) -> &dyn Any {
        self.message()
    }

    fn fill_end(&mut self, part: usize) -> bool {
        Source::fill_end(self, part)
    }

    fn template(&self) -> Box<dyn Template> {
        Box::new(self.message().clone())
    }
}

/// The recorder of source `S` for `model` (the `recorder` of a [`super::ChannelDef`]).
pub(crate) fn recorder<S: Source>(model: &Model, output: &OutputSettings) -> Box<dyn Recorder> {
    Box::new(S::new(model, output))
}
