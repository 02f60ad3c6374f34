//! Learning curves: one plot per environment, in two panels: every run
//! (run 1 explores and dwarfs the rest), and runs 2 on with their own
//! scale, so that the later runs can be told apart.

use std::fmt::Write as _;

use super::svg::*;
use super::{Figure, PlotInput};
use crate::human::HumanData;
use crate::measures::{Curve, Summary};

/// Learning curves show at most this many consecutive solutions…
pub const MAX_RUNS_PLOTTED: usize = 12;
/// …and only runs that at least this many subjects completed (or all of
/// the group's subjects, when it has fewer).
pub const MIN_SUBJECTS_PLOTTED: usize = 5;

/// One figure per environment.
pub fn figures(input: &PlotInput) -> Vec<Figure> {
    envs(input.summary)
        .into_iter()
        .map(|env| {
            let file = format!("curve-{}.svg", file_part(&env));
            Figure {
                section: "Learning curves",
                intro: String::new(),
                group: None,
                caption: format!(
                    "{}: PAO of each consecutive solution. Line: mean over the subjects that completed that many runs; shaded band: quartiles (25th to 75th percentile). Left: every run; right: runs 2 on, zoomed to their own scale. Runs shown up to {MAX_RUNS_PLOTTED}, and only while at least {MIN_SUBJECTS_PLOTTED} subjects (or all of a small group) completed them{}. <a href=\"{file}\">{file}</a>",
                    esc(&env),
                    if input.human.is_some() { "; human curve dashed" } else { "" },
                ),
                svg: curve_svg(&env, input.summary, input.human),
                file,
            }
        })
        .collect()
}

/// The points of a curve that are plotted: at least
/// [`MIN_SUBJECTS_PLOTTED`] subjects (or all that reached the goal).
pub(crate) fn plotted_runs(curve: &Curve) -> usize {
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
/// by run index) with its interquartile band, the human curve dashed; all
/// runs on the left, runs 2 on zoomed on the right.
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
    let (w, h) = (1120.0, 380.0);
    let (t, b, gap) = (40.0, 48.0, 70.0);
    let (l, legend) = (62.0, 180.0);
    let pw = (w - l - legend - gap) / 2.0;
    let ph = h - t - b;
    let mut s = String::new();
    svg_open(&mut s, w, h, &format!("{env}: learning curves"));
    let panels = [(l, 1, "every run"), (l + pw + gap, 2, "runs 2 on (zoomed)")];
    for (x0, from, label) in panels {
        let p = Panel {
            x0,
            t,
            pw,
            ph,
            from,
            to: k,
        };
        p.draw(&mut s, summary, &curves, &human_curve, label);
    }
    // Every group has a curve, but one without a completed run has no point.
    let drawn = curves.iter().any(|c| plotted_runs(c) > 0);
    if !drawn && human_curve.is_empty() {
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="13" fill="#777" text-anchor="middle">no completed runs</text>"##,
            l + pw / 2.0,
            t + ph / 2.0
        );
    }
    legend_block(
        &mut s,
        summary,
        &curves,
        !human_curve.is_empty(),
        w - legend + 14.0,
        t + 10.0,
    );
    s.push_str("</svg>\n");
    s
}

/// One panel: runs `from..=to` with a y scale fitted to what it shows.
struct Panel {
    x0: f64,
    t: f64,
    pw: f64,
    ph: f64,
    from: usize,
    to: usize,
}

impl Panel {
    fn x(&self, run: f64) -> f64 {
        if self.to <= self.from {
            self.x0 + self.pw / 2.0
        } else {
            self.x0 + (run - self.from as f64) / (self.to - self.from) as f64 * self.pw
        }
    }

    fn draw(
        &self,
        s: &mut String,
        summary: &Summary,
        curves: &[&Curve],
        human: &[(usize, f64)],
        label: &str,
    ) {
        let (x0, t, pw, ph) = (self.x0, self.t, self.pw, self.ph);
        let shown = |run: usize, c: &Curve| run >= self.from && run <= plotted_runs(c);
        let mut ymax: f64 = 0.0;
        for c in curves {
            for p in c.points.iter().filter(|p| shown(p.run, c)) {
                for v in [p.mean_pao, p.q3_pao] {
                    if v.is_finite() {
                        ymax = ymax.max(v);
                    }
                }
            }
        }
        for &(r, v) in human {
            if r >= self.from {
                ymax = ymax.max(v);
            }
        }
        let (ytop, ystep) = nice_axis(ymax);
        let y = |v: f64| t + ph - (v.max(0.0).min(ytop) / ytop) * ph;
        let mut v = 0.0;
        while v <= ytop + 1e-9 {
            let yy = y(v);
            let _ = writeln!(
                s,
                r##"<line x1="{x0:.1}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#e4e4e4" stroke-width="1"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#333" text-anchor="end">{}</text>"##,
                x0 + pw,
                x0 - 6.0,
                yy + 4.0,
                num(v, if ystep < 1.0 { 1 } else { 0 })
            );
            v += ystep;
        }
        for run in self.from..=self.to.max(self.from) {
            let xx = self.x(run as f64);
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
            r##"<rect x="{x0:.1}" y="{t:.1}" width="{pw:.1}" height="{ph:.1}" fill="none" stroke="#333" stroke-width="1"/><text x="{:.1}" y="{:.1}" font-size="12" fill="#444" text-anchor="middle">{label}</text>"##,
            x0 + pw / 2.0,
            t - 6.0
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="12" fill="#222" text-anchor="middle">consecutive solution (run)</text>"##,
            x0 + pw / 2.0,
            t + ph + 38.0
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="12" fill="#222" text-anchor="middle" transform="rotate(-90 {:.1} {:.1})">PAO (%)</text>"##,
            x0 - 46.0,
            t + ph / 2.0,
            x0 - 46.0,
            t + ph / 2.0
        );
        // Bands, then lines on top.
        for c in curves {
            let col = strategy_color(summary, &c.strategy);
            let pts: Vec<_> = c
                .points
                .iter()
                .filter(|p| shown(p.run, c) && p.q1_pao.is_finite() && p.q3_pao.is_finite())
                .collect();
            if pts.len() >= 2 {
                let mut d = String::new();
                for p in &pts {
                    let _ = write!(d, "{:.1},{:.1} ", self.x(p.run as f64), y(p.q3_pao));
                }
                for p in pts.iter().rev() {
                    let _ = write!(d, "{:.1},{:.1} ", self.x(p.run as f64), y(p.q1_pao));
                }
                let _ = writeln!(
                    s,
                    r##"<polygon points="{}" fill="{col}" fill-opacity="0.15" stroke="none"/>"##,
                    d.trim_end()
                );
            }
        }
        for c in curves {
            let col = strategy_color(summary, &c.strategy);
            let pts: Vec<_> = c
                .points
                .iter()
                .filter(|p| shown(p.run, c) && p.mean_pao.is_finite())
                .collect();
            let d: Vec<String> = pts
                .iter()
                .map(|p| format!("{:.1},{:.1}", self.x(p.run as f64), y(p.mean_pao)))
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
                    self.x(p.run as f64),
                    y(p.mean_pao),
                    esc(&c.strategy),
                    p.run,
                    num(p.mean_pao, 1),
                    p.n
                );
            }
        }
        let hc: Vec<&(usize, f64)> = human.iter().filter(|(r, _)| *r >= self.from).collect();
        if !hc.is_empty() {
            let d: Vec<String> = hc
                .iter()
                .map(|&&(r, v)| format!("{:.1},{:.1}", self.x(r as f64), y(v)))
                .collect();
            let _ = writeln!(
                s,
                r##"<polyline points="{}" fill="none" stroke="#111" stroke-width="2" stroke-dasharray="6 4"/>"##,
                d.join(" ")
            );
            for &&(r, v) in &hc {
                let _ = writeln!(
                    s,
                    r##"<rect x="{:.1}" y="{:.1}" width="6" height="6" fill="#111"/>"##,
                    self.x(r as f64) - 3.0,
                    y(v) - 3.0
                );
            }
        }
    }
}

fn legend_block(
    s: &mut String,
    summary: &Summary,
    curves: &[&Curve],
    human: bool,
    lx: f64,
    y0: f64,
) {
    let mut ly = y0;
    for c in curves {
        let col = strategy_color(summary, &c.strategy);
        let none = if plotted_runs(c) == 0 {
            " (no run)"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            r##"<rect x="{lx:.1}" y="{:.1}" width="26" height="12" fill="{col}" fill-opacity="0.15"/><line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{col}" stroke-width="2.2"/><text x="{:.1}" y="{:.1}" font-size="12" fill="#222">{}{none}</text>"##,
            ly - 6.0,
            lx + 26.0,
            lx + 32.0,
            ly + 4.0,
            esc(&c.strategy)
        );
        ly += 20.0;
    }
    if human {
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
}
