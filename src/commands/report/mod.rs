//! `maglev-damping report [--out reports/]`: regenerate the study of the report on the embedded
//! cases: figures (SVG + PNG), `index.html` and `README.md` with the comparison table.
//!
//! The report is a list of named steps ([`compute`]), one per section of the page; each returns
//! its [`Section`] as data: the figures to draw with their page entries, the tables to write
//! and its rows of the comparison table (whose report column comes from [`reference`]). Only
//! when every step has succeeded are the files written, all in one [`OutputBatch`].

mod figures;
mod network;
mod network_design;
mod propulsion;
mod reference;
mod studies;
mod suspension;
mod two_bogies;

use super::AppError;
use indicatif::ProgressBar;
use maglev_damping::case::{Case, COIL_04_CASE_TOML, DEFAULT_CASE_TOML, ONE_SCM_CASE_TOML};
use maglev_damping::figures::report_page::{
    render_html, render_markdown, Comparison, FigureEntry, Page,
};
use maglev_damping::report::output::OutputBatch;
use maglev_damping::report::{
    lock::remove_stale_temps, open_output_dir, prepare_output_dir, write_atomic, Chart, CsvTable,
};
use std::path::{Path, PathBuf};
use studies::Plan;

/// Arguments of `report`.
#[derive(clap::Args)]
pub struct ReportArgs {
    /// Output folder.
    #[arg(long, default_value = "reports")]
    out: PathBuf,
    /// Reduced study for tests: the same files from coarser grids, fewer speeds and shorter
    /// time-domain runs (~10x faster; the numbers are not the report's).
    #[arg(long)]
    quick: bool,
}

/// The embedded cases of the report: two SCMs (Table 1), one SCM (Figure 12) and two SCMs over
/// 0.4 m coils (Figures 13-15).
pub(super) struct ReportCases {
    pub(super) two: Case,
    pub(super) one: Case,
    pub(super) c04: Case,
}

impl ReportCases {
    fn load() -> Result<ReportCases, AppError> {
        let case = |text: &str, name: &str| Case::from_toml_str(text, name);
        Ok(ReportCases {
            two: case(DEFAULT_CASE_TOML, "argonne-two-scm")?,
            one: case(ONE_SCM_CASE_TOML, "argonne-one-scm")?,
            c04: case(COIL_04_CASE_TOML, "argonne-two-scm-coil-0.4m")?,
        })
    }

    /// The gap range of the two-SCM case, in which every equilibrium is searched.
    pub(super) fn range(&self) -> (f64, f64) {
        (self.two.operating.gap_min_m, self.two.operating.gap_max_m)
    }
}

/// One figure of the report: its page entry and its data, drawn when the report is written.
pub(super) struct ReportFigure {
    pub(super) entry: FigureEntry,
    pub(super) chart: Chart,
}

/// What one step of the report produces, as data.
#[derive(Default)]
pub(super) struct Section {
    /// Figures, in page order.
    pub(super) figures: Vec<ReportFigure>,
    /// Tables by file name under the output folder.
    pub(super) tables: Vec<(&'static str, CsvTable)>,
    /// Rows of the comparison table.
    pub(super) rows: Vec<Comparison>,
    /// The section's figures lead the page (the headline result).
    pub(super) lead: bool,
}

impl Section {
    /// Adds a figure: `stem` under `figures/`, its caption and the command that makes it.
    pub(super) fn figure(
        &mut self,
        stem: &str,
        chart: impl Into<Chart>,
        caption: &str,
        command: &str,
    ) {
        self.figures.push(ReportFigure {
            entry: FigureEntry::new(stem, caption, command),
            chart: chart.into(),
        });
    }

    /// Adds a row of the comparison table.
    pub(super) fn row(&mut self, quantity: &str, report: &str, ours: String, difference: String) {
        self.rows
            .push(Comparison::new(quantity, report, ours, difference));
    }
}

/// The computed report: its sections in the order of the comparison table, and how long the
/// stability map took.
struct Computed {
    sections: Vec<Section>,
    map_points: usize,
    map_seconds: f64,
}

/// Run `report`.
pub fn run(a: ReportArgs) -> Result<(), AppError> {
    let cases = ReportCases::load()?;
    let plan = Plan::new(a.quick);
    if a.out.exists() && !a.out.is_dir() {
        return Err(AppError::Input(format!(
            "--out {} is not allowed: it exists and is not a directory; give a folder (default reports)",
            a.out.display()
        )));
    }
    // The folder is checked (and locked) before anything is computed.
    let (root, _lock) = open_output_dir(&a.out, "report")?;
    let fig_dir = prepare_output_dir(&root.join("figures"))?;
    remove_stale_temps(&fig_dir); // the lock on `root` covers its figures folder too
    let start = std::time::Instant::now();
    let bar = progress(STEPS);
    let computed = compute(&cases, &plan, &bar)?;
    bar.set_message("writing");
    write_report(&root, &fig_dir, &computed.sections, plan.quick, &cases.two)?;
    bar.inc(1);
    bar.finish_and_clear();
    eprintln!(
        "report written to {} in {:.1} s (stability map: {} points in {:.1} s, {:.0} points/s)",
        root.display(),
        start.elapsed().as_secs_f64(),
        computed.map_points,
        computed.map_seconds,
        computed.map_points as f64 / computed.map_seconds.max(1e-9)
    );
    Ok(())
}

/// Steps of the progress bar: the ten sections and the writing.
const STEPS: u64 = 12;

/// The report's steps, one per section, each computed in full before the next.
fn compute(cases: &ReportCases, plan: &Plan, bar: &ProgressBar) -> Result<Computed, AppError> {
    let step = |name: &str| bar.set_message(name.to_string());
    step("forces (Figure 6)");
    let forces = figures::forces_section(cases, plan)?;
    bar.inc(1);
    step("time-domain runs (Figures 7-10, 12-15)");
    let runs = figures::time_domain_section(cases, plan)?;
    bar.inc(1);
    step("damping against speed (Figure 11)");
    let (damping, critical) = figures::damping_section(cases, plan)?;
    bar.inc(1);
    step("pole-pitch sensitivity");
    let pitch = studies::pole_pitch_section(cases, plan)?;
    bar.inc(1);
    step("stability map over speed and pole pitch");
    let (map, map_points, map_seconds) = studies::stability_map_section(cases, plan, critical)?;
    bar.inc(1);
    step("low-speed map over speed and coil length");
    let low = studies::low_speed_section(cases, plan)?;
    bar.inc(1);
    step("design optimisation");
    let opt = studies::optimisation_section(cases, plan)?;
    bar.inc(1);
    step("free surge: propulsion models (Eq. 14)");
    let surge = propulsion::propulsion_section(cases, plan)?;
    bar.inc(1);
    step("bogie under a car body: secondary damper design");
    let (speeds, landscape_speeds, points) = &plan.suspension;
    let body = suspension::suspension_section(speeds, landscape_speeds, *points)?;
    bar.inc(1);
    step("two bogies under a car body: secondary damper design");
    let bogies = two_bogies::two_bogie_section(speeds)?;
    bar.inc(1);
    step("coil network: scmaglev-like (issue 18)");
    let network = network::network_section(plan)?;
    bar.inc(1);
    Ok(Computed {
        sections: vec![
            forces, runs, damping, pitch, map, low, opt, surge, body, bogies, network,
        ],
        map_points,
        map_seconds,
    })
}

/// Writes every figure, table and both pages, all or none (issue 21 item 6): each file is
/// written under a temporary name and renamed into place only once all are written, so a
/// failure midway (a full disk, a folder in the way) leaves the previous report as it was.
fn write_report(
    root: &Path,
    fig_dir: &Path,
    sections: &[Section],
    quick: bool,
    two: &Case,
) -> Result<(), AppError> {
    let batch = OutputBatch::begin();
    // The lead sections' figures first, then the others in the order of the sections.
    let ordered = sections
        .iter()
        .filter(|s| s.lead)
        .chain(sections.iter().filter(|s| !s.lead));
    let mut entries = Vec::new();
    for f in ordered.flat_map(|s| &s.figures) {
        f.chart.write(&fig_dir.join(&f.entry.stem))?;
        entries.push(f.entry.clone());
    }
    for (name, table) in sections.iter().flat_map(|s| &s.tables) {
        table.write(&root.join(name))?;
    }
    let page = Page {
        intro: figures::intro(two),
        figures: entries,
        rows: sections.iter().flat_map(|s| s.rows.clone()).collect(),
        values: reference::page_values(),
        quick,
    };
    write_atomic(&root.join("index.html"), render_html(&page).as_bytes())?;
    write_atomic(&root.join("README.md"), render_markdown(&page).as_bytes())?;
    batch.commit()?;
    Ok(())
}

fn progress(steps: u64) -> ProgressBar {
    super::progress_bar(steps, "{bar:30} {pos}/{len} {msg} [{elapsed}]")
}

/// `a:b:step` of an increasing, evenly spaced list (as `--speeds` takes it).
pub(super) fn range_text(v: &[f64]) -> String {
    format!("{}:{}:{}", v[0], v[v.len() - 1], v[1] - v[0])
}

/// `a-b` of an increasing list.
pub(super) fn span_text(v: &[f64]) -> String {
    format!("{}-{}", v[0], v[v.len() - 1])
}
