//! The log crate's hand-written JSON reader (`railvti::log::tables::json`,
//! driven by `tables::Flattener`, with the polars frame `analyze` makes of it) against `serde_json`, on the real messages
//! of a railvti log, per channel topic and all topics together. Reports MB/s
//! of message bytes (JSON payloads only, no MCAP framing or decompression).
//!
//! `cargo bench -p railvti-bench --bench json`; the log is
//! `samples/paper-baseline.mcap`, or `RAILVTI_BENCH_LOG=FILE`; without the
//! sample it simulates `/tmp/json-bench.mcap` with the release binary
//! (`RAILVTI_BIN`, else `$HOME/.cache/railvti-target/release/railvti`).
//! Groups: each topic, `peak topics` (those `--from-channels` decodes) and
//! `all`. Four ways, each over every message of the group, in log order:
//! - `flatten_all`: railvti's path, every field kept: the messages into one
//!   finished DataFrame per topic (`ChannelFilter::All`, as `railvti export`);
//! - `flatten_peaks`: the same with the leaves kept as `railvti analyze
//!   --from-channels` keeps them (`fields::peaks_need`; the others are
//!   skipped unconverted);
//! - `serde_value`: `serde_json::from_slice::<Value>` of each message, parse
//!   only, no table built;
//! - `serde_ignored`: `serde_json::from_slice::<IgnoredAny>`, syntax checked
//!   and nothing kept: the lower bound of any `serde_json`-based reader.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use railvti::analyze::fields;
use railvti::analyze::load::LOG_TIME_COLUMN;
use railvti::analyze::table::{Cell, frame};
use railvti::log::tables::Flattener;
use serde::de::IgnoredAny;

/// One JSON message: its topic (index into [`Log::topics`]), log time, bytes.
struct Msg {
    topic: usize,
    log_time: u64,
    data: Vec<u8>,
}

/// The JSON messages of one log, in log order.
struct Log {
    path: PathBuf,
    topics: Vec<String>,
    msgs: Vec<Msg>,
}

/// The log to read: `RAILVTI_BENCH_LOG`, the committed sample, or a fresh simulation.
fn log_path() -> PathBuf {
    if let Some(p) = std::env::var_os("RAILVTI_BENCH_LOG") {
        return PathBuf::from(p);
    }
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../samples/paper-baseline.mcap");
    if sample.exists() {
        return sample;
    }
    let out = PathBuf::from("/tmp/json-bench.mcap");
    if !out.exists() {
        let bin = std::env::var_os("RAILVTI_BIN").map_or_else(
            || {
                let home = std::env::var_os("HOME").expect("HOME");
                Path::new(&home).join(".cache/railvti-target/release/railvti")
            },
            PathBuf::from,
        );
        let status = Command::new(&bin)
            .arg("simulate")
            .arg("-o")
            .arg(&out)
            .status()
            .unwrap_or_else(|e| panic!("run {}: {e}", bin.display()));
        assert!(status.success(), "{} simulate failed", bin.display());
    }
    out
}

fn read_log() -> Log {
    let path = log_path();
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    let mut topics: Vec<String> = Vec::new();
    let mut msgs = Vec::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a sound MCAP file");
        if m.channel.message_encoding != "json" {
            continue;
        }
        let topic = match topics.iter().position(|t| *t == m.channel.topic) {
            Some(i) => i,
            None => {
                topics.push(m.channel.topic.clone());
                topics.len() - 1
            }
        };
        msgs.push(Msg {
            topic,
            log_time: m.log_time,
            data: m.data.into_owned(),
        });
    }
    assert!(!msgs.is_empty(), "{}: no JSON messages", path.display());
    Log { path, topics, msgs }
}

/// railvti's path: one [`Flattener`] per topic, as `load::read_log` drives
/// them (the log time as the fixed first column), each finished into a
/// DataFrame. Returns the total rows.
fn flatten(topics: &[String], msgs: &[&Msg], keep_all: bool) -> usize {
    let mut tables: Vec<Option<Flattener>> = topics.iter().map(|_| None).collect();
    for m in msgs {
        let topic = topics[m.topic].as_str();
        let fixed = [(LOG_TIME_COLUMN, Cell::Int(m.log_time as i64))];
        tables[m.topic]
            .get_or_insert_with(Flattener::new)
            .push(&m.data, &fixed, &|p| {
                keep_all || fields::peaks_need(topic, p)
            })
            .expect("valid JSON");
    }
    let mut rows = 0;
    for (topic, t) in topics.iter().zip(tables) {
        if let Some(t) = t {
            let df = frame(t.finish(), topic).expect("a table");
            rows += df.height();
            black_box(df);
        }
    }
    rows
}

fn serde_value(msgs: &[&Msg]) {
    for m in msgs {
        let v: serde_json::Value = serde_json::from_slice(&m.data).expect("valid JSON");
        black_box(v);
    }
}

fn serde_ignored(msgs: &[&Msg]) {
    for m in msgs {
        let v: IgnoredAny = serde_json::from_slice(&m.data).expect("valid JSON");
        black_box(v);
    }
}

/// The topics to time one by one: the three the issue names first, then
/// the others of the log; then the topics `railvti analyze --from-channels`
/// decodes (`fields::PEAK_TOPICS`; it skips the others undecoded) together;
/// then all together.
fn groups(log: &Log) -> Vec<(String, Vec<&Msg>)> {
    let first = [
        fields::deflection::TOPIC,
        fields::vehicle::TOPIC,
        fields::contact::TOPIC,
    ];
    let mut order: Vec<usize> = first
        .iter()
        .filter_map(|t| log.topics.iter().position(|x| x == t))
        .collect();
    for i in 0..log.topics.len() {
        if !order.contains(&i) {
            order.push(i);
        }
    }
    let mut out: Vec<(String, Vec<&Msg>)> = order
        .into_iter()
        .map(|i| {
            let msgs = log.msgs.iter().filter(|m| m.topic == i).collect();
            (log.topics[i].clone(), msgs)
        })
        .collect();
    let peak = |m: &&Msg| fields::PEAK_TOPICS.contains(&log.topics[m.topic].as_str());
    out.push(("peak topics".into(), log.msgs.iter().filter(peak).collect()));
    out.push(("all".into(), log.msgs.iter().collect()));
    out
}

fn bench(c: &mut Criterion) {
    let log = read_log();
    for (name, msgs) in groups(&log) {
        let bytes: u64 = msgs.iter().map(|m| m.data.len() as u64).sum();
        let rows = flatten(&log.topics, &msgs, true);
        eprintln!(
            "json bench: {name}: {} messages, {:.3} MB, {:.0} B per message, {rows} rows ({})",
            msgs.len(),
            bytes as f64 / 1e6,
            bytes as f64 / msgs.len() as f64,
            log.path.display()
        );
        let mut g = c.benchmark_group(format!("json {name}"));
        g.throughput(Throughput::BytesDecimal(bytes));
        g.bench_function("flatten_all", |b| {
            b.iter(|| flatten(&log.topics, &msgs, true))
        });
        g.bench_function("flatten_peaks", |b| {
            b.iter(|| flatten(&log.topics, &msgs, false))
        });
        g.bench_function("serde_value", |b| b.iter(|| serde_value(&msgs)));
        g.bench_function("serde_ignored", |b| b.iter(|| serde_ignored(&msgs)));
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
