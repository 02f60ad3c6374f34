//! `cognav maze …` from the outside: the built binary on shipped and bad
//! maze files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cognav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cognav"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("run cognav")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shipped(name: &str) -> String {
    repo()
        .join("mazes")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

const SHIPPED: [&str; 4] = [
    "maze1-edge.maze",
    "maze1-center.maze",
    "maze2-edge.maze",
    "maze2-center.maze",
];

/// A scratch directory of this test binary's own.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cognav-maze-cli-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn every_shipped_environment_passes_check() {
    for name in SHIPPED {
        let o = cognav(&["maze", "check", &shipped(name)]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let out = stdout(&o);
        let stem = name.trim_end_matches(".maze");
        assert!(out.starts_with(&format!("{stem}: ok\n")), "{out}");
        for key in [
            "size: 9 x 9 cells of 50 cm",
            "junctions: ",
            "dead ends: ",
            "loops: ",
            "shortest path: ",
            "route: ",
        ] {
            assert!(out.contains(key), "{name}: no '{key}' in\n{out}");
        }
        let where_ = if stem.ends_with("edge") {
            "(on the edge)"
        } else {
            "(inside)"
        };
        assert!(out.contains(where_), "{out}");
    }
}

#[test]
fn check_prints_the_numbers_of_maze1_edge() {
    let o = cognav(&["maze", "check", &shipped("maze1-edge.maze")]);
    let out = stdout(&o);
    for line in [
        "start: (8,8) facing north; goal: (0,4) (on the edge)",
        "cells: 81 reachable, 0 solid, 0 open but unreachable",
        "junctions: 19",
        "dead ends: 9",
        "loops: 7",
        "shortest path: 20 steps = 1000 cm",
        "route: WNNNNNNWWWNNWSWWWSSS",
    ] {
        assert!(out.lines().any(|l| l == line), "no line '{line}' in\n{out}");
    }
}

#[test]
fn check_works_out_a_small_maze() {
    let dir = scratch("small");
    let f = write(
        &dir,
        "hand.maze",
        "name: hand\ncell: 40\n\n+---+---+---+---+\n| v             |\n+   +---+   +   +\n|   |       |   |\n+   +   +---+   +\n|           | G |\n+---+---+---+---+\n",
    );
    let o = cognav(&["maze", "check", &f]);
    let out = stdout(&o);
    assert!(o.status.success(), "{}", stderr(&o));
    for line in [
        "junctions: 2",
        "dead ends: 2",
        "loops: 1",
        "shortest path: 5 steps = 200 cm",
        "route: EEESS",
    ] {
        assert!(out.lines().any(|l| l == line), "no line '{line}' in\n{out}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn show_draws_the_maze() {
    let o = cognav(&["maze", "show", &shipped("maze1-edge.maze")]);
    assert!(o.status.success());
    let out = stdout(&o);
    assert_eq!(
        out.lines().count(),
        19 + 1,
        "9 rows: 19 lines and a legend\n{out}"
    );
    assert!(out.starts_with('┌'));
    assert!(
        out.contains(" G ") && out.contains(" ^ ") && out.contains(" j ") && out.contains(" x ")
    );
    assert!(!out.contains('\x1b'), "no colour codes with NO_COLOR");
    let o = cognav(&["maze", "show", "--ascii", &shipped("maze2-edge.maze")]);
    let out = stdout(&o);
    assert!(out.starts_with("+---+") && out.is_ascii());
}

#[test]
fn render_writes_svg_with_a_path() {
    let dir = scratch("render");
    let svg = dir.join("m.svg");
    let path = write(
        &dir,
        "walk.path",
        "# a walk\n0 225 425 0\n2000 225 375 0\n2600 225 375 90\njump\n3000 225 425 0\n",
    );
    let o = cognav(&[
        "maze",
        "render",
        &shipped("maze1-edge.maze"),
        "--svg",
        svg.to_str().unwrap(),
        "--path",
        &path,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg ") && text.trim_end().ends_with("</svg>"));
    assert!(text.contains("<title>maze1-edge</title>"));
    assert!(
        text.contains("M225.0 425.0L225.0 375.0M225.0 425.0"),
        "the walk, with its jump (the turn on the spot draws nothing)"
    );
    // A bad path file: line:column, status 2.
    let bad = write(&dir, "bad.path", "0 225 425 0\n10 225 four 0\n");
    let o = cognav(&[
        "maze",
        "render",
        &shipped("maze1-edge.maze"),
        "--svg",
        svg.to_str().unwrap(),
        "--path",
        &bad,
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("bad.path:2:8: y_cm must be a number"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Each bad file: exit status 2, one line on stderr naming file:line:column.
#[test]
fn bad_maze_files_give_one_message_with_line_and_column() {
    let dir = scratch("bad");
    let head = "name: bad\ncell: 50\n\n";
    let cases: [(&str, String, &str); 9] = [
        (
            "ragged",
            format!("{head}+---+---+\n| >   G |\n+---+--+\n"),
            ":6:9: ragged rows",
        ),
        (
            "symbol",
            format!("{head}+---+---+\n| > ? G |\n+---+---+\n"),
            ":5:5: unknown symbol '?'",
        ),
        (
            "nostart",
            format!("{head}+---+---+\n|     G |\n+---+---+\n"),
            ":4:1: no start",
        ),
        (
            "nogoal",
            format!("{head}+---+---+\n| >     |\n+---+---+\n"),
            ":4:1: no goal",
        ),
        (
            "unreachable",
            format!("{head}+---+---+\n| > | G |\n+---+---+\n"),
            ":5:7: the goal cannot be reached",
        ),
        (
            "open-top",
            format!("{head}+---+   +\n| >   G |\n+---+---+\n"),
            ":4:6: gap in the outer wall",
        ),
        (
            "open-side",
            format!("{head}+---+---+\n| >   G  \n+---+---+\n"),
            ":5:9: gap in the outer wall",
        ),
        (
            "header",
            "name: bad\ncell: big\n+---+\n| > |\n+---+\n".to_string(),
            ":2:7: 'cell' must be a whole number",
        ),
        (
            "twostarts",
            format!("{head}+---+---+---+\n| >   G   < |\n+---+---+---+\n"),
            ":5:11: a second start",
        ),
    ];
    for (tag, text, want) in cases {
        let f = write(&dir, &format!("{tag}.maze"), &text);
        for sub in [
            &["check"][..],
            &["show"][..],
            &["render", "--svg", "/nonexistent/never.svg"][..],
        ] {
            let mut args = vec!["maze", sub[0], &f];
            args.extend_from_slice(&sub[1..]);
            let o = cognav(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{tag} {sub:?}: {err}");
            assert!(o.stdout.is_empty(), "{tag}");
            assert_eq!(err.lines().count(), 1, "{tag}: one message, got\n{err}");
            assert!(
                err.starts_with("error: ") && err.contains(&format!("{tag}.maze{want}")),
                "{tag}: {err}"
            );
            assert!(!err.contains("panicked"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_file_is_bad_input_too() {
    let o = cognav(&["maze", "check", "/nonexistent/none.maze"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("none.maze: cannot read"));
}
