//! Crash safety on a full disk: a run whose log device fills up stops with
//! exit 1 and a message naming the file, leaves a `.partial` that `railvti
//! recover` turns into a valid log, and never leaves a file under the final
//! name.
//!
//! Two ways to fill the device: as root, a 1 MiB tmpfs mounted for the test
//! (`ENOSPC`, a real full file system; unmounted when the test ends, also on
//! failure), and everywhere a 1 MiB file size limit on the run
//! (`RLIMIT_FSIZE`, `EFBIG`: the kernel refuses the write past 1 MiB just as a
//! full disk would). `RAILVTI_SKIP=tmpfs` skips the first where the test
//! may not mount.

use std::fs;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use railvti::log::{LogStatus, read_info};

use crate::common::{needs, run};
use run::{railvti, s, temp_dir, text};

/// The log device's size.
const DEVICE_BYTES: u64 = 1 << 20;

/// A tmpfs mounted at a folder, unmounted when dropped (also when the test fails).
struct Tmpfs(PathBuf);

impl Tmpfs {
    /// Mounts a 1 MiB tmpfs at `dir`; panics saying why when it cannot
    /// (mounting needs root; `RAILVTI_SKIP=tmpfs` skips this part).
    fn mount(dir: &Path) -> Self {
        assert!(
            needs::is_root(),
            "mounting a tmpfs needs root: run as root, or skip this part by name (RAILVTI_SKIP=tmpfs)"
        );
        fs::create_dir_all(dir).unwrap();
        let o = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={DEVICE_BYTES}")])
            .arg("tmpfs")
            .arg(dir)
            .output()
            .expect("mount runs");
        assert!(
            o.status.success(),
            "mount -t tmpfs failed (RAILVTI_SKIP=tmpfs skips this part): {}",
            text(&o)
        );
        Self(dir.into())
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// `railvti simulate` of the baseline (about 3.8 MB of log at full rate) into
/// `path`, in chunks of 64 KiB, so that many are complete when the device fills.
fn simulate(path: &Path, file_size_limit: Option<u64>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_railvti"));
    cmd.args(["simulate", "-q", "-o", s(path)])
        .args(["--set", "output.chunk_size_kib=64"])
        .current_dir(env!("CARGO_MANIFEST_DIR"));
    if let Some(limit) = file_size_limit {
        // SAFETY: only async-signal-safe calls (setrlimit, signal) between fork and exec.
        unsafe {
            cmd.pre_exec(move || {
                let lim = libc::rlimit {
                    rlim_cur: limit,
                    rlim_max: limit,
                };
                if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                // A write past the limit then fails with EFBIG instead of killing the process.
                libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
                Ok(())
            });
        }
    }
    cmd.output().expect("the railvti binary runs")
}

/// Fills the log device of a run into `device/run.mcap` (`limit`: the file
/// size limit, None on a real small device) and checks what it leaves.
fn fill_up(how: &str, os_error: &str, device: &Path, recovered: &Path, limit: Option<u64>) {
    let path = device.join("run.mcap");
    let partial = device.join("run.mcap.partial");
    let o = simulate(&path, limit);
    eprintln!("the log device filled up through {how}");
    assert_eq!(o.status.code(), Some(1), "{how}: {}", text(&o));
    let err = run::stderr(&o);
    assert!(
        err.contains(s(&partial)),
        "{how}: the message names the file: {err}"
    );
    assert!(
        err.contains(os_error),
        "{how}: the message says what the system said ({os_error}): {err}"
    );
    assert!(
        err.contains("recover"),
        "{how}: the message says how to rescue it: {err}"
    );
    assert!(!path.exists(), "{how}: nothing under the final name");
    assert!(partial.exists(), "{how}: the .partial is kept");
    let written = fs::metadata(&partial).unwrap().len();
    assert!(
        written > DEVICE_BYTES / 2 && written <= DEVICE_BYTES,
        "{how}: the .partial filled the device: {written} bytes"
    );

    // Recovered onto another device.
    let o = railvti(&["recover", s(&partial), "-o", s(recovered)]);
    assert_eq!(o.status.code(), Some(0), "{how}: {}", text(&o));
    let info = read_info(recovered).unwrap();
    assert!(info.finished_file, "{how}");
    assert_eq!(info.status, LogStatus::Recovered, "{how}");
    assert!(
        info.messages > 1000,
        "{how}: {} messages recovered",
        info.messages
    );
    // Every message readable, each a JSON object, the steps without a gap.
    let bytes = fs::read(recovered).unwrap();
    let (mut n, mut steps) = (0u64, Vec::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        assert!(v.is_object(), "{how}: {}", m.channel.topic);
        if m.channel.topic == "/solver/step" {
            steps.push(v["step"].as_u64().unwrap());
        }
        n += 1;
    }
    assert_eq!(n, info.messages, "{how}");
    assert!(steps.len() > 100, "{how}: {} steps", steps.len());
    assert!(
        steps.iter().enumerate().all(|(i, s)| *s == i as u64),
        "{how}: every step from the start"
    );
    eprintln!(
        "{how}: exit 1, {written}-byte .partial, {n} messages ({} steps) recovered",
        steps.len()
    );
}

#[test]
fn a_full_log_device_stops_the_run_and_leaves_a_recoverable_partial() {
    let dir = temp_dir("crash", "disk-full");
    // A real full file system, where this process may mount one.
    let device = dir.join("tmpfs");
    if !needs::skipped("tmpfs", "a_full_log_device_stops_the_run (its tmpfs part)") {
        let tmpfs = Tmpfs::mount(&device);
        fill_up(
            "a 1 MiB tmpfs (ENOSPC)",
            "No space left on device",
            &device,
            &dir.join("tmpfs-recovered.mcap"),
            None,
        );
        drop(tmpfs);
    }
    // Everywhere: the write refused past a file size limit.
    let device = dir.join("limited");
    fs::create_dir_all(&device).unwrap();
    fill_up(
        "a 1 MiB file size limit (RLIMIT_FSIZE, EFBIG)",
        "File too large",
        &device,
        &dir.join("limited-recovered.mcap"),
        Some(DEVICE_BYTES),
    );
    fs::remove_dir_all(&dir).unwrap();
}
