//! The report folder of `cognav replicate`:
//!
//! * `index.html` — one self-contained page (inline CSS and SVG, no
//!   script, no external resources): what was run, the paper's claims
//!   beside ours, the per-group measures, the learning curves, the
//!   strategy shares, heat maps of where the subjects walked, and the fit
//!   to human data when given;
//! * each plot also as its own file: `curve-ENV.svg`, `shares.svg`,
//!   `heat-ENV-STRATEGY.svg`;
//! * `runs.csv` — one row per completed run (columns in [`RUNS_HEADER`]);
//! * `summary.json` — `{"meta": …, "summary": …, "human": …}`: the
//!   [`ReportMeta`], the [`Summary`] (NaN written as `null`), and the human
//!   data with their fits (`null` without).
//!
//! Every file is written to a temporary name and renamed, so a crash never
//! leaves half a file; the same inputs give byte-identical files (no
//! dates, fixed float formats, sorted rows).

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

use maze::{Cell, Maze};
use serde::Serialize;

use crate::human::{HumanData, HumanFit};
use crate::measures::{Curve, GroupStats, Heat, Summary};
use crate::record::SubjectRecord;

/// Facts about the replication shown in the report.
#[derive(Clone, Debug, Default, Serialize)]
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
    #[error("cannot encode {path}: {source}")]
    Json {
        path: String,
        source: serde_json::Error,
    },
}

/// The header of `runs.csv`.
pub const RUNS_HEADER: &str =
    "env,strategy,subject,seed,run,start_s,goal_s,walked_cm,shortest_cm,pao";

/// Learning curves show at most this many consecutive solutions…
pub const MAX_RUNS_PLOTTED: usize = 12;
/// …and only runs that at least this many subjects completed (or all of
/// the group's subjects, when it has fewer).
pub const MIN_SUBJECTS_PLOTTED: usize = 5;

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
    std::fs::create_dir_all(out).map_err(|source| ReportError::Io {
        path: out.display().to_string(),
        source,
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
    let mut files = Vec::new();
    let mut plots = Plots::default();
    for env in envs(summary) {
        let svg = curve_svg(&env, summary, human.map(|h| h.0));
        let name = format!("curve-{}.svg", file_part(&env));
        plots.curves.push((env.clone(), name.clone(), svg.clone()));
        files.push((name, svg));
    }
    if !summary.groups.is_empty() {
        let svg = shares_svg(summary);
        plots.shares = Some(svg.clone());
        files.push(("shares.svg".into(), svg));
    }
    for heat in sorted_heat(summary) {
        let maze = mazes.iter().find(|(n, _)| *n == heat.env).map(|(_, m)| m);
        let svg = heat_svg(heat, maze);
        let name = format!(
            "heat-{}-{}.svg",
            file_part(&heat.env),
            file_part(&heat.strategy)
        );
        plots.heat.push((
            heat.env.clone(),
            heat.strategy.clone(),
            name.clone(),
            svg.clone(),
        ));
        files.push((name, svg));
    }
    files.push(("runs.csv".into(), runs_csv(records)));
    files.push(("summary.json".into(), summary_json(summary, human, meta)?));
    files.push((
        "index.html".into(),
        index_html(summary, human.map(|h| h.1), meta, &plots),
    ));
    Ok(files)
}

/// Write a file under a temporary name in the same folder, then rename it.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    use std::io::Write;
    let io = |source| ReportError::Io {
        path: path.display().to_string(),
        source,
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
        .map_err(|source| ReportError::Json {
            path: "summary.json".into(),
            source,
        })
}

/// The paper's claims beside this replication's figures, as an aligned
/// plain-text table for the terminal.
pub fn claims_table(summary: &Summary) -> String {
    let head = ["claim", "paper", "cognav"];
    let rows: Vec<[&str; 3]> = summary
        .claims
        .iter()
        .map(|c| [c.claim.as_str(), c.paper.as_str(), c.ours.as_str()])
        .collect();
    let width = |i: usize| {
        rows.iter()
            .map(|r| r[i].chars().count())
            .chain([head[i].chars().count()])
            .max()
            .unwrap_or(0)
    };
    let w = [width(0), width(1), width(2)];
    let line = |r: [&str; 3]| {
        let mut s = String::new();
        for (i, cell) in r.iter().enumerate() {
            s.push_str(cell);
            if i < 2 {
                let pad = w[i] - cell.chars().count() + 2;
                s.push_str(&" ".repeat(pad));
            }
        }
        s.trim_end().to_string() + "\n"
    };
    let mut out = line(head);
    out.push_str(&format!(
        "{}  {}  {}\n",
        "-".repeat(w[0]),
        "-".repeat(w[1]),
        "-".repeat(w[2])
    ));
    for r in rows {
        out.push_str(&line(r));
    }
    out
}

// ---------------------------------------------------------------------
// Helpers.

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn file_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A number with `prec` decimals, "–" when not a number.
fn num(x: f64, prec: usize) -> String {
    if x.is_finite() {
        let s = format!("{x:.prec$}");
        // No "-0.0".
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    } else {
        "–".into()
    }
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{} %", num(x * 100.0, 0))
    } else {
        "–".into()
    }
}

const KNOWN_STRATEGIES: [&str; 3] = ["deterministic", "random", "gaussian"];
const PALETTE: [&str; 6] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
];

/// The strategies of the summary: the paper's three first, in its order,
/// then any others alphabetically.
fn strategies(summary: &Summary) -> Vec<String> {
    let all: BTreeSet<&str> = summary
        .groups
        .iter()
        .map(|g| g.strategy.as_str())
        .chain(summary.curves.iter().map(|c| c.strategy.as_str()))
        .collect();
    let mut out: Vec<String> = KNOWN_STRATEGIES
        .iter()
        .filter(|s| all.contains(**s))
        .map(|s| s.to_string())
        .collect();
    out.extend(
        all.iter()
            .filter(|s| !KNOWN_STRATEGIES.contains(s))
            .map(|s| s.to_string()),
    );
    out
}

fn strategy_color(summary: &Summary, strategy: &str) -> &'static str {
    let i = strategies(summary)
        .iter()
        .position(|s| s == strategy)
        .unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

/// The environments of the summary: the paper's four first, then others.
fn envs(summary: &Summary) -> Vec<String> {
    let all: BTreeSet<&str> = summary
        .groups
        .iter()
        .map(|g| g.env.as_str())
        .chain(summary.curves.iter().map(|c| c.env.as_str()))
        .collect();
    let mut out: Vec<String> = maze::ENVIRONMENTS
        .iter()
        .filter(|s| all.contains(**s))
        .map(|s| s.to_string())
        .collect();
    out.extend(
        all.iter()
            .filter(|s| !maze::ENVIRONMENTS.contains(s))
            .map(|s| s.to_string()),
    );
    out
}

fn order_key(summary: &Summary, env: &str, strategy: &str) -> (usize, usize) {
    let e = envs(summary)
        .iter()
        .position(|x| x == env)
        .unwrap_or(usize::MAX);
    let s = strategies(summary)
        .iter()
        .position(|x| x == strategy)
        .unwrap_or(usize::MAX);
    (e, s)
}

fn sorted_groups(summary: &Summary) -> Vec<&GroupStats> {
    let mut gs: Vec<&GroupStats> = summary.groups.iter().collect();
    gs.sort_by_key(|g| order_key(summary, &g.env, &g.strategy));
    gs
}

fn sorted_heat(summary: &Summary) -> Vec<&Heat> {
    let mut hs: Vec<&Heat> = summary.heat.iter().collect();
    hs.sort_by_key(|h| order_key(summary, &h.env, &h.strategy));
    hs
}

/// A round axis maximum and tick step for values up to `v`.
fn nice_axis(v: f64) -> (f64, f64) {
    if !(v.is_finite() && v > 0.0) {
        return (10.0, 2.0);
    }
    let raw = v / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    ((v / step).ceil().max(1.0) * step, step)
}

fn svg_open(s: &mut String, w: f64, h: f64, title: &str) {
    let _ = writeln!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif">"##
    );
    let _ = writeln!(s, "<title>{}</title>", esc(title));
    let _ = writeln!(
        s,
        r##"<rect x="0" y="0" width="{w:.0}" height="{h:.0}" fill="#ffffff"/>"##
    );
    let _ = writeln!(
        s,
        r##"<text x="12" y="22" font-size="15" font-weight="bold" fill="#222">{}</text>"##,
        esc(title)
    );
}

// ---------------------------------------------------------------------
// Learning curves.

/// The points of a curve that are plotted: at least
/// [`MIN_SUBJECTS_PLOTTED`] subjects (or all that reached the goal).
fn plotted_runs(curve: &Curve) -> usize {
    let first_n = curve.points.first().map_or(0, |p| p.n);
    let min_n = MIN_SUBJECTS_PLOTTED.min(first_n).max(1);
    curve
        .points
        .iter()
        .filter(|p| p.n >= min_n && p.run <= MAX_RUNS_PLOTTED)
        .map(|p| p.run)
        .max()
        .unwrap_or(0)
}

/// The learning curves of one environment: a line per strategy (mean PAO
/// by run index) with its interquartile band, the human curve dashed.
pub fn curve_svg(env: &str, summary: &Summary, human: Option<&HumanData>) -> String {
    let mut curves: Vec<&Curve> = summary.curves.iter().filter(|c| c.env == env).collect();
    curves.sort_by_key(|c| order_key(summary, &c.env, &c.strategy));
    let human_curve: Vec<(usize, f64)> = human
        .and_then(|h| h.curve(env))
        .map(|c| {
            c.iter()
                .copied()
                .filter(|&(r, _)| r <= MAX_RUNS_PLOTTED)
                .collect()
        })
        .unwrap_or_default();
    let k = curves
        .iter()
        .map(|c| plotted_runs(c))
        .chain(human_curve.iter().map(|&(r, _)| r))
        .max()
        .unwrap_or(0)
        .max(1);
    let mut ymax: f64 = 0.0;
    for c in &curves {
        for p in c.points.iter().filter(|p| p.run <= plotted_runs(c)) {
            for v in [p.mean_pao, p.q3_pao] {
                if v.is_finite() {
                    ymax = ymax.max(v);
                }
            }
        }
    }
    for &(_, v) in &human_curve {
        ymax = ymax.max(v);
    }
    let (ytop, ystep) = nice_axis(ymax);
    let (w, h) = (640.0, 360.0);
    let (l, r, t, b) = (62.0, 170.0, 40.0, 48.0);
    let (pw, ph) = (w - l - r, h - t - b);
    let x = |run: f64| {
        if k <= 1 {
            l + pw / 2.0
        } else {
            l + (run - 1.0) / (k as f64 - 1.0) * pw
        }
    };
    let y = |v: f64| t + ph - (v.max(0.0).min(ytop) / ytop) * ph;
    let mut s = String::new();
    svg_open(&mut s, w, h, &format!("{env}: learning curves"));
    // Grid and y axis.
    let mut v = 0.0;
    while v <= ytop + 1e-9 {
        let yy = y(v);
        let _ = writeln!(
            s,
            r##"<line x1="{l:.1}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#e4e4e4" stroke-width="1"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#333" text-anchor="end">{}</text>"##,
            l + pw,
            l - 6.0,
            yy + 4.0,
            num(v, if ystep < 1.0 { 1 } else { 0 })
        );
        v += ystep;
    }
    for run in 1..=k {
        let xx = x(run as f64);
        let _ = writeln!(
            s,
            r##"<line x1="{xx:.1}" y1="{:.1}" x2="{xx:.1}" y2="{:.1}" stroke="#333" stroke-width="1"/><text x="{xx:.1}" y="{:.1}" font-size="11" fill="#333" text-anchor="middle">{run}</text>"##,
            t + ph,
            t + ph + 4.0,
            t + ph + 17.0
        );
    }
    let _ = writeln!(
        s,
        r##"<rect x="{l:.1}" y="{t:.1}" width="{pw:.1}" height="{ph:.1}" fill="none" stroke="#333" stroke-width="1"/>"##
    );
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="12" fill="#222" text-anchor="middle">consecutive solution (run)</text>"##,
        l + pw / 2.0,
        h - 10.0
    );
    let _ = writeln!(
        s,
        r##"<text x="16" y="{:.1}" font-size="12" fill="#222" text-anchor="middle" transform="rotate(-90 16 {:.1})">PAO (%)</text>"##,
        t + ph / 2.0,
        t + ph / 2.0
    );
    // Bands, then lines on top.
    for c in &curves {
        let col = strategy_color(summary, &c.strategy);
        let pts: Vec<_> = c
            .points
            .iter()
            .filter(|p| p.run <= plotted_runs(c) && p.q1_pao.is_finite() && p.q3_pao.is_finite())
            .collect();
        if pts.len() >= 2 {
            let mut d = String::new();
            for p in &pts {
                let _ = write!(d, "{:.1},{:.1} ", x(p.run as f64), y(p.q3_pao));
            }
            for p in pts.iter().rev() {
                let _ = write!(d, "{:.1},{:.1} ", x(p.run as f64), y(p.q1_pao));
            }
            let _ = writeln!(
                s,
                r##"<polygon points="{}" fill="{col}" fill-opacity="0.15" stroke="none"/>"##,
                d.trim_end()
            );
        }
    }
    for c in &curves {
        let col = strategy_color(summary, &c.strategy);
        let pts: Vec<_> = c
            .points
            .iter()
            .filter(|p| p.run <= plotted_runs(c) && p.mean_pao.is_finite())
            .collect();
        let d: Vec<String> = pts
            .iter()
            .map(|p| format!("{:.1},{:.1}", x(p.run as f64), y(p.mean_pao)))
            .collect();
        if d.len() >= 2 {
            let _ = writeln!(
                s,
                r##"<polyline points="{}" fill="none" stroke="{col}" stroke-width="2.2"/>"##,
                d.join(" ")
            );
        }
        for p in &pts {
            let _ = writeln!(
                s,
                r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{col}"><title>{} run {}: mean PAO {} (n = {})</title></circle>"##,
                x(p.run as f64),
                y(p.mean_pao),
                esc(&c.strategy),
                p.run,
                num(p.mean_pao, 1),
                p.n
            );
        }
    }
    if !human_curve.is_empty() {
        let d: Vec<String> = human_curve
            .iter()
            .map(|&(r, v)| format!("{:.1},{:.1}", x(r as f64), y(v)))
            .collect();
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#111" stroke-width="2" stroke-dasharray="6 4"/>"##,
            d.join(" ")
        );
        for &(r, v) in &human_curve {
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="6" height="6" fill="#111"/>"##,
                x(r as f64) - 3.0,
                y(v) - 3.0
            );
        }
    }
    if curves.is_empty() && human_curve.is_empty() {
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="13" fill="#777" text-anchor="middle">no completed runs</text>"##,
            l + pw / 2.0,
            t + ph / 2.0
        );
    }
    // Legend.
    let lx = l + pw + 16.0;
    let mut ly = t + 10.0;
    for c in &curves {
        let col = strategy_color(summary, &c.strategy);
        let _ = writeln!(
            s,
            r##"<rect x="{lx:.1}" y="{:.1}" width="26" height="12" fill="{col}" fill-opacity="0.15"/><line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{col}" stroke-width="2.2"/><text x="{:.1}" y="{:.1}" font-size="12" fill="#222">{}</text>"##,
            ly - 6.0,
            lx + 26.0,
            lx + 32.0,
            ly + 4.0,
            esc(&c.strategy)
        );
        ly += 20.0;
    }
    if !human_curve.is_empty() {
        let _ = writeln!(
            s,
            r##"<line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="#111" stroke-width="2" stroke-dasharray="6 4"/><text x="{:.1}" y="{:.1}" font-size="12" fill="#222">human (supplied)</text>"##,
            lx + 26.0,
            lx + 32.0,
            ly + 4.0
        );
        ly += 20.0;
    }
    let _ = writeln!(
        s,
        r##"<text x="{lx:.1}" y="{:.1}" font-size="10" fill="#555">line: mean PAO</text><text x="{lx:.1}" y="{:.1}" font-size="10" fill="#555">band: quartiles (25–75 %)</text>"##,
        ly + 10.0,
        ly + 24.0
    );
    s.push_str("</svg>\n");
    s
}

// ---------------------------------------------------------------------
// Strategy shares.

/// The paper's perimeter share for the gaussian strategy in a maze.
fn paper_perimeter(env: &str) -> Option<f64> {
    if env.starts_with("maze1") {
        Some(0.47)
    } else if env.starts_with("maze2") {
        Some(0.43)
    } else {
        None
    }
}

/// Bars of the perimeter share and the explore share per environment and
/// strategy, with the paper's figures for the gaussian strategy.
pub fn shares_svg(summary: &Summary) -> String {
    let envs = envs(summary);
    let strategies = strategies(summary);
    let (bar, pair_gap, strat_gap, env_gap) = (14.0, 3.0, 12.0, 34.0);
    let strat_w = 2.0 * bar + pair_gap;
    let env_w = strategies.len() as f64 * strat_w + (strategies.len() as f64 - 1.0) * strat_gap;
    let (l, r, t, b) = (56.0, 20.0, 40.0, 136.0);
    let pw = envs.len() as f64 * env_w + (envs.len() as f64 + 1.0) * env_gap;
    let ph = 240.0;
    let (w, h) = ((l + pw + r).max(340.0), t + ph + b);
    let y = |v: f64| t + ph - v.clamp(0.0, 1.0) * ph;
    let mut s = String::new();
    svg_open(&mut s, w, h, "strategy shares");
    for i in 0..=5 {
        let v = i as f64 * 0.2;
        let _ = writeln!(
            s,
            r##"<line x1="{l:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#e4e4e4"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#333" text-anchor="end">{}</text>"##,
            y(v),
            l + pw,
            y(v),
            l - 6.0,
            y(v) + 4.0,
            i * 20
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="14" y="{:.1}" font-size="12" fill="#222" text-anchor="middle" transform="rotate(-90 14 {:.1})">share of decisions (%)</text>"##,
        t + ph / 2.0,
        t + ph / 2.0
    );
    for (ei, env) in envs.iter().enumerate() {
        let ex = l + env_gap + ei as f64 * (env_w + env_gap);
        for (si, strategy) in strategies.iter().enumerate() {
            let Some(g) = summary
                .groups
                .iter()
                .find(|g| &g.env == env && &g.strategy == strategy)
            else {
                continue;
            };
            let col = strategy_color(summary, strategy);
            let sx = ex + si as f64 * (strat_w + strat_gap);
            for (bi, (v, opacity, what)) in [
                (g.perimeter_share, "1", "perimeter"),
                (g.explore_share, "0.4", "explore"),
            ]
            .into_iter()
            .enumerate()
            {
                let bx = sx + bi as f64 * (bar + pair_gap);
                let v = if v.is_finite() { v } else { 0.0 };
                let _ = writeln!(
                    s,
                    r##"<rect x="{bx:.1}" y="{:.1}" width="{bar:.1}" height="{:.1}" fill="{col}" fill-opacity="{opacity}" stroke="{col}" stroke-width="1"><title>{} {}: {what} share {}</title></rect><text x="{:.1}" y="{:.1}" font-size="8" fill="#333" text-anchor="middle">{}</text>"##,
                    y(v),
                    t + ph - y(v),
                    esc(env),
                    esc(strategy),
                    pct(v),
                    bx + bar / 2.0,
                    y(v) - 3.0,
                    num(v * 100.0, 0)
                );
            }
            if strategy == "gaussian" {
                if let Some(p) = paper_perimeter(env) {
                    let _ = writeln!(
                        s,
                        r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#111" stroke-width="2" stroke-dasharray="3 2"/>"##,
                        sx - 3.0,
                        y(p),
                        sx + bar + 3.0,
                        y(p)
                    );
                }
            }
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" font-size="10" fill="#333" text-anchor="end" transform="rotate(-45 {:.1} {:.1})">{}</text>"##,
                sx + strat_w / 2.0,
                t + ph + 12.0,
                sx + strat_w / 2.0,
                t + ph + 12.0,
                esc(strategy)
            );
        }
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="12" font-weight="bold" fill="#222" text-anchor="middle">{}</text>"##,
            ex + env_w / 2.0,
            t + ph + 64.0,
            esc(env)
        );
    }
    let _ = writeln!(
        s,
        r##"<line x1="{l:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#333"/>"##,
        t + ph,
        l + pw,
        t + ph
    );
    // Legend.
    let mut ly = t + ph + 86.0;
    for (swatch, label) in [
        (
            r##"<rect x="X" y="Y" width="14" height="10" fill="#777" stroke="#777"/>"##,
            "perimeter share (of junction decisions)",
        ),
        (
            r##"<rect x="X" y="Y" width="14" height="10" fill="#777" fill-opacity="0.4" stroke="#777"/>"##,
            "explore share (of weighed decisions)",
        ),
        (
            r##"<line x1="X" y1="M" x2="E" y2="M" stroke="#111" stroke-width="2" stroke-dasharray="3 2"/>"##,
            "paper's perimeter share (gaussian)",
        ),
    ] {
        let swatch = swatch
            .replace('X', &format!("{l:.1}"))
            .replace('Y', &format!("{:.1}", ly - 9.0))
            .replace('M', &format!("{:.1}", ly - 4.0))
            .replace('E', &format!("{:.1}", l + 14.0));
        let _ = writeln!(
            s,
            r##"{swatch}<text x="{:.1}" y="{ly:.1}" font-size="11" fill="#222">{}</text>"##,
            l + 20.0,
            esc(label)
        );
        ly += 16.0;
    }
    s.push_str("</svg>\n");
    s
}

// ---------------------------------------------------------------------
// Heat maps.

const RAMP: [(f64, [f64; 3]); 5] = [
    (0.0, [255.0, 255.0, 204.0]),
    (0.25, [254.0, 217.0, 118.0]),
    (0.5, [253.0, 141.0, 60.0]),
    (0.75, [227.0, 26.0, 28.0]),
    (1.0, [128.0, 0.0, 38.0]),
];

/// The colour of a share `t` of the scale's maximum (0 = unvisited: white).
fn heat_color(t: f64) -> String {
    if !(t.is_finite() && t > 0.0) {
        return "#ffffff".into();
    }
    let t = t.min(1.0);
    let i = RAMP
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(RAMP.len() - 2);
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    let f = (t - a.0) / (b.0 - a.0);
    let c: Vec<u8> = (0..3)
        .map(|k| (a.1[k] + (b.1[k] - a.1[k]) * f).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The walls of a maze as one SVG path, `cp` px per cell, merged into runs
/// along each grid line (as [`maze::draw::svg`] draws them).
fn walls_path(maze: &Maze, cp: f64) -> String {
    let mut d = String::new();
    for run in maze::draw::wall_runs(maze) {
        let ((x0, y0), (x1, y1)) = (run.from, run.to);
        let (x0, y0, x1, y1) = (
            x0 as f64 * cp,
            y0 as f64 * cp,
            x1 as f64 * cp,
            y1 as f64 * cp,
        );
        let _ = if run.horizontal() {
            write!(d, "M{x0:.1} {y0:.1}H{x1:.1}")
        } else {
            write!(d, "M{x0:.1} {y0:.1}V{y1:.1}")
        };
    }
    d
}

/// Where the subjects of one environment and strategy walked: each cell
/// shaded by its mean visits per subject (own scale per map, legend at
/// the right), the maze's walls over it, start and goal marked.
pub fn heat_svg(heat: &Heat, maze: Option<&Maze>) -> String {
    let maze = maze.filter(|m| m.width() == heat.width && m.height() == heat.height);
    let cp = 32.0;
    let (mw, mh) = (heat.width as f64 * cp, heat.height as f64 * cp);
    let (l, t) = (16.0, 54.0);
    let (w, h) = (l + mw + 100.0, t + mh + 20.0);
    let vmax = heat
        .visits
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let mut s = String::new();
    svg_open(
        &mut s,
        w.max(260.0),
        h,
        &format!("{} · {}", heat.env, heat.strategy),
    );
    let _ = writeln!(
        s,
        r##"<text x="12" y="40" font-size="11" fill="#555">mean visits per subject and cell (all runs)</text>"##
    );
    let _ = writeln!(s, r#"<g transform="translate({l:.1},{t:.1})">"#);
    for row in 0..heat.height {
        for col in 0..heat.width {
            let v = heat
                .visits
                .get(row * heat.width + col)
                .copied()
                .unwrap_or(0.0);
            let solid = maze.is_some_and(|m| m.open_count(Cell::new(col, row)) == 0);
            let fill = if solid {
                "#1b1b1b".to_string()
            } else {
                heat_color(if vmax > 0.0 { v / vmax } else { 0.0 })
            };
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="{cp:.1}" height="{cp:.1}" fill="{fill}"><title>({col},{row}): {}</title></rect>"##,
                col as f64 * cp,
                row as f64 * cp,
                num(v, 2)
            );
        }
    }
    // Faint grid.
    let mut d = String::new();
    for col in 1..heat.width {
        let _ = write!(d, "M{:.1} 0V{mh:.1}", col as f64 * cp);
    }
    for row in 1..heat.height {
        let _ = write!(d, "M0 {:.1}H{mw:.1}", row as f64 * cp);
    }
    let _ = writeln!(
        s,
        r##"<path stroke="#d0d0d0" stroke-width="0.5" fill="none" d="{d}"/>"##
    );
    match maze {
        Some(m) => {
            let _ = writeln!(
                s,
                r##"<path stroke="#222" stroke-width="3" stroke-linecap="square" fill="none" d="{}"/>"##,
                walls_path(m, cp)
            );
            for (cell, label, col) in [(m.start(), "S", "#111"), (m.goal(), "G", "#1f5fd6")] {
                let (cx, cy) = ((cell.col as f64 + 0.5) * cp, (cell.row as f64 + 0.5) * cp);
                let _ = writeln!(
                    s,
                    r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="{:.1}" fill="#ffffff" stroke="{col}" stroke-width="2"/><text x="{cx:.1}" y="{:.1}" font-size="13" font-weight="bold" fill="{col}" text-anchor="middle">{label}</text>"##,
                    cp * 0.3,
                    cy + 4.5
                );
            }
        }
        None => {
            let _ = writeln!(
                s,
                r##"<rect x="0" y="0" width="{mw:.1}" height="{mh:.1}" fill="none" stroke="#222" stroke-width="2"/>"##
            );
        }
    }
    s.push_str("</g>\n");
    // Colour scale.
    let (sx, sy, sh) = (l + mw + 22.0, t, mh.min(200.0));
    let steps = 20;
    for i in 0..steps {
        let f = (i as f64 + 0.5) / steps as f64;
        let _ = writeln!(
            s,
            r##"<rect x="{sx:.1}" y="{:.1}" width="14" height="{:.1}" fill="{}"/>"##,
            sy + sh - (i + 1) as f64 * sh / steps as f64,
            sh / steps as f64 + 0.3,
            heat_color(f)
        );
    }
    let _ = writeln!(
        s,
        r##"<rect x="{sx:.1}" y="{sy:.1}" width="14" height="{sh:.1}" fill="none" stroke="#555" stroke-width="0.8"/>"##
    );
    for (f, v) in [(0.0, 0.0), (0.5, vmax / 2.0), (1.0, vmax)] {
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="10" fill="#333">{}</text>"##,
            sx + 18.0,
            sy + sh - f * sh + 3.5,
            num(v, 1)
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{sx:.1}" y="{:.1}" font-size="10" fill="#555">visits</text>"##,
        sy + sh + 14.0
    );
    s.push_str("</svg>\n");
    s
}

// ---------------------------------------------------------------------
// The page.

#[derive(Default)]
struct Plots {
    /// (env, file name, svg)
    curves: Vec<(String, String, String)>,
    shares: Option<String>,
    /// (env, strategy, file name, svg)
    heat: Vec<(String, String, String, String)>,
}

const CSS: &str = "body{font-family:sans-serif;max-width:1200px;margin:1.5em auto;padding:0 1em;color:#222;line-height:1.4}\
h1{font-size:1.6em}h2{margin-top:1.8em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}\
th,td{border:1px solid #ccc;padding:.25em .6em;text-align:left}\
td.n{text-align:right;font-variant-numeric:tabular-nums}th{background:#f2f2f2}\
figure{display:inline-block;margin:.5em 1em .5em 0;vertical-align:top}\
figcaption{font-size:.85em;color:#555;max-width:640px}\
.note{background:#fff8e0;border-left:4px solid #e0b000;padding:.4em .8em}\
.grid{display:flex;flex-wrap:wrap}code{background:#f4f4f4;padding:0 .2em}";

fn index_html(
    summary: &Summary,
    fits: Option<&[HumanFit]>,
    meta: &ReportMeta,
    plots: &Plots,
) -> String {
    let mut s = String::new();
    s.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    s.push_str("<title>cognav replication report</title>\n");
    let _ = writeln!(s, "<style>{CSS}</style>\n</head>\n<body>");
    s.push_str("<h1>cognav replication report</h1>\n");
    let _ = writeln!(
        s,
        "<p>The evaluation of the paper (a cognitive robot in ACT-R exploring the four environments of Buechner et al. 2009 with three strategies), replicated in simulation: \
         {} subjects in {} groups ({} per environment and strategy), each for {} s of ACT-R time; base seed {}; {} threads, {} s of wall-clock time. \
         The measures are defined in <code>docs/replication.md</code>.</p>",
        summary.subjects,
        summary.groups.len(),
        meta.subjects_per_group,
        num(meta.time_s, 0),
        meta.base_seed,
        meta.threads,
        num(meta.elapsed_s, 1)
    );
    // Claims.
    s.push_str("<h2>The paper's claims</h2>\n<table>\n<tr><th>claim</th><th>paper</th><th>cognav</th></tr>\n");
    for c in &summary.claims {
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&c.claim),
            esc(&c.paper),
            esc(&c.ours)
        );
    }
    s.push_str("</table>\n");
    // Groups.
    s.push_str("<h2>Per environment and strategy</h2>\n<table>\n<tr><th>environment</th><th>strategy</th><th>subjects</th><th>reached goal</th><th>mean runs</th><th>settled</th><th>runs to settle</th><th>perimeter share</th><th>explore share</th><th>PAO run 1</th><th>PAO last run</th><th>repeating</th><th>subjects identical</th></tr>\n");
    for g in sorted_groups(summary) {
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td></tr>",
            esc(&g.env),
            esc(&g.strategy),
            g.subjects,
            g.reached_goal,
            num(g.mean_runs, 1),
            pct(g.settled_share),
            num(g.mean_runs_to_settle, 1),
            pct(g.perimeter_share),
            pct(g.explore_share),
            num(g.first_pao, 1),
            num(g.last_pao, 1),
            pct(g.repeating_share),
            if g.identical_subjects { "yes" } else { "no" }
        );
    }
    s.push_str("</table>\n");
    // Curves.
    s.push_str("<h2>Learning curves</h2>\n<div class=\"grid\">\n");
    for (env, file, svg) in &plots.curves {
        let _ = writeln!(
            s,
            "<figure>\n{svg}<figcaption>{}: PAO of each consecutive solution. Line: mean over the subjects that completed that many runs; shaded band: quartiles (25th to 75th percentile). Runs shown up to {MAX_RUNS_PLOTTED}, and only while at least {MIN_SUBJECTS_PLOTTED} subjects (or all of a small group) completed them{}. <a href=\"{file}\">{file}</a></figcaption>\n</figure>",
            esc(env),
            if fits.is_some() { "; human curve dashed" } else { "" },
        );
    }
    s.push_str("</div>\n");
    // Human data.
    s.push_str("<h2>Human data</h2>\n");
    match fits {
        Some(fits) => {
            s.push_str("<p>Human curves were supplied with <code>--human</code>. Fit of each model curve to the human curve of its environment, over the run indices present in both, as ACT-R's <code>correlation</code> and <code>mean-deviation</code> compute them:</p>\n<table>\n<tr><th>environment</th><th>strategy</th><th>runs compared</th><th>correlation</th><th>mean deviation (PAO)</th></tr>\n");
            for f in fits {
                let _ = writeln!(
                    s,
                    "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td></tr>",
                    esc(&f.env),
                    esc(&f.strategy),
                    f.n,
                    num(f.correlation, 3),
                    num(f.mean_deviation, 2)
                );
            }
            s.push_str("</table>\n");
            if fits.is_empty() {
                s.push_str("<p>No human run index matched a model run index.</p>\n");
            }
        }
        None => s.push_str(
            "<p class=\"note\">The human data of Buechner, Hölscher &amp; Wiener (2009), which the paper compares with (correlations 0.962 and 0.954 in its Fig. 7), are not public; cognav ships none. Supply them with <code>cognav replicate --human FILE.csv</code> (format in <code>docs/replication.md</code>, section “Human data”).</p>\n",
        ),
    }
    // Shares.
    if let Some(svg) = &plots.shares {
        let _ = writeln!(
            s,
            "<h2>Strategy shares</h2>\n<figure>\n{svg}<figcaption>Solid bars: share of junction decisions that took the right-hand perimeter way; light bars: share of weighed decisions (explore a new branch or take the best known way) that explored. Dashed marks: the paper's perimeter share for the gaussian strategy (47 % in maze 1, 43 % in maze 2). <a href=\"shares.svg\">shares.svg</a></figcaption>\n</figure>"
        );
    }
    // Heat maps.
    if !plots.heat.is_empty() {
        s.push_str("<h2>Where the subjects walked</h2>\n<p>Each cell shaded by the mean number of times a subject was in it over all its completed runs; each map has its own scale (legend at its right). S start, G goal.</p>\n");
        let mut last_env: Option<&str> = None;
        for (env, _strategy, file, svg) in &plots.heat {
            if last_env != Some(env.as_str()) {
                if last_env.is_some() {
                    s.push_str("</div>\n");
                }
                let _ = writeln!(s, "<h3>{}</h3>\n<div class=\"grid\">", esc(env));
                last_env = Some(env);
            }
            let _ = writeln!(
                s,
                "<figure>\n{svg}<figcaption><a href=\"{file}\">{file}</a></figcaption>\n</figure>"
            );
        }
        s.push_str("</div>\n");
    }
    s.push_str("<h2>Raw data</h2>\n<ul>\n<li><a href=\"runs.csv\">runs.csv</a>: one row per completed run (<code>");
    s.push_str(RUNS_HEADER);
    s.push_str("</code>)</li>\n<li><a href=\"summary.json\">summary.json</a>: these settings, every measure, and the human data with their fits if given</li>\n</ul>\n</body>\n</html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::{compare, parse_human};
    use crate::measures::summarize;
    use crate::record::RunRow;

    /// A synthetic subject (a test fixture, not a simulation result).
    fn subject(env: &str, strategy: &str, i: usize, walked: &[f64]) -> SubjectRecord {
        let m = maze::environment(env).unwrap();
        let shortest = m.shortest_cm().unwrap();
        let mut t = 0.0;
        let runs = walked
            .iter()
            .enumerate()
            .map(|(k, &w)| {
                let start = t;
                t += w / 10.0;
                RunRow {
                    run: k + 1,
                    start_s: start,
                    goal_s: t,
                    walked_cm: w,
                    shortest_cm: shortest,
                    pao: maze::pao(w, shortest),
                }
            })
            .collect();
        let mut visits = vec![0u32; m.width() * m.height()];
        for (k, v) in visits.iter_mut().enumerate() {
            *v = ((k + i) % 5) as u32;
        }
        SubjectRecord {
            env: env.into(),
            strategy: strategy.into(),
            subject: i,
            seed: 1000 + i as u64,
            runs,
            decisions: 10 + i,
            perimeter_decisions: 4 + i,
            explore_decisions: 3,
            exploit_decisions: 2 + i,
            visits,
            width: m.width(),
            height: m.height(),
            firings: 99,
        }
    }

    fn fixture() -> (Vec<SubjectRecord>, Summary, Vec<(String, Maze)>) {
        let s = maze::environment("maze1-edge")
            .unwrap()
            .shortest_cm()
            .unwrap();
        let mut records = vec![];
        // Given out of order on purpose.
        for i in (0..3).rev() {
            let f = 1.0 + i as f64 * 0.1;
            records.push(subject(
                "maze1-edge",
                "gaussian",
                i,
                &[3.0 * s * f, 2.0 * s, 1.5 * s, 1.5 * s, 1.5 * s],
            ));
            records.push(subject(
                "maze1-edge",
                "random",
                i,
                &[4.0 * s * f, 3.0 * s * f],
            ));
            records.push(subject(
                "maze2-center",
                "gaussian",
                i,
                &[2000.0, 1000.0 + 50.0 * i as f64],
            ));
        }
        records.push(subject("maze2-center", "deterministic", 0, &[]));
        let summary = summarize(&records);
        let mazes = ["maze1-edge", "maze2-center"]
            .iter()
            .map(|n| (n.to_string(), maze::environment(n).unwrap()))
            .collect();
        (records, summary, mazes)
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("cognav-report-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn runs_csv_has_the_documented_columns_sorted() {
        let (records, _, _) = fixture();
        let csv = runs_csv(&records);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(RUNS_HEADER));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        let total: usize = records.iter().map(|r| r.runs.len()).sum();
        assert_eq!(rows.len(), total);
        assert!(rows.iter().all(|r| r.len() == 10));
        // Parse back and compare with the records.
        for r in &rows {
            let subject: usize = r[2].parse().unwrap();
            let rec = records
                .iter()
                .find(|x| x.env == r[0] && x.strategy == r[1] && x.subject == subject)
                .unwrap();
            assert_eq!(r[3].parse::<u64>().unwrap(), rec.seed);
            let run: usize = r[4].parse().unwrap();
            let row = &rec.runs[run - 1];
            let nums: Vec<f64> = r[5..].iter().map(|x| x.parse().unwrap()).collect();
            assert_eq!(
                nums,
                vec![
                    row.start_s,
                    row.goal_s,
                    row.walked_cm,
                    row.shortest_cm,
                    row.pao
                ]
            );
        }
        let keys: Vec<(String, String, usize, usize)> = rows
            .iter()
            .map(|r| {
                (
                    r[0].into(),
                    r[1].into(),
                    r[2].parse().unwrap(),
                    r[4].parse().unwrap(),
                )
            })
            .collect();
        let mut sorted = keys.clone();
        sorted.sort();
        assert_eq!(keys, sorted);
        assert_eq!(keys[0], ("maze1-edge".into(), "gaussian".into(), 0, 1));
    }

    #[test]
    fn summary_json_parses_back() {
        let (_, summary, _) = fixture();
        let meta = ReportMeta {
            base_seed: 7,
            time_s: 4000.0,
            subjects_per_group: 3,
            elapsed_s: 1.5,
            threads: 2,
        };
        let text = summary_json(&summary, None, &meta).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["meta"]["base_seed"], 7);
        assert_eq!(v["meta"]["time_s"], 4000.0);
        assert_eq!(v["meta"]["subjects_per_group"], 3);
        assert_eq!(v["meta"]["threads"], 2);
        assert_eq!(v["summary"]["subjects"], summary.subjects);
        assert_eq!(
            v["summary"]["groups"].as_array().unwrap().len(),
            summary.groups.len()
        );
        assert_eq!(
            v["summary"]["claims"][0]["paper"],
            summary.claims[0].paper.as_str()
        );
        assert!(v["human"].is_null());
        // With human data (a made-up test fixture).
        let h = parse_human("env,run,mean_pao\nmaze1-edge,1,150\nmaze1-edge,2,90\n", "t").unwrap();
        let fits = compare(&summary, &h);
        let text = summary_json(&summary, Some((&h, &fits)), &meta).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["human"]["data"]["curves"][0][0], "maze1-edge");
        assert_eq!(v["human"]["fits"].as_array().unwrap().len(), fits.len());
        assert_eq!(v["human"]["fits"][0]["n"], 2);
    }

    #[test]
    fn claims_table_is_aligned() {
        let (_, summary, _) = fixture();
        let t = claims_table(&summary);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), summary.claims.len() + 2);
        assert!(lines[0].starts_with("claim"));
        let col = lines[0].find("paper").unwrap();
        for (line, c) in lines[2..].iter().zip(&summary.claims) {
            assert!(line.starts_with(&c.claim));
            let chars: Vec<char> = line.chars().collect();
            let at: String = chars[col..].iter().collect();
            assert!(at.starts_with(&c.paper), "{line}");
            assert!(line.trim_end().ends_with(c.ours.trim_end()));
        }
    }

    #[test]
    fn write_report_writes_valid_looking_files_deterministically() {
        let (records, summary, mazes) = fixture();
        let h = parse_human(
            "# test fixture, made up\nenv,run,mean_pao\nmaze1-edge,1,150\nmaze1-edge,2,90\nmaze1-edge,3,60\n",
            "t",
        )
        .unwrap();
        let fits = compare(&summary, &h);
        let meta = ReportMeta {
            base_seed: 42,
            time_s: 4000.0,
            subjects_per_group: 3,
            elapsed_s: 0.5,
            threads: 2,
        };
        let (a, b) = (tmp("a"), tmp("b"));
        write_report(&a, &records, &summary, &mazes, Some((&h, &fits)), &meta).unwrap();
        // Records in another order give the same files.
        let mut rev = records.clone();
        rev.reverse();
        write_report(&b, &rev, &summary, &mazes, Some((&h, &fits)), &meta).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&a)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for n in [
            "index.html",
            "runs.csv",
            "summary.json",
            "shares.svg",
            "curve-maze1-edge.svg",
            "curve-maze2-center.svg",
            "heat-maze1-edge-gaussian.svg",
            "heat-maze2-center-deterministic.svg",
        ] {
            assert!(names.iter().any(|x| x == n), "{n} missing in {names:?}");
        }
        assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
        for n in &names {
            assert_eq!(
                std::fs::read(a.join(n)).unwrap(),
                std::fs::read(b.join(n)).unwrap(),
                "{n} differs"
            );
        }
        let html = std::fs::read_to_string(a.join("index.html")).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.trim_end().ends_with("</html>"));
        assert_eq!(
            html.matches("<svg ").count(),
            html.matches("</svg>").count()
        );
        // 2 curves, shares, 4 heat maps.
        assert_eq!(html.matches("<svg ").count(), 7);
        for c in &summary.claims {
            assert!(html.contains(&esc(&c.claim)));
            assert!(html.contains(&esc(&c.ours)));
        }
        assert!(
            html.contains("stroke-dasharray=\"6 4\""),
            "human curve dashed"
        );
        assert!(!html.contains("<script"));
        assert!(!html.contains("href=\"http") && !html.contains("src="));
        for n in names.iter().filter(|n| n.ends_with(".svg")) {
            let svg = std::fs::read_to_string(a.join(n)).unwrap();
            assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
            assert!(svg.trim_end().ends_with("</svg>"));
            assert!(!svg.contains("NaN") && !svg.contains("inf"), "{n}");
            assert!(html.contains(&svg), "{n} inlined");
        }
        // A second write over the first is fine and identical.
        let before = std::fs::read(a.join("summary.json")).unwrap();
        write_report(&a, &records, &summary, &mazes, Some((&h, &fits)), &meta).unwrap();
        assert_eq!(before, std::fs::read(a.join("summary.json")).unwrap());
        // Without human data: the note that the data are not public.
        let c = tmp("c");
        write_report(&c, &records, &summary, &mazes, None, &meta).unwrap();
        let html = std::fs::read_to_string(c.join("index.html")).unwrap();
        assert!(html.contains("are not public"));
        assert!(!html.contains("stroke-dasharray=\"6 4\""));
        for d in [a, b, c] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }

    #[test]
    fn empty_summary_still_writes_a_page() {
        let summary = summarize(&[]);
        let d = tmp("empty");
        write_report(&d, &[], &summary, &[], None, &ReportMeta::default()).unwrap();
        let csv = std::fs::read_to_string(d.join("runs.csv")).unwrap();
        assert_eq!(csv, format!("{RUNS_HEADER}\n"));
        assert!(std::fs::read_to_string(d.join("index.html"))
            .unwrap()
            .contains("</html>"));
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn helpers() {
        assert_eq!(nice_axis(87.0), (100.0, 20.0));
        assert_eq!(nice_axis(230.0), (250.0, 50.0));
        assert_eq!(nice_axis(0.0), (10.0, 2.0));
        assert_eq!(num(-0.01, 1), "0.0");
        assert_eq!(num(f64::NAN, 1), "–");
        assert_eq!(heat_color(0.0), "#ffffff");
        assert_eq!(heat_color(1.0), "#800026");
        assert_eq!(heat_color(0.5), "#fd8d3c");
        assert_eq!(file_part("a b/c"), "a_b_c");
    }
}
