//! `railvti analyze`: loading MCAP logs into polars, peaks, fits, export,
//! plots and bad input, on synthetic logs written with the `mcap` crate
//! (tests/common/analyze_fixture.rs) whose peaks are planted at known steps.

use crate::common::analyze_fixture as fixture;

use std::path::{Path, PathBuf};

use fixture::{FixtureRun, PROBE, WHEELS};
use polars::prelude::*;
use railvti::analyze::{self, ChannelFilter, FitModel, FitSpec, Unfit, least_squares, read_log};

fn write(dir: &Path, name: &str, run: &FixtureRun) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, run.write()).unwrap();
    p
}

use crate::common::run::{railvti, temp_dir, utf8 as text};

fn num(row: &analyze::PeakRow, name: &str) -> f64 {
    row.get(name).unwrap_or_else(|| {
        panic!(
            "peak `{name}` missing; have {:?}",
            row.cells.iter().map(|c| &c.0).collect::<Vec<_>>()
        )
    })
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-300)
}

#[test]
fn channels_become_tables_one_row_per_wheel_and_message() {
    let dir = temp_dir("analyze", "tables");
    let run = FixtureRun::default();
    let path = write(&dir, "run.mcap", &run);
    let log = read_log(&path, &ChannelFilter::All).unwrap();
    assert_eq!(log.messages, run.message_count());
    assert!(log.damage.is_none());
    let contact = log.table("/contact/wheel_rail").unwrap();
    assert_eq!(contact.height(), run.steps * WHEELS.len());
    for c in [
        "log_time_ns",
        "t_s",
        "wheels.index",
        "wheels.wheel",
        "wheels.force_n",
        "wheels.in_contact",
        "wheels.x_m",
    ] {
        assert!(
            contact.column(c).is_ok(),
            "no column {c} in {:?}",
            contact.get_column_names()
        );
    }
    assert_eq!(
        contact.column("wheels.in_contact").unwrap().dtype(),
        &DataType::Boolean
    );
    let defl = log.table("/rail/deflection").unwrap();
    assert_eq!(defl.height(), run.steps.div_ceil(run.deflection_every));
    assert!(matches!(
        defl.column("w_m").unwrap().dtype(),
        DataType::List(_)
    ));
    // The non-JSON channel is ignored, not fatal.
    assert_eq!(
        log.skipped.get("/extra/raw"),
        Some(&run.steps.div_ceil(run.scene_every))
    );
    assert!(!log.channels.contains_key("/extra/raw"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn peaks_are_the_planted_ones_with_time_and_position() {
    let dir = temp_dir("analyze", "peaks");
    let run = FixtureRun::default();
    let p = run.planted();
    let path = write(&dir, "run.mcap", &run);
    let log = read_log(&path, &analyze::batch::peak_topics()).unwrap();
    let row = analyze::peaks(&log).unwrap();

    assert!(close(
        num(&row, "max_rail_deflection_mm"),
        run.peak_w_mm,
        1e-12
    ));
    assert!(close(
        num(&row, "max_rail_deflection_mm.t_s"),
        run.t(p.peak_step),
        1e-12
    ));
    assert!(close(
        num(&row, "max_rail_deflection_mm.x_m"),
        run.wheel_x(1, p.peak_step),
        1e-12
    ));
    assert!(close(
        num(&row, "max_contact_force_kn"),
        p.max_force_kn,
        1e-12
    ));
    assert!(row.cells.contains(&(
        "max_contact_force_kn.wheel".into(),
        analyze::table::Cell::Str("car1.wheel2".into())
    )));
    assert_eq!(num(&row, "min_contact_force_kn"), 0.0);
    assert!(close(
        num(&row, "min_contact_force_kn.t_s"),
        run.t(p.loss_step),
        1e-12
    ));
    assert!(close(
        num(&row, "wheel.car1.wheel2.max_contact_force_kn"),
        p.max_force_kn,
        1e-12
    ));
    assert!(num(&row, "wheel.car1.wheel1.max_contact_force_kn") < p.max_force_kn);
    // Dynamic factor and RD from the summary's static load and axle load.
    assert!(close(num(&row, "dynamic_factor"), 1.35, 1e-12));
    assert!(close(
        num(&row, "rd_mm_per_t"),
        run.peak_w_mm / run.axle_load_t,
        1e-12
    ));
    // Contact loss: one event of 5 samples (0.005 s) on wheel 3.
    assert_eq!(num(&row, "contact_loss_count"), 1.0);
    assert!(close(
        num(&row, "contact_loss_duration_s"),
        5.0 * run.dt_s,
        1e-9
    ));
    assert!(close(
        num(&row, "contact_loss_longest_s.t_s"),
        run.t(p.loss_step),
        1e-12
    ));
    assert_eq!(num(&row, "wheel.car1.wheel3.contact_loss_count"), 1.0);
    assert_eq!(num(&row, "wheel.car1.wheel1.contact_loss_count"), 0.0);
    // Probe and support forces.
    let probe = format!("probe.{}", PROBE.0);
    assert!(close(
        num(&row, &format!("{probe}.max_pad_force_kn")),
        p.max_pad_kn,
        1e-12
    ));
    assert!(close(
        num(&row, &format!("{probe}.max_pad_force_kn.t_s")),
        run.t(p.pad_step),
        1e-12
    ));
    assert!(close(
        num(&row, &format!("{probe}.max_pad_force_kn.x_m")),
        PROBE.1,
        1e-12
    ));
    assert!(close(
        num(&row, "max_ballast_force_kn"),
        0.8 * p.max_pad_kn,
        1e-12
    ));
    assert!(num(&row, &format!("{probe}.max_rail_deflection_mm")) > 0.0);
    // Vehicle: carbody acceleration magnitude, with the vehicle position.
    let acc = "vehicle.car1.carbody.max_abs_bounce_m_per_s2";
    assert!(close(num(&row, acc), 0.8, 1e-12));
    assert!(close(
        num(&row, &format!("{acc}.t_s")),
        run.t(p.carbody_step),
        1e-12
    ));
    assert!(close(
        num(&row, &format!("{acc}.x_m")),
        run.wheel_x(0, p.carbody_step) - 10.0,
        1e-12
    ));
    assert!(num(&row, "vehicle.car1.bogie1.max_abs_bounce_m_per_s2") <= 0.3);
    assert!(num(&row, "vehicle.car1.carbody.max_abs_pitch_rad_per_s2") <= 0.01);
    // Axial force, signed (compression negative).
    assert!(close(num(&row, "peak_axial_force_kn"), p.axial_kn, 1e-12));
    assert!(row.notes.is_empty(), "{:?}", row.notes);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn without_a_summary_the_static_load_comes_from_step_0() {
    let dir = temp_dir("analyze", "nosummary");
    let run = FixtureRun {
        with_summary: false,
        axle_load_t: 4.0,
        ..FixtureRun::default()
    };
    let path = write(&dir, "run.mcap", &run);
    let row = analyze::peaks(&read_log(&path, &ChannelFilter::All).unwrap()).unwrap();
    assert!(close(
        num(&row, "static_wheel_load_kn"),
        run.planted().static_wheel_load_kn,
        1e-12
    ));
    assert!(row.cells.contains(&(
        "static_wheel_load_kn.source".into(),
        analyze::table::Cell::Str("step 0 contact force".into())
    )));
    assert!(close(num(&row, "axle_load_t"), 4.0, 1e-12));
    assert!(close(num(&row, "dynamic_factor"), 1.35, 1e-12));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn runs_table_has_typed_scenario_columns() {
    let dir = temp_dir("analyze", "runs");
    write(
        &dir,
        "a.mcap",
        &FixtureRun {
            modulus_mpa: 10.0,
            depth_mm: 1.0,
            ..FixtureRun::default()
        },
    );
    write(
        &dir,
        "b.mcap",
        &FixtureRun {
            modulus_mpa: 200.0,
            ..FixtureRun::default()
        },
    );
    let files = analyze::discover(std::slice::from_ref(&dir)).unwrap();
    let b = analyze::analyze_files(&files, &Default::default(), false).unwrap();
    assert_eq!(b.runs.height(), 2);
    let m = b.runs.column("track.support.modulus_mpa").unwrap();
    assert_eq!(m.dtype(), &DataType::Float64);
    assert_eq!(m.f64().unwrap().get(1), Some(200.0));
    assert_eq!(
        b.runs.column("track.support.kind").unwrap().dtype(),
        &DataType::String
    );
    assert_eq!(
        b.runs.column("complete").unwrap().dtype(),
        &DataType::Boolean
    );
    // A key only one run has (its irregularity) is null for the other.
    let d = b.runs.column("irregularity.0.depth_mm").unwrap();
    assert_eq!(d.dtype(), &DataType::Float64);
    assert_eq!(
        (d.f64().unwrap().get(0), d.f64().unwrap().get(1)),
        (Some(1.0), None)
    );
    assert_eq!(b.peaks.height(), 2);
    let _ = std::fs::remove_dir_all(dir);
}

/// A sweep whose max rail deflection follows an exact power law per group.
fn sweep(dir: &Path) -> Vec<(f64, f64, f64, f64)> {
    std::fs::create_dir_all(dir).unwrap();
    let laws = [
        (20.0, 0.0, 9.5, -0.62),
        (20.0, 1.0, 11.0, -0.58),
        (4.0, 0.0, 1.9, -0.65),
    ];
    for &(load, depth, a, b) in &laws {
        for m in [10.0, 25.0, 62.3, 120.0, 200.0] {
            let run = FixtureRun {
                modulus_mpa: m,
                axle_load_t: load,
                depth_mm: depth,
                peak_w_mm: a * f64::powf(m, b),
                steps: 60,
                ..FixtureRun::default()
            };
            write(dir, &format!("L{load}-D{depth}-M{m}.mcap"), &run);
        }
    }
    laws.to_vec()
}

#[test]
fn exact_power_laws_are_recovered_per_group() {
    let dir = temp_dir("analyze", "fits");
    let laws = sweep(&dir.join("runs"));
    let out = dir.join("out");
    let o = railvti(&[
        "analyze",
        dir.join("runs").to_str().unwrap(),
        "--fit",
        "max_rail_deflection_mm:track.support.modulus_mpa",
        "--by",
        "vehicle.car.target_axle_load_t,irregularity.0.depth_mm",
        "--format",
        "json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let fits: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fits.json")).unwrap()).unwrap();
    let fits = fits.as_array().unwrap();
    assert_eq!(fits.len(), laws.len());
    for &(load, depth, a, b) in &laws {
        let row = fits
            .iter()
            .find(|r| {
                r["vehicle.car.target_axle_load_t"] == load
                    && (r["irregularity.0.depth_mm"] == depth
                        || (depth == 0.0 && r["irregularity.0.depth_mm"].is_null()))
            })
            .unwrap_or_else(|| panic!("no group for load {load}, depth {depth}: {fits:?}"));
        let (fa, fb) = (row["a"].as_f64().unwrap(), row["b"].as_f64().unwrap());
        assert!(close(fa, a, 1e-9), "a = {fa}, expected {a}");
        assert!((fb - b).abs() < 1e-9, "b = {fb}, expected {b}");
        assert!((row["r2"].as_f64().unwrap() - 1.0).abs() < 1e-9);
        assert_eq!(row["n"], 5);
        assert_eq!(
            (row["x_min"].as_f64(), row["x_max"].as_f64()),
            (Some(10.0), Some(200.0))
        );
        assert!(row["se_b"].as_f64().unwrap() < 1e-9);
        assert_eq!(row["status"], "ok");
    }
    for name in ["runs.json", "peaks.json"] {
        assert!(out.join(name).exists());
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_noisy_power_law_matches_a_hand_computation() {
    let pts = [
        (10.0, 2.10),
        (20.0, 1.32),
        (40.0, 0.905),
        (80.0, 0.61),
        (160.0, 0.398),
    ];
    let f = least_squares(FitModel::Power, &pts).unwrap();
    // By hand: the normal equations of ln Y = c + b ln X, solved by Cramer's rule.
    let n = pts.len() as f64;
    let (su, sv) = (
        pts.iter().map(|p| p.0.ln()).sum::<f64>(),
        pts.iter().map(|p| p.1.ln()).sum::<f64>(),
    );
    let suu = pts.iter().map(|p| p.0.ln().powi(2)).sum::<f64>();
    let suv = pts.iter().map(|p| p.0.ln() * p.1.ln()).sum::<f64>();
    let det = n * suu - su * su;
    let b = (n * suv - su * sv) / det;
    let c = (suu * sv - su * suv) / det;
    assert!((f.b - b).abs() < 1e-12 && close(f.a, c.exp(), 1e-12));
    // And the same numbers worked out separately (Python, math module only).
    assert!(close(f.a, 8.02028363641511, 1e-12), "a = {}", f.a);
    assert!(close(f.b, -0.5912754765815241, 1e-12), "b = {}", f.b);
    assert!(close(f.r2, 0.9989452132254399, 1e-12), "r2 = {}", f.r2);
    assert!(
        close(f.se_b.unwrap(), 0.011092788746013434, 1e-9),
        "se_b = {:?}",
        f.se_b
    );
    assert_eq!((f.n, f.x_min, f.x_max), (5, 10.0, 160.0));
}

#[test]
fn groups_that_cannot_be_fitted_are_reported() {
    let dir = temp_dir("analyze", "unfit");
    write(
        &dir,
        "one.mcap",
        &FixtureRun {
            axle_load_t: 4.0,
            steps: 40,
            ..FixtureRun::default()
        },
    );
    write(
        &dir,
        "a.mcap",
        &FixtureRun {
            modulus_mpa: 10.0,
            steps: 40,
            ..FixtureRun::default()
        },
    );
    write(
        &dir,
        "b.mcap",
        &FixtureRun {
            modulus_mpa: 20.0,
            steps: 40,
            ..FixtureRun::default()
        },
    );
    let files = analyze::discover(std::slice::from_ref(&dir)).unwrap();
    let b = analyze::analyze_files(&files, &Default::default(), false).unwrap();
    let table = analyze::join_runs_peaks(&b.runs, &b.peaks).unwrap();
    let by = vec!["vehicle.car.target_axle_load_t".to_string()];
    let spec: FitSpec = "max_rail_deflection_mm:track.support.modulus_mpa"
        .parse()
        .unwrap();
    let r = analyze::fit_groups(&table, &spec, &by, FitModel::Power).unwrap();
    assert_eq!(r.groups.len(), 2);
    let one = r
        .groups
        .iter()
        .find(|g| g.label == "vehicle.car.target_axle_load_t=4")
        .unwrap();
    assert_eq!(one.outcome, Err(Unfit::TooFewPoints { usable: 1 }));
    assert!(r.groups.iter().any(|g| g.outcome.is_ok()));
    // Contact-loss counts are 1 and 0 ... a power law of a quantity that is 0 somewhere is refused.
    let spec: FitSpec = "wheel.car1.wheel1.contact_loss_count:track.support.modulus_mpa"
        .parse()
        .unwrap();
    let r = analyze::fit_groups(&table, &spec, &[], FitModel::Power).unwrap();
    assert_eq!(
        r.groups[0].outcome,
        Err(Unfit::NonPositive { count: 3, of: 3 })
    );
    let fits = analyze::fits_table(&[r]).unwrap();
    let status = fits
        .column("status")
        .unwrap()
        .str()
        .unwrap()
        .get(0)
        .unwrap()
        .to_string();
    assert!(status.starts_with("non-positive values"), "{status}");
    assert_eq!(fits.column("a").unwrap().null_count(), 1);
    // An unknown column is a usage error naming it.
    let bad: FitSpec = "max_rail_deflection:track.support.modulus_mpa"
        .parse()
        .unwrap();
    let e = analyze::fit_groups(&table, &bad, &[], FitModel::Power)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`max_rail_deflection`") && e.contains("did you mean"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// Offsets of the chunks of an MCAP file, and the messages in each.
fn chunks(bytes: &[u8]) -> Vec<(u64, u64, usize)> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    summary
        .chunk_indexes
        .iter()
        .map(|c| {
            (
                c.chunk_start_offset,
                c.chunk_length,
                summary.stream_chunk(bytes, c).unwrap().count(),
            )
        })
        .collect()
}

#[test]
fn a_truncated_file_is_read_up_to_its_last_complete_chunk() {
    let dir = temp_dir("analyze", "truncated");
    let run = FixtureRun {
        chunk_size: 16 * 1024,
        steps: 300,
        ..FixtureRun::default()
    };
    let bytes = run.write();
    let chunks = chunks(&bytes);
    assert!(
        chunks.len() > 6,
        "want several chunks, got {}",
        chunks.len()
    );
    // Cut in the middle of the 5th chunk: chunks 0..4 survive.
    let (start, len, _) = chunks[4];
    let cut = (start + len / 2) as usize;
    let expected: usize = chunks[..4].iter().map(|c| c.2).sum();
    let path = dir.join("killed.mcap");
    std::fs::write(&path, &bytes[..cut]).unwrap();

    let log = read_log(&path, &ChannelFilter::All).unwrap();
    let damage = log.damage.clone().expect("damage reported");
    assert!(damage.truncated, "{damage:?}");
    assert_eq!(damage.recovered_messages, expected);
    assert_eq!(log.messages, expected);
    let decoded: usize = log.channels.values().map(|c| c.messages).sum::<usize>()
        + log.skipped.values().sum::<usize>();
    assert_eq!(decoded, expected);

    let o = railvti(&["analyze", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains("killed.mcap: truncated")
            && err.contains(&format!("recovered {expected} messages")),
        "{err}"
    );
    assert!(text(&o.stdout).contains("killed.mcap"));

    // A flipped byte inside the 6th chunk: its CRC fails, the 5 before it are kept.
    let (start, len, _) = chunks[5];
    let mut bad = bytes.clone();
    bad[(start + len / 2) as usize] ^= 0x55;
    let path = dir.join("flipped.mcap");
    std::fs::write(&path, &bad).unwrap();
    let log = read_log(&path, &ChannelFilter::All).unwrap();
    let damage = log.damage.clone().expect("damage reported");
    assert!(!damage.truncated, "{damage:?}");
    assert_eq!(
        damage.recovered_messages,
        chunks[..5].iter().map(|c| c.2).sum::<usize>()
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn bad_files_exit_2_naming_the_file_unless_keep_going() {
    let dir = temp_dir("analyze", "bad");
    let good = write(&dir, "good.mcap", &FixtureRun::default());
    let not_mcap = dir.join("notes.mcap");
    std::fs::write(&not_mcap, "this is not an MCAP file\n").unwrap();
    let no_scenario = write(
        &dir,
        "noscenario.mcap",
        &FixtureRun {
            with_scenario: false,
            ..FixtureRun::default()
        },
    );
    let no_contact = write(
        &dir,
        "nocontact.mcap",
        &FixtureRun {
            with_contact: false,
            ..FixtureRun::default()
        },
    );
    let s = |p: &Path| p.to_str().unwrap().to_string();

    let o = railvti(&["analyze", &s(&not_mcap)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("notes.mcap: not an MCAP file"),
        "{}",
        text(&o.stderr)
    );

    let o = railvti(&["analyze", &s(&no_scenario)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("noscenario.mcap: no `railvti.scenario`"),
        "{}",
        text(&o.stderr)
    );

    // Without a fit that needs it, a missing channel only leaves peaks empty ...
    let o = railvti(&["analyze", &s(&no_contact)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("no channel `/contact/wheel_rail`"));
    // ... but a requested peak needs its channel.
    let o = railvti(&[
        "analyze",
        &s(&no_contact),
        "--fit",
        "dynamic_factor:track.support.modulus_mpa",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(
        err.contains("nocontact.mcap: `dynamic_factor` needs channel `/contact/wheel_rail`"),
        "{err}"
    );

    assert!(!err.contains("messages: /contact"), "{err}");

    let o = railvti(&[
        "analyze",
        &s(&dir),
        "--fit",
        "dynamic_factor:track.support.modulus_mpa",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "the first bad file stops the batch"
    );

    let o = railvti(&[
        "analyze",
        &s(&dir),
        "--keep-going",
        "--fit",
        "dynamic_factor:track.support.modulus_mpa",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains("skipped 3 of 4 files"), "{err}");
    for name in ["notes.mcap", "noscenario.mcap", "nocontact.mcap"] {
        assert!(err.contains(name), "{name} not reported: {err}");
    }
    let out = text(&o.stdout);
    assert!(
        out.contains("good.mcap") && out.contains("fewer than 2 usable points"),
        "{out}"
    );
    assert!(good.exists());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn export_writes_every_channel_as_parquet_that_reads_back() {
    let dir = temp_dir("analyze", "export");
    let run = FixtureRun::default();
    let path = write(&dir, "run.mcap", &run);
    let out = dir.join("parquet");
    let o = railvti(&[
        "analyze",
        "export",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for stem in [
        "contact_wheel_rail",
        "rail_deflection",
        "track_probes",
        "vehicle_state",
        "rail_axial_force",
        "solver_step",
        "foxglove_scene",
        "runs",
    ] {
        assert!(
            out.join(format!("{stem}.parquet")).exists(),
            "{stem}.parquet missing: {}",
            text(&o.stdout)
        );
    }
    assert!(text(&o.stderr).contains("/extra/raw"));
    let file = std::fs::File::open(out.join("contact_wheel_rail.parquet")).unwrap();
    let back = ParquetReader::new(file).finish().unwrap();
    let log = read_log(&path, &ChannelFilter::All).unwrap();
    let orig = log.table("/contact/wheel_rail").unwrap();
    assert_eq!(back.shape(), orig.shape());
    assert!(back.equals_missing(orig));
    let file = std::fs::File::open(out.join("rail_deflection.parquet")).unwrap();
    let back = ParquetReader::new(file).finish().unwrap();
    let w = back
        .column("w_m")
        .unwrap()
        .list()
        .unwrap()
        .get_as_series(0)
        .unwrap();
    assert_eq!(w.len(), run.nodes);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn outputs_csv_parquet_and_plots() {
    let dir = temp_dir("analyze", "outputs");
    sweep(&dir.join("runs"));
    let runs = dir.join("runs");
    let (csv, pq, plots) = (dir.join("csv"), dir.join("pq"), dir.join("plots"));
    let fit = [
        "--fit",
        "rd_mm_per_t:track.support.modulus_mpa",
        "--by",
        "vehicle.car.target_axle_load_t,irregularity.0.depth_mm",
    ];
    let mut args = vec![
        "analyze",
        runs.to_str().unwrap(),
        "--format",
        "csv",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
    ];
    args.extend(fit);
    let o = railvti(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let fits = std::fs::read_to_string(csv.join("fits.csv")).unwrap();
    assert_eq!(fits.lines().count(), 1 + 3, "{fits}");
    let peaks = std::fs::read_to_string(csv.join("peaks.csv")).unwrap();
    assert_eq!(peaks.lines().count(), 1 + 15);
    let png = std::fs::read(plots.join("rd_mm_per_t_vs_track.support.modulus_mpa.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(
        png.len() > 5000,
        "a PNG of {} bytes has nothing drawn",
        png.len()
    );
    let svg = std::fs::read_to_string(plots.join("rd_mm_per_t_vs_track.support.modulus_mpa.svg"))
        .unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("vehicle.car.target_axle_load_t=4"),
        "legend missing"
    );
    assert!(
        svg.matches("<circle").count() >= 15 + 3,
        "15 points and 3 legend marks"
    );
    assert!(svg.matches("<polyline").count() >= 3, "3 fitted curves");

    let mut args = vec![
        "analyze",
        runs.to_str().unwrap(),
        "--format",
        "parquet",
        "--out",
        pq.to_str().unwrap(),
    ];
    args.extend(fit);
    let o = railvti(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let back = ParquetReader::new(std::fs::File::open(pq.join("runs.parquet")).unwrap())
        .finish()
        .unwrap();
    assert_eq!(back.height(), 15);
    assert_eq!(
        back.column("track.support.modulus_mpa").unwrap().dtype(),
        &DataType::Float64
    );

    // Default: readable tables on stdout.
    let mut args = vec!["analyze", runs.to_str().unwrap()];
    args.extend(fit);
    let o = railvti(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("runs (15)") && out.contains("peaks") && out.contains("fits"),
        "{out}"
    );
    assert!(text(&o.stderr).contains("files/s"));
    let _ = std::fs::remove_dir_all(dir);
}

/// The real log of the repository's sample: the peaks
/// found in its channels agree with the summary the simulation wrote.
#[test]
fn the_sample_log_agrees_with_its_own_summary() {
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/paper-baseline.mcap");
    let log = read_log(&sample, &analyze::batch::peak_topics()).unwrap();
    assert!(log.damage.is_none());
    let row = analyze::peaks(&log).unwrap();
    let summary = log.metadata.get("railvti.summary").expect("summary record");
    // The summary saw every step; the channels may be decimated
    // (`output.*_every_n_steps`), so their peaks are at most the summary's and close to it.
    for peak in ["max_contact_force_kn", "max_rail_deflection_mm"] {
        let logged: f64 = summary[peak].parse().unwrap();
        let found = num(&row, peak);
        assert!(
            found <= logged * (1.0 + 1e-12) && found >= logged * (1.0 - 1e-3),
            "{peak}: {found} from the channels, {logged} in the summary"
        );
    }
    let t: f64 = summary["max_rail_deflection_t_s"].parse().unwrap();
    assert!((num(&row, "max_rail_deflection_mm.t_s") - t).abs() < 0.01);
}

/// Real logs of varied runs (discrete support, a loss of contact, moving
/// forces, a quarter car, a two-car train under axial force with decimated
/// channels and two probes): the peaks each run records in its log
/// (`railvti.peaks`) are exactly, bit for bit, the peaks its channels give,
/// and a log whose record cannot be trusted is analyzed from its channels.
#[test]
fn the_peaks_a_run_records_are_the_peaks_of_its_channels() {
    let dir = temp_dir("analyze", "recorded");
    let short = ["--set", "vehicle.end_m=27.5"];
    let cases: &[(&str, &[&str])] = &[
        ("discrete", &["--set", "track.support.kind=discrete"]),
        (
            "contact-loss",
            &[
                "--set",
                "irregularity=[{kind=\"v_dip\",x_m=26.5,depth_mm=20,length_m=0.3}]",
                "--set",
                "vehicle.speed_kmh=300",
            ],
        ),
        ("moving-forces", &["--set", "vehicle.kind=moving_forces"]),
        ("quarter-car", &["--set", "vehicle.kind=quarter_car"]),
        (
            "train",
            &[
                "--set",
                "track.length_m=80",
                "--set",
                "vehicle.start_m=50",
                "--set",
                "vehicle.end_m=52",
                "--set",
                "vehicle.cars=2",
                "--set",
                "track.axial.temperature_change_c=40",
                "--set",
                "output.vehicle_every_n_steps=3",
                "--set",
                "output.contact_every_n_steps=2",
                "--set",
                "output.probes_every_n_steps=5",
                "--set",
                "output.deflection_rate_hz=200",
                "--set",
                "probes=[{name=\"a\",x_m=51.0},{name=\"b\",x_m=52.1}]",
            ],
        ),
    ];
    let recorded_way = analyze::BatchOptions::default();
    let channel_way = analyze::BatchOptions {
        from_channels: true,
        ..Default::default()
    };
    let mut results = Vec::new();
    for (name, args) in cases {
        let path = dir.join(format!("{name}.mcap"));
        let mut all = vec!["simulate", "-o", path.to_str().unwrap()];
        all.extend(short);
        all.extend(*args);
        let out = railvti(&all);
        assert!(out.status.success(), "{name}: {}", text(&out.stderr));
        let recorded = analyze::analyze_file(&path, &recorded_way).unwrap();
        let from_channels = analyze::analyze_file(&path, &channel_way).unwrap();
        assert!(
            recorded.from_record,
            "{name}: no usable railvti.peaks record"
        );
        assert!(!from_channels.from_record);
        assert_eq!(recorded.peaks, from_channels.peaks, "{name}");
        assert_eq!(recorded.run, from_channels.run, "{name}");
        assert_eq!(recorded.notes, from_channels.notes, "{name}");
        results.push((path, from_channels));
    }
    let peak = |i: usize, name: &str| -> Option<f64> {
        let cells = &results[i].1.peaks;
        cells
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, c)| c.as_f64())
    };
    // The cases exercise what they are meant to.
    assert!(peak(0, "max_pad_force_kn").is_some_and(|f| f > 0.0));
    assert!(peak(1, "contact_loss_count").is_some_and(|n| n > 0.0));
    assert!(
        results[2]
            .1
            .notes
            .iter()
            .any(|n| n.contains("no acceleration field"))
    );
    assert!(peak(3, "vehicle.sprung.max_abs_bounce_m_per_s2").is_some());
    assert!(peak(4, "peak_axial_force_kn").is_some_and(|f| f < -600.0));
    assert!(peak(4, "probe.b.max_rail_deflection_mm").is_some());
    assert!(peak(4, "wheel.car2.wheel4.max_contact_force_kn").is_some());

    // The command line: both ways write the same tables, and say which way they took.
    let logs = dir.to_str().unwrap();
    let (a, b) = (dir.join("by-record"), dir.join("by-channels"));
    let by_record = railvti(&[
        "analyze",
        logs,
        "--format",
        "csv",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(by_record.status.success(), "{}", text(&by_record.stderr));
    assert!(
        text(&by_record.stderr).contains("peaks of 5 from their railvti.peaks record, of 0"),
        "{}",
        text(&by_record.stderr)
    );
    let by_channels = railvti(&[
        "analyze",
        logs,
        "--from-channels",
        "--format",
        "csv",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(text(&by_channels.stderr).contains("peaks of 0 from their railvti.peaks record, of 5"));
    for table in ["runs.csv", "peaks.csv"] {
        assert_eq!(
            std::fs::read(a.join(table)).unwrap(),
            std::fs::read(b.join(table)).unwrap(),
            "{table}"
        );
    }

    // A flipped byte in the summary section: its CRC fails, the channels decide.
    let (path, expected) = &results[0];
    let mut bytes = std::fs::read(path).unwrap();
    let at = bytes.len() - 37 - 10;
    bytes[at] ^= 0x55;
    let damaged = dir.join("damaged-summary.mcap");
    std::fs::write(&damaged, &bytes).unwrap();
    let r = analyze::analyze_file(&damaged, &recorded_way).unwrap();
    assert!(!r.from_record);
    let cells = |c: &[(String, analyze::table::Cell)]| {
        c.iter()
            .filter(|(n, _)| n != "file")
            .cloned()
            .collect::<Vec<_>>()
    };
    assert_eq!(cells(&r.peaks), cells(&expected.peaks));
    // A changed byte in the railvti.peaks record's cells (MCAP gives metadata
    // no CRC; the record carries its own): the channels decide.
    let bytes = std::fs::read(path).unwrap();
    let head: &[u8] = b"[[\"max_contact_force_kn\",";
    let cells_at = bytes
        .windows(head.len())
        .position(|w| w == head)
        .expect("the record's head cells");
    for k in 0..40 {
        let mut b = bytes.clone();
        b[cells_at + 1 + k * 13] ^= 0x01;
        std::fs::write(&damaged, &b).unwrap();
        let r = analyze::analyze_file(&damaged, &recorded_way).unwrap();
        assert!(!r.from_record, "byte {k} of the cells changed");
        assert_eq!(cells(&r.peaks), cells(&expected.peaks));
    }
    // A --fit peak that neither way has (no such probe): the record answers, as the channels would.
    let asking = |from_channels| analyze::BatchOptions {
        required_peaks: vec!["probe.elsewhere.max_rail_deflection_mm".into()],
        from_channels,
        ..Default::default()
    };
    let (r, c) = (
        analyze::analyze_file(path, &asking(false)).unwrap(),
        analyze::analyze_file(path, &asking(true)).unwrap(),
    );
    assert!(r.from_record);
    assert_eq!(r.peaks, c.peaks);
    let _ = std::fs::remove_dir_all(dir);
}
