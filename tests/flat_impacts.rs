//! The wheel flats' impacts through the log and `analyze impacts` (issue 15:
//! "the log marks each impact (time, chainage, wheel) and analyze reports
//! impact peaks per wheel"), on a log of `samples/wheel-flat.toml`: one
//! `/vehicle/flat_impacts` message per strike with the peak the core's
//! impact windows keep, and the same largest peak in the summary's contact
//! force, the log and the analysis.

use crate::common::run;

use std::path::Path;

use railvti::ImpactWindows;
use railvti::log::channels::contact::{TOPIC as CONTACT, WheelRailContact};
use railvti::log::channels::flat_impacts::{FlatImpact, TOPIC};
use railvti::log::read_messages;
use railvti::{Model, RunOutcome, Scenario, simulate};
use railvti::{Observer, ObserverError, StepView};
use run::{railvti, stderr, temp_dir, text};

/// The impacts as the core closes them, in memory.
#[derive(Default)]
struct Closed(Option<ImpactWindows>, Vec<railvti::Impact>);

impl Observer for Closed {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        let w = self.0.get_or_insert_with(|| ImpactWindows::new(v.model));
        self.1.extend_from_slice(w.observe(v));
        Ok(())
    }
    fn finish(&mut self, _m: &Model, _o: &RunOutcome) -> Result<(), ObserverError> {
        if let Some(w) = &mut self.0 {
            self.1.extend_from_slice(w.finish());
        }
        Ok(())
    }
}

fn simulate_cli(scenario: &str, out: &Path, set: &[&str]) {
    let mut args = vec!["simulate", scenario, "--output", out.to_str().unwrap()];
    for s in set {
        args.extend(["--set", s]);
    }
    let o = railvti(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = railvti(args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&o)))
}

#[test]
fn the_sample_logs_each_strike_and_analyze_reports_its_peaks_per_wheel() {
    let dir = temp_dir("impacts", "sample");
    let log = dir.join("wheel-flat.mcap");
    simulate_cli("samples/wheel-flat.toml", &log, &[]);

    // the log: five strikes of the leading wheel, 2.89 m apart from 28.72 m
    let msgs: Vec<(u64, FlatImpact)> = read_messages::<FlatImpact>(&log, TOPIC)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(msgs.len(), 5);
    let path = "samples/wheel-flat.toml";
    let s = Scenario::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let model = Model::build(&s).unwrap();
    let mut closed = Closed::default();
    simulate(&model, &mut [&mut closed], None).unwrap();
    assert_eq!(closed.1.len(), 5);
    let c = 2.0 * std::f64::consts::PI * 0.46;
    for (n, ((log_time, m), i)) in msgs.iter().zip(&closed.1).enumerate() {
        assert_eq!((m.wheel, m.flat), (0, 0));
        assert!(
            (m.chainage_m - (28.7226 + n as f64 * c)).abs() < 1e-3,
            "{m:?}"
        );
        // the core's values, through the writer thread and JSON, to the bit
        assert_eq!(m.peak_force_n, i.peak_force_n);
        assert_eq!(m.strike_t_s, i.strike.t_s);
        assert_eq!(m.chainage_m, i.strike.x_m);
        assert_eq!(m.peak_t_s, i.peak_t_s);
        assert_eq!(m.static_load_n, model.vehicle.wheels[0].static_load_n);
        assert!(m.complete);
        // written when the window closed: a quarter revolution after the strike
        assert_eq!(m.window_end_t_s, i.window_end_t_s);
        let quarter_s = 0.25 * c / model.speed_m_per_s;
        assert!(
            (m.t_s - m.strike_t_s - quarter_s).abs() < 2.0 * model.dt_s,
            "{m:?}"
        );
        assert_eq!(*log_time, (m.t_s * 1e9).round() as u64);
        assert!(m.strike_t_s <= m.peak_t_s && m.peak_t_s <= m.window_end_t_s);
    }

    // analyze: the same largest peak, its place and its ratio to the static load
    let out = json(&["analyze", "impacts", log.to_str().unwrap(), "--json"]);
    let wheels = out[0]["wheels"].as_array().unwrap();
    assert_eq!(wheels.len(), 1, "{out}");
    let w = &wheels[0];
    let largest = msgs
        .iter()
        .map(|(_, m)| m)
        .max_by(|a, b| a.peak_force_n.total_cmp(&b.peak_force_n))
        .unwrap();
    let mean = msgs.iter().map(|(_, m)| m.peak_force_n).sum::<f64>() / 5.0;
    assert_eq!(w["wheel"], 0);
    assert_eq!(w["strikes"], 5);
    assert_eq!(w["incomplete"], 0);
    let kn = |x: f64| x / 1e3;
    assert_eq!(
        w["max_impact_force_kn"].as_f64(),
        Some(kn(largest.peak_force_n))
    );
    assert_eq!(w["mean_impact_force_kn"].as_f64(), Some(kn(mean)));
    assert_eq!(
        w["max_impact_force_kn.chainage_m"].as_f64(),
        Some(largest.chainage_m)
    );
    assert_eq!(
        w["max_impact_force_kn.t_s"].as_f64(),
        Some(largest.peak_t_s)
    );
    let factor = w["max_impact_factor"].as_f64().unwrap();
    assert_eq!(factor, kn(largest.peak_force_n) / kn(largest.static_load_n));
    assert!(factor > 4.1 && factor < 4.4, "{factor}");

    // the geometric new flat: the irregularity under the leading wheel peaks
    // at the chord's sagitta, R - sqrt(R^2 - L^2/4) = 0.680 mm, within 0.5 %
    // (the steps fall within half a step's travel of the V at the strikes)
    let sagitta = 0.46 - (0.46f64 * 0.46 - 0.025 * 0.025).sqrt();
    let deepest = read_messages::<WheelRailContact>(&log, CONTACT)
        .unwrap()
        .map(|m| m.unwrap().1.wheels[0].irregularity_m)
        .fold(0.0, f64::max);
    eprintln!(
        "irregularity under the flat wheel: at most {:.4} mm, the sagitta {:.4} mm ({:+.3} %)",
        deepest * 1e3,
        sagitta * 1e3,
        (deepest / sagitta - 1.0) * 100.0
    );
    assert!((deepest / sagitta - 1.0).abs() < 0.005, "{deepest}");
    // the summary's largest contact force is the largest impact here (the
    // wheels without a flat stay near their static load)
    let p = dir.join("p");
    let o = railvti(&[
        "analyze",
        log.to_str().unwrap(),
        "--format",
        "json",
        "--out",
        p.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("p/peaks.json")).unwrap()).unwrap();
    let row = table.as_array().map_or(&table, |a| &a[0]);
    assert_eq!(
        row["max_contact_force_kn"].as_f64(),
        w["max_impact_force_kn"].as_f64(),
        "{row}"
    );
    // and simulate's summary (the log's railvti.summary, as --json) has the
    // same name and value, with the count of strikes
    let info = railvti::log::read_info(&log).unwrap();
    let summary = &info.metadata["railvti.summary"];
    assert_eq!(summary["flat_strikes"], "5");
    assert_eq!(
        summary["max_impact_force_kn"].parse::<f64>().ok(),
        w["max_impact_force_kn"].as_f64()
    );

    // the table form names the same columns
    let o = railvti(&["analyze", "impacts", log.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("5 strikes") && stdout.contains("max_impact_factor"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn no_flat_no_message_and_bad_input_is_an_error_not_a_panic() {
    let dir = temp_dir("impacts", "none");
    let log = dir.join("round.mcap");
    simulate_cli(
        "samples/wheel-flat.toml",
        &log,
        &["vehicle.wheel_flats=[]", "vehicle.end_m=30"],
    );
    assert_eq!(read_messages::<FlatImpact>(&log, TOPIC).unwrap().count(), 0);
    let info = railvti::log::read_info(&log).unwrap();
    assert_eq!(info.metadata["railvti.summary"]["flat_strikes"], "0");
    let out = json(&["analyze", "impacts", log.to_str().unwrap(), "--json"]);
    assert_eq!(out[0]["wheels"].as_array().map(Vec::len), Some(0), "{out}");
    let o = railvti(&["analyze", "impacts", log.to_str().unwrap()]);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("no strike logged"),
        "{}",
        text(&o)
    );
    // a missing file and a file that is no log: exit 2 with a message
    for bad in [dir.join("missing.mcap"), {
        let p = dir.join("junk.mcap");
        std::fs::write(&p, b"not an mcap file").unwrap();
        p
    }] {
        let o = railvti(&["analyze", "impacts", bad.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", text(&o));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
