//! What every plot uses: escaping, number formats, the order and colours
//! of strategies and environments, axes.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use crate::measures::{GroupStats, Heat, Summary};

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub(crate) fn file_part(s: &str) -> String {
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
pub(crate) fn num(x: f64, prec: usize) -> String {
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

pub(crate) fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{} %", num(x * 100.0, 0))
    } else {
        "–".into()
    }
}

pub(crate) const PALETTE: [&str; 6] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
];

/// The strategies of the summary: those of `navigation::Strategy::ALL`
/// first, in its order, then any others alphabetically.
pub(crate) fn strategies(summary: &Summary) -> Vec<String> {
    let all: BTreeSet<&str> = summary
        .groups
        .iter()
        .map(|g| g.strategy.as_str())
        .chain(summary.curves.iter().map(|c| c.strategy.as_str()))
        .collect();
    let known: Vec<&str> = navigation::Strategy::ALL.iter().map(|s| s.name()).collect();
    let mut out: Vec<String> = known
        .iter()
        .filter(|s| all.contains(**s))
        .map(|s| s.to_string())
        .collect();
    out.extend(
        all.iter()
            .filter(|s| !known.contains(s))
            .map(|s| s.to_string()),
    );
    out
}

pub(crate) fn strategy_color(summary: &Summary, strategy: &str) -> &'static str {
    let i = strategies(summary)
        .iter()
        .position(|s| s == strategy)
        .unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

/// The environments of the summary: the paper's four first, then others.
pub(crate) fn envs(summary: &Summary) -> Vec<String> {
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

pub(crate) fn order_key(summary: &Summary, env: &str, strategy: &str) -> (usize, usize) {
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

pub(crate) fn sorted_groups(summary: &Summary) -> Vec<&GroupStats> {
    let mut gs: Vec<&GroupStats> = summary.groups.iter().collect();
    gs.sort_by_key(|g| order_key(summary, &g.env, &g.strategy));
    gs
}

pub(crate) fn sorted_heat(summary: &Summary) -> Vec<&Heat> {
    let mut hs: Vec<&Heat> = summary.heat.iter().collect();
    hs.sort_by_key(|h| order_key(summary, &h.env, &h.strategy));
    hs
}

/// A round axis maximum and tick step for values up to `v`.
pub(crate) fn nice_axis(v: f64) -> (f64, f64) {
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

pub(crate) fn svg_open(s: &mut String, w: f64, h: f64, title: &str) {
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
