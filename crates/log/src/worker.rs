//! The thread that owns the MCAP writer. The simulation thread copies the
//! numbers of each due message into a batch (see [`super::numbers`]) and hands
//! full batches over a bounded channel; this thread puts the numbers back into
//! its own copy of each message, encodes it as JSON into one reused buffer and
//! writes it into the open chunk, so the simulation waits neither for JSON,
//! nor for zstd, nor for the disk. Memory stays bounded: at most
//! [`QUEUE_BATCHES`] batches are in flight, and used batches come back for reuse.

use std::io::{Seek, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, SyncSender};
use std::thread::JoinHandle;

use mcap::Writer;
use mcap::records::{MessageHeader, Metadata};

use super::error::LogError;
use super::numbers::Numbers;

/// Which channels (indices into the registry's `CHANNELS`) someone takes now.
pub type Interest = dyn Fn(usize) -> bool + Send + Sync;

/// Batches that may wait in the queue before the observer blocks.
pub(crate) const QUEUE_BATCHES: usize = 4;
/// A batch is sent once it holds this many bytes.
pub(crate) const BATCH_BYTES: usize = 64 * 1024;
/// Bytes of a message's header inside a batch: channel index u8, sequence u32,
/// log time u64, number count u32.
const ENTRY_HEADER: usize = 1 + 4 + 8 + 4;

/// Work for the writer thread.
pub(crate) enum Command {
    /// Messages as numbers (see [`MessageBatch`]).
    Batch(Vec<u8>),
    /// Close the open chunk and flush the file.
    Flush,
    /// Write the closing metadata records (`railvti.peaks`, `railvti.summary`),
    /// finish the file and hand the sink back.
    Finish(Vec<Metadata>),
}

/// Messages back to back: an entry header, then the message's numbers as
/// little-endian `f64`s.
pub(crate) struct MessageBatch {
    /// The bytes.
    pub bytes: Vec<u8>,
}

impl MessageBatch {
    /// Appends message `msg` of channel `index` (into the writer's channel list).
    pub(crate) fn push<T: Numbers>(
        &mut self,
        index: u8,
        sequence: u32,
        log_time_ns: u64,
        msg: &mut T,
    ) {
        let at = self.bytes.len();
        self.bytes.push(index);
        self.bytes.extend_from_slice(&sequence.to_le_bytes());
        self.bytes.extend_from_slice(&log_time_ns.to_le_bytes());
        self.bytes.extend_from_slice(&0u32.to_le_bytes());
        let mut n = 0u32;
        let bytes = &mut self.bytes;
        msg.numbers(&mut |x| {
            bytes.extend_from_slice(&x.to_le_bytes());
            n += 1;
        });
        self.bytes[at + 13..at + 17].copy_from_slice(&n.to_le_bytes());
    }
}

/// The writer thread's copy of one channel: its id and message template.
pub(crate) struct Slot {
    /// MCAP channel id.
    pub channel_id: u16,
    /// Topic, for error messages.
    pub topic: &'static str,
    /// The message, refilled from each batch entry.
    pub template: Box<dyn Template>,
    /// Written on change, per event or at the end (not every n steps): few
    /// messages, so a tap gets each one even when no file is written (as the
    /// latest state for a client that subscribes later).
    pub sparse: bool,
}

/// A message the writer thread can refill and encode.
pub(crate) trait Template: Send {
    /// Takes the numbers back in the order [`Numbers`] visits them.
    fn refill(&mut self, values: &mut dyn Iterator<Item = f64>);
    /// Appends the JSON of the message to `out`.
    fn encode(&self, out: &mut Vec<u8>) -> serde_json::Result<()>;
}

impl<T: Numbers + serde::Serialize + Send> Template for T {
    fn refill(&mut self, values: &mut dyn Iterator<Item = f64>) {
        self.numbers(&mut |x| {
            if let Some(v) = values.next() {
                *x = v;
            }
        });
    }

    fn encode(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        serde_json::to_writer(out, self)
    }
}

/// A consumer of the encoded messages beside the file: the live view
/// (`railvti simulate --live`). It gets the very bytes the file gets.
pub trait MessageTap: Send {
    /// One message of `channel` (an index into
    /// [`CHANNELS`](crate::channels::CHANNELS)), as written to the file: every
    /// message when a file is written, else those of the channels in
    /// [`Self::interest`] and the sparse ones (`Slot::sparse`).
    fn message(&mut self, channel: usize, log_time_ns: u64, json: &[u8]);
    /// After the last message: each channel's last message, for a client that
    /// comes later.
    fn latest(&mut self, channel: usize, log_time_ns: u64, json: &[u8]);
    /// The channels someone takes now, asked on both threads: when no file is
    /// written, the channels written every n steps that nobody takes are
    /// neither captured nor encoded (but at step 0, whose state some channels
    /// keep as their reference, and at the last planned step, the latest state).
    fn interest(&self) -> Arc<Interest>;
}

/// The MCAP writer with its channels: encodes batches, flushes chunks and
/// finishes the file. The writer thread owns one ([`spawn`]); a log written
/// inline (see [`super::LogOptions::writer_thread`]) keeps it on the
/// simulation's thread.
pub(crate) struct Encoder<W: Write + Seek> {
    writer: Writer<W>,
    slots: Vec<Slot>,
    json: Vec<u8>,
    path: PathBuf,
    tap: Option<Box<dyn MessageTap>>,
    /// The tap's [`MessageTap::interest`].
    interest: Option<Arc<Interest>>,
    /// Whether messages go into `writer` (false: the sink discards them).
    to_file: bool,
    /// Per slot: the log time of its last message.
    last_log_time_ns: Vec<Option<u64>>,
}

impl<W: Write + Seek> Encoder<W> {
    /// `slots[i]` is the channel of batch entries with index `i`.
    pub(crate) fn new(writer: Writer<W>, slots: Vec<Slot>, path: PathBuf) -> Self {
        Self {
            writer,
            last_log_time_ns: vec![None; slots.len()],
            slots,
            json: Vec::with_capacity(64 * 1024),
            path,
            tap: None,
            interest: None,
            to_file: true,
        }
    }

    /// Hands every encoded message to `tap` too; with `to_file` false the
    /// writer's sink discards everything and only the tap's messages are encoded.
    pub(crate) fn with_tap(mut self, tap: Box<dyn MessageTap>, to_file: bool) -> Self {
        self.interest = Some(tap.interest());
        self.tap = Some(tap);
        self.to_file = to_file;
        self
    }

    /// Refills, encodes and writes every message of a batch.
    pub(crate) fn write_batch(&mut self, mut bytes: &[u8]) -> Result<(), LogError> {
        let Self {
            writer,
            slots,
            json,
            path,
            tap,
            interest,
            to_file,
            last_log_time_ns,
        } = self;
        while bytes.len() >= ENTRY_HEADER {
            let (head, rest) = bytes.split_at(ENTRY_HEADER);
            let u32_at =
                |i: usize| u32::from_le_bytes([head[i], head[i + 1], head[i + 2], head[i + 3]]);
            let mut t = [0u8; 8];
            t.copy_from_slice(&head[5..13]);
            let log_time = u64::from_le_bytes(t);
            let n = (u32_at(13) as usize).min(rest.len() / 8);
            let (numbers, next) = rest.split_at(n * 8);
            let index = usize::from(head[0]);
            let slot = slots.get_mut(index).ok_or_else(|| {
                LogError::invalid(&*path, format!("no channel {} in the log", head[0]))
            })?;
            // The last line of defence behind the capture's checks: JSON has
            // no infinity (serde_json would write `null`) and no number of a
            // message is legitimately infinite (a missing value travels as
            // NaN, see `numbers::nullable`), so such a message is refused.
            if numbers
                .chunks_exact(8)
                .any(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])).is_infinite())
            {
                return Err(LogError::invalid(
                    &*path,
                    format!(
                        "{} message {}: a value is infinite; JSON cannot hold it",
                        slot.topic,
                        u32_at(1)
                    ),
                ));
            }
            slot.template.refill(&mut numbers.chunks_exact(8).map(|c| {
                let mut b = [0u8; 8];
                b.copy_from_slice(c);
                f64::from_le_bytes(b)
            }));
            last_log_time_ns[index] = Some(log_time);
            bytes = next;
            let tapped = interest.as_ref().is_some_and(|wants| wants(index));
            if !*to_file && !tapped && !slot.sparse {
                continue;
            }
            json.clear();
            slot.template
                .encode(json)
                .map_err(|source| LogError::Json {
                    path: path.clone(),
                    topic: slot.topic.into(),
                    source,
                })?;
            if *to_file {
                let header = MessageHeader {
                    channel_id: slot.channel_id,
                    sequence: u32_at(1),
                    log_time,
                    publish_time: log_time,
                };
                writer.write_to_known_channel(&header, json).map_err(|e| {
                    LogError::mcap(
                        &*path,
                        format!("cannot write a message on {}", slot.topic),
                        e,
                    )
                })?;
            }
            // encoded anyway for the file: the tap keeps it as the latest
            if let Some(tap) = tap.as_mut() {
                tap.message(index, log_time, json);
            }
        }
        Ok(())
    }

    /// Closes the open chunk and flushes the file.
    pub(crate) fn flush(&mut self) -> Result<(), LogError> {
        let path = &self.path;
        (self.writer.flush()).map_err(|e| LogError::mcap(path, "cannot flush a chunk", e))
    }

    /// Writes the closing metadata records (`railvti.peaks`, `railvti.summary`)
    /// and the summary section; returns the sink.
    pub(crate) fn finish(mut self, records: Vec<Metadata>) -> Result<W, LogError> {
        if let Some(tap) = self.tap.as_mut() {
            for (i, (slot, t)) in self.slots.iter().zip(&self.last_log_time_ns).enumerate() {
                let Some(t) = *t else { continue };
                self.json.clear();
                if slot.template.encode(&mut self.json).is_ok() {
                    tap.latest(i, t, &self.json);
                }
            }
        }
        let path = &self.path;
        for record in &records {
            self.writer.write_metadata(record).map_err(|e| {
                LogError::mcap(
                    path,
                    format!("cannot write the {} metadata", record.name),
                    e,
                )
            })?;
        }
        (self.writer.finish())
            .map_err(|e| LogError::mcap(path, "cannot finish the MCAP file", e))?;
        Ok(self.writer.into_inner())
    }
}

/// Handle of the running writer thread.
pub(crate) struct Worker<W> {
    /// Commands to the thread.
    pub tx: SyncSender<Command>,
    /// Used batch buffers coming back.
    pub recycled: Receiver<Vec<u8>>,
    /// The thread; returns the finished sink.
    pub handle: JoinHandle<Result<W, LogError>>,
}

/// Starts the thread that owns `encoder`.
pub(crate) fn spawn<W: Write + Seek + Send + 'static>(
    encoder: Encoder<W>,
) -> Result<Worker<W>, LogError> {
    let (tx, rx) = std::sync::mpsc::sync_channel(QUEUE_BATCHES);
    let (back_tx, recycled) = std::sync::mpsc::channel();
    let path = encoder.path.clone();
    let handle = std::thread::Builder::new()
        .name("railvti-mcap".into())
        .spawn(move || run(encoder, rx, back_tx))
        .map_err(|e| LogError::io(path, "cannot start the log writer thread", e))?;
    Ok(Worker {
        tx,
        recycled,
        handle,
    })
}

fn run<W: Write + Seek>(
    mut encoder: Encoder<W>,
    rx: Receiver<Command>,
    back: Sender<Vec<u8>>,
) -> Result<W, LogError> {
    while let Ok(cmd) = rx.recv() {
        match cmd {
            Command::Batch(mut bytes) => {
                encoder.write_batch(&bytes)?;
                bytes.clear();
                let _ = back.send(bytes);
            }
            Command::Flush => encoder.flush()?,
            Command::Finish(records) => return encoder.finish(records),
        }
    }
    // The observer went away without finishing (the run failed): the writer's
    // drop still closes the file, without `railvti.summary`.
    Err(LogError::invalid(
        encoder.path,
        "the log was abandoned before the run finished",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{SolverStep, Timestamp};
    use std::collections::BTreeMap;

    /// An encoder into memory with one channel `/t` of `SolverStep`s.
    fn solver_step_encoder() -> Encoder<std::io::Cursor<Vec<u8>>> {
        let mut w = Writer::new(std::io::Cursor::new(Vec::new())).unwrap();
        let schema = w.add_schema("s", "jsonschema", b"{}").unwrap();
        let id = w
            .add_channel(schema, "/t", "json", &BTreeMap::new())
            .unwrap();
        let slots = vec![Slot {
            channel_id: id,
            topic: "/t",
            template: Box::new(SolverStep::default()),
            sparse: false,
        }];
        Encoder::new(w, slots, "<memory>".into())
    }

    #[test]
    fn batches_carry_messages_through_the_thread() {
        let worker = spawn(solver_step_encoder()).unwrap();
        let mut batch = MessageBatch { bytes: Vec::new() };
        let mut sent = Vec::new();
        for step in 1..=3u64 {
            let mut m = SolverStep {
                timestamp: Timestamp::from_ns(step * 10),
                t_s: step as f64 * 1e-8,
                step,
                newton_iterations: step + 1,
                newton_residual_n: 0.5 / step as f64,
                ..SolverStep::default()
            };
            batch.push(0, step as u32, step * 10, &mut m);
            sent.push((step as u32, step * 10, m));
        }
        worker.tx.send(Command::Batch(batch.bytes)).unwrap();
        worker.tx.send(Command::Finish(Vec::new())).unwrap();
        let bytes = worker.handle.join().unwrap().unwrap().into_inner();
        let got: Vec<(u32, u64, SolverStep)> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .map(|m| {
                (
                    m.sequence,
                    m.log_time,
                    serde_json::from_slice(&m.data).unwrap(),
                )
            })
            .collect();
        assert_eq!(got, sent);
        assert_eq!(worker.recycled.try_recv().map(|b| b.is_empty()), Ok(true));
    }

    #[test]
    fn a_message_with_an_infinity_is_refused_not_written() {
        for bad in [f64::INFINITY, f64::NEG_INFINITY] {
            let mut encoder = solver_step_encoder();
            let mut batch = MessageBatch { bytes: Vec::new() };
            let mut good = SolverStep {
                step: 1,
                t_s: 1e-8,
                ..SolverStep::default()
            };
            batch.push(0, 1, 10, &mut good);
            let mut m = SolverStep {
                step: 2,
                t_s: 2e-8,
                newton_residual_n: bad,
                ..SolverStep::default()
            };
            batch.push(0, 2, 20, &mut m);
            let e = encoder.write_batch(&batch.bytes).unwrap_err();
            assert!(
                e.to_string().contains("/t message 2: a value is infinite"),
                "{e}"
            );
            let bytes = encoder.finish(Vec::new()).unwrap().into_inner();
            let got: Vec<u32> = mcap::MessageStream::new(&bytes)
                .unwrap()
                .map(|m| m.unwrap().sequence)
                .collect();
            assert_eq!(got, [1], "{bad}: only the finite message was written");
        }
    }
}
