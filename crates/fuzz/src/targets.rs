//! The fuzz targets: the readers a user hands a file to. Each takes the
//! mutated bytes (also written to `input`, for the readers that take a path)
//! and a scratch folder; an `Err` from a reader is the right answer to a bad
//! file, a panic is a crash. Where a reader says it succeeded, what it
//! returned is checked too.

use std::path::{Path, PathBuf};

use railvti_analyze::batch::{BatchOptions, analyze_file};
use railvti_core::Scenario;
use railvti_core::model::support::{SLEEPER_CSV_COLUMNS, line_table};
use railvti_log as log;
use railvti_sweep as sweep;

/// One fuzz target.
pub struct Target {
    /// Its name (`tests/fuzz-regressions/<name>/`).
    pub name: &'static str,
    /// Its seed files, relative to the repository.
    pub corpus: &'static [&'static str],
    /// Reads one input.
    pub run: fn(input: &Path, bytes: &[u8], work: &Path),
}

/// The repository's root (this package is `crates/fuzz`).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const LOGS: &[&str] = &[
    "tests/fuzz-corpus/mcap/short.mcap",
    "samples/paper-baseline.mcap",
];

fn analyze(input: &Path, from_channels: bool) {
    let options = BatchOptions {
        from_channels,
        threads: 1,
        ..BatchOptions::default()
    };
    if let Ok(r) = analyze_file(input, &options) {
        assert_eq!(r.path, input, "the result names another file");
    }
}

fn analyze_records(input: &Path, _: &[u8], _: &Path) {
    analyze(input, false);
}

fn analyze_channels(input: &Path, _: &[u8], _: &Path) {
    analyze(input, true);
}

fn recover(input: &Path, _: &[u8], work: &Path) {
    if let Ok(m) = log::read_messages::<serde_json::Value>(input, log::schemas::WHEEL_RAIL) {
        m.take(100_000).for_each(drop);
    }
    let out = work.join("recovered.mcap");
    if let Ok(r) = log::recover(input, &out, true) {
        // what recover writes must be a sound log holding what it says
        let info = log::read_info(&r.output).expect("the recovered log is readable");
        assert!(info.finished_file, "the recovered log is not finished");
        assert_eq!(
            info.messages, r.messages,
            "the recovered log's message count"
        );
    }
}

fn scenario(_: &Path, bytes: &[u8], _: &Path) {
    let text = String::from_utf8_lossy(bytes);
    if let Ok(s) = Scenario::from_toml(&text, "fuzz input") {
        // a scenario that validates must survive its own resolved form
        Scenario::from_toml(&s.to_toml(), "resolved fuzz input")
            .expect("a valid scenario's resolved TOML is valid");
    }
}

fn study(input: &Path, bytes: &[u8], _: &Path) {
    let text = String::from_utf8_lossy(bytes);
    let dir = root().join("samples/studies");
    let _ = sweep::study::Study::from_toml(&text, input, &dir);
}

fn line_data(input: &Path, _: &[u8], _: &Path) {
    let path = input.to_string_lossy();
    let modulus = ["chainage_m", "modulus_mpa", "damping_kns_per_m2"];
    for (field, columns, headerless, rows) in [
        ("track.support.modulus_csv", &modulus[..], true, 2),
        (
            "track.support.sleepers_csv",
            &SLEEPER_CSV_COLUMNS[..],
            false,
            1,
        ),
    ] {
        if let Ok(t) = line_table::read(&path, field, columns, headerless, 2, rows, !headerless) {
            assert!(t.rows.len() >= rows, "{field}: fewer rows than asked");
            assert!(
                t.rows.iter().all(|r| r.len() == t.columns.len()),
                "{field}: ragged rows"
            );
            assert!(
                t.rows.windows(2).all(|w| w[0][0] < w[1][0]),
                "{field}: the chainage does not increase"
            );
        }
    }
}

/// Every target.
pub const TARGETS: &[Target] = &[
    Target {
        name: "analyze_records",
        corpus: LOGS,
        run: analyze_records,
    },
    Target {
        name: "analyze_channels",
        corpus: LOGS,
        run: analyze_channels,
    },
    Target {
        name: "recover",
        corpus: LOGS,
        run: recover,
    },
    Target {
        name: "scenario",
        corpus: &[
            "samples/paper-baseline.toml",
            "samples/hanging-sleepers.toml",
            "samples/long-line.toml",
            "samples/rail-joint.toml",
            "samples/random-profile-short.toml",
            "samples/transition-zone.toml",
            "samples/wheel-flat.toml",
        ],
        run: scenario,
    },
    Target {
        name: "study",
        corpus: &[
            "samples/studies/small.toml",
            "samples/studies/paper-modulus-dip.toml",
            "samples/studies/paper-temperature.toml",
            "samples/studies/analyze-bench-100.toml",
            "samples/studies/sampling-small.toml",
        ],
        run: study,
    },
    Target {
        name: "line_data",
        corpus: &[
            "tests/fuzz-corpus/line/modulus.csv",
            "tests/fuzz-corpus/line/sleepers.csv",
        ],
        run: line_data,
    },
];

/// The target called `name`.
pub fn target(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}
