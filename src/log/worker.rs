//! The thread that owns the MCAP writer. The observer encodes messages into
//! batches (a few tens of kB each) and hands them over a bounded channel; this
//! thread compresses them into chunks and writes them out, so the simulation
//! does not wait for zstd or the disk. Memory stays bounded: at most
//! [`QUEUE_BATCHES`] batches are in flight, and used batches come back for reuse.

use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, Sender, SyncSender};
use std::thread::JoinHandle;

use mcap::Writer;
use mcap::records::{MessageHeader, Metadata};

use super::error::LogError;
use super::metadata;

/// Batches that may wait in the queue before the observer blocks.
pub const QUEUE_BATCHES: usize = 4;
/// A batch is sent once it holds this many bytes.
pub const BATCH_BYTES: usize = 64 * 1024;
/// Bytes of a message's header inside a batch: channel u16, sequence u32, log time u64, length u32.
const ENTRY_HEADER: usize = 2 + 4 + 8 + 4;

/// Work for the writer thread.
pub enum Command {
    /// Encoded messages (see [`Batch`]).
    Batch(Vec<u8>),
    /// Close the open chunk and flush the file.
    Flush,
    /// Write `railvti.summary`, finish the file and hand the sink back.
    Finish(BTreeMap<String, String>),
}

/// Messages encoded back to back: an entry header, then the JSON bytes.
pub struct Batch {
    /// The bytes.
    pub bytes: Vec<u8>,
}

impl Batch {
    /// Starts a message; returns the position to pass to [`Self::end_message`].
    pub fn begin_message(&mut self, channel_id: u16, sequence: u32, log_time_ns: u64) -> usize {
        let at = self.bytes.len();
        self.bytes.extend_from_slice(&channel_id.to_le_bytes());
        self.bytes.extend_from_slice(&sequence.to_le_bytes());
        self.bytes.extend_from_slice(&log_time_ns.to_le_bytes());
        self.bytes.extend_from_slice(&0u32.to_le_bytes());
        at
    }

    /// Ends the message started at `at`, after its JSON was appended.
    pub fn end_message(&mut self, at: usize) {
        let len = (self.bytes.len() - at - ENTRY_HEADER) as u32;
        self.bytes[at + 14..at + 18].copy_from_slice(&len.to_le_bytes());
    }

    /// Drops a message started at `at` (its encoding failed).
    pub fn cancel_message(&mut self, at: usize) {
        self.bytes.truncate(at);
    }
}

/// Handle of the running writer thread.
pub struct Worker<W> {
    /// Commands to the thread.
    pub tx: SyncSender<Command>,
    /// Used batch buffers coming back.
    pub recycled: Receiver<Vec<u8>>,
    /// The thread; returns the finished sink.
    pub handle: JoinHandle<Result<W, LogError>>,
}

/// Starts the thread that writes into `writer`.
pub fn spawn<W: Write + Seek + Send + 'static>(
    writer: Writer<W>,
    path: PathBuf,
) -> Result<Worker<W>, LogError> {
    let (tx, rx) = std::sync::mpsc::sync_channel(QUEUE_BATCHES);
    let (back_tx, recycled) = std::sync::mpsc::channel();
    let p = path.clone();
    let handle = std::thread::Builder::new()
        .name("railvti-mcap".into())
        .spawn(move || run(writer, rx, back_tx, p))
        .map_err(|e| LogError::io(path, "cannot start the log writer thread", e))?;
    Ok(Worker {
        tx,
        recycled,
        handle,
    })
}

fn run<W: Write + Seek>(
    mut writer: Writer<W>,
    rx: Receiver<Command>,
    back: Sender<Vec<u8>>,
    path: PathBuf,
) -> Result<W, LogError> {
    let err = |action: &'static str| {
        let path = path.clone();
        move |e| LogError::mcap(path, action, e)
    };
    while let Ok(cmd) = rx.recv() {
        match cmd {
            Command::Batch(mut bytes) => {
                write_batch(&mut writer, &bytes).map_err(err("cannot write a message"))?;
                bytes.clear();
                let _ = back.send(bytes);
            }
            Command::Flush => writer.flush().map_err(err("cannot flush a chunk"))?,
            Command::Finish(summary) => {
                writer
                    .write_metadata(&Metadata {
                        name: metadata::SUMMARY.into(),
                        metadata: summary,
                    })
                    .map_err(err("cannot write the summary metadata"))?;
                writer
                    .finish()
                    .map_err(err("cannot finish the MCAP file"))?;
                return Ok(writer.into_inner());
            }
        }
    }
    // The observer went away without finishing (the run failed): the writer's
    // drop still closes the file, without `railvti.summary`.
    Err(LogError::invalid(
        path,
        "the log was abandoned before the run finished",
    ))
}

fn write_batch<W: Write + Seek>(writer: &mut Writer<W>, mut bytes: &[u8]) -> mcap::McapResult<()> {
    while bytes.len() >= ENTRY_HEADER {
        let (head, rest) = bytes.split_at(ENTRY_HEADER);
        let u16_at = |i: usize| u16::from_le_bytes([head[i], head[i + 1]]);
        let u32_at =
            |i: usize| u32::from_le_bytes([head[i], head[i + 1], head[i + 2], head[i + 3]]);
        let mut t = [0u8; 8];
        t.copy_from_slice(&head[6..14]);
        let log_time = u64::from_le_bytes(t);
        let len = (u32_at(14) as usize).min(rest.len());
        let header = MessageHeader {
            channel_id: u16_at(0),
            sequence: u32_at(2),
            log_time,
            publish_time: log_time,
        };
        writer.write_to_known_channel(&header, &rest[..len])?;
        bytes = &rest[len..];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batches_carry_messages_through_the_thread() {
        let mut w = Writer::new(std::io::Cursor::new(Vec::new())).unwrap();
        let schema = w.add_schema("s", "jsonschema", b"{}").unwrap();
        let id = w
            .add_channel(schema, "/t", "json", &BTreeMap::new())
            .unwrap();
        let worker = spawn(w, "<memory>".into()).unwrap();
        let mut batch = Batch { bytes: Vec::new() };
        for (seq, body) in [(1u32, &b"{\"a\":1}"[..]), (2, b"{}"), (3, b"[1,2,3]")] {
            let at = batch.begin_message(id, seq, u64::from(seq) * 10);
            batch.bytes.extend_from_slice(body);
            batch.end_message(at);
        }
        let at = batch.begin_message(id, 4, 40);
        batch.cancel_message(at);
        worker.tx.send(Command::Batch(batch.bytes)).unwrap();
        worker.tx.send(Command::Finish(BTreeMap::new())).unwrap();
        let bytes = worker.handle.join().unwrap().unwrap().into_inner();
        let got: Vec<(u32, u64, Vec<u8>)> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .map(|m| (m.sequence, m.log_time, m.data.into_owned()))
            .collect();
        assert_eq!(
            got,
            vec![
                (1, 10, b"{\"a\":1}".to_vec()),
                (2, 20, b"{}".to_vec()),
                (3, 30, b"[1,2,3]".to_vec())
            ]
        );
        assert_eq!(worker.recycled.try_recv().map(|b| b.is_empty()), Ok(true));
    }
}
