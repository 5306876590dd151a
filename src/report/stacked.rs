//! Several line charts stacked vertically on one shared x axis ([`Stacked`]), e.g. air gap and
//! vertical speed against time. All panels get the same x range and the same y label width, so
//! their plotting areas line up; only the bottom panel shows x tick labels and the x label.

use super::axes::{choose_range, data_range};
use super::line_chart::{LineChart, Panel};
use super::plot::{fitted_title_size, Figure, PlotError};
use super::style::{self, ensure_fonts, FONT};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Several charts stacked vertically on one shared x axis, labelled only on the bottom panel.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Stacked {
    /// Title above all panels.
    pub title: String,
    /// The panels, top to bottom; the bottom panel's `x_label` labels the shared axis and the
    /// first panel with an `x_range` fixes it.
    pub panels: Vec<LineChart>,
}

impl Stacked {
    /// Draws the panels on `area` (filled white first).
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        ensure_fonts();
        area.fill(&WHITE)?;
        let title_size = fitted_title_size(area, &self.title, style::TITLE_SIZE);
        let area = area
            .margin(style::MARGIN / 2, 0, 0, 0)
            .titled(&self.title, (FONT, title_size))?;
        let Some(last) = self.panels.len().checked_sub(1) else {
            return Ok(());
        };
        let user = self.panels.iter().find_map(|p| p.x_range);
        let data = data_range(
            self.panels
                .iter()
                .filter_map(|p| p.x_data())
                .flat_map(|(a, b)| [a, b]),
        );
        let x_range = choose_range(user, data);
        let (_, h) = area.dim_in_pixel();
        let each = h.saturating_sub(style::X_LABEL_AREA) / self.panels.len() as u32;
        let breaks: Vec<u32> = (1..self.panels.len() as u32).map(|i| i * each).collect();
        let areas = area.split_by_breakpoints::<u32, u32, _, _>([], breaks);
        let y_area = self
            .panels
            .iter()
            .zip(&areas)
            .enumerate()
            .map(|(i, (p, sub))| p.y_area(sub, x_range, i == last))
            .max()
            .unwrap_or(0);
        for (i, (panel, sub)) in self.panels.iter().zip(&areas).enumerate() {
            let layout = Panel {
                x_range,
                show_x: i == last,
                y_area,
                title_size: style::LABEL_SIZE,
            };
            panel.draw_panel(sub, &layout)?;
        }
        Ok(())
    }

    /// Writes `stem.svg` and `stem.png`; returns their paths.
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
        super::plot::write_figure(self, stem)
    }
}

impl Figure for Stacked {
    fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        self.draw(area)
    }

    /// 1000 px wide, 300 px per panel plus room for the title and the x axis.
    fn size(&self) -> (u32, u32) {
        (
            style::DEFAULT_SIZE.0,
            (100 + 300 * self.panels.len() as u32).max(style::DEFAULT_SIZE.1),
        )
    }
}
