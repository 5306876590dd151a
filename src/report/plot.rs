//! Figure plumbing shared by every figure type: errors, the [`Figure`] trait that writes a
//! figure as SVG and PNG from one drawing function, and the [`Series`] of a chart.
//!
//! A figure is a plain description (data, labels, ranges) computed elsewhere by a pure
//! function; its `draw` is generic over plotters' `DrawingBackend`, so the same code renders
//! `stem.svg` (vector, for documents) and `stem.png` (raster, for quick viewing). Both files are
//! written atomically (see [`crate::report::output`]).

use super::output::{commit_temp, temp_path_for, write_atomic, OutputError};
use super::style::{self, ensure_fonts};
use plotters::chart::SeriesAnno;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

pub use super::heatmap::Heatmap;
pub use super::line_chart::{LegendPosition, LineChart};
pub use super::stacked::Stacked;

/// A failure to draw or write a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Writing a file failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The plotting back end reported an error while drawing.
    #[error("drawing failed: {message}")]
    Draw {
        /// The back end's message.
        message: String,
    },
    /// Drawing into a particular file failed.
    #[error("drawing {path} failed: {message}")]
    Render {
        /// The file being drawn.
        path: PathBuf,
        /// The back end's message.
        message: String,
    },
    /// Heat-map data whose shape does not match its axes.
    #[error("heat map {title:?}: z needs {rows} rows of {cols} values, row {row} has {got}")]
    Shape {
        /// Figure title.
        title: String,
        /// Expected number of rows (length of y).
        rows: usize,
        /// Expected number of columns (length of x).
        cols: usize,
        /// First offending row (`rows` itself if the row count is wrong).
        row: usize,
        /// Its length (or the actual row count).
        got: usize,
    },
    /// A heat-map axis whose cell centres are not finite and strictly increasing.
    #[error("heat map {title:?}: {axis} values must be finite and strictly increasing")]
    NotAscending {
        /// Figure title.
        title: String,
        /// `"x"` or `"y"`.
        axis: &'static str,
    },
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Draw {
            message: e.to_string(),
        }
    }
}

/// A figure that can draw itself on any plotters back end.
pub trait Figure {
    /// Draws the whole figure, background included, on `area`.
    fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError>;
    /// Canvas size in pixels; [`style::DEFAULT_SIZE`] unless the figure needs more room.
    fn size(&self) -> (u32, u32) {
        style::DEFAULT_SIZE
    }
}

/// Any of the figure types, for code that collects figures as data and draws them later (the
/// report computes every section before it writes a file).
#[derive(Debug, Clone, PartialEq)]
pub enum Chart {
    /// A line chart.
    Line(LineChart),
    /// Panels on one x axis.
    Stacked(Stacked),
    /// A heat map.
    Heatmap(Heatmap),
}

impl Chart {
    /// Writes `stem.svg` and `stem.png` as the figure itself would; returns their paths.
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
        write_figure(self, stem)
    }
}

impl Figure for Chart {
    fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        match self {
            Chart::Line(c) => c.draw_on(area),
            Chart::Stacked(c) => c.draw_on(area),
            Chart::Heatmap(c) => c.draw_on(area),
        }
    }

    fn size(&self) -> (u32, u32) {
        match self {
            Chart::Line(c) => c.size(),
            Chart::Stacked(c) => c.size(),
            Chart::Heatmap(c) => c.size(),
        }
    }
}

impl From<LineChart> for Chart {
    fn from(c: LineChart) -> Chart {
        Chart::Line(c)
    }
}

impl From<Stacked> for Chart {
    fn from(c: Stacked) -> Chart {
        Chart::Stacked(c)
    }
}

impl From<Heatmap> for Chart {
    fn from(c: Heatmap) -> Chart {
        Chart::Heatmap(c)
    }
}

/// `stem` with `.ext` appended to its file name (`out/gap` -> `out/gap.svg`; a dot already in
/// the stem, as in `v1.5`, is kept).
pub fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut name = stem.file_name().unwrap_or_default().to_os_string();
    name.push(".");
    name.push(ext);
    stem.with_file_name(name)
}

/// Writes `stem.svg` and `stem.png` for `fig`, each atomically; returns the two paths.
pub fn write_figure<F: Figure + ?Sized>(fig: &F, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    ensure_fonts();
    let size = fig.size();
    let at = |path: &Path| {
        let path = path.to_path_buf();
        move |e: PlotError| match e {
            PlotError::Draw { message } => PlotError::Render { path, message },
            other => other,
        }
    };
    let svg_path = with_suffix(stem, "svg");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        fig.draw_on(&root).map_err(at(&svg_path))?;
        root.present()
            .map_err(PlotError::from)
            .map_err(at(&svg_path))?;
    }
    write_atomic(&svg_path, svg.as_bytes())?;

    let png_path = with_suffix(stem, "png");
    // The bitmap back end picks the encoder from the extension: the temporary name ends in .png.
    let tmp = temp_path_for(&png_path, ".png");
    let drawn = (|| {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        fig.draw_on(&root)?;
        root.present()?;
        Ok::<(), PlotError>(())
    })();
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp);
        return Err(at(&png_path)(e));
    }
    commit_temp(&tmp, &png_path)?;
    Ok(vec![svg_path, png_path])
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesKind {
    /// A polyline through the points.
    #[default]
    Line,
    /// A filled circle at each point.
    Markers,
    /// Both.
    LineMarkers,
}

/// One named set of points on a chart. Non-finite points break the line and get no marker.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; an empty name gives no legend entry.
    pub name: String,
    /// (x, y) points in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Line, markers or both.
    pub kind: SeriesKind,
    /// Palette index ([`style::palette`]); `None` takes the series' position in its chart.
    pub color: Option<usize>,
}

impl Series {
    /// A series drawn as `kind` in the automatic colour.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, kind: SeriesKind) -> Self {
        Series {
            name: name.into(),
            points,
            kind,
            color: None,
        }
    }

    /// A line series.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, SeriesKind::Line)
    }

    /// A marker-only series.
    pub fn markers(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, SeriesKind::Markers)
    }

    /// The same series in palette colour `index`.
    pub fn with_color(mut self, index: usize) -> Self {
        self.color = Some(index);
        self
    }

    fn has_line(&self) -> bool {
        self.kind != SeriesKind::Markers
    }

    fn has_markers(&self) -> bool {
        self.kind != SeriesKind::Line
    }
}

/// The chart type every figure draws on: f64 by f64 Cartesian axes.
pub(crate) type Chart2d<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws `series` (the `index`-th of its chart) clipped to the chart's ranges, with its legend
/// entry.
pub(crate) fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart2d<'a, DB>,
    series: &Series,
    index: usize,
) -> Result<(), PlotError> {
    let color = style::palette(series.color.unwrap_or(index));
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let bounds = ((xr.start, xr.end), (yr.start, yr.end));
    let line_style = color.stroke_width(style::LINE_WIDTH);
    if series.has_markers() {
        let inside = series
            .points
            .iter()
            .copied()
            .filter(|&p| super::clip::inside(p, bounds));
        let marks = inside.map(|p| Circle::new(p, style::MARKER_RADIUS, color.filled()));
        let anno = chart.draw_series(marks)?;
        if !series.has_line() {
            annotate(anno, series, color);
        }
    }
    if series.has_line() {
        let runs = super::clip::clip_polyline(&series.points, bounds);
        let anno = chart.draw_series(runs.into_iter().map(|r| PathElement::new(r, line_style)))?;
        annotate(anno, series, color);
    }
    Ok(())
}

/// Gives the series its legend entry (a short line, a marker, or both), unless it is unnamed.
fn annotate<'a, DB: DrawingBackend + 'a>(
    anno: &mut SeriesAnno<'a, DB>,
    series: &Series,
    color: RGBColor,
) {
    if series.name.is_empty() {
        return;
    }
    let (line, mark) = (series.has_line(), series.has_markers());
    anno.label(series.name.as_str()).legend(move |(x, y)| {
        let stroke = if line {
            color.stroke_width(style::LINE_WIDTH)
        } else {
            TRANSPARENT.into()
        };
        let fill = if mark {
            color.filled()
        } else {
            TRANSPARENT.filled()
        };
        EmptyElement::at((x, y))
            + PathElement::new(vec![(0, 0), (24, 0)], stroke)
            + Circle::new((12, 0), style::MARKER_RADIUS, fill)
    });
}

/// Draws a dashed grey horizontal reference line at `y` if it lies within the chart.
pub(crate) fn draw_hline<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    y: f64,
) -> Result<(), PlotError> {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    if y.is_finite() && y >= yr.start && y <= yr.end {
        let style = style::GREY.stroke_width(1);
        chart.draw_series(DashedLineSeries::new(
            [(xr.start, y), (xr.end, y)],
            8,
            6,
            style,
        ))?;
    }
    Ok(())
}

/// Width of a label area holding tick labels for an axis over `lo..hi` and a rotated axis
/// label beside them (px).
pub(crate) fn label_area_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lo: f64,
    hi: f64,
) -> u32 {
    let font = TextStyle::from((style::FONT, style::TICK_SIZE).into_font());
    let labels = super::axes::TickFormat::new(lo, hi).sample_labels(lo, hi);
    let widest = labels
        .iter()
        .filter_map(|l| area.estimate_text_size(l, &font).ok())
        .map(|s| s.0)
        .max();
    widest.unwrap_or(0) + style::LABEL_SIZE + 24
}

/// The font size (px) at most `base` at which `title` fits the width of `area` less a margin on
/// each side, so that a long title is never cut at the canvas edge (at least 12 px).
pub(crate) fn fitted_title_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    base: u32,
) -> u32 {
    let room = area.dim_in_pixel().0.saturating_sub(2 * style::MARGIN);
    let mut size = base;
    while size > 12 {
        let font = TextStyle::from((style::FONT, size).into_font());
        match area.estimate_text_size(title, &font) {
            Ok((w, _)) if w > room => size -= 1,
            _ => break,
        }
    }
    size
}
