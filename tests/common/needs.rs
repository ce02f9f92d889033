//! What a test needs from the machine (Node.js, Python, Slurm, `script`),
//! installed when missing, and the one way to skip such a test: by name.
//!
//! A test never skips itself because something is missing: it installs it
//! (the tests run as root and reach Debian's packages), or fails saying what
//! is missing and how to get it. A user who cannot or will not give a test
//! what it needs says so by name, `RAILVTI_SKIP=slurm,node,python,script,tmpfs`
//! (`all` skips them all); each skipped test prints one line saying so.
//! `.ci/run` sets no skip.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// The names `RAILVTI_SKIP` takes.
pub const SKIPPABLE: [&str; 5] = ["node", "python", "script", "slurm", "tmpfs"];

/// Whether the user asked to skip the tests that need `what` (one of
/// [`SKIPPABLE`]); prints one line naming the test when so. Panics on a name
/// `RAILVTI_SKIP` does not know, so that a typo skips nothing silently.
pub fn skipped(what: &str, test: &str) -> bool {
    assert!(SKIPPABLE.contains(&what), "not a skippable need: {what}");
    let Ok(list) = std::env::var("RAILVTI_SKIP") else {
        return false;
    };
    let names: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .collect();
    for n in &names {
        assert!(
            *n == "all" || SKIPPABLE.contains(n),
            "RAILVTI_SKIP={list}: `{n}` is not one of all, {}",
            SKIPPABLE.join(", ")
        );
    }
    let skip = names.iter().any(|n| *n == what || *n == "all");
    if skip {
        // On the real stderr, so that it shows in a plain `cargo test`.
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED {test}: RAILVTI_SKIP names `{what}`"
        );
    }
    skip
}

/// `name` on PATH or in the sbin folders (Debian puts daemons there).
pub fn which(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/sbin", "/usr/bin", "/bin"].map(PathBuf::from))
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// Whether this process runs as root.
pub fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions.
    unsafe { libc::geteuid() == 0 }
}

/// Installs Debian `packages` with apt-get (updating the package lists once
/// if the first try fails), or panics saying what is missing (`what`) and
/// why it cannot be installed here.
pub fn apt_install(what: &str, packages: &[&str]) {
    assert!(
        is_root(),
        "{what} is missing and, not being root, this test cannot install it: \
         install the Debian packages {packages:?}, or skip this test by name (RAILVTI_SKIP)"
    );
    assert!(
        which("apt-get").is_some(),
        "{what} is missing and there is no apt-get to install {packages:?}: \
         install them, or skip this test by name (RAILVTI_SKIP)"
    );
    // One apt-get at a time in this process (dpkg takes a lock and refuses a
    // second); a failed test's poisoned lock is still a lock.
    static APT: Mutex<()> = Mutex::new(());
    let _apt = APT.lock().unwrap_or_else(|e| e.into_inner());
    let install = || {
        Command::new("apt-get")
            // another process's apt-get (a test in a process of its own): wait
            // for its dpkg lock instead of failing
            .args(["-o", "DPkg::Lock::Timeout=3600"])
            .args(["install", "-y", "--no-install-recommends"])
            .args(packages)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .output()
            .expect("apt-get runs")
    };
    let mut o = install();
    if !o.status.success() {
        // The package lists may be missing or old: update once and retry.
        let u = Command::new("apt-get")
            .args(["-o", "DPkg::Lock::Timeout=3600", "update"])
            .output()
            .expect("apt-get update runs");
        assert!(
            u.status.success(),
            "apt-get update failed:\n{}",
            super::run::text(&u)
        );
        o = install();
    }
    assert!(
        o.status.success(),
        "apt-get install {packages:?} (for {what}) failed:\n{}",
        super::run::text(&o)
    );
}

/// A command of the machine: `program` if `check_args` runs it successfully,
/// else installed from Debian's `packages` and checked again; panics if it
/// still does not run.
pub fn command(program: &str, check_args: &[&str], packages: &[&str]) -> PathBuf {
    let runs = |p: &Path| {
        Command::new(p)
            .args(check_args)
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if let Some(p) = which(program).filter(|p| runs(p)) {
        return p;
    }
    apt_install(&format!("`{program}`"), packages);
    let p = which(program)
        .unwrap_or_else(|| panic!("apt-get installed {packages:?}, yet there is no `{program}`"));
    assert!(
        runs(&p),
        "`{} {}` fails after installing {packages:?}",
        p.display(),
        check_args.join(" ")
    );
    p
}
