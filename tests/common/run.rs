//! Running the built binary: the one definition of the helpers every
//! command-line test module shares.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output};
use std::time::Duration;

/// A `railvti` command in the repository's root (so `samples/...` resolve).
pub fn command() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_railvti"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// `railvti ARGS...` in the repository's root, run to its end.
pub fn railvti(args: &[&str]) -> Output {
    command()
        .args(args)
        .output()
        .expect("the railvti binary runs")
}

/// Exit code, stdout and stderr of `o`, for a failure message.
pub fn text(o: &Output) -> String {
    format!(
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Stderr of `o`.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Bytes as text (lossy), for printing a program's output.
pub fn utf8(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

/// A fresh temporary folder `railvti-{module}-{name}-{pid}`: `module` keeps
/// the test modules of the one test binary (one process id) apart.
pub fn temp_dir(module: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railvti-{module}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Waits for an event made by `child` (bytes written, a row appended): polls
/// `ready` every millisecond until it gives a value. The wait is bounded by
/// the child's life, never by the clock: once the child has exited (and
/// `ready` still gives nothing), it returns the child's exit status.
pub fn wait_for_event<T>(
    child: &mut Child,
    mut ready: impl FnMut() -> Option<T>,
) -> Result<T, ExitStatus> {
    loop {
        if let Some(v) = ready() {
            return Ok(v);
        }
        if let Some(status) = child.try_wait().expect("the child can be waited for") {
            return ready().ok_or(status);
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Sends `signal` to `child` (SIGSTOP, SIGCONT, SIGKILL, SIGINT, ...).
pub fn signal(child: &Child, signal: i32) {
    // SAFETY: kill(2) on the pid of a child this test spawned and has not
    // yet reaped.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, signal) };
    assert_eq!(rc, 0, "kill({}, {signal})", child.id());
}
