//! Figures and result files: the only module that writes output.
//!
//! It knows nothing about maglev physics: callers compute a figure's data in a pure function
//! and hand over a plain description — a [`plot::LineChart`], a [`plot::Stacked`] set of panels
//! on one x axis, or a [`plot::Heatmap`] with an optional contour line — and this module draws
//! it. Each figure type has `draw`, generic over plotters' `DrawingBackend`, and `write(stem)`,
//! which renders `stem.svg` and `stem.png` (1000 × 650 px by default) from that one drawing
//! function. Tables go to CSV with numbers that read back exactly ([`output::CsvTable`]), other
//! results to JSON ([`output::write_json`]).
//!
//! Every file is written atomically (temporary file in the same directory, fsync, rename), so
//! an interrupted run never leaves a truncated figure or table under its final name.
//!
//! | file | holds |
//! |---|---|
//! | `output/` | atomic writes and output batches (`atomic.rs`), output directory check, JSON, [`output::OutputError`] |
//! | `lock.rs` | one writer per output folder ([`lock::DirLock`]), removal of stale temporary files |
//! | `csv.rs` | [`output::CsvTable`], [`output::CsvValue`] |
//! | `plot.rs` | [`plot::PlotError`], the [`plot::Figure`] trait, [`plot::Chart`] (any figure type), [`plot::Series`] |
//! | `line_chart.rs`, `stacked.rs` | [`plot::LineChart`], [`plot::Stacked`] |
//! | `heatmap.rs`, `colorbar.rs` | [`plot::Heatmap`] and its colour scale and bar |
//! | `contour.rs` | [`contour::marching_squares`] |
//! | `axes.rs`, `clip.rs`, `style.rs` | ranges and tick labels, clipping, the common look |
//! | `figure_tests.rs` | tests that write every figure type and inspect the files |

pub mod axes;
pub mod clip;
pub mod colorbar;
pub mod contour;
pub mod csv;
pub mod heatmap;
pub mod line_chart;
pub mod lock;
pub mod output;
pub mod plot;
pub mod stacked;
pub mod style;

pub use contour::marching_squares;
pub use lock::{lock_output_dir, DirLock};
pub use output::{
    json_text, open_output_dir, prepare_output_dir, write_atomic, write_json, CsvTable, CsvValue,
    OutputError,
};
pub use plot::{
    write_figure, Chart, Figure, Heatmap, LegendPosition, LineChart, PlotError, Series, SeriesKind,
    Stacked,
};
pub use style::ensure_fonts;

#[cfg(test)]
mod figure_tests;
