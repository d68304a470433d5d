//! Plots (SVG or PNG by file extension) with plotters, using the embedded DejaVu Sans font so
//! that no system font library is needed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, InputError};
use crate::fsutil;

/// One line (optionally with markers).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// Abscissae, in the chart's x unit (or category indices 0, 1, 2...).
    pub x: Vec<f64>,
    /// Ordinates, one per abscissa, in the chart's y unit.
    pub y: Vec<f64>,
    /// Whether each point also gets a marker.
    pub markers: bool,
}

/// One panel: a title, labelled axes (with units), series.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Caption above the panel.
    pub title: String,
    /// x axis label, with its unit ("speed (km/h)").
    pub x_label: String,
    /// y axis label, with its unit ("γRMS (m/s²)").
    pub y_label: String,
    /// The lines drawn, each in its own colour.
    pub series: Vec<Series>,
    /// Category names for x = 0, 1, 2, ... (empty: a numeric x axis).
    pub x_categories: Vec<String>,
    /// Markers only, no lines (a scatter plot, e.g. a Pareto front).
    pub points_only: bool,
}

impl Chart {
    /// A chart with a numeric x axis.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        series: Vec<Series>,
    ) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            x_categories: vec![],
            points_only: false,
        }
    }
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TTF shipped by the dejavu crate; failure would be a build bug.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Draw `charts` stacked vertically into `path` (`.svg` or `.png`), atomically
/// ([`crate::fsutil`]): on any error an existing plot of that name is untouched.
pub fn draw(path: &Path, charts: &[Chart]) -> Result<(), Error> {
    register_fonts();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    let size = (1000u32, 420u32 * charts.len().max(1) as u32);
    let plot_error = |reason| Error::Plot {
        path: path.to_path_buf(),
        reason,
    };
    match ext.as_str() {
        "svg" => {
            let mut svg = String::new();
            render(
                SVGBackend::with_string(&mut svg, size).into_drawing_area(),
                charts,
            )
            .map_err(plot_error)?;
            fsutil::write_atomic(path, svg.as_bytes())
        }
        // The PNG encoder writes by path: it fills a temporary file that is then renamed.
        "png" => fsutil::write_atomic_with(path, |tmp| {
            render(BitMapBackend::new(tmp, size).into_drawing_area(), charts).map_err(plot_error)
        }),
        _ => Err(InputError::new(
            "--plot",
            path.display(),
            "plot files must end in .svg or .png",
        )
        .into()),
    }
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        let pad = lo.abs().max(1.0) * 0.05;
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

fn render<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    charts: &[Chart],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((charts.len().max(1), 1));
    for (chart, area) in charts.iter().zip(panels.iter()) {
        let cats = &chart.x_categories;
        let (x0, x1) = if cats.is_empty() {
            bounds(chart.series.iter().flat_map(|s| s.x.iter().copied()))
        } else {
            (-0.5, cats.len() as f64 - 0.5)
        };
        let (y0, y1) = bounds(chart.series.iter().flat_map(|s| s.y.iter().copied()));
        let mut ctx = ChartBuilder::on(area)
            .caption(&chart.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let fmt_cat = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < cats.len() {
                cats[i as usize].clone()
            } else {
                String::new()
            }
        };
        let mut mesh = ctx.configure_mesh();
        mesh.x_desc(chart.x_label.as_str())
            .y_desc(chart.y_label.as_str())
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16));
        if !cats.is_empty() {
            mesh.x_labels(cats.len() + 1).x_label_formatter(&fmt_cat);
        }
        mesh.draw().map_err(err)?;
        for (i, s) in chart.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let pts: Vec<(f64, f64)> =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .map(|(&x, &y)| (x, y))
                    .collect();
            if chart.points_only {
                let size = if s.markers { 5 } else { 3 };
                ctx.draw_series(pts.iter().map(|&p| Circle::new(p, size, color.filled())))
                    .map_err(err)?
                    .label(s.label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), size, color.filled()));
                continue;
            }
            ctx.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(err)?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            if s.markers {
                ctx.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(err)?;
            }
        }
        if chart.series.iter().any(|s| !s.label.is_empty()) {
            ctx.configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// One group of bars of a [`BarChart`] (e.g. "S1"): one value per category, optionally with an
/// interval drawn as a whisker.
#[derive(Debug, Clone, PartialEq)]
pub struct BarGroup {
    /// Legend entry of the group ("S1", "ST"...).
    pub label: String,
    /// Bar heights, one per category of the chart, in its y unit.
    pub values: Vec<f64>,
    /// Optional `[lo, hi]` interval per category (a confidence interval), drawn as a whisker.
    pub intervals: Option<Vec<[f64; 2]>>,
}

/// A grouped bar chart: categories along x, one bar per group in each.
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    /// Caption above the chart.
    pub title: String,
    /// y axis label, with its unit.
    pub y_label: String,
    /// Names along the x axis (the design variables of a sensitivity plot, for example).
    pub categories: Vec<String>,
    /// The groups; each category has one bar per group.
    pub groups: Vec<BarGroup>,
}

/// Draw a grouped bar chart into `path` (`.svg` or `.png`), atomically as [`draw`].
pub fn draw_bars(path: &Path, chart: &BarChart) -> Result<(), Error> {
    register_fonts();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    let size = (1000u32, 480u32);
    let plot_error = |reason| Error::Plot {
        path: path.to_path_buf(),
        reason,
    };
    match ext.as_str() {
        "svg" => {
            let mut svg = String::new();
            render_bars(
                SVGBackend::with_string(&mut svg, size).into_drawing_area(),
                chart,
            )
            .map_err(plot_error)?;
            fsutil::write_atomic(path, svg.as_bytes())
        }
        "png" => fsutil::write_atomic_with(path, |tmp| {
            render_bars(BitMapBackend::new(tmp, size).into_drawing_area(), chart)
                .map_err(plot_error)
        }),
        _ => Err(InputError::new(
            "plot",
            path.display(),
            "plot files must end in .svg or .png",
        )
        .into()),
    }
}

fn render_bars<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    chart: &BarChart,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let cats = &chart.categories;
    let values = chart.groups.iter().flat_map(|g| {
        g.values
            .iter()
            .copied()
            .chain(g.intervals.iter().flatten().flat_map(|i| i.iter().copied()))
    });
    // Bars start at 0: the axis always shows it.
    let (y0, y1) = bounds(values.chain([0.0]));
    let mut ctx = ChartBuilder::on(&root)
        .caption(&chart.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5..cats.len() as f64 - 0.5, y0..y1)
        .map_err(err)?;
    let fmt_cat = |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < cats.len() {
            cats[i as usize].clone()
        } else {
            String::new()
        }
    };
    ctx.configure_mesh()
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .x_labels(cats.len() + 1)
        .x_label_formatter(&fmt_cat)
        .disable_x_mesh()
        .draw()
        .map_err(err)?;
    let n = chart.groups.len().max(1) as f64;
    let width = 0.8 / n;
    for (k, g) in chart.groups.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let left = |i: usize| i as f64 - 0.4 + k as f64 * width;
        ctx.draw_series(
            g.values
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(i, &v)| {
                    Rectangle::new(
                        [(left(i) + 0.1 * width, 0.0), (left(i) + 0.9 * width, v)],
                        color.filled(),
                    )
                }),
        )
        .map_err(err)?
        .label(g.label.as_str())
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], color.filled()));
        if let Some(iv) = &g.intervals {
            ctx.draw_series(
                iv.iter()
                    .enumerate()
                    .filter(|(_, c)| c[0].is_finite() && c[1].is_finite())
                    .map(|(i, c)| {
                        let x = left(i) + 0.5 * width;
                        PathElement::new(vec![(x, c[0]), (x, c[1])], BLACK.stroke_width(2))
                    }),
            )
            .map_err(err)?;
        }
    }
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}
