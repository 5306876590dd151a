//! The report pages: `index.html` (figures beside it, no network needed) and `README.md`, each
//! with the table comparing the report's numbers with this program's.

/// One figure of the report page.
#[derive(Clone, Debug)]
pub struct FigureEntry {
    /// File stem under `figures/` (`<stem>.png`, `<stem>.svg`).
    pub stem: String,
    /// Caption: what, which case, which parameters.
    pub caption: String,
    /// The command that makes it on its own.
    pub command: String,
}

impl FigureEntry {
    /// A figure entry.
    pub fn new(stem: &str, caption: &str, command: &str) -> FigureEntry {
        FigureEntry {
            stem: stem.into(),
            caption: caption.into(),
            command: command.into(),
        }
    }
}

/// One row of the comparison table.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// What is compared.
    pub quantity: String,
    /// The report's value or statement.
    pub report: String,
    /// This program's value.
    pub ours: String,
    /// Difference (relative or absolute, as labelled).
    pub difference: String,
}

impl Comparison {
    /// A comparison row.
    pub fn new(quantity: &str, report: &str, ours: String, difference: String) -> Comparison {
        Comparison {
            quantity: quantity.into(),
            report: report.into(),
            ours,
            difference,
        }
    }
}

/// One value the report states, as the page lists it under the comparison table.
#[derive(Clone, Debug)]
pub struct ReportValue {
    /// What the report states.
    pub quantity: String,
    /// The report's words.
    pub report: String,
    /// Where in the report.
    pub source: String,
    /// How this program obtains the value compared with it.
    pub ours: String,
}

/// The page as data: its introduction, figures, comparison rows and whether it is a quick run.
#[derive(Clone, Debug)]
pub struct Page {
    /// The introduction (what is reproduced, with which parameters).
    pub intro: String,
    /// The figures, in page order.
    pub figures: Vec<FigureEntry>,
    /// The comparison table.
    pub rows: Vec<Comparison>,
    /// The report's values the rows compare with, where they stand and how ours are obtained.
    pub values: Vec<ReportValue>,
    /// A `report --quick` page (a banner says so).
    pub quick: bool,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Banner of a `report --quick` page: its numbers come from reduced grids.
const QUICK: &str = "QUICK REPORT (report --quick): reduced grids and shortened runs for tests; the numbers are not the study's. Run maglev-damping report for the real one.";

/// Style of the HTML page: one readable column, the table with a shaded header and zebra rows,
/// figures at their natural 1000 px width (smaller on narrow screens) with the caption below.
const CSS: &str = "body{font-family:'DejaVu Sans',sans-serif;max-width:1060px;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}\
h1{font-size:1.7em;margin-bottom:.3em}h2{margin-top:1.6em;border-bottom:1px solid #ccc;padding-bottom:.2em}\
table{border-collapse:collapse;width:100%;font-size:.92em}th{background:#e8eef4;text-align:left}\
td,th{border:1px solid #bbb;padding:4px 8px;vertical-align:top}tr:nth-child(even) td{background:#f6f8fa}\
figure{margin:1.2em 0 2.4em 0}figure img{display:block;max-width:100%;height:auto;border:1px solid #ddd}\
figcaption{font-size:.92em;margin-top:.5em;color:#333}code{background:#f0f0f0;padding:1px 4px;font-size:.9em;word-break:break-word}\
.quick{background:#fff3cd;border:1px solid #e0c36b;padding:.6em}ol.toc{columns:2;font-size:.92em}";

/// The short title of a figure: its caption up to the first colon (or the stem).
fn figure_title(f: &FigureEntry) -> String {
    f.caption
        .split_once(':')
        .map_or_else(|| f.stem.clone(), |(t, _)| t.to_string())
}

/// The HTML page. It holds nothing that changes between runs (no time, no path), so that a
/// re-run gives the same bytes.
pub fn render_html(page: &Page) -> String {
    let (figures, rows) = (&page.figures, &page.rows);
    let mut h = format!("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>maglev-damping report</title>\n<style>{CSS}</style></head><body>\n");
    h += "<h1>maglev-damping: the report's study regenerated</h1>\n";
    if page.quick {
        h += &format!(
            "<p class=\"quick\"><strong>{}</strong></p>\n",
            escape(QUICK)
        );
    }
    h += &format!("<p>{}</p>\n", escape(&page.intro));
    h += "<h2>The report's numbers against ours</h2>\n<table><thead><tr><th>quantity</th><th>report</th><th>this program</th><th>difference</th></tr></thead><tbody>\n";
    for r in rows {
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&r.quantity),
            escape(&r.report),
            escape(&r.ours),
            escape(&r.difference)
        );
    }
    h += "</tbody></table>\n<h2>The report's values</h2>\n<table><thead><tr><th>quantity</th><th>report</th><th>where in the report</th><th>how this program obtains its value</th></tr></thead><tbody>\n";
    for v in &page.values {
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.quantity),
            escape(&v.report),
            escape(&v.source),
            escape(&v.ours)
        );
    }
    h += "</tbody></table>\n<h2>Figures</h2>\n<ol class=\"toc\">\n";
    for f in figures {
        h += &format!(
            "<li><a href=\"#{}\">{}</a></li>\n",
            f.stem,
            escape(&figure_title(f))
        );
    }
    h += "</ol>\n";
    for f in figures {
        h += &format!(
            "<figure id=\"{0}\"><img src=\"figures/{0}.png\" alt=\"{3}\"><figcaption>{1}<br>Command: <code>{2}</code> (SVG: <a href=\"figures/{0}.svg\">{0}.svg</a>)</figcaption></figure>\n",
            f.stem,
            escape(&f.caption),
            escape(&f.command),
            escape(&figure_title(f)).replace('"', "&quot;")
        );
    }
    h += "<p>Generated by <code>maglev-damping report</code>.</p>\n</body></html>\n";
    h
}

/// The Markdown page.
pub fn render_markdown(page: &Page) -> String {
    let (figures, rows) = (&page.figures, &page.rows);
    let mut m = String::from("# maglev-damping: the report's study regenerated\n\n");
    if page.quick {
        m += &format!("**{QUICK}**\n\n");
    }
    m += &page.intro;
    m += "\n\nRegenerate with `cargo run --release -- report`. The same page as HTML: `index.html` \
(figures beside it, no network needed); `index-screenshot.png` is how headless Chromium renders it.\n\n\
## The report's numbers against ours\n\n| quantity | report | this program | difference |\n|---|---|---|---|\n";
    for r in rows {
        m += &format!(
            "| {} | {} | {} | {} |\n",
            r.quantity, r.report, r.ours, r.difference
        );
    }
    m += "\n## The report's values\n\n| quantity | report | where in the report | how this program obtains its value |\n|---|---|---|---|\n";
    for v in &page.values {
        m += &format!(
            "| {} | {} | {} | {} |\n",
            v.quantity, v.report, v.source, v.ours
        );
    }
    m += "\n## Figures\n\n";
    for f in figures {
        m += &format!(
            "![{0}](figures/{0}.png)\n\n{1} Command: `{2}`\n\n",
            f.stem, f.caption, f.command
        );
    }
    m
}
