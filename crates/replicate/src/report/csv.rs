//! `runs.csv`: one row per completed run.

use std::fmt::Write as _;

use crate::record::SubjectRecord;

/// The header of `runs.csv`.
pub const RUNS_HEADER: &str =
    "env,strategy,subject,seed,run,start_s,goal_s,walked_cm,shortest_cm,pao";

/// `runs.csv`: [`RUNS_HEADER`], then one row per completed run, sorted by
/// environment, strategy, subject and run. Numbers in Rust's shortest
/// round-tripping form.
pub fn runs_csv(records: &[SubjectRecord]) -> String {
    let mut rs: Vec<&SubjectRecord> = records.iter().collect();
    rs.sort_by(|a, b| {
        (&a.env, &a.strategy, a.subject, a.seed).cmp(&(&b.env, &b.strategy, b.subject, b.seed))
    });
    let mut s = String::from(RUNS_HEADER);
    s.push('\n');
    for r in rs {
        let mut runs: Vec<_> = r.runs.iter().collect();
        runs.sort_by_key(|x| x.run);
        for x in runs {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{}",
                csv_field(&r.env),
                csv_field(&r.strategy),
                r.subject,
                r.seed,
                x.run,
                x.start_s,
                x.goal_s,
                x.walked_cm,
                x.shortest_cm,
                x.pao
            );
        }
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
