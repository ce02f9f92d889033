//! `railvti receptance` from the command line: its JSON, its files, the
//! overlay of a measured curve and its errors (the physics of the solve is
//! checked in crates/core/tests/receptance.rs).

use crate::common::run;

use run::{railvti, stderr, temp_dir, text};

fn json(args: &[&str]) -> serde_json::Value {
    let o = railvti(args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {}", text(&o)))
}

#[test]
fn json_reports_the_track_resonance_and_on_sleepers_the_pinned_pinned_frequency() {
    let continuous = json(&["receptance", "--points", "200", "--json"]);
    let f = continuous["track_resonance_hz"].as_f64().unwrap();
    assert!(
        (50.0..400.0).contains(&f),
        "continuous track resonance {f} Hz"
    );
    assert!(continuous["pinned_pinned_hz"].is_null(), "{continuous}");
    assert_eq!(continuous["support"], "continuous");
    let discrete = json(&[
        "receptance",
        "--set",
        "track.support.kind=\"discrete\"",
        "--points",
        "300",
        "--json",
    ]);
    assert_eq!(discrete["support"], "discrete");
    let pp = discrete["pinned_pinned_hz"].as_f64().unwrap();
    assert!((900.0..2000.0).contains(&pp), "pinned-pinned {pp} Hz");
    assert!(discrete["track_resonance_hz"].as_f64().unwrap() < pp);
    let over = discrete["pinned_pinned_over_sleeper_hz"].as_f64().unwrap();
    assert!(over > 0.9 * pp, "antiresonance {over} Hz vs {pp} Hz");
}

#[test]
fn out_writes_tables_plot_and_log_and_keeps_them_without_force() {
    let dir = temp_dir("receptance", "out");
    let d = dir.to_str().unwrap();
    let o = railvti(&[
        "receptance",
        "--points",
        "60",
        "--response-at",
        "20.0",
        "--out",
        d,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    for f in [
        "receptance.csv",
        "receptance.json",
        "receptance.parquet",
        "receptance.png",
        "receptance.mcap",
    ] {
        let len = std::fs::metadata(dir.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 100, "{f}: {len} bytes\n{}", text(&o));
    }
    let csv = std::fs::read_to_string(dir.join("receptance.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in [
        "frequency_hz",
        "point_magnitude_m_per_n",
        "transfer_phase_deg",
    ] {
        assert!(header.contains(c), "{header}");
    }
    assert_eq!(csv.lines().count(), 61, "a header and 60 rows");
    let before = std::fs::read(dir.join("receptance.csv")).unwrap();
    let again = railvti(&["receptance", "--points", "30", "--out", d]);
    assert_eq!(again.status.code(), Some(2), "{}", text(&again));
    assert!(stderr(&again).contains("receptance."), "{}", text(&again));
    assert_eq!(std::fs::read(dir.join("receptance.csv")).unwrap(), before);
    let forced = railvti(&["receptance", "--points", "30", "--out", d, "--force"]);
    assert_eq!(forced.status.code(), Some(0), "{}", text(&forced));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_curve_compared_with_itself_differs_by_nothing_and_another_beam_by_something() {
    let dir = temp_dir("receptance", "measured");
    let d = dir.to_str().unwrap();
    let o = railvti(&["receptance", "--points", "80", "--out", d]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let own = dir.join("receptance.csv");
    let own = own.to_str().unwrap();
    let same = json(&["receptance", "--points", "80", "--measured", own, "--json"]);
    let rms = same["measured"]["rms_log10_difference"].as_f64().unwrap();
    assert!(rms < 1e-6, "the same track: RMS log difference {rms}");
    assert_eq!(same["measured"]["points"], 80);
    let other = json(&[
        "receptance",
        "--points",
        "80",
        "--set",
        "track.rail.beam=\"timoshenko\"",
        "--measured",
        own,
        "--json",
    ]);
    let rms = other["measured"]["rms_log10_difference"].as_f64().unwrap();
    assert!(
        rms > 0.005,
        "Timoshenko against Euler-Bernoulli: RMS log difference {rms}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_requests_exit_2_naming_the_option_and_value() {
    let dir = temp_dir("receptance", "bad");
    let bad_csv = dir.join("bad.csv");
    std::fs::write(
        &bad_csv,
        "frequency_hz,magnitude_m_per_n\n100,1e-9\n200,-3e-9\n",
    )
    .unwrap();
    let missing = dir.join("missing.csv");
    for (args, expected) in [
        (vec!["--at", "1000"], "--at = 1000"),
        (vec!["--from", "0"], "--from = 0"),
        (vec!["--to", "5"], "--to = 5"),
        (vec!["--points", "0"], "--points = 0"),
        (vec!["--set", "track.length_m=-1"], "track.length_m"),
        (vec!["--measured", bad_csv.to_str().unwrap()], "-3"),
        (vec!["--measured", missing.to_str().unwrap()], "missing.csv"),
    ] {
        let mut all = vec!["receptance"];
        all.extend(&args);
        let o = railvti(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(
            stderr(&o).contains(expected),
            "{args:?}: wants `{expected}`: {}",
            text(&o)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
