//! The paper's measures, computed from subject records. Each is defined in
//! docs/replication.md; the definitions are repeated on the fields here.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::record::{RunRow, SubjectRecord};
use navigation::Strategy;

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
    /// The paper's reading of "every run leads to the same solution": the
    /// share of subjects whose last run walked the group's most common last
    /// solution (its distance, to the centimetre).
    pub same_solution_share: f64,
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

/// How a figure of ours compares with the paper's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    Reproduced,
    NotReproduced,
    NotComparable,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "not reproduced",
            Verdict::NotComparable => "not comparable",
        }
    }
}

/// One of the paper's claims beside this replication's figure, for one
/// strategy (the figures are never pooled over strategies).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub claim: String,
    pub strategy: String,
    pub paper: String,
    pub ours: String,
    /// The spread over subjects (an interval, quartiles or the range over
    /// environments, as the claim says).
    pub spread: String,
    pub verdict: Verdict,
    /// Why, in one line.
    pub reason: String,
    /// The section of docs/replication.md that defines the measure and the
    /// verdict rule.
    pub doc: String,
}

/// The perimeter share of one strategy in one maze under each reading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PerimeterReadings {
    pub strategy: String,
    /// `maze1` or `maze2` (both goal positions together).
    pub maze: String,
    /// All decisions with a real choice: mean over subjects, and its
    /// quartiles over subjects.
    pub all_choices: Share,
    /// Exploration decisions with a real choice only.
    pub exploration_only: Share,
    /// First runs classified as whole trajectories: the share of subjects
    /// whose first run took the perimeter way at every real choice.
    pub first_runs: Share,
}

/// A share over subjects: the mean of the subjects' shares, its 95 %
/// interval, the quartiles over subjects and how many subjects had one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Share {
    pub mean: f64,
    pub lo95: f64,
    pub hi95: f64,
    pub q1: f64,
    pub q3: f64,
    pub n: usize,
}

/// The settled share of one strategy under other time budgets and other
/// stability rules.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    pub strategy: String,
    /// (budget in s, settled share with the runs that ended by then).
    pub by_budget: Vec<(f64, f64)>,
    /// (minimum length of the stable stretch, settled share).
    pub by_min_runs: Vec<(usize, f64)>,
    /// Settled share when "the same distance" is loosened to "within
    /// 10 % of the last run's distance".
    pub within_10_percent: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub subjects: usize,
    pub groups: Vec<GroupStats>,
    pub curves: Vec<Curve>,
    pub heat: Vec<Heat>,
    pub claims: Vec<Claim>,
    pub perimeter: Vec<PerimeterReadings>,
    pub sensitivity: Vec<Sensitivity>,
    /// The time budget the subjects ran for, s.
    pub time_s: f64,
}

/// A stable solution must last at least this many runs.
pub const STABLE_MIN_RUNS: usize = 3;

pub(crate) fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        f64::NAN
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

pub(crate) fn sd(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        return 0.0;
    }
    let m = mean(xs);
    (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
}

pub(crate) fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// The run at which a subject's stable solution begins, if it settled.
pub fn settled_at(r: &SubjectRecord) -> Option<usize> {
    settled_with(&r.runs, STABLE_MIN_RUNS, 0.0)
}

/// The stability rule with its two knobs: the final stretch of runs whose
/// distance is within `tolerance` (a fraction) of the last run's must be
/// at least `min_runs` long. Returns the stretch's first run (1-based).
pub fn settled_with(runs: &[RunRow], min_runs: usize, tolerance: f64) -> Option<usize> {
    let last = runs.last()?;
    let close = |w: f64| (w - last.walked_cm).abs() <= tolerance * last.walked_cm;
    let mut start = runs.len();
    while start > 0 && close(runs[start - 1].walked_cm) {
        start -= 1;
    }
    (runs.len() - start >= min_runs).then_some(start + 1)
}

fn repeats(r: &SubjectRecord) -> bool {
    let later = r.runs.get(1..).unwrap_or(&[]);
    later.len() >= 2
        && later.windows(2).all(|w| {
            w[0].walked_cm == w[1].walked_cm
                && ((w[0].goal_s - w[0].start_s) - (w[1].goal_s - w[1].start_s)).abs() < 1e-9
        })
}

/// Compute every measure from the records (in any order) of subjects
/// that ran for `time_s` of ACT-R time.
pub fn summarize(records: &[SubjectRecord], time_s: f64) -> Summary {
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
        let same_solution = same_solution_share(&rs);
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
            same_solution_share: same_solution,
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
    let perimeter = perimeter_readings(records);
    let sensitivity = sensitivity(records, time_s);
    let claims = crate::claims::claims(records, &groups, &perimeter, time_s);
    Summary {
        subjects: records.len(),
        groups,
        curves,
        heat,
        claims,
        perimeter,
        sensitivity,
        time_s,
    }
}

/// The strategies of the records, in the order of `Strategy::ALL`, then
/// any others by name.
pub fn strategies_of(records: &[SubjectRecord]) -> Vec<String> {
    let mut names: Vec<String> = Strategy::ALL.iter().map(|s| s.name().to_string()).collect();
    let mut others: Vec<String> = records
        .iter()
        .map(|r| r.strategy.clone())
        .filter(|s| !names.contains(s))
        .collect();
    others.sort();
    others.dedup();
    names.extend(others);
    names.retain(|n| records.iter().any(|r| &r.strategy == n));
    names
}

/// The maze of an environment (`maze1-edge` → `maze1`): the paper gives
/// its perimeter shares per maze.
pub fn maze_of(env: &str) -> &str {
    env.split('-').next().unwrap_or(env)
}

/// A share over subjects from each subject's value.
pub fn share(xs: &[f64]) -> Share {
    let mut sorted: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let m = mean(&sorted);
    let half = if n >= 2 {
        1.96 * sd(&sorted) / (n as f64).sqrt()
    } else {
        f64::NAN
    };
    Share {
        mean: m,
        lo95: (m - half).max(0.0),
        hi95: (m + half).min(1.0),
        q1: quantile(&sorted, 0.25),
        q3: quantile(&sorted, 0.75),
        n,
    }
}

fn perimeter_readings(records: &[SubjectRecord]) -> Vec<PerimeterReadings> {
    let mut mazes: Vec<&str> = records.iter().map(|r| maze_of(&r.env)).collect();
    mazes.sort();
    mazes.dedup();
    let ratio = |a: usize, b: usize| (b > 0).then(|| a as f64 / b as f64);
    let mut out = Vec::new();
    for strategy in strategies_of(records) {
        for &m in &mazes {
            let rs: Vec<&SubjectRecord> = records
                .iter()
                .filter(|r| r.strategy == strategy && maze_of(&r.env) == m)
                .collect();
            if rs.is_empty() {
                continue;
            }
            let of = |f: &dyn Fn(&SubjectRecord) -> Option<f64>| {
                share(&rs.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
            };
            out.push(PerimeterReadings {
                strategy: strategy.clone(),
                maze: m.to_string(),
                all_choices: of(&|r| ratio(r.perimeter_decisions, r.decisions)),
                exploration_only: of(&|r| {
                    ratio(r.explore_perimeter_decisions, r.explore_choice_decisions)
                }),
                first_runs: of(&|r| r.first_run_perimeter.map(|p| f64::from(u8::from(p)))),
            });
        }
    }
    out
}

/// The budgets of the sensitivity table: quarters of the run's time.
fn budgets(time_s: f64) -> Vec<f64> {
    [0.25, 0.5, 0.75, 1.0].iter().map(|f| f * time_s).collect()
}

fn sensitivity(records: &[SubjectRecord], time_s: f64) -> Vec<Sensitivity> {
    strategies_of(records)
        .into_iter()
        .map(|strategy| {
            let rs: Vec<&SubjectRecord> =
                records.iter().filter(|r| r.strategy == strategy).collect();
            let n = rs.len().max(1) as f64;
            let settled = |f: &dyn Fn(&SubjectRecord) -> Option<usize>| {
                rs.iter().filter(|r| f(r).is_some()).count() as f64 / n
            };
            Sensitivity {
                by_budget: budgets(time_s)
                    .into_iter()
                    .map(|b| {
                        let share = settled(&|r| {
                            let k = r.runs.iter().take_while(|x| x.goal_s <= b + 1e-9).count();
                            settled_with(&r.runs[..k], STABLE_MIN_RUNS, 0.0)
                        });
                        (b, share)
                    })
                    .collect(),
                by_min_runs: [2, 3, 4, 5]
                    .into_iter()
                    .map(|k| (k, settled(&|r| settled_with(&r.runs, k, 0.0))))
                    .collect(),
                within_10_percent: settled(&|r| settled_with(&r.runs, STABLE_MIN_RUNS, 0.1)),
                strategy,
            }
        })
        .collect()
}

/// The share of subjects whose last run walked the most common last
/// distance of the group (rounded to the centimetre; subjects that never
/// reached the goal count as other solutions).
fn same_solution_share(rs: &[&SubjectRecord]) -> f64 {
    let lasts: Vec<i64> = rs
        .iter()
        .filter_map(|r| r.runs.last().map(|x| x.walked_cm.round() as i64))
        .collect();
    let mut counts: std::collections::BTreeMap<i64, usize> = Default::default();
    for d in &lasts {
        *counts.entry(*d).or_default() += 1;
    }
    let most = counts.values().copied().max().unwrap_or(0);
    most as f64 / rs.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic subject (a test fixture, not a simulation result): runs
    /// of the given distances, each 100 s long.
    fn subject(strategy: &str, i: usize, walked: &[f64]) -> SubjectRecord {
        let runs = walked
            .iter()
            .enumerate()
            .map(|(k, &w)| RunRow {
                run: k + 1,
                start_s: k as f64 * 100.0,
                goal_s: (k + 1) as f64 * 100.0,
                walked_cm: w,
                shortest_cm: 100.0,
                pao: w - 100.0,
            })
            .collect();
        SubjectRecord {
            env: "maze1-edge".into(),
            strategy: strategy.into(),
            subject: i,
            seed: i as u64,
            runs,
            decisions: 10,
            perimeter_decisions: 2 * i,
            explore_decisions: 4,
            exploit_decisions: 6,
            explore_choice_decisions: 4,
            explore_perimeter_decisions: i,
            first_run_perimeter: Some(i == 0),
            visits: vec![],
            width: 0,
            height: 0,
            firings: 0,
        }
    }

    #[test]
    fn the_same_solution_is_the_last_run_whatever_the_exploration() {
        // Exploration differs, the last runs agree for three of four.
        let a = subject("deterministic", 0, &[900.0, 400.0, 300.0]);
        let b = subject("deterministic", 1, &[700.0, 500.0, 600.0, 300.0]);
        let c = subject("deterministic", 2, &[800.0, 300.0]);
        let d = subject("deterministic", 3, &[800.0, 350.0]);
        let share = same_solution_share(&[&a, &b, &c, &d]);
        assert!((share - 0.75).abs() < 1e-12, "{share}");
        // A subject that never reached the goal is no shared solution.
        let none = subject("deterministic", 4, &[]);
        let share = same_solution_share(&[&a, &c, &none]);
        assert!((share - 2.0 / 3.0).abs() < 1e-12, "{share}");
    }

    #[test]
    fn the_stability_rule_and_its_knobs() {
        let r = subject("gaussian", 0, &[500.0, 300.0, 200.0, 200.0, 200.0]);
        assert_eq!(settled_at(&r), Some(3));
        assert_eq!(settled_with(&r.runs, 4, 0.0), None);
        assert_eq!(settled_with(&r.runs[..4], 3, 0.0), None);
        // 300 is within 50 % of 200, 500 is not.
        assert_eq!(settled_with(&r.runs, 3, 0.5), Some(2));
    }

    #[test]
    fn perimeter_readings_and_sensitivity_per_strategy() {
        let records = vec![
            subject("gaussian", 0, &[500.0, 200.0, 200.0, 200.0]),
            subject("gaussian", 1, &[500.0, 300.0, 200.0, 200.0, 200.0]),
            subject("random", 0, &[500.0, 400.0, 300.0, 200.0]),
        ];
        let s = summarize(&records, 500.0);
        let g = s
            .perimeter
            .iter()
            .find(|p| p.strategy == "gaussian" && p.maze == "maze1")
            .unwrap();
        // Subjects' shares 0/10 and 2/10; 0/4 and 1/4; first runs yes, no.
        assert!((g.all_choices.mean - 0.1).abs() < 1e-12);
        assert!((g.exploration_only.mean - 0.125).abs() < 1e-12);
        assert!((g.first_runs.mean - 0.5).abs() < 1e-12);
        assert_eq!(g.all_choices.n, 2);
        let gs = s
            .sensitivity
            .iter()
            .find(|x| x.strategy == "gaussian")
            .unwrap();
        // Budgets 125, 250, 375, 500 s: runs end at 100, 200, …
        let by: Vec<f64> = gs.by_budget.iter().map(|b| b.1).collect();
        assert_eq!(by, vec![0.0, 0.0, 0.0, 1.0]);
        assert_eq!(gs.by_min_runs[0], (2, 1.0));
        assert_eq!(gs.by_min_runs[2], (4, 0.0));
        let rs = s
            .sensitivity
            .iter()
            .find(|x| x.strategy == "random")
            .unwrap();
        assert_eq!(rs.by_budget[3].1, 0.0, "the random subject never settled");
        // Claims are per strategy, in Strategy::ALL's order.
        let strategies: Vec<&str> = s
            .claims
            .iter()
            .filter(|c| c.paper == "84 %")
            .map(|c| c.strategy.as_str())
            .collect();
        assert_eq!(strategies, vec!["random", "gaussian"]);
        assert!(s
            .claims
            .iter()
            .all(|c| c.verdict == Verdict::NotComparable || c.doc == "perimeter-share"));
    }
}
