//! The maze model: a grid of square cells with walls on the grid lines,
//! a start cell and heading, a goal cell, and the floor markings derived
//! from the walls.

use std::collections::VecDeque;

use robot::{Color, Pose};

use crate::geom::{heading_vector, Cell, Dir};

/// The colour of ordinary corridor floor: a clear way.
pub const FLOOR: Color = Color::White;
/// The patch at the centre of every junction (a cell with three or four
/// open sides).
pub const JUNCTION: Color = Color::Green;
/// The patch at the centre of every curve and dead end: a wall blocks the
/// way straight ahead, whichever open side the robot came in by.
pub const WALL_AHEAD: Color = Color::Red;
/// The patch at the centre of the goal cell (the paper: blue).
pub const GOAL: Color = Color::Blue;
/// The floor of closed cells (no open side, never reached) and everything
/// outside the maze.
pub const SOLID: Color = Color::Black;

/// What a cell is, by its open sides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CellKind {
    /// No open side: a block of solid wall, never reached.
    Solid,
    /// One open side.
    DeadEnd,
    /// Two opposite open sides: the corridor goes straight on.
    Straight,
    /// Two adjacent open sides: the corridor turns.
    Curve,
    /// Three or four open sides.
    Junction,
}

impl CellKind {
    pub fn name(self) -> &'static str {
        match self {
            CellKind::Solid => "solid",
            CellKind::DeadEnd => "dead end",
            CellKind::Straight => "straight",
            CellKind::Curve => "curve",
            CellKind::Junction => "junction",
        }
    }
}

/// A maze: `width × height` square cells of `cell_cm` centimetres. The
/// outer wall is always closed (the parser refuses anything else).
#[derive(Clone, Debug, PartialEq)]
pub struct Maze {
    pub(crate) name: String,
    pub(crate) notes: Vec<String>,
    pub(crate) cell_cm: u32,
    pub(crate) patch_cm: u32,
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// Per cell (row-major), the set of open sides as [`Dir::bit`]s.
    pub(crate) open: Vec<u8>,
    pub(crate) start: Cell,
    pub(crate) start_heading: Dir,
    pub(crate) goal: Cell,
}

/// Counts `maze check` prints.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MazeStats {
    pub width: usize,
    pub height: usize,
    /// Cells reachable from the start.
    pub reachable: usize,
    /// Reachable junctions (3 or 4 open sides).
    pub junctions: usize,
    /// Reachable dead ends (1 open side).
    pub dead_ends: usize,
    pub curves: usize,
    pub straights: usize,
    /// Independent loops of the reachable corridors (the cycle rank:
    /// passages − cells + 1).
    pub loops: usize,
    /// Open cells that cannot be reached from the start.
    pub unreachable_open: usize,
    /// Shortest start → goal path in cell steps.
    pub shortest_steps: usize,
}

impl Maze {
    /// The smallest cell the default NXT body fits into (cm).
    pub const MIN_CELL_CM: u32 = 30;
    pub const MAX_CELL_CM: u32 = 500;

    /// A maze of closed cells (every wall standing), for building mazes in
    /// code; open passages with [`Maze::set_open`]. The patch side is the
    /// default for the cell size.
    pub fn closed(
        name: &str,
        width: usize,
        height: usize,
        cell_cm: u32,
        start: Cell,
        start_heading: Dir,
        goal: Cell,
    ) -> Maze {
        Maze {
            name: name.to_string(),
            notes: Vec::new(),
            cell_cm,
            patch_cm: Maze::default_patch_cm(cell_cm),
            width,
            height,
            open: vec![0; width * height],
            start,
            start_heading,
            goal,
        }
    }

    /// The default side of a marking patch: 12/25 of the cell (24 cm in a
    /// 50 cm cell), as wide as the robot can be off the centre line.
    pub fn default_patch_cm(cell_cm: u32) -> u32 {
        ((cell_cm * 12 + 12) / 25).max(1)
    }

    /// Open (or close) the wall on side `dir` of `cell`, and the same wall
    /// seen from the neighbour. Returns false (and changes nothing) for the
    /// outer wall or a cell outside the grid.
    pub fn set_open(&mut self, cell: Cell, dir: Dir, open: bool) -> bool {
        let Some(next) = self.step(cell, dir) else {
            return false;
        };
        let (a, b) = (self.index(cell), self.index(next));
        if open {
            self.open[a] |= dir.bit();
            self.open[b] |= dir.opposite().bit();
        } else {
            self.open[a] &= !dir.bit();
            self.open[b] &= !dir.opposite().bit();
        }
        true
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn set_name(&mut self, name: &str) {
        self.name = name.to_string();
    }
    /// Free-text notes of the file (`note:` lines), in order.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }
    pub fn add_note(&mut self, note: &str) {
        self.notes.push(note.to_string());
    }
    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn cell_cm(&self) -> u32 {
        self.cell_cm
    }
    /// The side of the square marking patches at cell centres (cm).
    pub fn patch_cm(&self) -> u32 {
        self.patch_cm
    }
    pub fn set_patch_cm(&mut self, patch_cm: u32) {
        self.patch_cm = patch_cm;
    }
    pub fn start(&self) -> Cell {
        self.start
    }
    pub fn start_heading(&self) -> Dir {
        self.start_heading
    }
    pub fn goal(&self) -> Cell {
        self.goal
    }
    /// The maze's extent in cm: `(east–west, north–south)`.
    pub fn size_cm(&self) -> (f64, f64) {
        let c = f64::from(self.cell_cm);
        (self.width as f64 * c, self.height as f64 * c)
    }

    pub fn contains(&self, cell: Cell) -> bool {
        cell.col < self.width && cell.row < self.height
    }

    pub(crate) fn index(&self, cell: Cell) -> usize {
        cell.row * self.width + cell.col
    }

    /// Every cell, row by row from the north-west.
    pub fn cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (0..self.height).flat_map(move |row| (0..self.width).map(move |col| Cell { col, row }))
    }

    /// The neighbour on side `dir`, walls or not; `None` outside the grid.
    pub fn step(&self, cell: Cell, dir: Dir) -> Option<Cell> {
        let (dc, dr) = dir.delta();
        let col = cell.col.checked_add_signed(dc as isize)?;
        let row = cell.row.checked_add_signed(dr as isize)?;
        let next = Cell { col, row };
        self.contains(next).then_some(next)
    }

    /// Whether the way out of `cell` on side `dir` is open.
    pub fn is_open(&self, cell: Cell, dir: Dir) -> bool {
        self.contains(cell) && self.open[self.index(cell)] & dir.bit() != 0
    }

    /// The neighbour through an open side.
    pub fn neighbor(&self, cell: Cell, dir: Dir) -> Option<Cell> {
        if self.is_open(cell, dir) {
            self.step(cell, dir)
        } else {
            None
        }
    }

    /// The open sides of a cell, north first, clockwise.
    pub fn open_dirs(&self, cell: Cell) -> impl Iterator<Item = Dir> + '_ {
        Dir::ALL.into_iter().filter(move |&d| self.is_open(cell, d))
    }

    pub fn open_count(&self, cell: Cell) -> u32 {
        if self.contains(cell) {
            self.open[self.index(cell)].count_ones()
        } else {
            0
        }
    }

    pub fn kind(&self, cell: Cell) -> CellKind {
        match self.open_count(cell) {
            0 => CellKind::Solid,
            1 => CellKind::DeadEnd,
            2 => {
                let straight = (self.is_open(cell, Dir::North) && self.is_open(cell, Dir::South))
                    || (self.is_open(cell, Dir::East) && self.is_open(cell, Dir::West));
                if straight {
                    CellKind::Straight
                } else {
                    CellKind::Curve
                }
            }
            _ => CellKind::Junction,
        }
    }

    /// The colour of the patch at the centre of `cell`, if it has one:
    /// blue for the goal, green for a junction, red for a curve or a dead
    /// end, none for a straight corridor or a solid cell.
    pub fn marking(&self, cell: Cell) -> Option<Color> {
        if cell == self.goal {
            return Some(GOAL);
        }
        match self.kind(cell) {
            CellKind::Junction => Some(JUNCTION),
            CellKind::Curve | CellKind::DeadEnd => Some(WALL_AHEAD),
            CellKind::Straight | CellKind::Solid => None,
        }
    }

    /// The floor colour at a point (cm, x east, y south).
    pub fn floor_color(&self, x_cm: f64, y_cm: f64) -> Color {
        let Some(cell) = self.cell_at(x_cm, y_cm) else {
            return SOLID;
        };
        let base = if self.open[self.index(cell)] == 0 {
            SOLID
        } else {
            FLOOR
        };
        let (cx, cy) = self.cell_center(cell);
        let half = f64::from(self.patch_cm) / 2.0;
        if (x_cm - cx).abs() <= half && (y_cm - cy).abs() <= half {
            self.marking(cell).unwrap_or(base)
        } else {
            base
        }
    }

    /// The cell a point lies in; `None` outside the maze.
    pub fn cell_at(&self, x_cm: f64, y_cm: f64) -> Option<Cell> {
        let c = f64::from(self.cell_cm);
        let (qx, qy) = (x_cm / c, y_cm / c);
        // For q ≥ 0, floor(q) is the truncation `as usize` does, and
        // floor(q) < n ⟺ q < n for whole n: no call to floor (the robot's
        // sensors ask this thousands of times per simulated second).
        // Through i64 (the sizes of a grid in memory fit it): the same
        // numbers as `as usize` and `as f64` of usize, with shorter
        // conversions than those of unsigned 64-bit numbers.
        let (w, h) = (self.width as i64 as f64, self.height as i64 as f64);
        if !(qx >= 0.0 && qy >= 0.0 && qx < w && qy < h) {
            return None;
        }
        Some(Cell {
            col: qx as i64 as usize,
            row: qy as i64 as usize,
        })
    }

    /// The centre of a cell in cm.
    pub fn cell_center(&self, cell: Cell) -> (f64, f64) {
        let c = f64::from(self.cell_cm);
        ((cell.col as f64 + 0.5) * c, (cell.row as f64 + 0.5) * c)
    }

    /// The robot's pose at the start: the start cell's centre, facing the
    /// start heading.
    pub fn start_pose(&self) -> Pose {
        self.pose_at(self.start, self.start_heading)
    }

    /// The pose at a cell's centre facing `dir`.
    pub fn pose_at(&self, cell: Cell, dir: Dir) -> Pose {
        let (x, y) = self.cell_center(cell);
        Pose {
            x_cm: x,
            y_cm: y,
            heading_deg: dir.heading_deg(),
        }
    }

    /// The cell a pose is in and the compass direction nearest its heading.
    pub fn cell_and_heading(&self, pose: &Pose) -> Option<(Cell, Dir)> {
        let cell = self.cell_at(pose.x_cm, pose.y_cm)?;
        Some((cell, Dir::from_heading(pose.heading_deg)))
    }

    /// The cell whose centre the pose is within `tolerance_cm` of (in both
    /// axes), if any.
    pub fn at_cell_center(&self, pose: &Pose, tolerance_cm: f64) -> Option<Cell> {
        let cell = self.cell_at(pose.x_cm, pose.y_cm)?;
        let (cx, cy) = self.cell_center(cell);
        ((pose.x_cm - cx).abs() <= tolerance_cm && (pose.y_cm - cy).abs() <= tolerance_cm)
            .then_some(cell)
    }

    /// All cells of a kind, row by row.
    pub fn cells_of_kind(&self, kind: CellKind) -> Vec<Cell> {
        self.cells().filter(|&c| self.kind(c) == kind).collect()
    }

    /// The junctions (three or four open sides), row by row.
    pub fn junctions(&self) -> Vec<Cell> {
        self.cells_of_kind(CellKind::Junction)
    }

    /// The dead ends (one open side), row by row.
    pub fn dead_ends(&self) -> Vec<Cell> {
        self.cells_of_kind(CellKind::DeadEnd)
    }

    /// Breadth-first distances in cell steps from `from` to every cell
    /// (`usize::MAX` where unreachable).
    pub fn distances_from(&self, from: Cell) -> Vec<usize> {
        let mut dist = vec![usize::MAX; self.width * self.height];
        if !self.contains(from) {
            return dist;
        }
        let mut queue = VecDeque::new();
        dist[self.index(from)] = 0;
        queue.push_back(from);
        while let Some(cell) = queue.pop_front() {
            let d = dist[self.index(cell)];
            for dir in Dir::ALL {
                if let Some(next) = self.neighbor(cell, dir) {
                    let i = self.index(next);
                    if dist[i] == usize::MAX {
                        dist[i] = d + 1;
                        queue.push_back(next);
                    }
                }
            }
        }
        dist
    }

    /// A shortest path of cells from `from` to `to`, both included; `None`
    /// if `to` cannot be reached. Among equal paths, the one found first
    /// trying north, east, south, west.
    pub fn shortest_path(&self, from: Cell, to: Cell) -> Option<Vec<Cell>> {
        if !self.contains(to) {
            return None;
        }
        let dist = self.distances_from(to);
        if !self.contains(from) || dist[self.index(from)] == usize::MAX {
            return None;
        }
        let mut path = vec![from];
        let mut cell = from;
        while cell != to {
            let d = dist[self.index(cell)];
            cell = Dir::ALL
                .into_iter()
                .filter_map(|dir| self.neighbor(cell, dir))
                .find(|&n| dist[self.index(n)] + 1 == d)?;
            path.push(cell);
        }
        Some(path)
    }

    /// The shortest start → goal distance a robot walks, centre to centre
    /// (cm).
    pub fn shortest_cm(&self) -> Option<f64> {
        let steps = self.shortest_path(self.start, self.goal)?.len() - 1;
        Some(steps as f64 * f64::from(self.cell_cm))
    }

    /// Whether the goal lies on the outer edge of the grid.
    pub fn goal_on_edge(&self) -> bool {
        let g = self.goal;
        g.col == 0 || g.row == 0 || g.col + 1 == self.width || g.row + 1 == self.height
    }

    /// Counts of the maze's features.
    pub fn stats(&self) -> MazeStats {
        let dist = self.distances_from(self.start);
        let mut s = MazeStats {
            width: self.width,
            height: self.height,
            reachable: 0,
            junctions: 0,
            dead_ends: 0,
            curves: 0,
            straights: 0,
            loops: 0,
            unreachable_open: 0,
            shortest_steps: dist
                .get(self.index(self.goal))
                .copied()
                .unwrap_or(usize::MAX),
        };
        let mut passages = 0usize;
        for cell in self.cells() {
            let kind = self.kind(cell);
            if dist[self.index(cell)] == usize::MAX {
                if kind != CellKind::Solid {
                    s.unreachable_open += 1;
                }
                continue;
            }
            s.reachable += 1;
            // Count each passage once, from its west or north cell.
            passages += usize::from(self.is_open(cell, Dir::East))
                + usize::from(self.is_open(cell, Dir::South));
            match kind {
                CellKind::Junction => s.junctions += 1,
                CellKind::DeadEnd => s.dead_ends += 1,
                CellKind::Curve => s.curves += 1,
                CellKind::Straight => s.straights += 1,
                CellKind::Solid => {}
            }
        }
        s.loops = (passages + 1).saturating_sub(s.reachable);
        s
    }

    /// The distance from `(x, y)` along the unit vector `(dx, dy)` to the
    /// first standing wall, if one is nearer than `max_cm`. A point outside
    /// the maze is inside solid wall (distance 0).
    pub fn ray_cast(&self, x: f64, y: f64, dx: f64, dy: f64, max_cm: f64) -> Option<f64> {
        let c = f64::from(self.cell_cm);
        let Some(cell) = self.cell_at(x, y) else {
            return Some(0.0);
        };
        let (mut col, mut row) = (cell.col as i64, cell.row as i64);
        let (step_c, mut t_c, dt_c) = if dx > 0.0 {
            (1, ((col + 1) as f64 * c - x) / dx, c / dx)
        } else if dx < 0.0 {
            (-1, (col as f64 * c - x) / dx, -c / dx)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        };
        let (step_r, mut t_r, dt_r) = if dy > 0.0 {
            (1, ((row + 1) as f64 * c - y) / dy, c / dy)
        } else if dy < 0.0 {
            (-1, (row as f64 * c - y) / dy, -c / dy)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        };
        let w = self.width as i64;
        loop {
            let (t, dir) = if t_c <= t_r {
                (t_c, if step_c > 0 { Dir::East } else { Dir::West })
            } else {
                (t_r, if step_r > 0 { Dir::South } else { Dir::North })
            };
            if t.is_nan() || t >= max_cm {
                return None;
            }
            let here = (row * w + col) as usize;
            if self.open[here] & dir.bit() == 0 {
                return Some(t.max(0.0));
            }
            // Open sides always lead to a cell inside the grid.
            if t_c <= t_r {
                col += step_c;
                t_c += dt_c;
            } else {
                row += step_r;
                t_r += dt_r;
            }
        }
    }

    /// [`Maze::ray_cast`] from a pose along its heading.
    pub fn ray_from_pose(&self, pose: &Pose, ahead_cm: f64, max_cm: f64) -> Option<f64> {
        let (dx, dy) = heading_vector(pose.heading_deg);
        self.ray_cast(
            pose.x_cm + dx * ahead_cm,
            pose.y_cm + dy * ahead_cm,
            dx,
            dy,
            max_cm,
        )
    }
}

/// Percentage above optimum, the paper's measure:
/// `(walked − shortest) / shortest × 100`.
pub fn pao(walked_cm: f64, shortest_cm: f64) -> f64 {
    (walked_cm - shortest_cm) / shortest_cm * 100.0
}
