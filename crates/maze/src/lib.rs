//! The maze world of cognav: the paper's environments and its simulated
//! robot.
//!
//! * [`Maze`]: a grid of square cells with walls on the grid lines, a start
//!   (cell and heading) and a goal; read and written as a text file
//!   ([`Maze::parse`], [`Maze::to_text`]; errors carry line:column).
//! * Floor markings derived from the walls ([`Maze::marking`],
//!   [`Maze::floor_color`]): [`JUNCTION`] green, [`WALL_AHEAD`] red,
//!   [`GOAL`] blue, [`FLOOR`] white, [`SOLID`] black.
//! * [`SimRobot`]: the paper's LEGO NXT body in a maze, implementing
//!   [`robot::Robot`] on the caller's clock; exact by default, with an
//!   optional seeded [`Noise`] model.
//! * Shortest paths ([`Maze::shortest_path`], [`Maze::shortest_cm`]) and
//!   [`pao`], the paper's percentage above optimum; a [`PathRecorder`] for
//!   walked paths.
//! * Pictures: [`draw::terminal`] and [`draw::svg`].
//!
//! * The paper's four environments, built in: [`ENVIRONMENTS`],
//!   [`environment`]; any file: [`Maze::load`].
//!
//! This crate knows nothing of ACT-R.

mod check;
pub mod draw;
mod envs;
mod format;
mod geom;
mod maze;
mod path;
mod sim;

pub use check::{Clearances, Problem};
pub use envs::{environment, environment_text, LoadError, ENVIRONMENTS};
pub use format::{ErrorKind, ParseError};
pub use geom::{heading_difference, heading_vector, normalize_heading, Cell, Dir};
pub use maze::{pao, CellKind, Maze, MazeStats, FLOOR, GOAL, JUNCTION, SOLID, WALL_AHEAD};
pub use path::{PathError, PathPoint, PathRecorder};
pub use robot::{Color, Millis, MotionCommand, MotionState, Pose, Robot, Touch, NO_ECHO_CM};
pub use sim::{Body, Noise, Rng, SimConfig, SimRobot};

#[cfg(test)]
mod tests_misc;
#[cfg(test)]
mod tests_model;
#[cfg(test)]
mod tests_sim;
