//! The report folder of `cognav replicate`, one file per output:
//!
//! * `index.html` ([`html`]) — one self-contained page (inline CSS and
//!   SVG, no script, no external resources): what was run and by which
//!   sessions, what is missing, the paper's claims beside ours with a
//!   verdict, the per-group measures, every plot, the fit to human data
//!   when given, links to every raw file;
//! * each plot also as its own file, one module per plot: learning curves
//!   ([`plot_curves`], `curve-ENV.svg`), strategy shares ([`plot_shares`],
//!   `shares.svg`), heat maps ([`plot_heat`], `heat-ENV-STRATEGY.svg`);
//!   a new plot is a module with a `figures` function added to [`PLOTS`];
//! * `runs.csv` ([`csv`]) — one row per completed run (columns in
//!   [`RUNS_HEADER`]);
//! * `summary.json` ([`json`]) — `{"meta": …, "summary": …, "human": …}`:
//!   the [`ReportMeta`], the [`Summary`] (NaN written as `null`), and the
//!   human data with their fits (`null` without).
//!
//! Every file is written to a temporary name and renamed, so a crash never
//! leaves half a file; the same inputs give byte-identical files (no
//! dates, fixed float formats, sorted rows).

pub mod csv;
pub mod html;
pub mod json;
pub mod plot_curves;
pub mod plot_heat;
pub mod plot_shares;
mod svg;
#[cfg(test)]
mod tests;
pub mod text;

use std::path::Path;

use serde::Serialize;

pub use self::csv::{runs_csv, RUNS_HEADER};
pub use self::json::summary_json;
pub use self::plot_curves::{MAX_RUNS_PLOTTED, MIN_SUBJECTS_PLOTTED};
pub use self::text::claims_table;
use crate::human::{HumanData, HumanFit};
use crate::measures::Summary;
use crate::record::SubjectRecord;
use crate::runner::MissingGroup;
use crate::store::Source;

/// Facts about the replication shown in the report.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ReportMeta {
    /// The version of the program that made the records.
    pub program: String,
    pub base_seed: u64,
    pub time_s: f64,
    pub subjects_per_group: usize,
    /// Subjects the whole replication has (all groups, all shards).
    pub expected_subjects: usize,
    /// Groups that lack subjects (an incomplete merge).
    pub missing: Vec<MissingGroup>,
    /// The folders the records come from, with the sessions that computed
    /// them (one per shard when merged).
    pub sources: Vec<Source>,
}

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The OS error is part of the message, not a `source`: printed once.
    #[error("cannot write {path}: {error}")]
    Io { path: String, error: std::io::Error },
    #[error("cannot encode {path}: {error}")]
    Json {
        path: String,
        error: serde_json::Error,
    },
}

/// What a plot is drawn from.
pub struct PlotInput<'a> {
    pub summary: &'a Summary,
    pub mazes: &'a [(String, maze::Maze)],
    pub human: Option<&'a HumanData>,
}

/// One plot: its file, and where and how the page shows it.
pub struct Figure {
    /// The page's section (`<h2>`), and its introduction (the first
    /// figure's counts).
    pub section: &'static str,
    pub intro: String,
    /// A sub-heading within the section (`<h3>`), e.g. the environment.
    pub group: Option<String>,
    pub file: String,
    /// HTML (already escaped).
    pub caption: String,
    pub svg: String,
}

/// Every plot of the report, in the order of the page.
pub const PLOTS: [fn(&PlotInput) -> Vec<Figure>; 3] = [
    plot_curves::figures,
    plot_shares::figures,
    plot_heat::figures,
];

/// Write `index.html` (with SVG plots), the plots as `.svg` files,
/// `runs.csv` and `summary.json` into `out` (created if needed).
pub fn write_report(
    out: &Path,
    records: &[SubjectRecord],
    summary: &Summary,
    mazes: &[(String, maze::Maze)],
    human: Option<(&HumanData, &[HumanFit])>,
    meta: &ReportMeta,
) -> Result<(), ReportError> {
    std::fs::create_dir_all(out).map_err(|error| ReportError::Io {
        path: out.display().to_string(),
        error,
    })?;
    for (name, text) in report_files(records, summary, mazes, human, meta)? {
        write_atomic(&out.join(&name), text.as_bytes())?;
    }
    Ok(())
}

/// The files of the report, `(file name, content)`, in the order they are
/// written (`index.html` last).
pub fn report_files(
    records: &[SubjectRecord],
    summary: &Summary,
    mazes: &[(String, maze::Maze)],
    human: Option<(&HumanData, &[HumanFit])>,
    meta: &ReportMeta,
) -> Result<Vec<(String, String)>, ReportError> {
    let input = PlotInput {
        summary,
        mazes,
        human: human.map(|h| h.0),
    };
    let figures: Vec<Figure> = PLOTS.iter().flat_map(|plot| plot(&input)).collect();
    let mut files: Vec<(String, String)> = figures
        .iter()
        .map(|f| (f.file.clone(), f.svg.clone()))
        .collect();
    files.push(("runs.csv".into(), runs_csv(records)));
    files.push(("summary.json".into(), summary_json(summary, human, meta)?));
    files.push((
        "index.html".into(),
        html::index_html(summary, human.map(|h| h.1), meta, &figures),
    ));
    Ok(files)
}

/// Write a file under a temporary name in the same folder, then rename it.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    use std::io::Write;
    let io = |error| ReportError::Io {
        path: path.display().to_string(),
        error,
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let mut f = std::fs::File::create(&tmp).map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    f.sync_all().map_err(io)?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(io)
}
