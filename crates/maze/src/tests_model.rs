//! Unit tests of the maze model and the file format.

use crate::*;

/// A ring of eight cells around a solid centre: one loop, no junction.
pub(crate) const RING: &str = "\
name: ring
cell: 50
patch: 20

+---+---+---+
| >         |
+   +---+   +
|   |   |   |
+   +---+   +
|         G |
+---+---+---+
";

/// Worked by hand (columns 0–3, rows 0–2, cells of 40 cm):
///
/// ```text
/// +---+---+---+---+
/// | v             |     (0,0) start facing south
/// +   +---+   +   +
/// |   |       |   |
/// +   +   +---+   +
/// |           | G |     (3,2) goal
/// +---+---+---+---+
/// ```
/// Junctions: (2,0) (west, east, south) and (1,2) (west, east, north).
/// Dead ends: (2,2) and the goal (3,2). One loop: (0,0) (1,0) (2,0) (2,1)
/// (1,1) (1,2) (0,2) (0,1). The only way to the goal is along the top row
/// and down the east column: (0,0) E (1,0) E (2,0) E (3,0) S (3,1) S (3,2),
/// 5 steps = 200 cm. From (0,2) either side of the loop is 4 steps to
/// (2,0), then 3 more: 7.
pub(crate) const HAND: &str = "\
name: hand
cell: 40

+---+---+---+---+
| v             |
+   +---+   +   +
|   |       |   |
+   +   +---+   +
|           | G |
+---+---+---+---+
";

fn parse(s: &str) -> Maze {
    Maze::parse(s).unwrap_or_else(|e| panic!("{e}"))
}

fn parse_err(s: &str) -> ParseError {
    match Maze::parse(s) {
        Ok(_) => panic!("parsed:\n{s}"),
        Err(e) => e,
    }
}

pub(crate) const SHIPPED: [(&str, &str); 4] = [
    ("maze1-edge", include_str!("../../../mazes/maze1-edge.maze")),
    (
        "maze1-center",
        include_str!("../../../mazes/maze1-center.maze"),
    ),
    ("maze2-edge", include_str!("../../../mazes/maze2-edge.maze")),
    (
        "maze2-center",
        include_str!("../../../mazes/maze2-center.maze"),
    ),
];

#[test]
fn parse_write_parse_gives_the_same_maze() {
    for text in [RING, HAND].into_iter().chain(SHIPPED.iter().map(|s| s.1)) {
        let a = parse(text);
        let written = a.to_text();
        let b = parse(&written);
        assert_eq!(a, b, "round trip of {}", a.name());
        assert_eq!(written, b.to_text(), "writing is stable");
    }
}

#[test]
fn the_writer_draws_the_map_as_read() {
    let m = parse(RING);
    let map: String = RING.lines().skip(4).map(|l| format!("{l}\n")).collect();
    assert_eq!(m.map_text(), map);
    assert_eq!(m.patch_cm(), 20);
    let h = parse(HAND);
    assert_eq!(h.patch_cm(), Maze::default_patch_cm(40));
    assert_eq!(h.patch_cm(), 19);
}

#[test]
fn notes_crlf_and_comments_survive() {
    let text = "# a comment\r\nname: n\r\ncell: 50\r\nnote: first\r\nnote:  second, with: colon \r\n\r\n+---+---+\r\n| >   G |\r\n+---+---+\r\n\r\n# trailing comment\r\n";
    let m = parse(text);
    assert_eq!(m.notes(), ["first", "second, with: colon"]);
    assert_eq!(m.start(), Cell::new(0, 0));
    assert_eq!(m.start_heading(), Dir::East);
    assert_eq!(m.goal(), Cell::new(1, 0));
    assert_eq!(parse(&m.to_text()), m);
}

#[test]
fn the_shipped_environments_are_what_the_issue_asks() {
    for (name, text) in SHIPPED {
        let m = parse(text);
        assert_eq!(m.name(), name);
        assert!(
            m.notes().iter().any(|n| n.contains("STAND-IN")),
            "{name} says it is a stand-in"
        );
        assert!(
            m.check(&Body::default()).is_empty(),
            "{name}: {:?}",
            m.check(&Body::default())
        );
        let s = m.stats();
        assert_eq!(s.reachable, m.width() * m.height());
        assert!(
            s.junctions >= 5 && s.dead_ends >= 3 && s.loops >= 1,
            "{name}: {s:?}"
        );
        assert_eq!(m.goal_on_edge(), name.ends_with("edge"), "{name}");
        assert!(m.shortest_cm().unwrap() >= 500.0);
    }
    // The two goal positions share layout and start.
    for pair in [[0, 1], [2, 3]] {
        let a = parse(SHIPPED[pair[0]].1);
        let b = parse(SHIPPED[pair[1]].1);
        assert_eq!(
            a.map_text_with(|_| None).replace('G', " "),
            b.map_text().replace('G', " ")
        );
        assert_eq!(
            (a.start(), a.start_heading()),
            (b.start(), b.start_heading())
        );
        assert_eq!(b.goal(), Cell::new(4, 4));
    }
}

#[test]
fn kinds_and_markings_follow_the_walls() {
    let m = parse(RING);
    assert_eq!(m.kind(Cell::new(1, 1)), CellKind::Solid);
    assert_eq!(m.kind(Cell::new(0, 0)), CellKind::Curve);
    assert_eq!(m.kind(Cell::new(1, 0)), CellKind::Straight);
    assert_eq!(m.marking(Cell::new(0, 0)), Some(Color::Red));
    assert_eq!(m.marking(Cell::new(1, 0)), None);
    assert_eq!(m.marking(Cell::new(2, 2)), Some(Color::Blue));
    let h = parse(HAND);
    assert_eq!(h.kind(Cell::new(2, 0)), CellKind::Junction);
    assert_eq!(h.marking(Cell::new(2, 0)), Some(Color::Green));
    assert_eq!(h.junctions(), vec![Cell::new(2, 0), Cell::new(1, 2)]);
    assert_eq!(h.dead_ends(), vec![Cell::new(2, 2), Cell::new(3, 2)]);
    assert_eq!(h.kind(Cell::new(1, 0)), CellKind::Straight);
    // Floor: patch of 19 cm at the centre of (2,0) = (100, 20) in cm.
    assert_eq!(h.floor_color(100.0, 20.0), Color::Green);
    assert_eq!(h.floor_color(109.5, 20.0), Color::Green);
    assert_eq!(h.floor_color(109.6, 20.0), Color::White);
    assert_eq!(h.floor_color(100.0, 2.0), Color::White);
    assert_eq!(h.floor_color(140.0, 100.0), Color::Blue);
    assert_eq!(h.floor_color(160.0, 100.0), Color::Black);
    assert_eq!(h.floor_color(-1.0, 20.0), Color::Black);
    assert_eq!(
        m.floor_color(75.0, 75.0),
        Color::Black,
        "solid centre of the ring"
    );
}

#[test]
fn shortest_paths_worked_by_hand() {
    let h = parse(HAND);
    let path = h.shortest_path(h.start(), h.goal()).unwrap();
    let cells: Vec<(usize, usize)> = path.iter().map(|c| (c.col, c.row)).collect();
    assert_eq!(cells, [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2)]);
    assert_eq!(h.shortest_cm(), Some(5.0 * 40.0));
    // From (0,2) the loop's two sides: west-north (0,1),(0,0),(1,0),(2,0)
    // = 4 steps, or east (1,2),(1,1),(2,1),(2,0) = 4 steps; then 3 more.
    assert_eq!(
        h.shortest_path(Cell::new(0, 2), h.goal()).unwrap().len() - 1,
        7
    );
    let s = h.stats();
    assert_eq!(
        (s.junctions, s.dead_ends, s.loops, s.shortest_steps),
        (2, 2, 1, 5)
    );
    // The ring: 4 steps either way round.
    let r = parse(RING);
    assert_eq!(r.shortest_cm(), Some(200.0));
    let s = r.stats();
    assert_eq!(
        (
            s.reachable,
            s.junctions,
            s.dead_ends,
            s.curves,
            s.straights,
            s.loops
        ),
        (8, 0, 0, 4, 4, 1)
    );
    assert_eq!(r.shortest_path(Cell::new(0, 0), Cell::new(1, 1)), None);
}

#[test]
fn pao_is_the_papers_measure() {
    assert_eq!(pao(1500.0, 1000.0), 50.0);
    assert_eq!(pao(1000.0, 1000.0), 0.0);
    assert_eq!(pao(3000.0, 1200.0), 150.0);
}

#[test]
fn ray_casts_stop_at_the_first_wall() {
    let h = parse(HAND);
    // From the centre of (0,0) = (20, 20) east: (0,0)–(1,0)–(2,0)–(3,0)
    // are open, the outer wall at x = 160.
    assert_eq!(h.ray_cast(20.0, 20.0, 1.0, 0.0, 1000.0), Some(140.0));
    // South from (1,0): the wall under (1,0) at y = 40.
    assert_eq!(h.ray_cast(60.0, 20.0, 0.0, 1.0, 1000.0), Some(20.0));
    // South from (0,0): open to (0,1), (0,2), outer wall at y = 120.
    assert_eq!(h.ray_cast(20.0, 20.0, 0.0, 1.0, 1000.0), Some(100.0));
    // Nothing within range.
    assert_eq!(h.ray_cast(20.0, 20.0, 1.0, 0.0, 100.0), None);
    // West from (3,1): the wall between (2,1) and (3,1) at x = 120, not
    // the far outer wall.
    assert_eq!(h.ray_cast(140.0, 60.0, -1.0, 0.0, 1000.0), Some(20.0));
    // A diagonal ray from (0,0) to the south-east passes the open south
    // side at t = 25 and meets the wall east of (0,1) at x = 40: t = 20/0.6.
    let d = h.ray_cast(20.0, 20.0, 0.6, 0.8, 1000.0).unwrap();
    assert!((d - 100.0 / 3.0).abs() < 1e-9, "{d}");
}

#[test]
fn pose_helpers() {
    let h = parse(HAND);
    let p = h.start_pose();
    assert_eq!((p.x_cm, p.y_cm, p.heading_deg), (20.0, 20.0, 180.0));
    assert_eq!(h.cell_and_heading(&p), Some((Cell::new(0, 0), Dir::South)));
    let off = Pose {
        x_cm: 63.0,
        y_cm: 18.0,
        heading_deg: 85.0,
    };
    assert_eq!(h.cell_and_heading(&off), Some((Cell::new(1, 0), Dir::East)));
    assert_eq!(h.at_cell_center(&off, 2.0), None);
    assert_eq!(h.at_cell_center(&off, 3.0), Some(Cell::new(1, 0)));
    assert_eq!(h.cell_at(160.0, 10.0), None);
}

#[test]
fn building_in_code_matches_parsing() {
    let mut m = Maze::closed(
        "ring",
        3,
        3,
        50,
        Cell::new(0, 0),
        Dir::East,
        Cell::new(2, 2),
    );
    m.set_patch_cm(20);
    for (c, d) in [
        ((0, 0), Dir::East),
        ((1, 0), Dir::East),
        ((2, 0), Dir::South),
        ((2, 1), Dir::South),
    ] {
        assert!(m.set_open(Cell::new(c.0, c.1), d, true));
    }
    for (c, d) in [
        ((0, 0), Dir::South),
        ((0, 1), Dir::South),
        ((0, 2), Dir::East),
        ((1, 2), Dir::East),
    ] {
        assert!(m.set_open(Cell::new(c.0, c.1), d, true));
    }
    assert!(
        !m.set_open(Cell::new(0, 0), Dir::North, true),
        "the outer wall stays"
    );
    assert_eq!(m, parse(RING));
}

// ---- bad input ----

fn with_map(map: &str) -> String {
    format!("name: bad\ncell: 50\n\n{map}")
}

#[test]
fn ragged_rows() {
    let e = parse_err(&with_map("+---+---+\n| >   G |\n+---+--+\n"));
    assert_eq!((e.line, e.column, e.kind), (6, 9, ErrorKind::Ragged));
    let e = parse_err(&with_map("+---+---+\n| >   G  |\n+---+---+\n"));
    assert_eq!((e.line, e.column, e.kind), (5, 10, ErrorKind::Ragged));
    assert!(e.to_string().starts_with("5:10: ragged rows"), "{e}");
}

#[test]
fn unknown_symbols() {
    let e = parse_err(&with_map("+---+---+\n| > x G |\n+---+---+\n"));
    assert_eq!((e.line, e.column, e.kind), (5, 5, ErrorKind::UnknownSymbol));
    assert!(e.to_string().contains("unknown symbol 'x'"), "{e}");
    let e = parse_err(&with_map("+---+---+\n| >  \tG |\n+---+---+\n"));
    assert_eq!((e.line, e.column), (5, 6));
    assert!(e.to_string().contains("a tab"));
    let e = parse_err(&with_map("+---*---+\n| >   G |\n+---+---+\n"));
    assert_eq!((e.line, e.column, e.kind), (4, 5, ErrorKind::UnknownSymbol));
    let e = parse_err(&with_map("+---+---+\n| > # G |\n+---+---+\n"));
    assert_eq!((e.line, e.column), (5, 5));
    let e = parse_err(&with_map("+---+---+\n| >   G |\n+--- ---+\n"));
    assert_eq!((e.line, e.column, e.kind), (6, 5, ErrorKind::BrokenWall));
    let e = parse_err(&with_map("+---+---+\n| >   G |\n+--+----+\n"));
    assert_eq!((e.line, e.column, e.kind), (6, 4, ErrorKind::BrokenWall));
    let e = parse_err(&with_map("+---+---+\n| >GG   |\n+---+---+\n"));
    assert_eq!((e.line, e.column), (5, 4));
}

#[test]
fn start_and_goal_must_be_there_once() {
    let e = parse_err(&with_map("+---+---+\n|     G |\n+---+---+\n"));
    assert_eq!((e.line, e.column, e.kind), (4, 1, ErrorKind::NoStart));
    let e = parse_err(&with_map("+---+---+\n| >     |\n+---+---+\n"));
    assert_eq!(e.kind, ErrorKind::NoGoal);
    let e = parse_err(&with_map("+---+---+---+\n| >   G   v |\n+---+---+---+\n"));
    assert_eq!((e.line, e.column, e.kind), (5, 11, ErrorKind::TwoStarts));
    assert!(e.to_string().contains("first is at 5:3"));
    let e = parse_err(&with_map("+---+---+---+\n| G   >   G |\n+---+---+---+\n"));
    assert_eq!(e.kind, ErrorKind::TwoGoals);
}

#[test]
fn unreachable_goal() {
    let e = parse_err(&with_map("+---+---+\n| > | G |\n+---+---+\n"));
    assert_eq!(
        (e.line, e.column, e.kind),
        (5, 7, ErrorKind::UnreachableGoal)
    );
    let e = parse_err(&format!(
        "name: hand\ncell: 40\n\n{}",
        HAND.lines()
            .skip(3)
            .collect::<Vec<_>>()
            .join("\n")
            .replacen("| v             |", "| v         |   |", 1)
    ));
    assert_eq!(e.kind, ErrorKind::UnreachableGoal);
}

#[test]
fn open_outer_wall() {
    for (map, line, col) in [
        ("+---+   +\n| >   G |\n+---+---+\n", 4, 6),
        ("+---+---+\n  >   G |\n+---+---+\n", 5, 1),
        ("+---+---+\n| >   G  \n+---+---+\n", 5, 9),
        ("+---+---+\n| >   G |\n+   +---+\n", 6, 2),
    ] {
        let e = parse_err(&with_map(map));
        assert_eq!(
            (e.line, e.column, e.kind),
            (line, col, ErrorKind::OpenOuterWall),
            "{map}"
        );
    }
}

#[test]
fn map_shape_and_header() {
    let e = parse_err(&with_map("+---+---+\n| >   G |\n"));
    assert_eq!((e.line, e.kind), (6, ErrorKind::Shape));
    let e = parse_err(&with_map("+---+--\n| >   G |\n"));
    assert_eq!((e.line, e.column, e.kind), (4, 8, ErrorKind::Shape));
    let e = parse_err(&with_map("+---+---+\n| >   G |\n+---+---+\n\nmore\n"));
    assert_eq!((e.line, e.column, e.kind), (8, 1, ErrorKind::Shape));
    let e = parse_err("name: x\ncell: 50\n");
    assert_eq!(e.kind, ErrorKind::Shape);
    let e = parse_err("");
    assert_eq!((e.line, e.column), (1, 1));
    let e = parse_err("cell: 50\n+---+---+\n| >   G |\n+---+---+\n");
    assert!(e.to_string().contains("missing 'name:'"));
    let e = parse_err("name: x\n+---+---+\n| >   G |\n+---+---+\n");
    assert!(e.to_string().contains("missing 'cell:'"));
    let e = parse_err("name: x\ncell: fifty\n+---+---+\n| >   G |\n+---+---+\n");
    assert_eq!((e.line, e.column, e.kind), (2, 7, ErrorKind::Header));
    let e = parse_err("name: x\ncell: 10\n+---+---+\n| >   G |\n+---+---+\n");
    assert_eq!((e.line, e.column), (2, 7));
    let e = parse_err("name: x\n  colour: red\n");
    assert_eq!((e.line, e.column), (2, 3));
    assert!(e.to_string().contains("unknown header key 'colour'"));
    let e = parse_err("name: x\nname: y\n");
    assert_eq!((e.line, e.column), (2, 1));
    let e = parse_err("name: x\ncell: 50\npatch: 50\n+---+---+\n| >   G |\n+---+---+\n");
    assert_eq!((e.line, e.kind), (3, ErrorKind::Header));
    let e = parse_err("name: x\njust words\n");
    assert_eq!((e.line, e.column), (2, 1));
}

#[test]
fn no_panic_on_junk() {
    // Every prefix of a valid file and a few mangled ones: errors, never a panic.
    let text = SHIPPED[0].1;
    for cut in (0..text.len()).step_by(7) {
        if text.is_char_boundary(cut) {
            let _ = Maze::parse(&text[..cut]);
        }
    }
    for junk in [
        "+",
        "+\n|",
        "+---+\n",
        "+---+\n|   |\n+---+\n",
        "\u{feff}+---+",
        "name: é\ncell: 50\n+---+\n| é |\n+---+\n",
    ] {
        assert!(Maze::parse(junk).is_err(), "{junk:?}");
    }
}

#[test]
fn a_byte_order_mark_is_ignored() {
    let with_bom = format!("\u{feff}{RING}");
    assert_eq!(parse(&with_bom), parse(RING));
}
