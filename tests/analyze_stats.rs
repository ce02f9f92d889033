//! `railvti analyze stats` on real logs: 8 short runs (4 speeds x 2 support
//! moduli, a 1 mm dip), made here with `railvti simulate --json -o`. The
//! tables have their columns; the exceedance probability over the runs is
//! exactly the share of runs whose summary (`simulate --json`) is above the
//! threshold, the mean and median those of the summaries; the risk map's
//! share per bin is the share of runs above it in `analyze line`'s table;
//! the grid's main effects are shares of the variance; bad input exits 2
//! naming the flag and the value.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::common::run::{railvti, s, temp_dir, text};

const SPEEDS_KMH: [f64; 4] = [100.0, 140.0, 180.0, 220.0];
const MODULI_MPA: [f64; 2] = [30.0, 90.0];

/// One run: its log and `simulate --json`'s summary.
struct Run {
    summary: serde_json::Value,
}

/// Makes the 8 logs in `dir/runs`, in run order (their names sort so).
fn make_runs(dir: &Path) -> Vec<Run> {
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    let mut out = Vec::new();
    for (i, (v, k)) in SPEEDS_KMH
        .iter()
        .flat_map(|v| MODULI_MPA.iter().map(move |k| (v, k)))
        .enumerate()
    {
        let path = runs.join(format!("run{i}.mcap"));
        let (speed, modulus) = (
            format!("vehicle.speed_kmh={v}"),
            format!("track.support.modulus_mpa={k}"),
        );
        let o = railvti(&[
            "simulate",
            "--json",
            "-o",
            s(&path),
            "--set",
            "vehicle.end_m=27.5",
            "--set",
            "irregularity=[{kind=\"v_dip\",x_m=26.5,depth_mm=1.0,length_m=1.0}]",
            "--set",
            &speed,
            "--set",
            &modulus,
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(summary["status"], "complete");
        out.push(Run { summary });
    }
    out
}

fn parquet(path: PathBuf) -> DataFrame {
    ParquetReader::new(
        std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .finish()
    .unwrap()
}

fn names(df: &DataFrame) -> Vec<String> {
    df.get_column_names()
        .iter()
        .map(|c| c.to_string())
        .collect()
}

fn f64s(df: &DataFrame, c: &str) -> Vec<Option<f64>> {
    df.column(c)
        .unwrap()
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .collect()
}

fn strs(df: &DataFrame, c: &str) -> Vec<Option<String>> {
    df.column(c)
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|s| s.map(String::from))
        .collect()
}

/// The rows of `df` where text column `c` is `v`.
fn rows_where(df: &DataFrame, c: &str, v: &str) -> Vec<usize> {
    strs(df, c)
        .iter()
        .enumerate()
        .filter(|(_, s)| s.as_deref() == Some(v))
        .map(|(i, _)| i)
        .collect()
}

#[test]
fn stats_of_real_logs_are_the_shares_and_moments_of_their_summaries() {
    let dir = temp_dir("analyze_stats", "real");
    let runs = make_runs(&dir);
    let force: Vec<f64> = runs
        .iter()
        .map(|r| r.summary["max_contact_force_kn"].as_f64().unwrap())
        .collect();
    let mut sorted = force.clone();
    sorted.sort_by(f64::total_cmp);
    // a threshold between the 3rd and 4th largest: 3 of 8 runs above it
    let threshold = 0.5 * (sorted[4] + sorted[5]);
    let expected_exceed = force.iter().filter(|f| **f > threshold).count();
    assert_eq!(expected_exceed, 3);
    let out = dir.join("tables");
    let plots = dir.join("plots");
    let t = format!("max_contact_force_kn={threshold}");
    let o = railvti(&[
        "analyze",
        "stats",
        s(&dir.join("runs")),
        "--threshold",
        &t,
        "--out",
        s(&out),
        "--plot",
        s(&plots),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    println!("{stdout}");
    assert!(stdout.contains("stats: 8 runs"), "{stdout}");
    assert!(stdout.contains("a full-factorial grid"), "{stdout}");

    // the stats table: its columns, and the summaries' moments
    let stats = parquet(out.join("stats.parquet"));
    assert_eq!(
        names(&stats),
        [
            "output",
            "n",
            "missing",
            "mean",
            "sd",
            "se_mean",
            "mean_lo95",
            "mean_hi95",
            "min",
            "q05",
            "q50",
            "q95",
            "q99",
            "max"
        ]
    );
    let row = rows_where(&stats, "output", "max_contact_force_kn")[0];
    let n = force.len() as f64;
    let mean = force.iter().sum::<f64>() / n;
    let sd = (force.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert_eq!(f64s(&stats, "n")[row], Some(8.0));
    let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() <= 1e-12 * b.abs();
    assert!(close(f64s(&stats, "mean")[row], mean));
    assert!(close(f64s(&stats, "sd")[row], sd));
    // type 7 median of 8 values: halfway between the 4th and 5th
    assert!(close(
        f64s(&stats, "q50")[row],
        0.5 * (sorted[3] + sorted[4])
    ));
    assert_eq!(f64s(&stats, "max")[row], Some(sorted[7]));
    for (output, key) in [
        ("dynamic_factor", "dynamic_factor"),
        ("max_rail_deflection_mm", "max_rail_deflection_mm"),
    ] {
        let row = rows_where(&stats, "output", output)[0];
        let want = runs
            .iter()
            .map(|r| r.summary[key].as_f64().unwrap())
            .sum::<f64>()
            / n;
        assert!(close(f64s(&stats, "mean")[row], want), "{output}");
    }

    // the exceedance: exactly the share of the summaries above the threshold
    let ex = parquet(out.join("exceedance.parquet"));
    assert_eq!(
        names(&ex),
        [
            "output",
            "threshold",
            "n",
            "exceed",
            "p",
            "p_lo95",
            "p_hi95"
        ]
    );
    let row = rows_where(&ex, "output", "max_contact_force_kn");
    assert_eq!(row.len(), 1);
    let row = row[0];
    assert_eq!(f64s(&ex, "exceed")[row], Some(expected_exceed as f64));
    assert_eq!(f64s(&ex, "p")[row], Some(expected_exceed as f64 / 8.0));
    let (lo, hi) = (
        f64s(&ex, "p_lo95")[row].unwrap(),
        f64s(&ex, "p_hi95")[row].unwrap(),
    );
    // Wilson for 3 of 8: 0.13684 .. 0.69426
    assert!(
        (lo - 0.13684).abs() < 1e-5 && (hi - 0.69426).abs() < 1e-5,
        "{lo} {hi}"
    );

    // convergence: the last step is the whole sample's estimate
    let conv = parquet(out.join("convergence.parquet"));
    assert_eq!(
        names(&conv),
        [
            "output",
            "statistic",
            "threshold",
            "runs",
            "n",
            "value",
            "lo95",
            "hi95"
        ]
    );
    let last: Vec<usize> = rows_where(&conv, "output", "max_contact_force_kn")
        .into_iter()
        .filter(|&i| strs(&conv, "statistic")[i].as_deref() == Some("p_exceed"))
        .collect();
    assert_eq!(last.len(), 1, "8 runs: one checkpoint");
    assert_eq!(
        f64s(&conv, "value")[last[0]],
        Some(expected_exceed as f64 / 8.0)
    );

    // sensitivity: both varied inputs, the grid's main effects are shares of
    // the variance (each in 0..1, and together at most 1)
    let sens = parquet(out.join("sensitivity.parquet"));
    assert_eq!(
        names(&sens),
        [
            "output",
            "input",
            "n",
            "spearman",
            "classes",
            "sobol_first",
            "sobol_first_eta2",
            "estimator",
            "note"
        ]
    );
    let rows = rows_where(&sens, "output", "max_contact_force_kn");
    let inputs: Vec<Option<String>> = rows
        .iter()
        .map(|&i| strs(&sens, "input")[i].clone())
        .collect();
    // (in the order of the scenario's keys)
    assert_eq!(
        inputs,
        [
            Some("track.support.modulus_mpa".to_string()),
            Some("vehicle.speed_kmh".to_string())
        ]
    );
    let s1: Vec<f64> = rows
        .iter()
        .map(|&i| f64s(&sens, "sobol_first")[i].unwrap())
        .collect();
    assert!(
        s1.iter().all(|s| (0.0..=1.0).contains(s)) && s1[0] + s1[1] <= 1.0 + 1e-12,
        "{s1:?}"
    );
    assert_eq!(f64s(&sens, "classes")[rows[0]], Some(2.0));
    assert_eq!(f64s(&sens, "classes")[rows[1]], Some(4.0));
    assert!(
        strs(&sens, "estimator")[rows[0]]
            .as_deref()
            .unwrap()
            .starts_with("grid")
    );
    // every run on the softer support deflects more than every run on the
    // stiffer one: the moduli's ranks tie in two groups of 4 (2.5 and 6.5),
    // the deflections rank 5..8 and 1..4, so rho = -32 / sqrt(32 * 42)
    let rows = rows_where(&sens, "output", "max_rail_deflection_mm");
    let rho = f64s(&sens, "spearman")[rows[0]].unwrap();
    assert!((rho + (32.0f64 / 42.0).sqrt()).abs() < 1e-12, "{rho}");

    // the risk map: per bin, the share of runs above the threshold in
    // `analyze line`'s table of the same logs
    let line_csv = dir.join("line.parquet");
    let o = railvti(&[
        "analyze",
        "line",
        s(&dir.join("runs")),
        "--out",
        s(&line_csv),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let line = parquet(line_csv);
    let (xs, fs) = (
        f64s(&line, "chainage_m"),
        f64s(&line, "max_contact_force_kn"),
    );
    let risk = parquet(out.join("risk.parquet"));
    assert_eq!(
        names(&risk),
        [
            "quantity",
            "threshold",
            "chainage_m",
            "n",
            "exceed",
            "p",
            "p_lo95",
            "p_hi95"
        ]
    );
    let (rx, rn, rk) = (
        f64s(&risk, "chainage_m"),
        f64s(&risk, "n"),
        f64s(&risk, "exceed"),
    );
    assert!(
        rk.iter().any(|k| k.unwrap() > 0.0),
        "somewhere a run is above"
    );
    for i in 0..risk.height() {
        let x = rx[i].unwrap();
        let here: Vec<f64> = xs
            .iter()
            .zip(&fs)
            .filter(|(a, _)| (a.unwrap() - x).abs() < 1e-9)
            .filter_map(|(_, f)| *f)
            .collect();
        assert_eq!(rn[i], Some(here.len() as f64), "bin at {x} m");
        assert_eq!(
            rk[i],
            Some(here.iter().filter(|f| **f > threshold).count() as f64),
            "bin at {x} m"
        );
    }
    let q = parquet(out.join("line_quantiles.parquet"));
    assert_eq!(
        names(&q),
        ["quantity", "chainage_m", "n", "q05", "q50", "q95"]
    );

    // plots: the distribution and convergence of the shown outputs, the line maps
    for f in [
        "max_contact_force_kn.distribution.png",
        "max_contact_force_kn.convergence.svg",
        "line_max_contact_force_kn.png",
        "line_max_rail_deflection_mm.svg",
    ] {
        let bytes = std::fs::read(plots.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(
            bytes.len() > 5000,
            "{f}: {} bytes, nothing drawn",
            bytes.len()
        );
    }

    // --json: the same tables in one object
    let o = railvti(&[
        "analyze",
        "stats",
        s(&dir.join("runs")),
        "--threshold",
        &t,
        "--json",
        "--no-line",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["runs"], 8);
    let ex = j["exceedance"].as_array().unwrap();
    assert_eq!(ex.len(), 1);
    assert_eq!(ex[0]["p"].as_f64(), Some(3.0 / 8.0));
    assert!(
        j["risk"].as_array().unwrap().is_empty(),
        "--no-line: no risk map"
    );

    // bad input: exit 2 naming the flag and value
    let logs = dir.join("runs");
    let one = logs.join("run0.mcap");
    for (args, needle) in [
        (
            vec!["--threshold", "nosuch_kn=1"],
            "--threshold nosuch_kn=1",
        ),
        (
            vec!["--threshold", "max_contact_force_kn"],
            "expected COLUMN=VALUE",
        ),
        (
            vec!["--threshold", "max_contact_force_kn=abc"],
            "`abc` is not a finite number",
        ),
        (vec!["--bin-m", "0"], "--bin-m 0"),
        (vec!["--output", "nosuch"], "--output nosuch"),
        (vec!["--format", "csv"], "--format csv needs --out DIR"),
    ] {
        let mut all = vec!["analyze", "stats", s(&logs)];
        all.extend(args.iter().copied());
        let o = railvti(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let o = railvti(&["analyze", "stats", s(&one)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("1 finished run: a distribution needs at least 2")
    );
    let _ = std::fs::remove_dir_all(dir);
}
