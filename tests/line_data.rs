//! Non-uniform track from the command line (issue 14): the three samples run
//! and show what docs/model.md says they show, and bad line data (scenario keys
//! and CSV files) exits 2 with a message naming the file, field and value.

use std::path::Path;

use crate::common::run;
use run::{railvti, stderr, temp_dir};

/// `simulate --json` of a sample (with overrides): the summary.
fn summary(sample: &str, set: &[&str]) -> serde_json::Value {
    let mut args = vec!["simulate", sample, "--json"];
    for s in set {
        args.extend(["--set", s]);
    }
    let o = railvti(&args);
    assert!(o.status.success(), "{sample} {set:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON object")
}

fn number(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number {key} in {v}"))
}

#[test]
fn the_hanging_sleeper_sample_closes_its_voids_and_loads_the_rail_more() {
    let voids = summary("samples/hanging-sleepers.toml", &[]);
    let bonded = summary(
        "samples/hanging-sleepers.toml",
        &["track.support.sleepers=[]"],
    );
    assert!(number(&voids, "void_closings") >= 3.0, "{voids}");
    assert_eq!(number(&bonded, "void_closings"), 0.0);
    // the rail sags into the 2 mm void: more than twice the bonded deflection
    let (w, w0) = (
        number(&voids, "max_rail_deflection_mm"),
        number(&bonded, "max_rail_deflection_mm"),
    );
    assert!(w > 2.0 * w0 && w < 2.0 + w0, "{w} vs {w0} mm");
    assert!(number(&voids, "max_contact_force_kn") > number(&bonded, "max_contact_force_kn"));
}

#[test]
fn the_rail_joint_sample_raises_the_force_by_its_dip_and_its_softness() {
    let joint = number(
        &summary("samples/rail-joint.toml", &[]),
        "max_contact_force_kn",
    );
    let dip_only = number(
        &summary(
            "samples/rail-joint.toml",
            &["track.joints.0.bending_stiffness_factor=1.0"],
        ),
        "max_contact_force_kn",
    );
    let none = number(
        &summary("samples/rail-joint.toml", &["track.joints=[]"]),
        "max_contact_force_kn",
    );
    assert!(none < 100.0, "{none}");
    assert!(dip_only > 1.2 * none, "{dip_only} vs {none}");
    assert!(joint > dip_only, "{joint} vs {dip_only}");
}

#[test]
fn the_transition_zone_sample_runs_at_both_speeds() {
    for speed in ["160", "250"] {
        let s = summary(
            "samples/transition-zone.toml",
            &[&format!("vehicle.speed_kmh={speed}")],
        );
        // the stiffness change alone: a small dynamic increment, no separation
        let df = number(&s, "dynamic_factor");
        assert!(df > 1.0 && df < 1.1, "{speed} km/h: {s}");
        assert_eq!(number(&s, "separations"), 0.0);
        // the largest deflection is on the 40 MPa embankment: Hetényi's
        // P beta / 2k = 1.367 mm for one wheel, less 3.7 % from the bogie's other
        let w = number(&s, "max_rail_deflection_mm");
        assert!((w - 1.317).abs() < 0.05, "{speed} km/h: {w} mm");
    }
}

/// A scenario file `name` in `dir` with `body`; its path.
fn scenario(dir: &Path, name: &str, body: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn bad_line_data_exits_2_naming_the_file_field_and_value() {
    let dir = temp_dir("line", "bad");
    let csv = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let bad_rows = csv("bad-rows.csv", "chainage_m,modulus_mpa\n0,40\n10,oops\n");
    let decreasing = csv("decreasing.csv", "0,40\n10,60\n5,80\n");
    let bad_sleepers = csv("sleepers.csv", "chainage_m,void_mm,colour\n19.5,1,2\n");
    let far = csv("far.csv", "chainage_m,void_mm\n999,1\n");
    let missing = dir.join("no-such.csv").to_string_lossy().into_owned();
    let discrete = "[track.support]\nkind = \"discrete\"\n";
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            format!("[track.support]\nmodulus_csv = \"{missing}\"\n"),
            vec!["track.support.modulus_csv", "no-such.csv"],
        ),
        (
            format!("[track.support]\nmodulus_csv = \"{bad_rows}\"\n"),
            vec!["track.support.modulus_csv", "bad-rows.csv", "line 3"],
        ),
        (
            format!("[track.support]\nmodulus_csv = \"{decreasing}\"\n"),
            vec!["track.support.modulus_csv", "increasing", "line 3"],
        ),
        (
            format!("{discrete}sleepers_csv = \"{bad_sleepers}\"\n"),
            vec!["track.support.sleepers_csv", "colour"],
        ),
        (
            format!("{discrete}sleepers_csv = \"{far}\"\n"),
            vec!["track.support.sleepers_csv", "999"],
        ),
        (
            format!("{discrete}[[track.support.sleepers]]\nfrom_m = 19.5\nto_m = 19.5\nvoid_mm = -1.0\n"),
            vec!["track.support.sleepers.0.void_mm", "-1"],
        ),
        (
            "[[track.support.sleepers]]\nfrom_m = 19.5\nto_m = 19.5\nvoid_mm = 1.0\n".into(),
            vec!["track.support.sleepers", "a line with sleepers"],
        ),
        (
            "[[track.support.ramps]]\nfrom_m = 10.0\nto_m = 5.0\nfrom_modulus_mpa = 40.0\nto_modulus_mpa = 80.0\n".into(),
            vec!["track.support.ramps.0.to_m", "5"],
        ),
        (
            "[[track.support.ramps]]\nfrom_m = 10.0\nto_m = 20.0\nfrom_modulus_mpa = 40.0\nto_modulus_mpa = 80.0\n[[track.support.sections]]\nfrom_m = 15.0\nto_m = 25.0\nmodulus_mpa = 100.0\n".into(),
            vec!["track.support", "overlapping"],
        ),
        (
            "[[track.joints]]\nx_m = 19.5\nbending_stiffness_factor = 0.0\n".into(),
            vec!["track.joints.0.bending_stiffness_factor", "0"],
        ),
        (
            "[[track.joints]]\nx_m = 39.0\nbending_stiffness_factor = 0.5\n".into(),
            vec!["track.joints.0.x_m", "39"],
        ),
    ];
    for (i, (body, needles)) in cases.iter().enumerate() {
        let path = scenario(&dir, &format!("case{i}.toml"), body);
        let o = railvti(&["simulate", &path, "--json"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "case {i}: {body}\n{err}");
        for n in needles {
            assert!(err.contains(n), "case {i}: `{n}` not in: {err}");
        }
        assert!(!err.contains("panicked"), "case {i}: {err}");
    }
}
