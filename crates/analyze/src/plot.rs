//! Plots of the fits: Y against X, one colour per group, the runs as points
//! and the fitted curve over them; log-log axes for a power law, a log Y
//! axis for an exponential. Written as PNG and SVG with `plotters`, text in
//! an embedded DejaVu Sans (no system font is needed, see [`super::glyphs`]).

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;

use super::error::AnalyzeError;
use super::fit::{FitModel, FitResult};
use super::glyphs::WithFont;
use super::report::significant;

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A file-name-safe form of a column name.
fn stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The points of a group that the axes can show.
fn drawable(model: FitModel, points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|&(x, y)| match model {
            FitModel::Power => x > 0.0 && y > 0.0,
            FitModel::Exp => y > 0.0,
            FitModel::Linear => true,
        })
        .collect()
}

fn padded(lo: f64, hi: f64, log: bool) -> Range<f64> {
    if log {
        let (lo, hi) = if lo == hi {
            (lo / 2.0, hi * 2.0)
        } else {
            (lo / 1.1, hi * 1.1)
        };
        // plotters labels a log axis from its first power of ten on: extend the
        // axis down to the power of ten below when that one is far above.
        let decade = 10f64.powf(lo.log10().ceil());
        // (a hair below it: plotters rounds log10(0.01) = -1.99.. up to -1).
        let lo = if decade / lo > 3.2 {
            decade / 10.0 * 0.999
        } else {
            lo
        };
        lo..hi
    } else {
        let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
        lo - 0.06 * span..hi + 0.06 * span
    }
}

/// Draws the plot of `fit` as `<dir>/<Y>_vs_<X>.png` and `.svg`. Returns the
/// files written (none if no group has a drawable point).
pub fn plot_fit(fit: &FitResult, dir: &Path) -> Result<Vec<PathBuf>, AnalyzeError> {
    std::fs::create_dir_all(dir).map_err(|e| AnalyzeError::Write {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let all: Vec<(f64, f64)> = fit
        .groups
        .iter()
        .flat_map(|g| drawable(fit.model, &g.points))
        .collect();
    if all.is_empty() {
        return Ok(Vec::new());
    }
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in &all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let (log_x, log_y) = match fit.model {
        FitModel::Power => (true, true),
        FitModel::Exp => (false, true),
        FitModel::Linear => (false, false),
    };
    let (xr, yr) = (padded(x0, x1, log_x), padded(y0, y1, log_y));
    let base = format!("{}_vs_{}", stem(&fit.spec.y), stem(&fit.spec.x));
    let png = dir.join(format!("{base}.png"));
    let svg = dir.join(format!("{base}.svg"));
    let size = (960, 640);
    for path in [&png, &svg] {
        let err = |message: String| AnalyzeError::Write {
            path: path.clone(),
            message,
        };
        if path == &png {
            let root = WithFont::new(BitMapBackend::new(path, size), true).into_drawing_area();
            draw_any(&root, fit, xr.clone(), yr.clone(), log_x, log_y).map_err(err)?;
            root.present().map_err(|e| err(e.to_string()))?;
        } else {
            let root = WithFont::new(SVGBackend::new(path, size), false).into_drawing_area();
            draw_any(&root, fit, xr.clone(), yr.clone(), log_x, log_y).map_err(err)?;
            root.present().map_err(|e| err(e.to_string()))?;
        }
    }
    Ok(vec![png, svg])
}

fn draw_any<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fit: &FitResult,
    xr: Range<f64>,
    yr: Range<f64>,
    log_x: bool,
    log_y: bool,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    match (log_x, log_y) {
        (true, true) => draw(root, fit, xr.log_scale(), yr.log_scale(), log_x),
        (false, true) => draw(root, fit, xr, yr.log_scale(), log_x),
        _ => draw(root, fit, xr, yr, log_x),
    }
}

fn draw<DB, X, Y>(
    root: &DrawingArea<DB, Shift>,
    fit: &FitResult,
    xs: X,
    ys: Y,
    log_x: bool,
) -> Result<(), String>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let title = format!(
        "{} against {} ({})",
        fit.spec.y,
        fit.spec.x,
        fit.model.formula()
    );
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(46)
        .y_label_area_size(70)
        .build_cartesian_2d(xs, ys)
        .map_err(e)?;
    let label = |v: &f64| significant(*v, 3);
    chart
        .configure_mesh()
        .x_desc(fit.spec.x.as_str())
        .y_desc(fit.spec.y.as_str())
        .x_labels(12)
        .y_labels(12)
        .x_label_formatter(&label)
        .y_label_formatter(&label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    for (i, g) in fit.groups.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let points = drawable(fit.model, &g.points);
        let label = match &g.outcome {
            Ok(f) => format!(
                "{}: a = {}, b = {}, R² = {:.4}, n = {}",
                g.label,
                significant(f.a, 4),
                significant(f.b, 4),
                f.r2,
                f.n
            ),
            Err(why) => format!("{}: no fit ({why})", g.label),
        };
        chart
            .draw_series(
                points
                    .iter()
                    .map(|&(x, y)| Circle::new((x, y), 4, colour.filled())),
            )
            .map_err(e)?
            .label(label)
            .legend(move |(x, y)| Circle::new((x, y), 4, colour.filled()));
        if let Ok(f) = &g.outcome {
            let steps = 80;
            let curve = (0..=steps).map(|k| {
                let s = k as f64 / steps as f64;
                let x = if log_x {
                    f.x_min * (f.x_max / f.x_min).powf(s)
                } else {
                    f.x_min + (f.x_max - f.x_min) * s
                };
                (x, fit.model.eval(f.a, f.b, x))
            });
            chart
                .draw_series(LineSeries::new(curve, colour.stroke_width(2)))
                .map_err(e)?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(e)?;
    Ok(())
}
