//! Crash safety under SIGKILL: a logged run killed at 20 seeded random
//! instants leaves a `.partial` from which `railvti recover` makes a valid log
//! holding every message of every chunk completed before the kill, the same
//! (topic, log time, payload bytes) as an uninterrupted run of the same
//! scenario, message by message.

use std::fs;
use std::io::Cursor;
use std::process::{Command, Stdio};

use railvti::log::{LogStatus, read_info};

use crate::common::run;
use run::{railvti, s, temp_dir, text};

/// The baseline, slowed down to 20 km/h so that a run is long in steps
/// (about 8 500), with chunks closed every 64 KiB of messages so that a kill
/// finds many complete ones, however fast the machine.
const SCENARIO: &[&str] = &[
    "--set",
    "vehicle.speed_kmh=20",
    "--set",
    "output.chunk_size_kib=64",
];

/// Kills, and the seed of their instants.
const KILLS: usize = 20;
const SEED: u64 = 0x5eed_c0de_2026_0016;

type Message = (String, u64, Vec<u8>);

/// Every message of a finished log.
fn finished_messages(bytes: &[u8]) -> Vec<Message> {
    mcap::MessageStream::new(bytes)
        .expect("a finished MCAP file")
        .map(|m| {
            let m = m.expect("a readable message");
            (m.channel.topic.clone(), m.log_time, m.data.into_owned())
        })
        .collect()
}

/// The messages an independent reader (the mcap crate's linear reader) gets
/// out of the leading `bytes` of an unfinished log before it breaks off: those
/// of the chunks written completely.
fn complete_chunk_messages(bytes: &[u8]) -> Vec<Message> {
    mcap::io::MessageReader::new_with_options(
        Cursor::new(bytes),
        mcap::sans_io::LinearReaderOptions::default().with_skip_end_magic(true),
    )
    .map_while(Result::ok)
    .map(|m| (m.channel.topic.clone(), m.log_time, m.data.into_owned()))
    .collect()
}

/// A small seeded generator (SplitMix64), uniform in [0, 1).
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1330_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn a_run_killed_at_random_instants_recovers_every_completed_chunk() {
    let dir = temp_dir("crash", "kill");
    // The uninterrupted reference.
    let reference = dir.join("reference.mcap");
    let mut args = vec!["simulate", "-q", "-o", s(&reference)];
    args.extend(SCENARIO);
    let o = railvti(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let reference_bytes = fs::metadata(&reference).unwrap().len();
    let expected = finished_messages(&fs::read(&reference).unwrap());
    assert!(
        expected.len() > 10_000,
        "the reference run is long enough: {} messages",
        expected.len()
    );
    let chunks = mcap::Summary::read(&fs::read(&reference).unwrap())
        .unwrap()
        .expect("a summary")
        .chunk_indexes
        .len();
    assert!(
        chunks >= 4 * KILLS,
        "the reference has many chunks for the kills to fall between: {chunks}"
    );

    let mut rng = Rng(SEED);
    let mut report = Vec::new();
    for k in 0..KILLS {
        // Spread over the run by what it has written: once the log holds a
        // seeded random share of the reference's bytes (never by time, so
        // neither the speed nor the load of the machine moves the kills past
        // the end). The file grows chunk by chunk, so a kill falls anywhere in
        // the writing of the next one.
        let share = 0.05 + 0.8 * rng.uniform();
        let threshold = (share * reference_bytes as f64) as u64;
        let path = dir.join(format!("kill{k}.mcap"));
        let partial = dir.join(format!("kill{k}.mcap.partial"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_railvti"))
            .args(["simulate", "-q", "-o", s(&path)])
            .args(SCENARIO)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let grown = || (fs::metadata(&partial).map_or(0, |m| m.len()) >= threshold).then_some(());
        if let Err(status) = run::wait_for_event(&mut child, grown) {
            panic!("kill {k}: the run ended ({status:?}) before its log reached {threshold} bytes");
        }
        // What is on disk just before the kill: every chunk wholly inside it
        // was completed before the kill.
        let before = fs::read(&partial).unwrap_or_default();
        run::signal(&child, libc::SIGKILL);
        let status = child.wait().unwrap();
        assert_eq!(
            std::os::unix::process::ExitStatusExt::signal(&status),
            Some(libc::SIGKILL),
            "kill {k}: the run had already ended ({status:?})"
        );
        assert!(
            !path.exists(),
            "kill {k}: no file under the final name after a kill"
        );
        assert!(partial.exists(), "kill {k}: no .partial");
        let killed = fs::read(&partial).unwrap();
        let completed_before = complete_chunk_messages(&before);
        let in_file = complete_chunk_messages(&killed);

        let recovered_path = dir.join(format!("recovered{k}.mcap"));
        let o = railvti(&["recover", s(&partial), "-o", s(&recovered_path)]);
        assert_eq!(o.status.code(), Some(0), "kill {k}: {}", text(&o));
        assert_eq!(fs::read(&partial).unwrap(), killed, "kill {k}: input kept");
        let info = read_info(&recovered_path).unwrap();
        assert!(info.finished_file, "kill {k}: a finished MCAP file");
        let recovered = finished_messages(&fs::read(&recovered_path).unwrap());
        assert_eq!(info.messages as usize, recovered.len(), "kill {k}");
        // A kill after the run wrote its summary (after its last message) and
        // before it renamed the file: the whole run is there, and says so.
        let summary_written = read_info(&partial).is_ok_and(|i| i.summary.is_some());
        if summary_written {
            assert_eq!(
                info.status,
                LogStatus::Complete,
                "kill {k} after the summary"
            );
            assert!(
                recovered == expected,
                "kill {k}: the whole run after the summary"
            );
        } else {
            assert_eq!(info.status, LogStatus::Recovered, "kill {k}");
        }

        // Every message of every complete chunk, nothing else ...
        assert_eq!(
            recovered.len(),
            in_file.len(),
            "kill {k}: the recovered log holds the complete chunks' messages"
        );
        assert!(
            recovered == in_file,
            "kill {k}: the complete chunks' messages"
        );
        assert!(
            recovered.len() >= completed_before.len(),
            "kill {k}: {} messages recovered, {} were in chunks completed before the kill",
            recovered.len(),
            completed_before.len()
        );
        // ... and each the uninterrupted run's, in order.
        assert!(recovered.len() <= expected.len(), "kill {k}");
        for (i, (got, want)) in recovered.iter().zip(&expected).enumerate() {
            assert!(
                got == want,
                "kill {k}: message {i} differs from the uninterrupted run's: {} at {} ns vs {} at {} ns",
                got.0,
                got.1,
                want.0,
                want.1
            );
        }
        report.push((
            share,
            before.len(),
            completed_before.len(),
            recovered.len(),
            recovered.last().map_or(0, |m| m.1),
        ));
        fs::remove_file(&partial).unwrap();
        fs::remove_file(&recovered_path).unwrap();
    }
    for (k, (share, bytes, before, got, t)) in report.iter().enumerate() {
        eprintln!(
            "kill {k:2} at {:4.1} % of the log ({bytes:8} bytes on disk): {before:6} messages complete before, {got:6} recovered, up to t = {:.4} s",
            share * 100.0,
            *t as f64 * 1e-9
        );
    }
    // The kills fell all over the run: most recovered something, and not all the same.
    let with_messages = report.iter().filter(|r| r.3 > 0).count();
    assert!(
        with_messages >= KILLS * 3 / 4,
        "only {with_messages} of {KILLS} kills left messages to recover"
    );
    let mut counts: Vec<usize> = report.iter().map(|r| r.3).collect();
    counts.sort_unstable();
    counts.dedup();
    assert!(
        counts.len() >= KILLS / 2,
        "kill instants spread: {counts:?}"
    );
    fs::remove_dir_all(&dir).unwrap();
}
