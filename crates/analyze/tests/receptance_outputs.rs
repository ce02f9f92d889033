//! The receptance's tables and plot: the tables read back with polars hold
//! the columns and values, the JSON the summary, the plots are PNG and SVG
//! of the size asked for, and existing outputs are kept without force.

use std::f64::consts::PI;
use std::fs;
use std::path::{Path, PathBuf};

use polars::prelude::*;
use railvti_analyze::AnalyzeError;
use railvti_analyze::receptance::{
    CSV, JSON, PARQUET, PLOT_SIZE, PNG, ReceptanceCurve, SVG, column_names, plot_receptance,
    write_receptance_tables,
};
use railvti_log::receptance::{
    MeasuredComparison, ReceptanceRow, ReceptanceValue, ResonanceSummary,
};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "railvti-receptance-outputs-{name}-{}",
        std::process::id()
    ));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// The receptance of a mass on a damped spring (resonance near 71 Hz),
/// `e^{i w t}`: H = 1 / (k - m w^2 + i c w).
fn value(f: f64, scale: f64) -> ReceptanceValue {
    let (k, m, zeta): (f64, f64, f64) = (1e8, 500.0, 0.1);
    let c = 2.0 * zeta * (k * m).sqrt();
    let w = 2.0 * PI * f;
    let (a, b) = (k - m * w * w, c * w);
    let d = a * a + b * b;
    let (re, im) = (scale * a / d, -scale * b / d);
    ReceptanceValue {
        magnitude_m_per_n: re.hypot(im),
        phase_deg: im.atan2(re).to_degrees(),
        real_m_per_n: re,
        imag_m_per_n: im,
    }
}

fn rows(n: usize, transfer: bool) -> Vec<ReceptanceRow> {
    (0..n)
        .map(|i| {
            let f = 10.0 * 200f64.powf(i as f64 / (n - 1) as f64);
            ReceptanceRow {
                frequency_hz: f,
                point: value(f, 1.0),
                transfer: transfer.then(|| value(f, 0.4)),
            }
        })
        .collect()
}

fn summary() -> ResonanceSummary {
    ResonanceSummary {
        beam: "timoshenko".into(),
        support: "discrete".into(),
        at_m: 19.5,
        response_at_m: Some(19.8),
        static_flexibility_m_per_n: 1e-8,
        track_resonance_hz: Some(70.7),
        track_resonance_m_per_n: Some(5e-8),
        track_resonance_at_m: 19.5,
        pinned_pinned_span_estimate_hz: Some(1035.0),
        pinned_pinned_hz: Some(1040.0),
        pinned_pinned_m_per_n: Some(2e-9),
        pinned_pinned_mid_span_m: Some(19.8),
        pinned_pinned_over_sleeper_hz: None,
        pinned_pinned_over_sleeper_m_per_n: None,
        pinned_pinned_over_sleeper_m: Some(19.5),
        peaks_hz: vec![70.7, 1040.0],
        measured: Some(MeasuredComparison {
            file: "measured.csv".into(),
            points: 12,
            rms_log10_difference: 0.05,
            rms_difference_db: 1.0,
        }),
        notes: vec!["a note".into()],
    }
}

fn f64s(df: &DataFrame, name: &str) -> Vec<Option<f64>> {
    df.column(name)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .f64()
        .unwrap()
        .iter()
        .collect()
}

/// The values of the table's column `name`, from the rows.
fn expected(rows: &[ReceptanceRow], name: &str) -> Vec<Option<f64>> {
    rows.iter()
        .map(|r| {
            if name == "frequency_hz" {
                return Some(r.frequency_hz);
            }
            let (value, field) = match name.split_once('_') {
                Some(("point", f)) => (Some(&r.point), f),
                Some(("transfer", f)) => (r.transfer.as_ref(), f),
                _ => panic!("unexpected column {name}"),
            };
            let v = value?;
            Some(match field {
                "magnitude_m_per_n" => v.magnitude_m_per_n,
                "phase_deg" => v.phase_deg,
                "real_m_per_n" => v.real_m_per_n,
                "imag_m_per_n" => v.imag_m_per_n,
                other => panic!("unexpected field {other}"),
            })
        })
        .collect()
}

fn read_csv(path: &Path) -> DataFrame {
    CsvReadOptions::default()
        .with_has_header(true)
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .unwrap()
        .finish()
        .unwrap()
}

fn read_parquet(path: &Path) -> DataFrame {
    ParquetReader::new(fs::File::open(path).unwrap())
        .finish()
        .unwrap()
}

#[test]
fn the_tables_hold_every_column_and_value_and_the_json_the_summary() {
    let dir = temp_dir("tables");
    let rows = rows(50, true);
    let s = summary();
    let written = write_receptance_tables(&dir, &rows, &s, false).unwrap();
    assert_eq!(written, [dir.join(CSV), dir.join(PARQUET), dir.join(JSON)]);
    let names = column_names(true);
    assert_eq!(names.len(), 9);
    assert_eq!(
        names[..5],
        [
            "frequency_hz",
            "point_magnitude_m_per_n",
            "point_phase_deg",
            "point_real_m_per_n",
            "point_imag_m_per_n"
        ]
    );
    assert_eq!(names[5], "transfer_magnitude_m_per_n");
    for df in [read_parquet(&dir.join(PARQUET)), read_csv(&dir.join(CSV))] {
        let got: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|n| n.to_string())
            .collect();
        assert_eq!(got, names);
        assert_eq!(df.height(), rows.len());
        for name in &names {
            // exact: both keep every digit of a double
            assert_eq!(f64s(&df, name), expected(&rows, name), "{name}");
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join(JSON)).unwrap()).unwrap();
    assert_eq!(json["resonances"], serde_json::to_value(&s).unwrap());
    assert_eq!(json["resonances"]["measured"]["file"], "measured.csv");
    assert_eq!(
        json["resonances"]["pinned_pinned_over_sleeper_hz"],
        serde_json::Value::Null
    );
    let back = json["rows"].as_array().unwrap();
    assert_eq!(back.len(), rows.len());
    for (b, r) in back.iter().zip(&rows) {
        assert_eq!(b, &serde_json::to_value(r).unwrap());
    }
    assert!(
        fs::read_dir(&dir).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains("partial")),
        "no partial left"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn without_a_transfer_receptance_the_table_has_only_the_point_columns() {
    let dir = temp_dir("point");
    let rows = rows(20, false);
    write_receptance_tables(&dir, &rows, &summary(), false).unwrap();
    let df = read_parquet(&dir.join(PARQUET));
    let got: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    assert_eq!(got, column_names(false));
    assert_eq!(
        f64s(&df, "point_phase_deg"),
        expected(&rows, "point_phase_deg")
    );
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join(JSON)).unwrap()).unwrap();
    assert_eq!(json["rows"][0]["transfer"], serde_json::Value::Null);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn existing_tables_are_kept_without_force_and_nothing_is_written() {
    let dir = temp_dir("keep-tables");
    let s = summary();
    fs::write(dir.join(JSON), "earlier").unwrap();
    let e = write_receptance_tables(&dir, &rows(10, true), &s, false).unwrap_err();
    assert!(e.is_bad_input(), "{e}");
    let text = e.to_string();
    assert!(
        text.contains(&dir.join(JSON).display().to_string()) && text.contains("--force"),
        "{text}"
    );
    assert_eq!(fs::read_to_string(dir.join(JSON)).unwrap(), "earlier");
    let left: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, [JSON], "nothing else written, no partial left");
    // with force every table is replaced
    write_receptance_tables(&dir, &rows(10, true), &s, true).unwrap();
    let first = fs::read(dir.join(PARQUET)).unwrap();
    let e = write_receptance_tables(&dir, &rows(30, true), &s, false).unwrap_err();
    assert!(matches!(e, AnalyzeError::Path { .. }), "{e}");
    assert_eq!(fs::read(dir.join(PARQUET)).unwrap(), first);
    write_receptance_tables(&dir, &rows(30, true), &s, true).unwrap();
    assert_eq!(read_parquet(&dir.join(PARQUET)).height(), 30);
    assert_eq!(read_csv(&dir.join(CSV)).height(), 30);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_folder_or_no_rows_fails_naming_it() {
    let dir = temp_dir("missing");
    let missing = dir.join("no-such-folder");
    let e = write_receptance_tables(&missing, &rows(10, true), &summary(), false).unwrap_err();
    assert!(
        e.to_string().contains(&missing.display().to_string()),
        "{e}"
    );
    let e = plot_receptance(&missing, "t", &curves(&rows(10, true)), &[], false).unwrap_err();
    assert!(
        e.to_string().contains(&missing.display().to_string()),
        "{e}"
    );
    assert!(!missing.exists());
    let e = write_receptance_tables(&dir, &[], &summary(), false).unwrap_err();
    assert!(e.to_string().contains("at least one frequency"), "{e}");
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
    fs::remove_dir_all(&dir).unwrap();
}

/// The point, the transfer, and a measured curve without phase.
fn curves(rows: &[ReceptanceRow]) -> Vec<ReceptanceCurve> {
    let f: Vec<f64> = rows.iter().map(|r| r.frequency_hz).collect();
    let measured_f: Vec<f64> = (0..12).map(|i| 15.0 * 1.4f64.powi(i)).collect();
    vec![
        ReceptanceCurve {
            label: "point at 19.5 m".into(),
            frequency_hz: f.clone(),
            magnitude_m_per_n: rows.iter().map(|r| r.point.magnitude_m_per_n).collect(),
            phase_deg: Some(rows.iter().map(|r| r.point.phase_deg).collect()),
        },
        ReceptanceCurve {
            label: "transfer 19.5 m -> 19.8 m".into(),
            frequency_hz: f,
            magnitude_m_per_n: rows
                .iter()
                .map(|r| r.transfer.unwrap().magnitude_m_per_n)
                .collect(),
            phase_deg: Some(rows.iter().map(|r| r.transfer.unwrap().phase_deg).collect()),
        },
        ReceptanceCurve {
            label: "measured (measured.csv)".into(),
            magnitude_m_per_n: measured_f
                .iter()
                .map(|&f| value(f, 1.1).magnitude_m_per_n)
                .collect(),
            frequency_hz: measured_f,
            phase_deg: None,
        },
    ]
}

/// Checks that `bytes` are a PNG (signature, every chunk's CRC, IHDR first
/// and IEND last) and returns its width and height.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut at = 8;
    let mut kinds = Vec::new();
    let mut size = (0, 0);
    let mut image_data = 0;
    while at < bytes.len() {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let kind = &bytes[at + 4..at + 8];
        let data = &bytes[at + 8..at + 8 + len];
        let crc = u32::from_be_bytes(bytes[at + 8 + len..at + 12 + len].try_into().unwrap());
        assert_eq!(
            crc32fast::hash(&bytes[at + 4..at + 8 + len]),
            crc,
            "CRC of a {kind:?} chunk"
        );
        if kind == b"IHDR" {
            size = (
                u32::from_be_bytes(data[..4].try_into().unwrap()),
                u32::from_be_bytes(data[4..8].try_into().unwrap()),
            );
        }
        if kind == b"IDAT" {
            image_data += len;
        }
        kinds.push(String::from_utf8_lossy(kind).into_owned());
        at += 12 + len;
    }
    assert_eq!(at, bytes.len());
    assert_eq!(kinds.first().map(String::as_str), Some("IHDR"));
    assert_eq!(kinds.last().map(String::as_str), Some("IEND"));
    // a blank white image compresses to a few kB: this one has curves and text
    assert!(image_data > 20_000, "{image_data} bytes of image data");
    size
}

#[test]
fn the_plot_is_a_png_and_an_svg_of_the_size_with_curves_legend_and_markers() {
    let dir = temp_dir("plot");
    let rows = rows(300, true);
    let markers = vec![
        ("track 71 Hz".to_string(), 70.7),
        ("pinned-pinned 1040 Hz".to_string(), 1040.0),
        ("outside 1e6 Hz".to_string(), 1e6),
    ];
    let written =
        plot_receptance(&dir, "Track receptance", &curves(&rows), &markers, false).unwrap();
    assert_eq!(written, [dir.join(PNG), dir.join(SVG)]);
    assert_eq!(png_size(&fs::read(dir.join(PNG)).unwrap()), PLOT_SIZE);
    let svg = fs::read_to_string(dir.join(SVG)).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(
        svg.contains(&format!(
            "width=\"{}\" height=\"{}\"",
            PLOT_SIZE.0, PLOT_SIZE.1
        )),
        "{}",
        &svg[..200]
    );
    for text in [
        "Track receptance",
        "point at 19.5 m",
        "transfer 19.5 m -&gt; 19.8 m",
        "measured (measured.csv)",
        "track 71 Hz",
        "pinned-pinned 1040 Hz",
        "frequency (Hz)",
        "receptance magnitude (m/N)",
        "phase (degrees)",
    ] {
        assert!(svg.contains(text), "the SVG lacks `{text}`");
    }
    assert!(
        !svg.contains("outside 1e6 Hz"),
        "a marker outside the range is left out"
    );
    // two panels of three, two and (the measured curve has no phase) no line
    assert!(svg.matches("<polyline").count() >= 5);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_existing_plot_is_kept_without_force_and_bad_curves_are_refused() {
    let dir = temp_dir("keep-plot");
    let rows = rows(40, true);
    fs::write(dir.join(SVG), "earlier").unwrap();
    let e = plot_receptance(&dir, "t", &curves(&rows), &[], false).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("--force"), "{e}");
    assert_eq!(fs::read_to_string(dir.join(SVG)).unwrap(), "earlier");
    assert!(!dir.join(PNG).exists(), "nothing written");
    plot_receptance(&dir, "t", &curves(&rows), &[], true).unwrap();
    assert!(
        fs::read_to_string(dir.join(SVG))
            .unwrap()
            .starts_with("<svg")
    );

    let mut bad = curves(&rows);
    bad[1].magnitude_m_per_n.pop();
    let e = plot_receptance(&dir, "t", &bad, &[], true).unwrap_err();
    assert!(e.to_string().contains("transfer 19.5 m -> 19.8 m"), "{e}");
    let nothing = vec![ReceptanceCurve {
        label: "zeros".into(),
        frequency_hz: vec![0.0, 10.0],
        magnitude_m_per_n: vec![1.0, 0.0],
        phase_deg: None,
    }];
    let e = plot_receptance(&dir, "t", &nothing, &[], true).unwrap_err();
    assert!(e.to_string().contains("log axes"), "{e}");
    assert!(
        fs::read_dir(&dir).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains("partial")),
        "no partial left"
    );
    fs::remove_dir_all(&dir).unwrap();
}
