//! The plots of `analyze degradation`, PNG or SVG by the file's extension:
//! the settlement along the line at the chosen tonnages (`--plot`), and the
//! growth (`--plot-growth`): the settlement against MGT of the sleepers that
//! settle most and of the mean above, each traffic vehicle's peak contact
//! force against MGT below.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::growth::mean_settlement;
use super::profile::Profile;
use super::records::DegradationLoop;
use crate::distribution_plot::Figure;
use crate::error::AnalyzeError;
use crate::glyphs::WithFont;
use crate::plot::{COLOURS, padded};
use crate::report::significant;

/// The sleepers whose growth is drawn: those that settle most.
pub const GROWTH_SLEEPERS: usize = 5;

/// Writes `fig` to `path`: SVG if its extension says so, else PNG.
fn save(fig: &impl Figure, path: &Path) -> Result<(), AnalyzeError> {
    let err = |message: String| AnalyzeError::Write {
        path: path.to_path_buf(),
        message,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
    }
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        let root = WithFont::new(SVGBackend::new(path, fig.size()), false).into_drawing_area();
        fig.draw(&root).map_err(err)?;
        root.present().map_err(|e| err(e.to_string()))
    } else {
        let root = WithFont::new(BitMapBackend::new(path, fig.size()), true).into_drawing_area();
        fig.draw(&root).map_err(err)?;
        root.present().map_err(|e| err(e.to_string()))
    }
}

/// A series: its label, colour, width and points.
struct Series {
    label: String,
    colour: RGBColor,
    width: u32,
    points: Vec<(f64, f64)>,
}

/// The range of the series' x and y values.
fn extent(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let inf = (f64::INFINITY, f64::NEG_INFINITY);
    series
        .iter()
        .flat_map(|s| &s.points)
        .fold((inf, inf), |((x0, x1), (y0, y1)), &(x, y)| {
            ((x0.min(x), x1.max(x)), (y0.min(y), y1.max(y)))
        })
}

/// How a chart is drawn.
struct Style<'a> {
    /// The x axis' title.
    x_desc: &'a str,
    /// The y axis' title.
    y_desc: &'a str,
    /// The y axis from 0.
    from_zero: bool,
    /// Room above the values for the legend (a share of their span).
    headroom: f64,
    /// The records as dots.
    markers: bool,
    /// Where the legend goes.
    legend: SeriesLabelPosition,
}

/// One chart of `series` on `area`.
fn chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series],
    style: Style<'_>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let ((x0, x1), (y0, y1)) = extent(series);
    let x = if x1 > x0 {
        x0..x1
    } else {
        padded(x0, x1, false)
    };
    let mut c = ChartBuilder::on(area)
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x, {
            let y0 = if style.from_zero { y0.min(0.0) } else { y0 };
            padded(y0, y1 + style.headroom * (y1 - y0), false)
        })
        .map_err(e)?;
    let label = |v: &f64| significant(*v, 4);
    c.configure_mesh()
        .x_desc(style.x_desc)
        .y_desc(style.y_desc)
        .x_labels(10)
        .y_labels(8)
        .x_label_formatter(&label)
        .y_label_formatter(&label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(e)?;
    for s in series {
        let (colour, width) = (s.colour, s.width);
        c.draw_series(LineSeries::new(
            s.points.iter().copied(),
            colour.stroke_width(width),
        ))
        .map_err(e)?
        .label(s.label.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        if style.markers {
            c.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(e)?;
        }
    }
    c.configure_series_labels()
        .position(style.legend)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    Ok(())
}

/// The settlement along the line, one series per tonnage.
struct Profiles {
    title: String,
    series: Vec<Series>,
}

impl Figure for Profiles {
    fn size(&self) -> (u32, u32) {
        (1200, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(&self.title, ("sans-serif", 20))
            .map_err(|e| e.to_string())?;
        chart(
            &root,
            &self.series,
            Style {
                x_desc: "sleeper chainage (m)",
                y_desc: "settlement (mm)",
                from_zero: true,
                headroom: 0.08 * self.series.len() as f64,
                markers: false,
                legend: SeriesLabelPosition::UpperRight,
            },
        )
    }
}

/// Plots the settlement along the line at each of `profiles` into `path`.
pub fn plot_profiles(
    l: &DegradationLoop,
    profiles: &[Profile],
    path: &Path,
) -> Result<(), AnalyzeError> {
    let x = &l.records[0].sleeper_x_m;
    let series = profiles
        .iter()
        .enumerate()
        .map(|(i, p)| Series {
            label: format!("{} MGT", significant(p.mgt, 4)),
            colour: COLOURS[i % COLOURS.len()],
            width: 2,
            points: x
                .iter()
                .copied()
                .zip(p.settlement_mm.iter().copied())
                .collect(),
        })
        .collect();
    let fig = Profiles {
        title: format!("settlement along the line: {}", l.dir.display()),
        series,
    };
    save(&fig, path)
}

/// The growth against MGT: settlement above, peak contact force below.
struct Growth {
    title: String,
    settlement: Vec<Series>,
    force: Vec<Series>,
}

impl Figure for Growth {
    fn size(&self) -> (u32, u32) {
        (1200, 800)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(&self.title, ("sans-serif", 20))
            .map_err(|e| e.to_string())?;
        let areas = root.split_evenly((2, 1));
        let mgt = "million gross tonnes (MGT)";
        // growth is concave: the lower right is free for the legend
        let style = |y_desc, from_zero| Style {
            x_desc: mgt,
            y_desc,
            from_zero,
            headroom: 0.0,
            markers: true,
            legend: SeriesLabelPosition::LowerRight,
        };
        chart(&areas[0], &self.settlement, style("settlement (mm)", true))?;
        chart(
            &areas[1],
            &self.force,
            style("peak contact force (kN)", false),
        )
    }
}

/// The [`GROWTH_SLEEPERS`] sleepers that settle most by the last record,
/// most first (ties: the lower chainage).
pub fn most_settled(l: &DegradationLoop) -> Vec<usize> {
    let last = &l.last().settlement_mm;
    let mut order: Vec<usize> = (0..last.len()).collect();
    order.sort_by(|&a, &b| last[b].total_cmp(&last[a]).then(a.cmp(&b)));
    order.truncate(GROWTH_SLEEPERS);
    order
}

/// Plots the growth of `l` into `path`.
pub fn plot_growth(l: &DegradationLoop, path: &Path) -> Result<(), AnalyzeError> {
    let mgt: Vec<f64> = l.records.iter().map(|r| r.mgt_before).collect();
    let x = &l.records[0].sleeper_x_m;
    let mut settlement: Vec<Series> = most_settled(l)
        .into_iter()
        .enumerate()
        .map(|(i, k)| Series {
            label: format!("sleeper at {} m", significant(x[k], 6)),
            colour: COLOURS[i % COLOURS.len()],
            width: 2,
            points: mgt
                .iter()
                .zip(&l.records)
                .map(|(&m, r)| (m, r.settlement_mm[k]))
                .collect(),
        })
        .collect();
    settlement.push(Series {
        label: format!("mean of the {} sleepers", x.len()),
        colour: BLACK,
        width: 3,
        points: mgt
            .iter()
            .zip(&l.records)
            .map(|(&m, r)| (m, mean_settlement(r)))
            .collect(),
    });
    let vehicles = l.records[0].max_contact_force_kn.len();
    let force = (0..vehicles)
        .map(|v| Series {
            label: format!("traffic vehicle {}", v + 1),
            colour: COLOURS[v % COLOURS.len()],
            width: 2,
            points: mgt
                .iter()
                .zip(&l.records)
                .map(|(&m, r)| (m, r.max_contact_force_kn[v]))
                .collect(),
        })
        .collect();
    let fig = Growth {
        title: format!("settlement and peak contact force: {}", l.dir.display()),
        settlement,
        force,
    };
    save(&fig, path)
}

#[cfg(test)]
mod tests {
    use super::super::records::tests::record;
    use super::*;

    #[test]
    fn the_plots_are_written_as_png_and_svg() {
        let mut last = record(2, 1.0, &[0.5, 2.5, 1.0, 0.2, 0.9, 3.0, 0.1]);
        last.axle_passes = 0.0;
        let l = DegradationLoop {
            dir: "d".into(),
            records: vec![record(0, 0.0, &[0.0; 7]), record(1, 0.4, &[0.2; 7]), last],
            notes: Vec::new(),
        };
        assert_eq!(most_settled(&l), [5, 1, 2, 4, 0]);
        let dir = std::env::temp_dir().join(format!("railvti-degr-plot-{}", std::process::id()));
        let profiles: Vec<Profile> = [0.0, 0.7, 1.0]
            .iter()
            .map(|&m| super::super::profile::profile_at(&l, m).unwrap())
            .collect();
        for ext in ["png", "svg"] {
            let p = dir.join(format!("profile.{ext}"));
            plot_profiles(&l, &profiles, &p).unwrap();
            let g = dir.join(format!("growth.{ext}"));
            plot_growth(&l, &g).unwrap();
            for f in [p, g] {
                let bytes = std::fs::read(&f).unwrap();
                let magic: &[u8] = if ext == "png" { b"\x89PNG" } else { b"<svg" };
                assert!(bytes.starts_with(magic), "{}", f.display());
            }
        }
        let svg = std::fs::read_to_string(dir.join("growth.svg")).unwrap();
        assert!(
            svg.contains("sleeper at 13 m"),
            "the most settled sleeper's label"
        );
        assert!(svg.contains("traffic vehicle 2"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
