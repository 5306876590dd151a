//! Mapping of values to colours for heat maps, and the colour bar that shows it.
//!
//! Without a reference level the map is sequential over the finite data range
//! [z_min, z_max]: t = (z - z_min) / (z_max - z_min). With a level c (e.g. a zero damping ratio)
//! the map is diverging and centred on c with one slope per side ("two-slope"):
//! t = 1/2 + (z - c) / (2 (z_max - c)) above c and t = 1/2 - (c - z) / (2 (c - z_min)) below, so
//! that c is always the neutral (white) colour and both signs reach the full colour at their
//! extremes, however unequal the two sides are (ζ of a maglev map spans about -0.01 to +0.25:
//! with one slope the negative side would stay nearly white). The colour bar shows the values
//! on a linear axis, so its colour gradient differs on the two sides. Colours are quantised to
//! [`LEVELS`] steps so that neighbouring cells of equal colour can be merged into one rectangle.

use super::axes::{padded, TickFormat};
use super::plot::{label_area_width, PlotError};
use super::style::{self, FONT};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Number of distinct colours a [`ColorScale`] produces (odd, so that the centre of a
/// diverging map is one of them).
pub const LEVELS: usize = 129;

/// A map from values to colours over a data range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorScale {
    /// Data range shown on the colour bar (never degenerate).
    pub range: (f64, f64),
    /// Centre of a diverging map, or `None` for a sequential map.
    pub centre: Option<f64>,
}

impl ColorScale {
    /// The scale for finite data in `data` (`None`: no finite value), optionally centred.
    pub fn new(data: Option<(f64, f64)>, centre: Option<f64>) -> Self {
        let range = match data {
            Some((lo, hi)) if hi > lo => (lo, hi),
            other => padded(other, 0.0),
        };
        ColorScale {
            range,
            centre: centre.filter(|c| c.is_finite()),
        }
    }

    /// Position of `z` on the colour map, quantised to [`LEVELS`] steps in [0, 1].
    pub fn position(&self, z: f64) -> f64 {
        let (lo, hi) = self.range;
        let t = match self.centre {
            Some(c) => {
                let h = if z >= c { hi - c } else { c - lo };
                if h > 0.0 {
                    0.5 + (z - c) / (2.0 * h)
                } else {
                    0.5
                }
            }
            None => (z - lo) / (hi - lo),
        };
        let steps = (LEVELS - 1) as f64;
        (t.clamp(0.0, 1.0) * steps).round() / steps
    }

    /// The colour of value `z` (finite).
    pub fn color(&self, z: f64) -> RGBColor {
        let t = self.position(z);
        if self.centre.is_some() {
            style::diverging(t)
        } else {
            style::sequential(t)
        }
    }
}

/// Draws a vertical colour bar for `scale` with ticks and `label` on its right, leaving
/// `top` and `bottom` pixels free so that the bar lines up with the heat map's plotting area.
pub fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: &ColorScale,
    label: &str,
    (top, bottom): (u32, u32),
) -> Result<(), PlotError> {
    let (lo, hi) = scale.range;
    let fmt = TickFormat::new(lo, hi);
    let width = label_area_width(area, lo, hi);
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_left(0)
        .margin_right(style::MARGIN)
        .set_label_area_size(LabelAreaPosition::Left, 0)
        .set_label_area_size(LabelAreaPosition::Bottom, 0)
        .set_label_area_size(LabelAreaPosition::Right, width)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    let n = LEVELS;
    chart.draw_series((0..n).map(|i| {
        let (a, b) = (
            lo + (hi - lo) * i as f64 / n as f64,
            lo + (hi - lo) * (i + 1) as f64 / n as f64,
        );
        Rectangle::new([(0.0, a), (1.0, b)], scale.color(0.5 * (a + b)).filled())
    }))?;
    let formatter = move |v: &f64| fmt.format(*v);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_labels(8)
        .set_tick_mark_size(LabelAreaPosition::Right, 6)
        .y_label_formatter(&formatter)
        .y_desc(label)
        .label_style((FONT, style::TICK_SIZE))
        .axis_desc_style((FONT, style::LABEL_SIZE))
        .draw()?;
    chart.draw_series([Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        style::GREY.stroke_width(1),
    )])?;
    if let Some(c) = scale.centre.filter(|c| *c > lo && *c < hi) {
        chart.draw_series([PathElement::new(
            vec![(0.0, c), (1.0, c)],
            BLACK.stroke_width(2),
        )])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diverging_scale_is_centred_on_the_level() {
        let s = ColorScale::new(Some((-1.0, 3.0)), Some(0.0));
        assert_eq!(s.position(0.0), 0.5);
        assert_eq!(s.position(3.0), 1.0);
        // Two slopes: the lower end is full blue although it is 3x closer to the centre.
        assert_eq!(s.position(-1.0), 0.0);
        assert!((s.position(-0.5) - 0.25).abs() < 1.0 / (LEVELS - 1) as f64);
        assert!((s.position(1.5) - 0.75).abs() < 1.0 / (LEVELS - 1) as f64);
        assert_eq!(s.color(0.0), style::diverging(0.5));
        // A centre outside the data: the empty side has no slope; values stay on their side.
        let above = ColorScale::new(Some((1.0, 2.0)), Some(0.0));
        assert_eq!(above.position(2.0), 1.0);
        assert!(above.position(1.0) > 0.5);
    }

    #[test]
    fn sequential_scale_and_degenerate_data() {
        let s = ColorScale::new(Some((2.0, 4.0)), None);
        assert_eq!(
            (s.position(2.0), s.position(4.0), s.position(9.0)),
            (0.0, 1.0, 1.0)
        );
        let flat = ColorScale::new(Some((5.0, 5.0)), None);
        assert!(flat.range.1 > flat.range.0);
        let none = ColorScale::new(None, Some(f64::NAN));
        assert_eq!((none.range, none.centre), ((0.0, 1.0), None));
    }
}
