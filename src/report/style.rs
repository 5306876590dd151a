//! The common look of every figure: palette, colour maps, fonts, line widths and margins.
//!
//! One place decides how figures look so that all of them read alike in print:
//! * the palette is Okabe–Ito (distinguishable with the common colour-vision deficiencies),
//!   indexed by [`palette`] and cycling past its end;
//! * text is DejaVu Sans, embedded in the binary and registered once by [`ensure_fonts`] under
//!   the family name [`FONT`] (plotters needs the registration for SVG output as well);
//! * font sizes are in pixels for the default [`DEFAULT_SIZE`] canvas of 1000 × 650 px, which
//!   prints at about 17 cm wide with 11 pt tick labels;
//! * the two colour maps are a perceptually ordered sequential map ([`sequential`], viridis
//!   anchors) and a blue–white–red diverging map ([`diverging`], ColorBrewer RdBu anchors),
//!   both linear in RGB between their anchors.

use plotters::style::{FontStyle, RGBColor};
use std::sync::Once;

/// Default canvas size in pixels (width, height) of a PNG; the SVG uses the same user units.
pub const DEFAULT_SIZE: (u32, u32) = (1000, 650);
/// Font family name under which DejaVu Sans is registered.
pub const FONT: &str = "sans-serif";
/// Title font size (px).
pub const TITLE_SIZE: u32 = 28;
/// Axis-label font size (px).
pub const LABEL_SIZE: u32 = 22;
/// Tick-label font size (px).
pub const TICK_SIZE: u32 = 18;
/// Legend font size (px).
pub const LEGEND_SIZE: u32 = 18;
/// Width of data lines (px).
pub const LINE_WIDTH: u32 = 2;
/// Radius of data markers (px).
pub const MARKER_RADIUS: u32 = 4;
/// Outer margin around every chart (px), so that no label touches the canvas edge.
pub const MARGIN: u32 = 18;
/// Height of the x label area: tick labels plus the axis label (px).
pub const X_LABEL_AREA: u32 = 70;
/// Colour of reference lines ([`crate::report::plot::LineChart::hlines`]) and of the grid.
pub const GREY: RGBColor = RGBColor(120, 120, 120);
/// Light grid colour.
pub const GRID: RGBColor = RGBColor(225, 225, 225);
/// Fill of heat-map cells without a result (NaN); not a colour of either colour map.
pub const NAN_FILL: RGBColor = RGBColor(190, 190, 190);
/// Hatch colour drawn across cells without a result.
pub const NAN_HATCH: RGBColor = RGBColor(110, 110, 110);

/// Okabe–Ito palette, ordered so that the first colours contrast most on white.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),       // black
    RGBColor(240, 228, 66),  // yellow (weak on white: last)
];

/// Palette colour `i`, cycling past the end of the palette.
pub fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Registers DejaVu Sans (regular and bold) as [`FONT`]; cheap after the first call.
///
/// Every drawing function calls it, so callers need not; plotters' text drawing fails without
/// a registered font in both the bitmap and the SVG back ends.
pub fn ensure_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The fonts are embedded at compile time, so parsing cannot fail at run time.
        let regular =
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let bold = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
        debug_assert!(
            regular.is_ok() && bold.is_ok(),
            "embedded DejaVu font rejected"
        );
    });
}

/// Viridis anchors at t = 0, 0.25, 0.5, 0.75, 1.
const VIRIDIS: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// ColorBrewer RdBu (reversed: blue low, red high) anchors at t = 0, 1/6, ..., 1.
const RDBU: [(u8, u8, u8); 7] = [
    (33, 102, 172),
    (103, 169, 207),
    (209, 229, 240),
    (247, 247, 247),
    (253, 219, 199),
    (239, 138, 98),
    (178, 24, 43),
];

/// Piecewise-linear interpolation in a table of equally spaced anchors; `t` is clamped to [0, 1].
fn interpolate(anchors: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (anchors.len() - 1) as f64;
    let i = (s.floor() as usize).min(anchors.len() - 2);
    let f = s - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (anchors[i], anchors[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Sequential colour map (viridis): `t` in [0, 1] from dark purple to yellow.
pub fn sequential(t: f64) -> RGBColor {
    interpolate(&VIRIDIS, t)
}

/// Diverging colour map: `t` = 0 blue, 0.5 near-white, 1 red.
pub fn diverging(t: f64) -> RGBColor {
    interpolate(&RDBU, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_maps_hit_their_anchors_and_clamp() {
        assert_eq!(sequential(0.0), RGBColor(68, 1, 84));
        assert_eq!(sequential(1.0), RGBColor(253, 231, 37));
        assert_eq!(sequential(2.0), sequential(1.0));
        assert_eq!(diverging(0.5), RGBColor(247, 247, 247));
        assert_eq!(diverging(-1.0), RGBColor(33, 102, 172));
        assert_eq!(diverging(f64::NAN), diverging(0.0));
    }

    #[test]
    fn palette_cycles() {
        assert_eq!(palette(0), palette(8));
        assert_ne!(palette(0), palette(1));
    }
}
