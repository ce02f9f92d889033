//! The receptance log: written from a computed receptance, read back with
//! the mcap crate, every message valid against its schema and equal to the
//! rows; existing files kept, bad input and missing folders refused with the
//! path named.

#[path = "../../../tests/common/schema_subset.rs"]
mod schema_subset;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use railvti_core::receptance::{Receptance, ReceptanceRequest, TrackReceptance};
use railvti_core::scenario::Scenario;
use railvti_log::receptance::{
    self, CHANNELS, RECEPTANCE, RECORD, RESONANCES, ReceptanceRow, ReceptanceValue,
    ResonanceSummary, write_receptance_log,
};
use railvti_log::{LogError, LoggedError, partial_path, read_scenario};
use serde_json::Value;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "railvti-receptance-log-{name}-{}",
        std::process::id()
    ));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// A track's receptance, point and transfer.
fn computed() -> (Scenario, Vec<ReceptanceRow>, ResonanceSummary) {
    // the baseline's 39 m track (the vehicle is not used, but it must fit)
    let s = Scenario::default();
    let track = TrackReceptance::new(&s).unwrap();
    let request = ReceptanceRequest {
        from_hz: 20.0,
        to_hz: 2000.0,
        points: 60,
        at_m: 19.5,
        response_at_m: Some(19.8),
    };
    let r = Receptance::compute(&track, &request).unwrap();
    let summary = r.summary(&track).unwrap();
    (s, r.rows(), summary)
}

fn write(
    path: &Path,
    force: bool,
    s: &Scenario,
    rows: &[ReceptanceRow],
    summary: &ResonanceSummary,
) -> Result<u64, LoggedError> {
    write_receptance_log(path, force, &s.to_toml(), "<test scenario>", rows, summary)
}

fn assert_value(m: &Value, v: &ReceptanceValue, at: &str) {
    // exact: the log writes shortest round-trip floats
    assert_eq!(
        m["magnitude_m_per_n"].as_f64(),
        Some(v.magnitude_m_per_n),
        "{at}"
    );
    assert_eq!(m["phase_deg"].as_f64(), Some(v.phase_deg), "{at}");
    assert_eq!(m["real_m_per_n"].as_f64(), Some(v.real_m_per_n), "{at}");
    assert_eq!(m["imag_m_per_n"].as_f64(), Some(v.imag_m_per_n), "{at}");
    assert_eq!(m.as_object().unwrap().len(), 4, "{at}: {m}");
}

#[test]
fn a_computed_receptance_logs_valid_messages_equal_to_its_rows() {
    let dir = temp_dir("roundtrip");
    let (s, rows, summary) = computed();
    assert!(rows.iter().all(|r| r.transfer.is_some()));
    let path = dir.join("receptance.mcap");
    let n = write(&path, false, &s, &rows, &summary).unwrap();
    assert_eq!(n, rows.len() as u64 + 1);
    assert!(!partial_path(&path).exists());

    let bytes = fs::read(&path).unwrap();
    let mcap_summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    assert_eq!(mcap_summary.channels.len(), CHANNELS.len());
    let mut schemas = BTreeMap::new();
    for c in mcap_summary.channels.values() {
        let def = receptance::channel(&c.topic).expect("a receptance channel");
        let schema = c.schema.as_ref().unwrap();
        assert_eq!(schema.name, def.schema_name);
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(c.message_encoding, "json");
        assert_eq!(&schema.data[..], def.schema_text().as_bytes());
        let v: Value = serde_json::from_slice(&schema.data).unwrap();
        schema_subset::check_supported(&v, &schema.name).unwrap();
        schemas.insert(c.topic.clone(), v);
    }
    let stats = mcap_summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, n);
    assert!(
        mcap_summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd"),
        "zstd chunks"
    );

    let mut row_messages = Vec::new();
    let mut resonances = Vec::new();
    let mut last_time = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        if let Err(e) = schema_subset::validate(&schemas[&m.channel.topic], &v, "message") {
            panic!("{} does not match its schema: {e}\n{v}", m.channel.topic);
        }
        assert!(m.log_time >= last_time, "log time never decreases");
        assert_eq!(m.publish_time, m.log_time);
        last_time = m.log_time;
        match m.channel.topic.as_str() {
            RECEPTANCE => row_messages.push((m.log_time, v)),
            RESONANCES => resonances.push((m.log_time, v)),
            other => panic!("unexpected topic {other}"),
        }
    }
    assert_eq!(row_messages.len(), rows.len());
    for (i, ((t, m), row)) in row_messages.iter().zip(&rows).enumerate() {
        assert_eq!(*t, i as u64, "log time = the frequency's index (ns)");
        assert_eq!(m["frequency_hz"].as_f64(), Some(row.frequency_hz));
        assert_value(&m["point"], &row.point, &format!("row {i} point"));
        assert_value(
            &m["transfer"],
            &row.transfer.unwrap(),
            &format!("row {i} transfer"),
        );
    }
    let [(t, r)] = &resonances[..] else {
        panic!("one resonances message, got {}", resonances.len())
    };
    assert_eq!(*t, 0);
    assert_eq!(r["beam"], summary.beam);
    assert_eq!(r["support"], summary.support);
    assert_eq!(r["at_m"].as_f64(), Some(summary.at_m));
    assert_eq!(r["response_at_m"].as_f64(), summary.response_at_m);
    assert_eq!(
        r["static_flexibility_m_per_n"].as_f64(),
        Some(summary.static_flexibility_m_per_n)
    );
    assert!(summary.track_resonance_hz.is_some(), "{summary:?}");
    assert_eq!(r["track_resonance_hz"].as_f64(), summary.track_resonance_hz);
    assert_eq!(r["pinned_pinned_hz"].as_f64(), summary.pinned_pinned_hz);
    let peaks: Vec<f64> = r["peaks_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_f64().unwrap())
        .collect();
    assert_eq!(peaks, summary.peaks_hz);
    // absent values are left out, never null
    assert!(r.get("measured").is_none(), "{r}");
    assert!(!String::from_utf8_lossy(&bytes).contains("null"));

    // the scenario records of a run log, and the receptance record
    let meta: BTreeMap<String, BTreeMap<String, String>> = mcap_summary
        .metadata_indexes
        .iter()
        .map(|i| {
            let m = mcap::read::metadata(&bytes, i).unwrap();
            (m.name, m.metadata)
        })
        .collect();
    assert_eq!(meta["railvti.scenario"]["track.length_m"], "39.0");
    let rec = &meta[RECORD];
    assert_eq!(rec["frequencies"], rows.len().to_string());
    assert_eq!(rec["scenario_source"], "<test scenario>");
    assert_eq!(rec["log_format"], receptance::LOG_FORMAT);
    assert_eq!(read_scenario(&path).unwrap().to_toml(), s.to_toml());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn without_a_transfer_receptance_it_is_left_out() {
    let dir = temp_dir("point");
    let (s, rows, mut summary) = computed();
    let rows: Vec<ReceptanceRow> = rows
        .into_iter()
        .map(|r| ReceptanceRow {
            transfer: None,
            ..r
        })
        .collect();
    summary.response_at_m = None;
    let path = dir.join("point.mcap");
    write(&path, false, &s, &rows, &summary).unwrap();
    let bytes = fs::read(&path).unwrap();
    let mut seen = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        assert!(
            v.get("transfer").is_none() && v.get("response_at_m").is_none(),
            "{v}"
        );
        seen += 1;
    }
    assert_eq!(seen, rows.len() + 1);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_existing_log_is_kept_without_force_and_replaced_with_it() {
    let dir = temp_dir("exists");
    let (s, rows, summary) = computed();
    let path = dir.join("receptance.mcap");
    fs::write(&path, b"an earlier log").unwrap();
    let e = write(&path, false, &s, &rows, &summary).unwrap_err();
    assert!(
        matches!(e, LoggedError::NotCreated(LogError::Exists { .. })),
        "{e}"
    );
    assert!(e.to_string().contains(&path.display().to_string()), "{e}");
    assert_eq!(fs::read(&path).unwrap(), b"an earlier log");
    assert!(!partial_path(&path).exists());
    write(&path, true, &s, &rows, &summary).unwrap();
    let bytes = fs::read(&path).unwrap();
    assert_eq!(
        mcap::MessageStream::new(&bytes).unwrap().count(),
        rows.len() + 1
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_folder_fails_naming_the_path() {
    let dir = temp_dir("missing");
    let (s, rows, summary) = computed();
    let path = dir.join("no-such-folder").join("receptance.mcap");
    let e = write(&path, false, &s, &rows, &summary).unwrap_err();
    let text = e.to_string();
    assert!(e.is_bad_input(), "{text}");
    assert!(text.contains(&path.display().to_string()), "{text}");
    assert!(text.contains("does not exist"), "{text}");
    assert!(!dir.join("no-such-folder").exists());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_values_and_scenarios_are_refused_before_any_file_is_made() {
    let dir = temp_dir("bad");
    let (s, mut rows, summary) = computed();
    let path = dir.join("receptance.mcap");
    rows[7].point.phase_deg = f64::NAN;
    let e = write(&path, false, &s, &rows, &summary).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains(&path.display().to_string()) && text.contains("row 7"),
        "{text}"
    );
    assert!(text.contains("NaN or infinite"), "{text}");
    let e = write(&path, false, &s, &[], &summary).unwrap_err();
    assert!(e.to_string().contains("at least one frequency"), "{e}");
    let mut bad = summary.clone();
    bad.static_flexibility_m_per_n = f64::INFINITY;
    let e = write(&path, false, &s, &rows[..1], &bad).unwrap_err();
    assert!(e.to_string().contains("static_flexibility_m_per_n"), "{e}");
    let e =
        write_receptance_log(&path, false, "track = 3", "given.toml", &rows, &summary).unwrap_err();
    assert!(e.to_string().contains(&path.display().to_string()), "{e}");
    assert!(e.to_string().contains("given.toml"), "{e}");
    assert!(!path.exists() && !partial_path(&path).exists());
    fs::remove_dir_all(&dir).unwrap();
}
