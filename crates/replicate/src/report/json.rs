//! `summary.json`: the settings, every measure, the human data.

use serde::Serialize;

use super::{ReportError, ReportMeta};
use crate::human::{HumanData, HumanFit};
use crate::measures::Summary;

#[derive(Serialize)]
struct SummaryFile<'a> {
    meta: &'a ReportMeta,
    summary: &'a Summary,
    human: Option<HumanPart<'a>>,
}

#[derive(Serialize)]
struct HumanPart<'a> {
    data: &'a HumanData,
    fits: &'a [HumanFit],
}

/// `summary.json`: pretty JSON of the meta, the summary and the human data
/// with their fits.
pub fn summary_json(
    summary: &Summary,
    human: Option<(&HumanData, &[HumanFit])>,
    meta: &ReportMeta,
) -> Result<String, ReportError> {
    let file = SummaryFile {
        meta,
        summary,
        human: human.map(|(data, fits)| HumanPart { data, fits }),
    };
    serde_json::to_string_pretty(&file)
        .map(|s| s + "\n")
        .map_err(|error| ReportError::Json {
            path: "summary.json".into(),
            error,
        })
}
