//! The claims table for the terminal.

use crate::measures::Summary;

/// The columns of [`claims_table`].
pub const CLAIM_COLUMNS: [&str; 6] = [
    "claim",
    "strategy",
    "paper",
    "cognav",
    "spread over subjects",
    "verdict",
];

/// The paper's claims beside this replication's figures, per strategy,
/// with the spread and the verdict, as an aligned plain-text table (the
/// reasons are on the report's page and in `summary.json`).
pub fn claims_table(summary: &Summary) -> String {
    let rows: Vec<[&str; 6]> = summary
        .claims
        .iter()
        .map(|c| {
            [
                c.claim.as_str(),
                c.strategy.as_str(),
                c.paper.as_str(),
                c.ours.as_str(),
                c.spread.as_str(),
                c.verdict.text(),
            ]
        })
        .collect();
    let mut w = [0usize; 6];
    for r in rows.iter().chain([&CLAIM_COLUMNS]) {
        for (i, cell) in r.iter().enumerate() {
            w[i] = w[i].max(cell.chars().count());
        }
    }
    let line = |r: &[&str; 6]| {
        let mut s = String::new();
        for (i, cell) in r.iter().enumerate() {
            s.push_str(cell);
            if i + 1 < r.len() {
                s.push_str(&" ".repeat(w[i] - cell.chars().count() + 2));
            }
        }
        s.trim_end().to_string() + "\n"
    };
    let mut out = line(&CLAIM_COLUMNS);
    let rule: Vec<String> = w.iter().map(|&n| "-".repeat(n)).collect();
    out.push_str(&rule.join("  "));
    out.push('\n');
    for r in &rows {
        out.push_str(&line(r));
    }
    out
}
