//! The paper's measures, computed from subject records. Each is defined in
//! docs/replication.md; the definitions are repeated on the fields here.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::record::SubjectRecord;

/// The learning curve point of one consecutive solution (run index).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    pub run: usize,
    /// Subjects that completed this many runs.
    pub n: usize,
    pub mean_pao: f64,
    pub sd_pao: f64,
    pub median_pao: f64,
    pub q1_pao: f64,
    pub q3_pao: f64,
}

/// PAO of each consecutive solution, over the subjects of one environment
/// and strategy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    pub env: String,
    pub strategy: String,
    pub points: Vec<CurvePoint>,
}

/// Per environment and strategy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupStats {
    pub env: String,
    pub strategy: String,
    pub subjects: usize,
    /// Subjects that reached the goal at least once.
    pub reached_goal: usize,
    pub mean_runs: f64,
    /// Share of subjects that settle on a stable solution: from some run
    /// on, every run to the end walks the same distance, at least
    /// [`STABLE_MIN_RUNS`] runs long.
    pub settled_share: f64,
    /// Mean run index at which the settling subjects' stable solution
    /// began (1 = the first run was already it).
    pub mean_runs_to_settle: f64,
    /// Share of junction decisions that took the right-hand perimeter way.
    pub perimeter_share: f64,
    /// Share of weighed decisions that explored a new branch.
    pub explore_share: f64,
    /// Mean PAO of the first run, and of the last run.
    pub first_pao: f64,
    pub last_pao: f64,
    /// Deterministic repetition: share of subjects whose runs from the
    /// second on all walk the same distance in the same time, and whether
    /// all subjects walked the very same runs.
    pub repeating_share: f64,
    pub identical_subjects: bool,
}

/// Where the subjects of one environment and strategy walked: mean visits
/// per subject of each cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Heat {
    pub env: String,
    pub strategy: String,
    pub width: usize,
    pub height: usize,
    pub visits: Vec<f64>,
}

/// One of the paper's claims beside this replication's figure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub claim: String,
    pub paper: String,
    pub ours: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub subjects: usize,
    pub groups: Vec<GroupStats>,
    pub curves: Vec<Curve>,
    pub heat: Vec<Heat>,
    pub claims: Vec<Claim>,
}

/// A stable solution must last at least this many runs.
pub const STABLE_MIN_RUNS: usize = 3;

fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        f64::NAN
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

fn sd(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        return 0.0;
    }
    let m = mean(xs);
    (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// The run at which a subject's stable solution begins, if it settled.
pub fn settled_at(r: &SubjectRecord) -> Option<usize> {
    let runs = &r.runs;
    let last = runs.last()?;
    let mut start = runs.len();
    while start > 0 && runs[start - 1].walked_cm == last.walked_cm {
        start -= 1;
    }
    (runs.len() - start >= STABLE_MIN_RUNS).then_some(start + 1)
}

fn repeats(r: &SubjectRecord) -> bool {
    let later = r.runs.get(1..).unwrap_or(&[]);
    later.len() >= 2
        && later.windows(2).all(|w| {
            w[0].walked_cm == w[1].walked_cm
                && ((w[0].goal_s - w[0].start_s) - (w[1].goal_s - w[1].start_s)).abs() < 1e-9
        })
}

fn fmt_pct(x: f64) -> String {
    if x.is_nan() {
        "–".into()
    } else {
        format!("{:.0} %", x * 100.0)
    }
}

/// Compute every measure from the records (in any order).
pub fn summarize(records: &[SubjectRecord]) -> Summary {
    let mut by_group: BTreeMap<(String, String), Vec<&SubjectRecord>> = BTreeMap::new();
    for r in records {
        by_group
            .entry((r.env.clone(), r.strategy.clone()))
            .or_default()
            .push(r);
    }
    let mut groups = Vec::new();
    let mut curves = Vec::new();
    let mut heat = Vec::new();
    for ((env, strategy), mut rs) in by_group {
        rs.sort_by_key(|r| r.subject);
        let n = rs.len();
        let settled: Vec<usize> = rs.iter().filter_map(|r| settled_at(r)).collect();
        let decisions: usize = rs.iter().map(|r| r.decisions).sum();
        let perimeter: usize = rs.iter().map(|r| r.perimeter_decisions).sum();
        let weighed: usize = rs
            .iter()
            .map(|r| r.explore_decisions + r.exploit_decisions)
            .sum();
        let explore: usize = rs.iter().map(|r| r.explore_decisions).sum();
        let firsts: Vec<f64> = rs
            .iter()
            .filter_map(|r| r.runs.first().map(|x| x.pao))
            .collect();
        let lasts: Vec<f64> = rs
            .iter()
            .filter_map(|r| r.runs.last().map(|x| x.pao))
            .collect();
        let runs_of = |r: &SubjectRecord| {
            r.runs
                .iter()
                .map(|x| (x.walked_cm, x.goal_s - x.start_s))
                .collect::<Vec<_>>()
        };
        let identical = rs.windows(2).all(|w| runs_of(w[0]) == runs_of(w[1]));
        groups.push(GroupStats {
            env: env.clone(),
            strategy: strategy.clone(),
            subjects: n,
            reached_goal: rs.iter().filter(|r| !r.runs.is_empty()).count(),
            mean_runs: mean(&rs.iter().map(|r| r.runs.len() as f64).collect::<Vec<_>>()),
            settled_share: settled.len() as f64 / n.max(1) as f64,
            mean_runs_to_settle: mean(&settled.iter().map(|&s| s as f64).collect::<Vec<_>>()),
            perimeter_share: perimeter as f64 / decisions.max(1) as f64,
            explore_share: explore as f64 / weighed.max(1) as f64,
            first_pao: mean(&firsts),
            last_pao: mean(&lasts),
            repeating_share: rs.iter().filter(|r| repeats(r)).count() as f64 / n.max(1) as f64,
            identical_subjects: identical,
        });
        let max_runs = rs.iter().map(|r| r.runs.len()).max().unwrap_or(0);
        let points = (1..=max_runs)
            .map(|k| {
                let mut xs: Vec<f64> = rs
                    .iter()
                    .filter_map(|r| r.runs.get(k - 1).map(|x| x.pao))
                    .collect();
                xs.sort_by(f64::total_cmp);
                CurvePoint {
                    run: k,
                    n: xs.len(),
                    mean_pao: mean(&xs),
                    sd_pao: sd(&xs),
                    median_pao: quantile(&xs, 0.5),
                    q1_pao: quantile(&xs, 0.25),
                    q3_pao: quantile(&xs, 0.75),
                }
            })
            .collect();
        curves.push(Curve {
            env: env.clone(),
            strategy: strategy.clone(),
            points,
        });
        if let Some(first) = rs.first() {
            let mut v = vec![0.0; first.width * first.height];
            for r in &rs {
                for (i, &c) in r.visits.iter().enumerate() {
                    if let Some(x) = v.get_mut(i) {
                        *x += f64::from(c) / n as f64;
                    }
                }
            }
            heat.push(Heat {
                env,
                strategy,
                width: first.width,
                height: first.height,
                visits: v,
            });
        }
    }
    let claims = claims(&groups);
    Summary {
        subjects: records.len(),
        groups,
        curves,
        heat,
        claims,
    }
}

fn claims(groups: &[GroupStats]) -> Vec<Claim> {
    let all_settled: Vec<f64> = groups
        .iter()
        .map(|g| g.settled_share * g.subjects as f64)
        .collect();
    let subjects: usize = groups.iter().map(|g| g.subjects).sum();
    let settled_share = all_settled.iter().sum::<f64>() / subjects.max(1) as f64;
    let to_settle: Vec<f64> = groups
        .iter()
        .filter(|g| !g.mean_runs_to_settle.is_nan())
        .map(|g| g.mean_runs_to_settle)
        .collect();
    let perimeter = |maze: &str| {
        let gs: Vec<&GroupStats> = groups
            .iter()
            .filter(|g| g.strategy == "gaussian" && g.env.starts_with(maze))
            .collect();
        if gs.is_empty() {
            "–".to_string()
        } else {
            fmt_pct(mean(
                &gs.iter().map(|g| g.perimeter_share).collect::<Vec<_>>(),
            ))
        }
    };
    let det: Vec<&GroupStats> = groups
        .iter()
        .filter(|g| g.strategy == "deterministic")
        .collect();
    let det_text = if det.is_empty() {
        "–".to_string()
    } else {
        let rep = mean(&det.iter().map(|g| g.repeating_share).collect::<Vec<_>>());
        let same = det.iter().all(|g| g.identical_subjects);
        format!(
            "{} of subjects repeat one path from run 2 on; subjects {}",
            fmt_pct(rep),
            if same { "identical" } else { "differ" }
        )
    };
    let random: Vec<&GroupStats> = groups.iter().filter(|g| g.strategy == "random").collect();
    let random_text = if random.is_empty() {
        "–".to_string()
    } else {
        random
            .iter()
            .map(|g| format!("{} {:.0}", g.env, g.first_pao))
            .collect::<Vec<_>>()
            .join(", ")
            + " (mean PAO of run 1)"
    };
    vec![
        Claim {
            claim: "subjects that settle on a stable solution within 4000 s".into(),
            paper: "84 %".into(),
            ours: fmt_pct(settled_share),
        },
        Claim {
            claim: "runs needed to settle (mean)".into(),
            paper: "fewer than 4".into(),
            ours: if to_settle.is_empty() {
                "–".into()
            } else {
                format!("{:.1}", mean(&to_settle))
            },
        },
        Claim {
            claim: "perimeter strategy chosen, gaussian strategy, maze 1".into(),
            paper: "47 %".into(),
            ours: perimeter("maze1"),
        },
        Claim {
            claim: "perimeter strategy chosen, gaussian strategy, maze 2".into(),
            paper: "43 %".into(),
            ours: perimeter("maze2"),
        },
        Claim {
            claim: "deterministic strategy: every run takes the same path".into(),
            paper: "yes".into(),
            ours: det_text,
        },
        Claim {
            claim: "random walk performs alike in all four environments".into(),
            paper: "nearly identical".into(),
            ours: random_text,
        },
    ]
}
