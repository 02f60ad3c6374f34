//! The report folder (being written).

use std::path::Path;

use crate::human::{HumanData, HumanFit};
use crate::measures::Summary;
use crate::record::SubjectRecord;

/// Facts about the replication shown in the report.
#[derive(Clone, Debug, Default)]
pub struct ReportMeta {
    pub base_seed: u64,
    pub time_s: f64,
    pub subjects_per_group: usize,
    pub elapsed_s: f64,
    pub threads: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

/// Write `index.html` (with SVG plots), `runs.csv` and `summary.json`.
pub fn write_report(
    _out: &Path,
    _records: &[SubjectRecord],
    _summary: &Summary,
    _mazes: &[(String, maze::Maze)],
    _human: Option<(&HumanData, &[HumanFit])>,
    _meta: &ReportMeta,
) -> Result<(), ReportError> {
    Ok(())
}
