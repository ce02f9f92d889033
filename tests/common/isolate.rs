//! Tests that change what belongs to the whole process (a child subreaper,
//! reaping every orphan, an abort that no `catch_unwind` survives) run in a
//! process of their own: this test binary again, given the one test's name.
//! All the test modules share one binary, so without this such a test would
//! reap or kill the children of the tests running beside it.

use std::process::Command;

/// Set in the child: the name of the test it runs.
const CHILD: &str = "RAILVTI_TEST_CHILD";

/// Whether this process is the child started for `test` (its full name,
/// `module::test`).
pub fn is_child(test: &str) -> bool {
    std::env::var(CHILD).as_deref() == Ok(test)
}

/// In the parent: runs `test` alone in a child process, with `env` set,
/// prints its output and panics if it failed; returns false. In that child:
/// returns true, and the test goes on to do its work. So a test begins
/// `if !isolate::in_own_process("module::test") { return; }`.
pub fn in_own_process(test: &str) -> bool {
    if is_child(test) {
        return true;
    }
    let o = Command::new(std::env::current_exe().expect("the test binary's path"))
        .args(["--exact", test, "--nocapture", "--test-threads", "1"])
        .env(CHILD, test)
        .output()
        .expect("the test binary runs again");
    let text = super::run::text(&o);
    println!("== {test}, in a process of its own\n{text}");
    assert!(
        o.status.success(),
        "{test} failed in its own process ({})",
        o.status
    );
    assert!(
        super::run::utf8(&o.stdout).contains("1 passed"),
        "{test}: the child ran no test:\n{text}"
    );
    false
}
