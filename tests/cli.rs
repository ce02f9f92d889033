//! The command line as a user meets it: the summary, `--json`, `--set`,
//! `scenario show`, and clear errors with exit code 2 for bad input.

use std::path::PathBuf;
use std::process::Command;

use crate::common::needs;
use crate::common::run::{railvti, stderr, temp_dir};

/// A short run of the built-in baseline (0.5 m of travel).
const SHORT: &[&str] = &["--set", "vehicle.end_m=26.0"];

#[test]
fn json_summary_has_the_documented_keys_and_sane_values() {
    let mut args = vec!["simulate", "--json"];
    args.extend_from_slice(SHORT);
    let o = railvti(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("stdout is one JSON object");
    for key in [
        "max_rail_deflection_mm",
        "max_contact_force_kn",
        "min_contact_force_kn",
        "dynamic_factor",
        "separations",
        "dofs",
        "steps",
        "wall_s",
    ] {
        assert!(v.get(key).is_some(), "missing key {key} in {v}");
    }
    // four 97.85 kN wheels on 62.3 MPa: Hetényi superposition gives 0.938 mm
    let w = v["max_rail_deflection_mm"].as_f64().unwrap();
    assert!((w - 0.938).abs() < 0.02, "max deflection {w}");
    assert_eq!(v["dofs"].as_u64(), Some(790));
    assert_eq!(v["separations"].as_u64(), Some(0));
    let f = v["max_contact_force_kn"].as_f64().unwrap();
    assert!(f > 97.85 && f < 100.0, "max contact force {f}");
}

#[test]
fn human_summary_names_the_peaks() {
    let mut args = vec!["simulate"];
    args.extend_from_slice(SHORT);
    let o = railvti(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    for word in [
        "max rail deflection",
        "contact force",
        "dynamic factor",
        "separations",
        "DOFs",
    ] {
        assert!(text.contains(word), "summary lacks `{word}`:\n{text}");
    }
}

#[test]
fn sample_baseline_file_is_the_built_in_default() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/paper-baseline.toml");
    let from_file = railvti(&["scenario", "show", file]);
    let built_in = railvti(&["scenario", "show"]);
    assert!(from_file.status.success(), "{}", stderr(&from_file));
    assert_eq!(from_file.stdout, built_in.stdout);
}

#[test]
fn scenario_show_round_trips_and_reflects_overrides() {
    let o = railvti(&[
        "scenario",
        "show",
        "--set",
        "track.support.modulus_mpa=10",
        "--set",
        "track.support.kind=discrete",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let s = railvti::Scenario::from_toml(&text, "shown").expect("shown scenario parses back");
    assert_eq!(s.track.support.modulus_mpa, 10.0);
    assert_eq!(
        s.track.support.kind,
        railvti::scenario::SupportKind::Discrete
    );
    assert_eq!(s.to_toml(), text);
}

/// Runs `simulate` with a scenario file and expects exit code 2 with an error
/// that names every one of `words`.
fn expect_bad_input(name: &str, toml: &str, extra: &[&str], words: &[&str]) {
    let dir = temp_dir("cli", name);
    let path = dir.join("s.toml");
    std::fs::write(&path, toml).unwrap();
    let mut args = vec!["simulate", path.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = railvti(&args);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    let e = stderr(&o);
    for w in words {
        assert!(e.contains(w), "{name}: error lacks `{w}`: {e}");
    }
    assert!(!e.contains("panicked"), "{name}: {e}");
}

#[test]
fn bad_input_is_named_with_exit_code_2() {
    expect_bad_input(
        "negative-mass",
        "[vehicle.car]\ncarbody_mass_kg = -100.0\n",
        &[],
        &["vehicle.car.carbody_mass_kg", "-100", "> 0"],
    );
    expect_bad_input(
        "zero-element",
        "[track]\nelement_length_m = 0.0\n",
        &[],
        &["track.element_length_m", "0"],
    );
    expect_bad_input(
        "wheels-off",
        "[vehicle]\nstart_m = 10.0\n",
        &[],
        &["vehicle.start_m", "10", "on the track"],
    );
    expect_bad_input(
        "dt-too-large",
        "[solver]\ndt_s = 1e-3\n",
        &[],
        &["solver.dt_s", "0.001", "contact"],
    );
    expect_bad_input(
        "sleeper-spacing",
        "[track]\nelement_length_m = 0.13\n[track.support]\nkind = \"discrete\"\n",
        &[],
        &["track.element_length_m", "0.13", "sleeper_spacing_m"],
    );
    expect_bad_input(
        "unknown-key",
        "[track]\nlenght_m = 39.0\n",
        &[],
        &["s.toml", "unknown field", "lenght_m"],
    );
    expect_bad_input("malformed", "[track\nlength_m = 39\n", &[], &["s.toml"]);
    expect_bad_input(
        "bad-set",
        "",
        &["--set", "track.length_m=-3"],
        &["track.length_m", "-3"],
    );
    expect_bad_input(
        "bad-kind",
        "",
        &["--set", "track.support.kind=floating"],
        &["floating"],
    );
    expect_bad_input(
        "both-axial",
        "[track.axial]\ntemperature_change_c = 30.0\nforce_kn = 10.0\n",
        &[],
        &["track.axial", "at most one"],
    );
    expect_bad_input(
        "missing-profile",
        "[[irregularity]]\nkind = \"measured\"\npath = \"/nonexistent/profile.csv\"\n",
        &[],
        &["irregularity.0.path", "/nonexistent/profile.csv"],
    );
}

#[test]
fn missing_scenario_file_is_bad_input() {
    let o = railvti(&["simulate", "/nonexistent/scenario.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/scenario.toml"));
}

#[test]
fn divergence_stops_with_time_and_reason_and_exit_code_1() {
    // a 2 mm dip with a penetration limit below what the dip causes
    let o = railvti(&[
        "simulate",
        "--set",
        "irregularity=[{kind=\"v_dip\",x_m=30.0,depth_mm=2.0}]",
        "--set",
        "solver.max_penetration_mm=0.15",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("diverged at t = 0.10"), "{e}");
    assert!(e.contains("penetrat"), "{e}");
}

#[test]
fn reproduce_quick_runs_the_whole_pipeline() {
    // three moduli instead of twelve: sweeps, analysis, plots and the report
    let dir = temp_dir("cli", "reproduce");
    let out = dir.join("repro");
    let o = railvti(&[
        "reproduce",
        "--quick",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = std::fs::read_to_string(out.join("REPORT.md")).expect("REPORT.md written");
    // every published case has a computed fit beside it
    for case in [
        "| 20 t, 0 mm |",
        "| 20 t, 2 mm |",
        "| 4 t, 1 mm |",
        "| 60 C, 1020 kN tension |",
        "| 60 C, 1020 kN compression |",
    ] {
        let line = report
            .lines()
            .find(|l| l.starts_with(case))
            .unwrap_or_else(|| panic!("no row {case}"));
        assert!(
            !line.contains("no fit") && !line.contains("not computed"),
            "{line}"
        );
        assert_eq!(line.matches(" | ").count(), 8, "{line}");
    }
    for plot in [
        "fig5_rail_deflection_mid_track.png",
        "fig5_contact_force.svg",
        "rd_mm_per_t_vs_track.support.modulus_mpa.png",
        "max_rail_deflection_mm_vs_track.support.modulus_mpa.svg",
    ] {
        let len = std::fs::metadata(out.join("plots").join(plot))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 1000, "plot {plot} missing or empty");
    }
    // the logs are there for anyone to analyze further
    let logs = std::fs::read_dir(out.join("runs/fig7-table2-dips"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "mcap")
        })
        .count();
    assert_eq!(logs, 3 * 3 * 2);
    // a second call reuses the complete runs (resumable) and rewrites the report
    let again = railvti(&[
        "reproduce",
        "--quick",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(again.status.success(), "{}", stderr(&again));
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&again.stdout),
        String::from_utf8_lossy(&again.stderr)
    );
    assert!(said.contains("18 runs; 18 already complete"), "{said}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run of the baseline at 10 km/h: 68 400 steps (3.42 s simulated), 3-6 s
/// of wall time here, longer than the 2 s after which a terminal would show
/// the progress bar.
const LONGER: &[&str] = &["--set", "vehicle.speed_kmh=10"];

#[test]
fn a_long_run_whose_stderr_is_not_a_terminal_prints_only_the_summary() {
    let mut args = vec!["simulate"];
    args.extend_from_slice(LONGER);
    let o = railvti(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    // Nothing on stderr, and stdout is the summary as before: six lines, no
    // bar, no carriage return, no escape sequence.
    assert_eq!(stderr(&o), "");
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(!text.contains(['\r', '\x1b', '>']), "{text:?}");
    let lines: Vec<&str> = text.lines().collect();
    let starts = [
        "railvti ",
        "  max rail deflection  ",
        "  contact force        max ",
        "  dynamic factor       ",
        "  790 DOFs x 68400 steps in ",
        "  peak memory          ",
    ];
    assert_eq!(lines.len(), starts.len(), "{text}");
    for (line, start) in lines.iter().zip(starts) {
        assert!(line.starts_with(start), "`{line}` should start `{start}`");
    }
    assert!(lines[0].ends_with("scenario `paper-baseline`: complete"));
}

/// Runs `railvti ARGS` with stdout and stderr on a pseudo-terminal (util-linux
/// `script`, installed from Debian's `bsdutils` when missing), with the bar
/// shown from the first steps (`RAILVTI_PROGRESS_AFTER_S=0`) so that what is
/// drawn does not depend on the machine's speed; `None` when the user skips
/// the tests that need `script`.
fn railvti_on_a_terminal(test: &str, args: &[&str]) -> Option<(Option<i32>, String)> {
    if needs::skipped("script", test) {
        return None;
    }
    let script = needs::command("script", &["-qec", "true", "/dev/null"], &["bsdutils"]);
    let mut line = format!("'{}'", env!("CARGO_BIN_EXE_railvti"));
    for a in args {
        line.push_str(&format!(" '{a}'"));
    }
    let o = Command::new(script)
        .args(["-qec", &line, "/dev/null"])
        .env("RAILVTI_PROGRESS_AFTER_S", "0")
        .stdin(std::process::Stdio::null())
        .output()
        .expect("script runs");
    Some((
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    ))
}

#[test]
fn on_a_terminal_a_long_run_shows_progress_then_clears_it() {
    let mut args = vec!["simulate", "--json"];
    args.extend_from_slice(LONGER);
    let Some((code, out)) = railvti_on_a_terminal("on_a_terminal_a_long_run_shows_progress", &args)
    else {
        return;
    };
    assert_eq!(code, Some(0), "{out:?}");
    // The summary comes after the last erase of the bar's line, on a clean line.
    let clear = "\r\x1b[2K";
    let after = out.rsplit(clear).next().unwrap();
    let v: serde_json::Value = serde_json::from_str(after.trim_end())
        .unwrap_or_else(|e| panic!("{e}: the output ends {after:?}"));
    assert_eq!(v["status"], "complete");
    let bar = &out[..out.len() - after.len()];
    for part in [" m  ", "/3.42 s  ", "x real time  ", "s left"] {
        assert!(bar.contains(part), "no `{part}` in the bar: {bar:?}");
    }
    assert!(bar.ends_with(clear));
}

#[test]
fn on_a_terminal_quiet_prints_no_progress() {
    let mut args = vec!["simulate", "--json", "--quiet"];
    args.extend_from_slice(LONGER);
    let Some((code, out)) = railvti_on_a_terminal("on_a_terminal_quiet_prints_no_progress", &args)
    else {
        return;
    };
    assert_eq!(code, Some(0), "{out:?}");
    assert!(!out.contains(['\x1b', '>']), "{out:?}");
    let v: serde_json::Value = serde_json::from_str(out.trim_end()).unwrap();
    assert_eq!(v["status"], "complete");
    if v["wall_s"].as_f64().unwrap() < 2.5 {
        eprintln!("the run was too short for a bar to be drawn anyway");
    }
}

/// The 10 MPa, 2 mm dip run of `samples/studies/small.toml`, cut to 0.5 m of travel.
const DIPPED_10_MPA: &[&str] = &[
    "--set",
    "track.support.modulus_mpa=10",
    "--set",
    "vehicle.start_m=25.5",
    "--set",
    "vehicle.end_m=27.5",
    "--set",
    "irregularity=[{kind=\"v_dip\", x_m=27.0, depth_mm=2.0, length_m=1.0}]",
];

/// Simulates `args` into `dir/run.mcap`; returns the log and `--json`'s summary.
fn simulate_logged(dir: &std::path::Path, args: &[&str]) -> (PathBuf, serde_json::Value) {
    let log = dir.join("run.mcap");
    let mut all = vec!["simulate", "--json", "-o", log.to_str().unwrap()];
    all.extend_from_slice(args);
    let o = railvti(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    (log, serde_json::from_slice(&o.stdout).unwrap())
}

#[test]
fn analyze_gives_the_peaks_of_simulate_to_the_bit() {
    let dir = temp_dir("cli", "analyze-bits");
    let (log, summary) = simulate_logged(&dir, DIPPED_10_MPA);
    let keys = ["max_rail_deflection_mm", "max_contact_force_kn"];
    // from the log's railvti.peaks record, and again from its channels
    for (how, extra) in [("record", None), ("channels", Some("--from-channels"))] {
        let out = dir.join(how);
        let mut args = vec!["analyze", log.to_str().unwrap(), "--format", "json"];
        args.extend(["--out", out.to_str().unwrap()]);
        args.extend(extra);
        let o = railvti(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let peaks: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("peaks.json")).unwrap())
                .unwrap();
        for k in keys {
            let (a, s) = (peaks[0][k].as_f64().unwrap(), summary[k].as_f64().unwrap());
            println!("{how}: {k} analyze {a:?}, simulate {s:?}");
            assert_eq!(
                a.to_bits(),
                s.to_bits(),
                "{how}: {k}: analyze {a:?}, simulate {s:?}"
            );
        }
        // the dependent peaks follow
        let rd = peaks[0]["rd_mm_per_t"].as_f64().unwrap();
        assert_eq!(rd, summary["rd_mm_per_t"].as_f64().unwrap(), "{how}");
    }
    // the line table's maxima too
    let csv = dir.join("line.csv");
    let o = railvti(&[
        "analyze",
        "line",
        log.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for k in keys {
        let j = header.iter().position(|h| *h == k).unwrap();
        let max = text
            .lines()
            .skip(1)
            .filter_map(|l| l.split(',').nth(j)?.parse::<f64>().ok())
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            max.to_bits(),
            summary[k].as_f64().unwrap().to_bits(),
            "line: {k}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn analyze_line_lists_hot_spots_thresholds_and_plots() {
    let dir = temp_dir("cli", "analyze-line");
    let (log, summary) = simulate_logged(&dir, DIPPED_10_MPA);
    let log = log.to_str().unwrap();
    let (parquet, png, svg) = (
        dir.join("line.parquet"),
        dir.join("e.png"),
        dir.join("e.svg"),
    );
    let o = railvti(&[
        "analyze",
        "line",
        log,
        "--top",
        "2",
        "--threshold",
        "max_contact_force_kn=120",
        "--threshold",
        "min_contact_force_kn=1000",
        "--out",
        parquet.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    println!("{out}");
    assert!(out.contains("391 bins of 0.1 m"), "{out}");
    // two hot spots per quantity, the first the run's peak at the dip
    let force_rows: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with("max_contact_force_kn ") && !l.contains("120"))
        .collect();
    assert_eq!(force_rows.len(), 2, "{out}");
    let first: Vec<&str> = force_rows[0].split_whitespace().collect();
    assert_eq!(first[1], "1");
    let x: f64 = first[2].parse().unwrap();
    assert!(
        (x - 27.0).abs() <= 0.5,
        "peak force at {x} m, the dip at 27 m"
    );
    let peak = summary["max_contact_force_kn"].as_f64().unwrap();
    assert!(first[3].parse::<f64>().unwrap() > 0.999 * peak);
    // the exceeded threshold is listed with its stretch, the other one is nowhere
    assert!(out.contains("thresholds exceeded"), "{out}");
    assert!(
        out.contains("min_contact_force_kn > 1000: nowhere"),
        "{out}"
    );
    assert!(std::fs::metadata(&parquet).unwrap().len() > 1000);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    // an SVG, and no threshold
    let o = railvti(&["analyze", "line", log, "--plot", svg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn analyze_line_names_bad_arguments_with_exit_code_2() {
    let dir = temp_dir("cli", "analyze-line-bad");
    let (log, _) = simulate_logged(&dir, SHORT);
    let log = log.to_str().unwrap();
    for (args, words) in [
        (
            vec!["--threshold", "max_force=200"],
            vec![
                "--threshold max_force=200",
                "max_contact_force_kn",
                "max_rail_deflection_mm",
            ],
        ),
        (
            vec!["--threshold", "max_contact_force_kn"],
            vec!["COLUMN=VALUE"],
        ),
        (
            vec!["--threshold", "max_contact_force_kn=lots"],
            vec!["lots"],
        ),
        (vec!["--out", "line.txt"], vec!["--out", ".csv"]),
        (vec!["--plot", "plot.pdf"], vec!["--plot", ".png"]),
    ] {
        let mut all = vec!["analyze", "line", log];
        all.extend(&args);
        let o = railvti(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        for w in words {
            assert!(
                stderr(&o).contains(w),
                "{args:?}: `{w}` not in {}",
                stderr(&o)
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
