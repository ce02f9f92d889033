//! `railvti degrade SCENARIO --out DIR` from the command line: a loop killed
//! after its second step resumes to the uninterrupted loop to the bit, the
//! logged passages are run logs, and bad input exits 2 naming the key (the
//! loop's physics is checked in crates/degrade/tests/loop_checks.rs).

use std::fs;
use std::process::{Command, Stdio};

use crate::common::run::{self, railvti, s, temp_dir, text};

/// A short loop: the Table 1 car over a dipped weld on 80 m of discrete
/// track, 1e5 axle passes in steps of at most 0.5 mm (about 5 steps).
const LOOP: &str = "name = \"short-loop\"\n[track]\nlength_m = 80.0\nboundary = \"free\"\n\
    [track.support]\nkind = \"discrete\"\n[[irregularity]]\nkind = \"v_dip\"\nx_m = 40.0\n\
    depth_mm = 0.5\nlength_m = 1.0\n[vehicle]\nspeed_kmh = 160.0\nstart_m = 24.0\nend_m = 75.0\n\
    [degradation]\naxle_passes = 1e5\nmax_increment_mm = 0.5\n";

#[test]
fn a_killed_loop_resumes_to_the_uninterrupted_loop_to_the_bit() {
    let dir = temp_dir("degrade_loop", "kill");
    let scenario = dir.join("loop.toml");
    fs::write(&scenario, LOOP).unwrap();
    let whole = dir.join("whole");
    let o = railvti(&["degrade", s(&scenario), "--out", s(&whole), "--json", "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let steps = summary["steps"].as_u64().unwrap();
    assert!(steps >= 4, "{summary}");
    assert_eq!(summary["axle_passes"], 1e5);
    // the first and last passages are logged by default, as run logs
    let logs = summary["logs"].as_array().unwrap();
    assert_eq!(logs.len(), 2, "{summary}");
    for l in logs {
        let info = railvti::log::read_info(l.as_str().unwrap().as_ref()).unwrap();
        assert!(info.finished_file && info.messages > 0);
    }
    let record = fs::read_to_string(whole.join("degradation.jsonl")).unwrap();
    // the loop's log: a step message and a sleepers message per step
    assert_eq!(summary["log"], s(&whole.join("degradation.mcap")));
    let info = railvti::log::read_info(&whole.join("degradation.mcap")).unwrap();
    assert!(info.finished_file);
    assert_eq!(info.messages, 2 * steps);

    // killed once its second step is recorded (an event: the record's
    // second line), then run again into the same folder
    let cut = dir.join("cut");
    let mut child = Command::new(env!("CARGO_BIN_EXE_railvti"))
        .args([
            "degrade",
            s(&scenario),
            "--out",
            s(&cut),
            "-q",
            "--log-steps",
            "none",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let recorded = cut.join("degradation.jsonl");
    let two_steps = || {
        fs::read_to_string(&recorded)
            .ok()
            .filter(|t| t.matches('\n').count() >= 2)
            .map(|_| ())
    };
    if let Err(status) = run::wait_for_event(&mut child, two_steps) {
        panic!("the loop ended ({status:?}) before it recorded two steps");
    }
    run::signal(&child, libc::SIGKILL);
    child.wait().unwrap();
    let before = fs::read_to_string(&recorded).unwrap();
    assert!(
        before.lines().count() < steps as usize,
        "the kill came after the end"
    );
    let o = railvti(&[
        "degrade",
        s(&scenario),
        "--out",
        s(&cut),
        "--log-steps",
        "none",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("resumed"), "{}", text(&o));
    assert_eq!(fs::read_to_string(&recorded).unwrap(), record);
    // a record damaged in its middle is refused, naming the line
    let lines: Vec<&str> = record.lines().collect();
    let damaged = format!("{}\n{}x\n{}\n", lines[0], &lines[1][..10], lines[2]);
    fs::write(&recorded, damaged).unwrap();
    let o = railvti(&["degrade", s(&scenario), "--out", s(&cut)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("degradation.jsonl: line 2"),
        "{}",
        text(&o)
    );
    // every step's passage reruns alone: its scenario file is a scenario
    let last = dir.join(format!("cut/steps/{:04}/traffic.0.toml", steps - 1));
    let o = railvti(&["scenario", "show", s(&last)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_naming_the_key() {
    let dir = temp_dir("degrade_loop", "bad");
    let scenario = dir.join("loop.toml");
    fs::write(&scenario, LOOP).unwrap();
    let sc = s(&scenario);
    let out = dir.join("out");
    let o = s(&out);
    for (args, want) in [
        (vec!["degrade", sc], "--out DIR is required"),
        (vec!["degrade", "--out", o], "no [degradation] table"),
        (
            vec![
                "degrade",
                sc,
                "--out",
                o,
                "--set",
                "degradation.max_increment_mm=0",
            ],
            "degradation.max_increment_mm",
        ),
        (
            vec![
                "degrade",
                sc,
                "--out",
                o,
                "--set",
                "degradation.axle_passes=0",
            ],
            "degradation.axle_passes",
        ),
        (
            vec![
                "degrade",
                sc,
                "--out",
                o,
                "--set",
                "degradation.settlement={law=\"varandas\",beta=-1}",
            ],
            "degradation.settlement.beta",
        ),
        (
            vec![
                "degrade",
                sc,
                "--out",
                o,
                "--set",
                "degradation.settlement={law=\"sato\"}",
            ],
            "gamma_mm",
        ),
        (
            vec![
                "degrade",
                sc,
                "--out",
                o,
                "--set",
                "track.support.sections=[{from_m=60.0,to_m=70.0,modulus_mpa=60.0}]",
            ],
            "both sleepers and a continuous foundation",
        ),
        (
            vec!["degrade", sc, "--out", o, "--log-steps", "first"],
            "--log-steps",
        ),
    ] {
        let r = railvti(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", text(&r));
        assert!(text(&r).contains(want), "{args:?}: {}", text(&r));
    }
    // a folder holding the loop of another scenario
    fs::create_dir_all(&out).unwrap();
    fs::write(out.join("scenario.toml"), "name = \"other\"\n").unwrap();
    fs::write(out.join("degradation.jsonl"), "").unwrap();
    let r = railvti(&["degrade", sc, "--out", o]);
    assert_eq!(r.status.code(), Some(2), "{}", text(&r));
    assert!(text(&r).contains("scenario.toml"), "{}", text(&r));
    fs::remove_dir_all(&dir).unwrap();
}
