//! Heat maps: where the subjects of a group walked.

use std::fmt::Write as _;

use maze::{Cell, Maze};

use super::svg::*;
use super::{Figure, PlotInput};
use crate::measures::Heat;

/// The colour of a cell no subject entered (not the ramp's lightest
/// colour, so that "never" and "rarely" differ; shown in the legend).
pub(crate) const UNVISITED: &str = "#dfe6ee";

/// One figure per environment and strategy, all on one colour scale.
pub fn figures(input: &PlotInput) -> Vec<Figure> {
    let heat = sorted_heat(input.summary);
    let vmax = shared_max(&heat);
    heat.into_iter()
        .map(|h| {
            let maze = input.mazes.iter().find(|(n, _)| *n == h.env).map(|(_, m)| m);
            let file = format!("heat-{}-{}.svg", file_part(&h.env), file_part(&h.strategy));
            Figure {
                section: "Where the subjects walked",
                intro: format!(
                    "Each cell shaded by the mean number of times a subject was in it over all its completed runs, on one scale for every map (0 to {}); cells no subject entered are grey-blue, solid cells black. S start, G goal.",
                    num(vmax, 1)
                ),
                group: Some(h.env.clone()),
                caption: format!("{} · {} <a href=\"{file}\">{file}</a>", esc(&h.env), esc(&h.strategy)),
                svg: heat_svg(h, maze, vmax),
                file,
            }
        })
        .collect()
}

/// The largest mean visit count of any cell of any map: the shared scale.
pub(crate) fn shared_max(heat: &[&Heat]) -> f64 {
    heat.iter()
        .flat_map(|h| h.visits.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
}

const RAMP: [(f64, [f64; 3]); 5] = [
    (0.0, [255.0, 255.0, 204.0]),
    (0.25, [254.0, 217.0, 118.0]),
    (0.5, [253.0, 141.0, 60.0]),
    (0.75, [227.0, 26.0, 28.0]),
    (1.0, [128.0, 0.0, 38.0]),
];

/// The colour of a share `t` of the scale's maximum (0 = unvisited).
pub(crate) fn heat_color(t: f64) -> String {
    if !(t.is_finite() && t > 0.0) {
        return UNVISITED.into();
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
pub(crate) fn walls_path(maze: &Maze, cp: f64) -> String {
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
/// shaded by its mean visits per subject on the scale 0..`vmax` (shared
/// by all maps of a report; legend at the right, with the colour of
/// unvisited cells), the maze's walls over it, start and goal marked.
pub fn heat_svg(heat: &Heat, maze: Option<&Maze>, vmax: f64) -> String {
    let maze = maze.filter(|m| m.width() == heat.width && m.height() == heat.height);
    let cp = 32.0;
    let (mw, mh) = (heat.width as f64 * cp, heat.height as f64 * cp);
    let (l, t) = (16.0, 54.0);
    let (w, h) = (l + mw + 110.0, t + mh.max(mh.min(200.0) + 60.0) + 20.0);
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
    let mut ly = sy + sh + 30.0;
    let mut keys = vec![(UNVISITED, "not visited")];
    if maze.is_some() {
        keys.push(("#1b1b1b", "solid"));
    }
    for (fill, label) in keys {
        let _ = writeln!(
            s,
            r##"<rect x="{sx:.1}" y="{:.1}" width="14" height="10" fill="{fill}" stroke="#555" stroke-width="0.8"/><text x="{:.1}" y="{ly:.1}" font-size="10" fill="#333">{label}</text>"##,
            ly - 9.0,
            sx + 18.0
        );
        ly += 15.0;
    }
    s.push_str("</svg>\n");
    s
}
