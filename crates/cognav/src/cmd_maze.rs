//! `cognav maze …`: draw, render and check maze files.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use maze::{draw, Body, Maze, PathRecorder};

use crate::exit::bad_input;
use crate::input::{load_maze, read_text};
use crate::out::out;

#[derive(clap::Subcommand)]
pub enum MazeCmd {
    /// Draw a maze in the terminal with its floor markings.
    Show {
        /// A maze file, or a built-in environment (maze1-edge, maze1-center,
        /// maze2-edge, maze2-center).
        #[arg(value_name = "MAZE")]
        file: String,
        /// Plain ASCII instead of box-drawing characters.
        #[arg(long)]
        ascii: bool,
        /// Never colour the output (also: NO_COLOR set, or not a terminal).
        #[arg(long)]
        no_color: bool,
    },
    /// Draw a maze (and a walked path) as an SVG picture.
    Render {
        /// A maze file, or a built-in environment.
        #[arg(value_name = "MAZE")]
        file: String,
        /// Where to write the SVG.
        #[arg(long, value_name = "OUT")]
        svg: PathBuf,
        /// A path file (`t_ms x_cm y_cm heading_deg` per line) to draw over it.
        #[arg(long, value_name = "FILE")]
        path: Option<PathBuf>,
    },
    /// Validate a maze file and print its size, junctions, dead ends,
    /// loops and shortest path.
    Check {
        /// A maze file, or a built-in environment.
        #[arg(value_name = "MAZE")]
        file: String,
    },
}

pub fn run(cmd: MazeCmd) -> anyhow::Result<ExitCode> {
    match cmd {
        MazeCmd::Show {
            file,
            ascii,
            no_color,
        } => {
            let (maze, _) = load_maze(&file)?;
            let ansi = !no_color
                && std::env::var_os("NO_COLOR").is_none()
                && std::io::stdout().is_terminal();
            out!("{}", draw::terminal(&maze, draw::TextStyle { ascii, ansi }))?;
            Ok(ExitCode::SUCCESS)
        }
        MazeCmd::Render { file, svg, path } => {
            let (maze, _) = load_maze(&file)?;
            let walked = match path {
                Some(p) => {
                    let text = read_text(&p)?;
                    let rec = PathRecorder::parse(&text)
                        .map_err(|e| bad_input(format!("{}:{e}", p.display())))?;
                    Some(rec)
                }
                None => None,
            };
            let picture = draw::svg(&maze, walked.as_ref());
            std::fs::write(&svg, picture)
                .with_context(|| format!("cannot write {}", svg.display()))?;
            Ok(ExitCode::SUCCESS)
        }
        MazeCmd::Check { file } => {
            let (maze, text) = load_maze(&file)?;
            let body = Body::default();
            let problems = maze.check(&body);
            if let Some(p) = problems.first() {
                let (line, col) = locate_key(&text, p.key);
                return Err(bad_input(format!("{file}:{line}:{col}: {}", p.message)));
            }
            out!("{}", report(&maze, &body))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Where the header key `key` is written (1-based line, column), for
/// problems that come from its value; the top of the file otherwise.
fn locate_key(text: &str, key: &str) -> (usize, usize) {
    for (k, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix(key) {
            if rest.trim_start().starts_with(':') {
                let col = line.len() - t.len() + 1;
                return (k + 1, col);
            }
        }
        if key == "map" && t.starts_with('+') {
            return (k + 1, 1);
        }
    }
    (1, 1)
}

fn report(maze: &Maze, body: &Body) -> String {
    use std::fmt::Write as _;
    let s = maze.stats();
    let k = maze.clearances(body);
    let (w, h) = maze.size_cm();
    let mut out = String::new();
    let _ = writeln!(out, "{}: ok", maze.name());
    let _ = writeln!(
        out,
        "size: {} x {} cells of {} cm ({} x {} cm), patches {} cm",
        maze.width(),
        maze.height(),
        maze.cell_cm(),
        w,
        h,
        maze.patch_cm()
    );
    let where_ = if maze.goal_on_edge() {
        "on the edge"
    } else {
        "inside"
    };
    let _ = writeln!(
        out,
        "start: {} facing {}; goal: {} ({where_})",
        maze.start(),
        maze.start_heading(),
        maze.goal()
    );
    let solid = maze.cells().filter(|&c| maze.open_count(c) == 0).count();
    let _ = writeln!(
        out,
        "cells: {} reachable, {} solid, {} open but unreachable",
        s.reachable, solid, s.unreachable_open
    );
    let _ = writeln!(out, "junctions: {}", s.junctions);
    let _ = writeln!(out, "dead ends: {}", s.dead_ends);
    let _ = writeln!(out, "curves: {}", s.curves);
    let _ = writeln!(out, "loops: {}", s.loops);
    let _ = writeln!(
        out,
        "shortest path: {} steps = {} cm",
        s.shortest_steps,
        maze.shortest_cm().unwrap_or(0.0)
    );
    if let Some(path) = maze.shortest_path(maze.start(), maze.goal()) {
        let route: String = path
            .windows(2)
            .filter_map(|w| {
                maze::Dir::ALL
                    .into_iter()
                    .find(|&d| maze.neighbor(w[0], d) == Some(w[1]))
                    .map(|d| d.name().chars().next().unwrap_or('?').to_ascii_uppercase())
            })
            .collect();
        let _ = writeln!(out, "route: {route}");
    }
    let count = |c: maze::Color| maze.cells().filter(|&x| maze.marking(x) == Some(c)).count();
    let _ = writeln!(
        out,
        "markings: {} green (junction), {} red (wall ahead), {} blue (goal); consistent with the walls",
        count(maze::JUNCTION),
        count(maze::WALL_AHEAD),
        count(maze::GOAL)
    );
    let _ = writeln!(
        out,
        "robot: ultrasonic at a cell centre reads {:.0} cm to a wall, >= {:.0} cm along an open way; \
         {:.0} cm ({:.2} s) to stop after seeing red",
        k.closed_cm, k.open_cm, k.stop_margin_cm, k.stop_margin_s
    );
    let _ = writeln!(
        out,
        "robot: stop {:.0}–{:.0} ms after first seeing a patch to stand on it and find the next one after turning",
        k.stop_window_ms.0, k.stop_window_ms.1
    );
    out
}
