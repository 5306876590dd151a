//! Heat maps of a quantity on a rectangular grid, with an optional contour line, overlaid
//! curves, a colour bar and a legend strip above the plot.
//!
//! Cell (ix, iy) is centred on (x\[ix\], y\[iy\]) and extends halfway to its neighbours (half
//! the neighbour spacing beyond the outermost centres). Missing values (NaN) are drawn grey and
//! hatched, with a "no result" legend entry. Neighbouring cells of one (quantised) colour in a
//! row are merged into one rectangle, which keeps a 100 × 100 SVG well under 2 MB.

use super::axes::{padded, TickFormat};
use super::colorbar::{draw_colorbar, ColorScale};
use super::contour::marching_squares;
use super::plot::{
    draw_series, fitted_title_size, label_area_width, Chart2d, Figure, PlotError, Series,
    SeriesKind,
};
use super::style::{self, ensure_fonts, FONT};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Width of the colour bar itself (px); its column adds the tick-label area and margins.
const COLORBAR_WIDTH: u32 = 28;
/// Height of the legend strip above the plot (px).
const LEGEND_STRIP: u32 = 34;

/// A heat map of z over (x, y).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Heatmap {
    /// Title above the figure.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Colour-bar label with unit.
    pub colorbar_label: String,
    /// Cell centres along x, strictly increasing.
    pub x: Vec<f64>,
    /// Cell centres along y, strictly increasing.
    pub y: Vec<f64>,
    /// Values, `z[iy][ix]`; NaN marks a missing result.
    pub z: Vec<Vec<f64>>,
    /// Draw the z = level contour (black) and centre a diverging colour map on it.
    pub contour_level: Option<f64>,
    /// Legend text of the contour line; empty gives `"z = level"` with the colour-bar label's
    /// first word as z.
    pub contour_label: String,
    /// Curves drawn over the map; overlays without a colour take palette colours from black
    /// (index 6) on, which stand out on both colour maps.
    pub overlays: Vec<Series>,
}

/// Cell edges for centres `c`: midpoints inside, half a spacing beyond the ends.
fn cell_edges(c: &[f64]) -> Vec<f64> {
    match c.len() {
        0 => Vec::new(),
        1 => {
            let (a, b) = padded(Some((c[0], c[0])), 0.0);
            vec![a, b]
        }
        n => {
            let mut e = vec![c[0] - 0.5 * (c[1] - c[0])];
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

impl Heatmap {
    /// Checks that the axes ascend and that `z` has one row of `x.len()` values per y.
    pub fn validate(&self) -> Result<(), PlotError> {
        let title = || self.title.clone();
        for (axis, v) in [("x", &self.x), ("y", &self.y)] {
            if v.iter().any(|a| !a.is_finite()) || v.windows(2).any(|w| w[1] <= w[0]) {
                return Err(PlotError::NotAscending {
                    title: title(),
                    axis,
                });
            }
        }
        let (rows, cols) = (self.y.len(), self.x.len());
        if self.z.len() != rows {
            return Err(PlotError::Shape {
                title: title(),
                rows,
                cols,
                row: rows,
                got: self.z.len(),
            });
        }
        if let Some((row, r)) = self.z.iter().enumerate().find(|(_, r)| r.len() != cols) {
            return Err(PlotError::Shape {
                title: title(),
                rows,
                cols,
                row,
                got: r.len(),
            });
        }
        Ok(())
    }

    fn has_missing(&self) -> bool {
        self.z.iter().flatten().any(|v| v.is_nan())
    }

    /// Draws the heat map on `area` (filled white first).
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.validate()?;
        ensure_fonts();
        area.fill(&WHITE)?;
        let title_size = fitted_title_size(area, &self.title, style::TITLE_SIZE);
        let area = area
            .margin(style::MARGIN / 2, 0, 0, 0)
            .titled(&self.title, (FONT, title_size))?;
        let scale = ColorScale::new(
            super::axes::data_range(self.z.iter().flatten().copied()),
            self.contour_level,
        );
        let (w, _) = area.dim_in_pixel();
        let bar_column =
            COLORBAR_WIDTH + label_area_width(&area, scale.range.0, scale.range.1) + style::MARGIN;
        let (main, bar) = area.split_horizontally(w.saturating_sub(bar_column));
        let (strip, main) = main.split_vertically(LEGEND_STRIP);
        let (xe, ye) = (cell_edges(&self.x), cell_edges(&self.y));
        let span = |e: &[f64]| {
            if e.is_empty() {
                (0.0, 1.0)
            } else {
                (e[0], e[e.len() - 1])
            }
        };
        let ((x0, x1), (y0, y1)) = (span(&xe), span(&ye));
        let y_area = label_area_width(&main, y0, y1);
        let mut chart = ChartBuilder::on(&main)
            .margin(style::MARGIN)
            .x_label_area_size(style::X_LABEL_AREA)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        self.draw_cells(&mut chart, &scale, &xe, &ye)?;
        let (fx, fy) = (TickFormat::new(x0, x1), TickFormat::new(y0, y1));
        let (fmt_x, fmt_y) = (move |v: &f64| fx.format(*v), move |v: &f64| fy.format(*v));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(10)
            .y_labels(8)
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&fmt_x)
            .y_label_formatter(&fmt_y)
            .label_style((FONT, style::TICK_SIZE))
            .axis_desc_style((FONT, style::LABEL_SIZE))
            .draw()?;
        if let Some(level) = self.contour_level {
            let lines = marching_squares(&self.x, &self.y, &self.z, level);
            chart.draw_series(
                lines
                    .into_iter()
                    .map(|l| PathElement::new(l, BLACK.stroke_width(3))),
            )?;
        }
        for (i, s) in self.overlays.iter().enumerate() {
            let s = Series {
                color: Some(s.color.unwrap_or(6 + i)),
                ..s.clone()
            };
            draw_series(&mut chart, &s, i)?;
        }
        let top = style::MARGIN + LEGEND_STRIP;
        draw_colorbar(
            &bar,
            &scale,
            &self.colorbar_label,
            (top, style::MARGIN + style::X_LABEL_AREA),
        )?;
        self.draw_legend_strip(&strip, y_area + style::MARGIN)
    }

    /// Fills the cells, merging runs of equal colour along x; hatches missing cells.
    fn draw_cells<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
        scale: &ColorScale,
        xe: &[f64],
        ye: &[f64],
    ) -> Result<(), PlotError> {
        let color = |z: f64| {
            if z.is_nan() {
                style::NAN_FILL
            } else {
                scale.color(z)
            }
        };
        let mut rects = Vec::new();
        for (iy, row) in self.z.iter().enumerate() {
            let mut start = 0;
            for ix in 1..=row.len() {
                if ix == row.len() || color(row[ix]) != color(row[start]) {
                    let corners = [(xe[start], ye[iy]), (xe[ix], ye[iy + 1])];
                    rects.push(Rectangle::new(corners, color(row[start]).filled()));
                    start = ix;
                }
            }
        }
        chart.draw_series(rects)?;
        let missing = self.z.iter().enumerate().flat_map(|(iy, row)| {
            let nan = row.iter().enumerate().filter(|(_, v)| v.is_nan());
            nan.map(move |(ix, _)| vec![(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])])
        });
        chart
            .draw_series(missing.map(|l| PathElement::new(l, style::NAN_HATCH.stroke_width(1))))?;
        Ok(())
    }

    /// The legend entries, drawn in one row above the plot so they never hide data.
    fn draw_legend_strip<DB: DrawingBackend>(
        &self,
        strip: &DrawingArea<DB, Shift>,
        left: u32,
    ) -> Result<(), PlotError> {
        let font = TextStyle::from((FONT, style::LEGEND_SIZE).into_font());
        let mid = (LEGEND_STRIP / 2) as i32;
        let mut x = left as i32;
        let mut entry =
            |text: &str, swatch: &dyn Fn(i32) -> Result<(), PlotError>| -> Result<(), PlotError> {
                swatch(x)?;
                strip.draw(&Text::new(
                    text.to_string(),
                    (x + 34, mid - style::LEGEND_SIZE as i32 / 2),
                    font.clone(),
                ))?;
                let (tw, _) = strip.estimate_text_size(text, &font)?;
                x += 34 + tw as i32 + 24;
                Ok(())
            };
        let line = |color: RGBColor, width: u32| {
            move |x0: i32| -> Result<(), PlotError> {
                strip.draw(&PathElement::new(
                    vec![(x0, mid), (x0 + 26, mid)],
                    color.stroke_width(width),
                ))?;
                Ok(())
            }
        };
        if let Some(level) = self.contour_level {
            let text = if self.contour_label.is_empty() {
                let z = self.colorbar_label.split_whitespace().next().unwrap_or("z");
                format!("{z} = {}", TickFormat::new(level, level).format(level))
            } else {
                self.contour_label.clone()
            };
            entry(&text, &line(BLACK, 3))?;
        }
        for (i, s) in self
            .overlays
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.name.is_empty())
        {
            let color = style::palette(s.color.unwrap_or(6 + i));
            let draw_line = line(color, style::LINE_WIDTH);
            let (has_line, has_marks) = (s.kind != SeriesKind::Markers, s.kind != SeriesKind::Line);
            entry(&s.name, &|x0| {
                if has_line {
                    draw_line(x0)?;
                }
                if has_marks {
                    strip.draw(&Circle::new(
                        (x0 + 13, mid),
                        style::MARKER_RADIUS,
                        color.filled(),
                    ))?;
                }
                Ok(())
            })?;
        }
        if self.has_missing() {
            entry("no result", &|x0| {
                let (a, b) = ((x0, mid - 9), (x0 + 26, mid + 9));
                strip.draw(&Rectangle::new([a, b], style::NAN_FILL.filled()))?;
                strip.draw(&PathElement::new(
                    vec![(a.0, b.1), (b.0, a.1)],
                    style::NAN_HATCH.stroke_width(1),
                ))?;
                Ok(())
            })?;
        }
        Ok(())
    }

    /// Writes `stem.svg` and `stem.png`; returns their paths.
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
        super::plot::write_figure(self, stem)
    }
}

impl Figure for Heatmap {
    fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.draw(area)
    }
}
