//! The Python package (`python/`, the extension crate `crates/python`),
//! built and tested as a user installs it: a virtual environment outside the
//! clone (`RAILVTI_PY_VENV`, default `~/.cache/railvti-py`) gets maturin,
//! pytest, NumPy and polars from PyPI, then `pip install ./python` builds
//! the extension (with this build's target folder, so the crates it shares
//! with `railvti` are not built again), and pytest runs `python/tests`
//! against this build's `railvti` binary. A machine without `python3` and
//! `venv` gets them from Debian's packages; `RAILVTI_SKIP=python` skips it.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::needs;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// What pytest needs from PyPI (maturin builds the extension).
const PACKAGES: &[&str] = &[
    "maturin>=1.16,<2",
    "pytest>=8",
    "numpy>=1.21",
    "polars>=1.0",
];

fn venv() -> PathBuf {
    std::env::var_os("RAILVTI_PY_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            let home = std::env::var_os("HOME").expect("HOME is set");
            Path::new(&home).join(".cache/railvti-py")
        })
}

/// The target folder this test was built in (`<target>/release/railvti`).
fn target_dir() -> PathBuf {
    let bin = Path::new(env!("CARGO_BIN_EXE_railvti"));
    bin.parent()
        .and_then(Path::parent)
        .expect("the binary lies in <target>/<profile>/")
        .to_path_buf()
}

fn run(what: &str, cmd: &mut Command) {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    println!("== {what}\n{text}");
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{text}",
        out.status
    );
}

#[test]
fn python_package_builds_installs_and_passes_its_tests() {
    if needs::skipped(
        "python",
        "python_package_builds_installs_and_passes_its_tests",
    ) {
        return;
    }
    // python3 with venv and ensurepip (Debian splits them into python3-venv)
    needs::command(
        "python3",
        &["-c", "import venv, ensurepip"],
        &["python3", "python3-venv"],
    );
    let venv = venv();
    let bin = venv.join("bin");
    if !bin.join("python").is_file() {
        run(
            "python3 -m venv",
            Command::new("python3").arg("-m").arg("venv").arg(&venv),
        );
    }
    let python = bin.join("python");
    run(
        "pip install (PyPI)",
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
            ])
            .args(PACKAGES),
    );
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    run(
        "pip install ./python (maturin, release)",
        Command::new(&python)
            .current_dir(ROOT)
            .env("PATH", &path)
            .env("CARGO_TARGET_DIR", target_dir())
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "--no-build-isolation",
                "--no-deps",
                "--force-reinstall",
                "./python",
            ]),
    );
    run(
        "pytest python/tests",
        Command::new(&python)
            .current_dir(ROOT)
            .env("PATH", &path)
            .env("RAILVTI_BIN", env!("CARGO_BIN_EXE_railvti"))
            .args([
                "-m",
                "pytest",
                "-q",
                "-rA",
                "-s",
                "-p",
                "no:cacheprovider",
                "python/tests",
            ]),
    );
}
