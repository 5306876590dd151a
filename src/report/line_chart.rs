//! Line charts of one or more series, with automatic ranges, reference lines and a legend
//! placed where it covers the least data.

use super::axes::{choose_range, data_range, TickFormat};
use super::plot::{draw_hline, draw_series, label_area_width, Chart2d, Figure, PlotError, Series};
use super::style::{self, ensure_fonts, FONT};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Where a chart's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// The inside corner that covers the fewest data points.
    #[default]
    Auto,
    /// Inside, upper left.
    UpperLeft,
    /// Inside, upper right.
    UpperRight,
    /// Inside, lower left.
    LowerLeft,
    /// Inside, lower right.
    LowerRight,
    /// No legend.
    Hidden,
}

/// A 2-D chart of one or more series against a common x axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LineChart {
    /// Title above the plot (may be empty in a [`Stacked`](super::stacked::Stacked) panel).
    pub title: String,
    /// x-axis label with unit, e.g. `"speed v (m/s)"`.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Fixed x range; `None` (or an invalid range) fits the data with a small padding.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; as `x_range`.
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines (dashed grey), e.g. `vec![0.0]`.
    pub hlines: Vec<f64>,
    /// Legend placement.
    pub legend: LegendPosition,
}

/// Layout choices for one chart that a [`Stacked`](super::stacked::Stacked) figure shares between its panels.
pub(super) struct Panel {
    pub(super) x_range: (f64, f64),
    pub(super) show_x: bool,
    pub(super) y_area: u32,
    pub(super) title_size: u32,
}

impl LineChart {
    /// An empty chart with title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        LineChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Default::default()
        }
    }

    /// The chart with `series` added.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    pub(super) fn x_data(&self) -> Option<(f64, f64)> {
        data_range(
            self.series
                .iter()
                .flat_map(|s| s.points.iter().filter(|p| p.1.is_finite()).map(|p| p.0)),
        )
    }

    /// y range shown: the user's, or the data within the x range, padded; with an automatic
    /// legend that would cover data in every corner, raised at the top by the legend's height
    /// so that the legend sits above the data ([`legend_box`], `plot_px` the plotting area's
    /// approximate size in pixels).
    fn y_shown(&self, (x0, x1): (f64, f64), plot_px: (f64, f64)) -> (f64, f64) {
        let visible = self.series.iter().flat_map(|s| s.points.iter());
        let ys = visible.filter(|p| p.0 >= x0 && p.0 <= x1).map(|p| p.1);
        let (y0, y1) = choose_range(self.y_range, data_range(ys));
        let named: Vec<&Series> = self.series.iter().filter(|s| !s.name.is_empty()).collect();
        if self.y_range.is_some() || self.legend != LegendPosition::Auto || named.is_empty() {
            return (y0, y1);
        }
        let (bw, bh) = legend_box(&named, plot_px);
        let counts = corner_counts(&self.series, (x0, x1), (y0, y1), (bw, bh));
        if counts.iter().min().copied().unwrap_or(0) == 0 || bh >= 0.5 {
            return (y0, y1);
        }
        // The data keep the lower 1 - bh - 3 % of the height; the top corners are free.
        (y0, y0 + (y1 - y0) / (1.0 - bh - 0.03))
    }

    /// The plotting area's approximate size (px) on `area`: less the margins, the label areas
    /// (the y label area taken as 90 px) and the title.
    fn plot_px<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        show_x: bool,
        title_size: u32,
    ) -> (f64, f64) {
        let (w, h) = area.dim_in_pixel();
        let x_area = if show_x { style::X_LABEL_AREA } else { 8 };
        let title = if self.title.is_empty() {
            0
        } else {
            title_size + 10
        };
        (
            w.saturating_sub(3 * style::MARGIN + 90).max(1) as f64,
            h.saturating_sub(2 * style::MARGIN + x_area + title).max(1) as f64,
        )
    }

    /// Width of the y label area for this chart over `x_range` on `area`.
    pub(super) fn y_area<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x_range: (f64, f64),
        show_x: bool,
    ) -> u32 {
        let px = self.plot_px(area, show_x, style::LABEL_SIZE);
        let (y0, y1) = self.y_shown(x_range, px);
        label_area_width(area, y0, y1)
    }

    /// Draws the chart on `area` (filled white first).
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        ensure_fonts();
        area.fill(&WHITE)?;
        let x_range = choose_range(self.x_range, self.x_data());
        let title_size = super::plot::fitted_title_size(area, &self.title, style::TITLE_SIZE);
        let px = self.plot_px(area, true, title_size);
        let (y0, y1) = self.y_shown(x_range, px);
        let panel = Panel {
            x_range,
            show_x: true,
            y_area: label_area_width(area, y0, y1),
            title_size,
        };
        self.draw_panel(area, &panel)
    }

    /// Writes `stem.svg` and `stem.png`; returns their paths.
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
        super::plot::write_figure(self, stem)
    }

    pub(super) fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        p: &Panel,
    ) -> Result<(), PlotError> {
        let (x0, x1) = p.x_range;
        let (y0, y1) = self.y_shown(p.x_range, self.plot_px(area, p.show_x, p.title_size));
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(style::MARGIN)
            .margin_right(2 * style::MARGIN);
        if !self.title.is_empty() {
            builder.caption(&self.title, (FONT, p.title_size).into_font());
        }
        let mut chart = builder
            .x_label_area_size(if p.show_x { style::X_LABEL_AREA } else { 8 })
            .y_label_area_size(p.y_area)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        let (fx, fy) = (TickFormat::new(x0, x1), TickFormat::new(y0, y1));
        let (fmt_x, fmt_y) = (move |v: &f64| fx.format(*v), move |v: &f64| fy.format(*v));
        let blank = |_: &f64| String::new();
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(10)
            .y_labels(8)
            .y_desc(self.y_label.as_str())
            .y_label_formatter(&fmt_y)
            .label_style((FONT, style::TICK_SIZE))
            .axis_desc_style((FONT, style::LABEL_SIZE))
            .bold_line_style(style::GRID)
            .light_line_style(TRANSPARENT);
        if p.show_x {
            mesh.x_desc(self.x_label.as_str()).x_label_formatter(&fmt_x);
        } else {
            mesh.x_label_formatter(&blank);
        }
        mesh.draw()?;
        for &y in &self.hlines {
            draw_hline(&mut chart, y)?;
        }
        for (i, s) in self.series.iter().enumerate() {
            draw_series(&mut chart, s, i)?;
        }
        self.draw_legend(&mut chart)
    }

    fn draw_legend<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart2d<'a, DB>,
    ) -> Result<(), PlotError> {
        let named: Vec<&Series> = self.series.iter().filter(|s| !s.name.is_empty()).collect();
        if named.is_empty() || self.legend == LegendPosition::Hidden {
            return Ok(());
        }
        let position = match self.legend {
            LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendPosition::LowerLeft => SeriesLabelPosition::LowerLeft,
            LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
            LegendPosition::UpperRight => SeriesLabelPosition::UpperRight,
            LegendPosition::Auto | LegendPosition::Hidden => {
                auto_corner(chart, &self.series, &named)
            }
        };
        chart
            .configure_series_labels()
            .position(position)
            .margin(10)
            .legend_area_size(30)
            .label_font((FONT, style::LEGEND_SIZE))
            .background_style(WHITE.mix(0.85))
            .border_style(style::GREY)
            .draw()?;
        Ok(())
    }
}

/// The inside corner whose legend-sized box covers the fewest samples of the chart's lines.
fn auto_corner<DB: DrawingBackend>(
    chart: &Chart2d<'_, DB>,
    all: &[Series],
    named: &[&Series],
) -> SeriesLabelPosition {
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let size = legend_box(named, (w as f64, h as f64));
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let counts = corner_counts(all, (xr.start, xr.end), (yr.start, yr.end), size);
    let best = (0..4).min_by_key(|&c| counts[c]).unwrap_or(0);
    CORNERS[best].0.clone()
}

/// The inside corners in order of preference: (position, right, top).
const CORNERS: [(SeriesLabelPosition, bool, bool); 4] = [
    (SeriesLabelPosition::UpperRight, true, true),
    (SeriesLabelPosition::UpperLeft, false, true),
    (SeriesLabelPosition::LowerRight, true, false),
    (SeriesLabelPosition::LowerLeft, false, false),
];

/// The legend box of the `named` series as fractions of a plotting area of `plot_px` pixels:
/// symbol + text (about 0.6 em per character), one row per entry, plus margins.
fn legend_box(named: &[&Series], (w, h): (f64, f64)) -> (f64, f64) {
    let longest = named
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0) as f64;
    let size = style::LEGEND_SIZE as f64;
    (
        (60.0 + 0.6 * size * longest) / w.max(1.0),
        (20.0 + 1.4 * size * named.len() as f64) / h.max(1.0),
    )
}

/// Line samples of `all` inside a legend box of `(box_w, box_h)` (fractions) in each of the
/// [`CORNERS`] of the ranges `xr` × `yr`.
fn corner_counts(
    all: &[Series],
    xr: (f64, f64),
    yr: (f64, f64),
    (box_w, box_h): (f64, f64),
) -> [usize; 4] {
    let mut counts = [0usize; 4];
    for (x, y) in all.iter().flat_map(|s| densify(&s.points)) {
        let (u, v) = ((x - xr.0) / (xr.1 - xr.0), (y - yr.0) / (yr.1 - yr.0));
        if !((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)) {
            continue;
        }
        for (count, &(_, right, top)) in counts.iter_mut().zip(&CORNERS) {
            let in_x = if right { u >= 1.0 - box_w } else { u <= box_w };
            let in_y = if top { v >= 1.0 - box_h } else { v <= box_h };
            *count += usize::from(in_x && in_y);
        }
    }
    counts
}

/// The points of a polyline plus seven evenly spaced samples inside each segment.
fn densify(points: &[(f64, f64)]) -> impl Iterator<Item = (f64, f64)> + '_ {
    let inner = points.windows(2).flat_map(|w| {
        (1..8).map(move |k| {
            let t = k as f64 / 8.0;
            (
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            )
        })
    });
    points.iter().copied().chain(inner)
}

impl Figure for LineChart {
    fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.draw(area)
    }
}
