//! `railvti calibrate` from the command line: a twin made by `calibrate
//! synthesize` fitted back through `--json` and `--out`, the calibrated
//! scenario run as it is, outputs kept without `--force`, and bad input
//! (exit 2 naming the file, row or key). The method's checks are
//! crates/calibrate/tests/checks.rs.

use std::fs;
use std::path::Path;

use crate::common::run;

use run::{railvti, s, stderr, temp_dir, text};

/// Moving forces (the Table 1 car's static wheel loads) over 60 m of
/// continuous track, a 30 m section in it.
const TRACK: &str = r#"
name = "cli-twin"
[track]
length_m = 80.0
element_length_m = 0.5
[track.support]
kind = "continuous"
modulus_mpa = 50.0
[[track.support.sections]]
from_m = 35.0
to_m = 55.0
modulus_mpa = 120.0
[vehicle]
kind = "moving_forces"
speed_kmh = 160.0
start_m = 25.0
end_m = 70.0
forces = [
    { offset_m = 0.0, force_kn = 97.86 },
    { offset_m = 2.5, force_kn = 97.86 },
    { offset_m = 19.0, force_kn = 97.86 },
    { offset_m = 21.5, force_kn = 97.86 },
]
[solver]
dt_s = 2e-3
"#;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// `dir/track.toml` and its synthetic relative deflection `dir/measured.csv`
/// (noise 0.02 mm, seed 3).
fn twin(dir: &Path) -> (String, String) {
    let track = write(dir, "track.toml", TRACK);
    let measured = dir.join("measured.csv");
    let o = railvti(&[
        "calibrate",
        "synthesize",
        &track,
        "--quantity",
        "relative_deflection_mm",
        "--from",
        "26",
        "--to",
        "68",
        "--step",
        "0.25",
        "--noise",
        "0.02",
        "--seed",
        "3",
        "-o",
        s(&measured),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    (track, measured.to_str().unwrap().to_string())
}

#[test]
fn a_twin_is_fitted_back_and_its_calibrated_scenario_runs() {
    let dir = temp_dir("calibrate", "twin");
    let (track, measured) = twin(&dir);
    let out = dir.join("out");
    // start from 80 MPa everywhere
    let args = [
        "calibrate",
        &track,
        "--set",
        "track.support.modulus_mpa=80.0",
        "--set",
        "track.support.sections.0.modulus_mpa=80.0",
        "--measured",
        &measured,
        "--fit",
        "track.support.modulus_mpa=5..500",
        "--fit",
        "track.support.sections.0.modulus_mpa=5..500",
        "--json",
        "--out",
        s(&out),
    ];
    let o = railvti(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // a line per iteration on stderr, the JSON alone on stdout
    assert!(
        stderr(&o).contains("calibrate: iteration 1: rms residual"),
        "{}",
        text(&o)
    );
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for (key, truth) in [
        ("track.support.modulus_mpa", 50.0),
        ("track.support.sections.0.modulus_mpa", 120.0),
    ] {
        let p = &j["parameters"][key];
        let (v, lo, hi) = (
            p["value"].as_f64().unwrap(),
            p["ci95"][0].as_f64().unwrap(),
            p["ci95"][1].as_f64().unwrap(),
        );
        assert!(
            lo < v && v < hi && p["std_error"].as_f64().unwrap() > 0.0,
            "{p}"
        );
        // well inside 5 standard errors of the truth (seed 3)
        assert!(
            (v - truth).abs() < 5.0 * p["std_error"].as_f64().unwrap(),
            "{key}: {p}"
        );
        assert_eq!(p["identified"], true);
    }
    assert!(j["iterations"].as_u64().unwrap() >= 1 && j["runs"].as_u64().unwrap() > 2);
    assert!(j["rms_residual"].as_f64().unwrap() < 0.03, "{j}");
    assert_eq!(j["residual_unit"], "mm");
    for f in ["calibrated.toml", "calibration.json", "fit.csv", "fit.png"] {
        assert!(fs::metadata(out.join(f)).unwrap().len() > 0, "{f}");
    }
    // the calibrated scenario runs as it is and holds the fitted values
    let shown = railvti(&["scenario", "show", s(&out.join("calibrated.toml"))]);
    assert_eq!(shown.status.code(), Some(0), "{}", text(&shown));
    let t: toml::Table = String::from_utf8_lossy(&shown.stdout).parse().unwrap();
    let fitted = t["track"]["support"]["modulus_mpa"].as_float().unwrap();
    assert_eq!(
        fitted,
        j["parameters"]["track.support.modulus_mpa"]["value"]
            .as_f64()
            .unwrap()
    );
    // outputs are kept without --force
    let before = fs::read(out.join("calibration.json")).unwrap();
    let again = railvti(&args);
    assert_eq!(again.status.code(), Some(2), "{}", text(&again));
    assert!(stderr(&again).contains("--force"), "{}", text(&again));
    assert_eq!(fs::read(out.join("calibration.json")).unwrap(), before);
}

#[test]
fn a_field_is_fitted_with_its_profile_and_an_unseen_key_is_flagged() {
    let dir = temp_dir("calibrate", "field");
    let (_, measured) = twin(&dir);
    // the field replaces the sections: fit it on the track without them
    let plain = write(
        &dir,
        "plain.toml",
        &TRACK.replace(
            "[[track.support.sections]]\nfrom_m = 35.0\nto_m = 55.0\nmodulus_mpa = 120.0\n",
            "",
        ),
    );
    let out = dir.join("field");
    let o = railvti(&[
        "calibrate",
        &plain,
        "--measured",
        &measured,
        "--fit-field",
        "track.support.modulus_mpa=5..500",
        "--section-m",
        "10",
        // moving forces have no contact: the wheel's radius moves no datum
        "--fit",
        "contact.wheel_radius_m=0.3..0.6",
        "--json",
        "--out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["smoothness_weight"].as_f64().unwrap() >= 0.0);
    let unseen = &j["parameters"]["contact.wheel_radius_m"];
    assert_eq!(unseen["identified"], false, "{unseen}");
    assert!(unseen["std_error"].is_null(), "{unseen}");
    assert_eq!(
        j["unidentified"],
        serde_json::json!(["contact.wheel_radius_m"])
    );
    let csv = fs::read_to_string(out.join("field.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(3).map(|c| c.parse().unwrap()).collect())
        .collect();
    // sections of 10 m from 20 m to 70 m; the 120 MPa stretch (35-55 m) shows
    assert_eq!(rows.len(), 5, "{csv}");
    let at = |x: f64| rows.iter().find(|r| r[0] <= x && x < r[1]).unwrap()[2];
    assert!(at(45.0) > 1.6 * at(25.0), "{csv}");
    assert!(fs::metadata(out.join("field.png")).unwrap().len() > 0);
}

#[test]
fn bad_input_exits_2_naming_the_file_row_or_key() {
    let dir = temp_dir("calibrate", "bad");
    let (track, measured) = twin(&dir);
    let fit = "track.support.modulus_mpa=5..500";
    let cases: Vec<(String, Vec<String>, &str)> = vec![
        (
            "an unknown quantity in the header".into(),
            vec![write(&dir, "q.csv", "chainage_m,deflection_nm\n1,2\n2,3\n")],
            "deflection_nm",
        ),
        (
            "unsorted chainages".into(),
            vec![write(
                &dir,
                "u.csv",
                "chainage_m,relative_deflection_mm\n30,0.5\n31,0.5\n30.5,0.5\n",
            )],
            "line 4",
        ),
        (
            "NaN".into(),
            vec![write(
                &dir,
                "n.csv",
                "chainage_m,relative_deflection_mm\n30,0.5\n31,NaN\n",
            )],
            "NaN",
        ),
        (
            "a missing file".into(),
            vec![s(&dir.join("none.csv")).into()],
            "none.csv",
        ),
    ];
    for (what, files, needle) in &cases {
        let o = railvti(&["calibrate", &track, "--measured", &files[0], "--fit", fit]);
        assert_eq!(o.status.code(), Some(2), "{what}: {}", text(&o));
        assert!(stderr(&o).contains(needle), "{what}: {}", text(&o));
    }
    for (what, key, needle) in [
        (
            "a key that is not numeric",
            "track.support.kind",
            "not numeric",
        ),
        (
            "a key that is not there",
            "track.support.stiffness",
            "not a key",
        ),
        (
            "bounds LO >= HI",
            "track.support.modulus_mpa=200..100",
            "200..100",
        ),
        ("a count", "vehicle.cars", "whole number"),
    ] {
        let o = railvti(&["calibrate", &track, "--measured", &measured, "--fit", key]);
        assert_eq!(o.status.code(), Some(2), "{what}: {}", text(&o));
        assert!(stderr(&o).contains(needle), "{what}: {}", text(&o));
    }
    // fewer data than unknowns
    let few = write(
        &dir,
        "few.csv",
        "chainage_m,relative_deflection_mm\n30,0.5\n",
    );
    let o = railvti(&["calibrate", &track, "--measured", &few, "--fit", fit]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains("few.csv") && stderr(&o).contains("more data than unknowns"),
        "{}",
        text(&o)
    );
    // a chainage the run never reaches names the row
    let off = write(
        &dir,
        "off.csv",
        "chainage_m,relative_deflection_mm\n30,0.5\n31,0.5\n75,0.5\n",
    );
    let o = railvti(&["calibrate", &track, "--measured", &off, "--fit", fit]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(stderr(&o).contains("data row 3"), "{}", text(&o));
    // a field on a track that has sections of its own
    let o = railvti(&[
        "calibrate",
        &track,
        "--measured",
        &measured,
        "--fit-field",
        fit,
        "--section-m",
        "10",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(stderr(&o).contains("--fit-field"), "{}", text(&o));
}
