//! Non-uniform track in the log and in `analyze line`: the support along the
//! line in `/line/envelope` (per bin the modulus and the rail's bending
//! factor, per sleeper its values, void and void closings/openings), the void
//! totals on `/solver/step`, and the support modulus column and right-hand
//! axis of `analyze line`. Runs the built binary on scenarios written to a
//! temporary directory.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use railvti::log::messages::{LineEnvelope, SleeperEnvelope, SolverStep};
use railvti::log::read_messages;
use railvti::log::schemas::{LINE_ENVELOPE, SOLVER_STEP};

use crate::common::schema_subset;

use crate::common::run;
use run::{railvti, s, temp_dir, text};

fn messages<T: serde::de::DeserializeOwned>(path: &Path, topic: &str) -> Vec<T> {
    read_messages::<T>(path, topic)
        .unwrap()
        .map(|m| m.unwrap().1)
        .collect()
}

/// `simulate FILE --json -o LOG EXTRA...`: the summary.
fn simulate(scenario: &Path, log: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["simulate", s(scenario), "--json", "-o", s(log)];
    args.extend_from_slice(extra);
    let o = railvti(&args);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Every message of `path` against its channel's embedded schema.
fn validate_all(path: &Path) {
    let bytes = fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut schemas = BTreeMap::new();
    for c in summary.channels.values() {
        let schema = c.schema.as_ref().unwrap();
        let v: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        schema_subset::check_supported(&v, &schema.name).unwrap();
        schemas.insert(c.topic.clone(), v);
    }
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if let Err(e) = schema_subset::validate(&schemas[&m.channel.topic], &v, "message") {
            panic!("{}: {e}\n{v}", m.channel.topic);
        }
    }
}

/// Every sleeper of the envelope's parts, in chainage order.
fn sleepers(log: &Path) -> Vec<SleeperEnvelope> {
    let parts: Vec<LineEnvelope> = messages(log, LINE_ENVELOPE);
    assert!(!parts.is_empty());
    parts.into_iter().flat_map(|p| p.sleepers).collect()
}

/// A CSV's column `name` (a number, None where empty) by its `chainage_m`.
fn csv_column(path: &Path, name: &str) -> Vec<(f64, Option<f64>)> {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (x, c) = (
        header.iter().position(|h| *h == "chainage_m").unwrap(),
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}")),
    );
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            (cells[x].parse().unwrap(), cells[c].parse().ok())
        })
        .collect()
}

/// The value of `column` at chainage `x`.
fn at(column: &[(f64, Option<f64>)], x: f64) -> f64 {
    column
        .iter()
        .find(|(c, _)| (c - x).abs() < 1e-9)
        .and_then(|(_, v)| *v)
        .unwrap_or_else(|| panic!("no value at {x} m"))
}

/// Discrete Table 1 track, 60 m, with three hanging sleepers of 1, 2 and 1 mm.
const HANGING: &str = r#"
name = "hanging-log"

[track]
length_m = 60.0

[track.support]
kind = "discrete"

[[track.support.sleepers]]
from_m = 34.5
to_m = 34.5
void_mm = 1.0

[[track.support.sleepers]]
from_m = 35.1
to_m = 35.1
void_mm = 2.0

[[track.support.sleepers]]
from_m = 35.7
to_m = 35.7
void_mm = 1.0

[vehicle]
start_m = 28.0
end_m = 42.0
"#;

#[test]
fn hanging_sleepers_are_in_the_envelope_the_solver_channel_and_analyze_line() {
    let dir = temp_dir("nonuniform", "hanging");
    let scenario = dir.join("hanging.toml");
    fs::write(&scenario, HANGING).unwrap();
    let (log, bare_log) = (dir.join("run.mcap"), dir.join("bare.mcap"));
    let summary = simulate(&scenario, &log, &[]);
    let bare = simulate(
        &scenario,
        &bare_log,
        &["--set", "track.support.sleepers=[]"],
    );
    let count = |v: &serde_json::Value, k: &str| v[k].as_u64().unwrap();
    let (closings, openings) = (
        count(&summary, "void_closings"),
        count(&summary, "void_openings"),
    );
    println!("voids closed {closings} times, opened {openings} times");
    assert!(closings > 0, "the voids never closed: {summary}");
    assert_eq!(
        (count(&bare, "void_closings"), count(&bare, "void_openings")),
        (0, 0)
    );

    // the envelope: each sleeper's void, the others bonded
    let all = sleepers(&log);
    let voids = [(34.5, 1e-3), (35.1, 2e-3), (35.7, 1e-3)];
    let void_at = |x: f64| voids.iter().find(|v| (v.0 - x).abs() < 1e-9).map(|v| v.1);
    assert_eq!(all.len(), 100, "sleepers at 0.3, 0.9, ..., 59.7 m");
    for sl in &all {
        assert_eq!(sl.void_m, void_at(sl.x_m), "sleeper at {} m", sl.x_m);
        assert!(!sl.missing, "sleeper at {} m", sl.x_m);
        assert_eq!(
            (
                sl.pad_stiffness_n_per_m,
                sl.ballast_stiffness_n_per_m,
                sl.sleeper_mass_kg
            ),
            (200e6, 46e6, 150.0),
            "sleeper at {} m",
            sl.x_m
        );
        if sl.void_m.is_none() {
            assert_eq!((sl.void_closings, sl.void_openings), (0, 0));
        }
    }
    // the closings and openings per sleeper add up to the summary's
    let sum = |f: fn(&SleeperEnvelope) -> u64| all.iter().map(f).sum::<u64>();
    assert_eq!(sum(|s| s.void_closings), closings);
    assert_eq!(sum(|s| s.void_openings), openings);
    // the neighbours of the voids carry more than without them
    let bare_all = sleepers(&bare_log);
    assert!(bare_all.iter().all(|s| s.void_m.is_none()));
    let ballast = |list: &[SleeperEnvelope], x: f64| {
        list.iter()
            .find(|s| (s.x_m - x).abs() < 1e-9)
            .and_then(|s| s.max_ballast_force_n)
            .unwrap()
    };
    for x in [33.9, 36.3] {
        let (with, without) = (ballast(&all, x), ballast(&bare_all, x));
        println!("max ballast force at {x} m: {with:.0} N with the voids, {without:.0} N without");
        assert!(with > without, "at {x} m: {with} N vs {without} N");
    }

    // the solver channel counts as it goes; its last message has the totals
    let solver: Vec<SolverStep> = messages(&log, SOLVER_STEP);
    let last = solver.last().unwrap();
    assert_eq!(
        (last.void_closings, last.void_openings),
        (closings, openings)
    );
    assert!(
        solver
            .windows(2)
            .all(|w| w[1].void_closings >= w[0].void_closings)
    );
    assert_eq!((solver[0].void_closings, solver[0].void_openings), (0, 0));
    validate_all(&log);

    // analyze line: the modulus column (MPa), 0 at a hanging sleeper
    let csv = dir.join("line.csv");
    let svg = dir.join("line.svg");
    let o = railvti(&[
        "analyze",
        "line",
        s(&log),
        "--out",
        s(&csv),
        "--plot",
        s(&svg),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("support_modulus_mpa 0 to 62.33 MPa"),
        "the support's range is not printed:\n{out}"
    );
    let modulus = csv_column(&csv, "support_modulus_mpa");
    let equivalent = 200e6 * 46e6 / 246e6 / 0.6 / 1e6;
    // bins of the sleeper spacing centred at 0, 0.6, ..., midway between
    // sleepers: the softer neighbour's, so 0 beside each hanging sleeper
    for x in [34.2, 34.8, 35.4, 36.0] {
        assert_eq!(at(&modulus, x), 0.0, "at {x} m");
    }
    for x in [30.0, 33.6, 36.6, 40.2] {
        let k = at(&modulus, x);
        assert!((k - equivalent).abs() < 1e-9, "at {x} m: {k} MPa");
    }
    // the plot: force and deflection with the modulus on a right-hand axis
    let plot = fs::read_to_string(&svg).unwrap();
    assert!(
        plot.contains("support modulus (MPa)"),
        "no right-hand axis title"
    );
    assert!(
        plot.contains("support_modulus_mpa (right)"),
        "no legend entry"
    );
    assert!(plot.contains("force (kN)") && plot.contains("rail deflection (mm"));
    fs::remove_dir_all(&dir).unwrap();
}

/// Continuous track, 60 m: 40 MPa, a ramp to 140 MPa over 20-30 m, 140 MPa
/// on, and a joint of a quarter of the rail's EI at 45 m.
const RAMP: &str = r#"
name = "ramp-log"

[track]
length_m = 60.0

[track.support]
kind = "continuous"
modulus_mpa = 40.0

[[track.support.ramps]]
from_m = 20.0
to_m = 30.0
from_modulus_mpa = 40.0
to_modulus_mpa = 140.0

[[track.support.sections]]
from_m = 30.0
to_m = 60.0
modulus_mpa = 140.0

[[track.joints]]
x_m = 45.0
length_m = 0.2
bending_stiffness_factor = 0.25

[vehicle]
start_m = 28.0
end_m = 29.0

[output]
envelope_step_m = 0.5
"#;

#[test]
fn the_envelope_follows_a_ramp_and_a_joint() {
    let dir = temp_dir("nonuniform", "ramp");
    let scenario = dir.join("ramp.toml");
    fs::write(&scenario, RAMP).unwrap();
    let log = dir.join("run.mcap");
    simulate(&scenario, &log, &[]);
    let parts: Vec<LineEnvelope> = messages(&log, LINE_ENVELOPE);
    let bins: Vec<_> = parts.iter().flat_map(|p| &p.bins).collect();
    assert_eq!(bins.len(), 121);
    assert!(parts.iter().all(|p| p.sleepers.is_empty()));
    let bin = |x: f64| {
        bins.iter()
            .find(|b| b.x_m == x)
            .unwrap_or_else(|| panic!("no bin at {x} m"))
    };
    for (x, k) in [
        (10.0, 40e6),
        (20.0, 40e6),
        (22.5, 65e6),
        (25.0, 90e6),
        (27.5, 115e6),
        (30.0, 140e6),
        (50.0, 140e6),
    ] {
        assert_eq!(bin(x).support_modulus_n_per_m2, k, "at {x} m");
    }
    // the joint's elements (middles 44.95 and 45.05) lie in the bin of 45 m only
    for (x, f) in [(44.5, 1.0), (45.0, 0.25), (45.5, 1.0), (10.0, 1.0)] {
        assert_eq!(bin(x).bending_stiffness_factor, f, "at {x} m");
    }
    validate_all(&log);
    // and the line table in MPa
    let csv = dir.join("line.csv");
    let o = railvti(&["analyze", "line", s(&log), "--out", s(&csv)]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("support_modulus_mpa 40 to 140 MPa"), "{out}");
    let modulus = csv_column(&csv, "support_modulus_mpa");
    assert_eq!(at(&modulus, 25.0), 90.0);
    assert_eq!(at(&modulus, 50.0), 140.0);
    fs::remove_dir_all(&dir).unwrap();
}
