//! Unit tests of path files, `check` and the pictures.

use crate::tests_model::{HAND, RING, SHIPPED};
use crate::*;

#[test]
fn path_files_round_trip_and_report_errors() {
    let text = "# walk\n0 25 25 90\n\n1000 50 25 90\njump\n2000 25 25 90.5\n";
    let p = PathRecorder::parse(text).unwrap();
    assert_eq!(p.points().len(), 3);
    assert!(p.points()[0].jump && !p.points()[1].jump && p.points()[2].jump);
    assert_eq!(p.length_cm(), 25.0);
    assert_eq!(PathRecorder::parse(&p.to_text()).unwrap(), p);
    for (bad, line, col, what) in [
        ("0 1 2\n", 1, 6, "expected 4 numbers"),
        ("0 1 2 3 4\n", 1, 9, "found 5 fields"),
        ("x 1 2 3\n", 1, 1, "t_ms"),
        ("0 1 2 3\n5  1 nan 3\n", 2, 6, "y_cm"),
        ("10 1 2 3\n5 1 2 3\n", 2, 1, "backwards"),
        ("0 1 2 north\n", 1, 7, "heading_deg"),
    ] {
        let e = PathRecorder::parse(bad).unwrap_err();
        assert_eq!((e.line, e.column), (line, col), "{bad:?}: {e}");
        assert!(e.to_string().contains(what), "{e}");
    }
}

#[test]
fn the_recorder_keeps_vertices_only() {
    let mut p = PathRecorder::new();
    let at = |x: f64, y: f64, h: f64| Pose {
        x_cm: x,
        y_cm: y,
        heading_deg: h,
    };
    for k in 0..=10 {
        p.record(k * 100, at(25.0 + k as f64, 25.0, 90.0));
    }
    p.record(1100, at(35.0, 25.0, 90.0));
    // A turn on the spot, fed step by step, keeps its two ends.
    p.record(1120, at(35.0, 25.0, 120.0));
    p.record(1150, at(35.0, 25.0, 150.0));
    p.record(1200, at(35.0, 25.0, 180.0));
    p.record(1300, at(35.0, 30.0, 180.0));
    p.record(1400, at(35.0, 40.0, 180.0));
    let pts: Vec<(u64, f64, f64)> = p
        .points()
        .iter()
        .map(|q| (q.t, q.pose.x_cm, q.pose.y_cm))
        .collect();
    assert_eq!(
        pts,
        [
            (0, 25.0, 25.0),
            (1000, 35.0, 25.0),
            (1200, 35.0, 25.0),
            (1400, 35.0, 40.0)
        ]
    );
    assert_eq!(p.length_cm(), 25.0);
    // Driving back along the same line is a new vertex, not a collapse.
    p.record(1500, at(35.0, 30.0, 180.0));
    assert_eq!(p.points().len(), 5);
    assert_eq!(p.length_cm(), 35.0);
}

#[test]
fn check_refuses_geometry_the_robot_cannot_use() {
    let body = Body::default();
    for (_, text) in SHIPPED {
        assert!(Maze::parse(text).unwrap().check(&body).is_empty());
    }
    let mut m = Maze::parse(RING).unwrap();
    m.set_patch_cm(4);
    let p = m.check(&body);
    assert!(
        p.iter()
            .any(|p| p.key == "patch" && p.message.contains("ms after seeing one")),
        "{p:?}"
    );
    m.set_patch_cm(49);
    let p = m.check(&body);
    assert!(p.iter().any(|p| p.message.contains("plain floor")), "{p:?}");
    // The smallest cell the parser allows fits the default body …
    let small = Maze::parse(&HAND.replace("cell: 40", "cell: 30")).unwrap();
    assert!(small.check(&body).is_empty(), "{:?}", small.check(&body));
    // … but not a longer robot.
    let long = Body {
        bumper_ahead_cm: 26.0,
        ..Body::default()
    };
    let p = Maze::parse(RING).unwrap().check(&long);
    assert!(
        p.iter()
            .any(|p| p.key == "cell" && p.message.contains("sweeps")),
        "{p:?}"
    );
    let k = Maze::parse(SHIPPED[0].1).unwrap().clearances(&body);
    assert_eq!(
        (k.closed_cm, k.open_cm, k.stop_margin_cm, k.gap_cm),
        (15.0, 65.0, 29.0, 26.0)
    );
    assert_eq!(k.stop_window_ms, (160.0, 960.0));
}

#[test]
fn body_numbers() {
    let b = Body::default();
    assert!((b.drive_rpm() - 85.26).abs() < 0.01, "{}", b.drive_rpm());
    assert!((b.turn_rpm() - 53.57).abs() < 0.01, "{}", b.turn_rpm());
    assert_eq!(
        (b.turn_ms(90.0), b.turn_ms(180.0), b.turn_ms(-90.0)),
        (600, 1200, 600)
    );
    assert!(b.swing_radius_cm() < 25.0);
}

#[test]
fn pictures() {
    let m = Maze::parse(RING).unwrap();
    let t = draw::terminal(&m, draw::TextStyle::default());
    let lines: Vec<&str> = t.lines().collect();
    assert_eq!(lines[0], "┌───────────┐");
    assert_eq!(lines[1], "│ >       x │");
    assert_eq!(lines[3], "│   │███│   │");
    assert_eq!(lines[5], "│ x       G │");
    assert_eq!(lines[6], "└───────────┘");
    let a = draw::terminal(
        &m,
        draw::TextStyle {
            ascii: true,
            ansi: false,
        },
    );
    assert!(
        a.starts_with("+---+---+---+\n| >       x |\n+   +---+   +\n|   | # |   |\n"),
        "{a}"
    );
    let c = draw::terminal(
        &m,
        draw::TextStyle {
            ascii: false,
            ansi: true,
        },
    );
    assert!(c.contains("\x1b[1;37;44m G \x1b[0m"));
    let mut walk = PathRecorder::new();
    walk.record(0, m.start_pose());
    walk.record(
        1000,
        Pose {
            x_cm: 125.0,
            y_cm: 25.0,
            heading_deg: 90.0,
        },
    );
    let s = draw::svg(&m, Some(&walk));
    assert!(s.starts_with("<svg ") && s.ends_with("</svg>\n"));
    assert!(
        s.contains(r#"width="190" height="248""#),
        "150 cm + margins, title and legend"
    );
    // Title and subtitle do not overprint each other nor the maze: each
    // text line's box (ascent 0.8, descent 0.25 of its size) is clear of
    // the next.
    let texts: Vec<(f64, f64)> = s
        .lines()
        .filter(|l| l.starts_with("<text x=\"20\""))
        .map(|l| {
            let attr = |name: &str| -> f64 {
                let at = l.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
                l[at..].split('"').next().unwrap().parse().unwrap()
            };
            (attr("y"), attr("font-size"))
        })
        .collect();
    assert_eq!(texts.len(), 2, "title and subtitle");
    let maze_top: f64 = s
        .split("<g transform=\"translate(20,")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .unwrap()
        .parse()
        .unwrap();
    let (ty, ts) = texts[0];
    let (sy, ss) = texts[1];
    assert!(
        ty + 0.25 * ts <= sy - 0.8 * ss,
        "title over subtitle: {texts:?}"
    );
    assert!(
        sy + 0.25 * ss <= maze_top,
        "subtitle over the maze: {sy} {maze_top}"
    );
    assert!(s.contains("M25.0 25.0L125.0 25.0"));
    assert!(s.contains("M0 0H150"), "the north wall in one run");
    assert_eq!(
        s.matches("<rect").count(),
        1 + 1 + 1 + 4 + 4,
        "background, floor, solid, 3 red and 1 blue patch, legend"
    );
}

#[test]
fn wall_runs_are_maximal_and_cover_every_wall() {
    for (name, text) in SHIPPED {
        let m = Maze::parse(text).expect("shipped");
        let runs = draw::wall_runs(&m);
        let (w, h) = (m.width(), m.height());
        // The outer walls are whole runs.
        assert!(
            runs.contains(&draw::WallRun {
                from: (0, 0),
                to: (w, 0)
            }),
            "{name}"
        );
        assert!(
            runs.contains(&draw::WallRun {
                from: (0, 0),
                to: (0, h)
            }),
            "{name}"
        );
        // Each wall segment lies in exactly one run, and each open side in none.
        for row in 0..=h {
            for col in 0..w {
                let wall = row == 0 || row == h || !m.is_open(Cell::new(col, row), Dir::North);
                let n = runs
                    .iter()
                    .filter(|r| {
                        r.horizontal() && r.from.1 == row && r.from.0 <= col && col < r.to.0
                    })
                    .count();
                assert_eq!(n, usize::from(wall), "{name}: row {row} col {col}");
            }
        }
        // Runs are maximal: two horizontal runs on a line never touch.
        for a in runs.iter().filter(|r| r.horizontal()) {
            assert!(
                !runs.iter().any(|b| b.horizontal() && b.from == a.to),
                "{name}"
            );
        }
    }
}
