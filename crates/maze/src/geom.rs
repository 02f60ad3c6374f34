//! Grid geometry: cells, the four compass directions, headings.

use std::fmt;

/// One of the four compass directions of the grid. North is up in the
/// pictures (towards smaller `y`), east is to the right.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dir {
    North = 0,
    East = 1,
    South = 2,
    West = 3,
}

impl Dir {
    /// North, east, south, west: clockwise from north.
    pub const ALL: [Dir; 4] = [Dir::North, Dir::East, Dir::South, Dir::West];

    /// This direction's bit in a set of sides (north 1, east 2, south 4, west 8).
    pub fn bit(self) -> u8 {
        1 << (self as u8)
    }

    pub fn opposite(self) -> Dir {
        Dir::ALL[(self as usize + 2) % 4]
    }

    /// A quarter turn clockwise (the robot turning right).
    pub fn right(self) -> Dir {
        Dir::ALL[(self as usize + 1) % 4]
    }

    /// A quarter turn counter-clockwise (the robot turning left).
    pub fn left(self) -> Dir {
        Dir::ALL[(self as usize + 3) % 4]
    }

    /// The heading of this direction in degrees clockwise from north.
    pub fn heading_deg(self) -> f64 {
        f64::from(self as u8) * 90.0
    }

    /// The compass direction nearest to a heading (degrees clockwise from
    /// north, any value); exactly half-way rounds clockwise.
    pub fn from_heading(heading_deg: f64) -> Dir {
        let h = rem_360(heading_deg);
        let q = ((h + 45.0) / 90.0).floor() as usize % 4;
        Dir::ALL[q]
    }

    /// The step to the neighbouring cell: `(dcol, drow)`.
    pub fn delta(self) -> (i64, i64) {
        match self {
            Dir::North => (0, -1),
            Dir::East => (1, 0),
            Dir::South => (0, 1),
            Dir::West => (-1, 0),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Dir::North => "north",
            Dir::East => "east",
            Dir::South => "south",
            Dir::West => "west",
        }
    }

    /// The start marker of a maze file for a robot facing this way.
    pub fn arrow(self) -> char {
        match self {
            Dir::North => '^',
            Dir::East => '>',
            Dir::South => 'v',
            Dir::West => '<',
        }
    }

    pub fn from_arrow(c: char) -> Option<Dir> {
        Dir::ALL.into_iter().find(|d| d.arrow() == c)
    }
}

impl fmt::Display for Dir {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A cell of the grid: column from the west (0 = westmost), row from the
/// north (0 = northmost).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell {
    pub col: usize,
    pub row: usize,
}

impl Cell {
    pub fn new(col: usize, row: usize) -> Cell {
        Cell { col, row }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({},{})", self.col, self.row)
    }
}

/// The unit vector `(dx, dy)` of a heading (x east, y south). Exact for
/// multiples of 90°, so a robot driving along the grid stays on it.
pub fn heading_vector(heading_deg: f64) -> (f64, f64) {
    let h = rem_360(heading_deg);
    if h == 0.0 {
        (0.0, -1.0)
    } else if h == 90.0 {
        (1.0, 0.0)
    } else if h == 180.0 {
        (0.0, 1.0)
    } else if h == 270.0 {
        (-1.0, 0.0)
    } else {
        let r = h.to_radians();
        (r.sin(), -r.cos())
    }
}

/// `h.rem_euclid(360.0)`, without the call to fmod for the headings that
/// are already in range (nearly all of them: the simulator asks often).
fn rem_360(h: f64) -> f64 {
    if (0.0..360.0).contains(&h) {
        h
    } else {
        h.rem_euclid(360.0)
    }
}

/// A heading brought into `[0, 360)`.
pub fn normalize_heading(heading_deg: f64) -> f64 {
    let h = rem_360(heading_deg);
    if h >= 360.0 {
        0.0
    } else {
        h
    }
}

/// The length of `(dx, dy)`: `hypot`, with the axis-parallel cases (the
/// exact simulator's) answered without the call; IEEE hypot gives the same
/// `|d|` there.
pub fn length(dx: f64, dy: f64) -> f64 {
    if dx == 0.0 {
        dy.abs()
    } else if dy == 0.0 {
        dx.abs()
    } else {
        dx.hypot(dy)
    }
}

/// The signed difference `b - a` of two headings, in `(-180, 180]`.
pub fn heading_difference(a: f64, b: f64) -> f64 {
    let d = (b - a).rem_euclid(360.0);
    if d > 180.0 {
        d - 360.0
    } else {
        d
    }
}

#[cfg(test)]
mod length_tests {
    use super::length;

    #[test]
    fn length_is_hypot() {
        for (x, y) in [
            (0.0, 3.5),
            (-2.25, 0.0),
            (3.0, 4.0),
            (-0.0, -7.0),
            (1e-300, 0.0),
            (0.1, 0.2),
        ] {
            assert_eq!(
                length(x, y).to_bits(),
                f64::hypot(x, y).to_bits(),
                "{x} {y}"
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_turn_and_round() {
        assert_eq!(Dir::North.right(), Dir::East);
        assert_eq!(Dir::North.left(), Dir::West);
        assert_eq!(Dir::West.opposite(), Dir::East);
        assert_eq!(Dir::from_heading(359.0), Dir::North);
        assert_eq!(Dir::from_heading(-90.0), Dir::West);
        assert_eq!(Dir::from_heading(134.0), Dir::South.left());
        assert_eq!(Dir::from_heading(180.0), Dir::South);
        for d in Dir::ALL {
            assert_eq!(Dir::from_heading(d.heading_deg()), d);
            assert_eq!(Dir::from_arrow(d.arrow()), Some(d));
            let (dx, dy) = heading_vector(d.heading_deg());
            assert_eq!((dx as i64, dy as i64), d.delta());
        }
    }

    #[test]
    fn heading_helpers() {
        assert_eq!(normalize_heading(360.0), 0.0);
        assert_eq!(normalize_heading(-90.0), 270.0);
        assert_eq!(heading_difference(350.0, 10.0), 20.0);
        assert_eq!(heading_difference(10.0, 350.0), -20.0);
        let (x, y) = heading_vector(45.0);
        assert!((x - y.abs()).abs() < 1e-12 && y < 0.0);
    }
}
