//! `railvti analyze degradation DIR`: on a real loop's folder (made once
//! here with `railvti degrade`, a dip on an 80 m discrete track, about
//! 10 s) the tables are the loop's records and the summary the loop's own;
//! on hand-made folders the interpolation in MGT and the level's standard
//! deviation are checked against hand-computed values; bad input exits 2
//! naming the file, the line or the option.

use std::path::{Path, PathBuf};

use polars::prelude::*;
use railvti::Scenario;
use railvti::scenario::{Degradation, Irregularity, SupportKind};
use railvti_degrade::LoopStep;

use crate::common::run::{railvti, s, stderr, temp_dir, text};

/// A real loop, run by `railvti degrade --json`: its folder, its records
/// (read back from its `degradation.jsonl`) and the command's summary.
fn real_loop() -> (PathBuf, Vec<LoopStep>, serde_json::Value) {
    // as crates/degrade/src/run.rs's tests: the car from 24 to 75 m passes
    // the sleepers from 26.5 to 51 m whole; a dip at 38 m
    let mut sc = Scenario::default();
    sc.track.length_m = 80.0;
    sc.track.support.kind = SupportKind::Discrete;
    sc.vehicle.start_m = 24.0;
    sc.vehicle.end_m = 75.0;
    sc.probes.clear();
    sc.irregularity.push(Irregularity::CosineDip {
        x_m: 38.0,
        depth_mm: 1.0,
        length_m: 1.0,
    });
    sc.degradation = Some(
        toml::from_str::<Degradation>("axle_passes = 2e5\nmax_increment_mm = 0.5\nmax_steps = 4")
            .unwrap(),
    );
    let dir = temp_dir("analyze_degradation", "loop");
    let scenario = dir.join("loop.toml");
    std::fs::write(&scenario, sc.to_toml()).unwrap();
    let out = dir.join("loop");
    let o = railvti(&["degrade", s(&scenario), "--out", s(&out), "--json", "-q"]);
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let steps = std::fs::read_to_string(out.join("degradation.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    (dir, steps, summary)
}

fn parquet(path: &Path) -> DataFrame {
    ParquetReader::new(
        std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .finish()
    .unwrap()
}

fn f64s(df: &DataFrame, c: &str) -> Vec<Option<f64>> {
    df.column(c)
        .unwrap_or_else(|e| panic!("{c}: {e}"))
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .collect()
}

fn values(df: &DataFrame, c: &str) -> Vec<f64> {
    f64s(df, c).into_iter().map(|v| v.unwrap()).collect()
}

fn names(df: &DataFrame) -> Vec<String> {
    df.get_column_names()
        .iter()
        .map(|c| c.to_string())
        .collect()
}

#[test]
fn a_real_loop_gives_its_records_as_tables_a_summary_and_plots() {
    let (dir, steps, degraded) = &real_loop();
    let out = dir.join("loop");
    tables_of_a_real_loop(&out, steps, degraded);
    plots_and_summary_of_a_real_loop(&out, steps);
    std::fs::remove_dir_all(dir).unwrap();
}

/// The tables are the loop's records, the summary `railvti degrade`'s.
fn tables_of_a_real_loop(dir: &Path, steps: &[LoopStep], degraded: &serde_json::Value) {
    assert!(steps.len() >= 3, "{} steps", steps.len());
    let out = temp_dir("analyze_degradation", "real_out");
    let (a, b) = (&steps[1], &steps[2]);
    let mid = 0.5 * (a.mgt_before + b.mgt_before);
    let at = format!("{},{mid}", a.mgt_before);
    let o = railvti(&[
        "analyze",
        "degradation",
        s(dir),
        "--at-mgt",
        &at,
        "--window-m",
        "20",
        "--out",
        s(&out),
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "steps",
        "axle_passes",
        "mgt",
        "max_settlement_mm",
        "max_settlement_at_m",
        "hanging_sleepers",
        "first_max_contact_force_kn",
        "last_max_contact_force_kn",
    ] {
        assert_eq!(summary[key], degraded[key], "{key}");
    }
    let last = steps.last().unwrap();
    let max = last.settlement_mm.iter().copied().fold(0.0, f64::max);
    let at_max = last.settlement_mm.iter().position(|v| *v == max).unwrap();
    assert_eq!(summary["steps"], steps.len());
    assert_eq!(summary["finished"], true);
    assert_eq!(summary["mgt"], last.mgt_before);
    assert_eq!(summary["axle_passes"], last.axle_passes_before);
    assert_eq!(summary["max_settlement_mm"], max);
    assert_eq!(summary["max_settlement_at_m"], last.sleeper_x_m[at_max]);
    assert_eq!(
        summary["first_max_contact_force_kn"],
        steps[0].max_contact_force_kn[0]
    );
    assert_eq!(
        summary["last_max_contact_force_kn"],
        last.max_contact_force_kn[0]
    );
    // the dip settles most near it
    assert!((36.0..40.0).contains(&last.sleeper_x_m[at_max]));

    let n = last.sleeper_x_m.len();
    let growth = parquet(&out.join("growth.parquet"));
    assert_eq!(
        names(&growth),
        [
            "step",
            "mgt",
            "axle_passes",
            "sleeper_x_m",
            "settlement_mm",
            "void_mm",
            "largest_cycle_kn"
        ]
    );
    assert_eq!(growth.height(), steps.len() * n);
    let want: Vec<f64> = steps.iter().flat_map(|r| r.settlement_mm.clone()).collect();
    assert_eq!(values(&growth, "settlement_mm"), want);
    let want: Vec<Option<f64>> = steps.iter().flat_map(|r| r.void_mm.clone()).collect();
    assert_eq!(f64s(&growth, "void_mm"), want);

    let st = parquet(&out.join("steps.parquet"));
    assert_eq!(st.height(), steps.len());
    assert_eq!(
        values(&st, "mgt"),
        steps.iter().map(|r| r.mgt_before).collect::<Vec<_>>()
    );
    assert_eq!(values(&st, "max_settlement_mm").last(), Some(&max));
    assert_eq!(
        values(&st, "hanging_sleepers"),
        steps
            .iter()
            .map(|r| r.void_mm.iter().flatten().count() as f64)
            .collect::<Vec<_>>()
    );

    // at a record's tonnage its settlement exactly, halfway the mean of two
    let p = parquet(&out.join("settlement_profile.parquet"));
    assert_eq!(
        names(&p),
        ["mgt", "step", "sleeper_x_m", "settlement_mm", "void_mm"]
    );
    assert_eq!(p.height(), 2 * n);
    let settled = values(&p, "settlement_mm");
    assert_eq!(settled[..n], a.settlement_mm[..]);
    for k in 0..n {
        let want = 0.5 * (a.settlement_mm[k] + b.settlement_mm[k]);
        assert!((settled[n + k] - want).abs() <= 1e-12 * want.abs().max(1.0));
    }
    assert_eq!(values(&p, "step")[n], a.step as f64);

    // the level: flat at step 0 (no level.csv), then the files' spread
    let lv = parquet(&out.join("level_std.parquet"));
    assert_eq!(
        names(&lv),
        ["step", "mgt", "from_m", "to_m", "level_std_mm"]
    );
    let level = std::fs::read_to_string(dir.join("steps/0001/level.csv")).unwrap();
    let x: Vec<f64> = level
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    let windows = ((x[x.len() - 1] - x[0]) / 20.0).floor() as usize;
    assert_eq!(lv.height(), windows * steps.len());
    let (step, std) = (values(&lv, "step"), values(&lv, "level_std_mm"));
    assert!(step[..windows].iter().all(|s| *s == 0.0));
    assert!(std[..windows].iter().all(|s| *s == 0.0));
    let last_std = &std[std.len() - windows..];
    assert!(last_std.iter().any(|s| *s > 0.0), "{last_std:?}");
    assert_eq!(
        summary["max_level_std_mm"],
        last_std.iter().copied().fold(0.0, f64::max)
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// The readable summary, the plots, a tonnage past the end.
fn plots_and_summary_of_a_real_loop(dir: &Path, steps: &[LoopStep]) {
    let out = temp_dir("analyze_degradation", "plots");
    let (png, svg) = (out.join("profile.png"), out.join("growth.svg"));
    let o = railvti(&[
        "analyze",
        "degradation",
        s(dir),
        "--plot",
        s(&png),
        "--plot-growth",
        s(&svg),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.starts_with(&format!("degradation: {} steps, ", steps.len())),
        "{stdout}"
    );
    assert!(stdout.contains("hanging sleepers: "), "{stdout}");
    assert!(
        stdout.contains(&format!("plotted {}", png.display())),
        "{stdout}"
    );
    // the default window (200 m) is longer than the 80 m track
    assert!(
        stderr(&o).contains("shorter than one window of 200 m"),
        "{}",
        text(&o)
    );
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(
        svg.contains("sleeper at 3"),
        "the most settled sleepers are near the dip"
    );
    assert!(svg.contains("traffic vehicle 1"));
    // a tonnage past the last record: exit 2 naming the option and value
    let o = railvti(&["analyze", "degradation", s(dir), "--at-mgt", "0,99"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        stderr(&o).contains("--at-mgt 99: beyond the loop's last record"),
        "{}",
        text(&o)
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// A hand-made record: 3 sleepers at 10, 11, 12 m.
fn record(step: usize, mgt: f64, settlement_mm: [f64; 3], passes: f64) -> LoopStep {
    LoopStep {
        step,
        axle_passes_before: mgt * 1e5,
        axle_passes: passes,
        mgt_before: mgt,
        sleeper_x_m: vec![10.0, 11.0, 12.0],
        settlement_mm: settlement_mm.to_vec(),
        void_mm: vec![None, (step > 0).then_some(0.2), None],
        largest_cycle_kn: vec![60.0; 3],
        max_contact_force_kn: vec![100.0 + step as f64],
        cycles_kn: vec![vec![vec![60.0]; 3]],
    }
}

/// A loop folder of `records` (one step folder each).
fn hand_made(name: &str, records: &[LoopStep]) -> PathBuf {
    let dir = temp_dir("analyze_degradation", name);
    let mut text = String::new();
    for r in records {
        text += &serde_json::to_string(r).unwrap();
        text.push('\n');
        std::fs::create_dir_all(dir.join(format!("steps/{:04}", r.step))).unwrap();
    }
    std::fs::write(dir.join("degradation.jsonl"), text).unwrap();
    dir
}

fn three_records() -> Vec<LoopStep> {
    vec![
        record(0, 0.0, [0.0, 0.0, 0.0], 5e4),
        record(1, 0.5, [1.0, 2.0, 0.4], 1e5),
        record(2, 1.5, [2.0, 5.0, 0.6], 0.0),
    ]
}

#[test]
fn between_records_the_profile_is_linear_in_mgt() {
    let dir = hand_made("interpolate", &three_records());
    let out = dir.join("out");
    let o = railvti(&[
        "analyze",
        "degradation",
        s(&dir),
        "--at-mgt",
        "0.25,1.25",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let p = parquet(&out.join("settlement_profile.parquet"));
    // 0.25: half of step 1's; 1.25: step 1's plus 0.75 of the way to step 2's
    let want = [0.5, 1.0, 0.2, 1.75, 4.25, 0.55];
    for (got, want) in values(&p, "settlement_mm").iter().zip(want) {
        assert!((got - want).abs() < 1e-12, "{got} against {want}");
    }
    assert_eq!(values(&p, "step"), [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    // the void: that of the track the traffic ran on then
    assert_eq!(
        f64s(&p, "void_mm"),
        [None, None, None, None, Some(0.2), None]
    );
    // the default: 5 tonnages from 0 to 1.5 MGT, as CSV
    let o = railvti(&[
        "analyze",
        "degradation",
        s(&dir),
        "--out",
        s(&out),
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(out.join("settlement_profile.csv")).unwrap();
    let mgts: Vec<&str> = csv
        .lines()
        .skip(1)
        .step_by(3)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(mgts, ["0.0", "0.375", "0.75", "1.125", "1.5"]);
    assert!(csv.starts_with("mgt,step,sleeper_x_m,settlement_mm,void_mm\n"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sine_level_has_the_std_of_its_amplitude_over_root_two() {
    let records = three_records();
    let dir = hand_made("sine", &records);
    // step 1: 2 mm of 25 m wavelength on 0..410 m every 0.5 m; step 2: 1 mm
    for (step, amplitude) in [(1, 2.0), (2, 1.0)] {
        let mut csv = String::from("x_m,r_mm\n");
        for i in 0..=820 {
            let x = i as f64 * 0.5;
            let r = 0.7 + amplitude * (2.0 * std::f64::consts::PI * x / 25.0).sin();
            csv += &format!("{x},{r}\n");
        }
        std::fs::write(dir.join(format!("steps/{step:04}/level.csv")), csv).unwrap();
    }
    let out = dir.join("out");
    let o = railvti(&["analyze", "degradation", s(&dir), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        stderr(&o).contains(
            "the last 10 m of the level (to 410 m) are shorter than a window of 200 m: left out"
        ),
        "{}",
        text(&o)
    );
    let lv = parquet(&out.join("level_std.parquet"));
    assert_eq!(values(&lv, "from_m"), [0.0, 200.0, 0.0, 200.0, 0.0, 200.0]);
    assert_eq!(
        values(&lv, "to_m"),
        [200.0, 400.0, 200.0, 400.0, 200.0, 400.0]
    );
    assert_eq!(values(&lv, "mgt"), [0.0, 0.0, 0.5, 0.5, 1.5, 1.5]);
    let std = values(&lv, "level_std_mm");
    assert_eq!(std[..2], [0.0, 0.0]);
    let root2 = 2f64.sqrt();
    for (got, want) in std[2..]
        .iter()
        .zip([2.0 / root2, 2.0 / root2, 1.0 / root2, 1.0 / root2])
    {
        assert!((got - want).abs() < 1e-9, "{got} against {want}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_cut_last_line_is_skipped_with_a_note() {
    let dir = hand_made("cut", &three_records());
    let path = dir.join("degradation.jsonl");
    let text_ = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, &text_[..text_.len() - 40]).unwrap();
    let o = railvti(&["analyze", "degradation", s(&dir), "--json"]);
    assert!(o.status.success(), "{}", text(&o));
    let e = stderr(&o);
    assert!(e.contains("line 3 is cut"), "{e}");
    assert!(e.contains("the loop stopped before its end"), "{e}");
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (summary["steps"].as_u64(), summary["finished"].as_bool()),
        (Some(2), Some(false))
    );
    assert_eq!(summary["mgt"], 0.5);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `analyze degradation ARGS` exits 2 with every one of `expected` on stderr.
fn refused(args: &[&str], expected: &[&str]) {
    let mut all = vec!["analyze", "degradation"];
    all.extend_from_slice(args);
    let o = railvti(&all);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
    for e in expected {
        assert!(
            stderr(&o).contains(e),
            "{args:?}: expected {e:?} in\n{}",
            text(&o)
        );
    }
}

#[test]
fn bad_input_exits_2_naming_the_file_the_line_or_the_option() {
    let empty = temp_dir("analyze_degradation", "empty");
    let jsonl = empty.join("degradation.jsonl");
    refused(
        &[s(&empty)],
        &[s(&jsonl), "not a degradation loop's folder"],
    );

    let records = three_records();
    let dir = hand_made("corrupt", &records);
    let path = dir.join("degradation.jsonl");
    let good = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let corrupt = format!("{}\n{}\n{}\n", lines[0], &lines[1][..50], lines[2]);
    std::fs::write(&path, corrupt).unwrap();
    refused(&[s(&dir)], &[s(&path), "line 2: not a loop record"]);

    let mut other = records.clone();
    other[2].sleeper_x_m.push(13.0);
    other[2].settlement_mm.push(0.0);
    other[2].void_mm.push(None);
    other[2].largest_cycle_kn.push(0.0);
    let dir = hand_made("sleepers", &other);
    refused(
        &[s(&dir)],
        &["line 3 (step 2): 4 sleepers, step 0 has 3: the records are of different tracks"],
    );

    let dir = hand_made("level", &records);
    let level = dir.join("steps/0001/level.csv");
    std::fs::write(&level, "x_m,r_mm\n0,0.1\n0.5,x\n").unwrap();
    refused(
        &[s(&dir)],
        &[s(&level), "line 3: r_mm = \"x\": expected a finite number"],
    );
    std::fs::write(&level, "x_m,r_mm\n0,0.1\n0.5,0.2\n").unwrap();

    refused(
        &[s(&dir), "--window-m", "0"],
        &["--window-m 0: expected a finite length > 0"],
    );
    refused(
        &[s(&dir), "--at-mgt", "nan"],
        &["--at-mgt NaN: expected a tonnage"],
    );
    refused(
        &[s(&dir), "--at-mgt", "2"],
        &["--at-mgt 2: beyond the loop's last record: step 2 at 1.5 MGT"],
    );
    refused(
        &[s(&dir), "--plot", "x.jpg"],
        &["--plot x.jpg: expected a file ending in .png or .svg"],
    );
    refused(
        &[s(&dir), "--format", "csv"],
        &["--format csv needs --out DIR"],
    );
    for name in ["corrupt", "sleepers"] {
        let d = empty.with_file_name(format!(
            "railvti-analyze_degradation-{name}-{}",
            std::process::id()
        ));
        std::fs::remove_dir_all(&d).unwrap();
    }
    for d in [empty, dir] {
        std::fs::remove_dir_all(&d).unwrap();
    }
}
