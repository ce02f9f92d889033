//! No NaN or infinity is ever logged: runs forced to diverge (scenarios that
//! pass validation and blow up) stop with exit 1 before a non-finite value is
//! written, and every number of every message of their log (recovered first
//! if the run left only a `.partial`), and every number of its metadata, is
//! finite. JSON has no NaN: `serde_json` writes a non-finite `f64` as `null`,
//! so every message is also validated against its embedded schema, which
//! allows `null` only where a value may be absent (an envelope bin the car
//! never passed) and rejects it where a number is due.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use railvti::log::{LogStatus, read_info};

use crate::common::run;
use crate::common::schema_subset;
use run::{railvti, s, temp_dir, text};

/// Scenarios that diverge: what they set, and what the divergence says.
const DIVERGING: &[(&str, &[&str], &str)] = &[
    (
        // A bump of 1e287 m: the Hertz force overflows to infinity.
        "overflowing-contact",
        &[
            "--set",
            "irregularity=[{kind=\"v_dip\",x_m=30.0,depth_mm=-1e290}]",
            "--set",
            "solver.max_penetration_mm=1e300",
            "--set",
            "vehicle.end_m=31",
        ],
        "NaN or infinite",
    ),
    (
        // A 10 000 km bump: Newton gives up.
        "newton-gives-up",
        &[
            "--set",
            "irregularity=[{kind=\"v_dip\",x_m=30.0,depth_mm=-1e10}]",
            "--set",
            "solver.max_penetration_mm=1e300",
            "--set",
            "vehicle.end_m=31",
        ],
        "did not converge",
    ),
];

/// Counts the numbers in `v`, panicking at a non-finite one, naming where.
fn check(v: &serde_json::Value, at: &mut String, numbers: &mut u64) {
    match v {
        serde_json::Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            assert!(x.is_finite(), "{at}: {n}");
            *numbers += 1;
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let len = at.len();
                at.push_str(&format!("[{i}]"));
                check(x, at, numbers);
                at.truncate(len);
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                let len = at.len();
                at.push('.');
                at.push_str(k);
                check(x, at, numbers);
                at.truncate(len);
            }
        }
        _ => {}
    }
}

/// Checks every number of every message and metadata record of the finished
/// log `path`; returns (messages, numbers).
fn check_log(path: &Path) -> (u64, u64) {
    let bytes = fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let schemas: BTreeMap<String, serde_json::Value> = summary
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().expect("every channel has a schema");
            (
                c.topic.clone(),
                serde_json::from_slice(&schema.data).unwrap(),
            )
        })
        .collect();
    let (mut messages, mut numbers) = (0, 0);
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap_or_else(|e| {
            panic!(
                "{}: {} at {} ns: not JSON ({e})",
                path.display(),
                m.channel.topic,
                m.log_time
            )
        });
        let mut at = format!(
            "{}: {} at {} ns",
            path.display(),
            m.channel.topic,
            m.log_time
        );
        check(&v, &mut at, &mut numbers);
        // a null where a number is due: a NaN or infinity written as JSON
        if let Err(e) = schema_subset::validate(&schemas[&m.channel.topic], &v, "message") {
            panic!("{at}: {e}");
        }
        messages += 1;
    }
    let info = read_info(path).unwrap();
    for (record, entries) in &info.metadata {
        for (key, value) in entries {
            // "NaN", "inf" and "infinity" parse as f64 too
            if let Ok(x) = value.trim().parse::<f64>() {
                assert!(
                    x.is_finite(),
                    "{}: metadata {record}.{key} = {value}",
                    path.display()
                );
                numbers += 1;
            }
        }
    }
    (messages, numbers)
}

#[test]
fn a_diverging_run_logs_no_nan_or_infinity() {
    let dir = temp_dir("crash", "nonfinite");
    for (name, args, why) in DIVERGING {
        let path = dir.join(format!("{name}.mcap"));
        let partial = dir.join(format!("{name}.mcap.partial"));
        let mut a = vec!["simulate", "-q", "-o", s(&path)];
        a.extend(*args);
        let o = railvti(&a);
        assert_eq!(o.status.code(), Some(1), "{name}: {}", text(&o));
        let err = run::stderr(&o);
        assert!(
            err.contains("diverged") && err.contains(why),
            "{name}: the run diverged ({why}): {err}"
        );
        // The log of a diverged run is finished under its name; one that
        // failed otherwise leaves a .partial, checked once recovered.
        let log = if path.exists() {
            assert!(!partial.exists(), "{name}");
            assert_eq!(read_info(&path).unwrap().status, LogStatus::Diverged);
            path.clone()
        } else {
            assert!(partial.exists(), "{name}: neither a log nor a .partial");
            let recovered = dir.join(format!("{name}-recovered.mcap"));
            let o = railvti(&["recover", s(&partial), "-o", s(&recovered)]);
            assert_eq!(o.status.code(), Some(0), "{name}: {}", text(&o));
            recovered
        };
        let (messages, numbers) = check_log(&log);
        eprintln!("{name}: {messages} messages, {numbers} numbers, all finite");
        assert!(messages > 1000, "{name}: the log up to the divergence");
        let steps = read_info(&log).unwrap().summary.map(|s| s.steps);
        assert!(steps.is_some_and(|n| n > 100), "{name}: steps {steps:?}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_checks_find_a_non_finite_number() {
    // serde_json writes a NaN as null: the schema of a number refuses it.
    let v = serde_json::to_value(serde_json::json!({"x": f64::NAN})).unwrap();
    assert!(v["x"].is_null());
    let schema = serde_json::json!({"type": "object", "properties": {"x": {"type": "number"}}});
    let e = schema_subset::validate(&schema, &v, "m").unwrap_err();
    assert!(e.contains("m.x: null is not of type"), "{e}");
    // and a metadata value "NaN" or "inf" is caught as a number
    assert!("NaN".parse::<f64>().is_ok_and(f64::is_nan));
    assert!("inf".parse::<f64>().is_ok_and(f64::is_infinite));
}
